//! Zero crossings of a per-vertex field on one face, shared by every per-face line type
//! ([`super::face`], [`super::features`]).
//!
//! The zero crossing of a field f on the edge (a, b) lies at t = f(a) / (f(a) - f(b)) from a.
//! A face carries a line of f when f is strictly positive at one corner and strictly negative
//! at another; the lone corner is chosen as rtsc's `draw_face_isoline` chooses it. Along the
//! segment the test fields are interpolated as rtsc's `draw_face_isoline2` does, so that a
//! segment can be cut partway where the test changes sign.

use crate::lines::{LineType, NO_EDGE, Segment};
use crate::prepare::Surface;
use glam::Vec3;

/// Which corner of a face is the lone one of f's sign pattern (rtsc's three cases, tried in
/// corner order: f < 0 there and ≥ 0 at the others, or f > 0 there and ≤ 0 at the others), if
/// f is strictly positive somewhere and strictly negative somewhere; a NaN anywhere gives
/// none.
#[inline(always)]
pub(crate) fn lone_corner(f: [f32; 3]) -> Option<usize> {
    let r = lone_corner_or_3(f);
    (r < 3).then_some(r)
}

/// [`lone_corner`] without a branch: the corner, or 3 for none.
#[inline(always)]
pub(crate) fn lone_corner_or_3(f: [f32; 3]) -> usize {
    lone_corner_of_key(sign_key(f))
}

/// The sign pattern of f at a face's corners, as [`lone_corner_of_key`] reads it: the mask of
/// positive corners, the mask of negative ones shifted by 3, and 64 where f is NaN at some
/// corner; the OR of each corner's [`sign_bits`].
#[inline(always)]
pub(crate) fn sign_key(f: [f32; 3]) -> u32 {
    sign_bits(f[0], 0) | sign_bits(f[1], 1) | sign_bits(f[2], 2)
}

/// Corner `j`'s bits of [`sign_key`] where f is `x` there. Branch-free integer arithmetic, so
/// that eight faces' keys are made in vector registers ([`super::lanes`]).
#[inline(always)]
pub(crate) fn sign_bits(x: f32, j: usize) -> u32 {
    ((x > 0.0) as u32) << j | ((x < 0.0) as u32) << (j + 3) | (x.is_nan() as u32) << 6
}

/// The lone corner of the sign pattern `key` ([`sign_key`]), or 3 for none (a table).
#[inline(always)]
pub(crate) fn lone_corner_of_key(key: u32) -> usize {
    LONE_CORNER[key as usize & 127] as usize
}

/// [`lone_corner`]'s table: entry `pos | neg << 3` is the lone corner, or 3 for none; the
/// entries from 64 on (a NaN at some corner) are all 3.
const LONE_CORNER: [u8; 128] = {
    let mut t = [3u8; 128];
    let mut pos = 1;
    while pos < 8 {
        let mut neg = 1;
        while neg < 8 {
            if pos & neg == 0 {
                let mut r = 0;
                while r < 3 {
                    let (me, others) = (1 << r, 7 & !(1 << r));
                    if (neg & me != 0 && neg & others == 0) || (pos & me != 0 && pos & others == 0)
                    {
                        t[pos | neg << 3] = r as u8;
                        break;
                    }
                    r += 1;
                }
            }
            neg += 1;
        }
        pos += 1;
    }
    t
};

/// The corners of a face starting from corner r: (r, r + 1, r + 2) mod 3.
pub(crate) const ROTATE: [[usize; 3]; 3] = [[0, 1, 2], [1, 2, 0], [2, 0, 1]];

/// The zero of a linear field on an edge whose ends hold `a` and `b`: t = a / (a - b) from
/// the first end.
#[inline(always)]
pub(crate) fn zero_at(a: f32, b: f32) -> f32 {
    a / (a - b)
}

