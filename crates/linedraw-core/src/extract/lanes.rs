//! Contours and suggestive contours of the candidate faces, eight at a time (the per-face
//! extraction's hot loop; [`super::face`] lists the candidates).
//!
//! Each lane is one face and runs the scalar formulas of [`super::crossing`] (the lone corner,
//! the zero crossings, rtsc's pieces and fade) on values gathered into arrays, one array per
//! quantity: written as loops over the lanes of branch-free scalar code, which the compiler
//! turns into vector instructions. The gathers and the final stores stay scalar. Every lane's
//! arithmetic is the scalar path's, operation for operation, so the segments are bit for bit
//! those of [`super::crossing::crossing`] and [`super::crossing::emit`] (tested below).

// Index loops over the lanes are the form the compiler vectorises.
#![allow(clippy::needless_range_loop)]

use crate::extract::crossing::{
    ROTATE, SegmentBuf, end_alpha, end_edge, lerp, lone_corner_of_key, pieces_of, sign_bits,
    zero_at,
};
use crate::lines::{LineType, Segment};
use crate::prefetch;
use crate::prepare::lanes::{LANES, avx2_twin};
use glam::Vec3;

/// Which line the candidates carry, with the suggestive contour's tests.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Line {
    /// The zero of n·v where κr ≥ 0.
    Contour,
    /// The zero of κr where sctest_num / n·v > 0, faded by `fade`; where n·v < cos θc
    /// (`theta_c`) and the t_d test holds (`td`) when those are on.
    Suggestive {
        fade: f32,
        theta_c: Option<f32>,
        td: bool,
    },
}

/// The mesh data the candidates are read from.
#[derive(Clone, Copy)]
pub(crate) struct Mesh<'a> {
    pub(crate) faces: &'a [[u32; 3]],
    pub(crate) positions: &'a [Vec3],
    pub(crate) face_edges: &'a [[u32; 3]],
    /// `[ndotv, kr, sctest_num, td_test]` per vertex ([`crate::view::ViewFields::values`]).
    pub(crate) vals: &'a [[f32; 4]],
}

/// Appends to `out` the segments of `line` on the faces `base + c` for each `c` of `cands`, in
/// that order; `out` needs room for two a face.
pub(crate) fn extract(
    mesh: Mesh,
    line: Line,
    base: usize,
    cands: &[u32],
    out: &mut SegmentBuf,
    avx2: bool,
) {
    if avx2 {
        // SAFETY: the caller checked that this CPU runs AVX2
        // ([`crate::prepare::lanes::has_avx2`]).
        unsafe { extract_avx2(mesh, line, base, cands, out) }
    } else {
        extract_plain(mesh, line, base, cands, out)
    }
}

avx2_twin!(extract_avx2 = extract_plain(mesh: Mesh, line: Line, base: usize, cands: &[u32], out: &mut SegmentBuf));

/// [`extract`] in the instructions the target has everywhere.
#[inline(always)]
fn extract_plain(mesh: Mesh, line: Line, base: usize, cands: &[u32], out: &mut SegmentBuf) {
    for (b, block) in cands.chunks(LANES).enumerate() {
        // The next block's scattered data asked for while this one computes: its faces'
        // edge ids, and their corners' fields and positions (the faces themselves were just
        // read by the sign scan).
        for &c in prefetch::ahead(cands, (b + 1) * LANES, LANES) {
            let f = base + c as usize;
            prefetch::hint(mesh.face_edges.get(f));
            if let Some(t) = mesh.faces.get(f) {
                for &v in t {
                    prefetch::hint(mesh.vals.get(v as usize));
                    prefetch::hint(mesh.positions.get(v as usize));
                }
            }
        }
        match line {
            Line::Contour => lanes::<false>(mesh, None, false, 0.0, base, block, out),
            Line::Suggestive { fade, theta_c, td } => {
                lanes::<true>(mesh, theta_c, td, fade, base, block, out)
            }
        }
    }
}

type Lf = [f32; LANES];

