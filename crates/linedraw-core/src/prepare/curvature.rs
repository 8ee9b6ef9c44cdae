//! Principal curvatures, principal directions and the derivative of curvature per vertex
//! (Rusinkiewicz, "Estimating curvatures and their derivatives on triangle meshes", 3DPVT
//! 2004), following trimesh2's `need_curvatures` and `need_dcurv` step by step.
//!
//! Per face, the second fundamental form (ku, kuv, kv) is fitted by least squares to the
//! change of normals along the three edges, in a face frame (t, b); it is rotated into each
//! corner's vertex frame and accumulated weighted by the corner's Voronoi area share. The
//! derivative of curvature C = (C111, C112, C122, C222) is fitted the same way from the change
//! of the per-vertex second fundamental forms along edges, in the (pdir1, pdir2) frame.
//!
//! The scalar functions here ([`rot_coord_sys`], [`proj_curv`], [`proj_dcurv`],
//! [`diagonalize_curv`]) are the formulas. The per-face fits run eight faces at a time on
//! [`lanes`] (in 256-bit registers where the CPU has AVX2), with the same operations in the
//! same order. The curvature pass then adds each face's terms to its corners' vertices as it
//! goes, face by face as trimesh2's serial loop does, in parallel parts of the faces whose
//! border vertices' terms are kept and added after, in order ([`curvatures`]); the derivative
//! pass stores its fits and runs its per-vertex sums eight vertices at a time, each lane adding
//! its vertex's corner terms in corner order. Either way each sum runs over its vertex's corners
//! in corner order, as trimesh2's loop over faces adds them. Where a lane pass
//! rotates a tensor, it loops over the lanes of the scalar formula itself (which the compiler
//! vectorises better than the same operations written lane-wise). Every fit and sum is bit for
//! bit what the one-face or one-vertex loops of the module `scalar` (kept for the tests) give.

use crate::memory::dcurv_parts;
use crate::mesh::topology::{CornerLists, as_atomic};
use crate::prefetch;
use crate::prepare::lanes::{self, D, F, LANES, M, V3, avx2_twin, has_avx2};
use crate::prepare::normals::normalize_or_x;
use glam::Vec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU32, Ordering};

#[cfg(test)]
mod scalar;

/// Per-vertex curvature, object space (curvatures in 1 / object units).
#[derive(Clone, Debug, Default)]
pub struct Curvature {
    /// Principal curvature of larger magnitude (|curv1| ≥ |curv2|).
    pub curv1: Vec<f32>,
    /// The other principal curvature.
    pub curv2: Vec<f32>,
    /// Unit direction of `curv1`, tangent to the surface. (The direction of `curv2`, pdir2,
    /// is not stored: it is normal × pdir1, bit for bit as [`diagonalize_curv`] makes it, see
    /// [`Curvature::pdir2`].)
    pub pdir1: Vec<Vec3>,
}

impl Curvature {
    /// `n` vertices of zeros (to be filled).
    pub(crate) fn zeros(n: usize) -> Curvature {
        Curvature {
            curv1: vec![0.0; n],
            curv2: vec![0.0; n],
            pdir1: vec![Vec3::ZERO; n],
        }
    }

    /// The unit direction of `curv2` at vertex `v` of unit normal `normal` (the normal the
    /// curvature pass was given): normal × pdir1, the operation [`diagonalize_curv`] makes it
    /// with, so the same bits.
    #[inline]
    pub fn pdir2(&self, v: usize, normal: Vec3) -> Vec3 {
        normal.cross(self.pdir1[v])
    }
}

#[inline]
const fn next(j: usize) -> usize {
    (j + 1) % 3
}
#[inline]
const fn prev(j: usize) -> usize {
    (j + 2) % 3
}

/// Rotates the frame (old_u, old_v) about the axis old_u × old_v x new_norm so that it
/// becomes perpendicular to `new_norm` (trimesh2 `rot_coord_sys`).
#[inline(always)]
pub fn rot_coord_sys(old_u: Vec3, old_v: Vec3, new_norm: Vec3) -> (Vec3, Vec3) {
    let old_norm = old_u.cross(old_v);
    let ndot = old_norm.dot(new_norm);
    if ndot <= -1.0 {
        return (-old_u, -old_v);
    }
    let perp_old = new_norm - ndot * old_norm;
    let dperp = (old_norm + new_norm) * (1.0 / (1.0 + ndot));
    (
        old_u - dperp * old_u.dot(perp_old),
        old_v - dperp * old_v.dot(perp_old),
    )
}

/// Re-expresses the curvature tensor (ku, kuv, kv) given in the orthonormal basis
/// (old_u, old_v) in the basis (new_u, new_v) (trimesh2 `proj_curv`).
#[inline(always)]
pub fn proj_curv(old_u: Vec3, old_v: Vec3, k: [f32; 3], new_u: Vec3, new_v: Vec3) -> [f32; 3] {
    let (ru, rv) = rot_coord_sys(new_u, new_v, old_u.cross(old_v));
    let (u1, v1) = (ru.dot(old_u), ru.dot(old_v));
    let (u2, v2) = (rv.dot(old_u), rv.dot(old_v));
    [
        k[0] * u1 * u1 + k[1] * (2.0 * u1 * v1) + k[2] * v1 * v1,
        k[0] * u1 * u2 + k[1] * (u1 * v2 + u2 * v1) + k[2] * v1 * v2,
        k[0] * u2 * u2 + k[1] * (2.0 * u2 * v2) + k[2] * v2 * v2,
    ]
}

/// Re-expresses the derivative-of-curvature tensor (C111, C112, C122, C222) from the basis
/// (old_u, old_v) in the basis (new_u, new_v) (trimesh2 `proj_dcurv`).
#[inline(always)]
pub fn proj_dcurv(old_u: Vec3, old_v: Vec3, d: [f32; 4], new_u: Vec3, new_v: Vec3) -> [f32; 4] {
    let (ru, rv) = rot_coord_sys(new_u, new_v, old_u.cross(old_v));
    let (u1, v1) = (ru.dot(old_u), ru.dot(old_v));
    let (u2, v2) = (rv.dot(old_u), rv.dot(old_v));
    [
        d[0] * u1 * u1 * u1
            + d[1] * 3.0 * u1 * u1 * v1
            + d[2] * 3.0 * u1 * v1 * v1
            + d[3] * v1 * v1 * v1,
        d[0] * u1 * u1 * u2
            + d[1] * (u1 * u1 * v2 + 2.0 * u2 * u1 * v1)
            + d[2] * (u2 * v1 * v1 + 2.0 * u1 * v1 * v2)
            + d[3] * v1 * v1 * v2,
        d[0] * u1 * u2 * u2
            + d[1] * (u2 * u2 * v1 + 2.0 * u1 * u2 * v2)
            + d[2] * (u1 * v2 * v2 + 2.0 * u2 * v2 * v1)
            + d[3] * v1 * v2 * v2,
        d[0] * u2 * u2 * u2
            + d[1] * 3.0 * u2 * u2 * v2
            + d[2] * 3.0 * u2 * v2 * v2
            + d[3] * v2 * v2 * v2,
    ]
}

