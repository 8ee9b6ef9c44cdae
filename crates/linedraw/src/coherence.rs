//! Temporal coherence, measured: how much visible line length appears and disappears between
//! consecutive frames of a camera path (a symmetric screen-space distance between drawings).
//!
//! Each frame's visible lines are sampled about every `spacing` pixels, each sample kept as an
//! object-space point weighted by its length and opacity. To compare frames A and B, both
//! sample sets are projected with B's camera, so that the camera's own motion does not count
//! (a line fixed on the surface lands where it was): a sample of B *appeared* if no sample of A
//! lies within `tol` pixels of it, and a sample of A *disappeared* if none of B does. Summing
//! the weights gives appeared and disappeared length in pixels, opacity-weighted, so a line
//! that fades in counts less than one that pops in; lines that slide over the surface by less
//! than `tol` (contours do, as the view turns) count as staying.
//!
//! The measurement behind `linedraw coherence`: a tool of the CLI, not part of the core
//! library's API.

use glam::Vec2;
use glam::Vec3;
use linedraw_core::raster::Piece;
use linedraw_core::view::camera::Projector;
use std::collections::HashMap;

/// Samples of one frame's visible lines: object-space points and weights (pixels · opacity).
#[derive(Clone, Debug, Default)]
pub struct LineSamples {
    points: Vec<Vec3>,
    weights: Vec<f32>,
}

/// What changed from one frame to the next, in opacity-weighted pixels.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameChange {
    /// Length of the new frame's lines with no line of the previous frame nearby.
    pub appeared: f32,
    /// Length of the previous frame's lines with no line of the new frame nearby.
    pub disappeared: f32,
    /// Total visible length of the new frame.
    pub total: f32,
}

/// Projected samples indexed on a grid of cell size `tol` for neighbour queries.
struct Grid {
    points: Vec<Vec2>,
    cells: HashMap<(i32, i32), Vec<u32>>,
    tol: f32,
}

impl Grid {
    fn new(s: &LineSamples, proj: &Projector, tol: f32) -> Grid {
        let points: Vec<Vec2> = s
            .points
            .iter()
            .map(|&p| proj.project(p).truncate())
            .collect();
        let mut cells: HashMap<(i32, i32), Vec<u32>> = HashMap::new();
        for (i, q) in points.iter().enumerate() {
            cells.entry(Self::key(*q, tol)).or_default().push(i as u32);
        }
        Grid { points, cells, tol }
    }

    fn key(q: Vec2, tol: f32) -> (i32, i32) {
        ((q.x / tol).floor() as i32, (q.y / tol).floor() as i32)
    }

    /// True if some sample lies within `tol` pixels of `q`.
    fn near(&self, q: Vec2) -> bool {
        let (i, j) = Self::key(q, self.tol);
        let tol2 = self.tol * self.tol;
        (i - 1..=i + 1).any(|x| {
            (j - 1..=j + 1).any(|y| {
                self.cells.get(&(x, y)).is_some_and(|v| {
                    v.iter()
                        .any(|&k| self.points[k as usize].distance_squared(q) <= tol2)
                })
            })
        })
    }
}

impl LineSamples {
    /// Samples the visible pieces (image space, seen through `proj`) every `spacing` pixels, at
    /// least once a piece, keeping object-space points.
    pub fn new(pieces: &[Piece], proj: &Projector, spacing: f32) -> Self {
        let mut s = LineSamples::default();
        for p in pieces.iter().filter(|p| p.visible) {
            let len = p.a.truncate().distance(p.b.truncate());
            if !len.is_finite() {
                continue;
            }
            let n = (len / spacing).ceil().max(1.0) as usize;
            for k in 0..n {
                let t = (k as f32 + 0.5) / n as f32;
                let alpha = p.alpha[0] + t * (p.alpha[1] - p.alpha[0]);
                s.points.push(proj.unproject(p.a.lerp(p.b, t)));
                s.weights.push(len / n as f32 * alpha);
            }
        }
        s
    }

    /// Total weight: visible length in pixels, opacity-weighted.
    pub fn total(&self) -> f32 {
        self.weights.iter().sum()
    }

