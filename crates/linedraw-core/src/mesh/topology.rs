//! Mesh connectivity: vertex→corner adjacency, unique edges, boundary and non-manifold edges,
//! connected components.
//!
//! A *corner* is a (face, slot) pair numbered `3 * face + slot`; corner `c` is vertex
//! `faces[c / 3][c % 3]`. Edge `j` of a face (its *side* j) joins its corners `j` and
//! `(j + 1) % 3`, and is named by the corner it starts at.
//!
//! The vertex → corner lists ([`CornerLists`], 14 bytes a face) are what the per-vertex
//! passes of the preparation read; a prepared surface does not keep them
//! ([`Surface::corner_lists`](crate::Surface::corner_lists) makes them again for the few lines
//! that need them). The [`Topology`] kept holds the edges: each edge's face count, each
//! face's edge ids and boundary sides (about 14.5 bytes a face); each edge's vertices are
//! found through its first face side, listed on first use ([`Topology::edge_sides`]).

use crate::alloc::zeros_written;
use crate::mesh::vertex_order::VertexOrder;
use crate::prefetch;
use rayon::prelude::*;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicU32, Ordering};

/// Vertex → corner adjacency in CSR form: the corners of vertex `v` are
/// `corners[offsets[v]..offsets[v + 1]]`, in increasing corner order (so their faces in
/// increasing face order, trimesh2's order).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct CornerLists {
    /// CSR offsets into [`CornerLists::corners`], one more than there are vertices.
    pub offsets: Vec<u32>,
    /// Corners (`3 * face + slot`) grouped by vertex.
    pub corners: Vec<u32>,
}

impl CornerLists {
    /// The corner lists of `faces` over `vertex_count` vertices (in parallel; the same lists
    /// for any thread count). Every index must be below `vertex_count` (the loaders guarantee
    /// it).
    pub fn build(vertex_count: usize, faces: &[[u32; 3]]) -> CornerLists {
        let (offsets, corners) = vertex_corner_csr(vertex_count, faces);
        CornerLists { offsets, corners }
    }

    /// Number of vertices.
    #[inline]
    pub fn vertex_count(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// The corners of vertex `v`, in increasing order.
    #[inline]
    pub fn corners(&self, v: usize) -> &[u32] {
        &self.corners[self.offsets[v] as usize..self.offsets[v + 1] as usize]
    }

    /// The faces of vertex `v`'s corners, in corner order, or none where `v` is not a vertex
    /// (as for a pass that looks ahead of its vertex).
    #[inline]
    pub fn faces_of(&self, v: usize) -> impl DoubleEndedIterator<Item = usize> + '_ {
        let corners = if v < self.vertex_count() {
            self.corners(v)
        } else {
            &[]
        };
        corners.iter().map(|&c| c as usize / 3)
    }

    /// Vertices used by no face.
    pub fn unreferenced(&self) -> usize {
        self.offsets.windows(2).filter(|w| w[0] == w[1]).count()
    }
}

/// Connectivity of a triangle mesh, computed once: its edges, in order of (smaller, larger)
/// vertex id.
#[derive(Clone, Debug, Default)]
pub struct Topology {
    /// Number of vertices (used or not).
    pub vertex_count: usize,
    /// Number of face sides on each edge (edges are numbered in order of their (smaller,
    /// larger) vertex id, [`Topology::edge`]): 1 = boundary, 2 = manifold interior, > 2 =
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
    /// The file's number of each vertex, where the faces were renumbered ([`VertexOrder`]);
    /// edges are numbered by these ([`Self::from_corners_numbered`]).
    file_ids: Option<Vec<u32>>,
    /// Each edge's first face side, listed on the first call of [`Self::edge_sides`].
    edge_sides: OnceLock<Vec<u32>>,
    /// Connected components, counted on the first call of [`Self::components`].
    components: OnceLock<usize>,
}

impl Topology {
    /// Builds the connectivity of `faces` over `vertex_count` vertices (the corner lists are
    /// made for it and dropped). Every index must be below `vertex_count` (the loaders
    /// guarantee it).
    pub fn build(vertex_count: usize, faces: &[[u32; 3]]) -> Topology {
        Topology::from_corners(CornerLists::build(vertex_count, faces), faces)
    }

    /// [`Self::build`] from the corner lists of the same `faces`, already made. They are
    /// dropped as soon as each vertex's edges are listed, before the edge arrays are joined:
    /// the two are not held at once.
    pub fn from_corners(lists: CornerLists, faces: &[[u32; 3]]) -> Topology {
        Self::from_corners_numbered(lists, faces, None)
    }