/// Principal curvatures and directions of the tensor (ku, kuv, kv) in the frame
/// (old_u, old_v), made tangent to `new_norm`, by one Jacobi rotation; returns
/// (pdir1, pdir2, k1, k2) with |k1| ≥ |k2| and pdir2 = new_norm × pdir1 (trimesh2
/// `diagonalize_curv`).
#[inline(always)]
pub fn diagonalize_curv(
    old_u: Vec3,
    old_v: Vec3,
    k: [f32; 3],
    new_norm: Vec3,
) -> (Vec3, Vec3, f32, f32) {
    let (ru, rv) = rot_coord_sys(old_u, old_v, new_norm);
    let [ku, kuv, kv] = k;
    let (mut c, mut s, mut tt) = (1.0f32, 0.0f32, 0.0f32);
    if kuv != 0.0 {
        let h = 0.5 * (kv - ku) / kuv;
        tt = if h < 0.0 {
            1.0 / (h - (1.0 + h * h).sqrt())
        } else {
            1.0 / (h + (1.0 + h * h).sqrt())
        };
        c = 1.0 / (1.0 + tt * tt).sqrt();
        s = tt * c;
    }
    let mut k1 = ku - tt * kuv;
    let mut k2 = kv + tt * kuv;
    let pdir1 = if k1.abs() >= k2.abs() {
        c * ru - s * rv
    } else {
        std::mem::swap(&mut k1, &mut k2);
        s * ru + c * rv
    };
    (pdir1, new_norm.cross(pdir1), k1, k2)
}

/// A per-face least-squares fit in its face frame (t, b): the second fundamental form
/// (ku, kuv, kv, unused) or the derivative of curvature (C111, C112, C122, C222), or none
/// where the system was singular (degenerate faces), which then contribute nothing, as in
/// trimesh2. The frame is not kept and "none" is a marker in `k[0]` (16 bytes a face, not
/// 44): the sums make the frame again from the face's corners (`face_frame_l`), by the same
/// operations, so with the same bits.
#[derive(Clone, Copy, Debug)]
pub struct FaceFit {
    k: [f32; 4],
}

/// The bits of `k[0]` in a fit that is none: a signalling NaN, which no arithmetic makes
/// (operations give quiet NaNs), so no fit that was solved reads as none.
const NO_FIT: u32 = 0x7f80_0001;

impl Default for FaceFit {
    /// No fit.
    fn default() -> Self {
        FaceFit {
            k: [f32::from_bits(NO_FIT), 0.0, 0.0, 0.0],
        }
    }
}

impl FaceFit {
    /// Whether the system was solved (the fit contributes).
    #[inline(always)]
    fn ok(&self) -> bool {
        self.k[0].to_bits() != NO_FIT
    }

    /// The fit, or None where its system was singular.
    #[cfg(test)]
    #[inline]
    fn get(&self) -> Option<[f32; 4]> {
        self.ok().then_some(self.k)
    }
}

/// trimesh2's initial frame of vertex `v`: the last face side leaving it (in face order, as
/// trimesh2's serial loop leaves it), crossed with the normal, and normal x that.
#[inline(always)]
fn initial_frame(
    v: usize,
    positions: &[Vec3],
    faces: &[[u32; 3]],
    n: Vec3,
    topo: &CornerLists,
) -> (Vec3, Vec3) {
    let d = match topo.corners(v).last() {
        Some(&c) => {
            let (f, j) = (c as usize / 3, c as usize % 3);
            let t = &faces[f];
            positions[t[next(j)] as usize] - positions[t[j] as usize]
        }
        None => Vec3::ZERO,
    };
    let p1 = normalize_or_x(d.cross(n));
    (p1, n.cross(p1))
}

/// The face frames (t, b) and edge vectors of eight faces: trimesh2's face frame, t along edge
/// 0 (corner 1 → corner 2), b = n × t in the face plane, and the three edge vectors e\[j\]
/// opposite corner j.
#[inline(always)]
fn face_frame_l(positions: &[Vec3], f: &[[u32; 3]; LANES]) -> ([V3; 3], V3, V3) {
    frame_of_corners([
        gather(positions, f, 0),
        gather(positions, f, 1),
        gather(positions, f, 2),
    ])
}

/// [`face_frame_l`] from the corners' positions `v` of eight faces.
#[inline(always)]
fn frame_of_corners(v: [V3; 3]) -> ([V3; 3], V3, V3) {
    let e = [v[2] - v[1], v[0] - v[2], v[1] - v[0]];
    let t = e[0].normalize_or_x();
    let n = e[0].cross(e[1]);
    let b = n.cross(t).normalize_or_x();
    (e, t, b)
}

/// [`proj_curv`] on eight lanes: a loop over the lanes of the scalar formula, which the
/// compiler vectorises (better than it does the same operations written lane-wise).
#[inline(always)]
fn proj_curv_lanes(old_u: V3, old_v: V3, k: [F; 3], new_u: V3, new_v: V3) -> [F; 3] {
    let mut out = [F::splat(0.0); 3];
    for l in 0..LANES {
        let kl = proj_curv(
            old_u.lane(l),
            old_v.lane(l),
            [k[0].0[l], k[1].0[l], k[2].0[l]],
            new_u.lane(l),
            new_v.lane(l),
        );
        for q in 0..3 {
            out[q].0[l] = kl[q];
        }
    }
    out
}

/// [`proj_dcurv`] on eight lanes, as [`proj_curv_lanes`].
#[inline(always)]
fn proj_dcurv_lanes(old_u: V3, old_v: V3, d: [F; 4], new_u: V3, new_v: V3) -> [F; 4] {
    let mut out = [F::splat(0.0); 4];
    for l in 0..LANES {
        let dl = proj_dcurv(
            old_u.lane(l),
            old_v.lane(l),
            [d[0].0[l], d[1].0[l], d[2].0[l], d[3].0[l]],
            new_u.lane(l),
            new_v.lane(l),
        );
        for q in 0..4 {
            out[q].0[l] = dl[q];
        }
    }
    out
}

