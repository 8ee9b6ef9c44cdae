//! linedraw-viewer: the interactive viewer of linedraw (`linedraw view`). An eframe window
//! with the wgpu renderer shows the live line drawing of a mesh, drawn on the window's own
//! wgpu device by [`linedraw_gpu`] (per-view fields and extraction in compute shaders, the
//! depth pre-pass and the lines into an offscreen texture that egui samples; the mesh stays
//! on the GPU between frames), or by [`linedraw_core`] on the CPU with `--backend cpu` or
//! where the device cannot run compute shaders.
//!
//! Mouse: left drag orbits, right or middle drag pans, the wheel zooms. Keys: arrows orbit,
//! Shift+arrows pan, `+`/`-` zoom, `R` resets, `P` toggles perspective/orthographic, `1`–`9`
//! toggle the line types in [`linedraw_core::LineType::ALL`] order, `H` cycles hidden lines,
//! `M` cycles shading, `L` toggles level of detail, `A` turns the model continuously, `E`
//! exports the view, `F12` saves a screenshot, `Q`/`Esc` quits.
//!
//! Screenshots are deterministic for tests: with [`ViewerOptions::frames`] the viewer saves
//! [`ViewerOptions::screenshot`] after that many frames drawn with the model loaded and exits;
//! each F12 saves the next frame drawn after every key before it was handled (and after the
//! model is ready) to the screenshot path's stem plus `-1`, `-2`, ….

#![warn(missing_docs)]

mod app;
pub mod draw;
pub mod loader;
pub mod orbit;
pub mod settings;

pub use app::numbered_path;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// Where the per-view work runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Backend {
    /// The window's GPU when it can run compute shaders, else the CPU (with a notice).
    #[default]
    Auto,
    /// The window's GPU; an error where it cannot.
    Gpu,
    /// Every CPU core; the window still presents through wgpu.
    Cpu,
}

/// How to start the viewer.
#[derive(Clone, Debug, Default)]
pub struct ViewerOptions {
    /// Mesh file or `builtin:NAME` (default [`linedraw_core::io::DEFAULT_MODEL`], the swirl).
    pub model: Option<String>,
    /// Where the per-view work runs.
    pub backend: Backend,
    /// Screenshot file: of `frames` mode, and the base name of F12's numbered screenshots.
    pub screenshot: Option<PathBuf>,
    /// Save the screenshot after this many drawn frames, then exit.
    pub frames: Option<u32>,
    /// Window size in points (default 1280 x 800).
    pub size: Option<(u32, u32)>,
}

/// Why the viewer could not run.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    /// Neither `DISPLAY` nor `WAYLAND_DISPLAY` is set.
    #[error("no display: set DISPLAY (X11) or WAYLAND_DISPLAY, or run under Xvfb")]
    NoDisplay,
    /// The window or its wgpu renderer could not start (no display connection, no adapter).
    #[error("cannot open the window: {0}")]
    Window(String),
    /// `--backend gpu` and the window's device cannot run the GPU path.
    #[error("--backend gpu: {0}")]
    NoGpu(String),
    /// The model could not be opened (in screenshot mode, where nothing else can be shown).
    #[error(transparent)]
    Model(#[from] loader::ModelError),
    /// A screenshot could not be saved.
    #[error("{0}")]
    Screenshot(String),
}

/// Opens the window and runs until it is closed (or, with [`ViewerOptions::frames`], until the
/// screenshot is saved).
pub fn run(opts: ViewerOptions) -> Result<(), ViewerError> {
    if cfg!(all(unix, not(target_os = "macos")))
        && std::env::var_os("DISPLAY").is_none_or(|v| v.is_empty())
        && std::env::var_os("WAYLAND_DISPLAY").is_none_or(|v| v.is_empty())
    {
        return Err(ViewerError::NoDisplay);
    }
    let (w, h) = opts.size.unwrap_or((1280, 800));
    let mut native = eframe::NativeOptions {
        viewport: eframe::egui::ViewportBuilder::default()
            .with_title("linedraw")
            .with_app_id("linedraw")
            .with_inner_size([w as f32, h as f32])
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    native.wgpu_options.wgpu_setup = wgpu_setup();
    let outcome: app::Outcome = Arc::new(Mutex::new(None));
    let o = outcome.clone();
    let result = eframe::run_native(
        "linedraw",
        native,
        Box::new(move |cc| {
            app::ViewerApp::new(cc, &opts, o)
                .map(|a| Box::new(a) as Box<dyn eframe::App>)
                .map_err(|e| Box::new(e) as Box<dyn std::error::Error + Send + Sync>)
        }),
    );
    if let Some(e) = outcome.lock().unwrap().take() {
        return Err(e);
    }
    result.map_err(|e| match e {
        eframe::Error::AppCreation(inner) => match inner.downcast::<ViewerError>() {
            Ok(v) => *v,
            Err(other) => ViewerError::Window(other.to_string()),
        },
        e => ViewerError::Window(e.to_string()),
    })
}

/// eframe's device request, asking for the adapter's own limits (big meshes need large
/// storage buffers) and timestamp queries where the adapter has them (per-pass timings).
fn wgpu_setup() -> eframe::egui_wgpu::WgpuSetup {
    let mut create = eframe::egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    create.device_descriptor = Arc::new(|adapter: &wgpu::Adapter| wgpu::DeviceDescriptor {
        label: Some("linedraw viewer"),
        required_features: adapter.features() & wgpu::Features::TIMESTAMP_QUERY,
        required_limits: adapter.limits(),
        ..Default::default()
    });
    eframe::egui_wgpu::WgpuSetup::CreateNew(create)
}
