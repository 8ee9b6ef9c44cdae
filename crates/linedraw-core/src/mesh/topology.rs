//! Mesh connectivity: vertex→corner adjacency, unique edges, boundary and non-manifold edges,
//! connected components.
//!
//! A *corner* is a (face, slot) pair numbered `3 * face + slot`; corner `c` is vertex
//! `faces[c / 3][c % 3]`. Edge `j` of a face joins its corners `j` and `(j + 1) % 3`.

use crate::prefetch;
use rayon::prelude::*;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicU32, Ordering};

/// Connectivity of a triangle mesh, computed once.
#[derive(Clone, Debug, Default)]
pub struct Topology {
    /// CSR offsets into [`Topology::vertex_corners`]: the corners of vertex `v` are
    /// `vertex_corners[corner_offsets[v]..corner_offsets[v + 1]]`, in increasing corner order.
    pub corner_offsets: Vec<u32>,
    /// Corners (`3 * face + slot`) grouped by vertex.
    pub vertex_corners: Vec<u32>,
    /// Unique undirected edges as (smaller, larger) vertex index, sorted.
    pub edges: Vec<[u32; 2]>,
    /// Number of face sides on each edge: 1 = boundary, 2 = manifold interior, > 2 =
    /// non-manifold; counted up to 255 (an edge of more sides reads 255: a byte an edge, as
    /// nothing needs more than "more than two").
    pub edge_faces: Vec<u8>,
    /// For each face, the edge index of its sides (corner j to corner j + 1).
    pub face_edges: Vec<[u32; 3]>,
    /// For each face, bit j set when its side j (corner j to corner j + 1) is a boundary edge.
    pub boundary_sides: Vec<u8>,
    /// Vertices used by no face.
    pub unreferenced_vertices: usize,
    /// Edges with exactly one face.
    pub boundary_edges: usize,
    /// Edges with more than two faces.
    pub nonmanifold_edges: usize,
    /// Connected components, counted on the first call of [`Self::components`].
    components: OnceLock<usize>,
}

impl Topology {
    /// Builds the connectivity of `faces` over `vertex_count` vertices. Every index must be
    /// below `vertex_count` (the loaders guarantee it).
    pub fn build(vertex_count: usize, faces: &[[u32; 3]]) -> Topology {
        let mut t = Topology::corners_only(vertex_count, faces);
        t.add_edges(faces);
        t
    }

    /// The vertex → corner lists alone, with the count of unreferenced vertices: what the
    /// per-vertex passes of the preparation read. The edge fields stay empty until
    /// [`Self::add_edges`] (the preparation adds them after its curvature passes,
    /// so that the edge arrays and those passes' temporaries are not held at once).
    pub fn corners_only(vertex_count: usize, faces: &[[u32; 3]]) -> Topology {
        let (corner_offsets, vertex_corners) = vertex_corner_csr(vertex_count, faces);
        let unreferenced_vertices = corner_offsets.windows(2).filter(|w| w[0] == w[1]).count();
        Topology {
            corner_offsets,
            vertex_corners,
            unreferenced_vertices,
            ..Topology::default()
        }
    }

    /// Adds the edges (`edges`, `edge_faces`, `face_edges`, `boundary_sides` and their
    /// counts) to a [`Self::corners_only`] topology of the same `faces`.
    pub fn add_edges(&mut self, faces: &[[u32; 3]]) {
        let (edges, edge_faces, face_edges, boundary_sides) = build_edges(self, faces);
        self.boundary_edges = edge_faces.iter().filter(|&&n| n == 1).count();
        self.nonmanifold_edges = edge_faces.iter().filter(|&&n| n > 2).count();
        self.components = OnceLock::new();
        self.edges = edges;
        self.edge_faces = edge_faces;
        self.face_edges = face_edges;
        self.boundary_sides = boundary_sides;
    }

    /// The corners of vertex `v` (see the module docs).
    #[inline]
    pub fn corners(&self, v: usize) -> &[u32] {
        &self.vertex_corners[self.corner_offsets[v] as usize..self.corner_offsets[v + 1] as usize]
    }

