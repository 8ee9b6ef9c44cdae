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
/// f is strictly positive somewhere and strictly negative somewhere. A table indexed by the
/// masks of positive and negative corners; a NaN anywhere gives none.
#[inline(always)]
pub(crate) fn lone_corner(f: [f32; 3]) -> Option<usize> {
    let pos = (f[0] > 0.0) as usize | ((f[1] > 0.0) as usize) << 1 | ((f[2] > 0.0) as usize) << 2;
    let neg = (f[0] < 0.0) as usize | ((f[1] < 0.0) as usize) << 1 | ((f[2] < 0.0) as usize) << 2;
    let nan = f[0].is_nan() | f[1].is_nan() | f[2].is_nan();
    let r = LONE_CORNER[pos | neg << 3];
    (!nan && r < 3).then_some(r as usize)
}

/// The corners of a face starting from corner r: (r, r + 1, r + 2) mod 3.
pub(crate) const ROTATE: [[usize; 3]; 3] = [[0, 1, 2], [1, 2, 0], [2, 0, 1]];

/// [`lone_corner`]'s table: entry `pos | neg << 3` is the lone corner, or 3 for none.
const LONE_CORNER: [u8; 64] = {
    let mut t = [3u8; 64];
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
        [
            (1.0 - self.w[0]) * x[i0] + self.w[0] * x[i1],
            (1.0 - self.w[1]) * x[i0] + self.w[1] * x[i2],
        ]
    }
}

/// Emits the valid pieces of the crossing's segment: where num and den have the same sign
/// (rtsc's `draw_face_isoline2`, including its ordering of the two zero crossings), then
/// clipped to where each further test (linear along the segment) is ≥ 0.
pub(crate) fn emit(kind: LineType, x: &Crossing, fade: f32, out: &mut Vec<Segment>) {
    let extra = &x.extra[..x.n_extra];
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
    // rtsc's point list: the start if valid, each crossing, and the end unless exactly two
    // points were listed; consecutive pairs are the valid pieces.
    let mut pts = [0.0f32, z1, z2, 1.0];
    let mut n = valid1 as usize;
    pts[n] = z1;
    n += (z1 != 0.0) as usize;
    pts[n] = z2;
    n += (z2 != 0.0) as usize;
    pts[n] = 1.0;
    n += (n != 2) as usize;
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
        push_piece(kind, x, lo, hi, fade, out);
    }
}

/// Appends the piece [lo, hi] of the crossing's segment (parameters from its first end),
/// with rtsc's fade alpha = num / (den · fade + num) at each end, or 1 without fade.
#[inline]
pub(crate) fn push_piece(
    kind: LineType,
    x: &Crossing,
    lo: f32,
    hi: f32,
    fade: f32,
    out: &mut Vec<Segment>,
) {
    let ([n1, n2], [d1, d2]) = (x.num, x.den);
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
            // + 0.0 turns a -0 into 0, as the GPU's clamp gives it.
            if a.is_nan() {
                0.0
            } else {
                a.clamp(0.0, 1.0) + 0.0
            }
        } else {
            1.0
        };
        (p, edge, alpha)
    };
    let (a, b) = (end(lo), end(hi));
    out.push(Segment {
        kind,
        face: x.face,
        p: [a.0, b.0],
        edge: [a.1, b.1],
        alpha: [a.2, b.2],
    });
}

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
    // Zero crossing t = f(a) / (f(a) - f(b)) along the edges r→r+1 and r→r+2.
    let w = [val[i0] / (val[i0] - val[i1]), val[i0] / (val[i0] - val[i2])];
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
    fn lone_corner_table_matches_rtsc_case_analysis() {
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
