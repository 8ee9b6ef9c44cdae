//! Per-triangle line extraction (DESIGN.md, "Extraction"; the paper's geometry shader): every
//! face is examined on its own, in parallel, and emits zero, one or two segments per line type.
//!
//! The zero crossing of a field f on the edge (a, b) lies at t = f(a) / (f(a) - f(b)) from a.
//! A face carries a line of f when f is strictly positive at one corner and strictly negative
//! at another; the lone corner is chosen as rtsc's `draw_face_isoline` chooses it. Along the
//! segment the test fields are interpolated as rtsc's `draw_face_isoline2` does, so that a
//! segment can be cut partway where the test changes sign.

use crate::lines::{LineType, NO_EDGE, Segment};
use crate::surface::Surface;
use crate::view::ViewFields;
use crate::view::sign::{KR_NEG, KR_POS, NDOTV_NEG, NDOTV_POS, SCTEST_POS};
use glam::Vec3;
use rayon::prelude::*;

/// Faces per parallel work item. Fixed, so the output order never depends on thread count.
const CHUNK: usize = 2048;

/// Which lines to extract and the controls of the suggestive contours.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExtractParams {
    /// Occluding contours (zeros of n·v where κr ≥ 0).
    pub contours: bool,
    /// Suggestive contours (zeros of κr where the sctest passes, front-facing faces).
    pub suggestive: bool,
    /// Mesh boundaries (edges with one face).
    pub boundaries: bool,
    /// rtsc's suggestive-contour fade, dimensionless: alpha = num / (den · fade/fs² + num);
    /// rtsc's default 0.03; 0 draws every kept point at full opacity.
    pub fade: f32,
    /// The paper's θc (eq. 3), degrees: keep suggestive contours only where the angle between
    /// n and v exceeds it; 0 disables.
    pub theta_c_deg: f32,
}

impl Default for ExtractParams {
    fn default() -> Self {
        ExtractParams {
            contours: true,
            suggestive: true,
            boundaries: true,
            fade: 0.03,
            theta_c_deg: 0.0,
        }
    }
}

/// Extracts segments into per-chunk buffers that are kept between frames (no allocation once
/// they have grown to the view's needs).
#[derive(Clone, Debug, Default)]
pub struct Extractor {
    chunks: Vec<Chunk>,
}

impl Extractor {
    /// An empty extractor.
    pub fn new() -> Self {
        Self::default()
    }

    /// Extracts the lines of `surf` for the view whose `fields` were computed last.
    pub fn extract(&mut self, surf: &Surface, fields: &ViewFields, params: &ExtractParams) {
        let nchunks = surf.faces.len().div_ceil(CHUNK);
        self.chunks.resize_with(nchunks, Chunk::default);
        let fs2 = fields.feature_size * fields.feature_size;
        let fade = if params.fade > 0.0 {
            params.fade / fs2
        } else {
            0.0
        };
        let cos_theta_c = params.theta_c_deg.to_radians().cos();
        let ctx = FaceContext {
            surf,
            vals: &fields.values,
            signs: &fields.signs,
            params,
            fade,
            theta_c: (params.theta_c_deg > 0.0).then_some(cos_theta_c),
            // The t_d test (eq. 5) applies when the fields were computed with a t_d.
            td: fields.params.td > 0.0,
        };
        self.chunks
            .par_iter_mut()
            .enumerate()
            .for_each(|(k, chunk)| {
                let end = ((k + 1) * CHUNK).min(surf.faces.len());
                ctx.chunk(k * CHUNK..end, chunk);
            });
    }

    /// Number of segments of the last extraction.
    pub fn len(&self) -> usize {
        self.chunks.iter().map(|c| c.segs.len()).sum()
    }

    /// True if the last extraction found nothing.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The segments of the last extraction, in face order.
    pub fn segments(&self) -> impl Iterator<Item = &Segment> + '_ {
        self.chunks.iter().flat_map(|c| &c.segs)
    }

    /// Appends the segments of the last extraction to `out`.
    pub fn collect_into(&self, out: &mut Vec<Segment>) {
        out.reserve(self.len());
        for c in &self.chunks {
            out.extend_from_slice(&c.segs);
        }
    }
}