    /// [`Self::from_corners`] with the edges numbered as the faces' vertices were numbered
    /// before `order` renumbered them ([`VertexOrder`]; `faces` and `lists` in its surface
    /// numbers): the same edge ids, face counts and boundary sides as the topology of the
    /// faces in file numbers, face by face. `None` numbers them by `faces`' own vertex ids.
    /// The topology keeps the file's numbers (its [`VertexOrder::file_of`], read by
    /// [`Self::file_vertex_ids`]).
    pub fn from_corners_numbered(
        lists: CornerLists,
        faces: &[[u32; 3]],
        order: Option<VertexOrder>,
    ) -> Topology {
        let (vertex_count, unreferenced_vertices) = (lists.vertex_count(), lists.unreferenced());
        let ((edge_faces, face_edges, boundary_sides), file_ids) = match order {
            None => (build_edges(lists, faces), None),
            Some(o) => {
                assert_eq!(o.vertex_count(), vertex_count, "an order of these vertices");
                (build_edges_renumbered(lists, faces, &o), Some(o.file_of))
            }
        };
        Topology {
            vertex_count,
            boundary_edges: edge_faces.iter().filter(|&&n| n == 1).count(),
            nonmanifold_edges: edge_faces.iter().filter(|&&n| n > 2).count(),
            unreferenced_vertices,
            edge_faces,
            face_edges,
            boundary_sides,
            file_ids,
            edge_sides: OnceLock::new(),
            components: OnceLock::new(),
        }
    }

    /// For each vertex, its number in the file, where the faces the topology was built from
    /// renumbered the file's vertices ([`Self::from_corners_numbered`]); `None` where the
    /// faces' ids are the file's.
    pub fn file_vertex_ids(&self) -> Option<&[u32]> {
        self.file_ids.as_deref()
    }

    /// The file's number of vertex `v` (a face's id): what edges are numbered by, and what
    /// orders the vertices wherever an output's order depends on vertex ids.
    #[inline]
    pub fn file_number(&self, v: u32) -> u32 {
        self.file_ids.as_ref().map_or(v, |ids| ids[v as usize])
    }

    /// Number of edges.
    #[inline]
    pub fn edge_count(&self) -> usize {
        self.edge_faces.len()
    }

    /// For each edge, its first face side in face order, as the corner it starts at
    /// (`3 * face + j` for the side from corner j to corner j + 1), listed from
    /// [`Self::face_edges`] on the first call (one thread, one pass over the faces) and kept:
    /// drawing needs no edge's vertices, so the preparation does not list them (6 bytes a
    /// face).
    pub fn edge_sides(&self) -> &[u32] {
        self.edge_sides.get_or_init(|| {
            let mut sides = vec![u32::MAX; self.edge_count()];
            for (f, fe) in self.face_edges.iter().enumerate() {
                for (j, &e) in fe.iter().enumerate() {
                    let s = &mut sides[e as usize];
                    if *s == u32::MAX {
                        *s = (3 * f + j) as u32;
                    }
                }
            }
            sides
        })
    }

    /// The vertices of edge `e` as (smaller, larger) id, read from its first face side
    /// ([`Self::edge_sides`]) in `faces` (the faces the topology was built from).
    #[inline]
    pub fn edge(&self, e: usize, faces: &[[u32; 3]]) -> [u32; 2] {
        let s = self.edge_sides()[e] as usize;
        let t = faces[s / 3];
        let (a, b) = (t[s % 3], t[(s % 3 + 1) % 3]);
        [a.min(b), a.max(b)]
    }

    /// The number of connected components of `faces` (the faces the topology was built from;
    /// faces linked through shared vertices, vertices of no face count for none), counted on
    /// the first call (a union-find over the face sides, one thread) and kept: only `info` and
    /// the tests ask, so the preparation does not pay.
    pub fn components(&self, faces: &[[u32; 3]]) -> usize {
        *self
            .components
            .get_or_init(|| count_components(self.vertex_count, faces))
    }

    /// True if edge `e` has exactly one face.
    #[inline]
    pub fn is_boundary(&self, e: u32) -> bool {
        self.edge_faces[e as usize] == 1
    }
}

