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
    let edge_points: Vec<Vec3> = (0..ne)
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
    let mut positions = moved;
    positions.extend_from_slice(&edge_points);
    let faces = mesh
        .faces
        .par_iter()
        .enumerate()
        .flat_map_iter(|(f, &[a, b, c])| {
            let fe = topo.face_edges[f];
            let (ab, bc, ca) = (nv as u32 + fe[0], nv as u32 + fe[1], nv as u32 + fe[2]);
            [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
        })
        .collect();
    let mut out = Mesh::new(positions, faces);
    out.groups = mesh
        .groups
        .as_ref()
        .map(|g| g.iter().flat_map(|&x| [x; 4]).collect());
    out
}

/// `levels` levels of [`loop_subdivide`].
pub fn loop_subdivide_n(mesh: &Mesh, levels: u32) -> Mesh {
    let mut m = mesh.clone();
    m.normals = None;
    for _ in 0..levels {
        m = loop_subdivide(&m);
    }
    m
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
