//! Per-vertex normals as trimesh2 computes them (Max 1999): the sum over adjacent faces of
//! the face normal (a x b, unnormalised) divided by the product of the squared lengths of the
//! two edges meeting at the vertex, then normalised.

use crate::mesh::topology::CornerLists;
use crate::prefetch;
use crate::prepare::face_order::{
    FaceParts, Later, add_later, add_or_keep, as_atomic_f32, in_parts,
};
use crate::prepare::lanes::{LANES, avx2_twin, gather, lane_items};
use crate::prepare::pointareas::face_corner_areas;
use glam::Vec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU32, Ordering};

/// Unit vertex normals, object space, pointing to the side from which the faces wind
/// counter-clockwise. Faces with a zero-length edge contribute nothing; a vertex with no
/// contribution gets (1, 0, 0), as trimesh2's `normalize` does.
pub fn vertex_normals(positions: &[Vec3], faces: &[[u32; 3]], topo: &CornerLists) -> Vec<Vec3> {
    normals_and_areas(positions, faces, &FaceParts::new(faces.len(), topo), None).0
}

/// [`vertex_normals`], the point areas ([`crate::prepare::pointareas::point_areas`]) and the
/// corner areas ([`crate::prepare::pointareas::corner_areas`]) in one pass over the faces
/// (each face's corners read once for both), bit for bit what the three functions give:
/// (unit normals, point areas, corner areas), object space, areas in units squared.
pub fn vertex_normals_and_areas(
    positions: &[Vec3],
    faces: &[[u32; 3]],
    topo: &CornerLists,
) -> (Vec<Vec3>, Vec<f32>, Vec<[f32; 3]>) {
    vertex_normals_and_areas_with(positions, faces, &FaceParts::new(faces.len(), topo))
}

/// [`vertex_normals_and_areas`] in the faces' `parts`, worked out already.
pub(crate) fn vertex_normals_and_areas_with(
    positions: &[Vec3],
    faces: &[[u32; 3]],
    parts: &FaceParts,
) -> (Vec<Vec3>, Vec<f32>, Vec<[f32; 3]>) {
    let mut corner_areas = vec![[0.0f32; 3]; faces.len()];
    let (normals, point_areas) = normals_and_areas(
        positions,
        faces,
        parts,
        Some(as_atomic_f32(corner_areas.as_flattened_mut())),
    );
    (normals, point_areas, corner_areas)
}

/// The normals and (where `corner_areas` is given, else zeros) the point areas, face by face
/// ([`crate::prepare::face_order`]): each face's weighted normal at each corner
/// ([`face_normals`]) and the corner's area ([`face_corner_areas`], also stored in
/// `corner_areas`, an [`as_atomic_f32`] view, three a face) added to its vertex's sums, which
/// start as the serial sums do (`Vec3::ZERO`; `-0.0`, as `f32`'s `Sum` starts), so the same
/// bits.
fn normals_and_areas(
    positions: &[Vec3],
    faces: &[[u32; 3]],
    parts: &FaceParts,
    corner_areas: Option<&[AtomicU32]>,
) -> (Vec<Vec3>, Vec<f32>) {
    let nv = positions.len();
    let part = parts.part_len(std::mem::size_of::<Later<4>>());
    let mut acc = vec![[0.0, 0.0, 0.0, -0.0f32]; nv];
    let inputs = NormalsInputs {
        positions,
        first: parts.first_corners(),
        acc: as_atomic_f32(acc.as_flattened_mut()),
        corner_areas,
    };
    let later = in_parts(
        faces,
        part,
        |lo, fs, later| normals_part(&inputs, lo, fs, later),
        // SAFETY: `in_parts` calls this only where `has_avx2` saw the CPU run AVX2.
        |lo, fs, later| unsafe { normals_part_avx2(&inputs, lo, fs, later) },
    );
    add_later(&mut acc, &later);
    drop(later);
    acc.par_iter()
        .with_min_len(4096)
        .map(|a| (normalize_or_x(Vec3::new(a[0], a[1], a[2])), a[3]))
        .unzip()
}

/// What the normals' pass reads, and the sums it adds to.
struct NormalsInputs<'a> {
    positions: &'a [Vec3],
    /// Each vertex's first corner ([`FaceParts::first_corners`]).
    first: &'a [u32],
    /// Each vertex's four sums (normal x, y, z; point area), f32 bits.
    acc: &'a [AtomicU32],
    /// Where given, each face's three corner areas are stored here (f32 bits).
    corner_areas: Option<&'a [AtomicU32]>,
}