/// Lane `l` of a chunk of `n` items: the item itself, or the chunk's last one for the lanes
/// past its end (they compute again what their last item computes, and are not stored).
#[inline(always)]
fn lane_items(n: usize) -> [usize; LANES] {
    std::array::from_fn(|l| l.min(n - 1))
}

/// The positions of corner `k` of eight faces.
#[inline(always)]
fn gather(points: &[Vec3], f: &[[u32; 3]; LANES], k: usize) -> V3 {
    let mut out = V3::splat(Vec3::ZERO);
    for l in 0..LANES {
        let p = points[f[l][k] as usize];
        (out.x.0[l], out.y.0[l], out.z.0[l]) = (p.x, p.y, p.z);
    }
    out
}

/// The second-fundamental-form fits (ku, kuv, kv) of eight faces (see [`curvatures`]),
/// whether each was solved, and the face frames (t, b) they are given in.
#[inline(always)]
fn curvature_fit_l(
    positions: &[Vec3],
    normals: &[Vec3],
    f: &[[u32; 3]; LANES],
) -> ([D; 3], M, V3, V3) {
    let (e, t, b) = face_frame_l(positions, f);
    let n = [
        gather(normals, f, 0),
        gather(normals, f, 1),
        gather(normals, f, 2),
    ];
    let zero = D::splat(0.0);
    let mut m = [zero; 3];
    let mut w = [[zero; 3]; 3];
    for j in 0..3 {
        let (u, v) = (e[j].dot(t).to_f64(), e[j].dot(b).to_f64());
        w[0][0] = w[0][0] + u * u;
        w[0][1] = w[0][1] + u * v;
        w[2][2] = w[2][2] + v * v;
        let dn = n[prev(j)] - n[next(j)];
        let (dnu, dnv) = (dn.dot(t).to_f64(), dn.dot(b).to_f64());
        m[0] = m[0] + dnu * u;
        m[1] = m[1] + (dnu * v + dnv * u);
        m[2] = m[2] + dnv * v;
    }
    w[1][1] = w[0][0] + w[2][2];
    w[1][2] = w[0][1];
    let (k, ok) = lanes::solve_spd(w, m);
    (k, ok, t, b)
}

/// Stores lane `l` of eight fits (or the empty fit where `ok` is false).
#[inline(always)]
fn store_fit(out: &mut FaceFit, l: usize, k: &[F], ok: M) {
    *out = if ok.0[l] {
        FaceFit {
            k: std::array::from_fn(|i| k.get(i).map_or(0.0, |x| x.0[l])),
        }
    } else {
        FaceFit::default()
    };
}

/// Asks the cache for the fits, corner weights and corners of the faces around vertex `v` (see
/// [`prefetch`]).
#[inline(always)]
fn prefetch_fits(v: usize, f: &FitsOfFaces) {
    for face in f.topo.faces_of(v) {
        prefetch::hint(f.fits.get(face.wrapping_sub(f.first_face)));
        prefetch::hint(f.corner_weights.get(face));
        prefetch::hint(f.faces.get(face));
    }
}

/// Computes curvatures from positions, unit normals and corner weights (each corner's area
/// over its vertex's point area, [`corner_weights`](crate::prepare::pointareas::corner_weights)).
///
/// Face by face, as trimesh2's loop goes: each face's fit (eight faces at a time), rotated
/// into the frame of each corner's vertex and added, weighted, to that vertex's sum, so that
/// each sum runs over its vertex's corners in corner order. In parallel over parts of the faces
/// (four a thread, of at least 4,096 faces): a part adds straight to the sums of the vertices whose first corner is in
/// it, and keeps, in order, the terms it has for the others (whose sums an earlier part has
/// begun); those are added after, part by part. Neither the parts nor the thread count change
/// a bit of the result.
pub fn curvatures(
    positions: &[Vec3],
    faces: &[[u32; 3]],
    normals: &[Vec3],
    corner_weights: &[[f32; 3]],
    topo: &CornerLists,
) -> Curvature {
    let part = part_len(faces.len(), topo);
    curvatures_in_parts(positions, faces, normals, corner_weights, topo, part)
}

/// Faces per part of the curvature pass ([`curvatures`]): four parts a thread, of at least
/// 4,096 faces, where the terms the parts would keep for later fit in [`kept_bytes_max`];
/// else the whole mesh in one part (on one thread: faces numbered in no order near their
/// vertices' would have most of their terms kept). The terms kept are those of the vertices
/// on a part's border with earlier parts: 2.5–11% of the corners on the Loop-subdivided
/// bunnies, Igea and Lucy, a third to three quarters on the bunny and the dragon, 16 bytes
/// each.
fn part_len(faces: usize, topo: &CornerLists) -> usize {
    let part = faces.div_ceil(4 * rayon::current_num_threads()).max(4096);
    if kept_terms(topo, part) * std::mem::size_of::<Later>() <= kept_bytes_max(faces) {
        part
    } else {
        faces.max(1)
    }
}

/// The most bytes the curvature pass keeps terms in: 8 a face (half the 16 a face of the
/// fits it does not store, which the memory estimate counts), or 64 MiB.
fn kept_bytes_max(faces: usize) -> usize {
    (8 * faces).max(64 << 20)
}

/// How many corner terms the curvature pass would keep in parts of `part` faces: each vertex's
/// corners past the part of its first one (corners are sorted).
fn kept_terms(topo: &CornerLists, part: usize) -> usize {
    (0..topo.vertex_count())
        .into_par_iter()
        .with_min_len(4096)
        .map(|v| {
            let c = topo.corners(v);
            match c.first() {
                Some(&first) => {
                    let end = 3 * (first as usize / 3 / part + 1) * part;
                    c.len() - c.partition_point(|&x| (x as usize) < end)
                }
                None => 0,
            }
        })
        .sum()
}

