//! Per-triangle line extraction (DESIGN.md, "Extraction"; the paper's geometry shader): every
//! face is examined on its own, in parallel, and emits zero, one or two segments per line type.
//!
//! The zero crossing of a field f on the edge (a, b) lies at t = f(a) / (f(a) - f(b)) from a.
//! A face carries a line of f when f is strictly positive at one corner and strictly negative
//! at another; the lone corner is chosen as rtsc's `draw_face_isoline` chooses it. Along the
//! segment the test fields are interpolated as rtsc's `draw_face_isoline2` does, so that a
//! segment can be cut partway where the test changes sign.

use crate::extract::crossing::{Crossing, crossing, emit, lone_corner, push_piece};
use crate::extract::features::{FeatureContext as Features, FeatureFields, any_feature};
use crate::lines::{LineType, Segment};
pub use crate::params::ExtractParams;
use crate::params::ExtractThresholds;
use crate::prepare::Surface;
use crate::view::ViewFields;
use crate::view::sign::{KR_NEG, KR_POS, NDOTV_NEG, NDOTV_POS, SCTEST_POS};
use rayon::prelude::*;

/// Faces per parallel work item. Fixed, so the output order never depends on thread count.
const CHUNK: usize = 2048;

impl ExtractParams {
    /// These parameters with only the per-face line types ([`crate::extract::global::per_face_lines`]),
    /// for an extractor (CPU or GPU) that the global types are added after.
    pub fn per_face(&self) -> ExtractParams {
        ExtractParams {
            lines: crate::extract::global::per_face_lines(self.lines),
            ..*self
        }
    }
}

/// Extracts segments into per-chunk buffers that are kept between frames (no allocation once
/// they have grown to the view's needs).
#[derive(Clone, Debug, Default)]
pub struct Extractor {
    chunks: Vec<Chunk>,
    /// Per-view fields of the curvature-based lines, computed only when one is selected.
    features: FeatureFields,
}

impl Extractor {
    /// An empty extractor.
    pub fn new() -> Self {
        Self::default()
    }

    /// Extracts the lines of `surf` for the view whose `fields` were computed last. The
    /// curvature-based types ([`crate::extract::features`]) first compute their own per-view fields
    /// here, in parallel, when any of them is selected.
    pub fn extract(&mut self, surf: &Surface, fields: &ViewFields, params: &ExtractParams) {
        let with_features = any_feature(params.lines);
        let t = ExtractThresholds::new(params, fields.feature_size());
        if with_features {
            self.features
                .compute(surf, fields, params.lines, &params.features, &t);
        }
        let nchunks = surf.faces().len().div_ceil(CHUNK);
        self.chunks.resize_with(nchunks, Chunk::default);
        let ctx = FaceContext {
            surf,
            vals: &fields.values,
            signs: &fields.signs,
            params,
            fade: t.fade,
            theta_c: t.cos_theta_c,
            // The t_d test (eq. 5) applies when the fields were computed with a t_d.
            td: fields.thresholds().td > 0.0,
            features: with_features.then(|| {
                Features::new(
                    surf,
                    fields,
                    &self.features,
                    params.lines,
                    &params.features,
                    &t,
                )
            }),
            crease: params
                .lines
                .contains(LineType::Crease)
                .then(|| params.crease_threshold()),
            material: params.lines.contains(LineType::Material)
                && !surf.edge_lines().material_sides.is_empty(),
        };
        self.chunks
            .par_iter_mut()
            .enumerate()
            .for_each(|(k, chunk)| {
                let end = ((k + 1) * CHUNK).min(surf.faces().len());
                ctx.chunk(k * CHUNK..end, chunk);
            });
    }

