//! The GPU path of the curvature-based lines ([`linedraw_core::extract::features`]: ridges, valleys,
//! apparent ridges, principal and suggestive highlights, K = 0, H = 0, DwKr, isophotes and
//! topographic lines).
//!
//! Kept apart from the contour path: its per-view fields (`feature_fields.wgsl`) have their own
//! buffers and dispatches, and its extraction is its own entry point (`features_main` in
//! `features.wgsl`, appended to `extract.wgsl` whose bindings and crossing helpers it shares)
//! appending to each face range's segment buffer. Nothing here is created, uploaded or run
//! until a view selects one of these types; then the pipelines and per-range buffers are made
//! once and reused.
//!
//! Apparent ridges need D_t1 q1, a finite difference over each vertex's faces, so they need
//! the whole mesh in one face range (every mesh below the storage-binding limit is).

use crate::pipelines::{bind_at, compute_pipeline, grid, input_buffer, uniform_buffer};
use crate::shaders::{FEATURE_FIELDS_WGSL, FEATURES_WGSL};
use crate::surface::FaceRange;
use crate::uniforms::{FeatureUniform, FieldsUniform, feature_uniforms};
use crate::{FeatureFieldsReadback, GpuContext, GpuError, GpuSurface};
use glam::Vec3;
use linedraw_core::extract::features::max_segments_per_face;
use linedraw_core::lines::LineType;
use linedraw_core::mesh::topology::CornerLists;
use linedraw_core::{ExtractParams, ExtractThresholds, Surface, View};

/// What the feature lines need of the [`Surface`] beyond the uploaded ranges, kept on the
/// host at upload time (the vertex → corner adjacency only for a mesh in one range).
#[derive(Debug, Default)]
pub(crate) struct FeatureSource {
    /// Bounding-sphere centre, object space.
    pub(crate) center: Vec3,
    /// Bounding-sphere radius, object units.
    pub(crate) radius: f32,
    /// The vertex → corner lists' offsets and corners (`CornerLists`; empty for a split mesh).
    adj_off: Vec<u32>,
    adj: Vec<u32>,
}

impl FeatureSource {
    pub(crate) fn new(surf: &Surface, single_range: bool) -> Self {
        // Made for the upload (the surface does not keep them), unless it holds them already.
        let CornerLists { offsets, corners } = if !single_range {
            CornerLists::default()
        } else if let Some(lists) = surf.corner_lists_if_made() {
            lists.clone()
        } else {
            CornerLists::build(surf.vertex_count(), surf.faces())
        };
        FeatureSource {
            center: surf.bsphere().center,
            radius: surf.bsphere().radius,
            adj_off: offsets,
            adj: corners,
        }
    }
}

/// One face range's feature buffers and bind groups.
#[derive(Debug)]
struct Range {
    /// `[q1, shtest, C111, n·v]` per local vertex.
    ff: wgpu::Buffer,
    /// `[t1 xyz, D_t1 q1]` per local vertex.
    ft1: wgpu::Buffer,
    fields_uniform: wgpu::Buffer,
    feature_uniform: wgpu::Buffer,
    fields_bind: wgpu::BindGroup,
    /// D_t1 q1 pass (a single-range mesh only).
    dt_bind: Option<wgpu::BindGroup>,
    extract_bind: wgpu::BindGroup,
}

/// Pipelines and per-range state of the feature lines, made on first use.
#[derive(Debug)]
pub(crate) struct FeatureGpu {
    fields_pipeline: wgpu::ComputePipeline,
    dt_pipeline: wgpu::ComputePipeline,
    extract_pipeline: wgpu::ComputePipeline,
    /// The adjacency (single range only).
    adj: Option<(wgpu::Buffer, wgpu::Buffer)>,
    ranges: Vec<Range>,
    /// The surface's buffer generation the extraction bind groups were made for.
    generation: u64,
    /// Whether the last encode runs apparent ridges (the D_t1 q1 pass).
    apparent: bool,
}