/// The edge arrays of a [`Topology`]: `edge_faces`, `face_edges`, `boundary_sides`.
type Edges = (Vec<u8>, Vec<[u32; 3]>, Vec<u8>);

/// Vertices per parallel block of the edge construction.
const BLOCK: usize = 1024;

/// Each face side at vertex `v` that `v` is the smaller vertex of by the numbers `number`
/// gives (the faces' own ids, or the file's before a [`VertexOrder`] renumbered them; a side
/// from a vertex to itself once), as `(larger vertex's number, side)` with the side
/// numbered `3 * face + j` (face `face`'s side j, from its corner j to corner j + 1), sorted
/// by the larger vertex: corner j of a face starts side j (to the next corner) and ends side
/// j + 2 (from the previous one).
fn upper_sides(
    v: usize,
    faces: &[[u32; 3]],
    corners: &[u32],
    number: impl Fn(u32) -> u32,
    out: &mut Vec<u64>,
) {
    out.clear();
    let vv = number(v as u32);
    for &c in corners {
        let (f, j) = (c as usize / 3, c as usize % 3);
        let (next, prev) = (number(faces[f][(j + 1) % 3]), number(faces[f][(j + 2) % 3]));
        if next >= vv {
            insert_sorted(out, u64::from(next) << 32 | u64::from(c));
        }
        if prev > vv {
            insert_sorted(out, u64::from(prev) << 32 | (3 * f + (j + 2) % 3) as u64);
        }
    }
}

/// Inserts `x` into the sorted `out` where it belongs (an insertion sort as the sides come: a
/// vertex has a handful, for which this costs less than sorting them after).
#[inline(always)]
fn insert_sorted(out: &mut Vec<u64>, x: u64) {
    let mut i = out.len();
    out.push(x);
    while i > 0 && out[i - 1] > x {
        out[i] = out[i - 1];
        i -= 1;
    }
    out[i] = x;
}

/// Each edge's face count (edges in order of (smaller, larger) vertex id), each face's edge ids
/// and boundary-side bits. One parallel pass over blocks of vertices lists each vertex's
/// sides to larger-numbered neighbours (in order), numbers its edges within the block, counts
/// their faces and writes each side's block-local edge id into its face's slot (each side is
/// listed at one vertex only, so each slot is written once); the corner lists are then
/// dropped, and a pass over the faces makes the ids global (adding the first edge of the
/// block of the side's smaller vertex) and sets the boundary bits.
fn build_edges(lists: CornerLists, faces: &[[u32; 3]]) -> Edges {
    let vertex_count = lists.vertex_count();
    let mut face_edges = vec![[0u32; 3]; faces.len()];
    let slots = as_atomic(face_edges.as_flattened_mut());
    // Per block of vertices: its edges' face counts.
    let counts: Vec<Vec<u8>> = (0..vertex_count.div_ceil(BLOCK))
        .into_par_iter()
        .map_init(Vec::new, |sides, b| {
            let (start, end) = (b * BLOCK, ((b + 1) * BLOCK).min(vertex_count));
            let n_sides = lists.offsets[end] - lists.offsets[start];
            let mut n: Vec<u8> = Vec::with_capacity(n_sides as usize / 2 + 16);
            for v in start..end {
                vertex_edges(v, &lists, faces, |w| w, slots, sides, &mut n, 0);
            }
            n
        })
        .collect();
    drop(lists);
    // The blocks' counts end to end; each block's first edge.
    let total: usize = counts.iter().map(Vec::len).sum();
    let mut edge_faces = Vec::with_capacity(total);
    let mut block_first = Vec::with_capacity(counts.len());
    for n in &counts {
        block_first.push(edge_faces.len() as u32);
        edge_faces.extend_from_slice(n);
    }
    drop(counts);
    let boundary_sides = global_ids(&mut face_edges, faces, |a, b| {
        block_first[a.min(b) as usize / BLOCK]
    });
    (edge_faces, face_edges, boundary_sides)
}

