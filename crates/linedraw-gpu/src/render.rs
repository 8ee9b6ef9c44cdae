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
//! y down) and the line coverage is the CPU rasteriser's (`linedraw_core::render`), so the
//! images match [`linedraw_core::render::render_rgb`] up to rasterisation details.
//!
//! Depth is reversed (1 near, 0 far): `near / depth` with `near` =
//! [`linedraw_core::render::NEAR_DEPTH`] for perspective cameras (infinite far plane, the
//! relative precision of f32 everywhere), `1 - depth / (4 · eye-target distance)` for
//! orthographic ones (points further than that are clipped).
//!
//! ```no_run
//! use linedraw_core::render::DrawOptions;
//! use linedraw_core::{Camera, ExtractParams, FieldParams, Surface, mesh::shapes};
//! use linedraw_gpu::render::GpuRenderer;
//! use linedraw_gpu::{GpuContext, GpuExtractor, GpuSurface};
//!
//! let surf = Surface::prepare(shapes::icosphere(1.0, 4));
//! let ctx = GpuContext::new()?;
//! let mut ex = GpuExtractor::new(&ctx, GpuSurface::upload(&ctx, &surf)?)?;
//! let camera = Camera::rtsc_default(glam::Vec3::ZERO, 1.0, 640, 480);
//! let mut r = GpuRenderer::new(&ctx, 640, 480)?;
//! let rgb = r.render(
//!     &mut ex,
//!     &camera,
//!     FieldParams::default(),
//!     &ExtractParams::default(),
//!     &DrawOptions::default(),
//! )?;
//! assert_eq!(rgb.len(), 640 * 480 * 3);
//! # Ok::<(), linedraw_gpu::GpuError>(())
//! ```

use crate::{GpuContext, GpuError, GpuExtractor, Timestamps};
use bytemuck::{Pod, Zeroable};
use linedraw_core::lines::LineType;
use linedraw_core::render::{
    DrawOptions, GOOCH_COOL, GOOCH_WARM, HiddenLines, NEAR_DEPTH, Shading,
};
use linedraw_core::view::camera::{Camera, Projection};
use linedraw_core::{ExtractParams, FieldParams};
use std::time::Duration;

/// WGSL source of render pass 1 (the mesh into the depth buffer, optional shading).
pub const DEPTH_WGSL: &str = concat!(
    include_str!("shaders/view.wgsl"),
    include_str!("shaders/depth.wgsl")
);
/// WGSL source of render pass 2 (the segments as instanced quads).
pub const LINES_WGSL: &str = concat!(
    include_str!("shaders/view.wgsl"),
    include_str!("shaders/lines.wgsl")
);
/// WGSL source of the one-thread pass writing the line pass's indirect draw arguments.
pub const ARGS_WGSL: &str = crate::ARGS_WGSL;

/// Line types the render uniform has a style slot for (`LineType as usize` indexes it).
pub const MAX_LINE_TYPES: usize = 32;
const _: () = assert!(LineType::COUNT <= MAX_LINE_TYPES);

/// How [`GpuRenderer::render`] draws: the CPU path's options, with the same meaning (hidden
/// lines none, dashed or shown at [`linedraw_core::render::Style::hidden_opacity`]; shading
/// none, gray, toon or Gooch); `depth_bias` is the slope-scale factor of pass 1's depth bias
/// (plus its relative `units` term, as on the CPU).
///
/// Dashes: the CPU measures the 4 px dash / 4 px gap pattern along chains of hidden pieces;
/// the GPU draws segments one by one without chains, so its pattern runs along each
/// segment's major screen axis (x for segments closer to horizontal, else y), which keeps the
/// phase continuous from one segment to the next along a line: dashes 4 to 5.7 px long
/// measured along the line, with gaps alike.
pub type RenderOptions = DrawOptions;

/// Colour texture format: 8-bit unorm, blended in sRGB values like the CPU path.
const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Depth texture format.
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Relative `units` term of the depth bias (as in `linedraw_core::render`'s depth buffer).
const BIAS_UNITS_REL: f32 = 1e-4;
/// Length of a dash and of a gap, pixels (the CPU's `DASH_PX`).
const DASH_PX: f32 = 4.0;

/// Uniforms of both render passes (matches `View` in view.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct ViewUniform {
    right: [f32; 4],
    up: [f32; 4],
    fwd: [f32; 4],
    eye: [f32; 4],
    screen: [f32; 4],
    bg: [f32; 4],
    /// Hidden opacity, dash length (0: undashed), min blending (0/1), 0.
    misc: [f32; 4],
    gooch_cool: [f32; 4],
    gooch_warm: [f32; 4],
    /// Per line type: rgb, radius; thin factor, 0, 0, 0.
    styles: [[f32; 8]; MAX_LINE_TYPES],
}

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

