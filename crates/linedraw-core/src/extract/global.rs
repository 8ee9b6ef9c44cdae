//! The line types that need more than one face at a time, computed on the CPU after the
//! per-face extraction (on either backend): intersection lines ([`crate::extract::intersect`],
//! view-independent, cached in the [`Surface`]) and the exterior silhouette
//! ([`crate::extract::silhouette`], per view, from the view's contours and boundaries).
//!
//! A caller extracts the per-face types [`per_face_lines`] names (the requested ones plus the
//! silhouette's candidates), then calls [`add_global_lines`], which appends the global types
//! and drops the candidates that were not requested.

use crate::extract::silhouette::silhouette;
use crate::lines::{LineSet, LineType, Segment};
use crate::prepare::Surface;
use crate::view::camera::Viewpoint;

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
/// [`per_face_lines`]`(lines)`): appends the intersection lines if `lines` has them, then the
/// exterior silhouette if asked for (with `crease_threshold`, radians, for its outline creases:
/// [`ExtractParams::crease_threshold`](crate::ExtractParams::crease_threshold)), and removes
/// contours and boundaries if `lines` lacks them. The order of the per-face segments is kept;
/// the global ones follow, each in its module's order.
pub fn add_global_lines(
    surf: &Surface,
    vp: Viewpoint,
    lines: LineSet,
    crease_threshold: f32,
    segs: &mut Vec<Segment>,
) {
    if lines.contains(LineType::Intersection) {
        segs.extend_from_slice(surf.intersections());
    }
    if lines.contains(LineType::Silhouette) {
        let sil = silhouette(surf, vp, segs, crease_threshold);
        segs.retain(|s| lines.contains(s.kind));
        segs.extend(sil);
    }
}
