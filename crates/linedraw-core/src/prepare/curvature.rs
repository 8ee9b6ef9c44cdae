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
//! same order. Both passes then add each face's terms to its corners' vertices as they go,
//! face by face as trimesh2's serial loop does, in parallel parts of the faces whose border
//! vertices' terms are kept and added after, in order ([`curvatures`], [`dcurv`]): each sum
//! runs over its vertex's corners in corner order, as trimesh2's loop over faces adds them,
//! and no fit is stored. Where a lane pass rotates a tensor, it loops over the lanes of the
//! scalar formula itself (which the compiler vectorises better than the same operations
//! written lane-wise). Every fit and sum is bit for bit what the one-face or one-vertex loops
//! of the module `scalar` (kept for the tests) give.

use crate::mesh::topology::CornerLists;
use crate::prefetch;
use crate::prepare::face_order::{
    FaceParts, Later, add_later, add_or_keep, as_atomic_f32, in_parts,
};
use crate::prepare::lanes::{self, D, F, LANES, M, V3, avx2_twin, gather, lane_items};
use crate::prepare::normals::normalize_or_x;
use glam::Vec3;
use rayon::prelude::*;
use std::sync::atomic::AtomicU32;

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
    // trimesh2 rotates only where kuv != 0 (c = 1, s = 0, tt = 0 otherwise). Written without
    // branches, each value computed and then chosen, so that eight vertices run in vector
    // lanes ([`diagonalize_part`]); the same bits: with tt = 0, c = 1 / sqrt(1) = 1 and
    // s = 0 · 1 = 0 exactly.
    let h = 0.5 * (kv - ku) / kuv;
    let root = (1.0 + h * h).sqrt();
    let rotated = 1.0 / if h < 0.0 { h - root } else { h + root };
    let tt = if kuv != 0.0 { rotated } else { 0.0 };
    let c = 1.0 / (1.0 + tt * tt).sqrt();
    let s = tt * c;
    let (k1, k2) = (ku - tt * kuv, kv + tt * kuv);
    let first = k1.abs() >= k2.abs();
    let pdir1 = if first {
        c * ru - s * rv
    } else {
        s * ru + c * rv
    };
    let (k1, k2) = if first { (k1, k2) } else { (k2, k1) };
    (pdir1, new_norm.cross(pdir1), k1, k2)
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

/// Computes curvatures from positions, unit normals and corner weights (each corner's area
/// over its vertex's point area, [`corner_weights`](crate::prepare::pointareas::corner_weights)).
///
/// Face by face, as trimesh2's loop goes: each face's fit (eight faces at a time), rotated
/// into the frame of each corner's vertex and added, weighted, to that vertex's sum, so that
/// each sum runs over its vertex's corners in corner order. In parallel over parts of the
/// faces (four a thread, of at least 4,096 faces): a part adds straight to the sums of the
/// vertices whose first corner is in it, and keeps, in order, the terms it has for the others
/// (whose sums an earlier part has begun); those are added after, part by part. Neither the
/// parts nor the thread count change a bit of the result.
pub fn curvatures(
    positions: &[Vec3],
    faces: &[[u32; 3]],
    normals: &[Vec3],
    corner_weights: &[[f32; 3]],
    topo: &CornerLists,
) -> Curvature {
    let parts = FaceParts::new(faces.len(), topo);
    curvatures_with(positions, faces, normals, corner_weights, topo, &parts)
}