    /// The faces of vertex `v`'s corners, in corner order, or none where `v` is not a vertex
    /// (as for a pass that looks ahead of its vertex).
    #[inline]
    pub fn faces_of(&self, v: usize) -> impl DoubleEndedIterator<Item = usize> + '_ {
        let corners = if v + 1 < self.corner_offsets.len() {
            self.corners(v)
        } else {
            &[]
        };
        corners.iter().map(|&c| c as usize / 3)
    }

    /// The number of connected components (faces linked through shared vertices; vertices of
    /// no face count for none), counted over the edges on the first call (a union-find, one
    /// thread) and kept: only `info` and the tests ask, so the preparation does not pay. Zero
    /// before [`Self::add_edges`].
    pub fn components(&self) -> usize {
        if self.edges.is_empty() {
            return 0;
        }
        *self.components.get_or_init(|| {
            count_components(
                self.corner_offsets.len().saturating_sub(1),
                &self.edges,
                &self.corner_offsets,
            )
        })
    }

    /// True if edge `e` has exactly one face.
    #[inline]
    pub fn is_boundary(&self, e: u32) -> bool {
        self.edge_faces[e as usize] == 1
    }
}

/// The edge arrays of a [`Topology`]: `edges`, `edge_faces`, `face_edges`, `boundary_sides`.
type Edges = (Vec<[u32; 2]>, Vec<u8>, Vec<[u32; 3]>, Vec<u8>);

/// Vertices per parallel block of the edge construction.
const BLOCK: usize = 1024;

/// The larger-numbered neighbours of `v` across its face sides, sorted, with repeats (one per
/// face side): each side is listed at its smaller vertex only (a side from a vertex to itself
/// once).
fn upper_neighbours(v: usize, faces: &[[u32; 3]], corners: &[u32], out: &mut Vec<u32>) {
    out.clear();
    let vv = v as u32;
    for &c in corners {
        let (f, j) = (c as usize / 3, c as usize % 3);
        let (next, prev) = (faces[f][(j + 1) % 3], faces[f][(j + 2) % 3]);
        if next >= vv {
            out.push(next);
        }
        if prev > vv {
            out.push(prev);
        }
    }
    out.sort_unstable();
}

/// Edges sorted by (smaller, larger) vertex, each edge's face count, each face's edge ids and
/// boundary-side bits. One parallel pass over blocks of vertices lists each vertex's edges to
/// larger-numbered neighbours (in order, with their face counts) and where they start in the
/// block's list; the blocks' lists are concatenated. Then each face side finds its edge among
/// the few of its smaller vertex (a pass over faces that reads only vertex-ordered arrays, no
/// per-side table). `topo` holds the vertex → corner lists of `faces`.
fn build_edges(topo: &Topology, faces: &[[u32; 3]]) -> Edges {
    let vertex_count = topo.corner_offsets.len().saturating_sub(1);
    let corner_offsets = &topo.corner_offsets;
    // first[v]: the index of vertex v's first edge (block-local until the blocks are joined);
    // first[vertex_count]: the edge count.
    let mut first = vec![0u32; vertex_count + 1];
    let parts: Vec<(Vec<[u32; 2]>, Vec<u8>)> = first[..vertex_count]
        .par_chunks_mut(BLOCK)
        .enumerate()
        .map_init(Vec::new, |nb, (b, first)| {
            let start = b * BLOCK;
            let end = start + first.len();
            let sides = corner_offsets[end] - corner_offsets[start];
            let (mut e, mut n) = (
                Vec::with_capacity(sides as usize / 2 + 16),
                Vec::with_capacity(sides as usize / 2 + 16),
            );
            for (v, fv) in (start..end).zip(first.iter_mut()) {
                for f in topo.faces_of(v + prefetch::AHEAD) {
                    prefetch::hint(faces.get(f));
                }
                *fv = e.len() as u32;
                upper_neighbours(v, faces, topo.corners(v), nb);
                for (i, &w) in nb.iter().enumerate() {
                    if i == 0 || nb[i - 1] != w {
                        e.push([v as u32, w]);
                        n.push(0u8);
                    }
                    let k = n.last_mut().expect("an edge was pushed");
                    *k = k.saturating_add(1);
                }
            }
            (e, n)
        })
        .collect();
    // The blocks' lists end to end, and their vertices' first edges made global.
    let total: usize = parts.iter().map(|p| p.0.len()).sum();
    let (mut edges, mut edge_faces) = (Vec::with_capacity(total), Vec::with_capacity(total));
    let mut block_first = Vec::with_capacity(parts.len());
    for (e, n) in &parts {
        block_first.push(edges.len() as u32);
        edges.extend_from_slice(e);
        edge_faces.extend_from_slice(n);
    }
    drop(parts);
    first[..vertex_count]
        .par_chunks_mut(BLOCK)
        .zip(&block_first)
        .for_each(|(fv, &b0)| fv.iter_mut().for_each(|x| *x += b0));
    first[vertex_count] = total as u32;
    let face_edges: Vec<[u32; 3]> = faces
        .par_iter()
        .map(|t| {
            std::array::from_fn(|j| {
                let (a, b) = (t[j], t[(j + 1) % 3]);
                let (a, b) = (a.min(b), a.max(b));
                let (lo, hi) = (first[a as usize] as usize, first[a as usize + 1] as usize);
                // Every side was listed at its smaller vertex, so its edge is there.
                let k = edges[lo..hi]
                    .iter()
                    .position(|e| e[1] == b)
                    .expect("each face side has an edge");
                (lo + k) as u32
            })
        })
        .collect();
    let boundary_sides = face_edges
        .par_iter()
        .map(|fe| {
            (0..3).fold(0u8, |m, j| {
                m | ((edge_faces[fe[j] as usize] == 1) as u8) << j
            })
        })
        .collect();
    (edges, edge_faces, face_edges, boundary_sides)
}

