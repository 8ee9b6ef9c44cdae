//! Drawing the live view into a texture the central panel shows: on the GPU (the window's own
//! wgpu device: extraction, depth pre-pass and lines into an offscreen target, copied on the
//! GPU into a texture registered with egui-wgpu; nothing but the 4-byte segment count and the
//! pass timestamps comes back) or on the CPU (fields, extraction and raster on every core,
//! uploaded as an egui texture).

use eframe::egui;
use eframe::egui_wgpu;
use linedraw_core::extract::{ExtractParams, Extractor};
use linedraw_core::raster::{DrawOptions, SurfaceRef, render_rgb};
use linedraw_core::view::{FieldParams, ViewFields};
use linedraw_core::{Camera, Segment, Surface, View};
use linedraw_gpu::render::GpuRenderer;
use linedraw_gpu::{GpuContext, GpuError, GpuExtractor};
use std::sync::Arc;
use std::time::Instant;

/// Where a frame's per-stage times come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TimingSource {
    /// Drawn on the CPU: every stage timed by CPU timers.
    #[default]
    Cpu,
    /// Drawn on a GPU whose timestamps are trusted
    /// ([`GpuContext::timestamps_trusted`]): per-pass GPU times from timestamp queries.
    GpuTimestamps,
    /// Drawn on a GPU whose timestamps are not trusted (a software device such as lavapipe):
    /// CPU-side wall times of the GPU work, from submission until the device is idle.
    GpuWallClock,
}

impl TimingSource {
    /// The source for a frame drawn on a GPU whose timestamps are `trusted` or not.
    pub fn for_gpu(trusted: bool) -> TimingSource {
        if trusted {
            TimingSource::GpuTimestamps
        } else {
            TimingSource::GpuWallClock
        }
    }
}

/// Figures of the last drawn frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameStats {
    /// Where the stage times below come from.
    pub timing: TimingSource,
    /// Per-vertex fields, milliseconds (CPU timers, or GPU timestamps where trusted).
    pub fields_ms: Option<f64>,
    /// Per-face extraction, milliseconds (CPU timers, or GPU timestamps where trusted).
    pub extract_ms: Option<f64>,
    /// GPU render pass 1 (the mesh into the depth buffer), milliseconds, from trusted
    /// timestamps.
    pub depth_ms: Option<f64>,
    /// GPU render pass 2 (the lines), milliseconds, from trusted timestamps.
    pub lines_ms: Option<f64>,
    /// [`TimingSource::GpuWallClock`]: the fields and extraction passes of the frame's view
    /// run alone, CPU-side wall milliseconds from submission until the device is idle.
    pub compute_wall_ms: Option<f64>,
    /// [`TimingSource::GpuWallClock`]: the whole frame (all four passes and the display copy),
    /// CPU-side wall milliseconds from recording until the device is idle.
    pub frame_wall_ms: Option<f64>,
    /// Drawing: the CPU raster, or on the GPU the CPU time recording and submitting every
    /// pass (plus waiting for them on screenshot frames, which check the segment counts).
    pub draw_ms: f64,
    /// Uploading the CPU image to its texture, milliseconds (0 on the GPU).
    pub upload_ms: f64,
    /// Segments extracted (on the GPU between screenshots: at the latest counter read-back,
    /// a frame or two old).
    pub segments: u64,
}