/// The point a fraction `s` of the way from `a` to `b`, (1 - s) a + s b, in this order of
/// operations everywhere a value is carried along an edge or a segment.
#[inline(always)]
pub(crate) fn lerp(s: f32, a: f32, b: f32) -> f32 {
    (1.0 - s) * a + s * b
}

/// A zero of the main field on two edges of a face (the edges from the lone corner `r`), with
/// the edge weights and the tests interpolated there.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Crossing {
    /// The face.
    pub(crate) face: u32,
    /// Its lone corner (slot 0..3).
    pub(crate) r: usize,
    /// Parameter of each end along its edge from the lone corner.
    pub(crate) w: [f32; 2],
    /// The two ends, object space.
    pub(crate) p: [Vec3; 2],
    /// The mesh edge of each end.
    pub(crate) edge: [u32; 2],
    /// The test's numerator at the two ends.
    pub(crate) num: [f32; 2],
    /// The test's denominator at the two ends (1 without one).
    pub(crate) den: [f32; 2],
    /// Further tests (θc, t_d) at the two ends, the first `n_extra` of them in use.
    pub(crate) extra: [[f32; 2]; 2],
    /// Number of further tests in use.
    pub(crate) n_extra: usize,
}

impl Crossing {
    /// A corner field interpolated to the two ends.
    #[inline]
    pub(crate) fn interp(&self, x: [f32; 3]) -> [f32; 2] {
        let [i0, i1, i2] = ROTATE[self.r];
        [lerp(self.w[0], x[i0], x[i1]), lerp(self.w[1], x[i0], x[i2])]
    }
}

/// The valid pieces of a crossing's segment, as parameter intervals from its first end:
/// where num and den have the same sign (rtsc's `draw_face_isoline2`, including its ordering
/// of the two zero crossings), then clipped to where each further test (linear along the
/// segment) is ≥ 0. At most two; `keep[i]` says whether piece i is one. Computed without
/// branches on the values (each division is made whether or not its result is used), so that
/// the scattered candidates of a view cost no mispredicted jumps.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pieces {
    /// [lo, hi] of each piece.
    pub(crate) lohi: [[f32; 2]; 2],
    /// Whether each piece is drawn.
    pub(crate) keep: [bool; 2],
}

/// The [`Pieces`] of a segment whose test's numerator and denominator are `num` and `den` at
/// its ends, with the first `n_extra` further tests of `extra`.
#[inline(always)]
pub(crate) fn pieces_of(
    num: [f32; 2],
    den: [f32; 2],
    extra: [[f32; 2]; 2],
    n_extra: usize,
) -> Pieces {
    let ([n1, n2], [d1, d2]) = (num, den);
    let valid1 = (n1 >= 0.0) == (d1 >= 0.0);
    let (zn, zd) = (zero_at(n1, n2), zero_at(d1, d2));
    let z1 = if (n1 >= 0.0) != (n2 >= 0.0) { zn } else { 0.0 };
    let z2 = if (d1 >= 0.0) != (d2 >= 0.0) { zd } else { 0.0 };
    // The crossings in rtsc's order: a missing first one is replaced by the second (z1 == 0
    // gives (z2, 0)), else they are sorted (z2 < z1 gives (z2, z1)). Each a select, with `&`
    // and `|` on the conditions: every loop here has a fixed trip count and every choice is a
    // select, so a loop over eight lanes of this function vectorises ([`super::lanes`]).
    let (missing, swap) = (z1 == 0.0, z2 < z1);
    let (z1, z2) = (
        if missing | swap { z2 } else { z1 },
        if missing {
            0.0
        } else if swap {
            z1
        } else {
            z2
        },
    );
    // rtsc's point list: the start if valid, each crossing (where not 0), and the end unless
    // exactly two points were listed; consecutive pairs are the valid pieces. Written out
    // by the number of points listed before the end: 0 gives no piece; 1 the piece from that
    // point to the end; 2 those two points; 3 (all) [0, z1] and [z2, 1].
    let (b1, b2) = (z1 != 0.0, z2 != 0.0);
    let listed = valid1 as u8 + b1 as u8 + b2 as u8;
    let first = if valid1 {
        0.0
    } else if b1 {
        z1
    } else {
        z2
    };
    let second = if valid1 & b1 { z1 } else { z2 };
    let mut out = Pieces {
        lohi: [[first, if listed == 1 { 1.0 } else { second }], [z2, 1.0]],
        keep: [listed >= 1, listed == 3],
    };
    for (lohi, keep) in out.lohi.iter_mut().zip(&mut out.keep) {
        let [mut lo, mut hi] = *lohi;
        // Both slots of `extra`, the ones past `n_extra` changing nothing (a fixed trip
        // count, see above).
        for (i, g) in extra.iter().enumerate() {
            let on = i < n_extra;
            let (g1, g2) = (g[0], g[1]);
            let (ok1, ok2) = (g1 >= 0.0, g2 >= 0.0);
            let s = zero_at(g1, g2);
            hi = if on & ok1 & !ok2 { hi.min(s) } else { hi };
            lo = if on & !ok1 & ok2 { lo.max(s) } else { lo };
            hi = if on & !ok1 & !ok2 { lo - 1.0 } else { hi };
        }
        // rtsc drops a piece where hi <= lo (so a NaN end keeps it).
        let empty = hi <= lo;
        *keep &= (n_extra == 0) | !empty;
        *lohi = [lo, hi];
    }
    out
}

