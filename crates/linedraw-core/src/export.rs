//! One view to an image file's bytes: the dispatch `linedraw render` and the viewer's export
//! share, so that both write the same file for the same settings.
//!
//! PNG is drawn by [`crate::raster::render_png`] (depth-buffer visibility). Every SVG and PDF
//! goes through the vector pipeline ([`crate::vector`]): segments chained through the mesh
//! edges they share, visibility by ray casting against a BVH ([`Visibility::Exact`],
//! [`crate::vector::visibility`]) or by the depth buffer ([`Visibility::Depth`],
//! [`crate::vector::depth_visibility`]), optional pen-plotter processing, then layered SVG or
//! PDF. This module only chooses and connects the stages.
//!
//! Plotter mode ([`VectorSettings::plotter`]) writes what a pen can draw: no background
//! rectangle, no opacity (fading lines are kept or dropped segment by segment by
//! [`crate::vector::plotter::DEFAULT_MIN_ALPHA`], hidden layers drawn at full opacity on their
//! own layer), one path per stroke, so the file holds as many stroke paths as the
//! [`PlotReport`] counts (plus the fill layer's one path when a fill is asked for).

use crate::lines::Segment;
use crate::memory;
use crate::params::{ParamError, check};
use crate::prepare::Surface;
use crate::raster::{DepthBuffer, DrawOptions, HiddenLines, SurfaceRef, image_size, render_png};
use crate::vector::plotter::PlotReport;
use crate::vector::{chain, depth_visibility, fill, pdf, plotter, svg, visibility};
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
    /// Pen-plotter mode: keep or drop faded parts, merge, drop short strokes, simplify, order;
    /// then no background, no opacity and one path per stroke (see the module docs).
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
        VectorSettings::DEFAULT
    }
}

impl VectorSettings {
    /// `linedraw render`'s defaults (its `--help` shows these values): exact visibility, an
    /// A4 page with 10 mm margins, plotter tolerances 0.5 px (merge), 1 px (shortest stroke),
    /// 0.2 px (simplification).
    pub const DEFAULT: VectorSettings = VectorSettings {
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
    };

    /// Checks the settings' ranges (the one validation of `linedraw render`, `linedraw batch`
    /// and the Python package): the plotter tolerances ([`Self::merge_tol_px`],
    /// [`Self::min_length_px`], [`Self::simplify_px`]) and the PDF margin must be finite and
    /// non-negative, the SVG width ([`Self::width_mm`]) positive. Errors name the setting as
    /// its command-line flag without the dashes (`merge_tol`, `width_mm`, ...).
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, x) in [
            ("merge_tol", self.merge_tol_px),
            ("min_length", self.min_length_px),
            ("simplify", self.simplify_px),
            ("margin", self.margin_mm),
        ] {
            check(x.is_finite() && x >= 0.0, name, "a non-negative number", x)?;
        }
        if let Some(mm) = self.width_mm {
            check(
                mm.is_finite() && mm > 0.0,
                "width_mm",
                "a positive number",
                mm,
            )?;
        }
        Ok(())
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
    /// A vector setting is out of range ([`VectorSettings::validate`]).
    #[error(transparent)]
    Param(#[from] ParamError),
    /// Exact visibility's ray-casting hierarchy would not fit in the memory available
    /// ([`crate::memory::visibility_bytes`]); refused before it is built.
    #[error(
        "exact visibility on {faces} faces needs about {} with its ray-casting hierarchy, more than the {} available (use depth visibility or PNG output, or set LINEDRAW_MEMORY_LIMIT to change the limit)",
        crate::error::human_bytes(*needed),
        crate::error::human_bytes(*available)
    )]
    VisibilityTooBig {
        /// Faces in the mesh.
        faces: usize,
        /// Estimated need, bytes ([`crate::memory::check_visibility`]).
        needed: u64,
        /// Memory available, bytes ([`crate::memory::available_bytes`]).
        available: u64,
    },
    /// The memory limit could not be read ([`crate::memory::available_bytes`]).
    #[error(transparent)]
    Memory(#[from] crate::error::LoadError),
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
    vs.validate()?;
    let sref = SurfaceRef::of(surf);
    let plain = |bytes| Exported {
        bytes,
        plotter_report: None,
    };
    Ok(match format {
        ImageFormat::Png => plain(render_png(&sref, segs, cam, opts)),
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
    let sref = SurfaceRef::of(s);
    let (w, h) = image_size(cam);
    // The depth buffer, where depth visibility or the silhouette fill needs it.
    let depth = (v.visibility == Visibility::Depth || v.fill.is_some()).then(|| {
        let mut d = DepthBuffer::new(w, h);
        d.set_bias(opts.depth_bias);
        d.rasterize(&sref, &cam.projector());
        d
    });
    let chains = chain::chain_segments(segs, s.topology(), s.faces());
    let mut strokes = match (v.visibility, &depth) {
        (Visibility::Depth, Some(d)) => depth_visibility::strokes(&chains, cam, d),
        _ => {
            let vo = visibility::VisibilityOptions {
                qi: v.qi,
                ..Default::default()
            };
            // The surface's own hierarchy (built once; the silhouette may have built it), where
            // it fits beside the surface.
            if !s.has_bvh()
                && let Some((needed, available)) =
                    memory::visibility_shortfall(s.vertex_count(), s.face_count(), true)?
            {
                return Err(ExportError::VisibilityTooBig {
                    faces: s.face_count(),
                    needed,
                    available,
                });
            }
            visibility::strokes(&chains, &sref, s.bvh(), cam, &vo)
        }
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
    let fill = match (v.fill, &depth) {
        (Some(colour), Some(d)) => Some((colour, fill::silhouette_polygons(d))),
        _ => None,
    };
    // `export_image` validated the width (`VectorSettings::validate`).
    let units = match v.width_mm {
        Some(mm) => svg::Units::PageWidthMm(mm),
        None => svg::Units::Px,
    };
    let mut style = opts.style;
    if v.plotter {
        // A pen has one opacity: hidden lines are told apart by their layer (pen) alone.
        style.hidden_opacity = 1.0;
    }
    let vo = svg::VectorOptions {
        style,
        hidden: opts.hidden,
        units,
        taper: v.taper,
        fill,
        // Plotter: alpha was turned into keep or drop by `plot_order`, and a page border
        // would be drawn as a line.
        opacity_from_alpha: !v.plotter,
        background: !v.plotter,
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
