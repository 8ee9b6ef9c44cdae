//! Stage 1, the mesh: the triangle mesh as loaded from a file (positions and faces in file
//! order; the loaders are [`crate::io`]), built-in shapes ([`shapes`]), Loop subdivision
//! ([`subdivide`]), the mesh's connectivity ([`topology`], which subdivision and the
//! preparation both build) and the renumbering of its vertices in order of first use
//! ([`vertex_order`], which the preparation applies for locality).

pub mod shapes;
pub mod subdivide;
pub mod topology;
pub mod vertex_order;

use glam::Vec3;

/// A triangle mesh exactly as read from a file.
///
/// Vertex and face order are those of the file (polygons fan-triangulated in place, triangle
/// strips unrolled in order). Coordinates are in the file's own units and frame (object space).
/// Faces wind counter-clockwise seen from outside, as is the convention of every format read.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions, object space.
    pub positions: Vec<Vec3>,
    /// Triangles as indices into `positions`, counter-clockwise.
    pub faces: Vec<[u32; 3]>,
    /// Per-vertex unit normals stored in the file, if it had them for every vertex
    /// (kept by preparation instead of computing them).
    pub normals: Option<Vec<Vec3>>,
    /// Per-face group id (material or group), one per face, if the file names groups: OBJ
    /// `usemtl` (or, in files without any `usemtl`, `g` / `o`), or a PLY integer face property
    /// (see [`crate::io`]). Ids number the distinct names in order of first appearance; faces
    /// before the first statement form a group of their own. Edges between faces of different
    /// groups are material boundaries ([`crate::LineType::Material`]). `None` costs nothing.
    pub groups: Option<Vec<u32>>,
}

impl Mesh {
    /// A mesh from positions and faces, with no stored normals.
    pub fn new(positions: Vec<Vec3>, faces: Vec<[u32; 3]>) -> Self {
        Self {
            positions,
            faces,
            normals: None,
            groups: None,
        }
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn face_count(&self) -> usize {
        self.faces.len()
    }

    /// Bytes its arrays hold (positions, faces, stored normals, groups; allocated room
    /// included): what a job on a mesh already loaded holds of its need
    /// ([`crate::memory::check_holding`]).
    pub fn heap_bytes(&self) -> u64 {
        let bytes = |cap: usize, size: usize| (cap * size) as u64;
        bytes(self.positions.capacity(), 12)
            + bytes(self.faces.capacity(), 12)
            + self.normals.as_ref().map_or(0, |n| bytes(n.capacity(), 12))
            + self.groups.as_ref().map_or(0, |g| bytes(g.capacity(), 4))
    }
}
