//! Raster output: depth-buffer hidden-line removal and PNG images.
//!
//! This is the CPU version of the paper's two rendering passes (Zhao et al. 2009, §3.2):
//!
//! 1. [`DepthBuffer::rasterize`] draws every triangle of the surface into a depth buffer at the
//!    output resolution (pass 1);
//! 2. [`split_visibility`] projects every [`Segment`], samples it about once per pixel against
//!    the depth buffer with a slope-scaled bias (the CPU analogue of `glPolygonOffset`), and cuts
//!    it into visible and hidden [`Piece`]s (pass 2).
//!
//! [`render_png`] runs both passes and draws the pieces with a [`Style`]. The depth buffer is
//! also one of the visibility tests of vector output
//! ([`crate::vector::depth_visibility`]) and the source of its silhouette fill; SVG and PDF
//! themselves are written by [`crate::vector`]. The styles and [`DrawOptions`] here are shared
//! by both outputs.
//!
//! Frames: segments and surfaces are in object space; pieces are in image space, i.e. pixels
//! with the origin at the top-left corner, x right, y down, plus the depth along the viewing
//! axis in object-space units (see [`crate::view::camera`]). Pixel (i, j) covers [i, i+1) x [j, j+1)
//! and is sampled at its centre (i + 0.5, j + 0.5).

mod dash;
mod depth;
mod draw;
mod split;
#[cfg(target_arch = "x86_64")]
mod sse;

pub use depth::{DepthBuffer, NEAR_DEPTH, NO_FACE};
pub use draw::encode_png;
pub use split::split_visibility;

use crate::lines::{LineType, Segment};
use crate::view::camera::Camera;
use glam::Vec3;
use std::cell::Cell;
use std::time::Duration;

/// What to do with the hidden (occluded) parts of lines.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum HiddenLines {
    /// Drop them.
    #[default]
    None,
    /// Draw them dashed (about 4 px dash, 4 px gap, measured along the line), with
    /// [`Style::hidden_opacity`].
    Dashed,
    /// Draw them like visible lines but with [`Style::hidden_opacity`].
    Show,
}

/// The base mesh drawn under the lines (PNG only; SVG and PDF output ignore it).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Shading {
    /// No mesh: lines over the background colour.
    #[default]
    None,
    /// Lambertian shading with a headlight at the eye: gray level `0.35 + 0.6 |n·v|` (interpolated
    /// vertex normals, v towards the eye).
    Gray,
    /// The gray shading quantised to three flat levels (toon shading): 0.45 where |n·v| < 0.3,
    /// 0.7 where |n·v| < 0.75, 0.92 elsewhere.
    Toon,
    /// Gooch cool-to-warm shading with a headlight at the eye (Gooch et al. 1998): see
    /// [`gooch`] for the formula, which the GPU renderer uses too.
    Gooch,
}

/// Gooch shading's cool colour (where the surface turns away from the light: blue, linear
/// RGB in [0, 1]), `k_blue + 0.2 · k_d` with `k_blue = (0, 0, 0.55)` and the diffuse gray
/// `k_d = 0.75`.
pub const GOOCH_COOL: [f32; 3] = [0.15, 0.15, 0.70];
/// Gooch shading's warm colour (facing the light: yellow), `k_yellow + 0.6 · k_d` with
/// `k_yellow = (0.45, 0.45, 0)` and `k_d = 0.75`.
pub const GOOCH_WARM: [f32; 3] = [0.90, 0.90, 0.45];

/// Gooch shading with a headlight (the light is at the eye, so n·l = n·v): with
/// `t = |n·v|` (two-sided, as [`Shading::Gray`], clamped to [0, 1]), the colour
/// `t · GOOCH_WARM + (1 - t) · GOOCH_COOL`, per channel: cool blue at the silhouette
/// (n·v = 0), warm yellow where the surface faces the eye. Gooch et al. blend by
/// `(1 + n·l) / 2` for a light off to the side; with a headlight every visible point has
/// n·l ≥ 0, so the full blend range is spent on `|n·v|` instead. The one definition of the formula:
/// `shaders/depth.wgsl` of linedraw-gpu computes the same from the same constants.
pub fn gooch(ndotv: f32) -> [f32; 3] {
    let t = ndotv.abs().min(1.0);
    std::array::from_fn(|i| t * GOOCH_WARM[i] + (1.0 - t) * GOOCH_COOL[i])
}

/// How one kind of line is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineStyle {
    /// Stroke width, pixels.
    pub width_px: f32,
    /// Stroke colour, sRGB 8 bit.
    pub color: [u8; 3],
}

