//! Stage 2, preparation: the prepared [`Surface`], everything computed once per mesh before any
//! view (DESIGN.md, "Preparation"): normals ([`normals`]), Voronoi point areas
//! ([`pointareas`]), curvatures and their derivatives ([`curvature`], with the small solver of
//! [`linalg`] and the eight-lane arithmetic of [`lanes`]), the bounding sphere ([`bsphere`]), the feature size ([`feature_size()`](feature_size::feature_size)), the
//! dihedral angles and material sides of the edges ([`edges`], on first use) and the per-vertex
//! inputs of the per-view kernel ([`view_inputs`]). The normals' and both curvature passes
//! make their per-vertex sums face by face, as trimesh2's loops do, in parallel parts of the
//! faces with the same bits as the serial loop (the crate's `face_order` module). The
//! connectivity is built here too, by [`crate::mesh::topology`].
//!
//! This stage imports only the mesh stage and the shared leaf modules; the view-independent
//! lines that the extraction computes from a `Surface` (intersection lines) are cached in it
//! by the extraction stage ([`Surface::intersections`]).

pub mod bsphere;
pub mod curvature;
pub mod edges;
pub(crate) mod face_order;
pub mod feature_size;
pub mod lanes;
pub mod linalg;
pub mod normals;
pub mod pointareas;
pub mod view_inputs;

use crate::lines::Segment;
use crate::mesh::Mesh;
use crate::mesh::topology::{CornerLists, Topology};
use crate::mesh::vertex_order::VertexOrder;
use crate::prepare::bsphere::{Sphere, smallest_enclosing_sphere};
use crate::prepare::curvature::{curvatures_with, dcurv_with};
use crate::prepare::edges::EdgeLines;
use crate::prepare::face_order::FaceParts;
use crate::prepare::feature_size::feature_size_of;
use crate::prepare::normals::{normalize_or_x, vertex_normals_and_areas_with};
use crate::prepare::pointareas::{corner_areas, corner_weights, point_areas};
use crate::prepare::view_inputs::ViewInputs;
use crate::spatial::bvh::Bvh;
use glam::Vec3;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// A mesh with its per-vertex differential quantities, object space.
#[derive(Clone, Debug, Default)]
pub struct Surface {
    /// Vertex positions, object space, in the surface's vertex order (the file's, or the order
    /// of first use: [`Topology::file_vertex_ids`]).
    positions: Vec<Vec3>,
    /// Triangles (surface vertex ids), counter-clockwise, in file order. Invariant: every
    /// index is below `positions.len()` (the preparation's first pass,
    /// [`VertexOrder::renumber_first_use`] or else [`CornerLists::build`], reads every corner
    /// by a checked index and panics otherwise); the extraction's sign scan relies on it to
    /// read unchecked.
    faces: Vec<[u32; 3]>,
    /// Connectivity.
    topology: Topology,
    /// Per-face group ids from the file ([`Mesh::groups`]), if it had them.
    groups: Option<Vec<u32>>,
    /// Smallest enclosing sphere of all vertices.
    bsphere: Sphere,
    /// rtsc's feature size (object units): thresholds are given in multiples of it.
    feature_size: f32,
    /// The per-vertex quantities (normals from the file if it had them, else trimesh2's
    /// weighting; principal curvatures and directions; the derivative of curvature), one
    /// array per scalar: the per-view kernel's inputs and the only copy the surface keeps.
    view_inputs: ViewInputs,
    /// Wall-clock time of each preparation stage.
    timings: PrepareTimings,
    /// The vertex → corner lists, made again on first use ([`Surface::corner_lists`]): the
    /// preparation drops its own (14 bytes a face) once the edges are built.
    corner_lists: OnceLock<CornerLists>,
    /// The ray-casting hierarchy over the faces, built on first use ([`Surface::bvh`]).
    bvh: OnceLock<Bvh>,
    /// The intersection lines, computed on first use ([`Surface::intersections`]).
    intersections: OnceLock<Vec<Segment>>,
    /// Dihedral angles and material sides, computed on first use ([`Surface::edge_lines`]).
    edge_lines: OnceLock<EdgeLines>,
}

/// How long each preparation stage took.
#[derive(Clone, Copy, Debug, Default)]
pub struct PrepareTimings {
    /// Topology: the vertex → corner lists at the start and the edges near the end, added up
    /// (the component count is left to [`Topology::components`]).
    pub topology: Duration,
    /// Normals and Voronoi areas.
    pub normals: Duration,
    /// Curvatures and principal directions.
    pub curvature: Duration,
    /// Derivative of curvature.
    pub dcurv: Duration,
    /// Bounding sphere (computed beside the topology, so it overlaps that stage).
    pub bsphere: Duration,
    /// The whole preparation, wall clock.
    pub total: Duration,
}