/// Faces from which the vertex → corner lists are built in parallel.
const PARALLEL_CSR: usize = 1 << 16;

/// The most runs the parallel vertex → corner sort cuts the faces into (each holds a count
/// per vertex: 4 bytes a vertex a run).
const CSR_RUNS: usize = 8;

/// Vertex→corner adjacency in CSR form, corners in increasing order (a counting sort). From
/// [`PARALLEL_CSR`] faces, on more than one thread, the faces are cut into one run per thread
/// (at most [`CSR_RUNS`]): each run counts its vertices' corners, every vertex's slots are
/// shared out run by run (run 0's first), and each run fills its slots in face order, so that
/// each vertex's list comes out in increasing order as from the serial sort.
fn vertex_corner_csr(vertex_count: usize, faces: &[[u32; 3]]) -> (Vec<u32>, Vec<u32>) {
    let runs = rayon::current_num_threads().min(CSR_RUNS);
    if faces.len() < PARALLEL_CSR || runs < 2 {
        return vertex_corner_csr_serial(vertex_count, faces);
    }
    let run_len = faces.len().div_ceil(runs);
    // Per run: its corner count of each vertex, turned below into its next slot for each.
    let mut next: Vec<Vec<u32>> = faces
        .par_chunks(run_len)
        .map(|run| {
            let mut count = vec![0u32; vertex_count];
            for t in run {
                for &v in t {
                    count[v as usize] += 1;
                }
            }
            count
        })
        .collect();
    // Each vertex's total count (in offsets[v + 1]), then the running sum.
    let mut offsets = vec![0u32; vertex_count + 1];
    for count in &next {
        offsets[1..]
            .par_iter_mut()
            .zip(count.par_iter())
            .for_each(|(o, &n)| *o += n);
    }
    for i in 0..vertex_count {
        offsets[i + 1] += offsets[i];
    }
    // Each run's first slot for each vertex: the vertex's offset plus the earlier runs'
    // counts.
    let mut first = offsets[..vertex_count].to_vec();
    for count in &mut next {
        count
            .par_iter_mut()
            .zip(first.par_iter_mut())
            .for_each(|(c, f)| {
                let n = *c;
                *c = *f;
                *f += n;
            });
    }
    drop(first);
    let slots: Vec<AtomicU32> = (0..3 * faces.len())
        .into_par_iter()
        .map(|_| AtomicU32::new(0))
        .collect();
    faces
        .par_chunks(run_len)
        .zip(next.par_iter_mut())
        .enumerate()
        .for_each(|(r, (run, next))| {
            let first = r * run_len;
            for (k, t) in run.iter().enumerate() {
                for (j, &v) in t.iter().enumerate() {
                    let slot = &mut next[v as usize];
                    // Each slot is written by one run only: a plain store.
                    slots[*slot as usize].store((3 * (first + k) + j) as u32, Ordering::Relaxed);
                    *slot += 1;
                }
            }
        });
    drop(next);
    let corners = slots.into_iter().map(AtomicU32::into_inner).collect();
    (offsets, corners)
}

