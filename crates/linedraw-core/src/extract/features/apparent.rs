//! Apparent ridges (Judd, Durand and Adelson, "Apparent ridges for line drawing", SIGGRAPH
//! 2007), as rtsc computes them: per vertex the view-dependent curvature operator Q = S P⁻¹
//! (S the shape operator, P the projection onto the image plane), q1 the largest eigenvalue of
//! QᵀQ (rtsc's name: the squared largest view-dependent curvature) and t1 its direction;
//! D_t1 q1 estimated from the faces around the vertex; per face the line where t1 oriented by
//! D_t1 q1 flips, kept where q1 > ar_thresh / fs² and where the oriented directions point
//! towards the segment. No back-face culling (rtsc draws apparent ridges on faces just past
//! the contour too).

use super::{CHUNK, FeatureContext, FeatureFields, RidgeSegments, count, view_vector};
use crate::lines::{LineType, Segment};
use crate::mesh::topology::CornerLists;
use crate::prepare::Surface;
use crate::view::ViewFields;
use crate::view::camera::Viewpoint;
use glam::{Vec2, Vec3};
use rayon::prelude::*;

/// The largest-magnitude eigenvalue and its unit eigenvector of the symmetric 2x2 matrix
/// [[m1, m12], [m12, m2]] (rtsc's `largest_eig_2x2`, from the characteristic equation).
#[inline(always)]
pub fn largest_eig_2x2(m1: f32, m12: f32, m2: f32) -> (f32, Vec2) {
    let mut l1 = 0.5 * (m1 + m2);
    let r = (m12 * m12 + 0.25 * ((m2 - m1) * (m2 - m1))).sqrt();
    if l1 > 0.0 {
        l1 += r;
    } else {
        l1 -= r;
    }
    (l1, normalize2(Vec2::new(m2 - l1, -m12)))
}

/// trimesh2's `normalize`: scale by 1 / length, or (1, 0) for a zero vector.
#[inline(always)]
fn normalize2(v: Vec2) -> Vec2 {
    let l = v.length();
    if l <= 0.0 { Vec2::X } else { v * (1.0 / l) }
}

/// The view-dependent curvature at a vertex with principal curvatures `curv1`, `curv2`:
/// `ndotv` = cos θ and (u², uv, v²) the squared coordinates of the projected view direction
/// w in the (pdir1, pdir2) frame, normalised (u² + v² = 1). Returns q1 and t1 in the
/// (pdir1, pdir2) frame (rtsc's `compute_viewdep_curv`).
#[inline(always)]
pub fn viewdep_curv(curv1: f32, curv2: f32, ndotv: f32, u2: f32, uv: f32, v2: f32) -> (f32, Vec2) {
    // Q = S P⁻¹ = S + (sec θ - 1) S w wᵀ.
    let sec_minus1 = 1.0 / ndotv.abs() - 1.0;
    let q11 = curv1 * (1.0 + sec_minus1 * u2);
    let q12 = curv1 * (sec_minus1 * uv);
    let q21 = curv2 * (sec_minus1 * uv);
    let q22 = curv2 * (1.0 + sec_minus1 * v2);
    // QᵀQ, symmetric.
    let a = q11 * q11 + q21 * q21;
    let b = q11 * q12 + q21 * q22;
    let c = q12 * q12 + q22 * q22;
    largest_eig_2x2(a, b, c)
}

/// q1, t1 (object space) and then D_t1 q1 at every vertex, for the view `fields` hold.
pub(crate) fn compute(ff: &mut FeatureFields, surf: &Surface, fields: &ViewFields, vp: Viewpoint) {
    let nv = surf.vertex_count();
    ff.q1.resize(nv, 0.0);
    ff.t1.resize(nv, Vec3::ZERO);
    ff.dt1q1.resize(nv, 0.0);
    let curv = surf.view_inputs();
    let vals = &fields.values;
    ff.q1
        .par_chunks_mut(CHUNK)
        .zip(ff.t1.par_chunks_mut(CHUNK))
        .enumerate()
        .for_each(|(k, (q1, t1))| {
            for j in 0..q1.len() {
                let i = k * CHUNK + j;
                let v = view_vector(vp, surf.positions()[i]);
                let (d1, d2) = (curv.pdir1(i), curv.pdir2(i));
                let (u, w) = (v.dot(d1), v.dot(d2));
                let (u2, w2) = (u * u, w * w);
                let csc2 = 1.0 / (u2 + w2);
                let (q, t) = viewdep_curv(
                    curv.curv1()[i],
                    curv.curv2()[i],
                    vals[i][0],
                    u2 * csc2,
                    u * w * csc2,
                    w2 * csc2,
                );
                q1[j] = q;
                t1[j] = t.x * d1 + t.y * d2;
            }
        });
    let (q1, t1) = (&ff.q1, &ff.t1);
    // Made (on the first call) before the parallel pass, not inside it.
    let lists = surf.corner_lists();
    ff.dt1q1
        .par_chunks_mut(CHUNK)
        .enumerate()
        .for_each(|(k, out)| {
            for (j, o) in out.iter_mut().enumerate() {
                let i = k * CHUNK + j;
                *o = dt1q1(surf, lists, i, vals[i][0], q1, t1);
            }
        });
}

