//! SVG output of [`Stroke`]s: one `<path>` per stroke (or per run of constant opacity), in one
//! Inkscape layer per line type and visibility, optionally tapered and over a silhouette fill.
//!
//! Frame: the document's `viewBox` is the image in pixels (origin top-left, y down), so path
//! coordinates are the strokes' own x, y; only the `width` / `height` attributes carry the
//! physical size chosen with [`Units`].
//!
//! The layer logic (which strokes go where, opacity runs, taper outlines) is shared with
//! [`super::pdf`].

use super::Stroke;
use crate::lines::{LineSet, LineType};
use crate::raster::{HiddenLines, LineStyle, Style};
use glam::Vec2;
use std::fmt::Write;

/// Opacity levels a stroke's alpha is quantised to when [`VectorOptions::opacity_from_alpha`]
/// is set: a run has opacity `level / OPACITY_LEVELS`, level 0 runs are not drawn.
pub const OPACITY_LEVELS: u32 = 10;

/// Default [`VectorOptions::taper_px`]: length over which a tapered stroke's ends thin out.
pub const DEFAULT_TAPER_PX: f32 = 10.0;

/// Default [`VectorOptions::dash_px`]: dash and gap length of dashed hidden lines, pixels.
pub const DEFAULT_DASH_PX: f32 = 4.0;

/// The physical size written into an SVG's `width` / `height` attributes. The `viewBox` is
/// always the image in pixels, so the choice only scales the drawing, never moves it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Units {
    /// `width` / `height` in CSS pixels, one per image pixel (unitless numbers).
    #[default]
    Px,
    /// Millimetres at a fixed resolution: the document is `width_px / px_per_mm` mm wide.
    Mm {
        /// Image pixels per millimetre (e.g. 3.78 for 96 dpi); must be > 0.
        px_per_mm: f32,
    },
    /// Millimetres such that the document is exactly this many mm wide; the height follows
    /// the image's aspect ratio.
    PageWidthMm(f32),
}

impl Units {
    /// Millimetres per image pixel, or `None` for [`Units::Px`] (and for non-positive or
    /// non-finite settings, which fall back to pixels).
    pub fn mm_per_px(self, width_px: u32) -> Option<f32> {
        let r = match self {
            Units::Px => return None,
            Units::Mm { px_per_mm } => 1.0 / px_per_mm,
            Units::PageWidthMm(w) => w / width_px.max(1) as f32,
        };
        (r.is_finite() && r > 0.0).then_some(r)
    }
}

/// How [`strokes_to_svg`] and [`super::pdf::strokes_to_pdf`] draw strokes.
#[derive(Clone, Debug, PartialEq)]
pub struct VectorOptions {
    /// Colours and widths (pixels) per line type, background colour and hidden-line opacity.
    pub style: Style,
    /// What to do with hidden strokes: drop them, dash them or draw them faint. Either way
    /// hidden strokes are drawn with [`Style::hidden_opacity`].
    pub hidden: HiddenLines,
    /// Physical size of the SVG (PDF output uses [`super::pdf::PageOptions`] instead, unless
    /// its `fit` is off).
    pub units: Units,
    /// Draw strokes as filled outlines whose half-width eases from 0 at both ends of an open
    /// stroke to the full half-width over [`taper_px`](Self::taper_px) (closed strokes have no
    /// ends and keep their width). Dashed hidden strokes are never tapered (a dash pattern
    /// needs a stroked path).
    pub taper: bool,
    /// Length in pixels, along the stroke, of each tapered end.
    pub taper_px: f32,
    /// Silhouette fill drawn below the lines: an sRGB colour and polygons in pixels (image
    /// frame), filled with the even-odd rule (so holes may be given as separate rings), e.g.
    /// from [`super::fill::silhouette_polygons`].
    pub fill: Option<([u8; 3], Vec<Vec<Vec2>>)>,
    /// Use the strokes' per-point alpha: each stroke is split into runs of segments whose mean
    /// alpha quantises to the same of [`OPACITY_LEVELS`] levels, one path per run with that
    /// opacity (runs at level 0 are dropped). When false, alpha is ignored and every stroke is
    /// one path.
    pub opacity_from_alpha: bool,
    /// Draw a rectangle of [`Style::background`] below everything.
    pub background: bool,
    /// Dash and gap length of [`HiddenLines::Dashed`] strokes, pixels.
    pub dash_px: f32,
}

