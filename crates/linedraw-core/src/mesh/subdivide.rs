//! Loop subdivision (Loop 1987), as rtsc/trimesh2 offer it: every triangle split into four,
//! new edge points and old vertices moved by Loop's masks. Used to make meshes of paper size
//! and beyond (1 to 4 million faces) from the shared models.
//!
//! Masks: an interior edge (a, b) with opposite corners c, d gets 3/8 (a + b) + 1/8 (c + d); a
//! boundary or non-manifold edge its midpoint. An interior vertex of valence n moves to
//! (1 - nβ) v + β Σ neighbours with β = (5/8 - (3/8 + cos(2π/n)/4)²) / n; a vertex on exactly
//! two boundary edges to 3/4 v + 1/8 (b₀ + b₁); any other boundary or non-manifold vertex
//! stays. Vertex order: the old vertices keep their indices, then one new vertex per edge in
//! edge order; face (a, b, c) becomes (a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca).

use crate::mesh::Mesh;
use crate::mesh::topology::Topology;
use glam::Vec3;
use rayon::prelude::*;

/// One level of Loop subdivision. Stored normals are dropped (they no longer apply); each
/// face's four children keep its group.
pub fn loop_subdivide(mesh: &Mesh) -> Mesh {
    let nv = mesh.positions.len();
    let topo = Topology::build(nv, &mesh.faces);
    let p = &mesh.positions;
    let ne = topo.edge_count();
    // Listed here, not inside the parallel pass below.
    topo.edge_sides();
    // Per edge: the sum of the corners opposite it.
    let mut opposite = vec![Vec3::ZERO; ne];
    for (f, t) in mesh.faces.iter().enumerate() {
        for j in 0..3 {
            opposite[topo.face_edges[f][j] as usize] += p[t[(j + 2) % 3] as usize];
        }
    }
    let mut edge_points: Vec<Vec3> = (0..ne)
        .into_par_iter()
        .map(|e| {
            let [a, b] = topo.edge(e, &mesh.faces);
            let (a, b) = (p[a as usize], p[b as usize]);
            if topo.edge_faces[e] == 2 {
                0.375 * (a + b) + 0.125 * opposite[e]
            } else {
                0.5 * (a + b)
            }
        })
        .collect();
    drop(opposite);
    // Per vertex: neighbour sum and count, boundary neighbour sum and count, whether it touches
    // a non-manifold edge.
    let mut ring = vec![(Vec3::ZERO, 0u32, Vec3::ZERO, 0u32, false); nv];
    for e in 0..ne {
        let [a, b] = topo.edge(e, &mesh.faces);
        let n = topo.edge_faces[e];
        for (v, w) in [(a, b), (b, a)] {
            let r = &mut ring[v as usize];
            r.0 += p[w as usize];
            r.1 += 1;
            if n == 1 {
                r.2 += p[w as usize];
                r.3 += 1;
            }
            r.4 |= n > 2;
        }
    }
    let moved: Vec<Vec3> = (0..nv)
        .into_par_iter()
        .map(|v| {
            let (sum, n, bsum, nb, nonmanifold) = ring[v];
            if nonmanifold || n == 0 {
                p[v]
            } else if nb == 2 {
                0.75 * p[v] + 0.125 * bsum
            } else if nb > 0 {
                p[v]
            } else {
                let n = n as f32;
                let c = 0.375 + 0.25 * (std::f32::consts::TAU / n).cos();
                let beta = (0.625 - c * c) / n;
                (1.0 - n * beta) * p[v] + beta * sum
            }
        })
        .collect();
    drop(ring);
    let mut positions = moved;
    positions.append(&mut edge_points);
    drop(edge_points);
    // Four children a face, in place (an indexed fill: no second copy while collecting).
    let mut faces = vec![[0u32; 3]; 4 * mesh.faces.len()];
    faces
        .par_chunks_mut(4)
        .zip(mesh.faces.par_iter().zip(topo.face_edges.par_iter()))
        .with_min_len(4096)
        .for_each(|(children, (&[a, b, c], fe))| {
            let (ab, bc, ca) = (nv as u32 + fe[0], nv as u32 + fe[1], nv as u32 + fe[2]);
            children.copy_from_slice(&[[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        });
    drop(topo);
    let mut out = Mesh::new(positions, faces);
    out.groups = mesh
        .groups
        .as_ref()
        .map(|g| g.iter().flat_map(|&x| [x; 4]).collect());
    out
}

/// `levels` levels of [`loop_subdivide`] (none: the mesh without its stored normals). The
/// memory this takes is estimated by [`crate::memory::subdivide_bytes`].
pub fn loop_subdivide_n(mesh: &Mesh, levels: u32) -> Mesh {
    if levels == 0 {
        let mut m = mesh.clone();
        m.normals = None;
        return m;
    }
    let mut m = loop_subdivide(mesh);
    for _ in 1..levels {
        m = loop_subdivide(&m);
    }
    m
}

/// The face count after `levels` levels of Loop subdivision of a mesh of `vertices` and
/// `faces` (four faces a face a level), or `None` where the result's corners (`3 * face +
/// slot`) or vertices could overflow 32-bit ids, the mesh's index type. A level adds a vertex
/// an edge, at most three a face, so the result has at most `vertices` plus the faces added.
pub fn subdivided_faces(vertices: usize, faces: usize, levels: u32) -> Option<usize> {
    let f = (faces as u64).checked_mul(4u64.checked_pow(levels)?)?;
    let v = (vertices as u64).checked_add(f - faces as u64)?;
    (f.checked_mul(3)? <= u64::from(u32::MAX) && v <= u64::from(u32::MAX)).then_some(f as usize)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes::{icosphere, torus};

    #[test]
    fn counts_and_closedness() {
        let m = icosphere(1.0, 2);
        let t = Topology::build(m.positions.len(), &m.faces);
        let s = loop_subdivide(&m);
        assert_eq!(s.positions.len(), m.positions.len() + t.edge_count());
        assert_eq!(s.faces.len(), 4 * m.faces.len());
        let ts = Topology::build(s.positions.len(), &s.faces);
        assert_eq!(
            (
                ts.boundary_edges,
                ts.nonmanifold_edges,
                ts.components(&s.faces)
            ),
            (0, 0, 1)
        );
        // Euler characteristic kept: sphere 2, torus 0.
        let chi = |m: &Mesh, t: &Topology| {
            m.positions.len() as i64 - t.edge_count() as i64 + m.faces.len() as i64
        };
        assert_eq!(chi(&s, &ts), 2);
        let tor = loop_subdivide_n(&torus(2.0, 0.5, 24, 12), 2);
        assert_eq!(
            chi(&tor, &Topology::build(tor.positions.len(), &tor.faces)),
            0
        );
    }

    #[test]
    fn subdivided_faces_are_four_a_face_a_level_within_32_bit_ids() {
        assert_eq!(subdivided_faces(4, 4, 0), Some(4));
        assert_eq!(subdivided_faces(4, 4, 3), Some(256));
        let m = icosphere(1.0, 1);
        let s = loop_subdivide_n(&m, 2);
        assert_eq!(
            subdivided_faces(m.vertex_count(), m.face_count(), 2),
            Some(s.face_count())
        );
        // The largest face count whose corners have 32-bit ids: 1,431,655,765 faces.
        let most = u32::MAX as usize / 3;
        assert_eq!(subdivided_faces(4, most, 0), Some(most));
        assert_eq!(subdivided_faces(4, most + 1, 0), None);
        assert_eq!(subdivided_faces(2, 1 << 28, 2), None);
        assert_eq!(subdivided_faces(2, 1 << 26, 2), Some(1 << 30));
        // Too many vertices for 32-bit ids, though the corners would fit.
        assert_eq!(subdivided_faces(u32::MAX as usize - 10, 8, 1), None);
        assert_eq!(subdivided_faces(usize::MAX, 8, 0), None);
        // Levels beyond any count.
        assert_eq!(subdivided_faces(4, 4, 40), None);
    }

    #[test]
    fn sphere_stays_round_and_shrinks_a_little() {
        let s = loop_subdivide_n(&icosphere(1.0, 3), 2);
        let (lo, hi) = s.positions.iter().fold((f32::MAX, 0f32), |(lo, hi), p| {
            (lo.min(p.length()), hi.max(p.length()))
        });
        // Loop surfaces lie inside the control mesh: radii a little below 1, close together.
        assert!(hi <= 1.0 + 1e-6 && lo > 0.99, "{lo} {hi}");
        assert!(hi - lo < 2e-3, "{lo} {hi}");
    }

    #[test]
    fn flat_patch_stays_flat_and_inside_its_border() {
        // A 4x4 grid of squares in z = 0 on [0, 4]²: subdivided, every point stays in the plane
        // and inside the square.
        let mut pos = Vec::new();
        for j in 0..5 {
            for i in 0..5 {
                pos.push(Vec3::new(i as f32, j as f32, 0.0));
            }
        }
        let mut faces = Vec::new();
        for j in 0..4u32 {
            for i in 0..4u32 {
                let (a, b, c, d) = (
                    j * 5 + i,
                    j * 5 + i + 1,
                    (j + 1) * 5 + i + 1,
                    (j + 1) * 5 + i,
                );
                faces.push([a, b, c]);
                faces.push([a, c, d]);
            }
        }
        let s = loop_subdivide_n(&Mesh::new(pos, faces), 2);
        let t = Topology::build(s.positions.len(), &s.faces);
        assert_eq!(t.boundary_edges, 16 * 4);
        for p in &s.positions {
            assert!(p.z.abs() < 1e-6);
            assert!(
                p.x >= -1e-6 && p.x <= 4.0 + 1e-6 && p.y >= -1e-6 && p.y <= 4.0 + 1e-6,
                "{p}"
            );
        }
        // The border's middle stays on the border (the boundary rule is a curve rule; only the
        // corners round off): the midpoint of the bottom side is still at y = 0.
        assert!(
            s.positions
                .iter()
                .any(|p| (p.x - 2.0).abs() < 1e-6 && p.y.abs() < 1e-6)
        );
    }
}