impl FeatureGpu {
    /// Compiles the pipelines and creates every range's buffers and bind groups.
    pub(crate) fn new(ctx: &GpuContext, surf: &GpuSurface) -> Result<FeatureGpu, GpuError> {
        let dev = &ctx.device;
        ctx.scoped(|| {
            let pipeline =
                |label: &str, src: &str, entry: &str| compute_pipeline(dev, label, src, entry);
            let storage = |label: &str, data: &[u8]| input_buffer(ctx, label, data);
            let src = &surf.features;
            let single = surf.ranges.len() == 1 && !src.adj_off.is_empty();
            let adj = single.then(|| {
                (
                    storage("adjacency offsets", bytemuck::cast_slice(&src.adj_off)),
                    storage("adjacency corners", bytemuck::cast_slice(&src.adj)),
                )
            });
            let mut g = FeatureGpu {
                fields_pipeline: pipeline("feature fields", FEATURE_FIELDS_WGSL, "main"),
                dt_pipeline: pipeline("feature dt1q1", FEATURE_FIELDS_WGSL, "dt1q1_main"),
                extract_pipeline: pipeline("feature extract", FEATURES_WGSL, "features_main"),
                adj,
                ranges: Vec::new(),
                generation: surf.generation,
                apparent: false,
            };
            for c in &surf.ranges {
                let per_vertex = |label: &str| {
                    dev.create_buffer(&wgpu::BufferDescriptor {
                        label: Some(label),
                        size: (c.vertex_count as u64 * 16).max(16),
                        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                        mapped_at_creation: false,
                    })
                };
                let uniform = |label: &str, size: usize| uniform_buffer(dev, label, size as u64);
                let ff = per_vertex("feature fields");
                let ft1 = per_vertex("feature t1");
                let fields_uniform = uniform(
                    "feature fields params",
                    std::mem::size_of::<FieldsUniform>(),
                );
                let feature_uniform =
                    uniform("feature params", std::mem::size_of::<FeatureUniform>());
                let fields_bind = bind_at(
                    dev,
                    "feature fields",
                    &g.fields_pipeline.get_bind_group_layout(0),
                    &[
                        (0, &fields_uniform),
                        (1, &c.pos_k1),
                        (2, &c.nrm_k2),
                        (3, &c.pdir1),
                        (4, &c.pdir2),
                        (5, &c.dcurv),
                        (6, &ff),
                        (7, &ft1),
                    ],
                );
                let dt_bind = g.adj.as_ref().map(|(off, corners)| {
                    bind_at(
                        dev,
                        "feature dt1q1",
                        &g.dt_pipeline.get_bind_group_layout(0),
                        &[
                            (0, &fields_uniform),
                            (1, &c.pos_k1),
                            (2, &c.nrm_k2),
                            (6, &ff),
                            (7, &ft1),
                            (8, &c.faces),
                            (9, off),
                            (10, corners),
                        ],
                    )
                });
                let extract_bind = g.extract_bind(dev, c, &feature_uniform, &ff, &ft1);
                g.ranges.push(Range {
                    ff,
                    ft1,
                    fields_uniform,
                    feature_uniform,
                    fields_bind,
                    dt_bind,
                    extract_bind,
                });
            }
            g
        })
    }

    /// The extraction bind group of range `c` (remade when its segment buffer is replaced).
    fn extract_bind(
        &self,
        dev: &wgpu::Device,
        c: &FaceRange,
        feature_uniform: &wgpu::Buffer,
        ff: &wgpu::Buffer,
        ft1: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        bind_at(
            dev,
            "feature extract",
            &self.extract_pipeline.get_bind_group_layout(0),
            &[
                (0, &c.extract_uniform),
                (1, &c.faces),
                (2, &c.face_edges),
                (3, &c.pos_k1),
                (4, &c.fields),
                (5, &c.segments),
                (6, &c.counter),
                (7, feature_uniform),
                (8, &c.nrm_k2),
                (9, &c.pdir1),
                (10, ff),
                (11, ft1),
            ],
        )
    }

