//! Per-triangle line extraction (DESIGN.md, "Extraction"; the paper's geometry shader): every
//! face is examined on its own, in parallel, and emits zero, one or two segments per line type.
//!
//! The zero crossing of a field f on the edge (a, b) lies at t = f(a) / (f(a) - f(b)) from a.
//! A face carries a line of f when f is strictly positive at one corner and strictly negative
//! at another; the lone corner is chosen as rtsc's `draw_face_isoline` chooses it. Along the
//! segment the test fields are interpolated as rtsc's `draw_face_isoline2` does, so that a
//! segment can be cut partway where the test changes sign.

use crate::extract::crossing::SegmentBuf;
use crate::extract::features::{FeatureContext as Features, FeatureFields, any_feature};
use crate::extract::lanes;
use crate::lines::{LineType, Segment};
pub use crate::params::ExtractParams;
use crate::params::ExtractThresholds;
use crate::prepare::Surface;
use crate::prepare::lanes::has_avx2;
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
    ///
    /// # Panics
    /// Where `fields` do not hold one value and one sign byte for each vertex of `surf` (fields
    /// computed for another surface).
    pub fn extract(&mut self, surf: &Surface, fields: &ViewFields, params: &ExtractParams) {
        // Pass 1 reads the sign bytes unchecked: the fields must be this surface's (checked
        // first, before the curvature lines' fields read them too).
        let nv = surf.vertex_count();
        assert!(
            fields.signs.len() == nv && fields.values.len() == nv,
            "view fields of {} vertices given for a surface of {nv}",
            fields.signs.len()
        );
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
            avx2: has_avx2(),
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
        self.chunks
            .iter()
            .map(|c| c.parts().iter().map(|p| p.len()).sum::<usize>())
            .sum()
    }

    /// True if the last extraction found nothing.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The segments of the last extraction, in face order.
    pub fn segments(&self) -> impl Iterator<Item = &Segment> + '_ {
        self.chunks
            .iter()
            .flat_map(|c| c.parts().into_iter().flatten())
    }

    /// Appends the segments of the last extraction to `out`.
    pub fn collect_into(&self, out: &mut Vec<Segment>) {
        out.reserve(self.len());
        for c in &self.chunks {
            for p in c.parts() {
                out.extend_from_slice(p);
            }
        }
    }
}

/// The reusable buffers of one chunk of faces. Aligned to 128 bytes (two cache lines, as the
/// adjacent-line prefetcher fetches them in pairs): the buffers' lengths, written on every
/// push, then never share a line with another chunk's, which another thread may be filling.
#[derive(Clone, Debug, Default)]
#[repr(align(128))]
struct Chunk {
    /// The chunk's edge lines (per face: boundaries, creases, material boundaries).
    edge: Vec<Segment>,
    /// Its contours.
    contour: SegmentBuf,
    /// Its suggestive contours.
    suggestive: SegmentBuf,
    /// Its curvature-based lines.
    features: Vec<Segment>,
    /// The faces that may carry a contour (offsets in the chunk).
    cands_c: Vec<u32>,
    /// The faces that may carry a suggestive contour.
    cands_sc: Vec<u32>,
}

impl Chunk {
    /// The chunk's segments in output order: edge lines, contours, suggestive contours, then
    /// the curvature-based lines, each in face order.
    fn parts(&self) -> [&[Segment]; 4] {
        [
            &self.edge,
            self.contour.as_slice(),
            self.suggestive.as_slice(),
            &self.features,
        ]
    }
}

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
    /// Whether the candidates' kernel may use AVX2 ([`has_avx2`]).
    avx2: bool,
}

