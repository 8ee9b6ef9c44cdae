//! Lines that are zero sets or levels of one per-vertex scalar, drawn whole (no test, full
//! opacity) on faces that are not entirely back-facing, as rtsc's `draw_misc`,
//! `draw_isophotes` and `draw_topolines` draw them:
//!
//! * K = 0 (parabolic lines): zeros of the Gaussian curvature curv1 · curv2;
//! * H = 0: zeros of the mean curvature (curv1 + curv2) / 2;
//! * DwKr = threshold: zeros of the suggestive contours' test sinθ·DwKr - sug_thresh/fs² · n·v;
//! * isophotes: n·l = k / niso for k = 0 .. niso-1 and = -k / niso for k = 1 .. niso-1 (the
//!   level values reached, as in rtsc, by subtracting and then adding 1/niso repeatedly);
//! * topographic lines: ntopo levels of depth along the camera axis, 2r / ntopo apart, centred
//!   on the bounding sphere (r its radius) and shifted by topo_offset spacings.

use super::{FeatureContext, FeatureParams, back_facing, isoline};
use crate::lines::{LineType, Segment};
use crate::prepare::Surface;

/// rtsc's topographic scale and offset: depth' = depth · ntopo / 2r + ntopo / 2 - topo_offset,
/// whose level k (k = 0 .. ntopo-1) is where depth' = k.
pub fn topo_scale(surf: &Surface, p: &FeatureParams) -> (f32, f32) {
    topo_scale_for(surf.bsphere().radius, p)
}

/// [`topo_scale`] for a bounding sphere of radius `radius` (object units).
pub fn topo_scale_for(radius: f32, p: &FeatureParams) -> (f32, f32) {
    let n = p.ntopo as f32;
    (0.5 / radius * n, 0.5 * n - p.topo_offset)
}

/// The K = 0, H = 0 and DwKr = threshold segments of face `f` (those selected).
#[inline]
pub(crate) fn misc_face(cx: &FeatureContext, f: usize, out: &mut Vec<Segment>) {
    let v = cx.corners(f);
    if back_facing(cx.ndotv(v)) {
        return;
    }
    let c = cx.surf.view_inputs();
    if cx.lines.contains(LineType::K0) {
        let k = v.map(|i| c.curv1()[i] * c.curv2()[i]);
        isoline(cx.surf, f, LineType::K0, k, None, 0.0, out);
    }
    if cx.lines.contains(LineType::H0) {
        let h = v.map(|i| 0.5 * (c.curv1()[i] + c.curv2()[i]));
        isoline(cx.surf, f, LineType::H0, h, None, 0.0, out);
    }
    if cx.lines.contains(LineType::Dwkr) {
        let d = v.map(|i| cx.vals[i][2]);
        isoline(cx.surf, f, LineType::Dwkr, d, None, 0.0, out);
    }
}

/// The isophote segments of face `f`, positive levels first (0, 1/niso, ...), then the
/// negative ones (-1/niso, -2/niso, ...).
#[inline]
pub(crate) fn isophote_face(cx: &FeatureContext, f: usize, out: &mut Vec<Segment>) {
    let v = cx.corners(f);
    if back_facing(cx.ndotv(v)) || cx.niso == 0 {
        return;
    }
    let mut x = v.map(|i| cx.ff.ndotl[i]);
    let n = cx.niso;
    let dt = 1.0 / n as f32;
    for it in 0..n {
        if it > 0 {
            x = x.map(|a| a - dt);
        }
        isoline(cx.surf, f, LineType::Isophote, x, None, 0.0, out);
    }
    let back = dt * (n - 1) as f32;
    x = x.map(|a| a + back);
    for _ in 1..n {
        x = x.map(|a| a + dt);
        isoline(cx.surf, f, LineType::Isophote, x, None, 0.0, out);
    }
}

/// The topographic segments of face `f`, nearest level last (level k is depth' = k).
#[inline]
pub(crate) fn topo_face(cx: &FeatureContext, f: usize, out: &mut Vec<Segment>) {
    let v = cx.corners(f);
    if back_facing(cx.ndotv(v)) {
        return;
    }
    let mut x = v.map(|i| cx.ff.depth[i]);
    for _ in 0..cx.ntopo {
        isoline(cx.surf, f, LineType::Topo, x, None, 0.0, out);
        x = x.map(|a| a - 1.0);
    }
}