impl Default for VectorOptions {
    /// Default style, hidden lines dropped, pixel units, no taper (10 px ends when turned on),
    /// no fill, opacity from alpha, a background rectangle, 4 px dashes.
    fn default() -> Self {
        VectorOptions {
            style: Style::default(),
            hidden: HiddenLines::None,
            units: Units::Px,
            taper: false,
            taper_px: DEFAULT_TAPER_PX,
            fill: None,
            opacity_from_alpha: true,
            background: true,
            dash_px: DEFAULT_DASH_PX,
        }
    }
}

/// One drawn path of a layer, in pixels (image frame).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct DrawPath {
    /// Stroked: one polyline. Filled (tapered): closed outline rings, even-odd.
    pub rings: Vec<Vec<Vec2>>,
    /// Stroked polyline that closes back to its first point.
    pub closed: bool,
    /// Opacity of this path in [0, 1] (from alpha), not counting the layer's opacity.
    pub opacity: f32,
}

/// All paths of one line type and visibility, with how they are drawn.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Layer {
    pub kind: LineType,
    pub visible: bool,
    pub style: LineStyle,
    /// Opacity of the whole layer (1 for visible lines, the hidden opacity otherwise).
    pub opacity: f32,
    /// Dash pattern (dash, gap) in pixels, for dashed hidden lines.
    pub dash: Option<f32>,
    /// Paths are filled outlines rather than stroked polylines.
    pub filled: bool,
    pub paths: Vec<DrawPath>,
}

impl Layer {
    /// `contour-visible`, `suggestive-hidden`, ...
    pub fn id(&self) -> String {
        layer_id(self.kind, self.visible)
    }
}

/// Layer id of a line type and visibility: `<long name>-visible` or `<long name>-hidden`.
pub(super) fn layer_id(kind: LineType, visible: bool) -> String {
    format!(
        "{}-{}",
        kind.long_name(),
        if visible { "visible" } else { "hidden" }
    )
}

fn clamp01(x: f32) -> f32 {
    if x > 0.0 { x.min(1.0) } else { 0.0 }
}

/// Splits strokes into layers in drawing order ([`LineType::DRAW_ORDER`]'s; visible then hidden; hidden
/// layers only when drawn; types beyond [`LineSet::DEFAULT`] only when they have paths), each
/// with its paths.
pub(super) fn layers(strokes: &[Stroke], opts: &VectorOptions) -> Vec<Layer> {
    let mut out = Vec::new();
    for kind in LineType::DRAW_ORDER {
        let ls = *opts.style.for_kind(kind);
        for visible in [true, false] {
            if !visible && opts.hidden == HiddenLines::None {
                continue;
            }
            let dash = (!visible && opts.hidden == HiddenLines::Dashed)
                .then_some(opts.dash_px)
                .filter(|d| d.is_finite() && *d > 0.0);
            let filled = opts.taper && dash.is_none();
            let width = if ls.width_px.is_finite() {
                ls.width_px.max(0.0)
            } else {
                0.0
            };
            let mut layer = Layer {
                kind,
                visible,
                style: LineStyle {
                    width_px: width,
                    color: ls.color,
                },
                opacity: if visible {
                    1.0
                } else {
                    clamp01(opts.style.hidden_opacity)
                },
                dash,
                filled,
                paths: Vec::new(),
            };
            let paths: Vec<DrawPath> = strokes
                .iter()
                .filter(|s| s.kind == kind && s.visible == visible)
                .flat_map(|s| stroke_paths(s, &layer, opts))
                .collect();
            layer.paths = paths;
            // rtsc's three default types always get their layers (a stable structure for
            // editors); other types only where they drew something.
            if LineSet::DEFAULT.contains(kind) || !layer.paths.is_empty() {
                out.push(layer);
            }
        }
    }
    out
}

