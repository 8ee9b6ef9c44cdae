//! The exterior silhouette ([`LineType::Silhouette`]): the outline of the whole shape against
//! the background, what rtsc's `draw_silhouette` draws as thick lines where the shape meets
//! the background.
//!
//! # Definition
//!
//! The silhouette is made of the parts of the view's occluding contours
//! ([`LineType::Contour`]), boundaries ([`LineType::Boundary`]) and *outline creases* whose
//! *outer side* is background. An outline crease is a manifold mesh edge whose dihedral angle
//! exceeds the crease threshold (whether or not creases are drawn) and whose two faces face
//! opposite ways (one face's normal towards the eye, the other's away): where a CAD part's
//! sharp edge is its outline, the smooth contour (from interpolated normals) does not follow
//! it, the crease does. A point of such a line is on the silhouette when at a point x of such a line, step in the image plane (perpendicular to the line
//! of sight through x) by a small distance δ to the side away from the surface, to q; x is on
//! the silhouette when the whole line of sight through q (from the eye, or along the viewing
//! direction, through the whole mesh) meets no face (ray cast against [`Surface::bvh`]).
//!
//! * The side away from the surface is, on a contour, the direction of the surface normal
//!   (interpolated from the vertex normals at x) projected onto the image plane: at an
//!   occluding contour the surface folds away from the eye on the other side. On a boundary
//!   (and an outline crease, taking its front-facing face) it is the image-plane direction
//!   perpendicular to the edge, away from the face's third corner.
//! * δ = max([`EDGE_OFFSET`] × the longest side of the line's face, [`VIEW_OFFSET`] × the
//!   distance from the eye to x) for perspective views (about 2 pixels at rtsc's default view
//!   of 1440 x 900); orthographic views use 5 bounding-sphere radii in place of the distance.
//!   The edge term steps past the mesh's own polygonal outline, which can lie a little outside
//!   a contour found from interpolated normals.
//!
//! So the outline of a torus seen at an angle is its outer contour plus the contour around its
//! hole wherever the background shows through the hole; contours in front of the surface (the
//! near inner rim seen against the far side of the tube) are not silhouette, nor are hidden
//! lines.
//!
//! The test does not decide the visibility of x itself: where a contour found from
//! interpolated normals runs just behind a sharp outline crease, both pass, and the drawing's
//! hidden-line removal (as for every line type) drops the hidden duplicate.
//!
//! Each candidate segment is tested at its ends and middle; where the test changes, the cut is
//! placed by bisection ([`BISECT_STEPS`] steps) and the segment keeps its silhouette parts. An
//! uncut piece keeps its segment's edge ids (so silhouette pieces chain as their contours or
//! boundaries do); a cut end is [`NO_EDGE`] (a boundary piece cut anywhere
//! gets `NO_EDGE` at both ends).

use crate::lines::{LineType, NO_EDGE, Segment};
use crate::prepare::Surface;
use crate::spatial::bvh::Bvh;
use crate::view::camera::Viewpoint;
use glam::Vec3;
use rayon::prelude::*;

/// δ's term relative to the longest side of the line's face.
pub const EDGE_OFFSET: f32 = 0.5;
/// δ's term relative to the distance from the eye (radians, about 2 pixels at rtsc's default
/// view).
pub const VIEW_OFFSET: f32 = 1e-3;
/// Bisection steps placing a cut (1/512 of the segment's half).
pub const BISECT_STEPS: u32 = 9;

/// The silhouette segments of the view from `vp`, from the contour and boundary segments in
/// `segs` (others are ignored) and the outline creases for the crease threshold
/// `crease_threshold` (radians, see [`crate::ExtractParams::crease_threshold`]), in order of
/// (face, line type) of the segment they come from (outline creases count as boundaries of
/// their front face) and, within those, the order of `segs` (so that both backends, which
/// order segments differently within a face, give the same list). Runs in parallel on the
/// rayon pool.
pub fn silhouette(
    surf: &Surface,
    vp: Viewpoint,
    segs: &[Segment],
    crease_threshold: f32,
) -> Vec<Segment> {
    let outline = outline_creases(surf, vp, crease_threshold);
    let mut cands: Vec<&Segment> = segs
        .iter()
        .filter(|s| matches!(s.kind, LineType::Contour | LineType::Boundary))
        .filter(|s| (s.face as usize) < surf.faces().len())
        .chain(&outline)
        .collect();
    cands.sort_by_key(|s| (s.face, s.kind));
    if cands.is_empty() {
        return Vec::new();
    }
    let t = Tester {
        surf,
        bvh: surf.bvh(),
        vp,
    };
    cands
        .par_iter()
        .with_min_len(64)
        .flat_map_iter(|s| t.segment(s).into_iter().flatten())
        .collect()
}

