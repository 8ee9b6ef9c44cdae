//! Exact visibility for vector output: chains are cut into visible and hidden strokes by casting
//! rays through a [`Bvh`] of the surface, instead of testing against a depth buffer.
//!
//! Each chain is sampled about once per pixel of its projected length (and at every chain
//! point). At each sample the segment from the sample towards the eye (perspective: to the eye
//! position; orthographic: along the viewing direction until it leaves the mesh's bounding box)
//! is tested against the surface. Where consecutive samples disagree, the change is placed by
//! bisection along the chain and the chain is cut there.
//!
//! # Self-occlusion at contours
//!
//! A contour point lies where the surface turns away from the eye: the ray starts on the
//! surface and runs tangent to it. On a triangle mesh the contour is found from interpolated
//! vertex normals, not from the flat faces, so it can lie on faces that face away, a fraction of
//! a pixel behind the mesh's own silhouette, and the ray then runs inside the mesh for a few
//! edge lengths before it leaves. What keeps such points visible:
//!
//! 1. the faces sharing a vertex with the sample's own face (its face and the one-ring around
//!    it) never count as occluders of that sample;
//! 2. the ray starts [`VisibilityOptions::epsilon`] pixels' worth of object-space length (at the
//!    sample's depth; 0.5 px by default) towards the eye, or, if larger,
//!    [`VisibilityOptions::edge_factor`] times the longest edge of the sample's face (off by
//!    default). A length in pixels rather than a fraction of the bounding radius keeps the
//!    tolerance the same on screen whatever the mesh's size and the camera's distance;
//! 3. hits near the start are self-hits, with "near" scaled by the occluder's slope, as the
//!    depth buffer's bias is: a crossing counts only if its distance from the sample exceeds
//!    [`VisibilityOptions::slope_bias`] pixels' worth of the crossed triangle's own depth change
//!    (so faces the ray grazes near the start are ignored, faces it meets head-on are not);
//! 4. a sample hidden on its own line of sight is visible if the line of sight from a point
//!    [`VisibilityOptions::lateral`] pixels beside it in the image (four directions) is clear,
//!    like the depth buffer's test of the four pixel centres nearest to a point;
//! 5. crossings within [`END_TOLERANCE`](crate::spatial::bvh::END_TOLERANCE) of either end of the ray
//!    are ignored.
//!
//! With the defaults the visible length agrees with the depth-buffer method
//! ([`super::depth_visibility`], [`crate::raster::split_visibility`] at its default bias) to within 0.2% on the Stanford
//! bunny, Igea and the Stanford dragon from rtsc's default view at 1440 x 900. Without (4),
//! contours come out 1-6% shorter than by the depth buffer: exactly those points a fraction of
//! a pixel behind the mesh's silhouette.

use super::{Chain, Stroke};
use crate::lines::Segment;
use crate::raster::{NEAR_DEPTH, SurfaceRef};
use crate::spatial::bvh::{Bvh, Hit, RecentHits};
use crate::view::camera::{Camera, Projection, Projector};
use glam::Vec3;
use rayon::prelude::*;
use std::cell::RefCell;

/// Default [`VisibilityOptions::epsilon`], pixels.
pub const DEFAULT_EPSILON_PX: f32 = 0.5;
/// Default [`VisibilityOptions::edge_factor`].
pub const DEFAULT_EDGE_FACTOR: f32 = 0.0;
/// Default [`VisibilityOptions::slope_bias`], pixels (that of the depth-buffer method,
/// [`crate::raster::DEFAULT_DEPTH_BIAS`]).
pub const DEFAULT_SLOPE_BIAS: f32 = crate::raster::DEFAULT_DEPTH_BIAS;
/// Default [`VisibilityOptions::lateral`], pixels.
pub const DEFAULT_LATERAL_PX: f32 = 0.75;
/// Relative depth term of the tolerance (like the depth buffer's `units` term).
const BIAS_UNITS_REL: f32 = 1e-4;
/// Largest occluder depth slope (depth change per unit lateral move) the tolerance uses.
const MAX_SLOPE: f32 = 1e4;
/// Most samples taken along one chain segment, whatever its projected length.
const MAX_SAMPLES: f32 = 16384.0;