/// A stroke cleaned up for drawing: finite points with consecutive duplicates removed (and the
/// repeated first point of a closed stroke), and their alphas.
fn clean(s: &Stroke) -> (Vec<Vec2>, Vec<f32>, bool) {
    let mut pts: Vec<Vec2> = Vec::with_capacity(s.points.len());
    let mut alpha = Vec::with_capacity(s.points.len());
    for (i, p) in s.points.iter().enumerate() {
        let q = p.truncate();
        if !q.is_finite() {
            continue;
        }
        let a = s.alpha.get(i).copied().unwrap_or(1.0);
        let a = if a.is_nan() { 1.0 } else { clamp01(a) };
        if pts
            .last()
            .is_some_and(|l: &Vec2| l.distance_squared(q) < 1e-12)
        {
            continue;
        }
        pts.push(q);
        alpha.push(a);
    }
    let mut closed = s.closed;
    if closed && pts.len() > 1 && pts[0].distance_squared(pts[pts.len() - 1]) < 1e-12 {
        pts.pop();
        alpha.pop();
    }
    if pts.len() < 3 {
        closed = false;
    }
    (pts, alpha, closed)
}

/// Inserts points into an open polyline where it lies within `taper` (arc length) of either
/// end, so that the tapered ends are sampled at least every `taper / 5` pixels; the rest of the
/// polyline is left alone. Alpha is interpolated linearly.
fn resample_ends(pts: &[Vec2], alpha: &[f32], taper: f32) -> (Vec<Vec2>, Vec<f32>) {
    let total: f32 = pts.windows(2).map(|w| w[0].distance(w[1])).sum();
    let step = taper / 5.0;
    // Arc lengths that should carry a sample: every step from each end up to the taper length.
    let mut marks: Vec<f32> = Vec::new();
    let k = (taper / step).round() as usize;
    for j in 1..=k {
        let d = (j as f32 * step).min(taper);
        marks.push(d);
        marks.push(total - d);
    }
    marks.retain(|&m| m > 0.0 && m < total);
    marks.sort_by(f32::total_cmp);
    let mut op = Vec::with_capacity(pts.len() + marks.len());
    let mut oa = Vec::with_capacity(pts.len() + marks.len());
    let mut s = 0.0;
    let mut next = 0;
    for i in 0..pts.len() {
        op.push(pts[i]);
        oa.push(alpha[i]);
        if i + 1 == pts.len() {
            break;
        }
        let len = pts[i].distance(pts[i + 1]);
        // Skip marks at (or before) this point; insert those strictly inside the segment that
        // are not within step / 4 of an existing point.
        while next < marks.len() && marks[next] <= s + 0.25 * step {
            next += 1;
        }
        while next < marks.len() && marks[next] < s + len - 0.25 * step {
            let t = (marks[next] - s) / len;
            op.push(pts[i].lerp(pts[i + 1], t));
            oa.push(alpha[i] + (alpha[i + 1] - alpha[i]) * t);
            next += 1;
        }
        s += len;
    }
    (op, oa)
}

/// Half-width profile of a tapered end: `t (2 - t)` for t = (distance to the end) / taper in
/// [0, 1] (0 at the tip, easing into 1 with zero slope), 1 beyond.
fn taper_profile(t: f32) -> f32 {
    if t >= 1.0 {
        1.0
    } else if t > 0.0 {
        t * (2.0 - t)
    } else {
        0.0
    }
}

/// Unit normals (perpendicular to the left of the direction of travel, in the image frame)
/// scaled by the miter factor at each point of a polyline without repeated points.
fn miter_normals(pts: &[Vec2], closed: bool) -> Vec<Vec2> {
    let n = pts.len();
    let dir = |i: usize, j: usize| (pts[j] - pts[i]).normalize_or_zero();
    (0..n)
        .map(|i| {
            let prev = if i > 0 {
                Some(dir(i - 1, i))
            } else if closed {
                Some(dir(n - 1, 0))
            } else {
                None
            };
            let next = if i + 1 < n {
                Some(dir(i, i + 1))
            } else if closed {
                Some(dir(n - 1, 0))
            } else {
                None
            };
            match (prev, next) {
                (Some(a), Some(b)) => {
                    let na = a.perp();
                    let m = (a + b).normalize_or_zero().perp();
                    if m == Vec2::ZERO {
                        // A full turn back: the offset is the normal of the incoming side.
                        na
                    } else {
                        m / m.dot(na).max(0.5)
                    }
                }
                (Some(a), None) | (None, Some(a)) => a.perp(),
                (None, None) => Vec2::ZERO,
            }
        })
        .collect()
}

