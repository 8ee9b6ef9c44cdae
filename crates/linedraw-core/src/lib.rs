//! linedraw-core: line drawings of triangle meshes in object space, on every CPU core.
//!
//! The data flow follows "Smooth Line Drawing on Graphics Hardware" (Zhao et al. 2009); the
//! modules are folders by pipeline stage, in this order, and a stage imports only from earlier
//! stages and from the shared leaf modules ([`error`], [`lines`], [`output`], [`params`] and
//! the spatial index [`spatial`]; `tests/module_graph.rs` checks it):
//!
//! ```text
//! file --io::load--> Mesh (mesh: shapes, subdivide, topology)
//!      --prepare: Surface::prepare--> Surface (normals, point areas, curvature, bsphere,
//!                                              feature size, edges, view inputs)
//!      --view: ViewFields::compute(View from a Camera)--> ViewFields
//!      --extract: Extractor::extract_all (crossing, face, features; global: intersect,
//!                 silhouette)--> Segments
//!      --visibility (raster: depth buffer; vector: chains, ray casting)--> strokes
//!      --export--> SVG / PDF (vector) / PNG (raster)
//! ```
//!
//! Object space is the mesh file's own frame and units. Image space is pixels, origin top-left,
//! y down (see [`view::camera`]). Every parameter, default and threshold rule is in [`params`].
//!
//! # Example: a built-in shape's contours and suggestive contours as SVG
//!
//! ```
//! use linedraw_core::export::{ImageFormat, VectorSettings, export_image};
//! use linedraw_core::raster::DrawOptions;
//! use linedraw_core::{Camera, ExtractParams, FieldParams, Light, Surface, View};
//! use linedraw_core::{extract::extract_view, io};
//!
//! let (_, mesh) = io::load_spec("builtin:blob")?;
//! let surf = Surface::prepare(mesh);
//! let b = surf.bsphere();
//! let cam = Camera::rtsc_default(b.center, b.radius, 800, 600);
//! let view = View::from_camera(&cam, b.center, Light::HEADLIGHT);
//! // Contours, suggestive contours and boundaries with rtsc's thresholds.
//! let segs = extract_view(&surf, &view, FieldParams::DEFAULT, &ExtractParams::DEFAULT);
//! assert!(!segs.is_empty());
//! let svg = export_image(
//!     &surf,
//!     &segs,
//!     &cam,
//!     &DrawOptions::default(),
//!     &VectorSettings::default(),
//!     ImageFormat::Svg,
//! )?;
//! let text = String::from_utf8(svg.bytes).unwrap();
//! assert!(text.starts_with("<svg") || text.starts_with("<?xml"));
//! assert!(text.contains("<path"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

pub mod alloc;
pub mod error;
pub mod lines;
pub mod memory;
pub mod output;
pub mod params;
pub(crate) mod prefetch;
pub mod spatial;

pub mod io;
pub mod mesh;

pub mod prepare;

pub mod view;

pub mod extract;

pub mod raster;
pub mod vector;

pub mod export;

pub use error::{LoadError, WriteError};
pub use extract::{ExtractParams, Extractor};
pub use lines::{LineSet, LineType, NO_EDGE, Segment};
pub use mesh::Mesh;
pub use params::{ExtractThresholds, FieldThresholds, ParamError};
pub use prepare::Surface;
pub use view::camera::{Camera, CameraError, Light, LightFrame, Projection, View, Viewpoint};
pub use view::{FieldParams, ViewFields};
