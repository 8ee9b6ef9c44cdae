//! The window: side panel, central drawing, mouse and keys, screenshots and export.

use crate::draw::{CpuDrawer, FrameStats, GpuDrawer};
use crate::loader::{Loading, Model};
use crate::orbit::{ORBIT_RAD_PER_KEY, ORBIT_RAD_PER_PX, OrbitCamera};
use crate::settings::{HIDDEN, MAX_LEVELS, SHADINGS, Settings, hidden_name, shading_name};
use crate::{Backend, ViewerError, ViewerOptions};
use eframe::egui;
use linedraw_core::export::{ImageFormat, VectorSettings, export_image};
use linedraw_core::lines::LineType;
use linedraw_core::{Camera, extract::extract_view};
use linedraw_gpu::{GPU_LINE_TYPES, GpuContext};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Degrees the view turns per frame while animating.
const ANIMATE_RAD_PER_FRAME: f32 = 0.5 * std::f32::consts::PI / 180.0;
/// Default width of the side panel, points.
const PANEL_WIDTH: f32 = 320.0;
/// Frames the frame-rate figure averages over.
const FPS_WINDOW: usize = 60;

/// Where the outcome of the run goes (read by [`crate::run`] after the window closed).
pub type Outcome = Arc<Mutex<Option<ViewerError>>>;

/// Screenshot bookkeeping.
struct Shots {
    /// `--screenshot`: the file of `--frames` mode, and the base name of F12's numbered files.
    path: Option<PathBuf>,
    /// `--frames`: save after this many drawn frames and exit.
    frames: Option<u32>,
    /// Frames drawn with a model loaded.
    drawn: u32,
    /// F12 presses not yet served.
    pending: u32,
    /// Numbered screenshots taken so far.
    counter: u32,
    /// The `--frames` screenshot was requested.
    final_requested: bool,
    /// Results of the screenshot callbacks.
    tx: mpsc::Sender<Result<PathBuf, String>>,
    rx: Receiver<Result<PathBuf, String>>,
    /// The last result, for the panel.
    status: Option<Result<PathBuf, String>>,
}

impl Shots {
    /// The file of the next numbered (F12) screenshot: the `--screenshot` path's stem plus
    /// `-N`, or `linedraw-view-N.png`.
    fn next_numbered(&mut self) -> PathBuf {
        self.counter += 1;
        numbered_path(self.path.as_deref(), self.counter)
    }
}

/// The `n`-th numbered screenshot path for a base path (see `--screenshot`).
pub fn numbered_path(base: Option<&Path>, n: u32) -> PathBuf {
    match base {
        Some(p) => {
            let stem = p
                .file_stem()
                .map_or_else(|| "screenshot".into(), |s| s.to_string_lossy().into_owned());
            let ext = p
                .extension()
                .map_or_else(|| "png".into(), |s| s.to_string_lossy().into_owned());
            p.with_file_name(format!("{stem}-{n}.{ext}"))
        }
        None => PathBuf::from(format!("linedraw-view-{n}.png")),
    }
}

/// Frame-rate counter over the last [`FPS_WINDOW`] drawn frames.
struct Fps {
    times: VecDeque<Instant>,
}

impl Fps {
    fn tick(&mut self, t: Instant) {
        if self.times.len() == FPS_WINDOW {
            self.times.pop_front();
        }
        self.times.push_back(t);
    }

    /// Frames per second while frames keep coming (none after a second without one).
    fn fps(&self, now: Instant) -> Option<f64> {
        let (first, last) = (self.times.front()?, self.times.back()?);
        if self.times.len() < 2 || now.duration_since(*last) > Duration::from_secs(1) {
            return None;
        }
        Some((self.times.len() - 1) as f64 / last.duration_since(*first).as_secs_f64())
    }
}

/// What the last drawn frame was drawn with; an unchanged frame is not drawn again.
#[derive(Clone, Copy, PartialEq)]
struct FrameKey {
    camera: Camera,
    settings: Settings,
    model: u64,
}

