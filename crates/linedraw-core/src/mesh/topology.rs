//! Mesh connectivity: vertex→corner adjacency, unique edges, boundary and non-manifold edges,
//! connected components.
//!
//! A *corner* is a (face, slot) pair numbered `3 * face + slot`; corner `c` is vertex
//! `faces[c / 3][c % 3]`. Edge `j` of a face joins its corners `j` and `(j + 1) % 3`.

use rayon::prelude::*;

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
    /// non-manifold.
    pub edge_faces: Vec<u32>,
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
    /// Connected components (faces linked through shared vertices).
    pub components: usize,
}

impl Topology {
    /// Builds the connectivity of `faces` over `vertex_count` vertices. Every index must be
    /// below `vertex_count` (the loaders guarantee it).
    pub fn build(vertex_count: usize, faces: &[[u32; 3]]) -> Topology {
        let (corner_offsets, vertex_corners) = vertex_corner_csr(vertex_count, faces);
        let unreferenced_vertices = corner_offsets.windows(2).filter(|w| w[0] == w[1]).count();

        // Components (a sequential union-find) run beside the edge construction.
        let (components, (edges, edge_faces, face_edges, boundary_sides)) = rayon::join(
            || count_components(vertex_count, faces, &corner_offsets),
            || build_edges(vertex_count, faces, &corner_offsets, &vertex_corners),
        );
        let boundary_edges = edge_faces.iter().filter(|&&n| n == 1).count();
        let nonmanifold_edges = edge_faces.iter().filter(|&&n| n > 2).count();
        Topology {
            corner_offsets,
            vertex_corners,
            edges,
            edge_faces,
            face_edges,
            boundary_sides,
            unreferenced_vertices,
            boundary_edges,
            nonmanifold_edges,
            components,
        }
    }

    /// The corners of vertex `v` (see the module docs).
    #[inline]
    pub fn corners(&self, v: usize) -> &[u32] {
        &self.vertex_corners[self.corner_offsets[v] as usize..self.corner_offsets[v + 1] as usize]
    }

    /// True if edge `e` has exactly one face.
    #[inline]
    pub fn is_boundary(&self, e: u32) -> bool {
        self.edge_faces[e as usize] == 1
    }
}

/// Vertices per parallel block of the edge construction.
const BLOCK: usize = 1024;

/// The larger-numbered neighbours of `v` across its face sides, sorted, with repeats (one per
/// face side): side j of a face runs corner j → j + 1, and each side is listed at its smaller
/// vertex only (a side from a vertex to itself once).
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
/// boundary-side bits. Two parallel passes over blocks of vertices (count, then fill each
/// block's own range of edge ids), then one over faces.
#[allow(clippy::type_complexity)]
fn build_edges(
    vertex_count: usize,
    faces: &[[u32; 3]],
    corner_offsets: &[u32],
    vertex_corners: &[u32],
) -> (Vec<[u32; 2]>, Vec<u32>, Vec<[u32; 3]>, Vec<u8>) {
    let corners =
        |v: usize| &vertex_corners[corner_offsets[v] as usize..corner_offsets[v + 1] as usize];
    let blocks = vertex_count.div_ceil(BLOCK);
    let block_range = |b: usize| b * BLOCK..((b + 1) * BLOCK).min(vertex_count);
    // Pass 1: distinct upper neighbours per block.
    let counts: Vec<usize> = (0..blocks)
        .into_par_iter()
        .map_init(Vec::new, |nb, b| {
            block_range(b)
                .map(|v| {
                    upper_neighbours(v, faces, corners(v), nb);
                    nb.windows(2).filter(|w| w[0] != w[1]).count() + usize::from(!nb.is_empty())
                })
                .sum()
        })
        .collect();
    let total: usize = counts.iter().sum();
    let mut edges = vec![[0u32; 2]; total];
    let mut edge_faces = vec![0u32; total];
    // Each block's own slices of the edge arrays.
    let mut parts = Vec::with_capacity(blocks);
    let (mut e_rest, mut n_rest) = (&mut edges[..], &mut edge_faces[..]);
    for &c in &counts {
        let (e, er) = e_rest.split_at_mut(c);
        let (n, nr) = n_rest.split_at_mut(c);
        parts.push((e, n));
        (e_rest, n_rest) = (er, nr);
    }
    // Pass 2: fill them.
    parts
        .into_par_iter()
        .enumerate()
        .for_each_init(Vec::new, |nb, (b, (e, n))| {
            let mut k = 0;
            for v in block_range(b) {
                upper_neighbours(v, faces, corners(v), nb);
                for (i, &w) in nb.iter().enumerate() {
                    if i == 0 || nb[i - 1] != w {
                        e[k] = [v as u32, w];
                        k += 1;
                    }
                    n[k - 1] += 1;
                }
            }
        });
    // Each face side's edge: found among its smaller vertex's edges, which are contiguous and
    // sorted by the larger vertex.
    let first: Vec<u32> = {
        let mut first = vec![0u32; vertex_count + 1];
        let mut k = 0;
        for (v, f) in first.iter_mut().enumerate() {
            while k < edges.len() && (edges[k][0] as usize) < v {
                k += 1;
            }
            *f = k as u32;
        }
        first
    };
    let face_edges: Vec<[u32; 3]> = faces
        .par_iter()
        .map(|t| {
            std::array::from_fn(|j| {
                let (a, b) = (t[j].min(t[(j + 1) % 3]), t[j].max(t[(j + 1) % 3]));
                let (lo, hi) = (first[a as usize] as usize, first[a as usize + 1] as usize);
                let at = edges[lo..hi].partition_point(|e| e[1] < b);
                (lo + at) as u32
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

/// Vertex→corner adjacency in CSR form, corners in increasing order (a counting sort).
fn vertex_corner_csr(vertex_count: usize, faces: &[[u32; 3]]) -> (Vec<u32>, Vec<u32>) {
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

/// Connected components of the faces (union-find over vertices joined by faces), counting
/// only referenced vertices.
fn count_components(vertex_count: usize, faces: &[[u32; 3]], offsets: &[u32]) -> usize {
    let mut parent: Vec<u32> = (0..vertex_count as u32).collect();
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            let p = parent[parent[x as usize] as usize];
            parent[x as usize] = p;
            x = p;
        }
        x
    }
    for t in faces {
        for &v in &t[1..] {
            let a = find(&mut parent, t[0]);
            let b = find(&mut parent, v);
            if a != b {
                parent[a.max(b) as usize] = a.min(b);
            }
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
        assert_eq!(t.components, 2);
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

    #[test]
    fn three_faces_on_one_edge_is_nonmanifold() {
        let faces = [[0, 1, 2], [1, 0, 3], [0, 1, 4]];
        let t = Topology::build(5, &faces);
        assert_eq!(t.nonmanifold_edges, 1);
        assert_eq!(t.boundary_edges, 6);
        assert_eq!(t.components, 1);
    }
}
