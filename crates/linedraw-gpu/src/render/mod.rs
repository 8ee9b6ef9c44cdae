//! The paper's two render passes on the GPU (Zhao et al. 2009, §3.2), drawing straight from
//! the buffers [`GpuExtractor::run`] fills, with no read-back but the final image:
//!
//! 1. the mesh into a depth buffer (vertex pulling from [`crate::GpuSurface`]'s storage
//!    buffers), pushed back by a slope-scaled depth bias so that lines on the surface pass the
//!    depth test, optionally shaded;
//! 2. the segments as instanced screen-space quads with round caps and anti-aliased coverage,
//!    depth-tested against pass 1, blended over; the instance count comes from the
//!    extraction's append counter through a one-thread compute pass writing the indirect draw
//!    arguments.
//!
//! The projection is [`linedraw_core::view::camera::Projector::project`] (pixels, origin top-left,
//! y down) and the line coverage is the CPU rasteriser's (`linedraw_core::raster`), so the
//! images match [`linedraw_core::raster::render_rgb`] up to rasterisation details.
//!
//! Depth is reversed (1 near, 0 far): `near / depth` with `near` =
//! [`linedraw_core::raster::NEAR_DEPTH`] for perspective cameras (infinite far plane, the
//! relative precision of f32 everywhere), `1 - depth / (4 · eye-target distance)` for
//! orthographic ones (points further than that are clipped).
//!
//! ```no_run
//! use linedraw_core::raster::DrawOptions;
//! use linedraw_core::{Camera, ExtractParams, FieldParams, Light, Surface, View, mesh::shapes};
//! use linedraw_gpu::render::GpuRenderer;
//! use linedraw_gpu::{GpuContext, GpuExtractor, GpuSurface};
//!
//! let surf = Surface::prepare(shapes::icosphere(1.0, 4));
//! let ctx = GpuContext::new()?;
//! let mut ex = GpuExtractor::new(&ctx, GpuSurface::upload(&ctx, &surf)?)?;
//! let camera = Camera::rtsc_default(glam::Vec3::ZERO, 1.0, 640, 480);
//! let view = View::from_camera(&camera, glam::Vec3::ZERO, Light::HEADLIGHT);
//! let mut r = GpuRenderer::new(&ctx, 640, 480)?;
//! let rgb = r.render(
//!     &mut ex,
//!     &camera,
//!     &view,
//!     FieldParams::default(),
//!     &ExtractParams::default(),
//!     &DrawOptions::default(),
//! )?;
//! assert_eq!(rgb.len(), 640 * 480 * 3);
//! # Ok::<(), linedraw_gpu::GpuError>(())
//! ```

use crate::pipelines::bind_buffers;
use crate::timestamps::Timestamps;
use crate::{GpuContext, GpuError, GpuExtractor};
use linedraw_core::lines::LineType;
use linedraw_core::raster::{DrawOptions, HiddenLines, Shading};
use linedraw_core::view::camera::Camera;
use linedraw_core::{ExtractParams, FieldParams, View};
use std::time::Duration;

mod pipelines;
mod uniform;

use pipelines::{
    COLOR_FORMAT, DEFAULT_SLOPE, DEPTH_FORMAT, layout, line_pipelines, mesh_pipelines,
};
use uniform::{ViewUniform, view_uniform};

pub use crate::shaders::{ARGS_WGSL, DEPTH_WGSL, LINES_WGSL};

/// Line types the render uniform has a style slot for (`LineType as usize` indexes it).
pub const MAX_LINE_TYPES: usize = 32;
const _: () = assert!(LineType::COUNT <= MAX_LINE_TYPES);

/// How [`GpuRenderer::render`] draws: the CPU path's options, with the same meaning (hidden
/// lines none, dashed or shown at [`linedraw_core::raster::Style::hidden_opacity`]; shading
/// none, gray, toon or Gooch); `depth_bias` is the slope-scale factor of pass 1's depth bias
/// (plus its relative `units` term, as on the CPU).
///
/// Dashes: the CPU measures the 4 px dash / 4 px gap pattern along chains of hidden pieces;
/// the GPU draws segments one by one without chains, so its pattern runs along each
/// segment's major screen axis (x for segments closer to horizontal, else y), which keeps the
/// phase continuous from one segment to the next along a line: dashes 4 to 5.7 px long
/// measured along the line, with gaps alike.
pub type RenderOptions = DrawOptions;