/// Colours, widths and opacities of a drawing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    /// Line style per line type, indexed by the type id (`kind as usize`).
    pub lines: [LineStyle; LineType::COUNT],
    /// Canvas colour, sRGB 8 bit.
    pub background: [u8; 3],
    /// Opacity in [0, 1] that hidden parts of lines are drawn with (when they are drawn at all).
    pub hidden_opacity: f32,
}

impl Style {
    /// The line style of a line type.
    pub fn for_kind(&self, k: LineType) -> &LineStyle {
        &self.lines[k as usize]
    }

    /// The line style of a line type, to change it.
    pub fn for_kind_mut(&mut self, k: LineType) -> &mut LineStyle {
        &mut self.lines[k as usize]
    }
}

impl Default for Style {
    /// Each type's [`LineType::default_style`] (contours black 2.0 px, suggestive contours dark
    /// gray 1.5 px, boundaries blue 1.5 px, ...), white background, hidden lines at 35 % opacity.
    fn default() -> Self {
        Style {
            lines: LineType::ALL.map(|k| {
                let (width_px, color) = k.default_style();
                LineStyle { width_px, color }
            }),
            background: [255, 255, 255],
            hidden_opacity: 0.35,
        }
    }
}

/// Default [`DrawOptions::depth_bias`], pixels.
pub const DEFAULT_DEPTH_BIAS: f32 = 2.0;

/// Everything that decides how lines are drawn: [`render_png`], and SVG and PDF output
/// ([`crate::export`]), which ignore [`shading`](Self::shading).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawOptions {
    /// What to do with hidden parts of lines.
    pub hidden: HiddenLines,
    /// Base mesh under the lines (PNG only).
    pub shading: Shading,
    /// Colours and widths.
    pub style: Style,
    /// Depth-test tolerance, in pixels of the surface's depth slope (like the `factor` of
    /// `glPolygonOffset`). A line point at depth `z` over a pixel whose surface has depth `d`
    /// and depth slope `s` (largest |d depth / d pixel| of the triangle there, object units per
    /// pixel) counts as visible if `z <= d + depth_bias * (s + 1e-4 * d)`: it may lie up to
    /// `depth_bias` pixels' worth of the surface's own depth change behind it, plus
    /// `depth_bias * 1e-4` of the depth for surfaces seen head-on (the `units` term). 0 gives
    /// an exact depth test; the default is [`DEFAULT_DEPTH_BIAS`].
    pub depth_bias: f32,
}

impl Default for DrawOptions {
    fn default() -> Self {
        DrawOptions {
            hidden: HiddenLines::None,
            shading: Shading::None,
            style: Style::default(),
            depth_bias: DEFAULT_DEPTH_BIAS,
        }
    }
}

/// Widest contour line [`DrawOptions::with_contour_width`] accepts, pixels (exclusive).
pub const MAX_LINE_WIDTH_PX: f32 = 1000.0;

impl DrawOptions {
    /// These options with contours `px` pixels wide and every other line type scaled by the
    /// same factor (so their widths keep their ratios to the contour's). `px` must be a
    /// positive number of pixels below [`MAX_LINE_WIDTH_PX`]; the error names it `width`.
    pub fn with_contour_width(mut self, px: f32) -> Result<DrawOptions, crate::ParamError> {
        crate::params::check(
            px.is_finite() && px > 0.0 && px < MAX_LINE_WIDTH_PX,
            "width",
            "a positive number of pixels below 1000",
            px,
        )?;
        let scale = px / self.style.for_kind(LineType::Contour).width_px;
        for s in &mut self.style.lines {
            s.width_px *= scale;
        }
        Ok(self)
    }
}

/// The surface lines are drawn on, borrowed: positions and unit vertex normals in object space,
/// counter-clockwise triangles. Faces with an index out of range are skipped; if `normals` is
/// shorter than `positions`, shading falls back to face normals.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceRef<'a> {
    /// Vertex positions, object space.
    pub positions: &'a [Vec3],
    /// Unit vertex normals, object space: x, y and z, one array each (as
    /// [`ViewInputs::n`](crate::prepare::view_inputs::ViewInputs::n)).
    pub normals: [&'a [f32]; 3],
    /// Triangles as indices into `positions`.
    pub faces: &'a [[u32; 3]],
}

