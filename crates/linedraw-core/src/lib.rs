//! linedraw-core: line drawings of triangle meshes in object space, on every CPU core.
//!
//! The data flow follows "Smooth Line Drawing on Graphics Hardware" (Zhao et al. 2009); the
//! modules are folders by pipeline stage, in this order, and a stage imports only from earlier
//! stages and from the shared leaf modules ([`error`], [`lines`], [`output`] and the spatial
//! index; `tests/module_graph.rs` checks it):
//!
//! ```text
//! file --io::load--> Mesh (mesh: shapes, subdivide, topology)
//!      --prepare: Surface::prepare--> Surface (normals, point areas, curvature, bsphere,
//!                                              feature size, edges, view inputs)
//!      --view: ViewFields::compute(Viewpoint from view::camera)--> ViewFields
//!      --extract: Extractor::extract_all (crossing, face, features; global: intersect,
//!                 silhouette)--> Segments
//!      --visibility (render, vector)--> visible/hidden pieces --> SVG / PDF / PNG (export)
//! ```
//!
//! Object space is the mesh file's own frame and units. Image space is pixels, origin top-left,
//! y down (see [`view::camera`]).

#![warn(missing_docs)]

pub mod error;
pub mod lines;
pub mod output;

pub mod io;
pub mod mesh;

pub mod prepare;

pub mod view;

pub mod extract;

pub mod export;
pub mod render;
pub mod vector;

pub use error::{LoadError, WriteError};
pub use extract::{ExtractParams, Extractor};
pub use lines::{LineSet, LineType, NO_EDGE, Segment};
pub use mesh::Mesh;
pub use prepare::Surface;
pub use view::camera::{Camera, Projection, Viewpoint};
pub use view::{FieldParams, ViewFields};