/// The outline creases of the view as boundary-like segments of their front-facing face
/// (`p[0]` at corner j and `p[1]` at corner j + 1 of its side j, both edge ids that edge's).
fn outline_creases(surf: &Surface, vp: Viewpoint, threshold: f32) -> Vec<Segment> {
    let topo = &surf.topology();
    // Made (on the first call) before the parallel pass, not inside it.
    let lists = surf.corner_lists();
    let facing = |f: usize| {
        let c = surf.faces()[f].map(|v| surf.positions()[v as usize]);
        let n = (c[1] - c[0]).cross(c[2] - c[0]);
        n.dot(vp.view_dir((c[0] + c[1] + c[2]) / 3.0)) > 0.0
    };
    (0..surf.faces().len())
        .into_par_iter()
        .with_min_len(4096)
        .flat_map_iter(|f| {
            let sides = surf.edge_lines().crease_sides(f, threshold);
            let mut out = Vec::new();
            if sides == 0 {
                return out;
            }
            let t = surf.faces()[f];
            for j in (0..3).filter(|j| sides & (1 << j) != 0) {
                let e = topo.face_edges[f][j];
                if topo.edge_faces[e as usize] != 2 {
                    continue;
                }
                let (a, b) = (t[j], t[(j + 1) % 3]);
                let Some(g) = lists
                    .corners(a as usize)
                    .iter()
                    .map(|&c| c as usize / 3)
                    .find(|&h| h != f && surf.faces()[h].contains(&b))
                else {
                    continue;
                };
                let front = match (facing(f), facing(g)) {
                    (true, false) => f,
                    (false, true) => g,
                    _ => continue,
                };
                // The front face's side on this edge, in its own winding.
                let tf = surf.faces()[front];
                let Some(k) = (0..3).find(|&k| topo.face_edges[front][k] == e) else {
                    continue;
                };
                out.push(Segment {
                    kind: LineType::Boundary,
                    face: front as u32,
                    p: [
                        surf.positions()[tf[k] as usize],
                        surf.positions()[tf[(k + 1) % 3] as usize],
                    ],
                    edge: [e, e],
                    alpha: [1.0, 1.0],
                });
            }
            out
        })
        .collect()
}

struct Tester<'a> {
    surf: &'a Surface,
    bvh: &'a Bvh,
    vp: Viewpoint,
}