impl<'a> SurfaceRef<'a> {
    /// The unit normal of vertex `v`, if every normal array reaches it.
    #[inline]
    pub fn normal(&self, v: usize) -> Option<Vec3> {
        let [x, y, z] = self.normals;
        Some(Vec3::new(*x.get(v)?, *y.get(v)?, *z.get(v)?))
    }

    /// The positions, normals and faces of a prepared surface.
    pub fn of(surf: &'a crate::Surface) -> Self {
        SurfaceRef {
            positions: surf.positions(),
            normals: surf.view_inputs().n.each_ref().map(Vec::as_slice),
            faces: surf.faces(),
        }
    }
}

/// A piece of a segment that is either wholly visible or wholly hidden, in image space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece {
    /// Kind of the line it is a piece of.
    pub kind: LineType,
    /// Start: x, y in pixels (origin top-left, y down) and depth along the view axis (object
    /// units).
    pub a: Vec3,
    /// End, same frame as `a`.
    pub b: Vec3,
    /// Opacity at `a` and `b`, interpolated from the segment's alphas.
    pub alpha: [f32; 2],
    /// True if not occluded by the surface.
    pub visible: bool,
}

/// Image size actually produced for a camera: its width and height, clamped to at least 1.
pub fn image_size(camera: &Camera) -> (u32, u32) {
    (camera.width.max(1), camera.height.max(1))
}

/// `x.floor()`, without the library call that baseline x86-64 makes of it. Equal to it for
/// every `x`, but for the sign of a zero result (`-0.0` may come out as `0.0`).
#[inline]
fn floor_f32(x: f32) -> f32 {
    // 2^23: from there on every f32 is an integer.
    if x.abs() < 8_388_608.0 {
        let t = x as i32 as f32;
        if t > x { t - 1.0 } else { t }
    } else {
        x
    }
}

/// `x.ceil()`, without the library call; equal to it but for the sign of a zero result.
#[inline]
fn ceil_f32(x: f32) -> f32 {
    if x.abs() < 8_388_608.0 {
        let t = x as i32 as f32;
        if t < x { t + 1.0 } else { t }
    } else {
        x
    }
}

/// The buffers of one drawing, kept by each thread for its next drawing, so that a batch of
/// drawings does not pay for fresh pages every time.
#[derive(Default)]
struct Scratch {
    /// The depth buffer of the last drawing.
    depth: Option<DepthBuffer>,
    /// The depth pass's working memory.
    raster: depth::RasterScratch,
    /// The drawing's working memory.
    draw: draw::DrawScratch,
    /// The pieces of the last drawing.
    pieces: Vec<Piece>,
    /// The RGB8 pixels of the last drawing.
    rgb: Vec<u8>,
}

/// Most [`Scratch`]es a thread keeps: one for its drawing and a few for drawings it starts
/// while waiting inside another (a rayon task stolen by a thread blocked in a join, as in a
/// batch that draws views in parallel).
const SCRATCH_PER_THREAD: usize = 3;

thread_local! {
    /// This thread's spare [`Scratch`]es; a drawing takes one out while it runs.
    static SCRATCH: Cell<Vec<Scratch>> = const { Cell::new(Vec::new()) };
}

/// Runs `f` with one of this thread's scratch buffers.
fn with_scratch<R>(f: impl FnOnce(&mut Scratch) -> R) -> R {
    let mut scratch = SCRATCH
        .with(|c| {
            let mut spare = c.take();
            let s = spare.pop();
            c.set(spare);
            s
        })
        .unwrap_or_default();
    let r = f(&mut scratch);
    SCRATCH.with(|c| {
        let mut spare = c.take();
        if spare.len() < SCRATCH_PER_THREAD {
            spare.push(scratch);
        }
        c.set(spare);
    });
    r
}

/// Runs both passes for a camera: rasterises the surface and splits the segments into the
/// scratch buffers' pieces; returns the depth buffer (the scratch's, cleared, if it has the
/// right size).
fn passes(
    surf: &SurfaceRef,
    segments: &[Segment],
    camera: &Camera,
    opts: &DrawOptions,
    scratch: &mut Scratch,
    timings: &mut RenderTimings,
    clock: &dyn Fn() -> Duration,
) -> DepthBuffer {
    let t = clock();
    let (w, h) = image_size(camera);
    let proj = camera.projector();
    let mut depth = match scratch.depth.take() {
        Some(d) if d.width() == w && d.height() == h => d,
        _ => DepthBuffer::new(w, h),
    };
    depth.set_bias(opts.depth_bias);
    // Only shading reads the face seen at each pixel.
    depth.set_keep_faces(opts.shading != Shading::None);
    // Fresh: the old contents are reset band by band as the pass draws.
    depth.rasterize_with(surf, &proj, &mut scratch.raster, true);
    let t1 = clock();
    split_visibility(segments, &proj, &depth, &mut scratch.pieces);
    timings.depth = t1.saturating_sub(t);
    timings.split = clock().saturating_sub(t1);
    depth
}