/// The viewer application.
pub struct ViewerApp {
    settings: Settings,
    orbit: OrbitCamera,
    model: Option<Model>,
    /// Counts loaded models (part of [`FrameKey`]).
    model_gen: u64,
    loading: Option<Loading>,
    load_error: Option<String>,
    path_field: String,
    gpu: Option<GpuDrawer>,
    cpu: CpuDrawer,
    backend_note: Option<String>,
    stats: FrameStats,
    fps: Fps,
    last: Option<(FrameKey, egui::TextureId)>,
    /// The cached frame is complete: drawn on the CPU, or on the GPU waiting for its segment
    /// counters (a GPU frame drawn without waiting may have lost segments to a buffer that
    /// grows only afterwards, so a still view is drawn once more, exactly).
    last_complete: bool,
    animate: bool,
    export_path: String,
    export_status: Option<Result<String, String>>,
    /// Why the panel's controls cannot be drawn (the core's validation), if they cannot.
    param_error: Option<String>,
    export_job: Option<Receiver<Result<String, String>>>,
    shots: Shots,
    outcome: Outcome,
}

impl ViewerApp {
    /// Sets the window up: the GPU drawer on eframe's device (unless `--backend cpu`, or
    /// the device cannot run compute shaders), and starts loading the model.
    pub fn new(
        cc: &eframe::CreationContext<'_>,
        opts: &ViewerOptions,
        outcome: Outcome,
    ) -> Result<ViewerApp, ViewerError> {
        cc.egui_ctx.set_theme(egui::Theme::Light);
        let mut backend_note = None;
        let gpu = match (opts.backend, cc.wgpu_render_state.as_ref()) {
            (Backend::Cpu, _) => None,
            (b, None) => {
                if b == Backend::Gpu {
                    return Err(ViewerError::NoGpu("the window has no wgpu device".into()));
                }
                backend_note = Some("no wgpu device: drawing on the CPU".into());
                None
            }
            (b, Some(rs)) => match linedraw_gpu::check_adapter(&rs.adapter) {
                Ok(()) => {
                    let ctx = GpuContext::from_device(
                        rs.device.clone(),
                        rs.queue.clone(),
                        rs.adapter.get_info(),
                    );
                    Some(GpuDrawer::new(ctx, rs.renderer.clone()))
                }
                Err(e) if b == Backend::Gpu => return Err(ViewerError::NoGpu(e.to_string())),
                Err(e) => {
                    backend_note = Some(format!("{e}: drawing on the CPU"));
                    None
                }
            },
        };
        let spec = opts
            .model
            .clone()
            .unwrap_or_else(|| linedraw_core::io::DEFAULT_MODEL.into());
        let (tx, rx) = mpsc::channel();
        let mut app = ViewerApp {
            settings: Settings::default(),
            orbit: OrbitCamera::new(glam::Vec3::ZERO, 1.0),
            model: None,
            model_gen: 0,
            loading: None,
            load_error: None,
            path_field: spec.clone(),
            gpu,
            cpu: CpuDrawer::default(),
            backend_note,
            stats: FrameStats::default(),
            fps: Fps {
                times: VecDeque::with_capacity(FPS_WINDOW),
            },
            last: None,
            last_complete: false,
            animate: false,
            export_path: String::new(),
            export_status: None,
            param_error: None,
            export_job: None,
            shots: Shots {
                path: opts.screenshot.clone(),
                frames: opts.frames,
                drawn: 0,
                pending: 0,
                counter: 0,
                final_requested: false,
                tx,
                rx,
                status: None,
            },
            outcome,
        };
        app.open(&cc.egui_ctx, spec);
        Ok(app)
    }

    /// Starts loading a model in the background (the current one stays until it is ready).
    fn open(&mut self, ctx: &egui::Context, spec: String) {
        let c = ctx.clone();
        let gpu = self.gpu.as_ref().map(|g| g.context().clone());
        self.loading = Some(Loading::start(spec, gpu, move || c.request_repaint()));
    }