impl FaceContext<'_> {
    /// Extracts the faces `range` into `chunk`: a scan of the sign bits lists the candidate
    /// faces of each type, then only those are examined, eight at a time.
    fn chunk(&self, range: std::ops::Range<usize>, chunk: &mut Chunk) {
        let p = &self.params;
        let faces = &self.surf.faces()[range.clone()];
        let bdy = &self.surf.topology().boundary_sides[range.clone()];
        chunk.edge.clear();
        chunk.features.clear();
        // Pass 1: per word of 32 faces, the OR of each face's corners' sign bits (independent
        // loads, no branches), then rtsc's quick rejections from those bits alone
        // ([`word_masks`]), then the faces of each set bit listed.
        let signs: &[u8] = self.signs;
        let c_on = p.lines.contains(LineType::Contour);
        let sc_on = p.lines.contains(LineType::Suggestive);
        let (cands_c, cands_sc) = (&mut chunk.cands_c, &mut chunk.cands_sc);
        cands_c.clear();
        cands_sc.clear();
        let mut bits = [0u8; 32];
        for (w, word) in faces.chunks(32).enumerate() {
            for (b, t) in bits.iter_mut().zip(word) {
                // SAFETY: a surface's corners are below its vertex count (`Surface`'s
                // invariant) and `extract` checked that `signs` has one byte per vertex.
                *b = unsafe {
                    *signs.get_unchecked(t[0] as usize)
                        | *signs.get_unchecked(t[1] as usize)
                        | *signs.get_unchecked(t[2] as usize)
                };
            }
            let (mc, msc) = word_masks(&bits, word.len());
            let list = |mut m: u32, out: &mut Vec<u32>| {
                while m != 0 {
                    out.push(32 * w as u32 + m.trailing_zeros());
                    m &= m - 1;
                }
            };
            if c_on {
                list(mc, cands_c);
            }
            if sc_on {
                list(msc, cands_sc);
            }
        }
        // Pass 2: the contours and suggestive contours of the candidates, eight at a time.
        let mesh = lanes::Mesh {
            faces: self.surf.faces(),
            positions: self.surf.positions(),
            face_edges: &self.surf.topology().face_edges,
            vals: self.vals,
        };
        chunk.contour.reset(2 * cands_c.len());
        lanes::extract(
            mesh,
            lanes::Line::Contour,
            range.start,
            cands_c,
            &mut chunk.contour,
            self.avx2,
        );
        chunk.suggestive.reset(2 * cands_sc.len());
        let sc = lanes::Line::Suggestive {
            fade: self.fade,
            theta_c: self.theta_c,
            td: self.td,
        };
        lanes::extract(
            mesh,
            sc,
            range.start,
            cands_sc,
            &mut chunk.suggestive,
            self.avx2,
        );
        // Pass 3: the edge lines (boundaries, creases, material boundaries) of the faces
        // owning such a side.
        let b_on = p.lines.contains(LineType::Boundary);
        if b_on || self.crease.is_some() || self.material {
            let (t_all, topo, pos) = (
                self.surf.faces(),
                self.surf.topology(),
                self.surf.positions(),
            );
            // Boundaries alone: only faces with a boundary side emit, and most words of 16
            // faces have none (creases and material boundaries need every face examined).
            let skip_empty = self.crease.is_none() && !self.material;
            for (w, word) in bdy.chunks(16).enumerate() {
                if skip_empty && word.iter().fold(0, |a, &b| a | b) == 0 {
                    continue;
                }
                for (i, &b) in word.iter().enumerate() {
                    let f = range.start + 16 * w + i;
                    let sides = self.edge_sides(f, b);
                    if sides == 0 {
                        continue;
                    }
                    let t = t_all[f];
                    for (kind, shift) in EDGE_KINDS {
                        for j in (0..3usize).filter(|j| sides & (1 << (j + shift)) != 0) {
                            chunk.edge.push(Segment {
                                kind,
                                face: f as u32,
                                p: [pos[t[j] as usize], pos[t[(j + 1) % 3] as usize]],
                                edge: [topo.face_edges[f][j]; 2],
                                alpha: [1.0, 1.0],
                            });
                        }
                    }
                }
            }
        }
        // The curvature-based lines, face by face.
        if let Some(fc) = &self.features {
            for f in range {
                fc.face(f, &mut chunk.features);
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
}

/// The sign bits a contour needs at a face's corners (OR-ed): n·v of both signs and some
/// κr > 0.
const C_BITS: u8 = NDOTV_POS | NDOTV_NEG | KR_POS;
/// Those a suggestive contour needs: κr of both signs and some n·v > 0, with some corner where
/// the test's num > 0 or den < 0 ([`SC_ANY`]).
const SC_BITS: u8 = KR_POS | KR_NEG | NDOTV_POS;
/// One of these at some corner: the suggestive contour's test num > 0, or den = n·v < 0.
const SC_ANY: u8 = SCTEST_POS | NDOTV_NEG;

/// rtsc's quick rejections of the first `n` faces of a word from their corners' OR-ed sign
/// bits `bits`: bit i of the first mask is set where face i may carry a contour (it has every
/// bit of [`C_BITS`]), of the second where it may carry a suggestive contour (every bit of
/// [`SC_BITS`] and one of [`SC_ANY`]).
#[inline(always)]
fn word_masks(bits: &[u8; 32], n: usize) -> (u32, u32) {
    let keep = if n >= 32 { u32::MAX } else { (1u32 << n) - 1 };
    #[cfg(target_arch = "x86_64")]
    let (mc, msc) = {
        // SAFETY: SSE2 is part of x86-64's baseline; the loads read the 32 bytes of `bits`.
        unsafe {
            use std::arch::x86_64::{
                __m128i, _mm_and_si128, _mm_andnot_si128, _mm_cmpeq_epi8, _mm_loadu_si128,
                _mm_movemask_epi8, _mm_set1_epi8, _mm_setzero_si128,
            };
            let (c, sc, any) = (
                _mm_set1_epi8(C_BITS as i8),
                _mm_set1_epi8(SC_BITS as i8),
                _mm_set1_epi8(SC_ANY as i8),
            );
            // Sixteen faces' bytes: each lane's rejections as a byte of all ones or zeros,
            // their top bits gathered into a mask.
            let half = |x: __m128i| {
                let has = |m: __m128i| _mm_cmpeq_epi8(_mm_and_si128(x, m), m);
                let none = _mm_cmpeq_epi8(_mm_and_si128(x, any), _mm_setzero_si128());
                (
                    _mm_movemask_epi8(has(c)) as u32,
                    _mm_movemask_epi8(_mm_andnot_si128(none, has(sc))) as u32,
                )
            };
            let p = bits.as_ptr().cast::<__m128i>();
            let (c0, s0) = half(_mm_loadu_si128(p));
            let (c1, s1) = half(_mm_loadu_si128(p.add(1)));
            (c0 | c1 << 16, s0 | s1 << 16)
        }
    };
    #[cfg(not(target_arch = "x86_64"))]
    let (mc, msc) = word_masks_each(bits);
    (mc & keep, msc & keep)
}

/// [`word_masks`] of all 32 faces, one face at a time (the rule itself; the other targets'
/// path, and the tests' reference).
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
fn word_masks_each(bits: &[u8; 32]) -> (u32, u32) {
    let (mut mc, mut msc) = (0u32, 0u32);
    for (i, &x) in bits.iter().enumerate() {
        mc |= ((x & C_BITS == C_BITS) as u32) << i;
        msc |= (((x & SC_BITS == SC_BITS) & (x & SC_ANY != 0)) as u32) << i;
    }
    (mc, msc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lines::LineSet;
    use crate::mesh::shapes::{icosphere, torus};
    use crate::view::FieldParams;
    use crate::view::camera::{View, Viewpoint};
    use glam::Vec3;

    /// The masks of the quick rejections, sixteen bytes at a time, are the face-by-face rule's
    /// for every byte value at every lane and every word length.
    #[test]
    fn word_masks_are_the_face_by_face_rule() {
        let mut bits = [0u8; 32];
        for v in 0..=255u8 {
            for (i, b) in bits.iter_mut().enumerate() {
                *b = v.wrapping_add((i as u8).wrapping_mul(37));
            }
            let (c, sc) = word_masks_each(&bits);
            for n in 1..=32 {
                let keep = if n == 32 { u32::MAX } else { (1 << n) - 1 };
                assert_eq!(word_masks(&bits, n), (c & keep, sc & keep), "{v} {n}");
            }
        }
        // Each rule rejects and accepts some byte.
        let all: Vec<(u32, u32)> = (0..=255u8).map(|v| word_masks_each(&[v; 32])).collect();
        assert!(all.iter().any(|m| m.0 == u32::MAX) && all.iter().any(|m| m.0 == 0));
        assert!(all.iter().any(|m| m.1 == u32::MAX) && all.iter().any(|m| m.1 == 0));
    }

    /// Boundaries alone take the scan that skips words of faces without a boundary side;
    /// with creases on (at 180°: none) every face is examined. Both give every boundary edge
    /// once, in the same order.
    #[test]
    fn boundaries_alone_equal_boundaries_beside_creases() {
        let mut mesh = torus(1.0, 0.4, 40, 24);
        // Holes scattered over the faces, some in runs longer than a word of 16.
        let n = mesh.faces.len();
        let keep: Vec<bool> = (0..n)
            .map(|f| f % 13 != 0 && !(600..640).contains(&f))
            .collect();
        mesh.faces = (0..n).filter(|&f| keep[f]).map(|f| mesh.faces[f]).collect();
        let surf = Surface::prepare(mesh);
        let mut fields = ViewFields::default();
        let eye = Viewpoint::Eye(Vec3::new(0.3, 0.5, 5.0));
        fields.compute(&surf, &View::of(&surf, eye), FieldParams::default());
        let run = |lines: LineSet| {
            let p = ExtractParams {
                lines,
                crease_angle_deg: 180.0,
                ..ExtractParams::default()
            };
            let mut ex = Extractor::new();
            ex.extract(&surf, &fields, &p);
            ex.segments()
                .filter(|s| s.kind == LineType::Boundary)
                .map(|s| (s.face, s.edge, s.p.map(|p| p.to_array())))
                .collect::<Vec<_>>()
        };
        let alone = run(LineSet::only(LineType::Boundary));
        let beside = run(LineSet::only(LineType::Boundary).with(LineType::Crease));
        assert_eq!(alone.len(), surf.topology().boundary_edges);
        assert!(alone.len() > 400, "{}", alone.len());
        assert_eq!(alone, beside);
    }

    /// The sign scan reads the fields unchecked, so fields of another surface (here one of
    /// fewer vertices than the faces index) are refused with a message, not read.
    #[test]
    #[should_panic(expected = "view fields of 42 vertices given for a surface of")]
    fn fields_of_another_surface_are_refused() {
        let small = Surface::prepare(icosphere(1.0, 1));
        let big = Surface::prepare(torus(1.0, 0.3, 24, 12));
        assert!(big.vertex_count() > small.vertex_count());
        let mut fields = ViewFields::default();
        let eye = Viewpoint::Eye(Vec3::new(0.0, 0.0, 5.0));
        fields.compute(&small, &View::of(&small, eye), FieldParams::default());
        Extractor::new().extract(&big, &fields, &ExtractParams::default());
    }
}
