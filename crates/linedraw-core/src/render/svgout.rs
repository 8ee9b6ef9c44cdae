//! Vector output: SVG groups of paths.

use super::raster::DASH_PX;
use super::{DrawOptions, HiddenLines, Piece, chain_pieces};
use crate::lines::{LineSet, LineType};
use std::fmt::Write;
use svg::Document;
use svg::node::element::{Group, Path, Rectangle};

/// Opacity levels pieces are bucketed into (level 0, fully transparent, is not drawn).
pub(super) const OPACITY_LEVELS: u32 = 16;

/// Number with at most two decimals, no trailing zeros (SVG and PDF coordinates).
pub(crate) fn num(x: f32) -> String {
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
pub(crate) fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

fn level(p: &Piece) -> u32 {
    let a = 0.5 * (p.alpha[0] + p.alpha[1]);
    let a = if a > 0.0 { a.min(1.0) } else { 0.0 };
    (a * (OPACITY_LEVELS - 1) as f32).round() as u32
}

/// Writes the SVG document (see [`super::render_svg`]).
pub(super) fn write_svg(pieces: &[Piece], width: u32, height: u32, opts: &DrawOptions) -> String {
    let style = &opts.style;
    let (wf, hf) = (width as f32, height as f32);
    let mut doc = Document::new()
        .set("width", width)
        .set("height", height)
        .set("viewBox", (0, 0, width, height))
        .add(
            Rectangle::new()
                .set("x", 0)
                .set("y", 0)
                .set("width", width)
                .set("height", height)
                .set("fill", hex(style.background)),
        );

    // Which pieces are drawn, and at what opacity level.
    let keep: Vec<u32> = pieces
        .iter()
        .map(|p| {
            if !p.visible && opts.hidden == HiddenLines::None {
                return 0;
            }
            let pad = style.for_kind(p.kind).width_px.max(0.0) + 1.0;
            let (a, b) = (p.a.truncate(), p.b.truncate());
            if !(a.is_finite() && b.is_finite()) {
                return 0;
            }
            let outside = a.x.max(b.x) < -pad
                || a.y.max(b.y) < -pad
                || a.x.min(b.x) > wf + pad
                || a.y.min(b.y) > hf + pad;
            if outside { 0 } else { level(p) }
        })
        .collect();

    // Subpath data per (kind, visible, level).
    let nl = OPACITY_LEVELS as usize;
    let mut data = vec![String::new(); LineType::COUNT * 2 * nl];
    let slot =
        |p: &Piece, lv: u32| (p.kind as usize * 2 + usize::from(!p.visible)) * nl + lv as usize;
    for chain in chain_pieces(pieces) {
        let mut prev: Option<(usize, u32)> = None; // slot and level of the open subpath
        for l in chain {
            let p = &pieces[l.piece];
            let lv = keep[l.piece];
            if lv == 0 {
                prev = None;
                continue;
            }
            let (s, e) = if l.reversed { (p.b, p.a) } else { (p.a, p.b) };
            let k = slot(p, lv);
            let d = &mut data[k];
            if prev != Some((k, lv)) {
                if !d.is_empty() {
                    d.push(' ');
                }
                let _ = write!(d, "M{} {}", num(s.x), num(s.y));
            }
            let _ = write!(d, " L{} {}", num(e.x), num(e.y));
            prev = Some((k, lv));
        }
    }

    for kind in LineType::DRAW_ORDER {
        let ls = style.for_kind(kind);
        for visible in [true, false] {
            if !visible && opts.hidden == HiddenLines::None {
                continue;
            }
            // rtsc's three default types always get their groups; other types only where
            // they drew something.
            let base = (kind as usize * 2 + usize::from(!visible)) * nl;
            if !LineSet::DEFAULT.contains(kind)
                && data[base..base + nl].iter().all(|d| d.is_empty())
            {
                continue;
            }
            let id = format!(
                "{}-{}",
                kind.long_name(),
                if visible { "visible" } else { "hidden" }
            );
            let mut g = Group::new()
                .set("id", id)
                .set("fill", "none")
                .set("stroke", hex(ls.color))
                .set("stroke-width", num(ls.width_px.max(0.0)))
                .set("stroke-linecap", "round")
                .set("stroke-linejoin", "round");
            if !visible {
                let o = style.hidden_opacity;
                g = g.set("opacity", num(if o > 0.0 { o.min(1.0) } else { 0.0 }));
                if opts.hidden == HiddenLines::Dashed {
                    g = g.set(
                        "stroke-dasharray",
                        format!("{} {}", num(DASH_PX), num(DASH_PX)),
                    );
                }
            }
            for lv in 1..OPACITY_LEVELS {
                let d = std::mem::take(&mut data[base + lv as usize]);
                if d.is_empty() {
                    continue;
                }
                let mut path = Path::new().set("d", d);
                if lv < OPACITY_LEVELS - 1 {
                    path = path.set(
                        "stroke-opacity",
                        num(lv as f32 / (OPACITY_LEVELS - 1) as f32),
                    );
                }
                g = g.add(path);
            }
            doc = doc.add(g);
        }
    }
    doc.to_string()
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
    }
}