    /// Every selected line type of the view whose `fields` were computed last, into `out`
    /// (cleared first): the per-face types by [`Self::extract`], then the types that need the
    /// whole mesh ([`crate::extract::global::add_global_lines`]: intersections, exterior silhouette).
    pub fn extract_all(
        &mut self,
        surf: &Surface,
        fields: &ViewFields,
        params: &ExtractParams,
        out: &mut Vec<Segment>,
    ) {
        self.extract(surf, fields, &params.per_face());
        out.clear();
        self.collect_into(out);
        crate::extract::global::add_global_lines(
            surf,
            fields.view().viewpoint,
            params.lines,
            params.crease_threshold(),
            out,
        );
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
    /// The chunk's segments: edge lines (per face: boundaries, creases, material boundaries),
    /// contours, suggestive contours, then the curvature-based lines, each in face order.
    segs: Vec<Segment>,
    /// Contour crossings of the chunk's faces, before trimming.
    contour: Vec<Crossing>,
    /// Suggestive-contour crossings of the chunk's faces, before the tests cut them.
    suggestive: Vec<Crossing>,
    /// Per face of the chunk: the OR of its corners' sign bits, then its candidate flags.
    bits: Vec<u8>,
}

/// Candidate flags: may carry a contour, a suggestive contour, has edge-line sides
/// (boundaries, creases, material boundaries).
const MAY_C: u8 = 1;
const MAY_SC: u8 = 2;
const HAS_BDY: u8 = 4;

/// The line types along mesh edges a face emits, in emission order, with the bit shift of
/// their sides in [`FaceContext::edge_sides`].
const EDGE_KINDS: [(LineType, usize); 3] = [
    (LineType::Boundary, 0),
    (LineType::Crease, 3),
    (LineType::Material, 6),
];

/// Convenience: fields and extraction for one view, returning the segments, the global line
/// types (intersection lines, exterior silhouette) included ([`crate::extract::global`]).
pub fn extract_view(
    surf: &Surface,
    view: &crate::view::camera::View,
    fparams: crate::view::FieldParams,
    eparams: &ExtractParams,
) -> Vec<Segment> {
    let mut fields = ViewFields::default();
    fields.compute(surf, view, fparams);
    let mut out = Vec::new();
    Extractor::new().extract_all(surf, &fields, eparams, &mut out);
    out
}

pub(crate) struct FaceContext<'a> {
    surf: &'a Surface,
    vals: &'a [[f32; 4]],
    signs: &'a [u8],
    params: &'a ExtractParams,
    fade: f32,
    theta_c: Option<f32>,
    td: bool,
    /// The curvature-based lines, when any is selected.
    features: Option<Features<'a>>,
    /// Crease threshold (radians), when creases are on.
    crease: Option<f32>,
    /// Whether material boundaries are on (and the mesh has groups).
    material: bool,
}

