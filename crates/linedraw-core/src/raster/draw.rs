//! Drawing pieces into pixels: shading, anti-aliased lines, PNG encoding.

use super::dash::chain_pieces;
use super::depth::NO_FACE;
#[cfg(target_arch = "x86_64")]
use super::sse;
use super::{
    DepthBuffer, DrawOptions, HiddenLines, Piece, Shading, SurfaceRef, ceil_f32, floor_f32,
};
use crate::lines::LineType;
use crate::view::camera::{Camera, Viewpoint};
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use std::cell::Cell;

/// Rows of pixels drawn together by one task.
const BAND_ROWS: usize = 16;

/// Length of a dash and of a gap of dashed hidden lines, pixels along the line.
const DASH_PX: f32 = 4.0;

/// Gray levels of shading: `GRAY_MIN + GRAY_RANGE |n·v|`.
const GRAY_MIN: f32 = 0.35;
const GRAY_RANGE: f32 = 0.6;

/// A piece prepared for drawing.
#[derive(Clone, Copy, Debug)]
struct Stroke {
    a: Vec2,
    d: Vec2,
    inv_len2: f32,
    alpha: [f32; 2],
    opacity: f32,
    /// Dash phase at `a` and its rate per unit of t (±length), if dashed.
    dash: Option<(f32, f32)>,
}

fn clamp01(x: f32) -> f32 {
    if x > 0.0 { x.min(1.0) } else { 0.0 }
}

/// Working memory of [`draw_rgb`], kept between drawings: the strokes per line type and their
/// bins per band of rows.
#[derive(Debug, Default)]
pub(super) struct DrawScratch {
    strokes: [Vec<Stroke>; LineType::COUNT],
    bins: [Vec<Vec<u32>>; LineType::COUNT],
}