impl FrameStats {
    /// A line the panel shows above the stage times, saying where they come from when that
    /// is not what the row names suggest; `None` for CPU drawing and trusted GPU timestamps.
    pub fn timing_note(&self) -> Option<&'static str> {
        match self.timing {
            TimingSource::GpuWallClock => {
                Some("CPU-side wall times: GPU timestamps untrusted on a software device")
            }
            TimingSource::Cpu | TimingSource::GpuTimestamps => None,
        }
    }

    /// The per-stage rows of the panel, in order: label and milliseconds (`None`: not
    /// measured yet, or not available on this device).
    pub fn stage_rows(&self) -> Vec<(&'static str, Option<f64>)> {
        match self.timing {
            TimingSource::Cpu => vec![
                ("fields", self.fields_ms),
                ("extraction", self.extract_ms),
                ("raster", Some(self.draw_ms)),
                ("texture upload", Some(self.upload_ms)),
            ],
            TimingSource::GpuTimestamps => vec![
                ("fields", self.fields_ms),
                ("extraction", self.extract_ms),
                ("depth pass", self.depth_ms),
                ("line pass", self.lines_ms),
                ("record + submit", Some(self.draw_ms)),
            ],
            TimingSource::GpuWallClock => vec![
                ("fields + extraction", self.compute_wall_ms),
                ("whole frame", self.frame_wall_ms),
                ("record + submit", Some(self.draw_ms)),
            ],
        }
    }
}

/// The timings a GPU drawer read last (they are read every [`TIMING_EVERY`] frames).
#[derive(Clone, Copy, Debug, Default)]
struct GpuTimes {
    fields: Option<f64>,
    extract: Option<f64>,
    depth: Option<f64>,
    lines: Option<f64>,
    compute_wall: Option<f64>,
    frame_wall: Option<f64>,
}

/// The GPU drawer: an offscreen renderer of the view's size and the display texture.
pub struct GpuDrawer {
    ctx: GpuContext,
    egui_renderer: Arc<egui::mutex::RwLock<egui_wgpu::Renderer>>,
    renderer: Option<GpuRenderer>,
    display: Option<Display>,
    /// Frames drawn.
    frames: u64,
    /// The last timings read.
    timings: GpuTimes,
}

/// Interactive frames read the GPU pass times (which waits for the frame) once per this many.
pub const TIMING_EVERY: u64 = 10;

