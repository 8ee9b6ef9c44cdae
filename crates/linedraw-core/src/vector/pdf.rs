//! PDF output of [`Stroke`]s: the same layers and paths as [`super::svg`], on one page.
//!
//! Frame: PDF user space is points (1/72 inch) with the origin at the bottom-left of the page
//! and y up; the image (pixels, origin top-left, y down) is scaled uniformly, centred and
//! flipped into it. Coordinates are written already transformed, and line widths and dash
//! lengths are scaled with the drawing. The content stream is uncompressed.

use super::Stroke;
use super::svg::{Units, VectorOptions, layers};
use glam::Vec2;
use pdf_writer::types::{LineCapStyle, LineJoinStyle};
use pdf_writer::{Content, Finish, Name, Pdf, Rect, Ref};

/// Points per millimetre.
pub const PT_PER_MM: f32 = 72.0 / 25.4;

/// Points per pixel at 96 pixels per inch (CSS pixels), used by [`Units::Px`] when the drawing
/// is not fitted to the page.
pub const PT_PER_PX_96DPI: f32 = 0.75;

/// The page a PDF drawing is placed on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PageOptions {
    /// Page width and height, millimetres (A4 portrait, 210 x 297, by default).
    pub size_mm: (f32, f32),
    /// Margin kept free on every side when fitting, millimetres.
    pub margin_mm: f32,
    /// Scale the drawing uniformly to the largest size that fits inside the margins. When
    /// false the scale comes from [`VectorOptions::units`] (pixels at 96 dpi, or the mm sizes
    /// given there). Either way the drawing is centred on the page.
    pub fit: bool,
}

impl Default for PageOptions {
    /// A4 portrait, 10 mm margins, fitted.
    fn default() -> Self {
        PageOptions {
            size_mm: (210.0, 297.0),
            margin_mm: 10.0,
            fit: true,
        }
    }
}

impl PageOptions {
    /// Page size in points, each at least 1.
    pub fn size_pt(&self) -> (f32, f32) {
        let f = |mm: f32| {
            if mm.is_finite() {
                (mm * PT_PER_MM).max(1.0)
            } else {
                1.0
            }
        };
        (f(self.size_mm.0), f(self.size_mm.1))
    }

    /// The scale in points per pixel and the page position (points) of the image's top-left
    /// corner for an image of `width_px` x `height_px` pixels.
    pub fn placement(&self, width_px: u32, height_px: u32, units: Units) -> (f32, Vec2) {
        let (pw, ph) = self.size_pt();
        let (w, h) = (width_px.max(1) as f32, height_px.max(1) as f32);
        let scale = if self.fit {
            let m = if self.margin_mm.is_finite() {
                (self.margin_mm * PT_PER_MM).max(0.0)
            } else {
                0.0
            };
            let (aw, ah) = ((pw - 2.0 * m).max(1.0), (ph - 2.0 * m).max(1.0));
            (aw / w).min(ah / h)
        } else {
            match units.mm_per_px(width_px) {
                Some(mm) => mm * PT_PER_MM,
                None => PT_PER_PX_96DPI,
            }
        };
        let x0 = 0.5 * (pw - w * scale);
        let y_top = 0.5 * (ph + h * scale);
        (scale, Vec2::new(x0, y_top))
    }
}