/// [`curvatures`] in parts of `part` faces.
fn curvatures_in_parts(
    positions: &[Vec3],
    faces: &[[u32; 3]],
    normals: &[Vec3],
    corner_weights: &[[f32; 3]],
    topo: &CornerLists,
    part: usize,
) -> Curvature {
    let nv = positions.len();
    let mut out = Curvature::zeros(nv);
    // Per vertex, its sums (ku, kuv, kv) as f32 bits (each added to by one part at a time)
    // and its first corner (which says the part that begins them): one 16-byte slot, so that
    // a corner's test and sum read one cache line. And its initial frame (u0, w0 = n × u0),
    // u0 held where pdir1 goes.
    let mut acc = vec![0u32; 4 * nv];
    (out.pdir1.par_iter_mut(), acc.par_chunks_mut(4))
        .into_par_iter()
        .enumerate()
        .with_min_len(4096)
        .for_each(|(v, (d, slot))| {
            *d = initial_frame(v, positions, faces, normals[v], topo).0;
            slot[3] = topo.corners(v).first().copied().unwrap_or(u32::MAX);
        });
    let inputs = CurvatureInputs {
        positions,
        normals,
        corner_weights,
        u0: &out.pdir1,
        acc: as_atomic(&mut acc),
    };
    let use_avx2 = has_avx2();
    let later: Vec<Vec<Later>> = faces
        .par_chunks(part.max(1))
        .enumerate()
        .map(|(k, fs)| {
            let mut later = Vec::new();
            if use_avx2 {
                // SAFETY: `has_avx2` saw the CPU run AVX2.
                unsafe { curvature_part_avx2(&inputs, k * part, fs, &mut later) }
            } else {
                curvature_part(&inputs, k * part, fs, &mut later)
            }
            later
        })
        .collect();
    // The kept terms, part by part (in parallel over ranges of vertices: each range takes the
    // terms of its own vertices, in order).
    let range = nv.div_ceil(rayon::current_num_threads()).max(4096);
    acc.par_chunks_mut(4 * range)
        .enumerate()
        .for_each(|(r, sums)| {
            let lo = (r * range) as u32;
            let n = (sums.len() / 4) as u32;
            for t in later.iter().flatten() {
                let i = t.vertex.wrapping_sub(lo);
                if i < n {
                    let s = &mut sums[4 * i as usize..4 * i as usize + 3];
                    for (x, term) in s.iter_mut().zip(t.term) {
                        *x = (f32::from_bits(*x) + term).to_bits();
                    }
                }
            }
        });
    drop(later);
    // Each vertex's sum diagonalised in its frame.
    (
        out.curv1.par_iter_mut(),
        out.curv2.par_iter_mut(),
        out.pdir1.par_iter_mut(),
    )
        .into_par_iter()
        .enumerate()
        .with_min_len(4096)
        .for_each(|(v, (k1, k2, d))| {
            let n = normals[v];
            let u = *d;
            let a = std::array::from_fn(|q| f32::from_bits(acc[4 * v + q]));
            (*d, _, *k1, *k2) = diagonalize_curv(u, n.cross(u), a, n);
        });
    out
}

/// A weighted corner term kept for a vertex whose sum an earlier part began.
struct Later {
    vertex: u32,
    term: [f32; 3],
}

/// What the curvature pass reads, and the sums it adds to.
struct CurvatureInputs<'a> {
    positions: &'a [Vec3],
    normals: &'a [Vec3],
    corner_weights: &'a [[f32; 3]],
    /// Each vertex's initial frame's u0 (w0 = normal × u0).
    u0: &'a [Vec3],
    /// Each vertex's sums (f32 bits) and first corner, four words a vertex.
    acc: &'a [AtomicU32],
}

/// The faces `fs`, numbered from `first`: their fits, eight at a time, each rotated into the
/// frame of each corner's vertex, weighted, and added to the vertex's sum where this part
/// holds the vertex's first corner, else kept in `later`, face by face and corner by corner
/// (`sum += weight * term`, as trimesh2 adds them).
#[inline(always)]
#[allow(clippy::needless_range_loop)] // index loops over the lanes, the form that vectorises
fn curvature_part(a: &CurvatureInputs, first: usize, fs: &[[u32; 3]], later: &mut Vec<Later>) {
    let own_from = (3 * first) as u32;
    for (c, chunk) in fs.chunks(LANES).enumerate() {
        let next = (c + CHUNKS_AHEAD) * LANES;
        for t in fs.get(next..(next + LANES).min(fs.len())).unwrap_or(&[]) {
            for &v in t {
                let v = v as usize;
                prefetch::hint(a.positions.get(v));
                prefetch::hint(a.normals.get(v));
                prefetch::hint(a.u0.get(v));
                prefetch::hint(a.acc.get(4 * v));
            }
        }
        let f = lane_items(chunk.len()).map(|l| chunk[l]);
        let (k, ok, t, b) = curvature_fit_l(a.positions, a.normals, &f);
        // Rounded to f32 in vector registers and kept whole (`black_box`, a codegen hint
        // only): else the compiler sinks the solve into the per-lane adds below and runs it
        // lane by lane in scalar registers.
        let k = std::hint::black_box(k.map(D::to_f32));
        let mut terms = [[F::splat(0.0); 3]; 3];
        for j in 0..3 {
            let u = gather(a.u0, &f, j);
            let n = gather(a.normals, &f, j);
            terms[j] = proj_curv_lanes(t, b, k, u, n.cross(u));
        }
        let terms = std::hint::black_box(terms);
        let face0 = first + c * LANES;
        for l in 0..chunk.len() {
            if !ok.0[l] {
                continue;
            }
            let wt = a.corner_weights[face0 + l];
            for j in 0..3 {
                let v = f[l][j] as usize;
                let mut term = [0.0f32; 3];
                for q in 0..3 {
                    term[q] = wt[j] * terms[j][q].0[l];
                }
                // The vertex's first corner: here or in an earlier part (it has one here).
                let s = &a.acc[4 * v..4 * v + 4];
                if s[3].load(Ordering::Relaxed) >= own_from {
                    for q in 0..3 {
                        let x = f32::from_bits(s[q].load(Ordering::Relaxed)) + term[q];
                        s[q].store(x.to_bits(), Ordering::Relaxed);
                    }
                } else {
                    later.push(Later {
                        vertex: v as u32,
                        term,
                    });
                }
            }
        }
    }
}

avx2_twin!(curvature_part_avx2 = curvature_part(
    a: &CurvatureInputs,
    first: usize,
    fs: &[[u32; 3]],
    later: &mut Vec<Later>
));

