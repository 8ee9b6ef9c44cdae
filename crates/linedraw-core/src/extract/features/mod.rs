//! The curvature-based line types beyond contours and suggestive contours, after rtsc:
//! ridges and valleys ([`ridges`]), apparent ridges ([`apparent`]), principal and suggestive
//! highlights ([`highlights`]), and the lines that are zero sets or levels of one per-vertex
//! scalar: K = 0, H = 0, DwKr = threshold, isophotes and topographic lines ([`isolines`]).
//!
//! Every type is extracted per face, like the contours, by [`Extractor`](crate::Extractor);
//! the per-view quantities that only these types need ([`FeatureFields`]) are computed only
//! when one of them is selected, so the default drawing does no extra work.
//!
//! Two shapes of per-face rule are shared by the families:
//! * the zero set of a per-vertex scalar, optionally cut by a test num/den ≥ 0 and faded
//!   (`isoline`, rtsc's `draw_face_isoline`), and
//! * the extremum of a scalar along a direction field, found where a vector field flips along
//!   the face's edges, thresholded and faded on a second scalar (`RidgeSegments`, rtsc's
//!   `draw_segment_ridge` and `draw_segment_app_ridge`).

pub mod apparent;
pub mod highlights;
pub mod isolines;
pub mod ridges;

use crate::extract::crossing::{ROTATE, crossing, emit, lone_corner, piece};
use crate::lines::{LineSet, LineType, NO_EDGE, Segment};
use crate::params::ExtractThresholds;
pub use crate::params::FeatureParams;
use crate::prepare::Surface;
use crate::view::ViewFields;
use crate::view::camera::Viewpoint;
use glam::Vec3;
use rayon::prelude::*;

/// Vertices per parallel work item of the per-view passes (fixed: results never depend on
/// the thread count).
const CHUNK: usize = 2048;

/// The line types of this module.
pub const FEATURE_TYPES: LineSet = LineSet::EMPTY
    .with(LineType::Ridge)
    .with(LineType::Valley)
    .with(LineType::ApparentRidge)
    .with(LineType::HighlightRidge)
    .with(LineType::HighlightValley)
    .with(LineType::SuggestiveHighlight)
    .with(LineType::K0)
    .with(LineType::H0)
    .with(LineType::Dwkr)
    .with(LineType::Isophote)
    .with(LineType::Topo);

/// True if `lines` holds any type of this module.
pub const fn any_feature(lines: LineSet) -> bool {
    lines.bits() & FEATURE_TYPES.bits() != 0
}

/// The most segments one face can carry for the types of this module in `lines` (three for
/// the ridge-like types that can meet at a face's centroid, two pieces of a suggestive
/// highlight, one a level for the others).
pub fn max_segments_per_face(lines: LineSet, params: &FeatureParams) -> u64 {
    let per = |k: LineType| -> u64 {
        match k {
            LineType::Ridge | LineType::Valley | LineType::ApparentRidge => 3,
            LineType::SuggestiveHighlight => 2,
            LineType::Isophote => (2 * params.niso as u64).saturating_sub(1),
            LineType::Topo => params.ntopo as u64,
            _ => 1,
        }
    };
    lines
        .iter()
        .filter(|&k| FEATURE_TYPES.contains(k))
        .map(per)
        .sum()
}

/// Unit view vector at `p` exactly as the per-view kernel computes it (c - p scaled by
/// 1 / |c - p|, as rtsc does), or the constant direction.
#[inline(always)]
pub(crate) fn view_vector(vp: Viewpoint, p: Vec3) -> Vec3 {
    match vp {
        Viewpoint::Eye(c) => {
            let v = c - p;
            v * (1.0 / v.length())
        }
        Viewpoint::Direction(d) => d,
    }
}