/// Appends the valid pieces of the crossing's segment ([`pieces_of`]), faded by `fade`
/// ([`piece`]).
#[inline]
pub(crate) fn emit(kind: LineType, x: &Crossing, fade: f32, out: &mut Vec<Segment>) {
    let p = pieces_of(x.num, x.den, x.extra, x.n_extra);
    for (&[lo, hi], _) in p.lohi.iter().zip(p.keep).filter(|(_, k)| *k) {
        out.push(piece(kind, x, lo, hi, fade));
    }
}

/// The piece [lo, hi] of the crossing's segment (parameters from its first end), with
/// rtsc's fade alpha = num / (den · fade + num) at each end, or 1 without fade.
#[inline]
pub(crate) fn piece(kind: LineType, x: &Crossing, lo: f32, hi: f32, fade: f32) -> Segment {
    let end = |s: f32| -> (Vec3, u32, f32) {
        let [p, q] = x.p;
        (
            Vec3::new(lerp(s, p.x, q.x), lerp(s, p.y, q.y), lerp(s, p.z, q.z)),
            end_edge(s, x.edge),
            end_alpha(s, x.num, x.den, fade),
        )
    };
    let (a, b) = (end(lo), end(hi));
    Segment {
        kind,
        face: x.face,
        p: [a.0, b.0],
        edge: [a.1, b.1],
        alpha: [a.2, b.2],
    }
}

/// The mesh edge of a segment's point at parameter `s`: its first end's edge at 0, its
/// second's at 1, else none (an end made by cutting).
#[inline(always)]
pub(crate) fn end_edge(s: f32, edge: [u32; 2]) -> u32 {
    let e = if s == 0.0 { edge[0] } else { NO_EDGE };
    if s == 1.0 { edge[1] } else { e }
}

/// rtsc's fade at parameter `s` of a segment whose test is `num` / `den` at its ends:
/// alpha = num / (den · fade + num) clamped to [0, 1] (0 where undefined), or 1 without fade.
#[inline(always)]
pub(crate) fn end_alpha(s: f32, num: [f32; 2], den: [f32; 2], fade: f32) -> f32 {
    if fade > 0.0 {
        let n = lerp(s, num[0], num[1]);
        let d = lerp(s, den[0], den[1]);
        let a = n / (d * fade + n);
        // + 0.0 turns a -0 into 0, as the GPU's clamp gives it.
        if a.is_nan() {
            0.0
        } else {
            a.clamp(0.0, 1.0) + 0.0
        }
    } else {
        1.0
    }
}