/// Runs a per-face kernel on each chunk of up to eight faces and their fits, in parallel:
/// `avx2` (the kernel compiled for AVX2) where the CPU has it, else `plain`. Before each
/// chunk, `ahead` is called with each vertex of the chunk [`CHUNKS_AHEAD`] later, to ask the
/// cache for what the kernel will gather there ([`prefetch`]).
fn face_chunks(
    fits: &mut [FaceFit],
    faces: &[[u32; 3]],
    ahead: impl Fn(usize) + Sync,
    plain: impl Fn(&mut [FaceFit], &[[u32; 3]]) + Sync,
    avx2: impl Fn(&mut [FaceFit], &[[u32; 3]]) + Sync,
) {
    let use_avx2 = has_avx2();
    fits.par_chunks_mut(LANES)
        .zip(faces.par_chunks(LANES))
        .enumerate()
        .with_min_len(64)
        .for_each(|(i, (out, fs))| {
            let later = (i + CHUNKS_AHEAD) * LANES;
            for f in faces
                .get(later..(later + LANES).min(faces.len()))
                .unwrap_or(&[])
            {
                for &v in f {
                    ahead(v as usize);
                }
            }
            if use_avx2 {
                avx2(out, fs)
            } else {
                plain(out, fs)
            }
        });
}

/// How many chunks of faces ahead the per-face passes ask for their vertices' data.
const CHUNKS_AHEAD: usize = 2;

/// Derivative of curvature per vertex, (C111, C112, C122, C222) in the (pdir1, pdir2) frame
/// (1 / object units squared). `fits` is scratch space (as [`curvatures`] leaves it): it is
/// cut to a part of the faces and holds the last part's derivative fits on return.
///
/// From [`DCURV_PARTS_FROM`](crate::memory::DCURV_PARTS_FROM) faces on, the faces are taken
/// in [`DCURV_PARTS`](crate::memory::DCURV_PARTS) consecutive parts ([`dcurv_parts`]), so that
/// only one part's fits are held at once (16 bytes a face over the parts): each part's fits,
/// then each vertex's sum over its corners in that part, carried on from the earlier parts'
/// sum. A vertex's corners are in face order, so each sum still runs over them in corner
/// order: the same operations as in one pass, the same bits. (It costs: the eight-vertex sums
/// run as many times as the most corners one of their vertices has in each part, about a
/// quarter more sum work on meshes numbered in no common order, so smaller meshes, whose
/// memory matters less, are done in one part.)
pub fn dcurv(
    positions: &[Vec3],
    faces: &[[u32; 3]],
    normals: &[Vec3],
    curv: &Curvature,
    corner_weights: &[[f32; 3]],
    topo: &CornerLists,
    fits: &mut Vec<FaceFit>,
) -> Vec<[f32; 4]> {
    dcurv_in_parts(
        positions,
        faces,
        normals,
        curv,
        corner_weights,
        topo,
        fits,
        dcurv_parts(faces.len()),
    )
}

/// [`dcurv`] in `parts` parts.
#[allow(clippy::too_many_arguments)]
fn dcurv_in_parts(
    positions: &[Vec3],
    faces: &[[u32; 3]],
    normals: &[Vec3],
    curv: &Curvature,
    corner_weights: &[[f32; 3]],
    topo: &CornerLists,
    fits: &mut Vec<FaceFit>,
    parts: usize,
) -> Vec<[f32; 4]> {
    let part = faces.len().div_ceil(parts.max(1)).max(1);
    fits.truncate(part);
    fits.shrink_to_fit();
    let mut out = vec![[0.0f32; 4]; curv.curv1.len()];
    for lo in (0..faces.len()).step_by(part) {
        let hi = (lo + part).min(faces.len());
        dcurv_fits(positions, &faces[lo..hi], normals, curv, fits);
        accumulate_dcurv(
            &DcurvSums {
                normals,
                curv,
                of_faces: FitsOfFaces {
                    positions,
                    faces,
                    corner_weights,
                    topo,
                    fits,
                    first_face: lo,
                },
                part: (part < faces.len()).then_some((3 * lo) as u32..(3 * hi) as u32),
            },
            &mut out,
        );
    }
    out
}

/// The derivative-of-curvature fit of each face, eight faces at a time, into `fits` (see
/// [`dcurv`]).
fn dcurv_fits(
    positions: &[Vec3],
    faces: &[[u32; 3]],
    normals: &[Vec3],
    curv: &Curvature,
    fits: &mut Vec<FaceFit>,
) {
    // Every entry is written; only the length matters.
    fits.resize(faces.len(), FaceFit::default());
    face_chunks(
        fits,
        faces,
        |v| {
            prefetch::hint(positions.get(v));
            prefetch::hint(curv.pdir1.get(v));
            prefetch::hint(normals.get(v));
            prefetch::hint(curv.curv1.get(v));
            prefetch::hint(curv.curv2.get(v));
        },
        |out, fs| dcurv_fit_chunk(out, fs, positions, normals, curv),
        // SAFETY: `face_chunks` calls this only where `has_avx2` saw the CPU run AVX2.
        |out, fs| unsafe { dcurv_fit_chunk_avx2(out, fs, positions, normals, curv) },
    );
}

/// The derivative fits of a chunk of up to eight faces into `out`.
#[inline(always)]
fn dcurv_fit_chunk(
    out: &mut [FaceFit],
    fs: &[[u32; 3]],
    positions: &[Vec3],
    normals: &[Vec3],
    curv: &Curvature,
) {
    let f = lane_items(fs.len()).map(|l| fs[l]);
    let (e, t, b) = face_frame_l(positions, &f);
    // Loops, not closures: a closure is compiled apart, without AVX2, and not always inlined.
    let mut fcurv = [[F::splat(0.0); 3]; 3];
    for j in 0..3 {
        let (mut k1, mut k2) = ([0.0f32; LANES], [0.0f32; LANES]);
        for l in 0..LANES {
            let v = f[l][j] as usize;
            (k1[l], k2[l]) = (curv.curv1[v], curv.curv2[v]);
        }
        // pdir2 = normal × pdir1 ([`Curvature::pdir2`]; the lanes' cross product is glam's,
        // bit for bit).
        let p1 = gather(&curv.pdir1, &f, j);
        // The normals gathered whole first (`black_box`, a codegen hint only): else the
        // compiler folds the cross product into the gather, lane by lane in scalar registers.
        let p2 = std::hint::black_box(gather(normals, &f, j)).cross(p1);
        fcurv[j] = proj_curv_lanes(p1, p2, [F(k1), F::splat(0.0), F(k2)], t, b);
    }
    let zero = D::splat(0.0);
    let two = D::splat(2.0);
    let mut m = [zero; 4];
    let mut w = [[zero; 4]; 4];
    for j in 0..3 {
        let mut d = [zero; 3];
        for i in 0..3 {
            d[i] = (fcurv[prev(j)][i] - fcurv[next(j)][i]).to_f64();
        }
        let (u, v) = (e[j].dot(t).to_f64(), e[j].dot(b).to_f64());
        w[0][0] = w[0][0] + u * u;
        w[0][1] = w[0][1] + u * v;
        w[3][3] = w[3][3] + v * v;
        m[0] = m[0] + u * d[0];
        m[1] = m[1] + (v * d[0] + two * u * d[1]);
        m[2] = m[2] + (two * v * d[1] + u * d[2]);
        m[3] = m[3] + v * d[2];
    }
    w[1][1] = two * w[0][0] + w[3][3];
    w[1][2] = two * w[0][1];
    w[2][2] = w[0][0] + two * w[3][3];
    w[2][3] = w[0][1];
    let (c, ok) = lanes::solve_spd(w, m);
    // As in [`curvature_fit_chunk`]: rounded in vector registers, kept whole.
    let c = std::hint::black_box(c.map(D::to_f32));
    for (l, o) in out.iter_mut().enumerate() {
        store_fit(o, l, &c, ok);
    }
}