/// [`curvatures`] in the faces' `parts`, worked out already.
pub(crate) fn curvatures_with(
    positions: &[Vec3],
    faces: &[[u32; 3]],
    normals: &[Vec3],
    corner_weights: &[[f32; 3]],
    topo: &CornerLists,
    parts: &FaceParts,
) -> Curvature {
    let part = parts.part_len(std::mem::size_of::<Later<3>>());
    let first = parts.first_corners();
    let nv = positions.len();
    let mut out = Curvature::zeros(nv);
    // Each vertex's initial frame (u0, w0 = n × u0), u0 held where pdir1 goes.
    out.pdir1
        .par_iter_mut()
        .enumerate()
        .with_min_len(4096)
        .for_each(|(v, d)| *d = initial_frame(v, positions, faces, normals[v], topo).0);
    // The sums (ku, kuv, kv), each added to by one part at a time, through an atomic view.
    let mut acc = vec![[0.0f32; 3]; nv];
    let inputs = CurvatureInputs {
        positions,
        normals,
        corner_weights,
        u0: &out.pdir1,
        first,
        acc: as_atomic_f32(acc.as_flattened_mut()),
    };
    let later = in_parts(
        faces,
        part,
        |first, fs, later| curvature_part(&inputs, first, fs, later),
        // SAFETY: `in_parts` calls this only where `has_avx2` saw the CPU run AVX2.
        |first, fs, later| unsafe { curvature_part_avx2(&inputs, first, fs, later) },
    );
    add_later(&mut acc, &later);
    drop(later);
    // Each vertex's sum diagonalised in its frame, eight vertices at a time.
    let avx2 = lanes::has_avx2();
    (
        out.curv1.par_chunks_mut(DIAG_PART),
        out.curv2.par_chunks_mut(DIAG_PART),
        out.pdir1.par_chunks_mut(DIAG_PART),
    )
        .into_par_iter()
        .enumerate()
        .for_each(|(c, (k1, k2, d))| {
            let v0 = c * DIAG_PART;
            let (n, acc) = (&normals[v0..v0 + d.len()], &acc[v0..v0 + d.len()]);
            if avx2 {
                // SAFETY: `has_avx2` saw the CPU run AVX2.
                unsafe { diagonalize_part_avx2(n, acc, k1, k2, d) }
            } else {
                diagonalize_part(n, acc, k1, k2, d)
            }
        });
    out
}

/// Vertices a task of the curvature pass's diagonalisation takes.
const DIAG_PART: usize = 4096;

/// [`diagonalize_curv`] of each vertex of a part: its normal `n`, its sum `acc`, its initial
/// frame's u0 in `d` (w0 = n × u0), which pdir1 replaces, and its principal curvatures into
/// `k1`, `k2`; eight vertices at a time in vector lanes (the scalar formula, without branches,
/// in a loop over the lanes).
#[inline(always)]
fn diagonalize_part(n: &[Vec3], acc: &[[f32; 3]], k1: &mut [f32], k2: &mut [f32], d: &mut [Vec3]) {
    let lanes = (n.chunks(LANES).zip(acc.chunks(LANES)))
        .zip(k1.chunks_mut(LANES).zip(k2.chunks_mut(LANES)))
        .zip(d.chunks_mut(LANES));
    for (((n, acc), (k1, k2)), d) in lanes {
        // A last, short chunk vertex by vertex (padding it as the face passes do,
        // `lane_items`, costs every full chunk its indirect reads: 11.6 → 21 M instructions).
        if d.len() < LANES {
            for l in 0..d.len() {
                let u = d[l];
                (d[l], _, k1[l], k2[l]) = diagonalize_curv(u, n[l].cross(u), acc[l], n[l]);
            }
            continue;
        }
        // In structure-of-arrays lanes, so that the loop over them vectorises.
        let (nl, u) = (V3::from_fn(|l| n[l]), V3::from_fn(|l| d[l]));
        let k = [0, 1, 2].map(|q| F::from_fn(|l| acc[l][q]));
        let (mut p1, mut c1, mut c2) = (u, F::splat(0.0), F::splat(0.0));
        for l in 0..LANES {
            let (n, u) = (nl.lane(l), u.lane(l));
            let kl = [k[0].0[l], k[1].0[l], k[2].0[l]];
            let (p, _, a, b) = diagonalize_curv(u, n.cross(u), kl, n);
            (p1.x.0[l], p1.y.0[l], p1.z.0[l]) = (p.x, p.y, p.z);
            (c1.0[l], c2.0[l]) = (a, b);
        }
        for l in 0..LANES {
            (d[l], k1[l], k2[l]) = (p1.lane(l), c1.0[l], c2.0[l]);
        }
    }
}

avx2_twin!(diagonalize_part_avx2 = diagonalize_part(
    n: &[Vec3],
    acc: &[[f32; 3]],
    k1: &mut [f32],
    k2: &mut [f32],
    d: &mut [Vec3]
));

/// What the curvature pass reads, and the sums it adds to.
struct CurvatureInputs<'a> {
    positions: &'a [Vec3],
    normals: &'a [Vec3],
    corner_weights: &'a [[f32; 3]],
    /// Each vertex's initial frame's u0 (w0 = normal × u0).
    u0: &'a [Vec3],
    /// Each vertex's first corner ([`FaceParts::first_corners`]).
    first: &'a [u32],
    /// Each vertex's three sums, f32 bits.
    acc: &'a [AtomicU32],
}

