//! linedraw-gpu: the per-view work of linedraw (per-vertex view fields, per-face zero
//! crossings) in wgpu compute shaders, after "Smooth Line Drawing on Graphics Hardware"
//! (Zhao et al. 2009), whose Direct3D 10 geometry shader becomes a compute pass appending
//! segments to a buffer.
//!
//! The CPU path in `linedraw_core` is the reference: every shader is the twin of a core
//! module (table below), with the same f32 operations in the same order, so that the GPU
//! path's segments equal the CPU path's bit for bit (the tests in `tests/` compare them).
//!
//! ```no_run
//! use linedraw_core::{ExtractParams, FieldParams, Surface, View, Viewpoint, mesh::shapes};
//! use linedraw_gpu::{GpuContext, GpuExtractor, GpuSurface};
//!
//! let surf = Surface::prepare(shapes::icosphere(1.0, 4));
//! let ctx = GpuContext::new()?;
//! let gsurf = GpuSurface::upload(&ctx, &surf)?;
//! let mut ex = GpuExtractor::new(&ctx, gsurf)?;
//! let eye = Viewpoint::Eye(glam::Vec3::new(0.0, 0.0, 4.0));
//! let view = View::of(&surf, eye);
//! let segs = ex.extract(&view, FieldParams::default(), &ExtractParams::default())?;
//! # Ok::<(), linedraw_gpu::GpuError>(())
//! ```
//!
//! # Sizes
//!
//! No binding may exceed the device's `max_storage_buffer_binding_size` (128 MiB on
//! lavapipe). [`GpuSurface::upload`] keeps the whole mesh in one range when its per-vertex
//! and per-face buffers (16 bytes an element, one attribute a buffer) and its worst-case
//! segment buffer (48 bytes a segment, 3 a face plus boundary sides) all fit; otherwise it
//! splits the faces into consecutive ranges that each fit, each range with its own copy of the
//! vertices its faces use (about half as many as faces for a mesh in scan order), its own
//! fields, segment buffer, append counter and indirect draw arguments. The extraction then
//! runs range by range (the range's first face index in its uniform, so segments carry global
//! face ids) and [`render::GpuRenderer`] draws each range's segments by its own indirect draw.
//! On lavapipe a range holds up to 932,067 faces.
//!
//! Segment buffers start small (an eighth of the faces, plus boundary sides, plus 1024) and
//! grow: after a view the append counters are read back, and a range whose counter passed its
//! capacity gets a larger buffer ([`GpuExtractor::ensure_capacity`]);
//! [`GpuExtractor::extract`] then runs the view again and the renderer redraws; on the
//! interactive path ([`render::GpuRenderer::draw`]) the counters are mapped without waiting
//! ([`GpuExtractor::after_submit`]) and a frame or two later holds everything. A segment is
//! never lost silently.
//!
//! # Errors
//!
//! Every wait polls the device in short steps and returns [`GpuError::DeviceLost`] as soon
//! as the device-lost callback has fired (or [`GpuContext::destroy`] was called); out of
//! memory and validation errors are caught in error scopes around buffer and pipeline
//! creation and keep wgpu's own error type: [`GpuError::OutOfMemory`],
//! [`GpuError::Validation`] and [`GpuError::Internal`] by the variant of [`wgpu::Error`],
//! never by its message.
//!
//! # Data flow
//!
//! 1. [`GpuContext`] opens (or wraps) a device; [`GpuSurface::upload`] copies a prepared
//!    [`linedraw_core::Surface`] into per-vertex and per-face storage buffers, split into
//!    face ranges that fit the device's binding limit (`surface.rs`).
//! 2. [`GpuExtractor::encode`] fills the uniforms of a view (`uniforms.rs`: the one place
//!    where thresholds are divided by the feature size for the shaders), then records the
//!    per-view passes (`extractor.rs`): the view fields of every vertex, the curvature-based
//!    lines' fields when one of them is selected (`features.rs`), the per-face extraction
//!    appending [`GpuSegment`]s to each range's segment buffer (`segments.rs`), and the
//!    indirect draw arguments.
//! 3. Either the segments are read back and sorted into the CPU path's order
//!    ([`GpuExtractor::extract`], [`sort_segments`]), or [`render::GpuRenderer`] draws them
//!    straight from the buffers (depth pass, then the lines).
//!
//! Around them: `error.rs` ([`GpuError`]), `context.rs` (waits, error scopes, device loss),
//! `pipelines.rs` (pipeline, buffer and bind-group helpers, the workgroup grid),
//! `timestamps.rs` (pass times), `shaders.rs` (how the WGSL sources are assembled), and
//! `render/` (the render passes: `mod.rs` the renderer, `pipelines.rs` its pipelines,
//! `uniform.rs` its uniform block).
//!
//! # Shaders and their CPU twins
//!
//! Each pass's source is `prelude.wgsl` (the constants and helpers every shader shares:
//! line-type ids, sign bits, `NO_EDGE`, glam's `dot`, the bit-level NaN test), then the shared
//! interface pieces it needs, then its own file (see [`shaders`] for the exact order):
//!
//! | shader (`src/shaders/`) | CPU twin (`linedraw_core`) |
//! |---|---|
//! | `prelude.wgsl` | [`linedraw_core::LineType`] ids, [`linedraw_core::view::sign`], [`linedraw_core::NO_EDGE`] (checked by `tests/wgsl_constants.rs`) |
//! | `view_inputs.wgsl` | the per-vertex inputs of [`linedraw_core::view::vertex_view`] |
//! | `view_fields.wgsl` | [`linedraw_core::view`]: `vertex_view`, [`linedraw_core::ViewFields`] |
//! | `segments.wgsl` | [`linedraw_core::lines::Segment`] (the record of [`GpuSegment`]) |
//! | `extract.wgsl` | `linedraw_core::extract`: crossings, contours, suggestive contours, edge lines |
//! | `feature_fields.wgsl` | [`linedraw_core::extract::features::FeatureFields`] (q1, t1, D_t1 q1, shtest) |
//! | `features.wgsl` | [`linedraw_core::extract::features`]: ridges, apparent ridges, highlights, isolines |
//! | `args.wgsl` | none (the indirect draw arguments of the line pass) |
//! | `raster_view.wgsl` | [`linedraw_core::view::camera::Projector`] and [`linedraw_core::raster::DrawOptions`] (the render uniform) |
//! | `depth.wgsl` | `linedraw_core::raster`'s depth buffer and shading (pass 1) |
//! | `lines.wgsl` | `linedraw_core::raster`'s line rasteriser (pass 2) |

#![warn(missing_docs)]

mod context;
mod error;
mod extractor;
mod features;
mod pipelines;
pub mod render;
mod segments;
pub mod shaders;
mod surface;
mod timestamp_trust;
mod timestamps;
mod uniforms;

pub use context::{GpuContext, check_adapter};
pub use error::GpuError;
pub use extractor::{FeatureFieldsReadback, GpuExtractor};
pub use pipelines::WORKGROUP_SIZE;
pub use segments::{GPU_LINE_TYPES, GpuSegment, sort_segments};
pub use shaders::{
    ARGS_WGSL, EXTRACT_WGSL, FEATURE_FIELDS_WGSL, FEATURES_WGSL, FIELDS_WGSL, PRELUDE_WGSL,
    SEGMENTS_WGSL,
};
pub use surface::{GpuSurface, UploadOptions};
pub use timestamp_trust::timestamps_trusted_on;
pub use timestamps::PassTimings;
pub use wgpu;