    /// Writes the view's uniforms (and remakes the extraction bind groups if a segment buffer
    /// was replaced). Fails if apparent ridges are asked of a mesh split into face ranges.
    pub(crate) fn prepare(
        &mut self,
        ctx: &GpuContext,
        surf: &GpuSurface,
        view: &View,
        params: &ExtractParams,
        t: &ExtractThresholds,
        max_workgroups_x: u32,
    ) -> Result<(), GpuError> {
        let lines = params.lines;
        self.apparent = lines.contains(LineType::ApparentRidge);
        if self.apparent && self.adj.is_none() {
            return Err(GpuError::Unsupported(
                "apparent ridges on the GPU need the mesh in one face range".into(),
            ));
        }
        if self.generation != surf.generation {
            let dev = &ctx.device;
            let binds = ctx.scoped(|| {
                surf.ranges
                    .iter()
                    .zip(&self.ranges)
                    .map(|(c, r)| self.extract_bind(dev, c, &r.feature_uniform, &r.ff, &r.ft1))
                    .collect::<Vec<_>>()
            })?;
            for (r, b) in self.ranges.iter_mut().zip(binds) {
                r.extract_bind = b;
            }
            self.generation = surf.generation;
        }
        let (fu, per_range) = feature_uniforms(surf, view, params, t, max_workgroups_x);
        for (vu, r) in per_range.iter().zip(&self.ranges) {
            ctx.queue
                .write_buffer(&r.fields_uniform, 0, bytemuck::bytes_of(vu));
            ctx.queue
                .write_buffer(&r.feature_uniform, 0, bytemuck::bytes_of(&fu));
        }
        Ok(())
    }

    /// Records the per-vertex passes of every range (after the view fields).
    pub(crate) fn dispatch_fields(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        surf: &GpuSurface,
        max_x: u32,
    ) {
        pass.set_pipeline(&self.fields_pipeline);
        for (c, r) in surf.ranges.iter().zip(&self.ranges) {
            let (x, y, _) = grid(c.vertex_count, max_x);
            if x > 0 {
                pass.set_bind_group(0, &r.fields_bind, &[]);
                pass.dispatch_workgroups(x, y, 1);
            }
        }
        if self.apparent {
            pass.set_pipeline(&self.dt_pipeline);
            for (c, r) in surf.ranges.iter().zip(&self.ranges) {
                let (x, y, _) = grid(c.vertex_count, max_x);
                if let (true, Some(b)) = (x > 0, &r.dt_bind) {
                    pass.set_bind_group(0, b, &[]);
                    pass.dispatch_workgroups(x, y, 1);
                }
            }
        }
    }

    /// Records the extraction of every range (after the contour extraction, before the
    /// indirect arguments).
    pub(crate) fn dispatch_extract(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        surf: &GpuSurface,
        max_x: u32,
    ) {
        pass.set_pipeline(&self.extract_pipeline);
        for (c, r) in surf.ranges.iter().zip(&self.ranges) {
            let (x, y, _) = grid(c.face_count, max_x);
            if x > 0 {
                pass.set_bind_group(0, &r.extract_bind, &[]);
                pass.dispatch_workgroups(x, y, 1);
            }
        }
    }
}

impl FeatureGpu {
    /// The `[q1, shtest, C111, n·v]` and `[t1, D_t1 q1]` buffers of the first range, copied
    /// back (waits; allocates staging: for tests and debugging).
    pub(crate) fn read(
        &self,
        ctx: &GpuContext,
        surf: &GpuSurface,
    ) -> Result<FeatureFieldsReadback, GpuError> {
        let (Some(c), Some(r)) = (surf.ranges.first(), self.ranges.first()) else {
            return Ok((Vec::new(), Vec::new()));
        };
        let bytes = c.vertex_count as u64 * 16;
        let mut out = Vec::new();
        for src in [&r.ff, &r.ft1] {
            let staging = ctx.scoped(|| {
                ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("feature fields staging"),
                    size: bytes.max(16),
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            })?;
            let mut enc = ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("feature fields read-back"),
                });
            enc.copy_buffer_to_buffer(src, 0, &staging, 0, bytes);
            ctx.queue.submit([enc.finish()]);
            out.push(bytemuck::pod_collect_to_vec(
                &ctx.read_buffer(&staging, bytes)?,
            ));
        }
        let ft1 = out.pop().unwrap_or_default();
        Ok((out.pop().unwrap_or_default(), ft1))
    }
}

/// Extra worst-case segments a face can add for the feature types of `params`.
pub(crate) fn extra_per_face(params: &ExtractParams) -> u64 {
    max_segments_per_face(params.lines, &params.features)
}
