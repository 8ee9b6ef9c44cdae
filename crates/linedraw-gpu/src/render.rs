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
//! The projection is [`linedraw_core::camera::Projector::project`] (pixels, origin top-left,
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
//! use linedraw_core::{Camera, ExtractParams, FieldParams, Surface, shapes};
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

use crate::{GpuContext, GpuError, GpuExtractor};
use bytemuck::{Pod, Zeroable};
use linedraw_core::camera::{Camera, Projection};
use linedraw_core::lines::LineType;
use linedraw_core::render::{DrawOptions, HiddenLines, NEAR_DEPTH, Shading};
use linedraw_core::{ExtractParams, FieldParams};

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
pub const ARGS_WGSL: &str = include_str!("shaders/args.wgsl");

/// How [`GpuRenderer::render`] draws: the CPU path's options. [`HiddenLines::Dashed`] is drawn
/// like [`HiddenLines::Show`] (undashed, at the hidden opacity); `depth_bias` is the
/// slope-scale factor of pass 1's depth bias (plus its relative `units` term, as on the CPU).
pub type RenderOptions = DrawOptions;

/// Colour texture format: 8-bit unorm, blended in sRGB values like the CPU path.
const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Depth texture format.
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Relative `units` term of the depth bias (as in `linedraw_core::render`'s depth buffer).
const BIAS_UNITS_REL: f32 = 1e-4;

/// Uniforms of both render passes (matches `View` in depth.wgsl and lines.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct ViewUniform {
    right: [f32; 4],
    up: [f32; 4],
    fwd: [f32; 4],
    eye: [f32; 4],
    screen: [f32; 4],
    bg: [f32; 4],
    radius: [f32; 4],
    thin: [f32; 4],
    color: [[f32; 4]; 3],
    counts: [u32; 4],
}