/// Draws the image into `out` (resized to `3 * width * height` bytes): RGB8, row by row from
/// the top. `screen` holds the surface's positions projected by `camera` (pixels and depth),
/// as the depth pass used them.
#[allow(clippy::too_many_arguments)]
pub(super) fn draw_rgb(
    surf: &SurfaceRef,
    screen: &[Vec3],
    depth: &DepthBuffer,
    pieces: &[Piece],
    camera: &Camera,
    opts: &DrawOptions,
    scratch: &mut DrawScratch,
    out: &mut Vec<u8>,
) {
    let (w, h) = (depth.width() as usize, depth.height() as usize);
    let style = &opts.style;
    let bg = style.background.map(|c| c as f32 / 255.0);
    // Every byte is written below.
    if out.len() != w * h * 3 {
        out.clear();
        out.resize(w * h * 3, 0);
    }
    if w == 0 || h == 0 {
        return;
    }

    // Strokes per line type.
    let dashes = dash_phases(pieces, opts.hidden);
    let DrawScratch { strokes, bins } = scratch;
    strokes.iter_mut().for_each(Vec::clear);
    for (i, p) in pieces.iter().enumerate() {
        let opacity = if p.visible {
            1.0
        } else if opts.hidden == HiddenLines::None {
            continue;
        } else {
            clamp01(style.hidden_opacity)
        };
        let (a, b) = (p.a.truncate(), p.b.truncate());
        if !(a.is_finite() && b.is_finite()) || opacity <= 0.0 {
            continue;
        }
        let alpha = p.alpha.map(clamp01);
        if alpha[0] <= 0.0 && alpha[1] <= 0.0 {
            continue;
        }
        let d = b - a;
        let l2 = d.length_squared();
        strokes[p.kind as usize].push(Stroke {
            a,
            d,
            inv_len2: if l2 > 1e-12 { 1.0 / l2 } else { 0.0 },
            alpha,
            opacity,
            dash: dashes.as_ref().and_then(|v| v[i]),
        });
    }

    // Bin strokes into bands of rows.
    let nbands = h.div_ceil(BAND_ROWS);
    let mut radius = [0.0f32; LineType::COUNT];
    for k in LineType::ALL {
        let t = k as usize;
        let lw = style.for_kind(k).width_px;
        radius[t] = if lw > 0.0 {
            (0.5 * lw).clamp(0.5, 1e4)
        } else {
            0.0
        };
        bins[t].resize_with(nbands, Vec::new);
        bins[t].truncate(nbands);
        bins[t].iter_mut().for_each(Vec::clear);
        if radius[t] == 0.0 {
            continue;
        }
        let pad = radius[t] + 1.0;
        for (s, st) in strokes[t].iter().enumerate() {
            let b = st.a + st.d;
            let ymin = st.a.y.min(b.y) - pad;
            let ymax = st.a.y.max(b.y) + pad;
            if ymax < 0.0 || ymin > h as f32 {
                continue;
            }
            let b0 = (ymin.max(0.0) as usize / BAND_ROWS).min(nbands - 1);
            let b1 = (ymax.min(h as f32) as usize / BAND_ROWS).min(nbands - 1);
            for bin in &mut bins[t][b0..=b1] {
                bin.push(s as u32);
            }
        }
    }

    let shader = (opts.shading != Shading::None).then(|| Shader {
        surf,
        screen,
        depth,
        view: camera.viewpoint(),
        perspective: camera.projector().is_perspective(),
        shading: opts.shading,
    });
    // Each band of rows is drawn in its own canvas (linear RGB in [0, 1]) and written out.
    // Without shading, only the columns that strokes reach differ from the background.
    let bg8 = bg.map(to_u8);
    let bg_row: Vec<u8> = (0..w).flat_map(|_| bg8).collect();
    out.par_chunks_mut(3 * w * BAND_ROWS)
        .enumerate()
        .for_each(|(band, o)| {
            let j0 = band * BAND_ROWS;
            let nrows = o.len() / (3 * w);
            with_band_buffers(|canvas, cov| {
                let n = nrows * w;
                canvas.clear();
                canvas.resize(n, bg);
                // Every coverage value is 0 outside the columns being drawn.
                cov.clear();
                cov.resize(n, 0.0);
                // Columns that may differ from the background.
                let mut dirty: Option<(usize, usize)> = None;
                if let Some(sh) = &shader {
                    for (r, row) in canvas.chunks_mut(w).enumerate() {
                        sh.shade_row(j0 + r, row);
                    }
                    dirty = Some((0, w - 1));
                }
                for k in LineType::DRAW_ORDER {
                    let t = k as usize;
                    let bin = &bins[t][band];
                    if bin.is_empty() {
                        continue;
                    }
                    let ls = style.for_kind(k);
                    let thin = ls.width_px.min(1.0);
                    let mut cols: Option<(usize, usize)> = None;
                    for &s in bin {
                        let c = draw_stroke(
                            &strokes[t][s as usize],
                            radius[t],
                            thin,
                            j0,
                            nrows,
                            w,
                            cov,
                        );
                        cols = union(cols, c);
                    }
                    let Some((x0, x1)) = cols else {
                        continue;
                    };
                    dirty = union(dirty, cols);
                    let col = ls.color.map(|c| c as f32 / 255.0);
                    for (prow, crow) in canvas.chunks_mut(w).zip(cov.chunks_mut(w)) {
                        for (px, c) in prow[x0..=x1].iter_mut().zip(&mut crow[x0..=x1]) {
                            if *c > 0.0 {
                                for ch in 0..3 {
                                    px[ch] += (col[ch] - px[ch]) * *c;
                                }
                            }
                            *c = 0.0;
                        }
                    }
                }
                for (orow, crow) in o.chunks_mut(3 * w).zip(canvas.chunks(w)) {
                    orow.copy_from_slice(&bg_row);
                    if let Some((x0, x1)) = dirty {
                        let orow = &mut orow[3 * x0..3 * (x1 + 1)];
                        for (o, c) in orow.chunks_exact_mut(3).zip(&crow[x0..=x1]) {
                            for ch in 0..3 {
                                o[ch] = to_u8(c[ch]);
                            }
                        }
                    }
                }
            });
        });
}

