//! Per-vertex normals as trimesh2 computes them (Max 1999): the sum over adjacent faces of
//! the face normal (a x b, unnormalised) divided by the product of the squared lengths of the
//! two edges meeting at the vertex, then normalised.

use crate::mesh::topology::CornerLists;
use crate::prefetch;
use crate::prepare::pointareas::point_area;
use glam::Vec3;
use rayon::prelude::*;

/// Unit vertex normals, object space, pointing to the side from which the faces wind
/// counter-clockwise. Faces with a zero-length edge contribute nothing; a vertex with no
/// contribution gets (1, 0, 0), as trimesh2's `normalize` does.
pub fn vertex_normals(positions: &[Vec3], faces: &[[u32; 3]], topo: &CornerLists) -> Vec<Vec3> {
    (0..positions.len())
        .into_par_iter()
        .with_min_len(1024)
        .map(|v| {
            prefetch_inputs(v, positions, faces, topo, &[]);
            vertex_normal(positions, faces, topo.corners(v))
        })
        .collect()
}

/// [`vertex_normals`] and the point areas ([`crate::prepare::pointareas::point_areas`] of
/// `corner_areas`) in one pass over the vertices' corners.
pub(crate) fn vertex_normals_and_point_areas(
    positions: &[Vec3],
    faces: &[[u32; 3]],
    topo: &CornerLists,
    corner_areas: &[[f32; 3]],
) -> (Vec<Vec3>, Vec<f32>) {
    (0..positions.len())
        .into_par_iter()
        .with_min_len(1024)
        .map(|v| {
            prefetch_inputs(v, positions, faces, topo, corner_areas);
            let corners = topo.corners(v);
            (
                vertex_normal(positions, faces, corners),
                point_area(corner_areas, corners),
            )
        })
        .unzip()
}

/// Asks the cache for the faces and corner areas of the vertex [`prefetch::AHEAD`] after `v`,
/// and for the positions of the one half as far ahead (whose faces are in the cache by now).
#[inline(always)]
fn prefetch_inputs(
    v: usize,
    positions: &[Vec3],
    faces: &[[u32; 3]],
    topo: &CornerLists,
    corner_areas: &[[f32; 3]],
) {
    for f in topo.faces_of(v + prefetch::AHEAD) {
        prefetch::hint(faces.get(f));
        prefetch::hint(corner_areas.get(f));
    }
    for f in topo.faces_of(v + prefetch::AHEAD / 2) {
        for &i in &faces[f] {
            prefetch::hint(positions.get(i as usize));
        }
    }
}

/// The unit normal of the vertex whose corners are `corners` (see [`vertex_normals`]).
#[inline]
fn vertex_normal(positions: &[Vec3], faces: &[[u32; 3]], corners: &[u32]) -> Vec3 {
    let sum = corners.iter().fold(Vec3::ZERO, |s, &c| {
        s + corner_normal(positions, &faces[c as usize / 3], c as usize % 3)
    });
    normalize_or_x(sum)
}

/// The weighted face normal a x b / (|e1|² |e2|²) that corner `j` of face `f` adds to its
/// vertex (e1, e2 the edges meeting there), or zero for a face with a zero-length edge.
/// Computed where it is used rather than stored per face: cheaper than a 36-byte-per-face
/// buffer.
#[inline]
fn corner_normal(positions: &[Vec3], f: &[u32; 3], j: usize) -> Vec3 {
    let (p0, p1, p2) = (
        positions[f[0] as usize],
        positions[f[1] as usize],
        positions[f[2] as usize],
    );
    let (a, b, c) = (p0 - p1, p1 - p2, p2 - p0);
    let (l2a, l2b, l2c) = (a.length_squared(), b.length_squared(), c.length_squared());
    if l2a == 0.0 || l2b == 0.0 || l2c == 0.0 {
        return Vec3::ZERO;
    }
    let w = match j {
        0 => l2a * l2c,
        1 => l2b * l2a,
        _ => l2c * l2b,
    };
    a.cross(b) * (1.0 / w)
}

/// `v / |v|`, or (1, 0, 0) for a zero or non-finite vector (trimesh2's convention).
#[inline]
pub fn normalize_or_x(v: Vec3) -> Vec3 {
    let l = v.length();
    if l > 0.0 && l.is_finite() {
        v / l
    } else {
        Vec3::X
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tetrahedron_normals_point_outward() {
        let p = vec![
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(1.0, -1.0, -1.0),
            Vec3::new(-1.0, 1.0, -1.0),
            Vec3::new(-1.0, -1.0, 1.0),
        ];
        let f = vec![[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]];
        let topo = CornerLists::build(4, &f);
        let n = vertex_normals(&p, &f, &topo);
        for i in 0..4 {
            // Regular tetrahedron centred at the origin: normals along the position.
            assert!((n[i] - p[i].normalize()).length() < 1e-6, "{i}: {}", n[i]);
        }
    }
}
