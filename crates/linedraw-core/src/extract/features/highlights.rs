//! Highlight lines (DeCarlo and Rusinkiewicz, "Highlight lines for conveying shape", NPAR
//! 2007), as rtsc draws them.
//!
//! * Principal highlights: where the view vector is perpendicular to pdir1 (v·pdir1 changes
//!   sign along the face's sides), on faces where curv1 ≥ 0 everywhere (the ridge flavour) or
//!   ≤ 0 (the valley flavour) and pdir1 turns by less than 45° over the face; thresholded and
//!   faded on (curv1² - curv2²) n·v > ph_thresh / fs² (n·v with each corner's own view
//!   vector), back faces culled.
//! * Suggestive highlights: zeros of κr where the suggestive contours' test has the other
//!   sign, -tanθ·DwKr > sh_thresh / fs², faded like suggestive contours, back faces culled.

use super::{FeatureContext, RidgeSegments, back_facing, count, isoline, view_vector};
use crate::lines::{LineType, Segment};
use crate::prepare::Surface;
use crate::view::camera::Viewpoint;
use crate::view::vertex_view;

/// rtsc's `shtest_num` at vertex `i`: -sinθ·DwKr - shthresh · n·v (its denominator is n·v), with
/// sinθ·DwKr computed by the suggestive contours' own formula ([`vertex_view`]).
#[inline]
pub(crate) fn shtest(surf: &Surface, i: usize, vp: Viewpoint, shthresh: f32) -> f32 {
    let c = surf.view_inputs();
    let v = view_vector(vp, surf.positions()[i]);
    // With scthresh = 0, sctest_num is sinθ·DwKr itself.
    let f = vertex_view(
        v,
        c.normal(i),
        c.pdir1(i),
        c.pdir2(i),
        c.curv1()[i],
        c.curv2()[i],
        c.dcurv(i),
        0.0,
        0.0,
    );
    -f.sctest_num - shthresh * f.ndotv
}

/// The principal-highlight segment of face `f`, ridge (`ridge`) or valley flavour.
#[inline]
pub(crate) fn principal_face(cx: &FeatureContext, f: usize, ridge: bool, out: &mut Vec<Segment>) {
    let v = cx.corners(f);
    if back_facing(cx.ndotv(v)) {
        return;
    }
    let s = cx.surf;
    let c = s.view_inputs();
    let k = v.map(|i| c.curv1()[i]);
    // rtsc's `test_ph`, on by default.
    if ridge && k[0].min(k[1]).min(k[2]) < 0.0 {
        return;
    }
    if !ridge && k[0].max(k[1]).max(k[2]) > 0.0 {
        return;
    }
    // Orient pdir1 like that of the corner of largest |curv1| (the first, on ties).
    let mut d = v.map(|i| c.pdir1(i));
    let mut kmax = k[0].abs();
    let mut dref = d[0];
    for j in 1..3 {
        if k[j].abs() > kmax {
            kmax = k[j].abs();
            dref = d[j];
        }
    }
    for dj in &mut d {
        if dj.dot(dref) < 0.0 {
            *dj = -*dj;
        }
    }
    // Directions that turn by more than 45° over the face: give up.
    if d.iter()
        .any(|dj| (dj.dot(dref) as f64) < std::f64::consts::FRAC_1_SQRT_2)
    {
        return;
    }
    let view = v.map(|i| view_vector_normalized(cx.vp, s.positions()[i]));
    // v·pdir1, zero where the view looks along pdir2.
    let e = [0, 1, 2].map(|j| view[j].dot(d[j]));
    let z = [e[0] * e[1] <= 0.0, e[1] * e[2] <= 0.0, e[2] * e[0] <= 0.0];
    if count(z) < 2 {
        return;
    }
    // The strength (curv1² - curv2²) n·v, each corner with its own view vector, as rtsc 1.6
    // computes it.
    let strength = [0, 1, 2].map(|j| {
        let i = v[j];
        (view[j] * (c.curv1()[i] * c.curv1()[i] - c.curv2()[i] * c.curv2()[i])).dot(c.normal(i))
    });
    RidgeSegments {
        surf: s,
        f,
        kind: if ridge {
            LineType::HighlightRidge
        } else {
            LineType::HighlightValley
        },
        e,
        k: strength,
        thresh: cx.ph,
        faded: cx.faded,
        tmax: None,
    }
    .emit(z, false, out);
}

/// The view vector at `p` as rtsc's `draw_face_ph` computes it (trimesh2's `normalize`: a zero
/// vector becomes +x).
#[inline(always)]
fn view_vector_normalized(vp: Viewpoint, p: glam::Vec3) -> glam::Vec3 {
    match vp {
        Viewpoint::Eye(eye) => {
            let w = eye - p;
            let l = w.length();
            if l <= 0.0 {
                glam::Vec3::X
            } else {
                w * (1.0 / l)
            }
        }
        Viewpoint::Direction(_) => view_vector(vp, p),
    }
}

/// The suggestive-highlight segments of face `f`.
#[inline]
pub(crate) fn suggestive_face(cx: &FeatureContext, f: usize, out: &mut Vec<Segment>) {
    let v = cx.corners(f);
    let ndotv = cx.ndotv(v);
    if back_facing(ndotv) {
        return;
    }
    let kr = v.map(|i| cx.vals[i][1]);
    let num = v.map(|i| cx.ff.shtest[i]);
    isoline(
        cx.surf,
        f,
        LineType::SuggestiveHighlight,
        kr,
        Some((num, ndotv)),
        cx.sh_fade,
        out,
    );
}