/// A linear value in [0, 1] (clamped) as 8 bits.
#[inline]
fn to_u8(c: f32) -> u8 {
    (clamp01(c) * 255.0 + 0.5) as u8
}

/// The smallest column range holding both.
fn union(a: Option<(usize, usize)>, b: Option<(usize, usize)>) -> Option<(usize, usize)> {
    match (a, b) {
        (Some(a), Some(b)) => Some((a.0.min(b.0), a.1.max(b.1))),
        (a, None) => a,
        (None, b) => b,
    }
}

thread_local! {
    /// A band's canvas and coverage, kept by each thread for its next band (taken out while
    /// in use).
    static BAND_BUFFERS: Cell<Option<BandBuffers>> = const { Cell::new(None) };
}

type BandBuffers = (Vec<[f32; 3]>, Vec<f32>);

/// Runs `f` with this thread's band canvas and coverage buffers.
fn with_band_buffers(f: impl FnOnce(&mut Vec<[f32; 3]>, &mut Vec<f32>)) {
    let (mut canvas, mut cov) = BAND_BUFFERS.with(Cell::take).unwrap_or_default();
    f(&mut canvas, &mut cov);
    BAND_BUFFERS.with(|c| c.set(Some((canvas, cov))));
}

/// Adds the stroke's coverage (max per pixel) to the band's coverage buffer, which holds rows
/// `j0 .. j0 + nrows` of width `w`. Returns the columns it may have changed (inclusive), if any.
fn draw_stroke(
    st: &Stroke,
    r: f32,
    thin: f32,
    j0: usize,
    nrows: usize,
    w: usize,
    cov: &mut [f32],
) -> Option<(usize, usize)> {
    let pad = r + 1.0;
    let (ya, yb) = (j0 as f32 - pad, (j0 + nrows) as f32 + pad);
    // Clip the segment to the band's rows (with padding) to get a tight x range.
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    if st.d.y.abs() > 1e-12 {
        let (ta, tb) = ((ya - st.a.y) / st.d.y, (yb - st.a.y) / st.d.y);
        t0 = t0.max(ta.min(tb));
        t1 = t1.min(ta.max(tb));
        if t0 > t1 {
            return None;
        }
    } else if st.a.y < ya || st.a.y > yb {
        return None;
    }
    let (xa, xb) = (st.a.x + st.d.x * t0, st.a.x + st.d.x * t1);
    let xmin = floor_f32(xa.min(xb) - pad).max(0.0);
    let xmax = ceil_f32(xa.max(xb) + pad).min(w as f32 - 1.0);
    if xmin.is_nan() || xmax.is_nan() || xmin > xmax {
        return None;
    }
    let ymin = floor_f32(st.a.y.min(st.a.y + st.d.y) - pad).max(j0 as f32);
    let ymax = ceil_f32(st.a.y.max(st.a.y + st.d.y) + pad).min((j0 + nrows) as f32 - 1.0);
    if ymin.is_nan() || ymax.is_nan() || ymin > ymax {
        return None;
    }
    let (i0, i1) = (xmin as usize, xmax as usize);
    for j in ymin as usize..=ymax as usize {
        let cy = j as f32 + 0.5;
        let row = &mut cov[(j - j0) * w..(j - j0 + 1) * w];
        cover_row::<true>(row, i0, i1, cy, st, r, thin);
    }
    Some((i0, i1))
}