/// Milliseconds of a duration.
fn ms(d: std::time::Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// The texture egui samples, and its id.
struct Display {
    texture: wgpu::Texture,
    id: egui::TextureId,
}

impl GpuDrawer {
    /// A drawer on `ctx` (the window's device), registering its textures with `egui_renderer`.
    pub fn new(
        ctx: GpuContext,
        egui_renderer: Arc<egui::mutex::RwLock<egui_wgpu::Renderer>>,
    ) -> GpuDrawer {
        GpuDrawer {
            ctx,
            egui_renderer,
            renderer: None,
            display: None,
            frames: 0,
            timings: GpuTimes::default(),
        }
    }

    /// The device context.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// Draws one view of `ex`'s surface; returns the texture to show and the figures. The
    /// offscreen target and the display texture are created again only when the size changes.
    ///
    /// Interactive frames (`exact` false) never wait for the GPU: a segment buffer the view
    /// overflowed grows a frame or two later ([`GpuExtractor::after_submit`]), the segment
    /// count is the latest one read back, and the pass times are read every
    /// [`TIMING_EVERY`] frames. An `exact` frame (one a screenshot is taken of) waits: it grows
    /// overflowed buffers and draws again at once, so that no segment is missing, and reads the
    /// count and the timings of this very frame.
    ///
    /// The pass times are the GPU's timestamps where [`GpuContext::timestamps_trusted`];
    /// otherwise ([`TimingSource::GpuWallClock`]) the frames that read them wait for the
    /// device (the whole frame's wall time) and then run the view's compute passes once more
    /// alone, waited for (their wall time).
    #[allow(clippy::too_many_arguments)]
    pub fn draw(
        &mut self,
        ex: &mut GpuExtractor,
        cam: &Camera,
        view: &View,
        fp: FieldParams,
        ep: &ExtractParams,
        opts: &DrawOptions,
        exact: bool,
    ) -> Result<(egui::TextureId, FrameStats), GpuError> {
        let (w, h) = (cam.width, cam.height);
        if self
            .renderer
            .as_ref()
            .is_none_or(|r| (r.width(), r.height()) != (w, h))
        {
            self.renderer = None;
            self.renderer = Some(GpuRenderer::new(&self.ctx, w, h)?);
            self.resize_display(w, h);
        }
        let (Some(r), Some(d)) = (self.renderer.as_mut(), self.display.as_ref()) else {
            unreachable!("both are made above");
        };
        let t0 = Instant::now();
        r.draw(ex, cam, view, fp, ep, opts)?;
        // An exact frame waits for its counters once (and once more after a redraw).
        if exact && ex.ensure_capacity()? {
            r.draw(ex, cam, view, fp, ep, opts)?;
            ex.ensure_capacity()?;
        }
        let dev = &self.ctx.device;
        let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("viewer display copy"),
        });
        enc.copy_texture_to_texture(
            r.color_texture().as_image_copy(),
            d.texture.as_image_copy(),
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        self.ctx.queue.submit([enc.finish()]);
        let draw_ms = ms(t0.elapsed());
        self.frames += 1;
        let segments = ex.last_segment_count();
        let timing = TimingSource::for_gpu(self.ctx.timestamps_trusted());
        if exact || self.frames % TIMING_EVERY == 1 {
            self.timings = match timing {
                TimingSource::GpuWallClock => {
                    // Waits for this frame, then times the compute passes alone.
                    self.ctx.wait()?;
                    let frame_wall = ms(t0.elapsed());
                    let t1 = Instant::now();
                    ex.run(view, fp, ep)?;
                    self.ctx.wait()?;
                    GpuTimes {
                        compute_wall: Some(ms(t1.elapsed())),
                        frame_wall: Some(frame_wall),
                        ..GpuTimes::default()
                    }
                }
                _ => {
                    // Waits for this frame.
                    let t = ex.pass_timings()?;
                    let rt = r.pass_timings()?;
                    GpuTimes {
                        fields: t.map(|t| ms(t.fields)),
                        extract: t.map(|t| ms(t.extract)),
                        depth: rt.map(|t| ms(t.depth)),
                        lines: rt.map(|t| ms(t.lines)),
                        ..GpuTimes::default()
                    }
                }
            };
        }
        let t = self.timings;
        Ok((
            d.id,
            FrameStats {
                timing,
                fields_ms: t.fields,
                extract_ms: t.extract,
                depth_ms: t.depth,
                lines_ms: t.lines,
                compute_wall_ms: t.compute_wall,
                frame_wall_ms: t.frame_wall,
                draw_ms,
                upload_ms: 0.0,
                segments,
            },
        ))
    }

    /// (Re)creates the display texture at `w` x `h` and points its egui id at it.
    fn resize_display(&mut self, w: u32, h: u32) {
        let texture = self.ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("viewer display"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8Unorm,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        let mut er = self.egui_renderer.write();
        let id = match &self.display {
            Some(d) => {
                er.update_egui_texture_from_wgpu_texture(
                    &self.ctx.device,
                    &view,
                    wgpu::FilterMode::Nearest,
                    d.id,
                );
                d.id
            }
            None => er.register_native_texture(&self.ctx.device, &view, wgpu::FilterMode::Nearest),
        };
        self.display = Some(Display { texture, id });
    }
}

impl Drop for GpuDrawer {
    fn drop(&mut self) {
        if let Some(d) = &self.display {
            self.egui_renderer.write().free_texture(&d.id);
        }
    }
}

/// The CPU drawer: buffers reused from frame to frame and the texture.
#[derive(Default)]
pub struct CpuDrawer {
    fields: ViewFields,
    extractor: Extractor,
    segs: Vec<Segment>,
    texture: Option<egui::TextureHandle>,
}

impl CpuDrawer {
    /// Draws one view of `surf` into the texture; returns its id and the figures.
    #[allow(clippy::too_many_arguments)]
    pub fn draw(
        &mut self,
        ctx: &egui::Context,
        surf: &Surface,
        cam: &Camera,
        view: &View,
        fp: FieldParams,
        ep: &ExtractParams,
        opts: &DrawOptions,
    ) -> (egui::TextureId, FrameStats) {
        let t0 = Instant::now();
        self.fields.compute(surf, view, fp);
        let t1 = Instant::now();
        self.extractor
            .extract_all(surf, &self.fields, ep, &mut self.segs);
        let t2 = Instant::now();
        let sref = SurfaceRef::of(surf);
        let rgb = render_rgb(&sref, &self.segs, cam, opts);
        let t3 = Instant::now();
        let (w, h) = linedraw_core::raster::image_size(cam);
        let image = egui::ColorImage::from_rgb([w as usize, h as usize], &rgb);
        let options = egui::TextureOptions::NEAREST;
        let id = match &mut self.texture {
            Some(t) => {
                t.set(image, options);
                t.id()
            }
            None => {
                let t = ctx.load_texture("linedraw view", image, options);
                let id = t.id();
                self.texture = Some(t);
                id
            }
        };
        (
            id,
            FrameStats {
                timing: TimingSource::Cpu,
                fields_ms: Some(ms(t1 - t0)),
                extract_ms: Some(ms(t2 - t1)),
                draw_ms: ms(t3 - t2),
                upload_ms: ms(t3.elapsed()),
                segments: self.segs.len() as u64,
                ..FrameStats::default()
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::{FrameStats, TimingSource};

    fn labels(s: &FrameStats) -> Vec<&'static str> {
        s.stage_rows().into_iter().map(|(l, _)| l).collect()
    }

    #[test]
    fn a_software_device_shows_cpu_side_times_labelled_as_such() {
        // lavapipe is a `Cpu` adapter: its timestamps are not shown.
        let lavapipe = linedraw_gpu::timestamps_trusted_on(wgpu::DeviceType::Cpu);
        assert_eq!(TimingSource::for_gpu(lavapipe), TimingSource::GpuWallClock);
        let hw = linedraw_gpu::timestamps_trusted_on(wgpu::DeviceType::DiscreteGpu);
        assert_eq!(TimingSource::for_gpu(hw), TimingSource::GpuTimestamps);

        let s = FrameStats {
            timing: TimingSource::GpuWallClock,
            // Untrusted timestamps never reach these rows even if set.
            fields_ms: Some(0.02),
            extract_ms: Some(0.10),
            compute_wall_ms: Some(140.0),
            frame_wall_ms: Some(520.0),
            draw_ms: 1.5,
            ..FrameStats::default()
        };
        let note = s.timing_note().expect("a note on a software device");
        assert!(
            note.contains("CPU-side") && note.contains("untrusted"),
            "{note}"
        );
        assert_eq!(
            s.stage_rows(),
            vec![
                ("fields + extraction", Some(140.0)),
                ("whole frame", Some(520.0)),
                ("record + submit", Some(1.5)),
            ]
        );
    }

    #[test]
    fn trusted_timestamps_and_cpu_drawing_show_their_own_rows_without_a_note() {
        let gpu = FrameStats {
            timing: TimingSource::GpuTimestamps,
            fields_ms: Some(0.5),
            depth_ms: Some(2.0),
            ..FrameStats::default()
        };
        assert_eq!(gpu.timing_note(), None);
        assert_eq!(
            labels(&gpu),
            [
                "fields",
                "extraction",
                "depth pass",
                "line pass",
                "record + submit"
            ]
        );
        assert_eq!(gpu.stage_rows()[0].1, Some(0.5));
        assert_eq!(gpu.stage_rows()[2].1, Some(2.0));
        let cpu = FrameStats {
            upload_ms: 3.0,
            ..FrameStats::default()
        };
        assert_eq!(cpu.timing, TimingSource::Cpu);
        assert_eq!(cpu.timing_note(), None);
        assert_eq!(
            labels(&cpu),
            ["fields", "extraction", "raster", "texture upload"]
        );
        assert_eq!(cpu.stage_rows()[3].1, Some(3.0));
    }
}