/// One block of at most [`LANES`] candidates; `SC` picks the suggestive contour (else the
/// contour). Lanes past the block's end repeat its first face and are dropped.
#[inline(always)]
fn lanes<const SC: bool>(
    mesh: Mesh,
    theta_c: Option<f32>,
    td: bool,
    fade: f32,
    base: usize,
    block: &[u32],
    out: &mut SegmentBuf,
) {
    // The contour is the zero of n·v tested by κr (den 1); the suggestive contour the zero of
    // κr tested by sctest_num / n·v.
    let (iv, inum) = if SC { (1, 2) } else { (0, 1) };
    // Each lane's face and the main field at its corners, then its lone corner.
    let mut face = [0usize; LANES];
    let mut val = [[0.0f32; LANES]; 3];
    for l in 0..LANES {
        let f = base + *block.get(l).unwrap_or(&block[0]) as usize;
        face[l] = f;
        let t = mesh.faces[f];
        for j in 0..3 {
            val[j][l] = mesh.vals[t[j] as usize][iv];
        }
    }
    // The sign patterns in vector lanes, then each lane's table entry.
    let mut key = [0u32; LANES];
    for j in 0..3 {
        for l in 0..LANES {
            key[l] |= sign_bits(val[j][l], j);
        }
    }
    let mut lone = [0usize; LANES];
    for l in 0..LANES {
        lone[l] = lone_corner_of_key(key[l]);
    }
    // Gather, from the lone corner r on (corners r, r + 1, r + 2): the fields, the positions,
    // and the edges r→r+1 and r→r+2 (face edge j joins corners j and j + 1: those are edges
    // r and r + 2).
    let mut v = [[[0.0f32; LANES]; 3]; 4];
    let nq = if SC { 3 + td as usize } else { 2 };
    let mut p = [[[0.0f32; LANES]; 3]; 3];
    let mut edge = [[0u32; LANES]; 2];
    for l in 0..LANES {
        let f = face[l];
        let rot = ROTATE[lone[l].min(2)];
        let (t, e) = (mesh.faces[f], mesh.face_edges[f]);
        for (j, &c) in rot.iter().enumerate() {
            let x = mesh.vals[t[c] as usize];
            // Only the fields the line reads: n·v and κr, and for the suggestive contour
            // sctest_num and (with its test on) td_test.
            for (q, vq) in v.iter_mut().enumerate().take(nq) {
                vq[j][l] = x[q];
            }
            let y = mesh.positions[t[c] as usize];
            (p[0][j][l], p[1][j][l], p[2][j][l]) = (y.x, y.y, y.z);
        }
        (edge[0][l], edge[1][l]) = (e[rot[0]], e[rot[2]]);
    }
    // The crossing of each lane: the two zeros, the tests and points at the two ends.
    let mut ok = [false; LANES];
    let mut num = [[0.0f32; LANES]; 2];
    let mut den = [[0.0f32; LANES]; 2];
    let mut extra = [[[0.0f32; LANES]; 2]; 2];
    let mut ends = [[[0.0f32; LANES]; 3]; 2];
    let corner = |a: &[Lf; 3], l: usize| [a[0][l], a[1][l], a[2][l]];
    for l in 0..LANES {
        let nd = corner(&v[0], l);
        let tn = corner(&v[inum], l);
        // rtsc's second quick reject of the suggestive contour (the first is in the sign
        // bits): num ≥ 0 and den ≤ 0 at every corner.
        let reject = SC
            & ((tn[0] >= 0.0) & (nd[0] <= 0.0))
            & ((tn[1] >= 0.0) & (nd[1] <= 0.0))
            & ((tn[2] >= 0.0) & (nd[2] <= 0.0));
        ok[l] = (lone[l] < 3) & !reject & (l < block.len());
        let [a0, a1, a2] = corner(&v[iv], l);
        let (w0, w1) = (zero_at(a0, a1), zero_at(a0, a2));
        let along = |x: [f32; 3]| [lerp(w0, x[0], x[1]), lerp(w1, x[0], x[2])];
        [num[0][l], num[1][l]] = along(tn);
        [den[0][l], den[1][l]] = if SC { along(nd) } else { [1.0, 1.0] };
        // The further tests, in this order where on: θ > θc ⇔ n·v < cos θc, then t_d.
        let ct = theta_c.unwrap_or(0.0);
        let g_theta = along([ct - nd[0], ct - nd[1], ct - nd[2]]);
        let g_td = along(corner(&v[3], l));
        let g0 = if theta_c.is_some() { g_theta } else { g_td };
        [extra[0][0][l], extra[0][1][l]] = g0;
        [extra[1][0][l], extra[1][1][l]] = g_td;
        for c in 0..3 {
            [ends[0][c][l], ends[1][c][l]] = along(corner(&p[c], l));
        }
    }
    // rtsc's pieces of each lane's segment, and their ends: points, edges, fades.
    let n_extra = if SC {
        theta_c.is_some() as usize + td as usize
    } else {
        0
    };
    let mut lohi = [[[0.0f32; LANES]; 2]; 2];
    let mut keep = [[false; LANES]; 2];
    for l in 0..LANES {
        let g = [
            [extra[0][0][l], extra[0][1][l]],
            [extra[1][0][l], extra[1][1][l]],
        ];
        let pc = pieces_of([num[0][l], num[1][l]], [den[0][l], den[1][l]], g, n_extra);
        for k in 0..2 {
            [lohi[k][0][l], lohi[k][1][l]] = pc.lohi[k];
            keep[k][l] = pc.keep[k] & ok[l];
        }
    }
    let mut q = [[[[0.0f32; LANES]; 3]; 2]; 2];
    let mut qe = [[[0u32; LANES]; 2]; 2];
    let mut qa = [[[0.0f32; LANES]; 2]; 2];
    for k in 0..2 {
        for e in 0..2 {
            for l in 0..LANES {
                let s = lohi[k][e][l];
                for c in 0..3 {
                    q[k][e][c][l] = lerp(s, ends[0][c][l], ends[1][c][l]);
                }
                qe[k][e][l] = end_edge(s, [edge[0][l], edge[1][l]]);
                qa[k][e][l] = end_alpha(
                    s,
                    [num[0][l], num[1][l]],
                    [den[0][l], den[1][l]],
                    if SC { fade } else { 0.0 },
                );
            }
        }
    }
    // Store: each lane's first piece, and its second where it has one.
    let kind = if SC {
        LineType::Suggestive
    } else {
        LineType::Contour
    };
    let seg = |k: usize, l: usize| {
        let pt = |e: usize| Vec3::new(q[k][e][0][l], q[k][e][1][l], q[k][e][2][l]);
        Segment {
            kind,
            face: face[l] as u32,
            p: [pt(0), pt(1)],
            edge: [qe[k][0][l], qe[k][1][l]],
            alpha: [qa[k][0][l], qa[k][1][l]],
        }
    };
    for l in 0..block.len() {
        out.push_if(seg(0, l), keep[0][l]);
        if keep[1][l] {
            out.push_if(seg(1, l), true);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::extract::crossing::{Crossing, crossing, lone_corner};
    use crate::mesh::shapes;
    use crate::prepare::Surface;
    use crate::view::camera::{View, Viewpoint};
    use crate::view::{FieldParams, ViewFields};

    /// rtsc's `draw_face_isoline2` cut as it is written there: a list of points (the start if
    /// valid, each crossing, the end unless exactly two were listed), then each consecutive
    /// pair clipped by the further tests, faded at its ends.
    fn rtsc_emit(kind: LineType, x: &Crossing, fade: f32, out: &mut Vec<Segment>) {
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
        let mut pts = vec![];
        if valid1 {
            pts.push(0.0);
        }
        if z1 != 0.0 {
            pts.push(z1);
        }
        if z2 != 0.0 {
            pts.push(z2);
        }
        if pts.len() != 2 {
            pts.push(1.0);
        }
        for piece in pts.chunks_exact(2) {
            let (mut lo, mut hi) = (piece[0], piece[1]);
            for g in &x.extra[..x.n_extra] {
                let ok1 = g[0] >= 0.0;
                if ok1 != (g[1] >= 0.0) {
                    let s = g[0] / (g[0] - g[1]);
                    if ok1 { hi = hi.min(s) } else { lo = lo.max(s) }
                } else if !ok1 {
                    hi = lo - 1.0;
                }
            }
            if x.n_extra > 0 && hi <= lo {
                continue;
            }
            let end = |s: f32| {
                let p = (1.0 - s) * x.p[0] + s * x.p[1];
                let e = match s {
                    0.0 => x.edge[0],
                    1.0 => x.edge[1],
                    _ => crate::lines::NO_EDGE,
                };
                // The fade is the scalar path's own (the cut is what is tested here).
                let a = end_alpha(s, x.num, x.den, fade);
                (p, e, a)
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
    }

    /// Every face, one at a time, through the scalar crossing and rtsc's cut.
    fn scalar(surf: &Surface, vals: &[[f32; 4]], line: Line) -> Vec<Segment> {
        let mut out = vec![];
        for (f, t) in surf.faces().iter().enumerate() {
            let v = t.map(|i| vals[i as usize]);
            let field = |q: usize| [v[0][q], v[1][q], v[2][q]];
            let (nd, kr, num) = (field(0), field(1), field(2));
            match line {
                Line::Contour => {
                    if let Some(r) = lone_corner(nd) {
                        let x = crossing(surf, f, r, nd, kr, None);
                        rtsc_emit(LineType::Contour, &x, 0.0, &mut out);
                    }
                }
                Line::Suggestive { fade, theta_c, td } => {
                    if (0..3).all(|i| num[i] >= 0.0 && nd[i] <= 0.0) {
                        continue;
                    }
                    if let Some(r) = lone_corner(kr) {
                        let mut x = crossing(surf, f, r, kr, num, Some(nd));
                        if let Some(ct) = theta_c {
                            x.extra[x.n_extra] = x.interp(nd.map(|n| ct - n));
                            x.n_extra += 1;
                        }
                        if td {
                            x.extra[x.n_extra] = x.interp(field(3));
                            x.n_extra += 1;
                        }
                        rtsc_emit(LineType::Suggestive, &x, fade, &mut out);
                    }
                }
            }
        }
        out
    }

    #[test]
    fn lanes_equal_the_scalar_path_bit_for_bit() {
        let surf = Surface::prepare(shapes::builtin_swirl());
        let c = surf.bsphere().center;
        let r = surf.bsphere().radius;
        let view = View::of(
            &surf,
            Viewpoint::Eye(c + glam::Vec3::new(0.6, 0.8, 2.5) * r),
        );
        let mut fields = ViewFields::default();
        fields.compute(&surf, &view, FieldParams::default());
        // Fields with exact zeros and a NaN at some corners as well as the view's own.
        let mut odd = fields.values.clone();
        for (i, v) in odd.iter_mut().enumerate() {
            match i % 17 {
                3 => v[0] = 0.0,
                5 => v[1] = -0.0,
                7 => v[2] = 0.0,
                11 if i % 2 == 0 => v[1] = f32::NAN,
                _ => {}
            }
        }
        let mesh = |vals| Mesh {
            faces: surf.faces(),
            positions: surf.positions(),
            face_edges: &surf.topology().face_edges,
            vals,
        };
        let all: Vec<u32> = (0..surf.faces().len() as u32).collect();
        let lines = [
            Line::Contour,
            Line::Suggestive {
                fade: 0.0,
                theta_c: None,
                td: false,
            },
            Line::Suggestive {
                fade: 0.03,
                theta_c: Some(0.2),
                td: true,
            },
            Line::Suggestive {
                fade: 0.03,
                theta_c: None,
                td: true,
            },
        ];
        let mut total = 0;
        for vals in [&fields.values, &odd] {
            for line in lines {
                let want = scalar(&surf, vals, line);
                for avx2 in [false, crate::prepare::lanes::has_avx2()] {
                    let mut buf = SegmentBuf::default();
                    buf.reset(2 * all.len());
                    extract(mesh(vals), line, 0, &all, &mut buf, avx2);
                    let got = buf.as_slice();
                    assert_eq!(got.len(), want.len(), "{line:?}");
                    for (g, w) in got.iter().zip(&want) {
                        let bits = |s: &Segment| {
                            (
                                s.kind,
                                s.face,
                                s.p.map(|p| p.to_array().map(f32::to_bits)),
                                s.edge,
                                s.alpha.map(f32::to_bits),
                            )
                        };
                        assert_eq!(bits(g), bits(w), "{line:?}");
                    }
                }
                total += want.len();
            }
        }
        assert!(total > 1000, "the views carry lines: {total}");
    }
}