/// [`build_edges`] of faces that `order` renumbered, with the edges numbered as the file's
/// vertex numbers order them (the same edges as `build_edges` of the faces in file numbers).
/// The pass over blocks of vertices goes in the surface's order (the faces' locality), lists
/// each vertex's sides to neighbours of larger file number, counts their faces and writes
/// each side's rank among its vertex's edges into its slot; then each vertex's first edge is
/// the sum of the edge counts of the vertices of smaller file number (a pass in file order),
/// the face counts are laid out in file order, and the pass over the faces adds the first
/// edge of the side's vertex of smaller file number.
fn build_edges_renumbered(lists: CornerLists, faces: &[[u32; 3]], order: &VertexOrder) -> Edges {
    let (file_of, surface_of) = (&order.file_of, &order.surface_of);
    let number = |v: u32| file_of[v as usize];
    let vertex_count = lists.vertex_count();
    let mut face_edges = vec![[0u32; 3]; faces.len()];
    let slots = as_atomic(face_edges.as_flattened_mut());
    // Each vertex's number of edges to neighbours of larger file number, then (below) the
    // first of its edges' face counts in the surface-order list.
    let mut at = vec![0u32; vertex_count + 1];
    let counts: Vec<Vec<u8>> = at[..vertex_count]
        .par_chunks_mut(BLOCK)
        .enumerate()
        .map_init(Vec::new, |sides, (b, own)| {
            let (start, end) = (b * BLOCK, b * BLOCK + own.len());
            let n_sides = lists.offsets[end] - lists.offsets[start];
            let mut n: Vec<u8> = Vec::with_capacity(n_sides as usize / 2 + 16);
            for (v, k) in (start..end).zip(own.iter_mut()) {
                let first = n.len();
                vertex_edges(v, &lists, faces, number, slots, sides, &mut n, first);
                *k = (n.len() - first) as u32;
            }
            n
        })
        .collect();
    drop(lists);
    // Each file vertex's first edge: the edges of the vertices before it in file order.
    let mut file_first: Vec<u32> = surface_of
        .par_iter()
        .with_min_len(4096)
        .map(|&v| at[v as usize])
        .collect();
    let total = exclusive_sums(&mut file_first);
    // `at`: each vertex's first face count in the blocks' lists end to end.
    exclusive_sums(&mut at);
    let surface_counts = counts.concat();
    drop(counts);
    // The face counts in file order, in parallel over runs of file vertices.
    let mut edge_faces = vec![0u8; total as usize];
    let mut runs: Vec<(usize, &mut [u8])> = Vec::with_capacity(vertex_count.div_ceil(BLOCK));
    let mut rest: &mut [u8] = &mut edge_faces;
    for u in (0..vertex_count).step_by(BLOCK) {
        let end = file_first.get(u + BLOCK).map_or(total, |&e| e) - file_first[u];
        let (run, tail) = rest.split_at_mut(end as usize);
        runs.push((u, run));
        rest = tail;
    }
    runs.into_par_iter().for_each(|(u0, run)| {
        let mut out = 0;
        for &v in &surface_of[u0..(u0 + BLOCK).min(vertex_count)] {
            let c = &surface_counts[at[v as usize] as usize..at[v as usize + 1] as usize];
            run[out..out + c.len()].copy_from_slice(c);
            out += c.len();
        }
    });
    drop(surface_counts);
    // Each surface vertex's first edge, where its face counts' first was.
    let mut first_edge = at;
    first_edge.truncate(vertex_count);
    first_edge
        .par_iter_mut()
        .zip(file_of.par_iter())
        .with_min_len(4096)
        .for_each(|(e, &u)| *e = file_first[u as usize]);
    drop(file_first);
    let boundary_sides = global_ids(&mut face_edges, faces, |a, b| {
        first_edge[if number(a) <= number(b) { a } else { b } as usize]
    });
    (edge_faces, face_edges, boundary_sides)
}

/// Each count of `counts` replaced by the sum of those before it; returns the sum of all.
fn exclusive_sums(counts: &mut [u32]) -> u32 {
    let mut sum = 0u32;
    for a in counts.iter_mut() {
        (*a, sum) = (sum, sum + *a);
    }
    sum
}

/// The last pass of the edge builds: each side's slot (an id local to its smaller vertex's
/// block or vertex, with [`BOUNDARY_SLOT`]) made the global id by adding `first(a, b)`, the
/// first edge of that block or vertex for the side from `a` to `b`; returns each face's
/// boundary-side bits.
fn global_ids(
    face_edges: &mut [[u32; 3]],
    faces: &[[u32; 3]],
    first: impl Fn(u32, u32) -> u32 + Sync,
) -> Vec<u8> {
    face_edges
        .par_iter_mut()
        .zip(faces.par_iter())
        .map(|(fe, t)| {
            let mut bits = 0u8;
            for j in 0..3 {
                bits |= u8::from(fe[j] & BOUNDARY_SLOT != 0) << j;
                fe[j] = (fe[j] & !BOUNDARY_SLOT) + first(t[j], t[(j + 1) % 3]);
            }
            bits
        })
        .collect()
}