/// The per-view, per-vertex quantities of the curvature lines, each computed only when a type
/// that needs it is selected. Buffers are kept between frames (they grow, never shrink).
#[derive(Clone, Debug, Default)]
pub struct FeatureFields {
    /// Apparent ridges: rtsc's q1, the largest eigenvalue of QᵀQ (Q the view-dependent
    /// curvature operator): the square of the largest view-dependent curvature (1 / object
    /// units²).
    pub q1: Vec<f32>,
    /// Apparent ridges: t1, its unit direction, object space.
    pub t1: Vec<Vec3>,
    /// Apparent ridges: D_t1 q1, q1's derivative along t1 in the image plane (1 / object
    /// units³).
    pub dt1q1: Vec<f32>,
    /// Suggestive highlights: rtsc's `shtest_num` = -sinθ·DwKr - sh_thresh/fs² · n·v (its
    /// denominator is n·v).
    pub shtest: Vec<f32>,
    /// Isophotes: n·l.
    pub ndotl: Vec<f32>,
    /// Topographic lines: rtsc's scaled depth ((p - centre)·axis) · ntopo / 2r + ntopo / 2 -
    /// topo_offset, whose zeros after subtracting 0, 1, 2, ... are the levels.
    pub depth: Vec<f32>,
}

/// Fills `out[i] = f(i)` for every vertex, in parallel in fixed chunks.
fn fill<T: Copy + Default + Send>(out: &mut Vec<T>, n: usize, f: impl Fn(usize) -> T + Sync) {
    out.resize(n, T::default());
    out.par_chunks_mut(CHUNK).enumerate().for_each(|(k, c)| {
        for (j, o) in c.iter_mut().enumerate() {
            *o = f(k * CHUNK + j);
        }
    });
}

impl FeatureFields {
    /// Computes what the types in `lines` need, for the view `fields` were computed for, with
    /// the extraction's object-space thresholds `t`.
    pub fn compute(
        &mut self,
        surf: &Surface,
        fields: &ViewFields,
        lines: LineSet,
        params: &FeatureParams,
        t: &ExtractThresholds,
    ) {
        let nv = surf.vertex_count();
        let view = fields.view();
        let vp = view.viewpoint;
        if lines.contains(LineType::ApparentRidge) {
            apparent::compute(self, surf, fields, vp);
        }
        if lines.contains(LineType::SuggestiveHighlight) {
            let shthresh = t.sh;
            fill(&mut self.shtest, nv, |i| {
                highlights::shtest(surf, i, vp, shthresh)
            });
        }
        if lines.contains(LineType::Isophote) {
            let l = view.light;
            fill(&mut self.ndotl, nv, |i| surf.view_inputs().normal(i).dot(l));
        }
        if lines.contains(LineType::Topo) {
            let axis = view.axis;
            let (scale, offset) = isolines::topo_scale(surf, params);
            let c = surf.bsphere().center;
            fill(&mut self.depth, nv, |i| {
                (surf.positions()[i] - c).dot(axis) * scale + offset
            });
        }
    }
}

/// What the per-face rules of this module read, for one extraction.
pub(crate) struct FeatureContext<'a> {
    pub surf: &'a Surface,
    /// The view fields: `[ndotv, kr, sctest_num, td_test]` per vertex.
    pub vals: &'a [[f32; 4]],
    pub ff: &'a FeatureFields,
    pub vp: Viewpoint,
    pub lines: LineSet,
    /// Thresholds in object units: rv / fs, ar / fs², ph / fs².
    pub rv: f32,
    pub ar: f32,
    pub ph: f32,
    /// Suggestive-highlight fade / fs² (0: no fade).
    pub sh_fade: f32,
    /// rtsc's `draw_faded` for the thresholded lines (ridges, apparent ridges, highlights).
    pub faded: bool,
    pub niso: u32,
    pub ntopo: u32,
}

impl<'a> FeatureContext<'a> {
    /// The context for extracting `lines` of `surf` with the view fields `fields`.
    pub fn new(
        surf: &'a Surface,
        fields: &'a ViewFields,
        ff: &'a FeatureFields,
        lines: LineSet,
        params: &FeatureParams,
        t: &ExtractThresholds,
    ) -> Self {
        FeatureContext {
            surf,
            vals: &fields.values,
            ff,
            vp: fields.view().viewpoint,
            lines,
            rv: t.rv,
            ar: t.ar,
            ph: t.ph,
            sh_fade: t.fade,
            faded: t.fade > 0.0,
            niso: params.niso,
            ntopo: params.ntopo,
        }
    }

