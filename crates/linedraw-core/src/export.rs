//! One view to an image file's bytes: the dispatch `linedraw render` and the viewer's export
//! share, so that both write the same file for the same settings.
//!
//! PNG is drawn by [`crate::render::render_png`] (depth-buffer visibility). SVG and PDF go
//! through the vector pipeline: segments chained through the mesh edges they share, visibility
//! by ray casting against a BVH ([`Visibility::Exact`]) or by the depth buffer
//! ([`Visibility::Depth`]), optional pen-plotter ordering, then layered SVG or PDF. SVG with
//! depth visibility and no plotter ordering is [`crate::render::render_svg`].

use crate::lines::{NO_EDGE, Segment};
use crate::prepare::Surface;
use crate::render::{
    DepthBuffer, DrawOptions, HiddenLines, SurfaceRef, image_size, render_png, render_svg,
    split_visibility,
};
use crate::vector::plotter::PlotReport;
use crate::vector::{Chain, Stroke, chain, fill, pdf, plotter, svg, visibility};
use crate::view::camera::Camera;
use std::path::Path;

/// An image file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ImageFormat {
    /// Layered SVG.
    Svg,
    /// PDF, one page.
    Pdf,
    /// 8-bit RGB PNG.
    Png,
}

impl ImageFormat {
    /// The format a file name's extension names (`.svg`, `.pdf`, `.png`, any case).
    pub fn from_path(path: &Path) -> Option<ImageFormat> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "svg" => Some(ImageFormat::Svg),
            "pdf" => Some(ImageFormat::Pdf),
            "png" => Some(ImageFormat::Png),
            _ => None,
        }
    }
}

/// How vector output decides visibility.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Visibility {
    /// Rays cast against a BVH of the mesh; lines chained through mesh edges, one path a chain.
    #[default]
    Exact,
    /// The depth-buffer test of PNG output.
    Depth,
}

/// The settings of SVG and PDF output (PNG ignores them). The defaults are `linedraw render`'s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VectorSettings {
    /// Visibility test.
    pub visibility: Visibility,
    /// Count the surface layers hiding each hidden stroke (needs [`Visibility::Exact`]).
    pub qi: bool,
    /// Strokes as filled outlines tapering at both ends.
    pub taper: bool,
    /// Fill the silhouette below the lines in this colour.
    pub fill: Option<[u8; 3]>,
    /// Physical SVG width in millimetres (default: pixels).
    pub width_mm: Option<f32>,
    /// PDF page size, millimetres (turned landscape for a drawing wider than tall).
    pub page_mm: (f32, f32),
    /// PDF margin on every side, millimetres.
    pub margin_mm: f32,
    /// Pen-plotter mode: merge, drop short strokes, simplify, order.
    pub plotter: bool,
    /// Plotter: join stroke ends closer than this, pixels.
    pub merge_tol_px: f32,
    /// Plotter: drop strokes shorter than this, pixels.
    pub min_length_px: f32,
    /// Plotter: Ramer–Douglas–Peucker tolerance, pixels.
    pub simplify_px: f32,
}

impl Default for VectorSettings {
    fn default() -> Self {
        VectorSettings {
            visibility: Visibility::Exact,
            qi: false,
            taper: false,
            fill: None,
            width_mm: None,
            page_mm: (210.0, 297.0),
            margin_mm: 10.0,
            plotter: false,
            merge_tol_px: 0.5,
            min_length_px: 1.0,
            simplify_px: 0.2,
        }
    }
}

/// Why a view could not be turned into an image.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// Quantitative invisibility asked for without exact visibility or for PNG.
    #[error("quantitative invisibility needs exact visibility (vector output)")]
    QiNeedsExact,
    /// A setting is out of range; the message names it.
    #[error("{0}")]
    Invalid(String),
}

/// An encoded image and, in plotter mode, the plotter's report.
#[derive(Debug)]
pub struct Exported {
    /// The file's bytes.
    pub bytes: Vec<u8>,
    /// Pen-down and pen-up lengths before and after plotter ordering.
    pub plotter_report: Option<PlotReport>,
}

/// Draws one view of `surf` with its `segs` (object space, as extracted for `cam`) in
/// `format`: PNG through the depth buffer, SVG and PDF through the vector pipeline.
pub fn export_image(
    surf: &Surface,
    segs: &[Segment],
    cam: &Camera,
    opts: &DrawOptions,
    vs: &VectorSettings,
    format: ImageFormat,
) -> Result<Exported, ExportError> {
    if vs.qi && (vs.visibility == Visibility::Depth || format == ImageFormat::Png) {
        return Err(ExportError::QiNeedsExact);
    }
    let sref = SurfaceRef {
        positions: &surf.positions,
        normals: &surf.normals,
        faces: &surf.faces,
    };
    let plain = |bytes| Exported {
        bytes,
        plotter_report: None,
    };
    Ok(match format {
        ImageFormat::Png => plain(render_png(&sref, segs, cam, opts)),
        ImageFormat::Svg if vs.visibility == Visibility::Depth && !vs.plotter => {
            plain(render_svg(&sref, segs, cam, opts).into_bytes())
        }
        ImageFormat::Svg | ImageFormat::Pdf => vector_drawing(surf, segs, cam, opts, vs, format)?,
    })
}