/// GPU time of the render passes of the last [`GpuRenderer::draw`], from timestamp queries.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RenderTimings {
    /// Pass 1: the mesh into the depth buffer (shaded if asked).
    pub depth: Duration,
    /// Pass 2: the segments (hidden, then visible).
    pub lines: Duration,
}

/// Bind groups of one surface's face ranges, kept while its buffers stay the same.
#[derive(Debug)]
struct SurfaceBinds {
    surface: u64,
    generation: u64,
    mesh: Vec<wgpu::BindGroup>,
    lines: Vec<wgpu::BindGroup>,
}

/// The render passes for images of one size: colour and depth targets, pipelines, uniforms
/// and the read-back buffer, all created once; bind groups are made once per surface (and
/// again when a segment buffer grows).
#[derive(Debug)]
pub struct GpuRenderer {
    ctx: GpuContext,
    width: u32,
    height: u32,
    color_view: wgpu::TextureView,
    color: wgpu::Texture,
    depth_view: wgpu::TextureView,
    depth_mod: wgpu::ShaderModule,
    mesh_layout: wgpu::BindGroupLayout,
    lines_layout: wgpu::BindGroupLayout,
    mesh_pipeline_layout: wgpu::PipelineLayout,
    mesh_slope: f32,
    mesh_depth: wgpu::RenderPipeline,
    mesh_shade: wgpu::RenderPipeline,
    /// Blending over, and by minimum (see [`GpuRenderer::render`]).
    lines_visible: [wgpu::RenderPipeline; 2],
    lines_hidden: [wgpu::RenderPipeline; 2],
    view_uniform: wgpu::Buffer,
    readback: wgpu::Buffer,
    padded_row: u32,
    binds: Option<SurfaceBinds>,
    timestamps: Option<Timestamps>,
}

