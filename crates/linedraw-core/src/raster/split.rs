//! Pass 2: cutting segments into visible and hidden pieces.

use super::{DepthBuffer, NEAR_DEPTH, Piece, ceil_f32};
use crate::lines::Segment;
use crate::view::camera::Projector;
use rayon::prelude::*;

/// Bisection steps that place a cut between two samples about a pixel apart (1/32 pixel).
const BISECT_STEPS: u32 = 5;

/// Most samples taken along one segment, whatever its projected length.
const MAX_SAMPLES: f32 = 16384.0;

/// Pass 2: projects every segment, tests it against the depth buffer about once per pixel of
/// its projected length (at least at both ends, using [`DepthBuffer::is_visible`]), and cuts it
/// where visibility changes, each cut placed by bisection to within about 1/32 pixel. Writes
/// the pieces into `out` (cleared first) in segment order, each segment's pieces from its first
/// end to its second, with alphas interpolated linearly along the object-space segment.
///
/// Segments are first clipped to depth >= [`NEAR_DEPTH`]; segments wholly nearer, or with
/// non-finite coordinates, give no piece. Points outside the image count as visible.
pub fn split_visibility(
    segments: &[Segment],
    proj: &Projector,
    depth: &DepthBuffer,
    out: &mut Vec<Piece>,
) {
    out.clear();
    let parts: Vec<Vec<Piece>> = segments
        .par_chunks(256)
        .map(|chunk| {
            let mut v = Vec::with_capacity(chunk.len() + chunk.len() / 4);
            for s in chunk {
                split_one(s, proj, depth, &mut v);
            }
            v
        })
        .collect();
    out.reserve(parts.iter().map(Vec::len).sum());
    for p in parts {
        out.extend(p);
    }
}

fn split_one(s: &Segment, proj: &Projector, depth: &DepthBuffer, out: &mut Vec<Piece>) {
    let (p0, p1) = (s.p[0], s.p[1]);
    if !(p0.is_finite() && p1.is_finite()) {
        return;
    }
    // Clip to the near depth; depth is affine along the object-space segment.
    let (z0, z1) = (proj.to_eye(p0).z, proj.to_eye(p1).z);
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    if z0 < NEAR_DEPTH && z1 < NEAR_DEPTH {
        return;
    }
    if z0 < NEAR_DEPTH {
        t0 = (NEAR_DEPTH - z0) / (z1 - z0);
    } else if z1 < NEAR_DEPTH {
        t1 = (NEAR_DEPTH - z0) / (z1 - z0);
    }
    if t0.is_nan() || t1.is_nan() || t0 > t1 {
        return;
    }
    let point = |t: f32| proj.project(p0.lerp(p1, t));
    let alpha = |t: f32| s.alpha[0] + (s.alpha[1] - s.alpha[0]) * t;
    let (a, b) = (point(t0), point(t1));
    if !(a.is_finite() && b.is_finite()) {
        return;
    }
    let len = (b.truncate() - a.truncate()).length();
    let n = ceil_f32(len).clamp(1.0, MAX_SAMPLES) as u32;
    let param = |k: u32| t0 + (t1 - t0) * (k as f32 / n as f32);

    let mut start_t = t0;
    let mut start_p = a;
    let mut prev_t = t0;
    let mut prev_vis = depth.is_visible(a);
    for k in 1..=n {
        let t = if k == n { t1 } else { param(k) };
        let p = if k == n { b } else { point(t) };
        let vis = depth.is_visible(p);
        if vis != prev_vis {
            // Bisect for the change in (prev_t, t].
            let (mut lo, mut hi) = (prev_t, t);
            for _ in 0..BISECT_STEPS {
                let mid = 0.5 * (lo + hi);
                if depth.is_visible(point(mid)) == prev_vis {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let cut_t = 0.5 * (lo + hi);
            let cut = point(cut_t);
            out.push(Piece {
                kind: s.kind,
                a: start_p,
                b: cut,
                alpha: [alpha(start_t), alpha(cut_t)],
                visible: prev_vis,
            });
            start_t = cut_t;
            start_p = cut;
            prev_vis = vis;
        }
        prev_t = t;
    }
    out.push(Piece {
        kind: s.kind,
        a: start_p,
        b,
        alpha: [alpha(start_t), alpha(t1)],
        visible: prev_vis,
    });
}
