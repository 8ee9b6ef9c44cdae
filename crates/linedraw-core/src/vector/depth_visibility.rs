//! Depth-buffer visibility for vector output: chains are cut into visible and hidden strokes by
//! the depth test of PNG output ([`crate::raster::split_visibility`] against a
//! [`DepthBuffer`]), the alternative to ray casting ([`super::visibility`]).
//!
//! Each chain segment is sampled about once per pixel against the depth buffer and cut where
//! the test changes (each cut placed by bisection to about 1/32 pixel); consecutive pieces of
//! a chain with the same visibility make one stroke. So the strokes have the same form as
//! those of [`super::visibility::strokes`] and go through the same SVG, PDF and plotter
//! writers.

use super::{Chain, Stroke};
use crate::lines::{NO_EDGE, Segment};
use crate::raster::{DepthBuffer, Piece, split_visibility};
use crate::view::camera::Camera;
use rayon::prelude::*;

/// Cuts `chains` (object space) into strokes (image space: x, y in pixels, z the depth along
/// the view axis in object units) that are each wholly visible or wholly hidden, by testing
/// them against `depth`, a depth buffer of the surface rasterised for `camera` (with the bias
/// the caller chose, [`DepthBuffer::set_bias`]).
///
/// Strokes come out chain by chain in input order, each chain's strokes in the chain's point
/// order, and inherit the chain's kind and id; a hidden stroke has [`Stroke::qi`] 1 (the depth
/// buffer does not count layers). Alpha is interpolated linearly at cuts. As with ray casting,
/// a closed chain that is not cut stays one closed stroke, and a cut closed chain gives open
/// strokes with the run through its first point joined to the run through its last. Parts
/// nearer than [`crate::raster::NEAR_DEPTH`] (and non-finite ones) give no stroke and end the
/// run they interrupt. Runs in parallel over chains on the rayon pool; the result does not
/// depend on the number of threads.
pub fn strokes(chains: &[Chain], camera: &Camera, depth: &DepthBuffer) -> Vec<Stroke> {
    let parts: Vec<Vec<Stroke>> = chains
        .par_iter()
        .with_min_len(16)
        .map(|c| chain_strokes(c, camera, depth))
        .collect();
    let mut out = Vec::with_capacity(parts.iter().map(Vec::len).sum());
    for p in parts {
        out.extend(p);
    }
    out
}

fn chain_strokes(ch: &Chain, camera: &Camera, depth: &DepthBuffer) -> Vec<Stroke> {
    let n = ch.points.len();
    if n < 2 {
        return Vec::new();
    }
    let nseg = if ch.closed { n } else { n - 1 };
    let alpha = |i: usize| ch.alpha.get(i).copied().unwrap_or(1.0);
    let segs: Vec<Segment> = (0..nseg)
        .map(|i| Segment {
            kind: ch.kind,
            face: ch.faces.get(i).copied().unwrap_or(u32::MAX),
            p: [ch.points[i], ch.points[(i + 1) % n]],
            edge: [NO_EDGE; 2],
            alpha: [alpha(i), alpha((i + 1) % n)],
        })
        .collect();
    let mut pieces: Vec<Piece> = Vec::new();
    split_visibility(&segs, &camera.projector(), depth, &mut pieces);

    // Runs of consecutive pieces with one visibility that meet end to start (the pieces of one
    // segment, and those of consecutive segments, share their end points exactly).
    let mut runs: Vec<Stroke> = Vec::new();
    for p in &pieces {
        match runs.last_mut() {
            Some(st) if st.visible == p.visible && st.points.last() == Some(&p.a) => {
                st.points.push(p.b);
                st.alpha.push(p.alpha[1]);
            }
            _ => runs.push(Stroke {
                kind: ch.kind,
                chain: ch.id,
                visible: p.visible,
                qi: u32::from(!p.visible),
                closed: false,
                points: vec![p.a, p.b],
                alpha: vec![p.alpha[0], p.alpha[1]],
            }),
        }
    }
    if !ch.closed || runs.is_empty() {
        return runs;
    }
    // A closed chain: its last run ends where its first begins if nothing was cut away there.
    let last = runs.len() - 1;
    let meet =
        runs[last].visible == runs[0].visible && runs[last].points.last() == runs[0].points.first();
    if !meet {
        return runs;
    }
    if last == 0 {
        // Not cut: one closed stroke, the repeated first point dropped.
        let st = &mut runs[0];
        st.points.pop();
        st.alpha.pop();
        st.closed = true;
        return runs;
    }
    let tail = runs.pop().expect("two runs or more");
    let first = &mut runs[0];
    let mut points = tail.points;
    let mut al = tail.alpha;
    points.extend_from_slice(&first.points[1..]);
    al.extend_from_slice(&first.alpha[1..]);
    first.points = points;
    first.alpha = al;
    runs
}