/// The stages of [`Surface::prepare`], in the order they run, as reported to the observer of
/// [`Surface::prepare_with_progress`] (a progress bar's steps).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PrepareStage {
    /// Connectivity (the vertex → corner lists), beside the bounding sphere.
    Topology,
    /// Vertex normals and Voronoi point areas.
    Normals,
    /// Principal curvatures and directions.
    Curvature,
    /// Derivative of curvature.
    Dcurv,
    /// The edges, then the feature size and the per-view kernel's inputs.
    ViewInputs,
}

impl PrepareStage {
    /// Every stage, in order.
    pub const ALL: [PrepareStage; 5] = [
        PrepareStage::Topology,
        PrepareStage::Normals,
        PrepareStage::Curvature,
        PrepareStage::Dcurv,
        PrepareStage::ViewInputs,
    ];

    /// A short name for a progress display ("curvatures").
    pub fn name(self) -> &'static str {
        match self {
            PrepareStage::Topology => "topology",
            PrepareStage::Normals => "normals and point areas",
            PrepareStage::Curvature => "curvatures",
            PrepareStage::Dcurv => "curvature derivatives",
            PrepareStage::ViewInputs => "edges and view inputs",
        }
    }

    /// Position in [`Self::ALL`], from 0.
    pub fn index(self) -> usize {
        self as usize
    }
}

impl Surface {
    /// Prepares a mesh (in parallel on the current rayon pool). Results do not depend on the
    /// number of threads. Where the mesh has [`Self::RENUMBER_MIN_VERTICES`] or more and the
    /// file's vertex order is not the order the faces first use them in, the surface keeps
    /// its vertices in the latter ([`Self::file_vertex_ids`]), for locality; nothing else
    /// changes ([`Self::prepare_in_file_order`]).
    pub fn prepare(mesh: Mesh) -> Surface {
        Self::prepare_with_progress(mesh, |_| {})
    }

    /// [`Self::prepare`], calling `progress` as each stage ([`PrepareStage`]) begins, in the
    /// order of [`PrepareStage::ALL`], each once, on the calling thread. The result is the
    /// same as `prepare`'s.
    pub fn prepare_with_progress(mesh: Mesh, progress: impl FnMut(PrepareStage)) -> Surface {
        let renumber = mesh.vertex_count() >= Self::RENUMBER_MIN_VERTICES;
        Self::prepare_in_order(mesh, renumber, progress)
    }

    /// The vertex count from which [`Self::prepare`] renumbers vertices that the file does not
    /// list in order of first use (2^18: below it the per-vertex arrays mostly stay in the
    /// cache, and the renumbering costs about what it saves; the 70k-face Stanford bunny
    /// prepares 1 ms slower renumbered, the 4.4M-face bunny of three Loop levels faster).
    pub const RENUMBER_MIN_VERTICES: usize = 1 << 18;

    /// [`Self::prepare`] with the vertices renumbered in order of first use by the faces
    /// wherever the file's order differs, whatever the mesh's size (see
    /// [`Self::prepare_in_file_order`]).
    pub fn prepare_in_first_use_order(mesh: Mesh) -> Surface {
        Self::prepare_in_order(mesh, true, |_| {})
    }

    /// [`Self::prepare`] keeping the file's vertex order, so that the surface's per-vertex
    /// arrays are indexed by the file's vertex ids ([`Self::file_vertex_ids`] is `None`).
    /// [`Self::prepare`] renumbers the vertices of large meshes in order of first use by the
    /// faces where the file's order differs, for locality ([`Self::prepare_in_first_use_order`]
    /// at any size); all give the same values at each vertex, the same edges and the same
    /// lines and drawings, bit for bit, and this one prepares large meshes whose vertex order
    /// scatters more slowly.
    pub fn prepare_in_file_order(mesh: Mesh) -> Surface {
        Self::prepare_in_order(mesh, false, |_| {})
    }

