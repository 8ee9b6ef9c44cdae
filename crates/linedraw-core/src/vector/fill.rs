//! Silhouette fill: the outline of the image region the mesh covers, as polygons.

use crate::raster::DepthBuffer;
use glam::Vec2;
use std::collections::HashMap;

/// Outlines of the region covered by the mesh in a depth buffer (the pixels whose depth is
/// finite), in pixels (image frame: origin top-left, y down).
///
/// Marching squares on the coverage mask sampled at pixel centres (i + 0.5, j + 0.5), with
/// everything outside the image uncovered: the outline passes through the midpoints between a
/// covered and an uncovered centre, i.e. along pixel borders with the corners of staircases
/// cut diagonally. Covered pixels touching only diagonally count as connected (8-connectivity
/// of the covered region). Each ring is closed (the first point is not repeated) and
/// simplified by dropping collinear points. Holes are separate rings, so fill with the
/// even-odd rule. Outer rings run counter-clockwise as seen on screen (y down), which is a
/// negative [`ring_area`]; holes run the other way (positive).
pub fn silhouette_polygons(depth: &DepthBuffer) -> Vec<Vec<Vec2>> {
    let (w, h) = (depth.width() as i64, depth.height() as i64);
    if w == 0 || h == 0 {
        return Vec::new();
    }
    let d = depth.depths();
    let inside = |i: i64, j: i64| -> bool {
        i >= 0 && j >= 0 && i < w && j < h && d[(j * w + i) as usize].is_finite()
    };
    // Crossing points are keyed by twice their node coordinates (node (i, j) = centre of pixel
    // (i, j)): (2i + 1, 2j) on a horizontal edge, (2i, 2j + 1) on a vertical one. Each
    // crossing starts exactly one directed segment.
    let mut next: HashMap<(i64, i64), (i64, i64)> = HashMap::new();
    for j in -1..h {
        for i in -1..w {
            // Corners clockwise on screen: TL, TR, BR, BL.
            let v = [
                inside(i, j),
                inside(i + 1, j),
                inside(i + 1, j + 1),
                inside(i, j + 1),
            ];
            if v.iter().all(|&x| x) || v.iter().all(|&x| !x) {
                continue;
            }
            let key = |e: usize| match e {
                0 => (2 * i + 1, 2 * j),
                1 => (2 * i + 2, 2 * j + 1),
                2 => (2 * i + 1, 2 * j + 2),
                _ => (2 * i, 2 * j + 1),
            };
            // Edge e runs from corner e to corner e + 1 (clockwise). Entering the covered
            // region there is an "in" crossing, leaving it an "out" one; each segment runs
            // from an in crossing to an out crossing.
            let ins: Vec<usize> = (0..4).filter(|&e| !v[e] && v[(e + 1) % 4]).collect();
            let outs: Vec<usize> = (0..4).filter(|&e| v[e] && !v[(e + 1) % 4]).collect();
            if ins.len() == 1 {
                next.insert(key(ins[0]), key(outs[0]));
            } else {
                // Saddle: join the covered corners by cutting off each uncovered one, i.e.
                // the in crossing on edge e pairs with the out crossing on edge e - 1.
                for &e in &ins {
                    next.insert(key(e), key((e + 3) % 4));
                }
            }
        }
    }
    let mut rings = Vec::new();
    let mut starts: Vec<(i64, i64)> = next.keys().copied().collect();
    starts.sort_unstable();
    for s in starts {
        if !next.contains_key(&s) {
            continue;
        }
        let mut ring = vec![s];
        let mut cur = s;
        while let Some(n) = next.remove(&cur) {
            if n == s {
                break;
            }
            ring.push(n);
            cur = n;
        }
        let ring = drop_collinear(&ring);
        if ring.len() >= 3 {
            rings.push(
                ring.into_iter()
                    .map(|(x, y)| Vec2::new(x as f32 * 0.5 + 0.5, y as f32 * 0.5 + 0.5))
                    .collect(),
            );
        }
    }
    rings
}

/// Removes the points of a closed ring (integer coordinates) that lie on the line through their
/// neighbours, going in the same direction.
fn drop_collinear(ring: &[(i64, i64)]) -> Vec<(i64, i64)> {
    let mut pts: Vec<(i64, i64)> = ring.to_vec();
    loop {
        let n = pts.len();
        if n < 3 {
            return pts;
        }
        let keep: Vec<bool> = (0..n)
            .map(|k| {
                let a = pts[(k + n - 1) % n];
                let b = pts[k];
                let c = pts[(k + 1) % n];
                let (ux, uy) = (b.0 - a.0, b.1 - a.1);
                let (vx, vy) = (c.0 - b.0, c.1 - b.1);
                ux * vy - uy * vx != 0 || ux * vx + uy * vy < 0
            })
            .collect();
        if keep.iter().all(|&k| k) {
            return pts;
        }
        // Dropping every collinear point at once is safe: the remaining neighbours of a dropped
        // run of collinear points are the ends of the straight run.
        pts = pts
            .into_iter()
            .zip(keep)
            .filter_map(|(p, k)| k.then_some(p))
            .collect();
    }
}

/// Signed area of a closed ring (shoelace, `sum x_i y_{i+1} - x_{i+1} y_i` over 2), square
/// pixels; its sign tells the orientation.
pub fn ring_area(ring: &[Vec2]) -> f32 {
    let n = ring.len();
    let mut a = 0.0f64;
    for i in 0..n {
        let (p, q) = (ring[i], ring[(i + 1) % n]);
        a += p.x as f64 * q.y as f64 - q.x as f64 * p.y as f64;
    }
    (0.5 * a) as f32
}