/// The faces `fs`, numbered from `first`: their fits, eight at a time, each rotated into the
/// frame of each corner's vertex, weighted, and added to the vertex's sum where this part
/// holds the vertex's first corner, else kept in `later`, face by face and corner by corner
/// (`sum += weight * term`, as trimesh2 adds them).
#[inline(always)]
#[allow(clippy::needless_range_loop)] // index loops over the lanes, the form that vectorises
fn curvature_part(a: &CurvatureInputs, first: usize, fs: &[[u32; 3]], later: &mut Vec<Later<3>>) {
    let own_from = (3 * first) as u32;
    for (c, chunk) in fs.chunks(LANES).enumerate() {
        for t in prefetch::ahead(fs, (c + prefetch::CHUNKS_AHEAD) * LANES, LANES) {
            for &v in t {
                let v = v as usize;
                prefetch::hint(a.positions.get(v));
                prefetch::hint(a.normals.get(v));
                prefetch::hint(a.u0.get(v));
                prefetch::hint(a.acc.get(3 * v));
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
        let face0 = first + c * LANES;
        let weights = &a.corner_weights[face0..face0 + chunk.len()];
        add_terms(a.acc, a.first, own_from, &f, ok, weights, &terms, later);
    }
}

/// Adds the terms of the faces `f` (`terms[j]` those of corner j, in lanes; only the first
/// `weights.len()` faces, and those whose fit was solved, `ok`), each times its corner's
/// weight, face by face and corner by corner: to the sum of its vertex (`N` in `acc`, an
/// [`as_atomic_f32`] view) where the vertex's first corner is at `own_from` or later (this
/// part's), else kept in `later`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
#[allow(clippy::needless_range_loop)] // index loops over the lanes, the form that vectorises
fn add_terms<const N: usize>(
    acc: &[AtomicU32],
    first: &[u32],
    own_from: u32,
    f: &[[u32; 3]; LANES],
    ok: M,
    weights: &[[f32; 3]],
    terms: &[[F; N]; 3],
    later: &mut Vec<Later<N>>,
) {
    // Kept whole (`black_box`, a codegen hint only), so that they are made in vector
    // registers before the per-lane adds read them.
    let terms = std::hint::black_box(terms);
    for (l, wt) in weights.iter().enumerate() {
        if !ok.0[l] {
            continue;
        }
        for j in 0..3 {
            let mut term = [0.0f32; N];
            for q in 0..N {
                term[q] = wt[j] * terms[j][q].0[l];
            }
            add_or_keep(acc, first, own_from, f[l][j], term, later);
        }
    }
}

avx2_twin!(curvature_part_avx2 = curvature_part(
    a: &CurvatureInputs,
    first: usize,
    fs: &[[u32; 3]],
    later: &mut Vec<Later<3>>
));

/// Derivative of curvature per vertex, (C111, C112, C122, C222) in the (pdir1, pdir2) frame
/// (1 / object units squared).
///
/// Face by face, as the curvature pass goes ([`curvatures`]): each face's fit of the change of
/// its corners' curvature tensors (eight faces at a time), rotated into the (pdir1, pdir2)
/// frame of each corner's vertex and added, weighted, to its sum, in parallel parts of the
/// faces whose border vertices' terms are kept and added after, in order. Each sum runs over
/// its vertex's corners in corner order, as trimesh2's loop adds them; the parts change no
/// bit.
pub fn dcurv(
    positions: &[Vec3],
    faces: &[[u32; 3]],
    normals: &[Vec3],
    curv: &Curvature,
    corner_weights: &[[f32; 3]],
    topo: &CornerLists,
) -> Vec<[f32; 4]> {
    let parts = FaceParts::new(faces.len(), topo);
    dcurv_with(positions, faces, normals, curv, corner_weights, &parts)
}

/// [`dcurv`] in the faces' `parts`, worked out already.
pub(crate) fn dcurv_with(
    positions: &[Vec3],
    faces: &[[u32; 3]],
    normals: &[Vec3],
    curv: &Curvature,
    corner_weights: &[[f32; 3]],
    parts: &FaceParts,
) -> Vec<[f32; 4]> {
    let part = parts.part_len(std::mem::size_of::<Later<4>>());
    let first = parts.first_corners();
    let nv = positions.len();
    // The sums are the result: each added to by one part at a time, through an atomic view.
    let mut out = vec![[0.0f32; 4]; nv];
    let inputs = DcurvInputs {
        positions,
        normals,
        curv,
        corner_weights,
        first,
        acc: as_atomic_f32(out.as_flattened_mut()),
    };
    let later = in_parts(
        faces,
        part,
        |first, fs, later| dcurv_part(&inputs, first, fs, later),
        // SAFETY: `in_parts` calls this only where `has_avx2` saw the CPU run AVX2.
        |first, fs, later| unsafe { dcurv_part_avx2(&inputs, first, fs, later) },
    );
    add_later(&mut out, &later);
    out
}

/// What the derivative pass reads, and the sums it adds to.
struct DcurvInputs<'a> {
    positions: &'a [Vec3],
    normals: &'a [Vec3],
    curv: &'a Curvature,
    corner_weights: &'a [[f32; 3]],
    /// Each vertex's first corner ([`FaceParts::first_corners`]).
    first: &'a [u32],
    /// Each vertex's four sums, f32 bits.
    acc: &'a [AtomicU32],
}

/// The derivative fits of eight faces (see [`dcurv`]), rounded to f32, whether each was
/// solved, the face frames (t, b) they are given in, and each corner's vertex frame
/// (pdir1, pdir2).
#[inline(always)]
fn dcurv_fit_l(
    positions: &[Vec3],
    normals: &[Vec3],
    curv: &Curvature,
    f: &[[u32; 3]; LANES],
) -> ([F; 4], M, V3, V3, [(V3, V3); 3]) {
    let (e, t, b) = face_frame_l(positions, f);
    // Loops, not closures: a closure is compiled apart, without AVX2, and not always inlined.
    let mut fcurv = [[F::splat(0.0); 3]; 3];
    let mut frames = [(V3::splat(Vec3::ZERO), V3::splat(Vec3::ZERO)); 3];
    for j in 0..3 {
        let (mut k1, mut k2) = ([0.0f32; LANES], [0.0f32; LANES]);
        for l in 0..LANES {
            let v = f[l][j] as usize;
            (k1[l], k2[l]) = (curv.curv1[v], curv.curv2[v]);
        }
        // pdir2 = normal × pdir1 ([`Curvature::pdir2`]; the lanes' cross product is glam's,
        // bit for bit).
        let p1 = gather(&curv.pdir1, f, j);
        // The normals gathered whole first (`black_box`, a codegen hint only): else the
        // compiler folds the cross product into the gather, lane by lane in scalar registers.
        let p2 = std::hint::black_box(gather(normals, f, j)).cross(p1);
        fcurv[j] = proj_curv_lanes(p1, p2, [F(k1), F::splat(0.0), F(k2)], t, b);
        frames[j] = (p1, p2);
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
    // Rounded in vector registers and kept whole, as in [`curvature_part`].
    (std::hint::black_box(c.map(D::to_f32)), ok, t, b, frames)
}

/// The faces `fs`, numbered from `first`: their derivative fits, eight at a time, each rotated
/// into the (pdir1, pdir2) frame of each corner's vertex, weighted, and added to the vertex's
/// sum where this part holds the vertex's first corner, else kept in `later`, face by face
/// and corner by corner.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // index loops over the lanes, the form that vectorises
fn dcurv_part(a: &DcurvInputs, first: usize, fs: &[[u32; 3]], later: &mut Vec<Later<4>>) {
    let own_from = (3 * first) as u32;
    for (c, chunk) in fs.chunks(LANES).enumerate() {
        for t in prefetch::ahead(fs, (c + prefetch::CHUNKS_AHEAD) * LANES, LANES) {
            for &v in t {
                let v = v as usize;
                prefetch::hint(a.positions.get(v));
                prefetch::hint(a.curv.pdir1.get(v));
                prefetch::hint(a.normals.get(v));
                prefetch::hint(a.curv.curv1.get(v));
                prefetch::hint(a.curv.curv2.get(v));
                prefetch::hint(a.acc.get(4 * v));
            }
        }
        let f = lane_items(chunk.len()).map(|l| chunk[l]);
        let (k, ok, t, b, frames) = dcurv_fit_l(a.positions, a.normals, a.curv, &f);
        let mut terms = [[F::splat(0.0); 4]; 3];
        for j in 0..3 {
            let (p1, p2) = frames[j];
            terms[j] = proj_dcurv_lanes(t, b, k, p1, p2);
        }
        let face0 = first + c * LANES;
        let weights = &a.corner_weights[face0..face0 + chunk.len()];
        add_terms(a.acc, a.first, own_from, &f, ok, weights, &terms, later);
    }
}

avx2_twin!(dcurv_part_avx2 = dcurv_part(
    a: &DcurvInputs,
    first: usize,
    fs: &[[u32; 3]],
    later: &mut Vec<Later<4>>
));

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
        let mut fits_s = Vec::new();
        let w = corner_weights(ca.clone(), &pa, f);
        let cl = curvatures(p, f, &n, &w, &topo);
        // Any parts of the faces, the same sums.
        for part in [1, 7, 100, f.len() / 2 + 1, f.len()] {
            let parts = FaceParts::fixed(f.len(), part, &topo);
            let c = curvatures_with(p, f, &n, &w, &topo, &parts);
            let fb = |c: &[f32]| c.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(fb(&c.curv1), fb(&cl.curv1), "parts of {part}");
            assert_eq!(fb(&c.curv2), fb(&cl.curv2), "parts of {part}");
            assert_eq!(bits(&c.pdir1), bits(&cl.pdir1), "parts of {part}");
        }
        // The lanes' curvature fits, eight faces at a time, as the pass makes them (None where
        // unsolved).
        let mut fits_l: Vec<Option<[u32; 4]>> = Vec::new();
        for fs in f.chunks(LANES) {
            let fl = lane_items(fs.len()).map(|l| fs[l]);
            let (k, ok, _, _) = curvature_fit_l(p, &n, &fl);
            let k = k.map(D::to_f32);
            for l in 0..fs.len() {
                fits_l.push(
                    ok.0[l].then(|| [k[0].0[l], k[1].0[l], k[2].0[l], 0.0].map(f32::to_bits)),
                );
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
            assert_eq!(*l, k);
        }
        let fb = |c: &[f32]| c.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(fb(&cl.curv1), fb(&cs.curv1));
        assert_eq!(fb(&cl.curv2), fb(&cs.curv2));
        assert_eq!(bits(&cl.pdir1), bits(&cs.pdir1));
        // pdir2 is normal × pdir1 bit for bit: the passes keep pdir1 only and compute pdir2
        // so ([`Curvature::pdir2`]); trimesh2 stores the one its diagonalisation made.
        let pdir2: Vec<Vec3> = (0..p.len()).map(|v| cl.pdir2(v, n[v])).collect();
        assert_eq!(bits(&pdir2), bits(&cs_pdir2));
        let dl = dcurv(p, f, &n, &cl, &w, &topo);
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
        // Any parts of the faces, the same bits.
        for part in [1, 7, 100, f.len() / 2 + 1, f.len()] {
            let dp = dcurv_with(p, f, &n, &cl, &w, &FaceParts::fixed(f.len(), part, &topo));
            assert_eq!(db(&dp), db(&ds), "parts of {part}");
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

    /// trimesh2's `diagonalize_curv` as it is written, with its branches.
    fn diagonalize_curv_branching(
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

    #[test]
    fn diagonalize_without_branches_gives_trimesh2s_bits() {
        let bits = |r: (Vec3, Vec3, f32, f32)| {
            let (a, b, k1, k2) = r;
            [a.x, a.y, a.z, b.x, b.y, b.z, k1, k2].map(f32::to_bits)
        };
        let mut q: u64 = 77;
        let mut rnd = || {
            q ^= q << 13;
            q ^= q >> 7;
            q ^= q << 17;
            (q >> 40) as f32 / (1u64 << 23) as f32 - 1.0
        };
        let mut cases = Vec::new();
        // Special tensors: kuv = 0 (no rotation, both orders of |ku|, |kv|), h < 0 and h >= 0,
        // ties, zeros; and frames whose normal is flipped (rot_coord_sys' ndot = -1 case).
        for k in [
            [1.0, 0.0, 2.0],
            [2.0, 0.0, 1.0],
            [-3.0, 0.0, 3.0],
            [0.0, 0.0, 0.0],
            [1.0, 0.5, 4.0],
            [4.0, 0.5, 1.0],
            [1.0, -0.5, 1.0],
            [-0.0, 1e-30, 0.0],
            [1e30, 1.0, -1e30],
        ] {
            cases.push((Vec3::X, Vec3::Y, k, Vec3::Z));
            cases.push((Vec3::X, Vec3::Y, k, -Vec3::Z));
        }
        for _ in 0..20_000 {
            let n = Vec3::new(rnd(), rnd(), rnd()).normalize_or(Vec3::Z);
            let u = n.any_orthonormal_vector();
            let tilt = Vec3::new(rnd(), rnd(), rnd()) * 0.3;
            let m = (n + tilt).normalize_or(n);
            cases.push((u, n.cross(u), [rnd(), rnd() * 0.5, rnd()], m));
        }
        for (u, v, k, n) in cases {
            assert_eq!(
                bits(diagonalize_curv(u, v, k, n)),
                bits(diagonalize_curv_branching(u, v, k, n)),
                "{u} {v} {k:?} {n}"
            );
        }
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