impl FaceContext<'_> {
    /// Extracts the faces `range` into `chunk`: a branch-free scan of the sign bits picks the
    /// candidate faces, then only those are examined.
    fn chunk(&self, range: std::ops::Range<usize>, chunk: &mut Chunk) {
        let p = &self.params;
        let faces = &self.surf.faces()[range.clone()];
        let bdy = &self.surf.topology().boundary_sides[range.clone()];
        chunk.segs.clear();
        // Pass 1: the OR of the corners' sign bits, one byte per face (independent loads, no
        // branches).
        let signs: &[u8] = self.signs;
        chunk.bits.clear();
        chunk.bits.extend(
            faces
                .iter()
                .map(|t| signs[t[0] as usize] | signs[t[1] as usize] | signs[t[2] as usize]),
        );
        // Pass 2: quick rejection from those bits alone: a contour needs n·v of both signs and
        // some κr > 0; a suggestive contour κr of both signs, some n·v > 0 and, as rtsc's quick
        // reject, some corner where the test's num > 0 or den < 0. Byte-wise, so it vectorises.
        const C_BITS: u8 = NDOTV_POS | NDOTV_NEG | KR_POS;
        const SC_BITS: u8 = KR_POS | KR_NEG | NDOTV_POS;
        let c_on = if p.lines.contains(LineType::Contour) {
            MAY_C
        } else {
            0
        };
        let sc_on = if p.lines.contains(LineType::Suggestive) {
            MAY_SC
        } else {
            0
        };
        let b_on = if p.lines.contains(LineType::Boundary) {
            HAS_BDY
        } else {
            0
        };
        for (bits, &b) in chunk.bits.iter_mut().zip(bdy) {
            let x = *bits;
            let c = ((x & C_BITS == C_BITS) as u8).wrapping_neg() & c_on;
            let sc = ((x & SC_BITS == SC_BITS) as u8 & (x & (SCTEST_POS | NDOTV_NEG) != 0) as u8)
                .wrapping_neg()
                & sc_on;
            let bd = ((b != 0) as u8).wrapping_neg() & b_on;
            *bits = c | sc | bd;
        }
        // Creases and material boundaries: faces owning such a side are candidates too.
        if self.crease.is_some() || self.material {
            for (k, bits) in chunk.bits.iter_mut().enumerate() {
                let e = self.edge_sides(range.start + k, bdy[k]);
                *bits |= ((e != 0) as u8).wrapping_neg() & HAS_BDY;
            }
        }
        // Pass 3: the zero crossings of the candidates, skipping eight rejected faces at a
        // time. Gathered first and cut afterwards, so that the iterations are independent and
        // their memory and division latencies overlap.
        let Chunk {
            segs,
            bits,
            contour,
            suggestive,
        } = chunk;
        contour.clear();
        suggestive.clear();
        for (w, word) in bits.chunks(8).enumerate() {
            let mut packed = word
                .iter()
                .rev()
                .fold(0u64, |acc, &b| (acc << 8) | b as u64);
            while packed != 0 {
                let k = packed.trailing_zeros() as usize / 8;
                let flags = (packed >> (8 * k)) as u8;
                packed &= !(0xffu64 << (8 * k));
                let f = range.start + 8 * w + k;
                if flags & (MAY_C | MAY_SC) != 0 {
                    self.crossings(f, flags, contour, suggestive);
                }
                if flags & HAS_BDY != 0 {
                    let (t, topo) = (self.surf.faces()[f], &self.surf.topology());
                    let sides = self.edge_sides(f, bdy[f - range.start]);
                    for (kind, shift) in EDGE_KINDS {
                        for j in (0..3usize).filter(|j| sides & (1 << (j + shift)) != 0) {
                            segs.push(Segment {
                                kind,
                                face: f as u32,
                                p: [
                                    self.surf.positions()[t[j] as usize],
                                    self.surf.positions()[t[(j + 1) % 3] as usize],
                                ],
                                edge: [topo.face_edges[f][j]; 2],
                                alpha: [1.0, 1.0],
                            });
                        }
                    }
                }
            }
        }
        // Pass 4: cut each crossing to where its test holds.
        for x in contour.iter() {
            Self::emit_contour(x, segs);
        }
        for x in suggestive.iter() {
            emit(LineType::Suggestive, x, self.fade, segs);
        }
        // The curvature-based lines, face by face.
        if let Some(fc) = &self.features {
            for f in range {
                fc.face(f, segs);
            }
        }
    }

    /// The edge-line sides of face `f` whose boundary side bits are `bdy`: bits 0-2 its
    /// boundary sides, 3-5 its crease sides, 6-8 its material sides (side j at bit j + shift,
    /// see [`EDGE_KINDS`]), each only where that line type is on.
    #[inline]
    fn edge_sides(&self, f: usize, bdy: u8) -> u32 {
        let b = if self.params.lines.contains(LineType::Boundary) {
            bdy as u32
        } else {
            0
        };
        let c = self
            .crease
            .map_or(0, |th| self.surf.edge_lines().crease_sides(f, th) as u32);
        let m = if self.material {
            self.surf.edge_lines().material_sides(f) as u32
        } else {
            0
        };
        b | c << 3 | m << 6
    }

    /// The contour and suggestive-contour crossings of a face that passed the quick rejection.
    #[inline(always)]
    fn crossings(
        &self,
        f: usize,
        flags: u8,
        contour: &mut Vec<Crossing>,
        suggestive: &mut Vec<Crossing>,
    ) {
        let t = self.surf.faces()[f];
        let v = [
            self.vals[t[0] as usize],
            self.vals[t[1] as usize],
            self.vals[t[2] as usize],
        ];
        let ndotv = [v[0][0], v[1][0], v[2][0]];
        let kr = [v[0][1], v[1][1], v[2][1]];
        if flags & MAY_C != 0 {
            // Occluding contours: zeros of n·v, trimmed to κr ≥ 0 (rtsc's quick reject,
            // κr ≤ 0 at every corner, is in the sign bits).
            if let Some(r) = lone_corner(ndotv) {
                contour.push(self.crossing(f, r, ndotv, kr, None));
            }
        }
        if flags & MAY_SC != 0 {
            let num = [v[0][2], v[1][2], v[2][2]];
            // rtsc's second quick reject (the first is in the sign bits): num ≥ 0 and den ≤ 0
            // at every corner.
            if !(0..3).all(|i| num[i] >= 0.0 && ndotv[i] <= 0.0)
                && let Some(r) = lone_corner(kr)
            {
                let mut x = self.crossing(f, r, kr, num, Some(ndotv));
                if let Some(ct) = self.theta_c {
                    // θ > θc ⇔ n·v < cos θc.
                    x.extra[x.n_extra] = x.interp([ct - ndotv[0], ct - ndotv[1], ct - ndotv[2]]);
                    x.n_extra += 1;
                }
                if self.td {
                    x.extra[x.n_extra] = x.interp([v[0][3], v[1][3], v[2][3]]);
                    x.n_extra += 1;
                }
                suggestive.push(x);
            }
        }
    }

    #[inline(always)]
    fn crossing(
        &self,
        f: usize,
        r: usize,
        val: [f32; 3],
        num: [f32; 3],
        den: Option<[f32; 3]>,
    ) -> Crossing {
        crossing(self.surf, f, r, val, num, den)
    }

    /// The contour case of [`emit`]: the test is κr ≥ 0 alone (den = 1, no fade, no
    /// further tests), so at most one piece, ending where κr changes sign.
    #[inline]
    fn emit_contour(x: &Crossing, out: &mut Vec<Segment>) {
        let [n1, n2] = x.num;
        // rtsc's crossing parameter, where 0 stands for "none".
        let z = if (n1 >= 0.0) != (n2 >= 0.0) {
            n1 / (n1 - n2)
        } else {
            0.0
        };
        let (lo, hi) = match (n1 >= 0.0, z != 0.0) {
            (true, false) => (0.0, 1.0),
            (true, true) => (0.0, z),
            (false, true) => (z, 1.0),
            (false, false) => return,
        };
        push_piece(LineType::Contour, x, lo, hi, 0.0, out);
    }
}