/// A bind group layout of a uniform at binding 0 and `storage` read-only storage buffers after
/// it, visible to both stages.
fn layout(dev: &wgpu::Device, label: &str, storage: u32) -> wgpu::BindGroupLayout {
    let vf = wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT;
    let mut entries = vec![wgpu::BindGroupLayoutEntry {
        binding: 0,
        visibility: vf,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }];
    for b in 1..=storage {
        entries.push(wgpu::BindGroupLayoutEntry {
            binding: b,
            visibility: wgpu::ShaderStages::VERTEX,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        });
    }
    dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &entries,
    })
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
            let pipeline =
                |label: &str, fs: &str, compare: wgpu::CompareFunction, blend: wgpu::BlendState| {
                    let m = &lines_mod;
                    dev.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                        label: Some(label),
                        layout: Some(&lines_pipeline_layout),
                        vertex: wgpu::VertexState {
                            module: m,
                            entry_point: Some("vs_main"),
                            compilation_options: Default::default(),
                            buffers: &[],
                        },
                        primitive: wgpu::PrimitiveState {
                            topology: wgpu::PrimitiveTopology::TriangleList,
                            cull_mode: None,
                            ..Default::default()
                        },
                        depth_stencil: Some(wgpu::DepthStencilState {
                            format: DEPTH_FORMAT,
                            depth_write_enabled: Some(false),
                            depth_compare: Some(compare),
                            stencil: Default::default(),
                            bias: Default::default(),
                        }),
                        multisample: Default::default(),
                        fragment: Some(wgpu::FragmentState {
                            module: m,
                            entry_point: Some(fs),
                            compilation_options: Default::default(),
                            targets: &[Some(wgpu::ColorTargetState {
                                format: COLOR_FORMAT,
                                blend: Some(blend),
                                write_mask: wgpu::ColorWrites::ALL,
                            })],
                        }),
                        multiview_mask: None,
                        cache: None,
                    })
                };
            let (mesh_depth, mesh_shade) =
                mesh_pipelines(dev, &depth_mod, &mesh_pipeline_layout, DEFAULT_SLOPE);
            let (ge, less) = (
                wgpu::CompareFunction::GreaterEqual,
                wgpu::CompareFunction::Less,
            );
            let over = wgpu::BlendState::ALPHA_BLENDING;
            let min = wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::One,
                operation: wgpu::BlendOperation::Min,
            };
            let min = wgpu::BlendState {
                color: min,
                alpha: min,
            };
            let lines_visible = [
                pipeline("lines visible", "fs_visible", ge, over),
                pipeline("lines visible (min)", "fs_visible", ge, min),
            ];
            let lines_hidden = [
                pipeline("lines hidden", "fs_hidden", less, over),
                pipeline("lines hidden (min)", "fs_hidden", less, min),
            ];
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
    /// The camera's size must be the renderer's ([`GpuError::Wgpu`] otherwise).
    pub fn render(
        &mut self,
        ex: &mut GpuExtractor,
        camera: &Camera,
        fields: FieldParams,
        params: &ExtractParams,
        opts: &RenderOptions,
    ) -> Result<Vec<u8>, GpuError> {
        self.draw(ex, camera, fields, params, opts)?;
        if ex.ensure_capacity()? {
            self.draw(ex, camera, fields, params, opts)?;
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
        fields: FieldParams,
        params: &ExtractParams,
        opts: &RenderOptions,
    ) -> Result<(), GpuError> {
        self.ctx.check()?;
        let (cw, ch) = linedraw_core::render::image_size(camera);
        if (cw, ch) != (self.width, self.height) {
            return Err(GpuError::Wgpu(format!(
                "camera is {cw}x{ch}, the renderer {}x{}",
                self.width, self.height
            )));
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
        let mut u = self.uniform(camera, opts);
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
        ex.encode(&mut cenc, camera.viewpoint(), fields, params)?;
        let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("linedraw frame"),
        });
        let binds = self.binds.as_ref().expect("bound above");
        let chunks = &ex.surface().chunks;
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
            for (c, b) in chunks.iter().zip(&binds.mesh) {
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
                for (c, b) in chunks.iter().zip(&binds.lines) {
                    pass.set_bind_group(0, b, &[]);
                    pass.draw_indirect(&c.args, 0);
                }
            }
            pass.set_pipeline(lines_visible);
            for (c, b) in chunks.iter().zip(&binds.lines) {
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
            crate::bind_buffers(dev, "render", layout, bufs)
        };
        let binds = self.ctx.scoped(|| SurfaceBinds {
            surface: s.id,
            generation: s.generation,
            mesh: s
                .chunks
                .iter()
                .map(|c| {
                    bind(
                        &self.mesh_layout,
                        &[&self.view_uniform, &c.faces, &c.pos_k1, &c.nrm_k2],
                    )
                })
                .collect(),
            lines: s
                .chunks
                .iter()
                .map(|c| bind(&self.lines_layout, &[&self.view_uniform, &c.segments]))
                .collect(),
        })?;
        self.binds = Some(binds);
        Ok(())
    }

    /// The uniforms of both passes for a camera and options.
    fn uniform(&self, camera: &Camera, opts: &RenderOptions) -> ViewUniform {
        let (right, up, fwd) = camera.basis();
        let h = self.height as f32;
        let (scale, persp, depth_param) = match camera.projection {
            Projection::Perspective { fov_y_deg } => {
                let t = (0.5 * fov_y_deg.clamp(1e-3, 179.0).to_radians()).tan();
                (0.5 * h / t, 1.0, NEAR_DEPTH)
            }
            Projection::Orthographic { height } => {
                let range = 4.0 * (camera.target - camera.eye).length().max(1e-6);
                (h / height.max(f32::MIN_POSITIVE), 0.0, 1.0 / range)
            }
        };
        let k = 1.0 + BIAS_UNITS_REL * opts.depth_bias.max(0.0);
        let st = &opts.style;
        let mut styles = [[0.0f32; 8]; MAX_LINE_TYPES];
        for kind in LineType::ALL {
            let ls = st.for_kind(kind);
            let radius = if ls.width_px > 0.0 {
                (0.5 * ls.width_px).clamp(0.5, 1e4)
            } else {
                0.0
            };
            let c = ls.color.map(|c| c as f32 / 255.0);
            styles[kind as usize] = [
                c[0],
                c[1],
                c[2],
                radius,
                ls.width_px.min(1.0),
                0.0,
                0.0,
                0.0,
            ];
        }
        let bg = st.background.map(|c| c as f32 / 255.0);
        let mode = match opts.shading {
            Shading::None => 0.0,
            Shading::Gray => 1.0,
            Shading::Toon => 2.0,
            Shading::Gooch => 3.0,
        };
        let dash = if opts.hidden == HiddenLines::Dashed {
            DASH_PX
        } else {
            0.0
        };
        let v4 = |c: [f32; 3]| [c[0], c[1], c[2], 0.0];
        ViewUniform {
            right: [right.x, right.y, right.z, persp],
            up: [up.x, up.y, up.z, scale],
            fwd: [fwd.x, fwd.y, fwd.z, depth_param],
            eye: [camera.eye.x, camera.eye.y, camera.eye.z, k],
            screen: [
                0.5 * self.width as f32,
                0.5 * h,
                2.0 / self.width as f32,
                2.0 / h,
            ],
            bg: [bg[0], bg[1], bg[2], mode],
            misc: [st.hidden_opacity.clamp(0.0, 1.0), dash, 0.0, 0.0],
            gooch_cool: v4(GOOCH_COOL),
            gooch_warm: v4(GOOCH_WARM),
            styles,
        }
    }
}