impl GpuRenderer {
    /// Creates the targets (RGBA8 colour, Depth32Float depth, `width` x `height`, each
    /// clamped to at least 1) and pipelines on `ctx`'s device. Fails with
    /// [`GpuError::TooLarge`] beyond the device's texture size limit.
    pub fn new(ctx: &GpuContext, width: u32, height: u32) -> Result<GpuRenderer, GpuError> {
        let (width, height) = (width.max(1), height.max(1));
        let dev = &ctx.device;
        let max = dev.limits().max_texture_dimension_2d;
        if width.max(height) > max {
            return Err(GpuError::TooLarge {
                what: "the render target",
                bytes: width.max(height) as u64,
                limit: max as u64,
            });
        }
        let padded_row = (4 * width).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        ctx.scoped(|| {
            let size = wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            };
            let texture = |label: &str, format, usage| {
                dev.create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size,
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage,
                    view_formats: &[],
                })
            };
            let color = texture(
                "linedraw colour",
                COLOR_FORMAT,
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            );
            let depth = texture(
                "linedraw depth",
                DEPTH_FORMAT,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            );
            let module = |label: &str, src: &str| {
                dev.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(label),
                    source: wgpu::ShaderSource::Wgsl(src.into()),
                })
            };
            let depth_mod = module("depth", DEPTH_WGSL);
            let lines_mod = module("lines", LINES_WGSL);
            let mesh_layout = layout(dev, "mesh", 3);
            let lines_layout = layout(dev, "lines", 1);
            let pipeline_layout = |l: &wgpu::BindGroupLayout| {
                dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: None,
                    bind_group_layouts: &[Some(l)],
                    immediate_size: 0,
                })
            };
            let mesh_pipeline_layout = pipeline_layout(&mesh_layout);
            let lines_pipeline_layout = pipeline_layout(&lines_layout);
            let (mesh_depth, mesh_shade) =
                mesh_pipelines(dev, &depth_mod, &mesh_pipeline_layout, DEFAULT_SLOPE);
            let (lines_visible, lines_hidden) =
                line_pipelines(dev, &lines_mod, &lines_pipeline_layout);
            let buffer = |label: &str, size: u64, usage| {
                dev.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size,
                    usage,
                    mapped_at_creation: false,
                })
            };
            GpuRenderer {
                ctx: ctx.clone(),
                width,
                height,
                color_view: color.create_view(&Default::default()),
                color,
                depth_view: depth.create_view(&Default::default()),
                depth_mod,
                mesh_layout,
                lines_layout,
                mesh_pipeline_layout,
                mesh_slope: DEFAULT_SLOPE,
                mesh_depth,
                mesh_shade,
                lines_visible,
                lines_hidden,
                view_uniform: buffer(
                    "render view",
                    std::mem::size_of::<ViewUniform>() as u64,
                    wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                ),
                readback: buffer(
                    "image read-back",
                    padded_row as u64 * height as u64,
                    wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                ),
                padded_row,
                binds: None,
                timestamps: Timestamps::new(ctx),
            }
        })
    }

    /// Image width, pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Image height, pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The colour target [`Self::draw`] renders into (RGBA8 unorm, `COPY_SRC` and
    /// `RENDER_ATTACHMENT`), for copying the image elsewhere on the GPU, e.g. into a
    /// window's texture, without a read-back.
    pub fn color_texture(&self) -> &wgpu::Texture {
        &self.color
    }

    /// Renders one view: runs `ex`'s fields and extraction passes for the camera, draws the
    /// mesh into the depth buffer (pass 1) and each face range's segments over it by an
    /// indirect draw (pass 2), and reads back the image: RGB8, rows from the top,
    /// `3 · width · height` bytes. When a segment buffer was too small for the view it grows
    /// and the view is drawn again, so no line is missing.
    ///
    /// Lines are blended "over" in general. Without shading, when every line colour is no
    /// lighter than the background in any channel (the default style), each fragment instead
    /// writes its colour over the background and the pass keeps the per-channel minimum: the
    /// CPU path's maximum coverage per pixel, so that the overlapping caps of chained segments
    /// do not darken their joints.
    ///
    /// The camera's size must be the renderer's ([`GpuError::SizeMismatch`] otherwise).
    pub fn render(
        &mut self,
        ex: &mut GpuExtractor,
        camera: &Camera,
        view: &View,
        fields: FieldParams,
        params: &ExtractParams,
        opts: &RenderOptions,
    ) -> Result<Vec<u8>, GpuError> {
        self.draw(ex, camera, view, fields, params, opts)?;
        if ex.ensure_capacity()? {
            self.draw(ex, camera, view, fields, params, opts)?;
        }
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("image read-back"),
            });
        enc.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.color,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d {
                width: self.width,
                height: self.height,
                depth_or_array_layers: 1,
            },
        );
        self.ctx.queue.submit([enc.finish()]);
        let bytes = self.padded_row as u64 * self.height as u64;
        let raw = self.ctx.read_buffer(&self.readback, bytes)?;
        let (w, row) = (self.width as usize, self.padded_row as usize);
        let mut out = Vec::with_capacity(w * self.height as usize * 3);
        for r in raw.chunks_exact(row) {
            for px in r[..4 * w].chunks_exact(4) {
                out.extend_from_slice(&px[..3]);
            }
        }
        Ok(out)
    }

    /// Records and submits one frame into the renderer's colour target: `ex`'s fields and
    /// extraction passes, pass 1 and pass 2, with no read-back and no wait (the interactive
    /// path). Segment buffers a view overflowed grow a frame or two later without any wait
    /// ([`GpuExtractor::after_submit`]); [`GpuExtractor::ensure_capacity`] checks at once, at
    /// the cost of waiting for the frame.
    pub fn draw(
        &mut self,
        ex: &mut GpuExtractor,
        camera: &Camera,
        view: &View,
        fields: FieldParams,
        params: &ExtractParams,
        opts: &RenderOptions,
    ) -> Result<(), GpuError> {
        self.ctx.check()?;
        let (cw, ch) = linedraw_core::raster::image_size(camera);
        if (cw, ch) != (self.width, self.height) {
            return Err(GpuError::SizeMismatch {
                camera: (cw, ch),
                renderer: (self.width, self.height),
            });
        }
        let slope = opts.depth_bias.max(0.0);
        if slope != self.mesh_slope {
            let dev = &self.ctx.device;
            let (d, s) = self.ctx.scoped(|| {
                mesh_pipelines(dev, &self.depth_mod, &self.mesh_pipeline_layout, slope)
            })?;
            (self.mesh_depth, self.mesh_shade, self.mesh_slope) = (d, s, slope);
        }
        let shaded = opts.shading != Shading::None;
        let darker = opts.style.background;
        let min_blend = !shaded
            && LineType::ALL.iter().all(|&k| {
                let c = opts.style.for_kind(k).color;
                (0..3).all(|i| c[i] <= darker[i])
            });
        let mut u = view_uniform(camera, opts, self.width, self.height);
        u.misc[2] = min_blend as u32 as f32;
        self.ctx
            .queue
            .write_buffer(&self.view_uniform, 0, bytemuck::bytes_of(&u));
        self.bind_surface(ex)?;
        let dev = &self.ctx.device;
        // The compute passes in a command buffer of their own, submitted with the render
        // passes'.
        let mut cenc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("linedraw view"),
        });
        ex.encode(&mut cenc, view, fields, params)?;
        let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("linedraw frame"),
        });
        let binds = self.binds.as_ref().expect("bound above");
        let ranges = &ex.surface().ranges;
        let mesh_pipeline = if shaded {
            &self.mesh_shade
        } else {
            &self.mesh_depth
        };
        let mb = min_blend as usize;
        let (lines_visible, lines_hidden) = (&self.lines_visible[mb], &self.lines_hidden[mb]);
        let hidden = opts.hidden != HiddenLines::None && opts.style.hidden_opacity > 0.0;
        let ts = self.timestamps.as_ref();
        let bg = opts.style.background.map(|c| c as f64 / 255.0);
        let clear = wgpu::LoadOp::Clear(wgpu::Color {
            r: bg[0],
            g: bg[1],
            b: bg[2],
            a: 1.0,
        });
        // Unshaded, pass 1 writes depth only and pass 2 clears the colour.
        let shaded_target = [Some(wgpu::RenderPassColorAttachment {
            view: &self.color_view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: clear,
                store: wgpu::StoreOp::Store,
            },
        })];
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("pass 1: mesh"),
                color_attachments: if shaded { &shaded_target } else { &[] },
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(0.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: ts.map(|t| t.render(0)),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(mesh_pipeline);
            for (c, b) in ranges.iter().zip(&binds.mesh) {
                if c.face_count > 0 {
                    pass.set_bind_group(0, b, &[]);
                    pass.draw(0..c.face_count * 3, 0..1);
                }
            }
        }
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("pass 2: lines"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.color_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: if shaded { wgpu::LoadOp::Load } else { clear },
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: ts.map(|t| t.render(2)),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            // One indirect draw per face range, its instance count from the range's counter.
            if hidden {
                pass.set_pipeline(lines_hidden);
                for (c, b) in ranges.iter().zip(&binds.lines) {
                    pass.set_bind_group(0, b, &[]);
                    pass.draw_indirect(&c.args, 0);
                }
            }
            pass.set_pipeline(lines_visible);
            for (c, b) in ranges.iter().zip(&binds.lines) {
                pass.set_bind_group(0, b, &[]);
                pass.draw_indirect(&c.args, 0);
            }
        }
        if let Some(t) = ts {
            t.resolve(&mut enc);
        }
        self.ctx.queue.submit([cenc.finish(), enc.finish()]);
        self.ctx.check()?;
        ex.after_submit().map(drop)
    }

    /// GPU time of the render passes of the last [`Self::draw`] (or [`Self::render`]), where
    /// the device has timestamp queries (waits for it).
    pub fn pass_timings(&self) -> Result<Option<RenderTimings>, GpuError> {
        let Some(t) = &self.timestamps else {
            return Ok(None);
        };
        let d = t.read(&self.ctx)?;
        Ok(Some(RenderTimings {
            depth: d[0],
            lines: d[1],
        }))
    }

    /// Makes the bind groups of `ex`'s face ranges unless those of its current buffers exist.
    fn bind_surface(&mut self, ex: &GpuExtractor) -> Result<(), GpuError> {
        let s = ex.surface();
        if self
            .binds
            .as_ref()
            .is_some_and(|b| b.surface == s.id && b.generation == s.generation)
        {
            return Ok(());
        }
        let dev = &self.ctx.device;
        let bind = |layout: &wgpu::BindGroupLayout, bufs: &[&wgpu::Buffer]| {
            bind_buffers(dev, "render", layout, bufs)
        };
        let binds = self.ctx.scoped(|| SurfaceBinds {
            surface: s.id,
            generation: s.generation,
            mesh: s
                .ranges
                .iter()
                .map(|c| {
                    bind(
                        &self.mesh_layout,
                        &[&self.view_uniform, &c.faces, &c.pos_k1, &c.nrm_k2],
                    )
                })
                .collect(),
            lines: s
                .ranges
                .iter()
                .map(|c| bind(&self.lines_layout, &[&self.view_uniform, &c.segments]))
                .collect(),
        })?;
        self.binds = Some(binds);
        Ok(())
    }
}