/// Vertex `v`'s edges to neighbours of larger number (`number`, as [`upper_sides`]), in order: each one's face count
/// pushed to `n`, each of its sides' slot given its index in `n` less `slot_base`, with
/// [`BOUNDARY_SLOT`] where it has one face (`sides` is a buffer). Asks the cache first for the faces and slots of the vertex [`prefetch::AHEAD`]
/// of `v`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn vertex_edges(
    v: usize,
    lists: &CornerLists,
    faces: &[[u32; 3]],
    number: impl Fn(u32) -> u32,
    slots: &[AtomicU32],
    sides: &mut Vec<u64>,
    n: &mut Vec<u8>,
    slot_base: usize,
) {
    for f in lists.faces_of(v + prefetch::AHEAD) {
        prefetch::hint(faces.get(f));
        // The face's edge-id slots, written below (each face's three share a line but at a
        // line's end).
        prefetch::hint(slots.get(3 * f));
    }
    upper_sides(v, faces, lists.corners(v), number, sides);
    // Each run of sides to one larger vertex is an edge: its face count (saturating at 255),
    // then its sides' slots.
    let mut i = 0;
    while i < sides.len() {
        let larger = sides[i] >> 32;
        let run = sides[i..]
            .iter()
            .take_while(|&&s| s >> 32 == larger)
            .count();
        let e = n.len();
        n.push(run.min(255) as u8);
        let boundary = if run == 1 { BOUNDARY_SLOT } else { 0 };
        for &s in &sides[i..i + run] {
            // Each slot is written by the block of its side's smaller vertex only.
            slots[s as u32 as usize].store((e - slot_base) as u32 | boundary, Ordering::Relaxed);
        }
        i += run;
    }
}

/// The bit of a side's slot that [`vertex_edges`] sets where the side's edge has one face
/// (the ids it writes are below it).
const BOUNDARY_SLOT: u32 = 1 << 31;

/// `slots` seen as atomics, for a parallel pass in which each slot is stored to by one thread
/// (relaxed stores: plain stores on x86-64 and ARM).
fn as_atomic(slots: &mut [u32]) -> &[AtomicU32] {
    // SAFETY: `AtomicU32` has the same size, alignment and bit validity as `u32` (its
    // documentation), and the exclusive borrow keeps every other access out while the atomic
    // view lives.
    unsafe { &*(slots as *mut [u32] as *const [AtomicU32]) }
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
            let mut count = zeros_written::<u32>(vertex_count);
            for t in run {
                for &v in t {
                    count[v as usize] += 1;
                }
            }
            count
        })
        .collect();
    // Each vertex's total count (in offsets[v + 1]), then the running sum.
    let mut offsets = zeros_written::<u32>(vertex_count + 1);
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
    let mut corners = vec![0u32; 3 * faces.len()];
    let slots = as_atomic(&mut corners);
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
    (offsets, corners)
}

/// [`vertex_corner_csr`] on one thread.
fn vertex_corner_csr_serial(vertex_count: usize, faces: &[[u32; 3]]) -> (Vec<u32>, Vec<u32>) {
    let mut offsets = zeros_written::<u32>(vertex_count + 1);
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

/// Connected components of the vertices joined by the sides of `faces` (a union-find),
/// counting only vertices of some face: the components of the faces.
fn count_components(vertex_count: usize, faces: &[[u32; 3]]) -> usize {
    let mut parent: Vec<u32> = (0..vertex_count as u32).collect();
    let mut used = vec![false; vertex_count];
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            let p = parent[parent[x as usize] as usize];
            parent[x as usize] = p;
            x = p;
        }
        x
    }
    for t in faces {
        for j in 0..3 {
            used[t[j] as usize] = true;
            let (a, b) = (find(&mut parent, t[j]), find(&mut parent, t[(j + 1) % 3]));
            if a != b {
                parent[a.max(b) as usize] = a.min(b);
            }
        }
    }
    (0..vertex_count)
        .filter(|&v| used[v] && find(&mut parent, v as u32) == v as u32)
        .count()
}
#[cfg(test)]
mod tests {
    use super::*;

    /// Every edge's (smaller, larger) vertices, through its first side.
    fn pairs(t: &Topology, faces: &[[u32; 3]]) -> Vec<[u32; 2]> {
        (0..t.edge_count()).map(|e| t.edge(e, faces)).collect()
    }