/// The reusable buffers of one chunk of faces.
#[derive(Clone, Debug, Default)]
struct Chunk {
    /// The chunk's segments, in face order.
    segs: Vec<Segment>,
    /// Faces that passed the quick rejection, as `face << 3 | flags`.
    candidates: Vec<u32>,
}

/// Candidate flags: may carry a contour, a suggestive contour, has boundary sides.
const MAY_C: u32 = 1;
const MAY_SC: u32 = 2;
const HAS_BDY: u32 = 4;

/// Convenience: fields and extraction for one view, returning the segments.
pub fn extract_view(
    surf: &Surface,
    vp: crate::camera::Viewpoint,
    fparams: crate::view::FieldParams,
    eparams: &ExtractParams,
) -> Vec<Segment> {
    let mut fields = ViewFields::default();
    fields.compute(surf, vp, fparams);
    let mut ex = Extractor::new();
    ex.extract(surf, &fields, eparams);
    let mut out = Vec::new();
    ex.collect_into(&mut out);
    out
}

struct FaceContext<'a> {
    surf: &'a Surface,
    vals: &'a [[f32; 4]],
    signs: &'a [u8],
    params: &'a ExtractParams,
    fade: f32,
    theta_c: Option<f32>,
    td: bool,
}

/// Which corner of a face is the lone one of f's sign pattern (rtsc's three cases), if f is
/// strictly positive somewhere and strictly negative somewhere.
#[inline(always)]
fn lone_corner(f: [f32; 3]) -> Option<usize> {
    let any_neg = f[0] < 0.0 || f[1] < 0.0 || f[2] < 0.0;
    let any_pos = f[0] > 0.0 || f[1] > 0.0 || f[2] > 0.0;
    if !(any_neg && any_pos) {
        return None;
    }
    (0..3).find(|&r| {
        let (a, b, c) = (f[r], f[(r + 1) % 3], f[(r + 2) % 3]);
        (a < 0.0 && b >= 0.0 && c >= 0.0) || (a > 0.0 && b <= 0.0 && c <= 0.0)
    })
}

/// A zero of the main field on two edges of a face (the edges from the lone corner `r`), with
/// the edge weights and the tests interpolated there.
struct Crossing {
    r: usize,
    w: [f32; 2],
    p: [Vec3; 2],
    edge: [u32; 2],
    num: [f32; 2],
    den: [f32; 2],
}

impl Crossing {
    /// A corner field interpolated to the two ends.
    #[inline]
    fn interp(&self, x: [f32; 3]) -> [f32; 2] {
        let (i0, i1, i2) = (self.r, (self.r + 1) % 3, (self.r + 2) % 3);
        [
            (1.0 - self.w[0]) * x[i0] + self.w[0] * x[i1],
            (1.0 - self.w[1]) * x[i0] + self.w[1] * x[i2],
        ]
    }
}