/// Raises pixels `i0..=i1` of a row of coverage (centres at height `cy`) to the stroke's
/// [`coverage`] where that is higher. With `WIDE`, on x86-64, undashed strokes go four pixels
/// at a time ([`cover4`]): the same values either way.
#[inline(always)]
fn cover_row<const WIDE: bool>(
    row: &mut [f32],
    i0: usize,
    i1: usize,
    cy: f32,
    st: &Stroke,
    r: f32,
    thin: f32,
) {
    #[cfg(target_arch = "x86_64")]
    let i = if WIDE && st.dash.is_none() {
        cover4(row, i0, i1, cy, st, r, thin)
    } else {
        i0
    };
    #[cfg(not(target_arch = "x86_64"))]
    let i = i0;
    for (i, c) in row.iter_mut().enumerate().take(i1 + 1).skip(i) {
        let v = coverage(st, r, thin, i, cy);
        if v > *c {
            *c = v;
        }
    }
}

/// The stroke's coverage of pixel (i, row centre `cy`): full within `r` of the segment, a
/// one-pixel ramp outside, scaled by `thin`, the opacity, the alpha along the stroke and the
/// dash pattern; zero or below where it does not reach the pixel centre.
#[inline(always)]
fn coverage(st: &Stroke, r: f32, thin: f32, i: usize, cy: f32) -> f32 {
    let p = Vec2::new(i as f32 + 0.5, cy) - st.a;
    let tu = p.dot(st.d) * st.inv_len2;
    let t = clamp01(tu);
    let dist = (p - st.d * t).length();
    let mut v = r + 0.5 - dist;
    if v <= 0.0 {
        return v;
    }
    v = v.min(1.0) * thin;
    v *= st.opacity * (st.alpha[0] + (st.alpha[1] - st.alpha[0]) * t);
    if let Some((phase, rate)) = st.dash {
        // Unclamped, so that the caps beyond the ends follow the pattern of the line
        // going on into the next piece.
        v *= dash_mask(phase + rate * tu);
    }
    v
}

/// [`coverage`] of an undashed stroke, kept where above the row's, four pixels at a time
/// (SSE2, which every x86-64 CPU has) from `i0` while four pixels from there lie in the row;
/// returns the first pixel left (`i1 + 1` when all are done). Each lane computes
/// [`coverage`]'s operations in its order (glam's `Vec2` is plain `f32` arithmetic; `min`
/// returns its other operand for NaN, as `f32::min` does), so every pixel gets the same bits.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn cover4(row: &mut [f32], i0: usize, i1: usize, cy: f32, st: &Stroke, r: f32, thin: f32) -> usize {
    use std::arch::x86_64::*;
    // SAFETY: SSE2 is part of x86-64 (the intrinsics need no check); every load and store is
    // of four lanes from i with i + 4 <= row.len(), checked by the loop condition.
    unsafe {
        let (zero, one) = (_mm_setzero_ps(), _mm_set1_ps(1.0));
        let (ax, ay) = (_mm_set1_ps(st.a.x), _mm_set1_ps(st.a.y));
        let (dx, dy) = (_mm_set1_ps(st.d.x), _mm_set1_ps(st.d.y));
        let inv_len2 = _mm_set1_ps(st.inv_len2);
        let py = _mm_sub_ps(_mm_set1_ps(cy), ay);
        let reach = _mm_set1_ps(r + 0.5);
        let thin = _mm_set1_ps(thin);
        let opacity = _mm_set1_ps(st.opacity);
        let (a0, da) = (
            _mm_set1_ps(st.alpha[0]),
            _mm_set1_ps(st.alpha[1] - st.alpha[0]),
        );
        let end = _mm_set1_epi32(i1 as i32 + 1);
        let mut i = i0;
        while i <= i1 && i + 4 <= row.len() {
            let (valid, cx) = sse::centres(i, end);
            let px = _mm_sub_ps(cx, ax);
            let tu = _mm_mul_ps(_mm_add_ps(_mm_mul_ps(px, dx), _mm_mul_ps(py, dy)), inv_len2);
            // clamp01: min(tu, 1) where tu > 0, else 0.
            let t = _mm_and_ps(_mm_cmpgt_ps(tu, zero), _mm_min_ps(tu, one));
            let (qx, qy) = (
                _mm_sub_ps(px, _mm_mul_ps(dx, t)),
                _mm_sub_ps(py, _mm_mul_ps(dy, t)),
            );
            let dist = _mm_sqrt_ps(_mm_add_ps(_mm_mul_ps(qx, qx), _mm_mul_ps(qy, qy)));
            let v = _mm_sub_ps(reach, dist);
            // Not `v <= 0` (NaN goes on, as in `coverage`).
            let reaches = _mm_andnot_ps(_mm_cmple_ps(v, zero), valid);
            if _mm_movemask_ps(reaches) != 0 {
                let v = _mm_mul_ps(_mm_min_ps(v, one), thin);
                let v = _mm_mul_ps(v, _mm_mul_ps(opacity, _mm_add_ps(a0, _mm_mul_ps(da, t))));
                let cp = row.as_mut_ptr().add(i);
                let old = _mm_loadu_ps(cp);
                let keep = _mm_and_ps(reaches, _mm_cmpgt_ps(v, old));
                _mm_storeu_ps(cp, sse::select(keep, v, old));
            }
            i += 4;
        }
        i.min(i1 + 1)
    }
}