/// Renders a PNG image of `camera.width` x `camera.height` pixels (each clamped to at least 1):
/// the background, the shaded surface if asked for, then the lines' visible (and, as asked,
/// hidden) pieces, anti-aliased. Returns the bytes of an 8-bit RGB PNG file.
pub fn render_png(
    surf: &SurfaceRef,
    segments: &[Segment],
    camera: &Camera,
    opts: &DrawOptions,
) -> Vec<u8> {
    render_png_timed(surf, segments, camera, opts, &|| Duration::ZERO).0
}

/// How long each step of a drawing took, by the clock given to [`render_png_timed`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderTimings {
    /// Pass 1, the depth buffer (projection of the vertices included).
    pub depth: Duration,
    /// Pass 2, cutting the segments into visible and hidden pieces.
    pub split: Duration,
    /// Background, shading and lines into RGB8 pixels.
    pub draw: Duration,
    /// PNG encoding.
    pub encode: Duration,
}

/// [`render_png`], also telling how long each step took by `clock`, which gives the time
/// since a fixed start: e.g. `&|| start.elapsed()` for the wall clock, or a thread's CPU time
/// to leave out the time other processes had the core.
pub fn render_png_timed(
    surf: &SurfaceRef,
    segments: &[Segment],
    camera: &Camera,
    opts: &DrawOptions,
    clock: &dyn Fn() -> Duration,
) -> (Vec<u8>, RenderTimings) {
    let (w, h) = image_size(camera);
    with_scratch(|s| {
        let mut rgb = std::mem::take(&mut s.rgb);
        let mut timings = draw_scratch(surf, segments, camera, opts, s, &mut rgb, clock);
        let t = clock();
        let png = draw::encode_png(&rgb, w, h);
        timings.encode = clock().saturating_sub(t);
        s.rgb = rgb;
        (png, timings)
    })
}

/// Renders the RGB8 pixels [`render_png`] would encode, row by row from the top,
/// `3 * width * height` bytes.
pub fn render_rgb(
    surf: &SurfaceRef,
    segments: &[Segment],
    camera: &Camera,
    opts: &DrawOptions,
) -> Vec<u8> {
    let mut rgb = Vec::new();
    with_scratch(|s| {
        draw_scratch(surf, segments, camera, opts, s, &mut rgb, &|| {
            Duration::ZERO
        })
    });
    rgb
}

/// Both passes and the drawing, into `rgb`; the timings of all but the encoding.
fn draw_scratch(
    surf: &SurfaceRef,
    segments: &[Segment],
    camera: &Camera,
    opts: &DrawOptions,
    s: &mut Scratch,
    rgb: &mut Vec<u8>,
    clock: &dyn Fn() -> Duration,
) -> RenderTimings {
    let mut timings = RenderTimings::default();
    let depth = passes(surf, segments, camera, opts, s, &mut timings, clock);
    let t = clock();
    draw::draw_rgb(
        surf,
        &s.raster.screen,
        &depth,
        &s.pieces,
        camera,
        opts,
        &mut s.draw,
        rgb,
    );
    timings.draw = clock().saturating_sub(t);
    s.depth = Some(depth);
    timings
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_and_ceil_agree_with_the_library() {
        let mut xs = vec![
            0.0f32,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            1.5,
            -1.5,
            8_388_607.5,
            -8_388_607.5,
            8_388_608.0,
            16_777_217.0,
            -3e9,
            3e9,
            f32::MAX,
            f32::MIN,
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ];
        // A spread of values, pixel coordinates and beyond, with fractions of all sizes.
        let mut x = 1e-3f32;
        while x < 1e8 {
            for v in [x, x + 0.5, x.next_up(), x.next_down()] {
                xs.push(v);
                xs.push(-v);
            }
            x *= 1.37;
        }
        for x in xs {
            // Equal as numbers (a zero's sign may differ).
            assert_eq!(floor_f32(x), x.floor(), "floor {x}");
            assert_eq!(ceil_f32(x), x.ceil(), "ceil {x}");
        }
        assert!(floor_f32(f32::NAN).is_nan() && ceil_f32(f32::NAN).is_nan());
    }
}