impl FaceContext<'_> {
    /// Extracts the faces `range` into `chunk`: a branch-free scan of the sign bits picks the
    /// candidate faces, then only those are examined.
    fn chunk(&self, range: std::ops::Range<usize>, chunk: &mut Chunk) {
        let p = &self.params;
        let faces = &self.surf.faces[range.clone()];
        let bdy = &self.surf.topology.boundary_sides[range.clone()];
        chunk.candidates.resize(faces.len(), 0);
        chunk.segs.clear();
        // Quick rejection from the sign bits alone (one byte per corner): a contour needs n·v
        // of both signs and some κr > 0; a suggestive contour κr of both signs, some n·v > 0
        // and, as rtsc's quick reject, some corner where the test's num > 0 or den < 0.
        const C_BITS: u8 = NDOTV_POS | NDOTV_NEG | KR_POS;
        const SC_BITS: u8 = KR_POS | KR_NEG | NDOTV_POS;
        let (c_on, sc_on, b_on) = (p.contours as u32, p.suggestive as u32, p.boundaries as u32);
        let signs: &[u8] = self.signs;
        let cands: &mut [u32] = &mut chunk.candidates;
        let mut n = 0;
        for (i, (t, &b)) in faces.iter().zip(bdy).enumerate() {
            let bits = signs[t[0] as usize] | signs[t[1] as usize] | signs[t[2] as usize];
            let may_c = c_on & (bits & C_BITS == C_BITS) as u32;
            let may_sc =
                sc_on & (bits & SC_BITS == SC_BITS && bits & (SCTEST_POS | NDOTV_NEG) != 0) as u32;
            let has_bdy = b_on & (b != 0) as u32;
            let flags = (may_c * MAY_C) | (may_sc * MAY_SC) | (has_bdy * HAS_BDY);
            // n ≤ i < cands.len(): the slot always exists.
            if let Some(slot) = cands.get_mut(n) {
                *slot = (((range.start + i) as u32) << 3) | flags;
            }
            n += (flags != 0) as usize;
        }
        let out = &mut chunk.segs;
        for &c in &chunk.candidates[..n] {
            let (f, flags) = ((c >> 3) as usize, c & 7);
            let t = self.surf.faces[f];
            if flags & (MAY_C | MAY_SC) != 0 {
                self.lines(f, t, flags & MAY_C != 0, flags & MAY_SC != 0, out);
            }
            if flags & HAS_BDY != 0 {
                let (topo, bits) = (&self.surf.topology, bdy[f - range.start]);
                for j in (0..3).filter(|j| bits & (1 << j) != 0) {
                    out.push(Segment {
                        kind: LineType::Boundary,
                        face: f as u32,
                        p: [
                            self.surf.positions[t[j] as usize],
                            self.surf.positions[t[(j + 1) % 3] as usize],
                        ],
                        edge: [topo.face_edges[f][j]; 2],
                        alpha: [1.0, 1.0],
                    });
                }
            }
        }
    }

    /// Contours and suggestive contours of a face that passed the quick rejection.
    #[inline(never)]
    fn lines(&self, f: usize, t: [u32; 3], may_c: bool, may_sc: bool, out: &mut Vec<Segment>) {
        let v = [
            self.vals[t[0] as usize],
            self.vals[t[1] as usize],
            self.vals[t[2] as usize],
        ];
        let ndotv = [v[0][0], v[1][0], v[2][0]];
        let kr = [v[0][1], v[1][1], v[2][1]];
        if may_c {
            // Occluding contours: zeros of n·v, trimmed to κr ≥ 0 (rtsc's quick reject:
            // κr ≤ 0 at every corner).
            if let Some(r) = lone_corner(ndotv) {
                let x = self.crossing(f, r, ndotv, kr, None);
                self.emit(f, LineType::Contour, &x, 0.0, &[], out);
            }
        }
        if may_sc {
            let num = [v[0][2], v[1][2], v[2][2]];
            // rtsc's second quick reject (the first is in the sign bits): num ≥ 0 and den ≤ 0
            // at every corner.
            if !(0..3).all(|i| num[i] >= 0.0 && ndotv[i] <= 0.0)
                && let Some(r) = lone_corner(kr)
            {
                let x = self.crossing(f, r, kr, num, Some(ndotv));
                let mut extra = [[0.0f32; 2]; 2];
                let mut n = 0;
                if let Some(ct) = self.theta_c {
                    // θ > θc ⇔ n·v < cos θc.
                    extra[n] = x.interp([ct - ndotv[0], ct - ndotv[1], ct - ndotv[2]]);
                    n += 1;
                }
                if self.td {
                    extra[n] = x.interp([v[0][3], v[1][3], v[2][3]]);
                    n += 1;
                }
                self.emit(f, LineType::Suggestive, &x, self.fade, &extra[..n], out);
            }
        }
    }

    fn crossing(
        &self,
        f: usize,
        r: usize,
        val: [f32; 3],
        num: [f32; 3],
        den: Option<[f32; 3]>,
    ) -> Crossing {
        let t = self.surf.faces[f];
        let (i0, i1, i2) = (r, (r + 1) % 3, (r + 2) % 3);
        // Zero crossing t = f(a) / (f(a) - f(b)) along the edges r→r+1 and r→r+2.
        let w = [val[i0] / (val[i0] - val[i1]), val[i0] / (val[i0] - val[i2])];
        let pos = &self.surf.positions;
        let (p0, p1, p2) = (
            pos[t[i0] as usize],
            pos[t[i1] as usize],
            pos[t[i2] as usize],
        );
        let fe = self.surf.topology.face_edges[f];
        let mut x = Crossing {
            r,
            w,
            p: [(1.0 - w[0]) * p0 + w[0] * p1, (1.0 - w[1]) * p0 + w[1] * p2],
            // Face edge j joins corners j and j + 1: edge r→r+1 is r, edge r→r+2 is r+2.
            edge: [fe[i0], fe[i2]],
            num: [0.0; 2],
            den: [1.0, 1.0],
        };
        x.num = x.interp(num);
        if let Some(d) = den {
            x.den = x.interp(d);
        }
        x
    }

    /// Emits the valid pieces of the crossing's segment: where num and den have the same sign
    /// (rtsc's `draw_face_isoline2`, including its ordering of the two zero crossings), then
    /// clipped to where each `extra` test (linear along the segment) is ≥ 0.
    fn emit(
        &self,
        f: usize,
        kind: LineType,
        x: &Crossing,
        fade: f32,
        extra: &[[f32; 2]],
        out: &mut Vec<Segment>,
    ) {
        let ([n1, n2], [d1, d2]) = (x.num, x.den);
        let valid1 = (n1 >= 0.0) == (d1 >= 0.0);
        let mut z1 = if (n1 >= 0.0) != (n2 >= 0.0) {
            n1 / (n1 - n2)
        } else {
            0.0
        };
        let mut z2 = if (d1 >= 0.0) != (d2 >= 0.0) {
            d1 / (d1 - d2)
        } else {
            0.0
        };
        if z1 == 0.0 {
            (z1, z2) = (z2, 0.0);
        } else if z2 < z1 {
            std::mem::swap(&mut z1, &mut z2);
        }
        if !valid1 && z1 == 0.0 && z2 == 0.0 {
            return;
        }
        let mut pts = [0.0f32; 4];
        let mut n = 0;
        for (keep, s) in [(valid1, 0.0), (z1 != 0.0, z1), (z2 != 0.0, z2)] {
            if keep {
                pts[n] = s;
                n += 1;
            }
        }
        if n != 2 {
            pts[n] = 1.0;
            n += 1;
        }
        for piece in pts[..n & !1].chunks_exact(2) {
            let (mut lo, mut hi) = (piece[0], piece[1]);
            for g in extra {
                let (g1, g2) = (g[0], g[1]);
                let ok1 = g1 >= 0.0;
                if ok1 != (g2 >= 0.0) {
                    let s = g1 / (g1 - g2);
                    if ok1 { hi = hi.min(s) } else { lo = lo.max(s) }
                } else if !ok1 {
                    hi = lo - 1.0;
                }
            }
            if !extra.is_empty() && hi <= lo {
                continue;
            }
            let end = |s: f32| -> (Vec3, u32, f32) {
                let p = (1.0 - s) * x.p[0] + s * x.p[1];
                let edge = if s == 0.0 {
                    x.edge[0]
                } else if s == 1.0 {
                    x.edge[1]
                } else {
                    NO_EDGE
                };
                let alpha = if fade > 0.0 {
                    let num = (1.0 - s) * n1 + s * n2;
                    let den = (1.0 - s) * d1 + s * d2;
                    let a = num / (den * fade + num);
                    if a.is_nan() { 0.0 } else { a.clamp(0.0, 1.0) }
                } else {
                    1.0
                };
                (p, edge, alpha)
            };
            let (a, b) = (end(lo), end(hi));
            out.push(Segment {
                kind,
                face: f as u32,
                p: [a.0, b.0],
                edge: [a.1, b.1],
                alpha: [a.2, b.2],
            });
        }
    }
}
