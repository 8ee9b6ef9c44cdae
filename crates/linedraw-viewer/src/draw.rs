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

/// Figures of the last drawn frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameStats {
    /// Per-vertex fields, milliseconds (GPU: from timestamp queries, where the device has
    /// them).
    pub fields_ms: Option<f64>,
    /// Per-face extraction, milliseconds.
    pub extract_ms: Option<f64>,
    /// GPU render pass 1 (the mesh into the depth buffer), milliseconds, from timestamps.
    pub depth_ms: Option<f64>,
    /// GPU render pass 2 (the lines), milliseconds, from timestamps.
    pub lines_ms: Option<f64>,
    /// Drawing: the CPU raster, or on the GPU the CPU time recording and submitting every
    /// pass (plus waiting for them on frames that read timestamps or are screenshots).
    pub draw_ms: f64,
    /// Uploading the CPU image to its texture, milliseconds (0 on the GPU).
    pub upload_ms: f64,
    /// Segments extracted (on the GPU between screenshots: at the latest counter read-back,
    /// a frame or two old).
    pub segments: u64,
}

/// The GPU drawer: an offscreen renderer of the view's size and the display texture.
pub struct GpuDrawer {
    ctx: GpuContext,
    egui_renderer: Arc<egui::mutex::RwLock<egui_wgpu::Renderer>>,
    renderer: Option<GpuRenderer>,
    display: Option<Display>,
    /// Frames drawn.
    frames: u64,
    /// The last timestamps read: fields, extraction, depth pass, line pass (ms).
    timings: (Option<f64>, Option<f64>, Option<f64>, Option<f64>),
}

/// Interactive frames read the GPU timestamps (which waits for the frame) once per this many.
pub const TIMING_EVERY: u64 = 10;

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
            timings: (None, None, None, None),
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
    /// count is the latest one read back, and the pass timestamps are read every
    /// [`TIMING_EVERY`] frames. An `exact` frame (one a screenshot is taken of) waits: it grows
    /// overflowed buffers and draws again at once, so that no segment is missing, and reads the
    /// count and the timings of this very frame.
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
        self.frames += 1;
        let segments = ex.last_segment_count();
        let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
        if exact || self.frames % TIMING_EVERY == 1 {
            // Waits for this frame.
            let t = ex.pass_timings()?;
            let rt = r.pass_timings()?;
            self.timings = (
                t.map(|t| ms(t.fields)),
                t.map(|t| ms(t.extract)),
                rt.map(|t| ms(t.depth)),
                rt.map(|t| ms(t.lines)),
            );
        }
        let draw_ms = t0.elapsed().as_secs_f64() * 1e3;
        let (fields_ms, extract_ms, depth_ms, lines_ms) = self.timings;
        Ok((
            d.id,
            FrameStats {
                fields_ms,
                extract_ms,
                depth_ms,
                lines_ms,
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
        let sref = SurfaceRef {
            positions: &surf.positions,
            normals: &surf.normals,
            faces: &surf.faces,
        };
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
        let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
        (
            id,
            FrameStats {
                fields_ms: Some(ms(t0, t1)),
                extract_ms: Some(ms(t1, t2)),
                depth_ms: None,
                lines_ms: None,
                draw_ms: ms(t2, t3),
                upload_ms: ms(t3, Instant::now()),
                segments: self.segs.len() as u64,
            },
        )
    }
}
