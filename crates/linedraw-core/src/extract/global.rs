//! The line types that need more than one face at a time, computed on the CPU after the
//! per-face extraction (on either backend): intersection lines ([`crate::intersect`],
//! view-independent, cached in the [`Surface`]) and the exterior silhouette
//! ([`crate::silhouette`], per view, from the view's contours and boundaries).
//!
//! A caller extracts the per-face types [`per_face_lines`] names (the requested ones plus the
//! silhouette's candidates), then calls [`add_global_lines`], which appends the global types
//! and drops the candidates that were not requested.

use crate::camera::Viewpoint;
use crate::extract::ExtractParams;
use crate::lines::{LineSet, LineType, Segment};
use crate::surface::Surface;

/// The line types computed here rather than per face.
pub const GLOBAL: LineSet = LineSet::only(LineType::Intersection).with(LineType::Silhouette);

/// The per-face line types the extraction must produce for `lines`: `lines` without the
/// global types, plus contours and boundaries when the silhouette is asked for (its
/// candidates).
pub fn per_face_lines(lines: LineSet) -> LineSet {
    let mut l = lines
        .without(LineType::Intersection)
        .without(LineType::Silhouette);
    if lines.contains(LineType::Silhouette) {
        l = l.with(LineType::Contour).with(LineType::Boundary);
    }
    l
}

/// Completes the per-face segments `segs` of the view from `vp` (extracted with
/// [`per_face_lines`]`(params.lines)`): appends the intersection lines if `params.lines` has
/// them, then the exterior silhouette if asked for (with `params`' crease threshold for its
/// outline creases), and removes contours and boundaries if `params.lines` lacks them. The
/// order of the per-face segments is kept; the global ones follow, each in its module's order.
pub fn add_global_lines(
    surf: &Surface,
    vp: Viewpoint,
    params: &ExtractParams,
    segs: &mut Vec<Segment>,
) {
    let lines = params.lines;
    if lines.contains(LineType::Intersection) {
        segs.extend_from_slice(surf.intersections());
    }
    if lines.contains(LineType::Silhouette) {
        let sil = crate::silhouette::silhouette(surf, vp, segs, params.crease_threshold());
        segs.retain(|s| lines.contains(s.kind));
        segs.extend(sil);
    }
}