avx2_twin!(dcurv_fit_chunk_avx2 = dcurv_fit_chunk(
    out: &mut [FaceFit],
    fs: &[[u32; 3]],
    positions: &[Vec3],
    normals: &[Vec3],
    curv: &Curvature
));

/// The `i`-th corner term of eight vertices: the fit (t, b, k) of the corner's face and the
/// corner's weight, with `on` false in the lanes whose vertex has fewer corners or whose fit
/// was singular (those lanes hold an arbitrary frame and add nothing).
struct CornerTerms {
    on: M,
    t: V3,
    b: V3,
    k: [F; 4],
    weight: F,
}

/// What the per-vertex sums read of each face around a vertex: its fit, its corner weights,
/// and its corners (whose positions give the fit's frame again, [`frame_of_corners`]).
#[derive(Clone, Copy)]
struct FitsOfFaces<'a> {
    positions: &'a [Vec3],
    faces: &'a [[u32; 3]],
    corner_weights: &'a [[f32; 3]],
    topo: &'a CornerLists,
    /// The fits of the faces from `first_face` on (`fits[f - first_face]` is face f's).
    fits: &'a [FaceFit],
    first_face: usize,
}

/// Gathers the [`CornerTerms`] of corner `i` of each lane's corner list.
#[inline(always)]
fn corner_terms(corners: &[&[u32]; LANES], i: usize, of: &FitsOfFaces) -> CornerTerms {
    // Filled one float at a time: copies of whole vectors through the stack stall the
    // loads that read them back lane by lane (store forwarding).
    let mut on = [false; LANES];
    let mut p = [[[0.0f32; LANES]; 3]; 3];
    let mut k = [[0.0f32; LANES]; 4];
    let mut weight = [0.0f32; LANES];
    for l in 0..LANES {
        let Some(&c) = corners[l].get(i) else {
            continue;
        };
        let (f, j) = (c as usize / 3, c as usize % 3);
        let fit = &of.fits[f - of.first_face];
        if !fit.ok() {
            continue;
        }
        on[l] = true;
        for (corner, &v) in of.faces[f].iter().enumerate() {
            let x = of.positions[v as usize];
            for q in 0..3 {
                p[corner][q][l] = x[q];
            }
        }
        for (kq, &fk) in k.iter_mut().zip(&fit.k) {
            kq[l] = fk;
        }
        weight[l] = of.corner_weights[f][j];
    }
    let v3 = |a: [[f32; LANES]; 3]| V3 {
        x: F(a[0]),
        y: F(a[1]),
        z: F(a[2]),
    };
    let (_, t, b) = frame_of_corners(p.map(v3));
    CornerTerms {
        on: M(on),
        t,
        b,
        k: k.map(F),
        weight: F(weight),
    }
}

/// The corner lists of the `n` (≤ eight) vertices from `v0` on, empty in the lanes past them.
#[inline(always)]
fn lane_corners(topo: &CornerLists, v0: usize, n: usize) -> [&[u32]; LANES] {
    let mut out: [&[u32]; LANES] = [&[]; LANES];
    for (l, c) in out.iter_mut().enumerate().take(n) {
        *c = topo.corners(v0 + l);
    }
    out
}

/// A corner term rotated into each lane's vertex frame: the curvature fit into the initial
/// frame, or the derivative fit into (pdir1, pdir2). (A trait, not a closure, so that it is
/// inlined and compiled for AVX2 with its caller.)
trait Project<const N: usize> {
    /// The `N` components of the term in each lane's frame.
    fn project(&self, c: &CornerTerms) -> [F; N];
}

/// The derivative fit ([`proj_dcurv`]) in the frame (pdir1, pdir2) of each lane.
struct DcurvInFrame(V3, V3);

impl Project<4> for DcurvInFrame {
    #[inline(always)]
    fn project(&self, c: &CornerTerms) -> [F; 4] {
        proj_dcurv_lanes(c.t, c.b, c.k, self.0, self.1)
    }
}

/// Sums the `N` components of each lane's corner terms, each rotated into the lane's frame
/// (`frame`) and weighted by the corner's share of its vertex's point area (its weight),
/// corner by corner in corner order: per lane, the serial sum `acc += wt * term`, from `acc`.
#[inline(always)]
fn sum_corner_terms<const N: usize>(
    corners: &[&[u32]; LANES],
    of: &FitsOfFaces,
    frame: &impl Project<N>,
    mut acc: [F; N],
) -> [F; N] {
    let deg = corners.iter().map(|c| c.len()).max().unwrap_or(0);
    for i in 0..deg {
        let c = corner_terms(corners, i, of);
        let wt = c.weight;
        let term = frame.project(&c);
        for q in 0..N {
            acc[q] = F::select(c.on, acc[q] + wt * term[q], acc[q]);
        }
    }
    acc
}

/// Each vertex's derivative of curvature: its faces' fits rotated into its (pdir1, pdir2)
/// frame, weighted by the corner's share of its Voronoi area, summed in corner order; eight
/// vertices at a time (each lane's sum is the serial one, bit for bit).
fn accumulate_dcurv(a: &DcurvSums, out: &mut [[f32; 4]]) {
    let use_avx2 = has_avx2();
    out.par_chunks_mut(LANES)
        .enumerate()
        .with_min_len(64)
        .for_each(|(i, acc)| {
            let v0 = i * LANES;
            for v in v0 + LANES..v0 + 2 * LANES {
                prefetch_fits(v, &a.of_faces);
            }
            if use_avx2 {
                // SAFETY: `has_avx2` saw the CPU run AVX2.
                unsafe { dcurv_sums_avx2(a, v0, acc) }
            } else {
                dcurv_sums(a, v0, acc)
            }
        });
}