/// The faces `fs`, numbered from `lo`: each face's weighted normals ([`face_normals`]) and
/// corner areas ([`face_corner_areas`]), made eight faces at a time (a loop over the lanes of
/// the two branch-free formulas, which the compiler vectorises), then added face by face and
/// corner by corner to the sums of the vertices whose first corner is in this part, else kept
/// in `later`.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // index loops over the lanes, the form that vectorises
fn normals_part(a: &NormalsInputs, lo: usize, fs: &[[u32; 3]], later: &mut Vec<Later<4>>) {
    let own_from = (3 * lo) as u32;
    for (c, chunk) in fs.chunks(LANES).enumerate() {
        for t in prefetch::ahead(fs, (c + prefetch::CHUNKS_AHEAD) * LANES, LANES) {
            for &v in t {
                prefetch::hint(a.positions.get(v as usize));
                prefetch::hint(a.acc.get(4 * v as usize));
            }
        }
        let f = lane_items(chunk.len()).map(|l| chunk[l]);
        let p = [0, 1, 2].map(|k| gather(a.positions, &f, k));
        // terms[j][q][l]: corner j's normal x, y, z and area (q) of lane l's face.
        let mut terms = [[[0.0f32; LANES]; 4]; 3];
        for l in 0..LANES {
            let corners = [p[0].lane(l), p[1].lane(l), p[2].lane(l)];
            let n = face_normals(corners);
            let ca = match a.corner_areas {
                Some(_) => face_corner_areas(corners),
                None => [0.0; 3],
            };
            for j in 0..3 {
                [
                    terms[j][0][l],
                    terms[j][1][l],
                    terms[j][2][l],
                    terms[j][3][l],
                ] = [n[j].x, n[j].y, n[j].z, ca[j]];
            }
        }
        let face0 = lo + c * LANES;
        for (l, t) in chunk.iter().enumerate() {
            if let Some(out) = a.corner_areas {
                let f = face0 + l;
                for (j, slot) in out[3 * f..3 * f + 3].iter().enumerate() {
                    slot.store(terms[j][3][l].to_bits(), Ordering::Relaxed);
                }
            }
            for j in 0..3 {
                let term = [0, 1, 2, 3].map(|q| terms[j][q][l]);
                add_or_keep(a.acc, a.first, own_from, t[j], term, later);
            }
        }
    }
}

avx2_twin!(normals_part_avx2 = normals_part(
    a: &NormalsInputs,
    lo: usize,
    fs: &[[u32; 3]],
    later: &mut Vec<Later<4>>
));

/// The weighted face normal that each corner of the face of corner positions `p0, p1, p2`
/// adds to its vertex ([`corner_normal`]'s, the face's cross product made once).
#[inline(always)]
fn face_normals([p0, p1, p2]: [Vec3; 3]) -> [Vec3; 3] {
    let (a, b, c) = (p0 - p1, p1 - p2, p2 - p0);
    let (l2a, l2b, l2c) = (a.length_squared(), b.length_squared(), c.length_squared());
    let n = a.cross(b);
    let w = [
        n * (1.0 / (l2a * l2c)),
        n * (1.0 / (l2b * l2a)),
        n * (1.0 / (l2c * l2b)),
    ];
    // Made either way and then chosen (no branch, so that eight faces' run in vector lanes).
    let degenerate = (l2a == 0.0) | (l2b == 0.0) | (l2c == 0.0);
    if degenerate { [Vec3::ZERO; 3] } else { w }
}

/// The weighted face normal a x b / (|e1|² |e2|²) that corner `j` of face `f` adds to its
/// vertex (e1, e2 the edges meeting there), or zero for a face with a zero-length edge: the
/// formula, one corner at a time (the pass makes a face's three at once, [`face_normals`],
/// by the same operations; the tests hold it to this).
#[cfg(test)]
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
    use crate::prepare::pointareas::{corner_areas, point_area};

    #[test]
    fn face_by_face_equals_the_serial_sums_bit_for_bit() {
        // Degenerate faces (a repeated vertex, a zero-length edge), an unused vertex, mixed
        // magnitudes; parts of every size the pass may take.
        let mut m = crate::mesh::shapes::builtin("blob").unwrap();
        let n = m.positions.len() as u32;
        m.positions.push(Vec3::new(1e-20, 3.0, -0.0));
        m.positions.push(Vec3::splat(7.0));
        m.faces
            .extend([[0, 0, 1], [1, 2, 2], [3, 4, 5], [n, 1, 2], [5, 5, 5]]);
        let nv = m.positions.len();
        let topo = CornerLists::build(nv, &m.faces);
        let ca = corner_areas(&m.positions, &m.faces);
        let (want_n, want_a): (Vec<Vec3>, Vec<f32>) = (0..nv)
            .map(|v| {
                let c = topo.corners(v);
                let sum = c.iter().fold(Vec3::ZERO, |s, &c| {
                    s + corner_normal(&m.positions, &m.faces[c as usize / 3], c as usize % 3)
                });
                (normalize_or_x(sum), point_area(&ca, c))
            })
            .unzip();
        let bits = |v: &[Vec3]| -> Vec<[u32; 3]> {
            v.iter().map(|x| x.to_array().map(f32::to_bits)).collect()
        };
        let abits = |v: &[f32]| -> Vec<u32> { v.iter().map(|x| x.to_bits()).collect() };
        for threads in [1, 2, 7] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let (got_n, got_a, got_ca) =
                pool.install(|| vertex_normals_and_areas(&m.positions, &m.faces, &topo));
            assert_eq!(bits(&got_n), bits(&want_n), "{threads} threads");
            assert_eq!(abits(&got_a), abits(&want_a), "{threads} threads");
            assert_eq!(
                abits(got_ca.as_flattened()),
                abits(ca.as_flattened()),
                "{threads} threads"
            );
        }
        assert_eq!(
            bits(&vertex_normals(&m.positions, &m.faces, &topo)),
            bits(&want_n)
        );
        assert_eq!(want_n[nv - 1], Vec3::X);
    }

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
