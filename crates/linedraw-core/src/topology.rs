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

        // Unique edges: every face side is listed at its smaller vertex, grouped by vertex in
        // parallel chunks, so that the concatenation is sorted by (smaller, larger) vertex.
        let sides: Vec<(u32, u32, u32)> = (0..vertex_count)
            .into_par_iter()
            .with_min_len(2048)
            .fold(Vec::new, |mut acc: Vec<(u32, u32, u32)>, v| {
                let start = acc.len();
                let vv = v as u32;
                for &c in
                    &vertex_corners[corner_offsets[v] as usize..corner_offsets[v + 1] as usize]
                {
                    let (f, j) = (c as usize / 3, c as usize % 3);
                    let (next, prev) = (faces[f][(j + 1) % 3], faces[f][(j + 2) % 3]);
                    // Side j runs corner j -> j+1; side j+2 runs corner j+2 -> j.
                    if next >= vv {
                        acc.push((vv, next, c));
                    }
                    if prev > vv {
                        acc.push((vv, prev, (3 * f + (j + 2) % 3) as u32));
                    }
                }
                acc[start..].sort_unstable();
                acc
            })
            .collect::<Vec<_>>()
            .concat();
        let mut edges = Vec::with_capacity(sides.len() / 2 + 1);
        let mut edge_faces: Vec<u32> = Vec::with_capacity(sides.len() / 2 + 1);
        let mut face_edges = vec![[0u32; 3]; faces.len()];
        let mut last = (u32::MAX, u32::MAX);
        for &(a, b, side) in &sides {
            if (a, b) != last {
                edges.push([a, b]);
                edge_faces.push(0);
                last = (a, b);
            }
            let e = edges.len() - 1;
            edge_faces[e] += 1;
            face_edges[side as usize / 3][side as usize % 3] = e as u32;
        }
        let boundary_sides = face_edges
            .par_iter()
            .map(|fe| {
                (0..3).fold(0u8, |m, j| {
                    m | ((edge_faces[fe[j] as usize] == 1) as u8) << j
                })
            })
            .collect();
        let boundary_edges = edge_faces.iter().filter(|&&n| n == 1).count();
        let nonmanifold_edges = edge_faces.iter().filter(|&&n| n > 2).count();
        let components = count_components(vertex_count, faces, &corner_offsets);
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