/// The inputs of the per-vertex derivative sums.
struct DcurvSums<'a> {
    normals: &'a [Vec3],
    curv: &'a Curvature,
    of_faces: FitsOfFaces<'a>,
    /// The corners of this part of the faces (those whose fits `of_faces` holds), or `None`
    /// where the pass is in one part (every face's fit held).
    part: Option<std::ops::Range<u32>>,
}

/// The derivatives of curvature of the (up to eight) vertices from `v0` on, carried on in
/// `out` over their corners in `a`'s part of the faces.
#[inline(always)]
fn dcurv_sums(a: &DcurvSums, v0: usize, out: &mut [[f32; 4]]) {
    let n = out.len();
    let mut corners = lane_corners(a.of_faces.topo, v0, n);
    if let Some(part) = &a.part {
        corners = corners.map(|c| {
            // Sorted, so the part's corners are a run of them.
            let from = c.partition_point(|&x| x < part.start);
            let to = from + c[from..].partition_point(|&x| x < part.end);
            &c[from..to]
        });
        if corners.iter().all(|c| c.is_empty()) {
            return;
        }
    }
    let lane_v = |l: usize| v0 + l.min(n - 1);
    let p1 = V3::from_fn(|l| a.curv.pdir1[lane_v(l)]);
    let p2 = V3::from_fn(|l| a.curv.pdir2(lane_v(l), a.normals[lane_v(l)]));
    // In one part (every face's fit held) the sums start from zero; in parts, from the
    // earlier parts' sums.
    let acc = match a.part {
        None => [F::splat(0.0); 4],
        Some(_) => std::array::from_fn(|q| F::from_fn(|l| out[l.min(n - 1)][q])),
    };
    let d = sum_corner_terms(&corners, &a.of_faces, &DcurvInFrame(p1, p2), acc);
    for (l, o) in out.iter_mut().enumerate() {
        *o = d.map(|x| x.0[l]);
    }
}