/// Writes a one-page PDF of the strokes over an image of `width_px` x `height_px` pixels
/// (each clamped to at least 1), placed on the page as [`PageOptions`] says.
///
/// Content, bottom to top: the background ([`VectorOptions::background`], only over the
/// drawing's own rectangle, skipped when white), the silhouette fill (even-odd, `f*`), then the
/// layers of [`super::svg::strokes_to_svg`] in the same order, each inside `q` ... `Q` with
/// its RGB colour, width (pixels times the scale), round caps and joins and, for dashed hidden
/// lines, a `d` dash pattern. Every path is one `m` followed by one `l` per further point (and
/// `h` when closed), then `S` (stroked) or `f*` (tapered outlines). Opacity below 1 (hidden
/// layers times the alpha level) is set with an ExtGState (`/CA` and `/ca`) per distinct value.
pub fn strokes_to_pdf(
    strokes: &[Stroke],
    width_px: u32,
    height_px: u32,
    opts: &VectorOptions,
    page: &PageOptions,
) -> Vec<u8> {
    let (w, h) = (width_px.max(1), height_px.max(1));
    let (pw, ph) = page.size_pt();
    let (scale, origin) = page.placement(w, h, opts.units);
    let tf = |p: Vec2| Vec2::new(origin.x + p.x * scale, origin.y - p.y * scale);

    let mut content = Content::new();
    // Opacity values in use, in thousandths; ExtGState `GS<i>` has `alphas[i]`.
    let mut alphas: Vec<u32> = Vec::new();
    let rgb = |c: [u8; 3]| {
        (
            c[0] as f32 / 255.0,
            c[1] as f32 / 255.0,
            c[2] as f32 / 255.0,
        )
    };

    if opts.background && opts.style.background != [255, 255, 255] {
        let (r, g, b) = rgb(opts.style.background);
        content.set_fill_rgb(r, g, b);
        content.rect(
            origin.x,
            origin.y - h as f32 * scale,
            w as f32 * scale,
            h as f32 * scale,
        );
        content.fill_nonzero();
    }
    if let Some((color, polys)) = &opts.fill {
        let mut any = false;
        for ring in polys {
            let ring: Vec<Vec2> = ring.iter().copied().filter(|p| p.is_finite()).collect();
            if ring.len() < 3 {
                continue;
            }
            any = true;
            path(&mut content, ring.iter().map(|&p| tf(p)), true);
        }
        if any {
            let (r, g, b) = rgb(*color);
            content.set_fill_rgb(r, g, b);
            content.fill_even_odd();
        }
    }
    for layer in layers(strokes, opts) {
        if layer.paths.is_empty() {
            continue;
        }
        let (r, g, b) = rgb(layer.style.color);
        content.save_state();
        if layer.filled {
            content.set_fill_rgb(r, g, b);
        } else {
            content.set_stroke_rgb(r, g, b);
            content.set_line_width(layer.style.width_px * scale);
            content.set_line_cap(LineCapStyle::RoundCap);
            content.set_line_join(LineJoinStyle::RoundJoin);
            if let Some(dash) = layer.dash {
                content.set_dash_pattern([dash * scale, dash * scale], 0.0);
            }
        }
        // `q` saved a state of opacity 1.
        let mut current = 1000u32;
        for p in &layer.paths {
            let k = ((layer.opacity * p.opacity).clamp(0.0, 1.0) * 1000.0).round() as u32;
            if k != current {
                let i = match alphas.iter().position(|&x| x == k) {
                    Some(i) => i,
                    None => {
                        alphas.push(k);
                        alphas.len() - 1
                    }
                };
                content.set_parameters(Name(format!("GS{i}").as_bytes()));
                current = k;
            }
            for ring in &p.rings {
                path(&mut content, ring.iter().map(|&q| tf(q)), p.closed);
            }
            if layer.filled {
                content.fill_even_odd();
            } else {
                content.stroke();
            }
        }
        content.restore_state();
    }
    let content = content.finish();

    let mut pdf = Pdf::new();
    let catalog_id = Ref::new(1);
    let pages_id = Ref::new(2);
    let page_id = Ref::new(3);
    let content_id = Ref::new(4);
    let gs_base = 5;
    pdf.catalog(catalog_id).pages(pages_id);
    pdf.pages(pages_id).kids([page_id]).count(1);
    {
        let mut pg = pdf.page(page_id);
        pg.media_box(Rect::new(0.0, 0.0, pw, ph));
        pg.parent(pages_id);
        pg.contents(content_id);
        let mut res = pg.resources();
        let mut gs = res.ext_g_states();
        for i in 0..alphas.len() {
            let name = format!("GS{i}");
            gs.pair(Name(name.as_bytes()), Ref::new(gs_base + i as i32));
        }
        gs.finish();
        res.finish();
        pg.finish();
    }
    pdf.stream(content_id, &content);
    for (i, &k) in alphas.iter().enumerate() {
        let a = k as f32 / 1000.0;
        pdf.ext_graphics(Ref::new(gs_base + i as i32))
            .stroking_alpha(a)
            .non_stroking_alpha(a);
    }
    pdf.finish()
}

/// Appends one subpath: `m`, an `l` per further point, `h` if closed.
fn path(content: &mut Content, pts: impl Iterator<Item = Vec2>, closed: bool) {
    let mut first = true;
    for p in pts {
        if first {
            content.move_to(p.x, p.y);
            first = false;
        } else {
            content.line_to(p.x, p.y);
        }
    }
    if closed && !first {
        content.close_path();
    }
}