/// Paths of one stroke in a layer (see [`VectorOptions::opacity_from_alpha`] and
/// [`VectorOptions::taper`]).
fn stroke_paths(s: &Stroke, layer: &Layer, opts: &VectorOptions) -> Vec<DrawPath> {
    let (mut pts, mut alpha, closed) = clean(s);
    if pts.len() < 2 {
        return Vec::new();
    }
    let taper = if opts.taper_px.is_finite() && opts.taper_px > 0.0 {
        opts.taper_px
    } else {
        0.0
    };
    if layer.filled && !closed && taper > 0.0 {
        (pts, alpha) = resample_ends(&pts, &alpha, taper);
    }
    let n = pts.len();
    let nseg = if closed { n } else { n - 1 };
    let levels: Vec<u32> = (0..nseg)
        .map(|k| {
            if opts.opacity_from_alpha {
                let a = 0.5 * (alpha[k] + alpha[(k + 1) % n]);
                (a * OPACITY_LEVELS as f32).round() as u32
            } else {
                OPACITY_LEVELS
            }
        })
        .collect();
    // Runs of segments with one level: (first segment, number of segments, level).
    let mut runs: Vec<(usize, usize, u32)> = Vec::new();
    let uniform = levels.iter().all(|&l| l == levels[0]);
    if uniform {
        runs.push((0, nseg, levels[0]));
    } else {
        // Closed: start at a level change so that no run wraps around the start.
        let start = if closed {
            (0..nseg)
                .find(|&k| levels[k] != levels[(k + nseg - 1) % nseg])
                .unwrap_or(0)
        } else {
            0
        };
        for j in 0..nseg {
            let k = (start + j) % nseg;
            match runs.last_mut() {
                Some(r) if r.2 == levels[k] => r.1 += 1,
                _ => runs.push((k, 1, levels[k])),
            }
        }
    }
    let whole_loop = closed && uniform;

    let mut out = Vec::new();
    if !layer.filled {
        for &(k0, len, lv) in &runs {
            if lv == 0 {
                continue;
            }
            let ring: Vec<Vec2> = if whole_loop {
                pts.clone()
            } else {
                (0..=len).map(|j| pts[(k0 + j) % n]).collect()
            };
            out.push(DrawPath {
                rings: vec![ring],
                closed: whole_loop,
                opacity: lv as f32 / OPACITY_LEVELS as f32,
            });
        }
        return out;
    }

    // Filled outlines: half-width per point along the whole stroke, then one outline per run.
    let hw = 0.5 * layer.style.width_px;
    let normals = miter_normals(&pts, closed);
    let half: Vec<f32> = if closed || taper == 0.0 {
        vec![hw; n]
    } else {
        let mut s = vec![0.0f32; n];
        for i in 1..n {
            s[i] = s[i - 1] + pts[i - 1].distance(pts[i]);
        }
        let total = s[n - 1];
        s.iter()
            .map(|&si| hw * taper_profile(si.min(total - si) / taper))
            .collect()
    };
    let left = |i: usize| pts[i] + normals[i] * half[i];
    let right = |i: usize| pts[i] - normals[i] * half[i];
    for &(k0, len, lv) in &runs {
        if lv == 0 {
            continue;
        }
        let rings = if whole_loop {
            vec![(0..n).map(left).collect(), (0..n).map(right).collect()]
        } else {
            let idx: Vec<usize> = (0..=len).map(|j| (k0 + j) % n).collect();
            let mut ring: Vec<Vec2> = idx.iter().map(|&i| left(i)).collect();
            for (j, &i) in idx.iter().enumerate().rev() {
                // A tip of zero width is one vertex, not two.
                let tip = half[i] <= 0.0 && (j == 0 || j == idx.len() - 1);
                if !tip {
                    ring.push(right(i));
                }
            }
            vec![ring]
        };
        out.push(DrawPath {
            rings,
            closed: true,
            opacity: lv as f32 / OPACITY_LEVELS as f32,
        });
    }
    out
}