/// Dash pattern at arc length `s`: 1 on dashes, 0 in gaps, a one-pixel ramp between.
fn dash_mask(s: f32) -> f32 {
    let u = s.rem_euclid(2.0 * DASH_PX);
    if u < DASH_PX {
        clamp01(u.min(DASH_PX - u) + 0.5)
    } else {
        clamp01(0.5 - (u - DASH_PX).min(2.0 * DASH_PX - u))
    }
}

/// For dashed hidden lines: per piece, the dash phase at its start `a` and its rate per unit of
/// the piece parameter, measured along chains of hidden pieces so that dashes run on across
/// pieces.
fn dash_phases(pieces: &[Piece], hidden: HiddenLines) -> Option<Vec<Option<(f32, f32)>>> {
    if hidden != HiddenLines::Dashed {
        return None;
    }
    let mut out = vec![None; pieces.len()];
    for chain in chain_pieces(pieces) {
        if pieces[chain[0].piece].visible {
            continue;
        }
        let mut s = 0.0f32;
        for l in chain {
            let p = &pieces[l.piece];
            let len = (p.b.truncate() - p.a.truncate()).length();
            out[l.piece] = Some(if l.reversed {
                (s + len, -len)
            } else {
                (s, len)
            });
            s += len;
        }
    }
    Some(out)
}

/// What shading a row of pixels needs.
struct Shader<'a> {
    surf: &'a SurfaceRef<'a>,
    /// Positions projected to pixels and depth.
    screen: &'a [Vec3],
    depth: &'a DepthBuffer,
    view: Viewpoint,
    perspective: bool,
    shading: Shading,
}