/// Segments of one line type written without a branch per candidate: each candidate's
/// segment is stored at the end and only a kept one advances the count. The buffer keeps its
/// length between frames (no allocation once it has grown to the view's needs).
#[derive(Clone, Debug, Default)]
pub(crate) struct SegmentBuf {
    buf: Vec<Segment>,
    len: usize,
}

impl SegmentBuf {
    /// Empties the buffer and makes room for `n` segments.
    pub(crate) fn reset(&mut self, n: usize) {
        self.len = 0;
        if self.buf.len() < n {
            self.buf.resize(n, PLACEHOLDER);
        }
    }

    /// Stores `s`, kept if `keep`. At most the `n` of [`Self::reset`] calls in all.
    #[inline(always)]
    pub(crate) fn push_if(&mut self, s: Segment, keep: bool) {
        self.buf[self.len] = s;
        self.len += keep as usize;
    }

    /// The kept segments.
    pub(crate) fn as_slice(&self) -> &[Segment] {
        &self.buf[..self.len]
    }
}

/// What [`SegmentBuf`] fills its room with.
const PLACEHOLDER: Segment = Segment {
    kind: LineType::Contour,
    face: 0,
    p: [Vec3::ZERO; 2],
    edge: [NO_EDGE; 2],
    alpha: [0.0; 2],
};

/// The zero crossing of `val` (the corner values of face `f`, lone corner `r`) on the two
/// edges from that corner, with the test fields `num` and `den` (den = 1 when `None`)
/// interpolated to its ends.
#[inline(always)]
pub(crate) fn crossing(
    surf: &Surface,
    f: usize,
    r: usize,
    val: [f32; 3],
    num: [f32; 3],
    den: Option<[f32; 3]>,
) -> Crossing {
    let t = surf.faces()[f];
    let [i0, i1, i2] = ROTATE[r];
    // Zero crossings along the edges r→r+1 and r→r+2.
    let w = [zero_at(val[i0], val[i1]), zero_at(val[i0], val[i2])];
    let pos = &surf.positions();
    let (p0, p1, p2) = (
        pos[t[i0] as usize],
        pos[t[i1] as usize],
        pos[t[i2] as usize],
    );
    let fe = surf.topology().face_edges[f];
    let mut x = Crossing {
        face: f as u32,
        r,
        w,
        // [`lerp`] on each coordinate.
        p: [(1.0 - w[0]) * p0 + w[0] * p1, (1.0 - w[1]) * p0 + w[1] * p2],
        // Face edge j joins corners j and j + 1: edge r→r+1 is r, edge r→r+2 is r+2.
        edge: [fe[i0], fe[i2]],
        num: [0.0; 2],
        den: [1.0, 1.0],
        extra: [[0.0; 2]; 2],
        n_extra: 0,
    };
    x.num = x.interp(num);
    if let Some(d) = den {
        x.den = x.interp(d);
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// rtsc's `draw_face_isoline` case analysis, written out as it is there.
    fn rtsc_lone_corner(f: [f32; 3]) -> Option<usize> {
        let any_neg = f.iter().any(|&x| x < 0.0);
        let any_pos = f.iter().any(|&x| x > 0.0);
        if !(any_neg && any_pos) {
            return None;
        }
        (0..3).find(|&r| {
            let (a, b, c) = (f[r], f[(r + 1) % 3], f[(r + 2) % 3]);
            (a < 0.0 && b >= 0.0 && c >= 0.0) || (a > 0.0 && b <= 0.0 && c <= 0.0)
        })
    }

    #[test]
    fn lone_corner_matches_rtsc_case_analysis() {
        let vals = [-1.0f32, -0.0, 0.0, 2.0, f32::NAN];
        for a in vals {
            for b in vals {
                for c in vals {
                    let f = [a, b, c];
                    assert_eq!(lone_corner(f), rtsc_lone_corner(f), "{f:?}");
                }
            }
        }
    }
}