/// How [`strokes`] decides visibility.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VisibilityOptions {
    /// Count the occluding surface layers of hidden strokes (quantitative invisibility, as in
    /// Freestyle): a stroke's [`Stroke::qi`] is then the number of triangles its line of sight
    /// crosses (the fewest over the lines of sight [`lateral`](Self::lateral) tries), and
    /// hidden strokes are also cut where that number changes. Without it, rays stop at the
    /// first occluder and every hidden stroke has `qi` 1.
    pub qi: bool,
    /// Self-occlusion offset, in pixels: each ray starts at least this many pixels' worth of
    /// object-space length (the length one pixel spans at the sample's depth) from the sample,
    /// towards the eye. Default [`DEFAULT_EPSILON_PX`].
    pub epsilon: f32,
    /// Self-occlusion offset relative to the mesh: each ray starts at least this many times the
    /// longest edge of the sample's own face from the sample (0 to use only `epsilon`).
    /// Default [`DEFAULT_EDGE_FACTOR`].
    pub edge_factor: f32,
    /// Slope-scaled tolerance, pixels (the analogue of the depth buffer's bias,
    /// [`crate::raster::DrawOptions::depth_bias`]): a crossing at distance `d` (object units)
    /// from the sample, on a triangle at angle θ to the ray, counts only if
    /// `d > slope_bias * (px tan θ + 1e-4 z)`, with `px` the object-space length of a pixel and
    /// `z` the depth at the sample. Default [`DEFAULT_SLOPE_BIAS`].
    pub slope_bias: f32,
    /// Lateral tolerance, pixels: a sample hidden on its own line of sight still counts as
    /// visible (or as hidden by fewer layers) if a line of sight from a point this many pixels
    /// beside it in the image plane (right, left, up or down, at the same depth) is clear.
    /// Contour points found from interpolated normals can sit a fraction of a pixel behind the
    /// mesh's own silhouette; this keeps them, like the depth buffer's test of the four pixel
    /// centres nearest to a point. Default [`DEFAULT_LATERAL_PX`]; 0 disables it.
    pub lateral: f32,
    /// Sample spacing along the projected chains, pixels (default 1; at least 1e-3).
    pub spacing: f32,
    /// Bisection steps placing each cut between two samples (default 5, i.e. 1/32 of the
    /// spacing).
    pub bisect_steps: u32,
}

impl Default for VisibilityOptions {
    fn default() -> Self {
        VisibilityOptions {
            qi: false,
            epsilon: DEFAULT_EPSILON_PX,
            edge_factor: DEFAULT_EDGE_FACTOR,
            slope_bias: DEFAULT_SLOPE_BIAS,
            lateral: DEFAULT_LATERAL_PX,
            spacing: 1.0,
            bisect_steps: 5,
        }
    }
}

/// Turns each segment into an open two-point chain of the same kind, face and alphas, with
/// `id` its index in `segs`: for drawing or testing without chaining.
pub fn segment_chains(segs: &[Segment]) -> Vec<Chain> {
    segs.iter()
        .enumerate()
        .map(|(i, s)| Chain {
            kind: s.kind,
            id: i as u64,
            closed: false,
            points: s.p.to_vec(),
            alpha: s.alpha.to_vec(),
            faces: vec![s.face],
        })
        .collect()
}

/// What a sample sees.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum State {
    /// Nearer than [`NEAR_DEPTH`] (or behind the eye) or not finite: not drawn.
    Dropped,
    /// Hidden behind this many layers (0 = visible).
    Layers(u32),
}

/// Everything a ray cast needs, shared by all chains.
struct Caster<'a> {
    surf: &'a SurfaceRef<'a>,
    bvh: &'a Bvh,
    proj: Projector,
    /// Perspective: the eye; orthographic: `None`.
    eye: Option<Vec3>,
    /// Unit vector towards the viewer (orthographic).
    towards: Vec3,
    /// The camera's right and up unit vectors, object space.
    right: Vec3,
    up: Vec3,
    /// Object-space length of one pixel at depth 1 (perspective) or anywhere (orthographic).
    pixel: f32,
    /// Centre and radius of a sphere holding the mesh's bounding box.
    center: Vec3,
    radius: f32,
    max: u32,
    opts: VisibilityOptions,
}