impl Shader<'_> {
    /// Paints the shaded surface into row `j` of the canvas (pixels the depth buffer covers).
    fn shade_row(&self, j: usize, row: &mut [[f32; 3]]) {
        let (surf, screen, view, perspective, shading) = (
            self.surf,
            self.screen,
            self.view,
            self.perspective,
            self.shading,
        );
        for (i, px) in row.iter_mut().enumerate() {
            let f = self.depth.face_at(i as u32, j as u32);
            if f == NO_FACE {
                continue;
            }
            let Some(face) = surf.faces.get(f as usize) else {
                continue;
            };
            let idx = face.map(|v| v as usize);
            let (s0, s1, s2) = (screen[idx[0]], screen[idx[1]], screen[idx[2]]);
            let c = Vec2::new(i as f32 + 0.5, j as f32 + 0.5);
            let (a, b, q) = (s0.truncate(), s1.truncate(), s2.truncate());
            let area = (b - a).perp_dot(q - a);
            if area == 0.0 {
                continue;
            }
            let mut l = [
                (q - b).perp_dot(c - b) / area,
                (a - q).perp_dot(c - q) / area,
                (b - a).perp_dot(c - a) / area,
            ];
            if perspective {
                l = [l[0] / s0.z, l[1] / s1.z, l[2] / s2.z];
                let sum = l[0] + l[1] + l[2];
                l = l.map(|x| x / sum);
            }
            let pos = surf.positions;
            let p = pos[idx[0]] * l[0] + pos[idx[1]] * l[1] + pos[idx[2]] * l[2];
            let n = match (
                surf.normal(idx[0]),
                surf.normal(idx[1]),
                surf.normal(idx[2]),
            ) {
                (Some(n0), Some(n1), Some(n2)) => n0 * l[0] + n1 * l[1] + n2 * l[2],
                _ => (pos[idx[1]] - pos[idx[0]]).cross(pos[idx[2]] - pos[idx[0]]),
            }
            .normalize_or_zero();
            let ndv = n.dot(view.view_dir(p)).abs().min(1.0);
            let g = match shading {
                Shading::Toon => {
                    if ndv < 0.3 {
                        0.45
                    } else if ndv < 0.75 {
                        0.7
                    } else {
                        0.92
                    }
                }
                Shading::Gooch => {
                    if ndv.is_finite() {
                        *px = super::gooch(ndv);
                    }
                    continue;
                }
                _ => GRAY_MIN + GRAY_RANGE * ndv,
            };
            if g.is_finite() {
                *px = [g; 3];
            }
        }
    }
}

/// Encodes RGB8 pixels (rows top-down, `3 * width * height` bytes) as a PNG file.
pub fn encode_png(rgb: &[u8], width: u32, height: u32) -> Vec<u8> {
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        // Writing into a Vec only fails for inconsistent sizes, which cannot happen here.
        let ok = enc
            .write_header()
            .and_then(|mut wr| wr.write_image_data(rgb).and_then(|_| wr.finish()));
        debug_assert!(ok.is_ok(), "{ok:?}");
    }
    bytes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_pixels_at_a_time_cover_as_one_at_a_time() {
        // Strokes of every length (zero included) and direction, radius and alpha, over rows
        // of 37 pixels (not a multiple of four), each drawn over the last.
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        let mut rnd = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 40) as f32 / (1u64 << 24) as f32
        };
        let w = 37;
        let (mut wide, mut one) = (vec![0.0f32; w], vec![0.0f32; w]);
        let mut covered = 0;
        for k in 0..20_000 {
            let a = Vec2::new(rnd() * 45.0 - 4.0, rnd() * 3.0);
            let d = if k % 10 == 0 {
                Vec2::ZERO
            } else {
                Vec2::new(rnd() * 20.0 - 10.0, rnd() * 4.0 - 2.0)
            };
            let l2 = d.length_squared();
            let st = Stroke {
                a,
                d,
                inv_len2: if l2 > 1e-12 { 1.0 / l2 } else { 0.0 },
                alpha: [rnd(), rnd()],
                opacity: rnd(),
                dash: None,
            };
            let (r, thin, cy) = (rnd() * 3.0, rnd(), 1.5);
            let i0 = (rnd() * 20.0) as usize;
            let i1 = (i0 + (rnd() * 30.0) as usize).min(w - 1);
            cover_row::<true>(&mut wide, i0, i1, cy, &st, r, thin);
            cover_row::<false>(&mut one, i0, i1, cy, &st, r, thin);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&wide), bits(&one), "stroke {k}");
            covered += one.iter().filter(|&&c| c > 0.0).count();
            if k % 50 == 0 {
                wide.fill(0.0);
                one.fill(0.0);
            }
        }
        assert!(covered > 100_000, "{covered}");
    }

    #[test]
    fn dash_mask_alternates_every_four_pixels() {
        assert_eq!(dash_mask(2.0), 1.0);
        assert_eq!(dash_mask(6.0), 0.0);
        assert_eq!(dash_mask(10.0), 1.0);
        assert_eq!(dash_mask(-2.0), 0.0);
        assert!((dash_mask(4.0) - 0.5).abs() < 1e-6);
    }
}