avx2_twin!(dcurv_sums_avx2 = dcurv_sums(a: &DcurvSums, v0: usize, out: &mut [[f32; 4]]));

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Mesh;
    use crate::prepare::normals::vertex_normals;
    use crate::prepare::pointareas::{corner_areas, corner_weights, point_areas};

    fn bits(v: &[Vec3]) -> Vec<[u32; 3]> {
        v.iter().map(|p| p.to_array().map(f32::to_bits)).collect()
    }

    /// The eight-lane passes against the scalar ones, bit for bit, on `mesh`.
    fn lanes_match_scalar(mesh: &Mesh) {
        let (p, f) = (&mesh.positions, &mesh.faces);
        let topo = CornerLists::build(p.len(), f);
        let n = vertex_normals(p, f, &topo);
        let ca = corner_areas(p, f);
        let pa = point_areas(&ca, &topo, p.len());
        let (mut fits_l, mut fits_s) = (Vec::new(), Vec::new());
        let w = corner_weights(ca.clone(), &pa, f);
        let cl = curvatures(p, f, &n, &w, &topo);
        // Any parts of the faces, the same sums.
        for part in [1, 7, 100, f.len() / 2 + 1, f.len()] {
            // The kept terms counted ahead: the corners in a later part than their vertex's
            // first corner's.
            let kept = f
                .iter()
                .enumerate()
                .flat_map(|(i, t)| t.iter().map(move |&v| (i, v)))
                .filter(|&(i, v)| topo.corners(v as usize)[0] as usize / 3 / part != i / part)
                .count();
            assert_eq!(kept_terms(&topo, part), kept, "parts of {part}");
            let c = curvatures_in_parts(p, f, &n, &w, &topo, part);
            let fb = |c: &[f32]| c.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(fb(&c.curv1), fb(&cl.curv1), "parts of {part}");
            assert_eq!(fb(&c.curv2), fb(&cl.curv2), "parts of {part}");
            assert_eq!(bits(&c.pdir1), bits(&cl.pdir1), "parts of {part}");
        }
        // The lanes' curvature fits, eight faces at a time, as the pass makes them.
        for fs in f.chunks(LANES) {
            let fl = lane_items(fs.len()).map(|l| fs[l]);
            let (k, ok, _, _) = curvature_fit_l(p, &n, &fl);
            let k = k.map(D::to_f32);
            for l in 0..fs.len() {
                let mut o = FaceFit::default();
                store_fit(&mut o, l, &k, ok);
                fits_l.push(o);
            }
        }
        scalar::curvature_fits(p, f, &n, &mut fits_s);
        let base = scalar::Sums {
            positions: p,
            faces: f,
            normals: &n,
            corner_areas: &ca,
            point_areas: &pa,
            topo: &topo,
            fits: &[],
        };
        let (cs, cs_pdir2) = scalar::accumulate_curvature(&scalar::Sums {
            fits: &fits_s,
            ..base
        });
        // The lanes' fits hold trimesh2's coefficients where its fits do.
        assert_eq!(fits_l.len(), fits_s.len());
        for (l, s) in fits_l.iter().zip(&fits_s) {
            let k = s.get().map(|(_, _, k)| k.map(f32::to_bits));
            assert_eq!(l.get().map(|k| k.map(f32::to_bits)), k);
        }
        let fb = |c: &[f32]| c.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(fb(&cl.curv1), fb(&cs.curv1));
        assert_eq!(fb(&cl.curv2), fb(&cs.curv2));
        assert_eq!(bits(&cl.pdir1), bits(&cs.pdir1));
        // pdir2 is normal × pdir1 bit for bit: the passes keep pdir1 only and compute pdir2
        // so ([`Curvature::pdir2`]); trimesh2 stores the one its diagonalisation made.
        let pdir2: Vec<Vec3> = (0..p.len()).map(|v| cl.pdir2(v, n[v])).collect();
        assert_eq!(bits(&pdir2), bits(&cs_pdir2));
        let dl = dcurv(p, f, &n, &cl, &w, &topo, &mut fits_l);
        scalar::dcurv_fits(p, f, &cs, &cs_pdir2, &mut fits_s);
        let ds = scalar::accumulate_dcurv(
            &scalar::Sums {
                fits: &fits_s,
                ..base
            },
            &cs,
            &cs_pdir2,
        );
        let db = |d: &[[f32; 4]]| d.iter().map(|x| x.map(f32::to_bits)).collect::<Vec<_>>();
        assert_eq!(db(&dl), db(&ds));
        // In parts (as a large mesh is done), the same bits.
        for parts in [2, 3, 7] {
            let dp = dcurv_in_parts(p, f, &n, &cl, &w, &topo, &mut fits_l, parts);
            assert_eq!(db(&dp), db(&ds), "{parts} parts");
        }
        // Fresh scratch (no curvature fits to reuse) gives the same derivatives too.
        assert_eq!(
            db(&dcurv(p, f, &n, &cl, &w, &topo, &mut Vec::new())),
            db(&ds)
        );
    }

    /// The "no fit" marker is not a value a solved fit can hold: NaN or infinite
    /// coefficients (from NaN or huge positions) stay a fit that contributes them, as in
    /// trimesh2, and only the unsolved lanes read as none.
    #[test]
    fn a_solved_fit_never_reads_as_none() {
        let none = FaceFit::default();
        assert!(!none.ok() && none.get().is_none());
        let mut ok = [true; LANES];
        ok[1] = false;
        for x in [
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::from_bits(0x7ff0_0000_0000_0001),
        ] {
            let k = [D::splat(x), D::splat(1.0), D::splat(2.0), D::splat(3.0)].map(D::to_f32);
            let (mut a, mut b) = (FaceFit::default(), FaceFit::default());
            store_fit(&mut a, 0, &k, M(ok));
            store_fit(&mut b, 1, &k, M(ok));
            assert!(a.ok(), "{x}");
            assert_eq!(a.get().map(|k| k[1..].to_vec()), Some(vec![1.0, 2.0, 3.0]));
            assert!(!b.ok());
        }
    }

    #[test]
    fn lane_passes_equal_the_scalar_passes_bit_for_bit() {
        use crate::mesh::shapes;
        lanes_match_scalar(&shapes::builtin_blob());
        lanes_match_scalar(&shapes::builtin_swirl());
        lanes_match_scalar(&shapes::torus(1.0, 0.3, 37, 11));
        // Degenerate faces (repeated vertex, zero area), a flat patch (zero curvature, so
        // kuv = 0 and no Jacobi rotation), a vertex used by no face, and face and vertex
        // counts that are not multiples of the lane count or the block size.
        let mut m = shapes::icosphere(1.0, 3);
        let nv = m.positions.len() as u32;
        m.positions.push(m.positions[0]);
        m.positions.push(glam::Vec3::new(5.0, 5.0, 5.0));
        m.positions.extend([
            glam::Vec3::new(3.0, 0.0, 0.0),
            glam::Vec3::new(4.0, 0.0, 0.0),
            glam::Vec3::new(3.0, 1.0, 0.0),
            glam::Vec3::new(4.0, 1.0, 0.0),
        ]);
        m.faces.push([0, 1, 1]);
        m.faces.push([0, nv, 2]);
        m.faces.push([nv + 2, nv + 3, nv + 4]);
        m.faces.push([nv + 3, nv + 5, nv + 4]);
        assert_ne!(m.faces.len() % LANES, 0);
        lanes_match_scalar(&m);
    }

    #[test]
    fn lane_passes_equal_the_scalar_passes_on_a_scanned_model() {
        let Some(path) = linedraw_models::model_path("stanford-bunny.ply") else {
            return;
        };
        lanes_match_scalar(&crate::io::load(&path).unwrap());
    }

    #[test]
    fn rotating_a_frame_onto_a_tilted_normal_keeps_it_orthonormal() {
        let (u, v) = (Vec3::X, Vec3::Y);
        let n = Vec3::new(0.3, -0.2, 1.0).normalize();
        let (ru, rv) = rot_coord_sys(u, v, n);
        assert!(ru.dot(n).abs() < 1e-6 && rv.dot(n).abs() < 1e-6);
        assert!((ru.length() - 1.0).abs() < 1e-6 && ru.dot(rv).abs() < 1e-6);
        assert!((ru.cross(rv) - n).length() < 1e-6);
    }

    #[test]
    fn projecting_a_tensor_to_a_rotated_frame_preserves_invariants() {
        let (u, v) = (Vec3::X, Vec3::Y);
        let a = 0.7f32;
        let (nu, nv) = (
            Vec3::new(a.cos(), a.sin(), 0.0),
            Vec3::new(-a.sin(), a.cos(), 0.0),
        );
        let k = [2.0, 0.5, -1.0];
        let p = proj_curv(u, v, k, nu, nv);
        // Trace and determinant are invariant under rotation.
        assert!((p[0] + p[2] - (k[0] + k[2])).abs() < 1e-5);
        assert!((p[0] * p[2] - p[1] * p[1] - (k[0] * k[2] - k[1] * k[1])).abs() < 1e-5);
        let (d1, d2, k1, k2) = diagonalize_curv(nu, nv, p, Vec3::Z);
        let disc = ((k[0] - k[2]) * (k[0] - k[2]) / 4.0 + k[1] * k[1]).sqrt();
        let mid = (k[0] + k[2]) / 2.0;
        assert!(
            (k1 - (mid + disc)).abs() < 1e-5 && (k2 - (mid - disc)).abs() < 1e-5,
            "{k1} {k2}"
        );
        assert!(d1.dot(d2).abs() < 1e-6 && (d2 - Vec3::Z.cross(d1)).length() < 1e-6);
        // d1 is an eigenvector of the original tensor with eigenvalue k1.
        let (x, y) = (d1.x, d1.y);
        assert!(
            (k[0] * x + k[1] * y - k1 * x).abs() < 1e-4
                && (k[1] * x + k[2] * y - k1 * y).abs() < 1e-4
        );
        // A cubic form evaluated along a direction is invariant under the change of frame.
        let d = [1.0, -0.5, 0.25, 2.0];
        let pd = proj_dcurv(u, v, d, nu, nv);
        let eval = |d: [f32; 4], x: f32, y: f32| {
            d[0] * x * x * x + 3.0 * d[1] * x * x * y + 3.0 * d[2] * x * y * y + d[3] * y * y * y
        };
        let dir = Vec3::new(0.6, 0.8, 0.0);
        assert!((eval(d, dir.x, dir.y) - eval(pd, dir.dot(nu), dir.dot(nv))).abs() < 1e-5);
    }
}
