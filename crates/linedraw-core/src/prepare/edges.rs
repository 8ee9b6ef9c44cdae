//! Edge lines prepared once per mesh: the dihedral angle of every mesh edge (for creases) and
//! the edges between faces of different groups (material boundaries).
//!
//! Each edge with two or more faces is *owned* by the lowest-numbered of its faces, which is
//! the one that emits its crease or material segment, so that every edge is drawn once, as a
//! segment along that face's side j (corner j to corner j + 1), like a boundary edge.
//!
//! The dihedral angle of an edge is the angle between the unit normals of its two faces, in
//! radians: 0 where the surface is flat across the edge, π/2 on the edge of a cube, up to π
//! for a fold back onto itself (this is the complement of Freestyle's and Blender's "crease
//! angle", which is the angle between the faces: 180° flat). Edges with more than two faces
//! (non-manifold) get the angle π, so they are creases at every threshold below 180°; faces
//! of zero area have no normal, and their edges get the angle 0 (never creases). Boundary edges
//! (one face) are not creases: they are [`LineType::Boundary`](crate::LineType::Boundary) lines.

use crate::mesh::topology::Topology;
use glam::Vec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};

/// Marks a face side that carries no crease: not owned by the face, or a boundary.
pub const NOT_OWNED: f32 = -1.0;

/// Per-face data of the edge lines, computed by [`EdgeLines::build`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EdgeLines {
    /// Per face, for its side j (corner j to corner j + 1): the dihedral angle of that edge in
    /// radians, in [0, π], if the face owns the edge, else [`NOT_OWNED`]. A side is a crease
    /// for threshold θ (radians) when `side_angle[f][j] > θ`.
    pub side_angle: Vec<[f32; 3]>,
    /// Per face, bit j set when the face owns the edge of its side j and the faces on that
    /// edge do not all have the same group. Empty when the mesh has no groups.
    pub material_sides: Vec<u8>,
}

impl EdgeLines {
    /// Computes the side angles and material sides of `faces` (counter-clockwise, indices
    /// into `positions`, object space) with their `topology`; `groups` holds one group id per
    /// face, if any. Runs in parallel; the result does not depend on the number of threads.
    pub fn build(
        positions: &[Vec3],
        faces: &[[u32; 3]],
        topology: &Topology,
        groups: Option<&[u32]>,
    ) -> EdgeLines {
        let ne = topology.edge_count();
        let fe = &topology.face_edges;
        let groups = groups.filter(|g| g.len() == faces.len());
        // The owner (lowest face) of each edge, then the lowest other face (the second face of
        // a manifold edge) and whether the groups differ.
        let owner: Vec<AtomicU32> = (0..ne).map(|_| AtomicU32::new(u32::MAX)).collect();
        let other: Vec<AtomicU32> = (0..ne).map(|_| AtomicU32::new(u32::MAX)).collect();
        let differ: Vec<AtomicBool> = if groups.is_some() {
            (0..ne).map(|_| AtomicBool::new(false)).collect()
        } else {
            Vec::new()
        };
        fe.par_iter().enumerate().for_each(|(f, e)| {
            for &e in e {
                owner[e as usize].fetch_min(f as u32, Ordering::Relaxed);
            }
        });
        fe.par_iter().enumerate().for_each(|(f, e)| {
            for &e in e {
                let o = owner[e as usize].load(Ordering::Relaxed);
                if o != f as u32 {
                    other[e as usize].fetch_min(f as u32, Ordering::Relaxed);
                    if let Some(g) = groups
                        && g[f] != g[o as usize]
                    {
                        differ[e as usize].store(true, Ordering::Relaxed);
                    }
                }
            }
        });
        let unit_normal = |f: usize| -> Option<Vec3> {
            let t = faces[f];
            let p = |k: usize| positions[t[k] as usize];
            (p(1) - p(0)).cross(p(2) - p(0)).try_normalize()
        };
        let side_angle = fe
            .par_iter()
            .enumerate()
            .map(|(f, e)| {
                e.map(|e| {
                    let e = e as usize;
                    if owner[e].load(Ordering::Relaxed) != f as u32 {
                        return NOT_OWNED;
                    }
                    match topology.edge_faces[e] {
                        0 | 1 => NOT_OWNED,
                        2 => {
                            let g = other[e].load(Ordering::Relaxed) as usize;
                            dihedral(unit_normal(f), unit_normal(g))
                        }
                        _ => std::f32::consts::PI,
                    }
                })
            })
            .collect();
        let material_sides = if groups.is_some() {
            fe.par_iter()
                .enumerate()
                .map(|(f, e)| {
                    (0..3).fold(0u8, |m, j| {
                        let e = e[j] as usize;
                        let on = owner[e].load(Ordering::Relaxed) == f as u32
                            && differ[e].load(Ordering::Relaxed);
                        m | (on as u8) << j
                    })
                })
                .collect()
        } else {
            Vec::new()
        };
        EdgeLines {
            side_angle,
            material_sides,
        }
    }