    /// The corner vertex ids of face `f`.
    #[inline(always)]
    pub fn corners(&self, f: usize) -> [usize; 3] {
        let t = self.surf.faces()[f];
        [t[0] as usize, t[1] as usize, t[2] as usize]
    }

    /// n·v at the corners.
    #[inline(always)]
    pub fn ndotv(&self, v: [usize; 3]) -> [f32; 3] {
        v.map(|i| self.vals[i][0])
    }

    /// Appends the segments of every selected type of this module on face `f`, in type-id
    /// order.
    pub fn face(&self, f: usize, out: &mut Vec<Segment>) {
        let l = self.lines;
        if l.contains(LineType::Ridge) {
            ridges::face(self, f, true, out);
        }
        if l.contains(LineType::Valley) {
            ridges::face(self, f, false, out);
        }
        if l.contains(LineType::ApparentRidge) {
            apparent::face(self, f, out);
        }
        if l.contains(LineType::HighlightRidge) {
            highlights::principal_face(self, f, true, out);
        }
        if l.contains(LineType::HighlightValley) {
            highlights::principal_face(self, f, false, out);
        }
        if l.contains(LineType::SuggestiveHighlight) {
            highlights::suggestive_face(self, f, out);
        }
        if l.contains(LineType::K0) || l.contains(LineType::H0) || l.contains(LineType::Dwkr) {
            isolines::misc_face(self, f, out);
        }
        if l.contains(LineType::Isophote) {
            isolines::isophote_face(self, f, out);
        }
        if l.contains(LineType::Topo) {
            isolines::topo_face(self, f, out);
        }
    }
}

/// rtsc's back-face culling: true if n·v ≤ 0 at every corner.
#[inline(always)]
pub(crate) fn back_facing(ndotv: [f32; 3]) -> bool {
    ndotv[0] <= 0.0 && ndotv[1] <= 0.0 && ndotv[2] <= 0.0
}

/// The zero set of a per-vertex scalar on one face (rtsc's `draw_face_isoline`): `val` at the
/// corners of face `f`; with `test = Some((num, den))` the segment is kept where num / den ≥ 0
/// (rtsc's quick rejections first, then the cut of `draw_face_isoline2`) and faded by
/// alpha = num / (den · fade + num); without a test it is drawn whole at full opacity.
/// Back-face culling is the caller's.
#[inline]
pub(crate) fn isoline(
    surf: &Surface,
    f: usize,
    kind: LineType,
    val: [f32; 3],
    test: Option<([f32; 3], [f32; 3])>,
    fade: f32,
    out: &mut Vec<Segment>,
) {
    match test {
        None => {
            if let Some(r) = lone_corner(val) {
                let x = crossing(surf, f, r, val, [1.0; 3], None);
                out.push(piece(kind, &x, 0.0, 1.0, 0.0));
            }
        }
        Some((num, den)) => {
            let all = |p: fn(f32, f32) -> bool| (0..3).all(|i| p(num[i], den[i]));
            if all(|n, d| n <= 0.0 && d >= 0.0) || all(|n, d| n >= 0.0 && d <= 0.0) {
                return;
            }
            if let Some(r) = lone_corner(val) {
                let x = crossing(surf, f, r, val, num, Some(den));
                emit(kind, &x, fade, out);
            }
        }
    }
}

/// The mesh edge of face `f`'s side between its corners `a` and `b` (slots 0..3).
#[inline(always)]
pub(crate) fn side_edge(surf: &Surface, f: usize, a: usize, b: usize) -> u32 {
    let fe = surf.topology().face_edges[f];
    // Side j joins corners j and j + 1.
    if b == (a + 1) % 3 { fe[a] } else { fe[b] }
}