/// The vector pipeline: chains, exact visibility (or the depth buffer), plotter order, then
/// SVG or PDF.
fn vector_drawing(
    s: &Surface,
    segs: &[Segment],
    cam: &Camera,
    opts: &DrawOptions,
    v: &VectorSettings,
    format: ImageFormat,
) -> Result<Exported, ExportError> {
    let sref = SurfaceRef {
        positions: &s.positions,
        normals: &s.normals,
        faces: &s.faces,
    };
    let (w, h) = image_size(cam);
    let depth_buffer = || {
        let mut d = DepthBuffer::new(w, h);
        d.set_bias(opts.depth_bias);
        d.rasterize(&sref, &cam.projector());
        d
    };
    let chains = chain::chain_segments(segs, &s.topology);
    let mut strokes = match v.visibility {
        Visibility::Exact => {
            let vo = visibility::VisibilityOptions {
                qi: v.qi,
                ..Default::default()
            };
            // The surface's own hierarchy (built once; the silhouette may have built it).
            visibility::strokes(&chains, &sref, s.bvh(), cam, &vo)
        }
        Visibility::Depth => depth_strokes(&chains, cam, &depth_buffer()),
    };
    if opts.hidden == HiddenLines::None {
        strokes.retain(|st| st.visible);
    }
    let mut plotter_report = None;
    if v.plotter {
        let po = plotter::PlotterOptions {
            merge_tol_px: v.merge_tol_px,
            min_length_px: v.min_length_px,
            simplify_tol_px: v.simplify_px,
            ..Default::default()
        };
        let (ordered, report) = plotter::plot_order(strokes, &po);
        plotter_report = Some(report);
        strokes = ordered;
    }
    let fill = v
        .fill
        .map(|colour| (colour, fill::silhouette_polygons(&depth_buffer())));
    let units = match v.width_mm {
        Some(mm) if mm.is_finite() && mm > 0.0 => svg::Units::PageWidthMm(mm),
        Some(mm) => {
            return Err(ExportError::Invalid(format!(
                "the SVG width must be a positive number of millimetres, got {mm}"
            )));
        }
        None => svg::Units::Px,
    };
    let vo = svg::VectorOptions {
        style: opts.style,
        hidden: opts.hidden,
        units,
        taper: v.taper,
        fill,
        ..Default::default()
    };
    let bytes = match format {
        ImageFormat::Pdf => {
            let (pw, ph) = v.page_mm;
            // Landscape when the drawing is wider than tall.
            let size_mm = if (w > h) == (pw > ph) {
                (pw, ph)
            } else {
                (ph, pw)
            };
            let page = pdf::PageOptions {
                size_mm,
                margin_mm: v.margin_mm,
                fit: true,
            };
            if 2.0 * v.margin_mm >= size_mm.0.min(size_mm.1) {
                return Err(ExportError::Invalid(format!(
                    "--margin {} mm leaves no room on a {}x{} mm page",
                    v.margin_mm, size_mm.0, size_mm.1
                )));
            }
            pdf::strokes_to_pdf(&strokes, w, h, &vo, &page)
        }
        _ => svg::strokes_to_svg(&strokes, w, h, &vo).into_bytes(),
    };
    Ok(Exported {
        bytes,
        plotter_report,
    })
}

/// Strokes from chains by the depth-buffer test (depth visibility for vector output): each
/// chain segment is split where the depth test changes, and consecutive pieces of a chain
/// with the same visibility make one stroke.
fn depth_strokes(chains: &[Chain], cam: &Camera, depth: &DepthBuffer) -> Vec<Stroke> {
    let proj = cam.projector();
    let mut out = Vec::new();
    let mut pieces = Vec::new();
    for ch in chains {
        let n = ch.points.len();
        let nseg = if ch.closed { n } else { n.saturating_sub(1) };
        let segs: Vec<Segment> = (0..nseg)
            .map(|i| Segment {
                kind: ch.kind,
                face: ch.faces[i],
                p: [ch.points[i], ch.points[(i + 1) % n]],
                edge: [NO_EDGE; 2],
                alpha: [ch.alpha[i], ch.alpha[(i + 1) % n]],
            })
            .collect();
        split_visibility(&segs, &proj, depth, &mut pieces);
        let mut cur: Option<Stroke> = None;
        for p in &pieces {
            match &mut cur {
                Some(st) if st.visible == p.visible && st.points.last() == Some(&p.a) => {
                    st.points.push(p.b);
                    st.alpha.push(p.alpha[1]);
                }
                _ => {
                    out.extend(cur.take());
                    cur = Some(Stroke {
                        kind: ch.kind,
                        chain: ch.id,
                        visible: p.visible,
                        qi: u32::from(!p.visible),
                        closed: false,
                        points: vec![p.a, p.b],
                        alpha: vec![p.alpha[0], p.alpha[1]],
                    });
                }
            }
        }
        out.extend(cur);
    }
    out
}
