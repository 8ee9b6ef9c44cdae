//! Ridges and valleys (view-independent; Ohtake et al. 2004 in rtsc's form, `draw_face_ridges`):
//! on a face where curv1 > 0 (ridges) or < 0 (valleys) at every corner, the line crosses a
//! side where the principal direction pdir1, oriented by the sign of the curvature's
//! derivative along it (C111 = `dcurv[0]`), flips; rtsc's test keeps only sides where curv1 has
//! a maximum (ridges) or minimum (valleys) of the right flavour. Thresholded on |curv1| >
//! rv_thresh / fs, faded as k / (k + thresh), back faces culled.

use super::{FeatureContext, RidgeSegments, back_facing, count};
use crate::lines::{LineType, Segment};

/// The ridge (`ridge`) or valley segments of face `f`.
#[inline]
pub(crate) fn face(cx: &FeatureContext, f: usize, ridge: bool, out: &mut Vec<Segment>) {
    let v = cx.corners(f);
    if back_facing(cx.ndotv(v)) {
        return;
    }
    let curv = cx.surf.view_inputs();
    let k = v.map(|i| curv.curv1()[i]);
    if ridge {
        if k.iter().any(|&k| k <= 0.0) {
            return;
        }
    } else if k.iter().any(|&k| k >= 0.0) {
        return;
    }
    let sign = if ridge { 1.0f32 } else { -1.0 };
    let e = v.map(|i| curv.dcurv(i)[0]);
    // pdir1 turned towards increasing curvature (decreasing, for valleys).
    let tmax = [0, 1, 2].map(|j| (sign * e[j]) * curv.pdir1(v[j]));
    let mut z = [
        tmax[0].dot(tmax[1]) <= 0.0,
        tmax[1].dot(tmax[2]) <= 0.0,
        tmax[2].dot(tmax[0]) <= 0.0,
    ];
    if count(z) < 2 {
        return;
    }
    // rtsc's test (always on, as its default `test_rv`): the right flavour of extremum, i.e.
    // the curvature increases towards the line along the side.
    let p = v.map(|i| cx.surf.positions()[i]);
    for (j, zj) in z.iter_mut().enumerate() {
        let (a, b) = (j, (j + 1) % 3);
        let d = p[b] - p[a];
        *zj = *zj && (tmax[a].dot(d) >= 0.0 || tmax[b].dot(d) <= 0.0);
    }
    if count(z) < 2 {
        return;
    }
    RidgeSegments {
        surf: cx.surf,
        f,
        kind: if ridge {
            LineType::Ridge
        } else {
            LineType::Valley
        },
        e,
        k,
        thresh: cx.rv,
        faded: cx.faded,
        tmax: None,
    }
    .emit(z, true, out);
}