/// Number with at most two decimals, no trailing zeros (SVG and PDF coordinates): `x`
/// rounded to hundredths, ties to even, as `format!("{x:.2}")` rounds it, and `0` for a
/// value that rounds to zero, whatever its sign.
pub(super) fn num(x: f32) -> String {
    let mut s = String::new();
    push_num(&mut s, x);
    s
}

/// Appends [`num`]`(x)` to `out`, without a temporary string.
pub(super) fn push_num(out: &mut String, x: f32) {
    // x · 100 is exact in f64 (24 + 7 significant bits), so rounding it to an integer, ties
    // to even, rounds x's exact value to hundredths as the formatter does.
    let v = x as f64 * 100.0;
    if !v.is_finite() || v.abs() >= 1e15 {
        // Huge or not finite: the formatter itself.
        out.push_str(&num_by_format(x));
        return;
    }
    let n = v.round_ties_even() as i64;
    if n < 0 {
        out.push('-');
    }
    let (whole, cents) = (n.unsigned_abs() / 100, n.unsigned_abs() % 100);
    let _ = write!(out, "{whole}");
    if cents != 0 {
        out.push('.');
        out.push(char::from(b'0' + (cents / 10) as u8));
        if cents % 10 != 0 {
            out.push(char::from(b'0' + (cents % 10) as u8));
        }
    }
}

