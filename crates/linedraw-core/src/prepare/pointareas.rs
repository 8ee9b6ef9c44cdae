//! Voronoi ("mixed") areas of each face corner and each vertex (Meyer et al. 2003), as trimesh2
//! computes them: in an obtuse triangle the two acute corners get the part of their Voronoi
//! region cut off by the perpendicular bisector of their edges towards the obtuse corner, and
//! the obtuse corner gets the rest.

use crate::mesh::topology::CornerLists;
use crate::prefetch;
use glam::Vec3;
use rayon::prelude::*;

/// The share of each face's area (object-space units squared) that belongs to each corner.
/// Degenerate faces get zero for every corner.
pub fn corner_areas(positions: &[Vec3], faces: &[[u32; 3]]) -> Vec<[f32; 3]> {
    faces
        .par_iter()
        .enumerate()
        .map(|(i, f)| {
            for &k in faces.get(i + prefetch::AHEAD).into_iter().flatten() {
                prefetch::hint(positions.get(k as usize));
            }
            face_corner_areas(f.map(|k| positions[k as usize]))
        })
        .collect()
}

/// The corner areas of the face of corners `v` (object-space units squared; zero for each
/// corner of a degenerate face): [`corner_areas`]'s formula for one face.
#[inline(always)]
pub(crate) fn face_corner_areas(v: [Vec3; 3]) -> [f32; 3] {
    let e = [v[2] - v[1], v[0] - v[2], v[1] - v[0]];
    let area = 0.5 * e[0].cross(e[1]).length();
    let l2 = [
        e[0].length_squared(),
        e[1].length_squared(),
        e[2].length_squared(),
    ];
    let ew = [
        l2[0] * (l2[1] + l2[2] - l2[0]),
        l2[1] * (l2[2] + l2[0] - l2[1]),
        l2[2] * (l2[0] + l2[1] - l2[2]),
    ];
    // trimesh2's four cases, each made (no branch: a loop over eight faces' corners
    // vectorises, see `normals`), then the first that holds chosen. A product is the same
    // either way round, so e[1]·e[0] is e[0]·e[1].
    let (d01, d02, d12) = (e[0].dot(e[1]), e[0].dot(e[2]), e[1].dot(e[2]));
    // Corner 0 obtuse (ew[0] <= 0), then corner 1, then corner 2.
    let c1 = -0.25 * l2[2] * area / d02;
    let c2 = -0.25 * l2[1] * area / d01;
    let obtuse0 = [area - c1 - c2, c1, c2];
    let c2 = -0.25 * l2[0] * area / d01;
    let c0 = -0.25 * l2[2] * area / d12;
    let obtuse1 = [c0, area - c2 - c0, c2];
    let c0 = -0.25 * l2[1] * area / d12;
    let c1 = -0.25 * l2[0] * area / d02;
    let obtuse2 = [c0, c1, area - c0 - c1];
    // No obtuse corner: each corner's share of the edge weights.
    let s = 0.5 * area / (ew[0] + ew[1] + ew[2]);
    let acute = [
        s * (ew[1] + ew[2]),
        s * (ew[2] + ew[0]),
        s * (ew[0] + ew[1]),
    ];
    let ca = if ew[0] <= 0.0 {
        obtuse0
    } else if ew[1] <= 0.0 {
        obtuse1
    } else if ew[2] <= 0.0 {
        obtuse2
    } else {
        acute
    };
    let finite = ca[0].is_finite() & ca[1].is_finite() & ca[2].is_finite();
    if finite { ca } else { [0.0; 3] }
}

/// Area around each vertex: the sum of its corners' areas (object-space units squared).
pub fn point_areas(corner_areas: &[[f32; 3]], topo: &CornerLists, vertex_count: usize) -> Vec<f32> {
    (0..vertex_count)
        .into_par_iter()
        .with_min_len(1024)
        .map(|v| {
            for f in topo.faces_of(v + prefetch::AHEAD) {
                prefetch::hint(corner_areas.get(f));
            }
            point_area(corner_areas, topo.corners(v))
        })
        .collect()
}

/// Each corner's weight in its vertex's curvature sums: its area over its vertex's point area
/// (trimesh2's `wt = corner_area[i][j] / pointareas[vj]`, the same division, so the same
/// bits), made in place of the corner areas, which the sums need no more. Faces
/// counter-clockwise as indices into `point_areas`.
pub fn corner_weights(
    mut corner_areas: Vec<[f32; 3]>,
    point_areas: &[f32],
    faces: &[[u32; 3]],
) -> Vec<[f32; 3]> {
    corner_areas
        .par_iter_mut()
        .zip(faces.par_iter())
        .with_min_len(4096)
        .for_each(|(ca, t)| {
            for j in 0..3 {
                ca[j] /= point_areas[t[j] as usize];
            }
        });
    corner_areas
}