/// The render passes for images of one size: colour and depth targets, pipelines, uniforms
/// and the read-back buffer, all created once.
#[derive(Debug)]
pub struct GpuRenderer {
    ctx: GpuContext,
    width: u32,
    height: u32,
    color_view: wgpu::TextureView,
    color: wgpu::Texture,
    depth_view: wgpu::TextureView,
    depth_mod: wgpu::ShaderModule,
    mesh_slope: f32,
    mesh_depth: wgpu::RenderPipeline,
    mesh_shade: wgpu::RenderPipeline,
    /// Blending over, and by minimum (see [`GpuRenderer::render`]).
    lines_visible: [wgpu::RenderPipeline; 2],
    lines_hidden: [wgpu::RenderPipeline; 2],
    args_pipeline: wgpu::ComputePipeline,
    view_uniform: wgpu::Buffer,
    caps_uniform: wgpu::Buffer,
    args: wgpu::Buffer,
    readback: wgpu::Buffer,
    padded_row: u32,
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
            let args_mod = module("args", ARGS_WGSL);
            let pipeline =
                |label: &str, fs: &str, compare: wgpu::CompareFunction, blend: wgpu::BlendState| {
                    let m = &lines_mod;
                    dev.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                        label: Some(label),
                        layout: None,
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
            let (mesh_depth, mesh_shade) = mesh_pipelines(dev, &depth_mod, DEFAULT_SLOPE);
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
            let args_pipeline = dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("indirect args"),
                layout: None,
                module: &args_mod,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                cache: None,
            });
            let buffer = |label: &str, size: u64, usage| {
                dev.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size,
                    usage,
                    mapped_at_creation: false,
                })
            };
            let uniform = wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST;
            GpuRenderer {
                ctx: ctx.clone(),
                width,
                height,
                color_view: color.create_view(&Default::default()),
                color,
                depth_view: depth.create_view(&Default::default()),
                depth_mod,
                mesh_slope: DEFAULT_SLOPE,
                mesh_depth,
                mesh_shade,
                lines_visible,
                lines_hidden,
                args_pipeline,
                view_uniform: buffer(
                    "render view",
                    std::mem::size_of::<ViewUniform>() as u64,
                    uniform,
                ),
                caps_uniform: buffer("args caps", 16, uniform),
                args: buffer(
                    "line draw args",
                    16,
                    wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::INDIRECT,
                ),
                readback: buffer(
                    "image read-back",
                    padded_row as u64 * height as u64,
                    wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                ),
                padded_row,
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

    /// Renders one view: runs `ex`'s fields and extraction passes for the camera, builds the
    /// line pass's indirect arguments from the append counter on the GPU, draws the mesh into
    /// the depth buffer (pass 1) and the segments over it (pass 2), and reads back the image:
    /// RGB8, rows from the top, `3 · width · height` bytes.
    ///
    /// Lines are blended "over" in general. Without shading, when every line colour is no
    /// lighter than the background in any channel (the default style), each fragment instead
    /// writes its colour over the background and the pass keeps the per-channel minimum: the
    /// CPU path's maximum coverage per pixel, so that the overlapping caps of chained segments
    /// do not darken their joints.
    ///
    /// The camera's size must be the renderer's ([`GpuError::Wgpu`] otherwise). Segments
    /// beyond the buffer's capacity (possible only when it was clamped to a device limit) are
    /// not drawn.
    pub fn render(
        &mut self,
        ex: &mut GpuExtractor,
        camera: &Camera,
        fields: FieldParams,
        params: &ExtractParams,
        opts: &RenderOptions,
    ) -> Result<Vec<u8>, GpuError> {
        self.draw(ex, camera, fields, params, opts)?;
        self.read_back()
    }

    /// [`Self::render`] without the read-back: records and submits the extraction and both
    /// render passes into [`Self::color_texture`], without waiting for them.
    pub fn draw(
        &mut self,
        ex: &mut GpuExtractor,
        camera: &Camera,
        fields: FieldParams,
        params: &ExtractParams,
        opts: &RenderOptions,
    ) -> Result<(), GpuError> {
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
            let (d, s) = self
                .ctx
                .scoped(|| mesh_pipelines(dev, &self.depth_mod, slope))?;
            (self.mesh_depth, self.mesh_shade, self.mesh_slope) = (d, s, slope);
        }
        ex.run(camera.viewpoint(), fields, params)?;
        let shaded = opts.shading != Shading::None;
        let darker = opts.style.background;
        let min_blend = !shaded
            && LineType::ALL.iter().all(|&k| {
                let c = opts.style.for_kind(k).color;
                (0..3).all(|i| c[i] <= darker[i])
            });
        let surf = ex.surface();
        let mut u = self.uniform(camera, opts, surf.segment_capacity);
        u.counts[1] = min_blend as u32;
        let q = &self.ctx.queue;
        q.write_buffer(&self.view_uniform, 0, bytemuck::bytes_of(&u));
        q.write_buffer(
            &self.caps_uniform,
            0,
            bytemuck::bytes_of(&[surf.segment_capacity, 0, 0, 0]),
        );
        let dev = &self.ctx.device;
        let bind = |label: &str, layout: wgpu::BindGroupLayout, bufs: &[(u32, &wgpu::Buffer)]| {
            let entries: Vec<wgpu::BindGroupEntry> = bufs
                .iter()
                .map(|&(binding, b)| wgpu::BindGroupEntry {
                    binding,
                    resource: b.as_entire_binding(),
                })
                .collect();
            dev.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(label),
                layout: &layout,
                entries: &entries,
            })
        };
        let mesh_pipeline = if shaded {
            &self.mesh_shade
        } else {
            &self.mesh_depth
        };
        let mb = min_blend as usize;
        let (lines_visible, lines_hidden) = (&self.lines_visible[mb], &self.lines_hidden[mb]);
        let hidden = opts.hidden != HiddenLines::None && opts.style.hidden_opacity > 0.0;
        let (mesh_bind, lines_bind, hidden_bind, args_bind) = self.ctx.scoped(|| {
            let mesh = [
                (0, &self.view_uniform),
                (1, &surf.faces),
                (2, &surf.pos_k1),
                (3, &surf.nrm_k2),
            ];
            let lines = [(0, &self.view_uniform), (1, &surf.segments)];
            (
                bind("mesh", mesh_pipeline.get_bind_group_layout(0), &mesh),
                bind("lines", lines_visible.get_bind_group_layout(0), &lines),
                hidden.then(|| {
                    bind(
                        "hidden lines",
                        lines_hidden.get_bind_group_layout(0),
                        &lines,
                    )
                }),
                bind(
                    "args",
                    self.args_pipeline.get_bind_group_layout(0),
                    &[(0, &self.caps_uniform), (1, &surf.counter), (2, &self.args)],
                ),
            )
        })?;
        let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("linedraw render"),
        });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("indirect args"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.args_pipeline);
            pass.set_bind_group(0, &args_bind, &[]);
            pass.dispatch_workgroups(1, 1, 1);
        }
        let bg = opts.style.background.map(|c| c as f64 / 255.0);
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("pass 1: mesh"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.color_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: bg[0],
                            g: bg[1],
                            b: bg[2],
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(0.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            if surf.face_count > 0 {
                pass.set_pipeline(mesh_pipeline);
                pass.set_bind_group(0, &mesh_bind, &[]);
                pass.draw(0..surf.face_count * 3, 0..1);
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
                        load: wgpu::LoadOp::Load,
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
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            if let Some(hb) = &hidden_bind {
                pass.set_pipeline(lines_hidden);
                pass.set_bind_group(0, hb, &[]);
                pass.draw_indirect(&self.args, 0);
            }
            pass.set_pipeline(lines_visible);
            pass.set_bind_group(0, &lines_bind, &[]);
            pass.draw_indirect(&self.args, 0);
        }
        q.submit([enc.finish()]);
        self.ctx.check()
    }

    /// Reads back the colour target (waits for the last [`Self::draw`]): RGB8, rows from the
    /// top, `3 · width · height` bytes.
    pub fn read_back(&self) -> Result<Vec<u8>, GpuError> {
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("linedraw read-back"),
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

    /// The uniforms of both passes for a camera and options.
    fn uniform(&self, camera: &Camera, opts: &RenderOptions, capacity: u32) -> ViewUniform {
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
        let mut radius = [0.0f32; 4];
        let mut thin = [0.0f32; 4];
        let mut color = [[0.0f32; 4]; 3];
        for kind in LineType::ALL {
            let t = kind as usize;
            let ls = st.for_kind(kind);
            radius[t] = if ls.width_px > 0.0 {
                (0.5 * ls.width_px).clamp(0.5, 1e4)
            } else {
                0.0
            };
            thin[t] = ls.width_px.min(1.0);
            let c = ls.color.map(|c| c as f32 / 255.0);
            color[t] = [c[0], c[1], c[2], 1.0];
        }
        radius[3] = st.hidden_opacity.clamp(0.0, 1.0);
        let bg = st.background.map(|c| c as f32 / 255.0);
        let mode = match opts.shading {
            Shading::None => 0.0,
            Shading::Gray => 1.0,
            Shading::Toon => 2.0,
        };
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
            radius,
            thin,
            color,
            counts: [capacity, 0, 0, 0],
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
    slope: f32,
) -> (wgpu::RenderPipeline, wgpu::RenderPipeline) {
    // Reversed depth: the bias pushes the mesh away, towards 0, so it is negative.
    let bias = wgpu::DepthBiasState {
        constant: 0,
        slope_scale: -slope,
        clamp: 0.0,
    };
    let make = |label: &str, write_mask| {
        dev.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: None,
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
            fragment: Some(wgpu::FragmentState {
                module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: COLOR_FORMAT,
                    blend: None,
                    write_mask,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    (
        make("mesh depth", wgpu::ColorWrites::empty()),
        make("mesh shaded", wgpu::ColorWrites::ALL),
    )
}