/// D_t1 q1 at vertex `i` (rtsc's `compute_Dt1q1`): in each face around the vertex (in face
/// order), the point of the opposite side that lies along t1 from the vertex gives a finite
/// difference of q1 over the projected distance |(p - v)·t1| cos θ; the first two such
/// estimates are averaged (one is used as it is, none gives 0).
fn dt1q1(
    surf: &Surface,
    lists: &CornerLists,
    i: usize,
    ndotv: f32,
    q1: &[f32],
    t1: &[Vec3],
) -> f32 {
    let p0 = surf.positions()[i];
    let here = q1[i];
    let t1w = t1[i];
    let t2w = surf.view_inputs().normal(i).cross(t1w);
    let p0_t2 = p0.dot(t2w);
    let mut sum = 0.0f32;
    let mut n = 0;
    for &corner in lists.corners(i) {
        let f = corner as usize / 3;
        let face = surf.faces()[f];
        // The vertex's first slot in the face, as trimesh2's `indexof`.
        let slot = face.iter().position(|&x| x as usize == i).unwrap_or(0);
        let (i1, i2) = (face[(slot + 1) % 3] as usize, face[(slot + 2) % 3] as usize);
        let (p1, p2) = (surf.positions()[i1], surf.positions()[i2]);
        let (p1_t2, p2_t2) = (p1.dot(t2w), p2.dot(t2w));
        let w1 = (p2_t2 - p0_t2) / (p2_t2 - p1_t2);
        // Outside [0, 1): not this face. A NaN goes on, as in rtsc, which a range test would
        // not let through.
        #[allow(clippy::manual_range_contains)]
        if w1 < 0.0 || w1 >= 1.0 {
            continue;
        }
        let w2 = 1.0 - w1;
        let p = w1 * p1 + w2 * p2;
        let q = w1 * q1[i1] + w2 * q1[i2];
        let mut dist = (p - p0).dot(t1w);
        dist *= ndotv.abs();
        sum += (q - here) / dist;
        n += 1;
        if n == 2 {
            return sum * 0.5;
        }
    }
    sum
}

/// The apparent-ridge segments of face `f`.
#[inline]
pub(crate) fn face(cx: &FeatureContext, f: usize, out: &mut Vec<Segment>) {
    let v = cx.corners(f);
    let ff = cx.ff;
    let k = v.map(|i| ff.q1[i]);
    if k.iter().all(|&q| q <= cx.ar) {
        return;
    }
    let e = v.map(|i| ff.dt1q1[i]);
    // t1 turned towards increasing q1.
    let tmax = [0, 1, 2].map(|j| e[j] * ff.t1[v[j]]);
    let z = [
        tmax[0].dot(tmax[1]) <= 0.0,
        tmax[1].dot(tmax[2]) <= 0.0,
        tmax[2].dot(tmax[0]) <= 0.0,
    ];
    if count(z) < 2 {
        return;
    }
    RidgeSegments {
        surf: cx.surf,
        f,
        kind: LineType::ApparentRidge,
        e,
        k,
        thresh: cx.ar,
        faded: cx.faded,
        // rtsc's `test_ar`, on by default.
        tmax: Some(tmax),
    }
    .emit(z, true, out);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn largest_eigenpair_of_symmetric_2x2() {
        for (m1, m12, m2) in [(3.0f32, 1.0, 2.0), (-4.0, 0.5, 1.0), (1.0, 0.0, 1.0)] {
            let (l, e) = largest_eig_2x2(m1, m12, m2);
            // M e = l e, and l is the eigenvalue of larger magnitude.
            let me = Vec2::new(m1 * e.x + m12 * e.y, m12 * e.x + m2 * e.y);
            assert!((me - l * e).length() < 1e-5, "{m1} {m12} {m2}: {l} {e}");
            let tr = m1 + m2;
            let other = tr - l;
            assert!(l.abs() >= other.abs() - 1e-6);
        }
    }

    #[test]
    fn view_dependent_curvature_of_a_frontal_view_is_the_larger_principal_one() {
        // Looking along the normal (θ = 0), Q = S: q1 = max |k|², as QᵀQ = S².
        let (q, t) = viewdep_curv(2.0, -1.0, 1.0, 1.0, 0.0, 0.0);
        assert!((q - 4.0).abs() < 1e-6);
        assert!(t.x.abs() > 0.999);
        // At θ = 60° looking along pdir1, the curvature along w grows by sec θ = 2.
        let (q, t) = viewdep_curv(1.0, 0.1, 0.5, 1.0, 0.0, 0.0);
        assert!((q - 4.0).abs() < 1e-5, "{q}");
        assert!(t.x.abs() > 0.999);
    }
}