    /// [`Self::prepare_with_progress`], renumbering the vertices in order of first use
    /// ([`VertexOrder`]) where `renumber` is set, else keeping the file's order.
    fn prepare_in_order(
        mesh: Mesh,
        renumber: bool,
        mut progress: impl FnMut(PrepareStage),
    ) -> Surface {
        let Mesh {
            positions: file_positions,
            mut faces,
            normals: file_normals,
            groups,
        } = mesh;
        let nv = file_positions.len();
        let t0 = Instant::now();
        progress(PrepareStage::Topology);
        // Stages with sequential parts run beside each other: the bounding sphere (of the
        // file's positions in the file's order, which its result depends on) beside the
        // renumbering and the vertex → corner lists. The edges come after the curvature
        // passes have freed their temporaries, and before the view inputs: a lower peak of
        // memory.
        let ((order, moved, corners), (bsphere, bsphere_time)) = rayon::join(
            || {
                let order = renumber
                    .then(|| VertexOrder::renumber_first_use(nv, &mut faces))
                    .flatten();
                let moved = order.as_ref().map(|o| o.to_surface(&file_positions));
                (order, moved, CornerLists::build(nv, &faces))
            },
            || {
                let t = Instant::now();
                (smallest_enclosing_sphere(&file_positions), t.elapsed())
            },
        );
        let positions = moved.unwrap_or(file_positions);
        let file_normals = match (file_normals, &order) {
            (Some(n), Some(o)) if n.len() == nv => Some(o.to_surface(&n)),
            (n, _) => n,
        };
        let t1 = Instant::now();
        progress(PrepareStage::Normals);
        let groups = groups.filter(|g| g.len() == faces.len());
        // How the three face-by-face passes cut the faces in parts, worked out once.
        let parts = FaceParts::new(faces.len(), &corners);
        let (normals, ca, point_areas) = match file_normals {
            Some(n) if n.len() == nv => {
                let (normals, ca) = rayon::join(
                    || n.into_iter().map(normalize_or_x).collect(),
                    || corner_areas(&positions, &faces),
                );
                let pa = point_areas(&ca, &corners, nv);
                (normals, ca, pa)
            }
            _ => {
                // The corner areas made and the point areas summed in the normals' pass over
                // the faces.
                let (normals, pa, ca) = vertex_normals_and_areas_with(&positions, &faces, &parts);
                (normals, ca, pa)
            }
        };
        // The curvature sums weigh each corner by its share of its vertex's point area: the
        // shares replace the corner areas, and the point areas go.
        let weights = corner_weights(ca, &point_areas, &faces);
        drop(point_areas);
        let t2 = Instant::now();
        progress(PrepareStage::Curvature);
        let curvature = curvatures_with(&positions, &faces, &normals, &weights, &corners, &parts);
        let t3 = Instant::now();
        progress(PrepareStage::Dcurv);
        let dcurv = dcurv_with(&positions, &faces, &normals, &curvature, &weights, &parts);
        drop((weights, parts));
        let t4 = Instant::now();
        progress(PrepareStage::ViewInputs);
        // The edges from the corner lists, which are dropped on the way: the few lines that
        // need them after the preparation make them again ([`Surface::corner_lists`]).
        // rtsc's samples of vertices by their file numbers.
        let (c1, c2) = (&curvature.curv1, &curvature.curv2);
        let feature_size = feature_size_of(
            nv,
            |i| {
                let v = order.as_ref().map_or(i, |o| o.surface_of[i] as usize);
                (c1[v], c2[v])
            },
            bsphere.radius,
        );
        let topology = Topology::from_corners_numbered(corners, &faces, order);
        let edge_time = t4.elapsed();
        let view_inputs = ViewInputs::new(&positions, normals, curvature, dcurv);
        let t5 = Instant::now();
        Surface {
            view_inputs,
            positions,
            faces,
            topology,
            groups,
            bsphere,
            feature_size,
            timings: PrepareTimings {
                topology: t1 - t0 + edge_time,
                normals: t2 - t1,
                curvature: t3 - t2,
                dcurv: t4 - t3,
                bsphere: bsphere_time,
                total: t5 - t0,
            },
            corner_lists: OnceLock::new(),
            bvh: OnceLock::new(),
            intersections: OnceLock::new(),
            edge_lines: OnceLock::new(),
        }
    }

    /// Dihedral angles and material sides of the mesh edges (creases, material boundaries),
    /// computed on the first call (in parallel) and kept: only drawings with those lines pay
    /// for them.
    pub fn edge_lines(&self) -> &EdgeLines {
        self.edge_lines.get_or_init(|| {
            EdgeLines::build(
                &self.positions,
                &self.faces,
                &self.topology,
                self.groups.as_deref(),
            )
        })
    }