/// [`num`] by `format!("{x:.2}")` with the trailing zeros trimmed (the definition; the path
/// for values [`push_num`] does not round itself).
fn num_by_format(x: f32) -> String {
    let mut s = format!("{x:.2}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" { "0".to_string() } else { s }
}

/// `#rrggbb`.
pub(super) fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Appends SVG path data for rings (`M x y L x y ...`, `Z` when closed).
fn path_data(d: &mut String, rings: &[Vec<Vec2>], closed: bool) {
    for ring in rings {
        for (i, p) in ring.iter().enumerate() {
            if !d.is_empty() {
                d.push(' ');
            }
            d.push(if i == 0 { 'M' } else { 'L' });
            push_num(d, p.x);
            d.push(' ');
            push_num(d, p.y);
        }
        if closed && !ring.is_empty() {
            d.push_str(" Z");
        }
    }
}

/// Writes an SVG document of the strokes over an image of `width_px` x `height_px` pixels
/// (each clamped to at least 1).
///
/// Structure, bottom to top: an optional background `<rect>`
/// ([`VectorOptions::background`]); an optional layer `<g id="fill">` with one even-odd
/// `<path>` of the silhouette polygons ([`VectorOptions::fill`]); then one layer group per line
/// type and visibility in the order `contour-visible`, `contour-hidden`,
/// `suggestive-visible`, `suggestive-hidden`, `boundary-visible`, `boundary-hidden` (hidden
/// ones only when [`VectorOptions::hidden`] is not [`HiddenLines::None`]; empty groups are
/// still written). Groups are Inkscape layers (`inkscape:groupmode="layer"`,
/// `inkscape:label` = id) and carry the colour, width, round caps and joins, `fill="none"`, the
/// hidden opacity and the dash pattern; each holds one `<path>` per stroke, or per opacity run
/// of a stroke, with a `stroke-opacity` (or `fill-opacity` when tapered) below 1 where its
/// alpha level is. Closed strokes end with `Z`. Coordinates are pixels with at most two
/// decimals; `width` / `height` follow [`VectorOptions::units`] and the `viewBox` is
/// `0 0 width_px height_px`. Strokes with fewer than two distinct finite points are skipped.
/// Output is deterministic.
pub fn strokes_to_svg(
    strokes: &[Stroke],
    width_px: u32,
    height_px: u32,
    opts: &VectorOptions,
) -> String {
    let (w, h) = (width_px.max(1), height_px.max(1));
    let (ws, hs) = match opts.units.mm_per_px(w) {
        Some(mm) => (
            format!("{}mm", num(w as f32 * mm)),
            format!("{}mm", num(h as f32 * mm)),
        ),
        None => (w.to_string(), h.to_string()),
    };
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" \
         xmlns:inkscape=\"http://www.inkscape.org/namespaces/inkscape\" \
         version=\"1.1\" width=\"{ws}\" height=\"{hs}\" viewBox=\"0 0 {w} {h}\">"
    );
    if opts.background {
        let _ = writeln!(
            out,
            "<rect x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" fill=\"{}\"/>",
            hex(opts.style.background)
        );
    }
    if let Some((color, polys)) = &opts.fill {
        let rings: Vec<Vec<Vec2>> = polys
            .iter()
            .map(|r| r.iter().copied().filter(|p| p.is_finite()).collect())
            .filter(|r: &Vec<Vec2>| r.len() >= 3)
            .collect();
        let _ = write!(
            out,
            "<g id=\"fill\" inkscape:groupmode=\"layer\" inkscape:label=\"fill\">"
        );
        if !rings.is_empty() {
            let mut d = String::new();
            path_data(&mut d, &rings, true);
            let _ = write!(
                out,
                "<path fill=\"{}\" fill-rule=\"evenodd\" stroke=\"none\" d=\"{d}\"/>",
                hex(*color)
            );
        }
        out.push_str("</g>\n");
    }
    for layer in layers(strokes, opts) {
        let id = layer.id();
        let color = hex(layer.style.color);
        let _ = write!(
            out,
            "<g id=\"{id}\" inkscape:groupmode=\"layer\" inkscape:label=\"{id}\""
        );
        if layer.filled {
            let _ = write!(
                out,
                " fill=\"{color}\" fill-rule=\"evenodd\" stroke=\"none\""
            );
        } else {
            let _ = write!(
                out,
                " fill=\"none\" stroke=\"{color}\" stroke-width=\"{}\" \
                 stroke-linecap=\"round\" stroke-linejoin=\"round\"",
                num(layer.style.width_px)
            );
        }
        if layer.opacity < 1.0 {
            let _ = write!(out, " opacity=\"{}\"", num(layer.opacity));
        }
        if let Some(dash) = layer.dash {
            let _ = write!(out, " stroke-dasharray=\"{} {}\"", num(dash), num(dash));
        }
        out.push('>');
        let mut d = String::new();
        for p in &layer.paths {
            d.clear();
            path_data(&mut d, &p.rings, p.closed);
            out.push_str("\n<path");
            if p.opacity < 1.0 {
                let attr = if layer.filled {
                    "fill-opacity"
                } else {
                    "stroke-opacity"
                };
                let _ = write!(out, " {attr}=\"{}\"", num(p.opacity));
            }
            let _ = write!(out, " d=\"{d}\"/>");
        }
        out.push_str("</g>\n");
    }
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_at_most_two_decimals() {
        assert_eq!(num(12.0), "12");
        assert_eq!(num(12.5), "12.5");
        assert_eq!(num(1.23456), "1.23");
        assert_eq!(num(-0.001), "0");
        assert_eq!(num(-3.999), "-4");
        assert_eq!(num(0.125), "0.12");
        assert_eq!(num(-0.375), "-0.38");
        assert_eq!(num(1e20), "100000002004087734272");
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(f32::NAN), "NaN");
    }

    #[test]
    fn numbers_round_as_the_formatter_does() {
        // Random bit patterns over the whole finite range, and values near hundredths and
        // their halves (ties) in pixel ranges.
        let mut s = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        for _ in 0..200_000 {
            let x = f32::from_bits(next() as u32);
            assert_eq!(num(x), num_by_format(x), "{x:e}");
        }
        for _ in 0..200_000 {
            let k = (next() % 400_000) as i64 - 200_000;
            let x = k as f32 / 200.0;
            for y in [
                x,
                f32::from_bits(x.to_bits() + 1),
                f32::from_bits(x.to_bits() - 1),
            ] {
                assert_eq!(num(y), num_by_format(y), "{y:e}");
            }
        }
    }

    #[test]
    fn colours_are_lowercase_hex() {
        assert_eq!(hex([0, 128, 255]), "#0080ff");
    }

    #[test]
    fn taper_profile_is_zero_at_tip_and_one_inside() {
        assert_eq!(taper_profile(0.0), 0.0);
        assert_eq!(taper_profile(1.0), 1.0);
        assert!((taper_profile(0.5) - 0.75).abs() < 1e-6);
    }
}