    /// The change from `prev` to `self`, both seen through `proj` (this frame's camera), with
    /// samples closer than `tol` pixels counting as the same line.
    pub fn change_from(&self, prev: &LineSamples, proj: &Projector, tol: f32) -> FrameChange {
        let tol = tol.max(1e-3);
        let (cur_g, prev_g) = (Grid::new(self, proj, tol), Grid::new(prev, proj, tol));
        let lost = |from: &Grid, w: &[f32], to: &Grid| -> f32 {
            from.points
                .iter()
                .zip(w)
                .filter(|(q, _)| !to.near(**q))
                .map(|(_, w)| w)
                .sum::<f32>()
                + 0.0 // an empty sum is -0.0
        };
        FrameChange {
            appeared: lost(&cur_g, &self.weights, &prev_g),
            disappeared: lost(&prev_g, &prev.weights, &cur_g),
            total: self.total(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use linedraw_core::LineType;

    fn piece(a: (f32, f32), b: (f32, f32), alpha: f32) -> Piece {
        Piece {
            kind: LineType::Contour,
            a: Vec3::new(a.0, a.1, 1.0),
            b: Vec3::new(b.0, b.1, 1.0),
            alpha: [alpha, alpha],
            visible: true,
        }
    }

    fn camera(eye: Vec3) -> Projector {
        linedraw_core::Camera {
            eye,
            target: Vec3::ZERO,
            up: Vec3::Y,
            projection: linedraw_core::Projection::Perspective { fov_y_deg: 30.0 },
            width: 800,
            height: 600,
        }
        .projector()
    }

    #[test]
    fn identical_frames_change_nothing_and_a_new_line_appears_by_its_length() {
        let pr = camera(Vec3::new(0.0, 0.0, 10.0));
        let a = [piece((100.0, 100.0), (200.0, 100.0), 1.0)];
        let sa = LineSamples::new(&a, &pr, 1.0);
        let same = sa.change_from(&sa, &pr, 2.0);
        assert_eq!((same.appeared, same.disappeared), (0.0, 0.0));
        assert!((sa.total() - 100.0).abs() < 1e-3);
        // A second line 50 px away, half faded: appears with weight 30 · 0.5.
        let b = [a[0], piece((100.0, 150.0), (130.0, 150.0), 0.5)];
        let c = LineSamples::new(&b, &pr, 1.0).change_from(&sa, &pr, 2.0);
        assert!(
            (c.appeared - 15.0).abs() < 1e-3 && c.disappeared == 0.0,
            "{c:?}"
        );
        // Moving the line by less than the tolerance changes nothing; by more, all of it.
        let near = LineSamples::new(&[piece((100.0, 101.5), (200.0, 101.5), 1.0)], &pr, 1.0);
        assert_eq!(near.change_from(&sa, &pr, 2.0).appeared, 0.0);
        let far = LineSamples::new(&[piece((100.0, 105.0), (200.0, 105.0), 1.0)], &pr, 1.0);
        let c = far.change_from(&sa, &pr, 2.0);
        assert!((c.appeared - 100.0).abs() < 1e-3 && (c.disappeared - 100.0).abs() < 1e-3);
    }

    #[test]
    fn camera_motion_alone_is_no_change() {
        // The same object-space line seen from two eyes: projected with the second camera,
        // the first frame's samples land on the second's.
        let (p1, p2) = (
            camera(Vec3::new(0.0, 0.0, 10.0)),
            camera(Vec3::new(1.0, 0.5, 9.0)),
        );
        let (x, y) = (Vec3::new(-1.0, 0.3, 0.2), Vec3::new(1.2, 0.1, -0.3));
        let piece_in = |pr: &Projector| Piece {
            kind: LineType::Contour,
            a: pr.project(x),
            b: pr.project(y),
            alpha: [1.0, 1.0],
            visible: true,
        };
        let s1 = LineSamples::new(&[piece_in(&p1)], &p1, 1.0);
        let s2 = LineSamples::new(&[piece_in(&p2)], &p2, 1.0);
        let c = s2.change_from(&s1, &p2, 2.0);
        assert!(c.appeared < 1.0 && c.disappeared < 1.0, "{c:?}");
    }
}