impl Caster<'_> {
    /// Longest edge of face `f`, or 0 if `f` is not a face.
    fn longest_edge(&self, f: u32) -> f32 {
        let Some(face) = self.surf.faces.get(f as usize) else {
            return 0.0;
        };
        let p = |k: usize| self.surf.positions.get(face[k] as usize).copied();
        match (p(0), p(1), p(2)) {
            (Some(a), Some(b), Some(c)) => a.distance(b).max(b.distance(c)).max(c.distance(a)),
            _ => 0.0,
        }
    }

    /// State of object-space point `p` on face `face` (whose longest edge is `h`); `recent`
    /// holds the occluders of the samples before on the same chain.
    fn state(&self, p: Vec3, face: u32, h: f32, recent: &RefCell<RecentHits>) -> State {
        let depth = self.proj.to_eye(p).z;
        if !(p.is_finite() && depth.is_finite()) || (self.eye.is_some() && depth < NEAR_DEPTH) {
            return State::Dropped;
        }
        let px = match self.eye {
            Some(_) => self.pixel * depth,
            None => self.pixel,
        };
        let off = (self.opts.epsilon * px)
            .max(self.opts.edge_factor * h)
            .max(0.0);
        let own = self.surf.faces.get(face as usize).copied();
        let mut layers = self.cast(p, own, face, px, off, depth, recent);
        let lateral = self.opts.lateral * px;
        if layers > 0 && lateral > 0.0 {
            for d in [self.right, -self.right, self.up, -self.up] {
                let moved = p + d * lateral;
                layers = layers.min(self.cast(moved, own, face, px, off, depth, recent));
                if layers == 0 {
                    break;
                }
            }
        }
        State::Layers(layers)
    }

    /// Occluders between `p` and the eye (see [`Caster::state`]), counted up to `self.max`.
    #[allow(clippy::too_many_arguments)]
    fn cast(
        &self,
        p: Vec3,
        own: Option<[u32; 3]>,
        face: u32,
        px: f32,
        off: f32,
        depth: f32,
        recent: &RefCell<RecentHits>,
    ) -> u32 {
        let (from, to) = match self.eye {
            Some(eye) => {
                let d = eye - p;
                let len = d.length();
                if off >= len || len == 0.0 {
                    return 0;
                }
                (p + d * (off / len), eye)
            }
            None => {
                let far = (p - self.center).length() + 2.0 * self.radius + off;
                (p + self.towards * off, p + self.towards * far)
            }
        };
        let faces = self.surf.faces;
        let pos = self.surf.positions;
        let ray_len = from.distance(to);
        let dir = (to - from) / ray_len;
        let bias = self.opts.slope_bias.max(0.0);
        let units = bias * BIAS_UNITS_REL * depth.abs();
        let counts = |h: Hit| -> bool {
            let Some(g) = faces.get(h.face as usize) else {
                return true;
            };
            if let Some(o) = own
                && (h.face == face || g.iter().any(|v| o.contains(v)))
            {
                return false;
            }
            if bias == 0.0 {
                return true;
            }
            let (Some(a), Some(b), Some(c)) = (
                pos.get(g[0] as usize),
                pos.get(g[1] as usize),
                pos.get(g[2] as usize),
            ) else {
                return true;
            };
            // The occluder's depth change per unit lateral move, tan of its angle to the ray,
            // capped for edge-on triangles.
            let n = (*b - *a).cross(*c - *a);
            let nl = n.length();
            let cos = (n.dot(dir).abs() / nl).min(1.0);
            let sin = (1.0 - cos * cos).max(0.0).sqrt();
            let slope = if nl > 0.0 && sin < MAX_SLOPE * cos {
                sin / cos
            } else {
                MAX_SLOPE
            };
            let dist = off + h.t * ray_len;
            dist > bias * px * slope + units
        };
        if self.max == 1 {
            // Whether any crossing counts: the chain's recent occluders are tried first.
            return self
                .bvh
                .hits_any(from, to, counts, &mut recent.borrow_mut()) as u32;
        }
        self.bvh.count_hits(from, to, counts, self.max)
    }
}