    /// The vertex → corner lists (each vertex's corners in increasing order), made on the
    /// first call (in parallel, the same lists as the preparation's) and kept: the
    /// preparation does not keep its own, so only the lines that walk around vertices
    /// (apparent ridges, crease silhouettes) pay for them.
    pub fn corner_lists(&self) -> &CornerLists {
        self.corner_lists
            .get_or_init(|| CornerLists::build(self.positions.len(), &self.faces))
    }

    /// The vertex → corner lists if [`Self::corner_lists`] has made them.
    pub fn corner_lists_if_made(&self) -> Option<&CornerLists> {
        self.corner_lists.get()
    }

    /// The bounding-volume hierarchy over the faces (object space), built on the first call
    /// (in parallel) and kept.
    pub fn bvh(&self) -> &Bvh {
        self.bvh
            .get_or_init(|| Bvh::new(&self.positions, &self.faces))
    }

    /// Whether [`Self::bvh`] has been built (a drawing that needs it then costs no memory
    /// for it).
    pub fn has_bvh(&self) -> bool {
        self.bvh.get().is_some()
    }

    /// The slot that keeps the intersection lines once computed: they do not depend on the
    /// view. The extraction stage fills it on first use ([`Surface::intersections`], defined in
    /// [`crate::extract::intersect`]), so that this stage does not depend on that one.
    pub(crate) fn intersection_cache(&self) -> &OnceLock<Vec<Segment>> {
        &self.intersections
    }

    /// Vertex positions, object space, in the surface's vertex order: the file's, or the
    /// order of first use where the preparation renumbered the vertices
    /// ([`Self::file_vertex_ids`]).
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// Triangles (surface vertex ids, [`Self::positions`]' indices), counter-clockwise, in
    /// file order.
    pub fn faces(&self) -> &[[u32; 3]] {
        &self.faces
    }

    /// For each surface vertex, its index in the file, where the preparation renumbered the
    /// vertices in order of first use by the faces (for locality: [`crate::mesh::vertex_order`]);
    /// `None` where the surface keeps the file's order. Every per-vertex array of the surface
    /// ([`Self::positions`], [`Self::view_inputs`]) is in the surface's order; faces keep the
    /// file's order, and edges are numbered by the file's vertex ids either way (so that face
    /// and edge ids in segments are the file's).
    pub fn file_vertex_ids(&self) -> Option<&[u32]> {
        self.topology.file_vertex_ids()
    }

    /// The surface vertex of each file vertex, in file order (the inverse of
    /// [`Self::file_vertex_ids`]; `0..n` where the surface keeps the file's order): reads
    /// per-vertex arrays in the file's order, `positions()[order[i]]` for file vertex `i`.
    pub fn vertices_in_file_order(&self) -> Vec<u32> {
        match self.file_vertex_ids() {
            Some(ids) => crate::mesh::vertex_order::inverse(ids),
            None => (0..self.vertex_count() as u32).collect(),
        }
    }

    /// Connectivity.
    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// Per-face group ids from the file ([`Mesh::groups`]), if it had them.
    pub fn groups(&self) -> Option<&[u32]> {
        self.groups.as_deref()
    }

    /// Smallest enclosing sphere of all vertices, object space.
    pub fn bsphere(&self) -> &Sphere {
        &self.bsphere
    }

    /// rtsc's feature-size estimate (object units); a view may replace it
    /// ([`crate::FieldParams::feature_size`]).
    pub fn feature_size(&self) -> f32 {
        self.feature_size
    }

    /// The per-vertex quantities: unit normals, principal curvatures and directions, and the
    /// derivative of curvature, one array per scalar (the per-view kernel's inputs; its
    /// methods read one vertex's values, `view_inputs().normal(v)`).
    pub fn view_inputs(&self) -> &ViewInputs {
        &self.view_inputs
    }

    /// Wall-clock time of each preparation stage.
    pub fn timings(&self) -> &PrepareTimings {
        &self.timings
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of faces.
    pub fn face_count(&self) -> usize {
        self.faces.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_reports_each_stage_once_in_order_and_changes_nothing() {
        let mesh = crate::mesh::shapes::torus(1.0, 0.4, 24, 12);
        let mut seen = Vec::new();
        let a = Surface::prepare_with_progress(mesh.clone(), |s| seen.push(s));
        assert_eq!(seen, PrepareStage::ALL);
        for (i, s) in PrepareStage::ALL.iter().enumerate() {
            assert_eq!(s.index(), i);
        }
        let b = Surface::prepare(mesh);
        assert_eq!(a.view_inputs, b.view_inputs);
        assert!(!a.view_inputs.is_empty());
        assert_eq!(a.feature_size, b.feature_size);
    }
}
