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

pub mod bsphere;
pub mod camera;
pub mod coherence;
pub mod curvature;
pub mod edges;
pub mod error;
pub mod export;
pub mod extract;
pub mod feature_size;
pub mod features;
pub mod global;
pub mod intersect;
pub mod io;
pub mod linalg;
pub mod lines;
pub mod mesh;
pub mod models;
pub mod normals;
pub mod output;
pub mod params;
pub mod pointareas;
pub mod raster;
pub mod shapes;
pub mod silhouette;
pub mod spatial;
pub mod subdivide;
pub mod surface;
pub mod topology;
pub mod vector;
pub mod view;

pub use camera::{Camera, Light, LightFrame, Projection, View, Viewpoint};
pub use error::{LoadError, WriteError};
pub use extract::{ExtractParams, Extractor};
pub use lines::{LineSet, LineType, NO_EDGE, Segment};
pub use mesh::Mesh;
pub use params::{ExtractThresholds, FieldThresholds, ParamError};
pub use surface::Surface;
pub use view::{FieldParams, ViewFields};