/// Slope-scale factor of pass 1's depth bias when the options' is the default.
const DEFAULT_SLOPE: f32 = linedraw_core::render::DEFAULT_DEPTH_BIAS;

/// Pass 1's pipelines (depth only, and shaded) with the depth bias' slope-scale factor
/// `slope`, in pixels of the surface's own depth change as the CPU path's `depth_bias`.
fn mesh_pipelines(
    dev: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    slope: f32,
) -> (wgpu::RenderPipeline, wgpu::RenderPipeline) {
    // Reversed depth: the bias pushes the mesh away, towards 0, so it is negative.
    let bias = wgpu::DepthBiasState {
        constant: 0,
        slope_scale: -slope,
        clamp: 0.0,
    };
    let targets = [Some(wgpu::ColorTargetState {
        format: COLOR_FORMAT,
        blend: None,
        write_mask: wgpu::ColorWrites::ALL,
    })];
    // The depth-only pipeline has no fragment stage: depth is all it writes.
    let make = |label: &str, shaded: bool| {
        dev.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: Some(layout),
            vertex: wgpu::VertexState {
                module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Greater),
                stencil: Default::default(),
                bias,
            }),
            multisample: Default::default(),
            fragment: shaded.then(|| wgpu::FragmentState {
                module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &targets,
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    (make("mesh depth", false), make("mesh shaded", true))
}