    /// Takes a finished load: the new model replaces the old one, or the error is shown and
    /// the old one stays.
    fn poll_loading(&mut self, ctx: &egui::Context) {
        let Some(l) = self.loading.as_mut() else {
            return;
        };
        let Some(result) = l.poll() else {
            ctx.request_repaint_after(Duration::from_millis(100));
            return;
        };
        self.loading = None;
        match result {
            Ok(m) => {
                self.orbit = OrbitCamera::new(m.surf.bsphere().center, m.surf.bsphere().radius);
                self.path_field = m.spec.clone();
                if self.export_path.is_empty() {
                    self.export_path = format!("{}.svg", m.name);
                }
                self.load_error = None;
                ctx.send_viewport_cmd(egui::ViewportCommand::Title(format!(
                    "linedraw: {}",
                    m.spec
                )));
                self.model = Some(m);
                self.model_gen += 1;
            }
            Err(e) => {
                if self.shots.frames.is_some() && self.model.is_none() {
                    // Nothing to take a screenshot of: fail the run instead of waiting.
                    self.fail(ctx, ViewerError::Model(e));
                    return;
                }
                self.load_error = Some(e.to_string());
            }
        }
    }

    /// Records a fatal error and closes the window.
    fn fail(&mut self, ctx: &egui::Context, e: ViewerError) {
        let mut o = self.outcome.lock().unwrap();
        if o.is_none() {
            *o = Some(e);
        }
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
    }