    #[test]
    fn two_triangles_square_and_a_separate_triangle() {
        // Square 0-1-2-3 as two faces, triangle 4-5-6 apart, vertex 7 unused.
        let faces = [[0, 1, 2], [0, 2, 3], [4, 5, 6]];
        let t = Topology::build(8, &faces);
        assert_eq!(t.edge_count(), 5 + 3);
        assert_eq!(t.boundary_edges, 4 + 3);
        assert_eq!(t.nonmanifold_edges, 0);
        assert_eq!(t.components(&faces), 2);
        assert_eq!(t.unreferenced_vertices, 1);
        assert_eq!(t.vertex_count, 8);
        // The diagonal 0-2 is shared by both faces; its first side is face 0's side 2 (2 → 0).
        let d = t.face_edges[0][2];
        assert_eq!(t.edge(d as usize, &faces), [0, 2]);
        assert_eq!(t.edge_sides()[d as usize], 2);
        assert_eq!(t.face_edges[1][0], d);
        assert_eq!(t.edge_faces[d as usize], 2);
        let c = CornerLists::build(8, &faces);
        assert_eq!(c.corners(0), &[0, 3]);
        assert_eq!(c.corners(2), &[2, 4]);
        assert!(c.corners(7).is_empty());
        assert_eq!((c.vertex_count(), c.unreferenced()), (8, 1));
        assert_eq!(c.faces_of(2).collect::<Vec<_>>(), [0, 1]);
        assert_eq!(c.faces_of(8).count(), 0);
    }

    /// Edges (vertex pairs), first sides, face counts, face edge ids and boundary bits by the
    /// plain method: sort every face side's (smaller, larger) pair with its corner.
    fn reference_edges(faces: &[[u32; 3]]) -> (Vec<[u32; 2]>, Vec<u32>, Edges) {
        let side = |t: &[u32; 3], j: usize| [t[j].min(t[(j + 1) % 3]), t[j].max(t[(j + 1) % 3])];
        let mut all: Vec<([u32; 2], u32)> = faces
            .iter()
            .enumerate()
            .flat_map(|(f, t)| (0..3).map(move |j| (side(t, j), (3 * f + j) as u32)))
            .collect();
        all.sort();
        let mut edges: Vec<[u32; 2]> = Vec::new();
        let mut sides: Vec<u32> = Vec::new();
        let mut counts: Vec<u32> = Vec::new();
        for (e, s) in all {
            if edges.last() != Some(&e) {
                edges.push(e);
                sides.push(s);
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
        (edges, sides, (counts, face_edges, bits))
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
        let (edges, sides, (counts, face_edges, bits)) = reference_edges(&faces);
        assert!(t.vertex_count > 3 * BLOCK);
        assert_eq!(pairs(&t, &faces), edges);
        assert_eq!(t.edge_sides(), sides);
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
    fn from_corners_is_the_whole_build() {
        let blob = crate::mesh::shapes::builtin("blob").unwrap();
        let nv = blob.positions.len() + 3;
        let whole = Topology::build(nv, &blob.faces);
        let lists = CornerLists::build(nv, &blob.faces);
        assert_eq!(lists.unreferenced(), 3);
        let t = Topology::from_corners(lists, &blob.faces);
        assert_eq!(t.edge_sides(), whole.edge_sides());
        assert_eq!(t.edge_faces, whole.edge_faces);
        assert_eq!(t.face_edges, whole.face_edges);
        assert_eq!(t.boundary_sides, whole.boundary_sides);
        assert_eq!(
            (
                t.boundary_edges,
                t.nonmanifold_edges,
                t.unreferenced_vertices,
                t.components(&blob.faces)
            ),
            (
                whole.boundary_edges,
                whole.nonmanifold_edges,
                3,
                whole.components(&blob.faces)
            )
        );
        assert_eq!(t.components(&blob.faces), 1);
    }

    #[test]
    fn three_faces_on_one_edge_is_nonmanifold() {
        let faces = [[0, 1, 2], [1, 0, 3], [0, 1, 4]];
        let t = Topology::build(5, &faces);
        assert_eq!(t.nonmanifold_edges, 1);
        assert_eq!(t.boundary_edges, 6);
        assert_eq!(t.components(&faces), 1);
        assert_eq!(t.edge_sides()[t.face_edges[2][0] as usize], 0);
    }
}