/// The ridge-like lines of one face (ridges, valleys, apparent ridges, principal highlights):
/// rtsc's `draw_segment_ridge` / `draw_segment_app_ridge` on the corners of face `f`.
pub(crate) struct RidgeSegments<'s> {
    pub surf: &'s Surface,
    pub f: usize,
    pub kind: LineType,
    /// The field whose sign flip locates the line along each edge ("emax"), per corner.
    pub e: [f32; 3],
    /// The strength that is thresholded and faded ("kmax"), per corner.
    pub k: [f32; 3],
    /// Threshold on the interpolated |k| (object units of k).
    pub thresh: f32,
    /// rtsc's `draw_faded`: alpha = (k - thresh) / k at each end, else 1.
    pub faded: bool,
    /// Apparent ridges' test (Judd et al., fig. 6): the oriented directions, per corner; the
    /// segment is kept only if they point towards it.
    pub tmax: Option<[Vec3; 3]>,
}

impl RidgeSegments<'_> {
    /// Emits the segments for the edge flags `z = [z01, z12, z20]` (true where the line
    /// crosses that side), at least two of which are set: one segment between the two flagged
    /// sides, or with `to_center` and all three flagged, three segments to the face's centroid.
    pub fn emit(&self, z: [bool; 3], to_center: bool, out: &mut Vec<Segment>) {
        // rtsc's cases: the unflagged side decides which corner the segment runs around.
        if !z[0] {
            self.segment(ROTATE[1], false, out);
        } else if !z[1] {
            self.segment(ROTATE[2], false, out);
        } else if !z[2] {
            self.segment(ROTATE[0], false, out);
        } else if to_center {
            self.segment(ROTATE[1], true, out);
            self.segment(ROTATE[2], true, out);
            self.segment(ROTATE[0], true, out);
        }
    }

    /// One segment from side (c0, c1) to side (c1, c2), or to the centroid; corner slots.
    fn segment(&self, [c0, c1, c2]: [usize; 3], to_center: bool, out: &mut Vec<Segment>) {
        let t = self.surf.faces()[self.f];
        let pos = |c: usize| self.surf.positions()[t[c] as usize];
        let (p0, p1, p2) = (pos(c0), pos(c1), pos(c2));
        let (e, k) = (self.e, self.k);
        let w10 = e[c0].abs() / (e[c0].abs() + e[c1].abs());
        let w01 = 1.0 - w10;
        let p01 = w01 * p0 + w10 * p1;
        let mut k01 = (w01 * k[c0] + w10 * k[c1]).abs();
        let (p12, mut k12, edge12) = if to_center {
            (
                (p0 + p1 + p2) / 3.0,
                (k[c0] + k[c1] + k[c2]).abs() / 3.0,
                NO_EDGE,
            )
        } else {
            let w21 = e[c1].abs() / (e[c1].abs() + e[c2].abs());
            let w12 = 1.0 - w21;
            (
                w12 * p1 + w21 * p2,
                (w12 * k[c1] + w21 * k[c2]).abs(),
                side_edge(self.surf, self.f, c1, c2),
            )
        };
        k01 -= self.thresh;
        if k01 < 0.0 {
            k01 = 0.0;
        }
        k12 -= self.thresh;
        if k12 < 0.0 {
            k12 = 0.0;
        }
        if k01 == 0.0 && k12 == 0.0 {
            return;
        }
        if let Some(tm) = self.tmax {
            // The face normal (trimesh2's trinorm) crossed with the segment.
            let n = 0.5 * (p1 - p0).cross(p2 - p0);
            let perp = n.cross(p01 - p12);
            if tm[c0].dot(perp) <= 0.0 || tm[c1].dot(perp) >= 0.0 || tm[c2].dot(perp) <= 0.0 {
                return;
            }
        }
        // Where e vanishes at both corners of a side, rtsc's point is undefined (0/0): skip.
        if !(p01.is_finite() && p12.is_finite()) {
            return;
        }
        let alpha = |k: f32| {
            if self.faded {
                let a = k / (k + self.thresh);
                if a.is_nan() { 0.0 } else { a.clamp(0.0, 1.0) }
            } else {
                1.0
            }
        };
        out.push(Segment {
            kind: self.kind,
            face: self.f as u32,
            p: [p01, p12],
            edge: [side_edge(self.surf, self.f, c0, c1), edge12],
            alpha: [alpha(k01), alpha(k12)],
        });
    }
}

/// Number of set flags.
#[inline(always)]
pub(crate) fn count(z: [bool; 3]) -> u32 {
    z[0] as u32 + z[1] as u32 + z[2] as u32
}