    /// Keyboard shortcuts (ignored while a text field has the focus, except F12).
    fn keys(&mut self, ctx: &egui::Context, view_px: (u32, u32)) {
        let typing = ctx.egui_wants_keyboard_input();
        let (mut quit, mut export) = (false, false);
        ctx.input(|i| {
            for e in &i.events {
                if let egui::Event::Key {
                    key,
                    pressed: true,
                    modifiers,
                    ..
                } = e
                {
                    match self.key(*key, *modifiers, typing, view_px) {
                        KeyAction::Quit => quit = true,
                        KeyAction::Export => export = true,
                        KeyAction::Done => {}
                    }
                }
            }
        });
        if export {
            self.start_export(ctx);
        }
        if quit {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }

    /// One key press.
    fn key(
        &mut self,
        key: egui::Key,
        m: egui::Modifiers,
        typing: bool,
        view: (u32, u32),
    ) -> KeyAction {
        use egui::Key;
        if key == Key::F12 {
            self.shots.pending += 1;
            return KeyAction::Done;
        }
        if typing {
            return KeyAction::Done;
        }
        let o = &mut self.orbit;
        let k = ORBIT_RAD_PER_KEY;
        let (w, h) = view;
        let pan = 0.05 * h as f32;
        match key {
            Key::ArrowLeft if m.shift => o.pan(-pan, 0.0, w, h),
            Key::ArrowRight if m.shift => o.pan(pan, 0.0, w, h),
            Key::ArrowUp if m.shift => o.pan(0.0, -pan, w, h),
            Key::ArrowDown if m.shift => o.pan(0.0, pan, w, h),
            Key::ArrowLeft => o.orbit(-k, 0.0),
            Key::ArrowRight => o.orbit(k, 0.0),
            Key::ArrowUp => o.orbit(0.0, -k),
            Key::ArrowDown => o.orbit(0.0, k),
            Key::Plus | Key::Equals | Key::PageUp => o.zoom(1.0),
            Key::Minus | Key::PageDown => o.zoom(-1.0),
            Key::R | Key::Home => o.reset(),
            Key::P => o.ortho ^= true,
            Key::H => self.settings.cycle_hidden(),
            Key::M => self.settings.cycle_shading(),
            Key::L => self.settings.lod ^= true,
            Key::A => self.animate ^= true,
            Key::E => return KeyAction::Export,
            Key::Q | Key::Escape => return KeyAction::Quit,
            _ => {
                if let Some(i) = digit(key)
                    && let Some(&t) = LineType::ALL.get(i)
                {
                    self.settings.toggle(t);
                }
            }
        }
        KeyAction::Done
    }

    /// The side panel.
    fn panel(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        egui::ScrollArea::vertical().show(ui, |ui| {
            ui.heading("linedraw");
            self.model_section(ui, &ctx);
            ui.separator();
            self.figures(ui);
            ui.separator();
            ui.label(egui::RichText::new("View").strong());
            ui.horizontal(|ui| {
                if ui.button("Reset (R)").clicked() {
                    self.orbit.reset();
                }
                ui.selectable_value(&mut self.orbit.ortho, false, "Perspective");
                ui.selectable_value(&mut self.orbit.ortho, true, "Orthographic");
            });
            ui.checkbox(&mut self.animate, "Turn continuously (A)");
            ui.separator();
            self.lines_section(ui);
            ui.separator();
            self.export_section(ui, &ctx);
            ui.separator();
            egui::CollapsingHeader::new("Keys and mouse").show(ui, |ui| {
                ui.label(
                    "Left drag: orbit · right/middle drag: pan · wheel: zoom\n\
                     Arrows: orbit · Shift+arrows: pan · +/−, PgUp/PgDn: zoom\n\
                     R/Home: reset · P: perspective/orthographic · A: turn\n\
                     1–9: first nine line types · H: hidden lines · M: shading\n\
                     L: level of detail · E: export · F12: screenshot · Q/Esc: quit",
                );
            });
        });
    }

    fn model_section(&mut self, ui: &mut egui::Ui, ctx: &egui::Context) {
        match &self.model {
            Some(m) => {
                ui.label(format!(
                    "{}: {} vertices, {} faces",
                    m.spec,
                    m.surf.vertex_count(),
                    m.surf.face_count()
                ));
                ui.label(format!(
                    "loaded in {:.0} ms, prepared in {:.0} ms",
                    m.load_time.as_secs_f64() * 1e3,
                    m.prepare_time.as_secs_f64() * 1e3
                ));
                let backend = match (&self.gpu, &m.gpu) {
                    (Some(g), Some(_)) if self.drawing_on_gpu() => {
                        format!("GPU: {}", g.context().adapter_info.name)
                    }
                    (Some(_), Some(_)) => "CPU (a line type on is not on the GPU path)".into(),
                    _ => "CPU".to_string(),
                };
                ui.label(format!("drawing on the {backend}"));
                if let Some(e) = &m.gpu_error {
                    ui.colored_label(egui::Color32::DARK_RED, format!("GPU refused: {e}"));
                }
            }
            None => {
                ui.label("no model yet");
            }
        }
        if let Some(n) = &self.backend_note {
            ui.colored_label(egui::Color32::DARK_RED, n);
        }
        ui.horizontal(|ui| {
            let r = ui.add(
                egui::TextEdit::singleline(&mut self.path_field)
                    .hint_text("model file or builtin:NAME")
                    .desired_width(180.0),
            );
            let enter = r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            if (ui.button("Open").clicked() || enter) && self.loading.is_none() {
                self.open(ctx, self.path_field.trim().to_string());
            }
        });
        ui.small("or drop a mesh file on the window");
        if let Some(l) = &self.loading {
            ui.spinner();
            ui.add(
                egui::Label::new(format!(
                    "{} ({:.1} s)",
                    l.stage,
                    l.started.elapsed().as_secs_f64()
                ))
                .wrap(),
            );
        }
        if let Some(e) = &self.load_error {
            ui.add(egui::Label::new(egui::RichText::new(e).color(egui::Color32::DARK_RED)).wrap());
        }
    }

    fn figures(&self, ui: &mut egui::Ui) {
        let s = &self.stats;
        let ms = |v: Option<f64>| v.map_or_else(|| "n/a".to_string(), |v| format!("{v:.2} ms"));
        let fps = self
            .fps
            .fps(Instant::now())
            .map_or_else(|| "idle".into(), |f| format!("{f:.1}"));
        // Where the stage times come from (FrameStats::timing_note): GPU timestamps only on
        // a device that can be trusted with them.
        if let Some(note) = s.timing_note() {
            ui.add(egui::Label::new(egui::RichText::new(note).small()).wrap());
        }
        egui::Grid::new("figures").num_columns(2).show(ui, |ui| {
            ui.label("frames/s");
            ui.label(fps);
            ui.end_row();
            for (label, v) in s.stage_rows() {
                ui.label(label);
                ui.label(ms(v));
                ui.end_row();
            }
            ui.label("faces");
            ui.label(
                self.model
                    .as_ref()
                    .map_or(0, |m| m.surf.face_count())
                    .to_string(),
            );
            ui.end_row();
            ui.label("segments");
            ui.label(s.segments.to_string());
            ui.end_row();
        });
    }

    /// Whether the view is drawn on the GPU: a GPU drawer, the model uploaded, and only line
    /// types the GPU extracts ([`GPU_LINE_TYPES`]; the others are drawn on the CPU).
    fn drawing_on_gpu(&self) -> bool {
        self.gpu.is_some()
            && self.model.as_ref().is_some_and(|m| m.gpu.is_some())
            && self
                .settings
                .lines
                .iter()
                .all(|k| GPU_LINE_TYPES.contains(k))
    }

    fn lines_section(&mut self, ui: &mut egui::Ui) {
        ui.label(egui::RichText::new("Lines").strong());
        egui::Grid::new("line types").num_columns(3).show(ui, |ui| {
            for (i, k) in LineType::ALL.into_iter().enumerate() {
                let mut on = self.settings.is_enabled(k);
                let label = if i < 9 {
                    format!("{} ({})", k.long_name(), i + 1)
                } else {
                    k.long_name().to_string()
                };
                if ui.checkbox(&mut on, label).changed() {
                    self.settings.toggle(k);
                }
                let ls = self.settings.line_style_mut(k);
                ui.add(
                    egui::DragValue::new(&mut ls.width_px)
                        .range(0.0..=20.0)
                        .speed(0.05)
                        .suffix(" px"),
                );
                ui.color_edit_button_srgb(&mut ls.color);
                ui.end_row();
            }
        });
        let s = &mut self.settings;
        ui.add(egui::Slider::new(&mut s.sug_thresh, 0.0..=0.2).text("suggestive threshold"));
        ui.add(egui::Slider::new(&mut s.fade, 0.0..=0.2).text("fade"));
        ui.add(egui::Slider::new(&mut s.theta_c, 0.0..=89.0).text("θc (deg)"));
        ui.add(egui::Slider::new(&mut s.td, 0.0..=0.2).text("t_d"));
        ui.checkbox(&mut s.lod, "level of detail by distance (L)");
        if let Some(e) = &self.param_error {
            ui.colored_label(egui::Color32::RED, e);
        }
        egui::CollapsingHeader::new("further line controls").show(ui, |ui| {
            let f = &mut s.features;
            ui.add(egui::Slider::new(&mut f.rv_thresh, 0.0..=1.0).text("ridge/valley threshold"));
            ui.add(egui::Slider::new(&mut f.ar_thresh, 0.0..=1.0).text("apparent-ridge threshold"));
            ui.add(egui::Slider::new(&mut f.ph_thresh, 0.0..=0.5).text("highlight threshold"));
            ui.add(
                egui::Slider::new(&mut f.sh_thresh, 0.0..=0.5)
                    .text("suggestive-highlight threshold"),
            );
            ui.add(egui::Slider::new(&mut f.niso, 1..=MAX_LEVELS).text("isophote levels"));
            ui.add(egui::Slider::new(&mut f.ntopo, 1..=MAX_LEVELS).text("topographic levels"));
            ui.add(egui::Slider::new(&mut f.topo_offset, -1.0..=1.0).text("topographic offset"));
            ui.add(egui::Slider::new(&mut s.crease_angle, 0.0..=180.0).text("crease angle (deg)"));
        });
        egui::ComboBox::from_label("hidden lines (H)")
            .selected_text(hidden_name(s.hidden))
            .show_ui(ui, |ui| {
                for (h, name) in HIDDEN {
                    ui.selectable_value(&mut s.hidden, h, name);
                }
            });
        egui::ComboBox::from_label("shading (M)")
            .selected_text(shading_name(s.shading))
            .show_ui(ui, |ui| {
                for &(sh, name) in SHADINGS {
                    ui.selectable_value(&mut s.shading, sh, name);
                }
            });
        ui.horizontal(|ui| {
            ui.color_edit_button_srgb(&mut s.style.background);
            ui.label("background");
        });
    }

    fn export_section(&mut self, ui: &mut egui::Ui, ctx: &egui::Context) {
        ui.label(egui::RichText::new("Export").strong());
        ui.horizontal(|ui| {
            ui.add(
                egui::TextEdit::singleline(&mut self.export_path)
                    .hint_text("out.svg or out.png")
                    .desired_width(180.0),
            );
            let busy = self.export_job.is_some();
            if ui
                .add_enabled(
                    !busy && self.model.is_some(),
                    egui::Button::new("Export (E)"),
                )
                .clicked()
            {
                self.start_export(ctx);
            }
        });
        if let Some(rx) = &self.export_job {
            match rx.try_recv() {
                Ok(r) => {
                    self.export_status = Some(r);
                    self.export_job = None;
                }
                Err(mpsc::TryRecvError::Empty) => {
                    ui.horizontal(|ui| {
                        ui.spinner();
                        ui.label("exporting");
                    });
                }
                Err(mpsc::TryRecvError::Disconnected) => {
                    self.export_status = Some(Err("the export thread stopped".into()));
                    self.export_job = None;
                }
            }
        }
        match &self.export_status {
            Some(Ok(m)) => {
                ui.label(m);
            }
            Some(Err(e)) => {
                ui.add(
                    egui::Label::new(egui::RichText::new(e).color(egui::Color32::DARK_RED)).wrap(),
                );
            }
            None => {}
        }
        match &self.shots.status {
            Some(Ok(p)) => {
                ui.label(format!("screenshot {}", p.display()));
            }
            Some(Err(e)) => {
                ui.colored_label(egui::Color32::DARK_RED, e);
            }
            None => {}
        }
    }

    /// Exports the current view with the settings of `linedraw render` (exact visibility for
    /// SVG and PDF, the depth buffer for PNG) on a background thread.
    fn start_export(&mut self, ctx: &egui::Context) {
        if self.export_job.is_some() {
            return;
        }
        let Some(m) = &self.model else { return };
        let Some((key, _)) = self.last else { return };
        let path = PathBuf::from(self.export_path.trim());
        let Some(format) = ImageFormat::from_path(&path) else {
            self.export_status = Some(Err(format!("{}: use .svg, .pdf or .png", path.display())));
            return;
        };
        let surf = m.surf.clone();
        let cam = key.camera;
        let s = key.settings;
        let (tx, rx) = mpsc::channel();
        let c = ctx.clone();
        let job = move || {
            let (fp, ep) = (s.field_params(), s.extract_params());
            let view = s.view(&cam, surf.bsphere().center);
            let mut segs = extract_view(&surf, &view, fp, &ep);
            linedraw_gpu::sort_segments(&mut segs);
            let r = export_image(
                &surf,
                &segs,
                &cam,
                &s.draw_options(),
                &VectorSettings::default(),
                format,
            )
            .map_err(|e| e.to_string())
            .and_then(|out| {
                linedraw_core::output::write_atomic(&path, &out.bytes).map_err(|e| e.to_string())
            })
            .map(|()| {
                format!(
                    "wrote {} ({} segments, {}x{})",
                    path.display(),
                    segs.len(),
                    cam.width,
                    cam.height
                )
            });
            let _ = tx.send(r);
            c.request_repaint();
        };
        match std::thread::Builder::new()
            .name("linedraw-export".into())
            .spawn(job)
        {
            Ok(_) => self.export_job = Some(rx),
            Err(e) => self.export_status = Some(Err(format!("cannot start the export: {e}"))),
        }
    }

    /// The central panel: the drawing, with mouse control.
    fn central(&mut self, ui: &mut egui::Ui) {
        let rect = ui.available_rect_before_wrap();
        let ppp = ui.ctx().pixels_per_point();
        let (w, h) = (
            ((rect.width() * ppp).round() as u32).max(1),
            ((rect.height() * ppp).round() as u32).max(1),
        );
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        let d = response.drag_delta() * ppp;
        if response.dragged_by(egui::PointerButton::Primary) {
            self.orbit
                .orbit(d.x * ORBIT_RAD_PER_PX, d.y * ORBIT_RAD_PER_PX);
        } else if response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle)
        {
            self.orbit.pan(d.x, d.y, w, h);
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.orbit.zoom(scroll / 50.0);
            }
        }
        if self.animate {
            self.orbit.orbit(ANIMATE_RAD_PER_FRAME, 0.0);
            ui.ctx().request_repaint();
        }
        let Some(tex) = self.draw_view(ui.ctx(), w, h) else {
            let text = if self.loading.is_some() {
                "preparing the model…"
            } else {
                "no model"
            };
            ui.painter().text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                text,
                egui::FontId::proportional(18.0),
                egui::Color32::GRAY,
            );
            return;
        };
        let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
        ui.painter().image(tex, rect, uv, egui::Color32::WHITE);
    }

    /// Draws the view at `w` x `h` pixels if anything changed; returns the texture to show.
    fn draw_view(&mut self, ctx: &egui::Context, w: u32, h: u32) -> Option<egui::TextureId> {
        let m = self.model.as_mut()?;
        let camera = self.orbit.camera(w, h);
        let key = FrameKey {
            camera,
            settings: self.settings,
            model: self.model_gen,
        };
        let still = self.last.is_some_and(|(k, _)| k == key);
        if still && self.last_complete {
            return self.last.map(|(_, tex)| tex);
        }
        let surf = &m.surf;
        if let Err(e) = self.settings.validate() {
            self.param_error = Some(e.to_string());
            return None;
        }
        self.param_error = None;
        let fp = self.settings.field_params();
        let ep = self.settings.extract_params();
        let view = self.settings.view(&camera, surf.bsphere().center);
        let opts = self.settings.draw_options();
        // Screenshot frames are drawn exactly (waiting for the GPU); see GpuDrawer::draw.
        let exact = self.shots.pending > 0 || self.shots.frames.is_some() || still;
        let gpu_types = self
            .settings
            .lines
            .iter()
            .all(|k| GPU_LINE_TYPES.contains(k))
            // Apparent ridges need the whole mesh in one face range on the GPU.
            && !(self.settings.lines.contains(LineType::ApparentRidge)
                && m.gpu.as_ref().is_some_and(|ex| ex.surface().range_count() > 1));
        let (drawn, complete) = match (&mut self.gpu, &mut m.gpu) {
            (Some(g), Some(ex)) if gpu_types => {
                (g.draw(ex, &camera, &view, fp, &ep, &opts, exact), exact)
            }
            _ => (
                Ok(self.cpu.draw(ctx, surf, &camera, &view, fp, &ep, &opts)),
                true,
            ),
        };
        match drawn {
            Ok((tex, stats)) => {
                self.stats = stats;
                self.fps.tick(Instant::now());
                self.last = Some((key, tex));
                self.last_complete = complete;
                if !complete {
                    // Once the view holds still, draw it again exactly.
                    ctx.request_repaint();
                }
                self.shots.drawn += 1;
                Some(tex)
            }
            Err(e) => {
                // Keep going on the CPU for this model.
                m.gpu_error = Some(e);
                m.gpu = None;
                self.last = None;
                ctx.request_repaint();
                None
            }
        }
    }

    /// Serves screenshot requests once a drawing is up: F12 presses, and `--frames`.
    fn screenshots(&mut self, ctx: &egui::Context) {
        while let Ok(r) = self.shots.rx.try_recv() {
            if let (Err(e), Some(_)) = (&r, self.shots.frames) {
                self.fail(ctx, ViewerError::Screenshot(e.clone()));
            }
            self.shots.status = Some(r);
        }
        if self.last.is_none() {
            // No drawing yet (the first model is still loading): keep frames coming.
            if self.shots.frames.is_some() || self.shots.pending > 0 {
                ctx.request_repaint();
            }
            return;
        }
        let mut requests = Vec::new();
        while self.shots.pending > 0 {
            self.shots.pending -= 1;
            requests.push((self.shots.next_numbered(), false));
        }
        if let Some(n) = self.shots.frames
            && !self.shots.final_requested
        {
            if self.shots.drawn >= n.max(1) && self.loading.is_none() {
                self.shots.final_requested = true;
                let p = self
                    .shots
                    .path
                    .clone()
                    .unwrap_or_else(|| PathBuf::from("linedraw-view.png"));
                requests.push((p, true));
            } else {
                // Keep frames coming: each counts only if it was drawn, so force a draw.
                self.last = None;
                ctx.request_repaint();
            }
        }
        for (path, close) in requests {
            let tx = self.shots.tx.clone();
            let c = ctx.clone();
            ctx.request_screenshot(move |image| {
                let r = save_png(&image, &path).map(|()| path);
                let ok = r.is_ok();
                let _ = tx.send(r);
                if close && ok {
                    c.send_viewport_cmd(egui::ViewportCommand::Close);
                }
                c.request_repaint();
            });
        }
    }
}