/// The area around one vertex: the sum of the areas of its `corners` (in their order).
#[inline]
pub(crate) fn point_area(corner_areas: &[[f32; 3]], corners: &[u32]) -> f32 {
    corners
        .iter()
        .map(|&c| corner_areas[c as usize / 3][c as usize % 3])
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn acute_and_obtuse_splits_sum_to_area() {
        let p = vec![
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(1.0, 1.5, 0.0), // acute
            Vec3::new(1.0, 0.2, 0.0), // obtuse at this corner
        ];
        let ca = corner_areas(&p, &[[0, 1, 2], [0, 1, 3]]);
        assert!((ca[0].iter().sum::<f32>() - 1.5).abs() < 1e-6);
        // Symmetric acute triangle: the two base corners get equal shares.
        assert!((ca[0][0] - ca[0][1]).abs() < 1e-6);
        // Obtuse at corner 2: each acute corner gets l²/4 · area / (|e| cos A) = 0.026
        // (triangle (0,0), (2,0), (1,0.2), area 0.2), the obtuse corner the rest.
        assert!((ca[1][0] - 0.026).abs() < 1e-6 && (ca[1][1] - 0.026).abs() < 1e-6);
        assert!((ca[1][2] - 0.148).abs() < 1e-6);
        // A degenerate face contributes nothing.
        assert_eq!(corner_areas(&p, &[[0, 0, 1]])[0], [0.0; 3]);
    }

    /// trimesh2's corner areas as its source writes them, one case at a time.
    #[allow(clippy::needless_range_loop)] // corners by index, as trimesh2 writes them
    fn trimesh2_corner_areas(v: [Vec3; 3]) -> [f32; 3] {
        let e = [v[2] - v[1], v[0] - v[2], v[1] - v[0]];
        let area = 0.5 * e[0].cross(e[1]).length();
        let l2 = e.map(|e| e.length_squared());
        let ew = [
            l2[0] * (l2[1] + l2[2] - l2[0]),
            l2[1] * (l2[2] + l2[0] - l2[1]),
            l2[2] * (l2[0] + l2[1] - l2[2]),
        ];
        let mut ca = [0.0f32; 3];
        if ew[0] <= 0.0 {
            ca[1] = -0.25 * l2[2] * area / e[0].dot(e[2]);
            ca[2] = -0.25 * l2[1] * area / e[0].dot(e[1]);
            ca[0] = area - ca[1] - ca[2];
        } else if ew[1] <= 0.0 {
            ca[2] = -0.25 * l2[0] * area / e[1].dot(e[0]);
            ca[0] = -0.25 * l2[2] * area / e[1].dot(e[2]);
            ca[1] = area - ca[2] - ca[0];
        } else if ew[2] <= 0.0 {
            ca[0] = -0.25 * l2[1] * area / e[2].dot(e[1]);
            ca[1] = -0.25 * l2[0] * area / e[2].dot(e[0]);
            ca[2] = area - ca[0] - ca[1];
        } else {
            let s = 0.5 * area / (ew[0] + ew[1] + ew[2]);
            for j in 0..3 {
                ca[j] = s * (ew[(j + 1) % 3] + ew[(j + 2) % 3]);
            }
        }
        if ca.iter().all(|a| a.is_finite()) {
            ca
        } else {
            [0.0; 3]
        }
    }

    /// The branch-free formula (every case made, one chosen) is trimesh2's case by case, bit
    /// for bit: acute and obtuse triangles at each corner, slivers, repeated and coincident
    /// corners, huge and tiny coordinates, NaN and infinite ones.
    #[test]
    fn branch_free_corner_areas_are_trimesh2s_bit_for_bit() {
        // Awkward floats (zeros of both signs, tiny and huge values, NaNs, infinities).
        let f = crate::prepare::lanes::tests::floats(7, 9 * 200_000);
        let mut f = f.into_iter();
        let mut next = || f.next().unwrap_or(0.0);
        let (mut obtuse, mut zero) = ([0usize; 3], 0usize);
        for k in 0..200_000 {
            let mut v = [(); 3].map(|_| Vec3::new(next(), next(), next()));
            match k % 7 {
                // A corner repeated, or nearly on the line of the other two (obtuse there).
                0 => v[2] = v[0],
                1 => v[k % 3] = (v[(k + 1) % 3] + v[(k + 2) % 3]) * 0.5 + Vec3::splat(1e-3),
                _ => {}
            }
            let (got, want) = (face_corner_areas(v), trimesh2_corner_areas(v));
            assert_eq!(got.map(f32::to_bits), want.map(f32::to_bits), "{v:?}");
            if want == [0.0; 3] {
                zero += 1;
            } else if let Some(j) =
                (0..3).find(|&j| want[j] > want[(j + 1) % 3] + want[(j + 2) % 3])
            {
                obtuse[j] += 1;
            }
        }
        // Every case was met: degenerate faces and a dominant (obtuse) share at each corner.
        assert!(
            zero > 1000 && obtuse.iter().all(|&n| n > 1000),
            "{zero} {obtuse:?}"
        );
    }
}