    /// The crease side bits of face `f` for threshold `theta` (radians, ≥ 0): bit j set when
    /// its side j is a crease it owns.
    #[inline]
    pub fn crease_sides(&self, f: usize, theta: f32) -> u8 {
        let a = self.side_angle[f];
        (a[0] > theta) as u8 | ((a[1] > theta) as u8) << 1 | ((a[2] > theta) as u8) << 2
    }

    /// The material side bits of face `f` (0 when the mesh has no groups).
    #[inline]
    pub fn material_sides(&self, f: usize) -> u8 {
        self.material_sides.get(f).copied().unwrap_or(0)
    }
}

/// The angle between two unit face normals, radians; 0 if either face has no normal.
fn dihedral(a: Option<Vec3>, b: Option<Vec3>) -> f32 {
    match (a, b) {
        (Some(a), Some(b)) => a.dot(b).clamp(-1.0, 1.0).acos(),
        _ => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cube_corner_edges_are_right_angles_and_owned_once() {
        // Two faces of a unit cube meeting at the edge 0-1 (the x axis), and a flat
        // continuation of the bottom.
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(1.0, -1.0, 0.0),
        ];
        // Bottom (normal -z... wound so both normals point outward), side (normal -y).
        let faces = vec![[0, 2, 1], [0, 1, 3], [1, 4, 0]];
        let topo = Topology::build(positions.len(), &faces);
        let el = EdgeLines::build(&positions, &faces, &topo, Some(&[0, 0, 1]));
        let e01 = topo.face_edges[1][0];
        assert_eq!(topo.edge(e01 as usize, &faces), [0, 1]);
        // Edge 0-1 has three faces (non-manifold): π, owned by face 0 (its side 2: 1 → 0).
        assert_eq!(el.side_angle[0][2], std::f32::consts::PI);
        assert_eq!(el.side_angle[1][0], NOT_OWNED);
        assert_eq!(el.side_angle[2][2], NOT_OWNED);
        // Face 2 differs in group from face 0 across edge 0-1.
        assert_eq!(el.material_sides(0), 1 << 2);
        assert_eq!(el.material_sides(1), 0);
        // Boundary sides carry nothing.
        assert_eq!(el.side_angle[1][1], NOT_OWNED);
        assert_eq!(el.crease_sides(0, 0.5), 1 << 2);
    }

    #[test]
    fn right_angle_between_two_faces() {
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
        ];
        // Face 0 in z = 0 (normal -z), face 1 in y = 0 (normal -y), sharing edge 0-1.
        let faces = vec![[0, 2, 1], [0, 1, 3]];
        let topo = Topology::build(4, &faces);
        let el = EdgeLines::build(&positions, &faces, &topo, None);
        let a = el.side_angle[0][2];
        assert!((a - std::f32::consts::FRAC_PI_2).abs() < 1e-6, "{a}");
        assert!(el.material_sides.is_empty());
        assert_eq!(el.crease_sides(0, 89f32.to_radians()), 1 << 2);
        assert_eq!(el.crease_sides(0, 91f32.to_radians()), 0);
        assert_eq!(el.crease_sides(1, 0.0), 0);
    }
}