/// What a key press leaves to do after the input is read.
enum KeyAction {
    /// Nothing more.
    Done,
    /// Export the current view.
    Export,
    /// Close the window.
    Quit,
}

/// The line type index of a digit key 1–9.
fn digit(key: egui::Key) -> Option<usize> {
    use egui::Key::*;
    [Num1, Num2, Num3, Num4, Num5, Num6, Num7, Num8, Num9]
        .iter()
        .position(|&k| k == key)
}

/// Writes a screenshot as an RGB PNG (atomically).
fn save_png(image: &egui::ColorImage, path: &Path) -> Result<(), String> {
    let [w, h] = image.size;
    let mut rgb = Vec::with_capacity(w * h * 3);
    for p in &image.pixels {
        rgb.extend_from_slice(&[p.r(), p.g(), p.b()]);
    }
    let png = linedraw_core::raster::encode_png(&rgb, w as u32, h as u32);
    linedraw_core::output::write_atomic(path, &png).map_err(|e| format!("screenshot: {e}"))
}

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        self.poll_loading(&ctx);
        let dropped = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .find(|f| !f.path().as_os_str().is_empty())
                .map(|f| f.path().to_path_buf())
        });
        if let Some(p) = dropped {
            self.path_field = p.display().to_string();
            self.open(&ctx, self.path_field.clone());
        }
        let view_px = self
            .last
            .map_or((800, 600), |(k, _)| (k.camera.width, k.camera.height));
        self.keys(&ctx, view_px);
        egui::Panel::right("settings")
            .exact_size(PANEL_WIDTH)
            .resizable(false)
            .show(ui, |ui| self.panel(ui));
        egui::CentralPanel::no_frame().show(ui, |ui| self.central(ui));
        self.screenshots(&ctx);
    }
}