/// One run of a chain with a single state, image space.
struct Run {
    state: State,
    points: Vec<Vec3>,
    alpha: Vec<f32>,
}

/// Cuts `chains` (object space) into strokes (image space: x, y in pixels, z the depth along
/// the view axis in object units) that are each wholly visible or wholly hidden, by ray casting
/// against `bvh`, which must have been built from `surf`'s positions and faces.
///
/// Strokes come out chain by chain in input order, each chain's strokes in the chain's point
/// order, and inherit the chain's kind and id. A stroke's points are the projected chain points
/// it spans plus the cut points at its ends; alpha is interpolated linearly along the chain at
/// cuts. A closed chain that is not cut stays one closed stroke; a cut closed chain gives open
/// strokes, with the run through its first point joined to the run through its last. Parts
/// nearer than [`NEAR_DEPTH`] to a perspective eye (and chains with fewer than two points) give
/// no stroke. Runs in parallel over chains on the rayon pool; the result does not depend on the
/// number of threads. See the module docs for how self-occlusion is avoided.
pub fn strokes(
    chains: &[Chain],
    surf: &SurfaceRef,
    bvh: &Bvh,
    camera: &Camera,
    opts: &VisibilityOptions,
) -> Vec<Stroke> {
    let proj = camera.projector();
    let (right, up, forward) = camera.basis();
    let h = camera.height.max(1) as f32;
    let (eye, pixel) = match camera.projection {
        Projection::Perspective { fov_y_deg } => {
            let t = (0.5 * fov_y_deg.clamp(1e-3, 179.0).to_radians()).tan();
            (Some(camera.eye), 2.0 * t / h)
        }
        Projection::Orthographic { height } => (None, height.max(f32::MIN_POSITIVE) / h),
    };
    let (center, radius) = match bvh.bounds() {
        Some((lo, hi)) => ((lo + hi) * 0.5, (hi - lo).length() * 0.5),
        None => (Vec3::ZERO, 0.0),
    };
    let mut opts = *opts;
    opts.spacing = if opts.spacing >= 1e-3 {
        opts.spacing
    } else {
        1e-3
    };
    let caster = Caster {
        surf,
        bvh,
        proj,
        eye,
        towards: -forward,
        right,
        up,
        pixel,
        center,
        radius,
        max: if opts.qi { u32::MAX } else { 1 },
        opts,
    };
    let parts: Vec<Vec<Stroke>> = chains
        .par_iter()
        .with_min_len(16)
        .map(|c| chain_strokes(c, &caster))
        .collect();
    let mut out = Vec::with_capacity(parts.iter().map(Vec::len).sum());
    for p in parts {
        out.extend(p);
    }
    out
}

