//! linedraw-core: line drawings of triangle meshes in object space, on every CPU core.
//!
//! The data flow follows "Smooth Line Drawing on Graphics Hardware" (Zhao et al. 2009):
//!
//! ```text
//! file --io::load--> Mesh --Surface::prepare--> Surface --ViewFields::compute--> ViewFields
//!      --Extractor::extract--> Segments --visibility--> visible/hidden pieces --> SVG / PNG
//! ```
//!
//! Object space is the mesh file's own frame and units. Image space is pixels, origin top-left,
//! y down (see [`camera`]).

pub mod camera;
pub mod error;
pub mod io;
pub mod lines;
pub mod mesh;
pub mod models;
pub mod output;
pub mod render;

pub use camera::{Camera, Projection, Viewpoint};
pub use error::{LoadError, WriteError};
pub use lines::{LineType, NO_EDGE, Segment};
pub use mesh::Mesh;