/// [`vertex_corner_csr`] on one thread.
fn vertex_corner_csr_serial(vertex_count: usize, faces: &[[u32; 3]]) -> (Vec<u32>, Vec<u32>) {
    let mut offsets = vec![0u32; vertex_count + 1];
    for t in faces {
        for &v in t {
            offsets[v as usize + 1] += 1;
        }
    }
    for i in 0..vertex_count {
        offsets[i + 1] += offsets[i];
    }
    let mut fill = offsets.clone();
    let mut corners = vec![0u32; 3 * faces.len()];
    for (f, t) in faces.iter().enumerate() {
        for (j, &v) in t.iter().enumerate() {
            let slot = &mut fill[v as usize];
            corners[*slot as usize] = (3 * f + j) as u32;
            *slot += 1;
        }
    }
    (offsets, corners)
}

/// Connected components of the vertices joined by `edges` (a union-find), counting only
/// referenced vertices (those with corners in `offsets`): the components of the faces, since
/// every face's vertices are joined by its edges.
fn count_components(vertex_count: usize, edges: &[[u32; 2]], offsets: &[u32]) -> usize {
    let mut parent: Vec<u32> = (0..vertex_count as u32).collect();
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            let p = parent[parent[x as usize] as usize];
            parent[x as usize] = p;
            x = p;
        }
        x
    }
    for &[a, b] in edges {
        let (a, b) = (find(&mut parent, a), find(&mut parent, b));
        if a != b {
            parent[a.max(b) as usize] = a.min(b);
        }
    }
    (0..vertex_count)
        .filter(|&v| offsets[v] != offsets[v + 1] && find(&mut parent, v as u32) == v as u32)
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_triangles_square_and_a_separate_triangle() {
        // Square 0-1-2-3 as two faces, triangle 4-5-6 apart, vertex 7 unused.
        let faces = [[0, 1, 2], [0, 2, 3], [4, 5, 6]];
        let t = Topology::build(8, &faces);
        assert_eq!(t.edges.len(), 5 + 3);
        assert_eq!(t.boundary_edges, 4 + 3);
        assert_eq!(t.nonmanifold_edges, 0);
        assert_eq!(t.components(), 2);
        assert_eq!(t.unreferenced_vertices, 1);
        // The diagonal 0-2 is shared by both faces.
        let d = t.face_edges[0][2];
        assert_eq!(t.edges[d as usize], [0, 2]);
        assert_eq!(t.face_edges[1][0], d);
        assert_eq!(t.edge_faces[d as usize], 2);
        assert_eq!(t.corners(0), &[0, 3]);
        assert_eq!(t.corners(2), &[2, 4]);
        assert!(t.corners(7).is_empty());
    }

    /// Edges, face counts, face edge ids and boundary bits by the plain method: sort every
    /// face side's (smaller, larger) pair.
    fn reference_edges(faces: &[[u32; 3]]) -> Edges {
        let side = |t: &[u32; 3], j: usize| [t[j].min(t[(j + 1) % 3]), t[j].max(t[(j + 1) % 3])];
        let mut all: Vec<[u32; 2]> = faces
            .iter()
            .flat_map(|t| (0..3).map(|j| side(t, j)))
            .collect();
        all.sort();
        let mut edges: Vec<[u32; 2]> = Vec::new();
        let mut counts: Vec<u32> = Vec::new();
        for e in all {
            if edges.last() != Some(&e) {
                edges.push(e);
                counts.push(0);
            }
            *counts.last_mut().unwrap() += 1;
        }
        let face_edges: Vec<[u32; 3]> = faces
            .iter()
            .map(|t| std::array::from_fn(|j| edges.binary_search(&side(t, j)).unwrap() as u32))
            .collect();
        let bits = face_edges
            .iter()
            .map(|fe| (0..3).fold(0u8, |m, j| m | ((counts[fe[j] as usize] == 1) as u8) << j))
            .collect();
        let counts = counts.iter().map(|&n| n.min(255) as u8).collect();
        (edges, counts, face_edges, bits)
    }

    #[test]
    fn edges_match_sorting_every_face_side() {
        // A subdivided shape spans many blocks of vertices; a fan with repeated and degenerate
        // faces (a side from a vertex to itself, three faces on one edge) tests the corners.
        let blob = crate::mesh::shapes::builtin("blob").unwrap();
        let mut faces = blob.faces.clone();
        let n = blob.positions.len() as u32;
        faces.extend([
            [0, 1, 5],
            [1, 0, 5],
            [0, 0, 3],
            [2, 2, 2],
            [n - 1, 0, n - 2],
            [0, 1, 5],
        ]);
        // An edge of 300 faces: its count stops at 255, still non-manifold.
        faces.extend((0..300).map(|k| [7, 8, 9 + k % 5]));
        let t = Topology::build(blob.positions.len(), &faces);
        let (edges, counts, face_edges, bits) = reference_edges(&faces);
        assert!(t.corner_offsets.len() > 3 * BLOCK);
        assert_eq!(t.edges, edges);
        assert_eq!(t.edge_faces, counts);
        assert_eq!(t.face_edges, face_edges);
        assert_eq!(t.boundary_sides, bits);
    }

    /// The parallel vertex → corner sort gives the serial one's lists, for any thread count,
    /// on faces numbered in no spatial order (unreferenced vertices, repeated corners too).
    #[test]
    fn parallel_corner_lists_equal_the_serial_sort() {
        let nv = 40_000usize;
        let mut q: u64 = 7;
        let mut next = || {
            q ^= q << 13;
            q ^= q >> 7;
            q ^= q << 17;
            (q % nv as u64) as u32
        };
        let mut faces: Vec<[u32; 3]> = (0..PARALLEL_CSR + 1234)
            .map(|_| [next(), next(), next()])
            .collect();
        faces[17] = [5, 5, 5];
        let serial = vertex_corner_csr_serial(nv + 2, &faces);
        for threads in [2, 3, 8, 11] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let parallel = pool.install(|| vertex_corner_csr(nv + 2, &faces));
            assert!(parallel == serial, "{threads} threads");
        }
    }

    #[test]
    fn corners_then_edges_is_the_whole_build() {
        let blob = crate::mesh::shapes::builtin("blob").unwrap();
        let whole = Topology::build(blob.positions.len() + 3, &blob.faces);
        let mut t = Topology::corners_only(blob.positions.len() + 3, &blob.faces);
        assert_eq!(t.corner_offsets, whole.corner_offsets);
        assert_eq!(t.vertex_corners, whole.vertex_corners);
        assert_eq!(t.unreferenced_vertices, 3);
        assert!(t.edges.is_empty() && t.face_edges.is_empty() && t.components() == 0);
        t.add_edges(&blob.faces);
        assert_eq!(t.edges, whole.edges);
        assert_eq!(t.edge_faces, whole.edge_faces);
        assert_eq!(t.face_edges, whole.face_edges);
        assert_eq!(t.boundary_sides, whole.boundary_sides);
        assert_eq!(
            (t.boundary_edges, t.nonmanifold_edges, t.components()),
            (
                whole.boundary_edges,
                whole.nonmanifold_edges,
                whole.components()
            )
        );
        assert_eq!(t.components(), 1);
    }

    #[test]
    fn three_faces_on_one_edge_is_nonmanifold() {
        let faces = [[0, 1, 2], [1, 0, 3], [0, 1, 4]];
        let t = Topology::build(5, &faces);
        assert_eq!(t.nonmanifold_edges, 1);
        assert_eq!(t.boundary_edges, 6);
        assert_eq!(t.components(), 1);
    }
}