fn chain_strokes(c: &Chain, k: &Caster) -> Vec<Stroke> {
    let m = c.points.len();
    if m < 2 {
        return Vec::new();
    }
    let nseg = if c.closed { m } else { m - 1 };
    let face = |i: usize| c.faces.get(i).copied().unwrap_or(u32::MAX);
    let alpha = |i: usize| c.alpha.get(i).copied().unwrap_or(1.0);
    let heights: Vec<f32> = if k.opts.edge_factor > 0.0 {
        (0..nseg).map(|i| k.longest_edge(face(i))).collect()
    } else {
        vec![0.0; nseg]
    };
    let proj = &k.proj;
    let recent = RefCell::new(RecentHits::default());
    let st = |i: usize, t: f32| {
        let (a, b) = (c.points[i], c.points[(i + 1) % m]);
        k.state(a.lerp(b, t), face(i), heights[i], &recent)
    };
    let state0 = st(0, 0.0);
    let mut runs: Vec<Run> = Vec::new();
    let mut cur = Run {
        state: state0,
        points: vec![proj.project(c.points[0])],
        alpha: vec![alpha(0)],
    };
    for i in 0..nseg {
        let j = (i + 1) % m;
        let (a, b) = (c.points[i], c.points[j]);
        let (aa, ab) = (alpha(i), alpha(j));
        let n = samples(proj, a, b, k.opts.spacing);
        let mut prev_t = 0.0f32;
        for s in 1..=n {
            let t = s as f32 / n as f32;
            let state = if s < n {
                st(i, t)
            } else if c.closed && j == 0 {
                state0
            } else if j < nseg {
                st(j, 0.0)
            } else {
                st(i, 1.0)
            };
            if state != cur.state {
                let tc = cut(&|t| st(i, t), proj, a, b, prev_t, t, cur.state, state, k);
                let p = proj.project(a.lerp(b, tc));
                let al = aa + (ab - aa) * tc;
                cur.points.push(p);
                cur.alpha.push(al);
                let done = std::mem::replace(
                    &mut cur,
                    Run {
                        state,
                        points: vec![p],
                        alpha: vec![al],
                    },
                );
                runs.push(done);
            }
            prev_t = t;
        }
        cur.points.push(proj.project(b));
        cur.alpha.push(ab);
    }
    runs.push(cur);

    let stroke = |r: Run, closed: bool| -> Option<Stroke> {
        let State::Layers(qi) = r.state else {
            return None;
        };
        Some(Stroke {
            kind: c.kind,
            chain: c.id,
            visible: qi == 0,
            qi,
            closed,
            points: r.points,
            alpha: r.alpha,
        })
    };
    if c.closed && runs.len() == 1 {
        let mut r = runs.pop().expect("one run");
        // Drop the repeated first point.
        r.points.pop();
        r.alpha.pop();
        return stroke(r, true).into_iter().collect();
    }
    if c.closed {
        // The last run ends at point 0, where the first begins: join them.
        let last = runs.pop().expect("runs");
        let first = &mut runs[0];
        let mut points = last.points;
        let mut al = last.alpha;
        points.extend_from_slice(&first.points[1..]);
        al.extend_from_slice(&first.alpha[1..]);
        first.points = points;
        first.alpha = al;
    }
    runs.into_iter().filter_map(|r| stroke(r, false)).collect()
}

/// Number of sample intervals on the segment a → b: about one per `spacing` pixels of its
/// projected length (of the part in front of the near depth), at least 1.
fn samples(proj: &Projector, a: Vec3, b: Vec3, spacing: f32) -> u32 {
    let (za, zb) = (proj.to_eye(a).z, proj.to_eye(b).z);
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    if proj.is_perspective() {
        if za < NEAR_DEPTH && zb < NEAR_DEPTH {
            return 1;
        }
        if za < NEAR_DEPTH {
            t0 = (NEAR_DEPTH - za) / (zb - za);
        } else if zb < NEAR_DEPTH {
            t1 = (NEAR_DEPTH - za) / (zb - za);
        }
    }
    let (pa, pb) = (proj.project(a.lerp(b, t0)), proj.project(a.lerp(b, t1)));
    let len = pa.truncate().distance(pb.truncate()) / spacing;
    let span = (t1 - t0).max(1e-6);
    let n = (len / span).ceil();
    if n.is_finite() {
        n.clamp(1.0, MAX_SAMPLES) as u32
    } else {
        1
    }
}

/// Parameter of the cut between `lo` (state `s_lo`) and `hi` (state `s_hi`) on segment a → b:
/// the near-depth crossing where one side is dropped, else found by bisection.
#[allow(clippy::too_many_arguments)]
fn cut(
    st: &dyn Fn(f32) -> State,
    proj: &Projector,
    a: Vec3,
    b: Vec3,
    lo: f32,
    hi: f32,
    s_lo: State,
    s_hi: State,
    k: &Caster,
) -> f32 {
    if s_lo == State::Dropped || s_hi == State::Dropped {
        let (za, zb) = (proj.to_eye(a).z, proj.to_eye(b).z);
        let t = (NEAR_DEPTH - za) / (zb - za);
        return if t.is_finite() {
            t.clamp(lo, hi)
        } else if s_lo == State::Dropped {
            hi
        } else {
            lo
        };
    }
    let (mut lo, mut hi) = (lo, hi);
    for _ in 0..k.opts.bisect_steps {
        let mid = 0.5 * (lo + hi);
        if st(mid) == s_lo {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}