impl Tester<'_> {
    fn corners(&self, f: u32) -> [Vec3; 3] {
        self.surf.faces()[f as usize].map(|v| self.surf.positions()[v as usize])
    }

    /// The silhouette pieces of one candidate segment (at most two: three samples).
    fn segment(&self, s: &Segment) -> [Option<Segment>; 2] {
        let at = |t: f32| self.background(s, t);
        let (b0, bm, b1) = (at(0.0), at(0.5), at(1.0));
        if b0 && bm && b1 {
            let mut out = *s;
            out.kind = LineType::Silhouette;
            out.alpha = [1.0, 1.0];
            return [Some(out), None];
        }
        if !(b0 || bm || b1) {
            return [None, None];
        }
        // Cut points between samples that disagree, then the runs where the test holds.
        let cut = |mut lo: f32, mut hi: f32, at_lo: bool| {
            for _ in 0..BISECT_STEPS {
                let mid = 0.5 * (lo + hi);
                if at(mid) == at_lo {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        };
        let mut runs = [None; 2];
        let mut n = 0;
        let mut start = b0.then_some(0.0f32);
        for (lo, hi, a, b) in [(0.0, 0.5, b0, bm), (0.5, 1.0, bm, b1)] {
            if a != b {
                let c = cut(lo, hi, a);
                match start.take() {
                    Some(s0) => {
                        runs[n] = Some((s0, c));
                        n += 1;
                    }
                    None => start = Some(c),
                }
            }
        }
        if let Some(s0) = start {
            runs[n] = Some((s0, 1.0));
        }
        let on_edges = s.kind == LineType::Boundary;
        runs.map(|r| {
            r.filter(|(lo, hi)| hi > lo).map(|(lo, hi)| {
                let edge = |t: f32, k: usize| {
                    if !on_edges && t == k as f32 {
                        s.edge[k]
                    } else {
                        NO_EDGE
                    }
                };
                Segment {
                    kind: LineType::Silhouette,
                    face: s.face,
                    p: [s.p[0].lerp(s.p[1], lo), s.p[0].lerp(s.p[1], hi)],
                    edge: [edge(lo, 0), edge(hi, 1)],
                    alpha: [1.0, 1.0],
                }
            })
        })
    }

    /// Whether the outer side of the candidate `s` at parameter `t` is background.
    fn background(&self, s: &Segment, t: f32) -> bool {
        let x = s.p[0].lerp(s.p[1], t);
        let c = self.corners(s.face);
        let v = self.vp.view_dir(x);
        let Some(out) = (match s.kind {
            LineType::Contour => self.contour_outward(s.face, &c, x, v),
            _ => boundary_outward(s, &c, x, v),
        }) else {
            return false;
        };
        let longest = (c[1] - c[0])
            .length()
            .max((c[2] - c[1]).length())
            .max((c[0] - c[2]).length());
        let (centre, r) = (self.surf.bsphere().center, self.surf.bsphere().radius);
        let (from, to) = match self.vp {
            Viewpoint::Eye(eye) => {
                let q = x + out * (EDGE_OFFSET * longest).max(VIEW_OFFSET * x.distance(eye));
                let reach = (eye.distance(centre) + r) / q.distance(eye).max(f32::MIN_POSITIVE);
                (eye, eye + (q - eye) * (reach + 1.0))
            }
            Viewpoint::Direction(dir) => {
                let q = x + out * (EDGE_OFFSET * longest).max(VIEW_OFFSET * 5.0 * r);
                let l = 1.01 * (q.distance(centre) + r) + f32::MIN_POSITIVE;
                (q + dir * l, q - dir * l)
            }
        };
        from.is_finite() && to.is_finite() && self.bvh.count_hits(from, to, |_| true, 1) == 0
    }

    /// The image-plane direction of the normal interpolated at `x` (face corners `c`), or the
    /// face normal's where that vanishes.
    fn contour_outward(&self, f: u32, c: &[Vec3; 3], x: Vec3, v: Vec3) -> Option<Vec3> {
        let fn_ = (c[1] - c[0]).cross(c[2] - c[0]);
        let n2 = fn_.length_squared();
        if n2 <= 0.0 || !n2.is_finite() {
            return None;
        }
        let bary = [
            (c[2] - c[1]).cross(x - c[1]).dot(fn_) / n2,
            (c[0] - c[2]).cross(x - c[2]).dot(fn_) / n2,
            (c[1] - c[0]).cross(x - c[0]).dot(fn_) / n2,
        ];
        let t = self.surf.faces()[f as usize];
        let n: Vec3 = (0..3)
            .map(|k| bary[k] * self.surf.view_inputs().normal(t[k] as usize))
            .sum();
        let perp = |n: Vec3| (n - n.dot(v) * v).try_normalize();
        perp(n).or_else(|| perp(fn_))
    }
}

/// The image-plane direction perpendicular to a boundary segment, away from its face's third
/// corner.
fn boundary_outward(s: &Segment, c: &[Vec3; 3], x: Vec3, v: Vec3) -> Option<Vec3> {
    let flat = |a: Vec3| a - a.dot(v) * v;
    let d = flat(s.p[1] - s.p[0]).try_normalize()?;
    // The corner not on the segment: the one farthest from its line.
    let third = c
        .iter()
        .copied()
        .max_by(|a, b| {
            let da = (*a - s.p[0]).cross(s.p[1] - s.p[0]).length_squared();
            let db = (*b - s.p[0]).cross(s.p[1] - s.p[0]).length_squared();
            da.total_cmp(&db)
        })
        .unwrap_or(x);
    let w = flat(third - x);
    (-(w - w.dot(d) * d)).try_normalize()
}
