//! Pass 1: the depth buffer.

#[cfg(target_arch = "x86_64")]
use super::sse;
use super::{DEFAULT_DEPTH_BIAS, SurfaceRef, ceil_f32, floor_f32};
use crate::view::camera::Projector;
use glam::{Vec2, Vec3};
use rayon::prelude::*;

/// Smallest depth (object units along the view axis) a triangle corner or line point may have;
/// triangles with a corner nearer than this are skipped and segments are clipped to it.
pub const NEAR_DEPTH: f32 = 1e-5;

/// Marks a pixel no triangle covers in [`DepthBuffer::face_at`].
pub const NO_FACE: u32 = u32::MAX;

/// Faces set up by one task of the depth pass.
const SETUP_CHUNK: usize = 8192;

/// Rows of pixels drawn together by one task of the depth pass (small enough that the band's
/// depths, slopes and faces stay in cache while its triangles stream by).
const BAND_ROWS: usize = 16;

/// Meshes of more faces than this keep only face ids between binning and drawing (4 bytes
/// a face instead of a 68-byte set-up triangle), and the bands set their faces up again:
/// about 5% slower, and 64 bytes a face less at the peak of a big mesh's drawing.
pub(super) const LEAN_FACES: usize = 1 << 19;

/// Relative `units` term of the depth bias (see [`super::DrawOptions::depth_bias`]).
const BIAS_UNITS_REL: f32 = 1e-4;

/// A depth buffer at the output resolution: per pixel the depth (object units along the view
/// axis, `+inf` where no triangle covers the pixel centre), the depth slope of the nearest
/// triangle there (largest |d depth / d pixel|, object units per pixel) and its face index.
#[derive(Clone, Debug, PartialEq)]
pub struct DepthBuffer {
    width: u32,
    height: u32,
    depth: Vec<f32>,
    slope: Vec<f32>,
    face: Vec<u32>,
    bias: f32,
}

/// One edge function in canonical form: the same numbers for both triangles sharing the edge,
/// so that a pixel centre on a shared edge is counted exactly once.
#[derive(Clone, Copy, Debug)]
struct Edge {
    a: Vec2,
    d: Vec2,
    /// +1 or -1: the triangle's interior is where `sign * raw > 0`.
    sign: f32,
}

impl Edge {
    /// The edge from corner `i` to corner `j` of `s`, with the interior on the side of corner
    /// `k`, and its code for [`Tri::edge_codes`].
    fn new(s: &[Vec2; 3], i: usize, j: usize, k: usize) -> (Self, u8) {
        let (p, q) = (s[i], s[j]);
        // (p.y, p.x) < (q.y, q.x), for finite corners.
        let (ia, ib) = if p.y < q.y || (p.y == q.y && p.x < q.x) {
            (i, j)
        } else {
            (j, i)
        };
        let mut e = Edge {
            a: s[ia],
            d: s[ib] - s[ia],
            sign: 1.0,
        };
        let mut code = (ia | ib << 2) as u8;
        if e.raw(s[k]) < 0.0 {
            e.sign = -1.0;
            code |= 16;
        }
        (e, code)
    }

    #[inline]
    fn raw(&self, p: Vec2) -> f32 {
        self.d.x * (p.y - self.a.y) - self.d.y * (p.x - self.a.x)
    }

    /// Signed value (positive inside); [`Band::draw`] computes the same with the row's term
    /// hoisted.
    #[cfg(test)]
    fn eval(&self, p: Vec2) -> f32 {
        self.sign * self.raw(p)
    }

    #[inline]
    fn inside(&self, v: f32) -> bool {
        // Non-short-circuit, so that a pixel test has no branch per edge.
        (v > 0.0) | ((v == 0.0) & (self.sign > 0.0))
    }
}

/// A triangle set up for rasterisation, kept small (68 bytes): the set-up triangles of a
/// drawing stream through memory twice, once written and once read by the bands (for meshes
/// above [`LEAN_FACES`] faces, the bands set them up from face ids instead).
#[derive(Clone, Copy, Debug)]
struct Tri {
    /// Screen corners, pixels.
    v: [Vec2; 3],
    /// Edge k (opposite corner k) in canonical form ([`Edge`]): bits 0-1 the corner its
    /// start `a` is, bits 2-3 the corner its end is, bit 4 set where its sign is -1.
    edge_codes: [u8; 3],
    /// Twice the screen area, positive.
    area2: f32,
    /// Interpolated quantity per corner: 1/depth (perspective) or depth (orthographic).
    w: [f32; 3],
    /// Length of the screen gradient of w.
    grad_len: f32,
    /// Pixel bounding box, inclusive, clamped to the image.
    x0: u32,
    x1: u32,
    y0: u32,
    y1: u32,
    face: u32,
}

const _: () = assert!(std::mem::size_of::<Tri>() == 68);

impl Tri {
    /// The three edges, as [`Edge::new`] made them: the same corners, so the same numbers.
    #[inline]
    fn edges(&self) -> [Edge; 3] {
        self.edge_codes.map(|c| {
            let a = self.v[(c & 3) as usize];
            let b = self.v[((c >> 2) & 3) as usize];
            Edge {
                a,
                d: b - a,
                sign: if c & 16 != 0 { -1.0 } else { 1.0 },
            }
        })
    }
}

/// Working memory of the depth pass, kept between drawings: the projected positions and, per
/// chunk of faces and band of rows, the set-up triangles (or, above [`LEAN_FACES`] faces,
/// the face ids).
#[derive(Debug, Default)]
pub(super) struct RasterScratch {
    /// The surface's positions projected to pixels and depth.
    pub(super) screen: Vec<Vec3>,
    /// `tris[chunk][band]`: the set-up triangles of a chunk that reach a band, in face order.
    tris: Vec<Vec<Vec<Tri>>>,
    /// `ids[chunk][band]`: the faces of a chunk that may reach a band, in face order (above
    /// [`LEAN_FACES`] faces, instead of `tris`).
    ids: Vec<Vec<Vec<u32>>>,
}

/// What the bands set their faces up from: the faces, their corners projected, the projection
/// kind and the image size.
struct Faces<'a> {
    faces: &'a [[u32; 3]],
    screen: &'a [Vec3],
    perspective: bool,
    width: u32,
    height: u32,
}

/// What a band list holds: set-up triangles, or face ids set up when drawn.
trait Listed: Copy + Send + Sync {
    /// The item for face `f` and the rows it reaches, or `None` if it draws nothing.
    fn bin(f: u32, faces: &Faces) -> Option<(Self, u32, u32)>;
    /// The triangle to draw.
    fn tri(&self, faces: &Faces) -> Option<Tri>;
}

impl Listed for Tri {
    #[inline]
    fn bin(f: u32, faces: &Faces) -> Option<(Tri, u32, u32)> {
        let tri = faces.setup(f)?;
        Some((tri, tri.y0, tri.y1))
    }
    #[inline]
    fn tri(&self, _: &Faces) -> Option<Tri> {
        Some(*self)
    }
}

impl Listed for u32 {
    #[inline]
    fn bin(f: u32, faces: &Faces) -> Option<(u32, u32, u32)> {
        let (y0, y1) = row_range(&faces.faces[f as usize], faces.screen, faces.height)?;
        Some((f, y0, y1))
    }
    #[inline]
    fn tri(&self, faces: &Faces) -> Option<Tri> {
        faces.setup(*self)
    }
}

impl Faces<'_> {
    /// [`setup`] of face `f`.
    #[inline]
    fn setup(&self, f: u32) -> Option<Tri> {
        let face = &self.faces[f as usize];
        setup(
            f,
            face,
            self.screen,
            self.perspective,
            self.width,
            self.height,
        )
    }

    /// `lists[chunk][band]`, refilled: each face's item in the bands of rows it reaches.
    fn bin<T: Listed>(&self, lists: &mut Vec<Vec<Vec<T>>>, nbands: usize) {
        let nchunks = self.faces.len().div_ceil(SETUP_CHUNK);
        lists.resize_with(nchunks, Vec::new);
        lists.truncate(nchunks);
        lists.par_iter_mut().enumerate().for_each(|(c, bands)| {
            bands.resize_with(nbands, Vec::new);
            bands.truncate(nbands);
            bands.iter_mut().for_each(Vec::clear);
            let f0 = c * SETUP_CHUNK;
            for f in f0..(f0 + SETUP_CHUNK).min(self.faces.len()) {
                let Some((item, y0, y1)) = T::bin(f as u32, self) else {
                    continue;
                };
                let (b0, b1) = (y0 as usize / BAND_ROWS, y1 as usize / BAND_ROWS);
                for band in &mut bands[b0..=b1] {
                    band.push(item);
                }
            }
        });
    }
}

/// Rows `j0..=j1` of the buffer, borrowed: the slices start at row `j0`.
struct Band<'a> {
    depth: &'a mut [f32],
    slope: &'a mut [f32],
    face: &'a mut [u32],
    row: usize,
    j0: u32,
    j1: u32,
}

impl<'a> Band<'a> {
    /// Band `b` of an image `row` pixels wide: its rows of depths, slopes and (empty when
    /// faces are not kept) faces; `fresh` resets them to background.
    fn new(
        b: usize,
        row: usize,
        depth: &'a mut [f32],
        slope: &'a mut [f32],
        face: &'a mut [u32],
        fresh: bool,
    ) -> Self {
        if fresh {
            depth.fill(f32::INFINITY);
            slope.fill(0.0);
            face.fill(NO_FACE);
        }
        let j0 = (b * BAND_ROWS) as u32;
        let j1 = j0 + (depth.len() / row) as u32 - 1;
        Band {
            depth,
            slope,
            face,
            row,
            j0,
            j1,
        }
    }

    /// Draws every triangle listed for band `b` (this band), chunk after chunk, in face order.
    fn draw_lists<const FACES: bool, T: Listed>(
        &mut self,
        b: usize,
        lists: &[Vec<Vec<T>>],
        faces: &Faces,
    ) {
        for bands in lists {
            for item in &bands[b] {
                if let Some(tri) = item.tri(faces) {
                    self.draw::<FACES, true>(&tri, faces.perspective);
                }
            }
        }
    }

    /// Draws the part of a triangle in the band: at every pixel centre inside it, its
    /// interpolated depth where nearer than the buffer's (and than [`NEAR_DEPTH`]). The edge
    /// functions are `Edge::eval`'s operations, the row's term computed once a row.
    /// With `FACES`, the face index is kept per pixel too; without, `face` is empty.
    /// With `WIDE`, on x86-64, four pixels of a row are tested at once ([`span4`]), with the
    /// same operations lane by lane: the same depths, slopes and faces as one pixel at a time
    /// ([`pixel`], all of the row without `WIDE`).
    #[inline]
    fn draw<const FACES: bool, const WIDE: bool>(&mut self, tri: &Tri, perspective: bool) {
        let (ya, yb) = (tri.y0.max(self.j0), tri.y1.min(self.j1));
        let g = tri.edges();
        let (x0, x1) = (tri.x0 as usize, tri.x1 as usize);
        for j in ya..yb + 1 {
            let py = j as f32 + 0.5;
            let row = RowTest {
                g,
                r: [
                    g[0].d.x * (py - g[0].a.y),
                    g[1].d.x * (py - g[1].a.y),
                    g[2].d.x * (py - g[2].a.y),
                ],
            };
            let base = (j - self.j0) as usize * self.row;
            #[cfg(target_arch = "x86_64")]
            let mut x = if WIDE {
                span4::<FACES>(self, base, x0, x1, &row, tri, perspective)
            } else {
                x0
            };
            #[cfg(not(target_arch = "x86_64"))]
            let mut x = x0;
            while x <= x1 {
                pixel::<FACES>(self, base + x, x, &row, tri, perspective);
                x += 1;
            }
        }
    }
}

/// A triangle's three edge functions on one row of pixel centres: the edges and each one's
/// row term `d.x * (py - a.y)`.
struct RowTest {
    g: [Edge; 3],
    r: [f32; 3],
}

/// Tests pixel `x` of the row at `k` in the band's buffers and keeps the triangle's depth
/// there if it is inside and nearest (see [`Band::draw`]).
#[inline(always)]
fn pixel<const FACES: bool>(
    band: &mut Band,
    k: usize,
    x: usize,
    row: &RowTest,
    tri: &Tri,
    perspective: bool,
) {
    let (g, r) = (&row.g, &row.r);
    let px = x as f32 + 0.5;
    let e0 = g[0].sign * (r[0] - g[0].d.y * (px - g[0].a.x));
    let e1 = g[1].sign * (r[1] - g[1].d.y * (px - g[1].a.x));
    let e2 = g[2].sign * (r[2] - g[2].d.y * (px - g[2].a.x));
    if !(g[0].inside(e0) & g[1].inside(e1) & g[2].inside(e2)) {
        return;
    }
    let wv = (e0 * tri.w[0] + e1 * tri.w[1] + e2 * tri.w[2]) / tri.area2;
    let (d, s) = if perspective {
        let d = 1.0 / wv;
        (d, tri.grad_len * d * d)
    } else {
        (wv, tri.grad_len)
    };
    if d > NEAR_DEPTH && d < band.depth[k] {
        band.depth[k] = d;
        band.slope[k] = s;
        if FACES {
            band.face[k] = tri.face;
        }
    }
}

/// [`pixel`] four pixels at a time (SSE2, which every x86-64 CPU has), from `x0` on along
/// the row at `base`, while four pixels from there lie in the band's buffers; returns the
/// first pixel left for [`pixel`] (`x1 + 1` when all are done). Lanes past `x1` and lanes
/// outside the triangle or behind the buffer's depth write back the values they read. Each
/// lane computes [`pixel`]'s operations in its order, so every pixel gets the same bits.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn span4<const FACES: bool>(
    band: &mut Band,
    base: usize,
    x0: usize,
    x1: usize,
    row: &RowTest,
    tri: &Tri,
    perspective: bool,
) -> usize {
    use std::arch::x86_64::*;
    // SAFETY: SSE2 is part of x86-64 (the intrinsics need no check), and every load and store
    // is of four lanes from base + x with base + x + 4 <= len = band.depth.len() =
    // band.slope.len() (= band.face.len() when FACES), checked by the loop condition.
    unsafe {
        let (g, r) = (&row.g, &row.r);
        let len = band.depth.len();
        let mut x = x0;
        let end = _mm_set1_epi32(x1 as i32 + 1);
        let edge = |k: usize| {
            (
                _mm_set1_ps(g[k].sign),
                _mm_set1_ps(r[k]),
                _mm_set1_ps(g[k].d.y),
                _mm_set1_ps(g[k].a.x),
                // `Edge::inside` as one comparison, value >= least: where the sign is +1 an edge
                // value of exactly zero (either sign) is inside, so the least is 0; where it is
                // -1 only values above zero are, the least of which is the smallest subnormal
                // (subnormals are not flushed: Rust leaves the MXCSR at its default). NaN is
                // outside either way.
                _mm_set1_ps(if g[k].sign > 0.0 {
                    0.0
                } else {
                    f32::from_bits(1)
                }),
            )
        };
        let (e0c, e1c, e2c) = (edge(0), edge(1), edge(2));
        let (w0, w1, w2) = (
            _mm_set1_ps(tri.w[0]),
            _mm_set1_ps(tri.w[1]),
            _mm_set1_ps(tri.w[2]),
        );
        let (area2, grad_len) = (_mm_set1_ps(tri.area2), _mm_set1_ps(tri.grad_len));
        let (one, near) = (_mm_set1_ps(1.0), _mm_set1_ps(NEAR_DEPTH));
        let face = _mm_castsi128_ps(_mm_set1_epi32(tri.face as i32));
        while x <= x1 && base + x + 4 <= len {
            let (valid, px) = sse::centres(x, end);
            let value = |(sign, r, dy, ax, least): (__m128, __m128, __m128, __m128, __m128)| {
                let e = _mm_mul_ps(sign, _mm_sub_ps(r, _mm_mul_ps(dy, _mm_sub_ps(px, ax))));
                (e, _mm_cmpge_ps(e, least))
            };
            let ((e0, i0), (e1, i1), (e2, i2)) = (value(e0c), value(e1c), value(e2c));
            let inside = _mm_and_ps(_mm_and_ps(valid, i0), _mm_and_ps(i1, i2));
            if _mm_movemask_ps(inside) != 0 {
                let wv = _mm_div_ps(
                    _mm_add_ps(
                        _mm_add_ps(_mm_mul_ps(e0, w0), _mm_mul_ps(e1, w1)),
                        _mm_mul_ps(e2, w2),
                    ),
                    area2,
                );
                let (d, s) = if perspective {
                    let d = _mm_div_ps(one, wv);
                    (d, _mm_mul_ps(_mm_mul_ps(grad_len, d), d))
                } else {
                    (wv, grad_len)
                };
                let dp = band.depth.as_mut_ptr().add(base + x);
                let sp = band.slope.as_mut_ptr().add(base + x);
                let old = _mm_loadu_ps(dp);
                let keep = _mm_and_ps(
                    inside,
                    _mm_and_ps(_mm_cmpgt_ps(d, near), _mm_cmplt_ps(d, old)),
                );
                if _mm_movemask_ps(keep) != 0 {
                    _mm_storeu_ps(dp, sse::select(keep, d, old));
                    _mm_storeu_ps(sp, sse::select(keep, s, _mm_loadu_ps(sp)));
                    if FACES {
                        // Face ids as float bits: the selection moves bits only.
                        let fp = band.face.as_mut_ptr().add(base + x) as *mut f32;
                        _mm_storeu_ps(fp, sse::select(keep, face, _mm_loadu_ps(fp)));
                    }
                }
            }
            x += 4;
        }
        x.min(x1 + 1)
    }
}

impl DepthBuffer {
    /// An empty (all background) buffer of `width` x `height` pixels, with the default bias
    /// [`DEFAULT_DEPTH_BIAS`].
    pub fn new(width: u32, height: u32) -> Self {
        let n = width as usize * height as usize;
        DepthBuffer {
            width,
            height,
            depth: vec![f32::INFINITY; n],
            slope: vec![0.0; n],
            face: vec![NO_FACE; n],
            bias: DEFAULT_DEPTH_BIAS,
        }
    }

    /// Sets the depth-test tolerance [`is_visible`](Self::is_visible) uses, in pixels of depth
    /// slope (see [`super::DrawOptions::depth_bias`]). Negative or NaN values count as 0.
    pub fn set_bias(&mut self, depth_bias: f32) {
        self.bias = if depth_bias > 0.0 { depth_bias } else { 0.0 };
    }

    /// The depth-test tolerance, pixels of depth slope.
    pub fn bias(&self) -> f32 {
        self.bias
    }

    /// Width, pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height, pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    #[inline]
    fn index(&self, i: u32, j: u32) -> Option<usize> {
        (i < self.width && j < self.height).then(|| j as usize * self.width as usize + i as usize)
    }

    /// Depth at pixel (i, j) (object units; `+inf` for background or outside the image).
    pub fn depth_at(&self, i: u32, j: u32) -> f32 {
        self.index(i, j).map_or(f32::INFINITY, |k| self.depth[k])
    }

    /// Depth slope at pixel (i, j): largest |d depth / d pixel| of the triangle seen there,
    /// object units per pixel (0 for background).
    pub fn slope_at(&self, i: u32, j: u32) -> f32 {
        self.index(i, j).map_or(0.0, |k| self.slope[k])
    }

    /// Index of the face seen at pixel (i, j), or [`NO_FACE`] (also everywhere when the
    /// buffer does not keep faces: [`Self::set_keep_faces`]).
    pub fn face_at(&self, i: u32, j: u32) -> u32 {
        self.index(i, j)
            .and_then(|k| self.face.get(k).copied())
            .unwrap_or(NO_FACE)
    }

    /// Whether the buffer keeps the face index per pixel (the default; [`Self::face_at`]).
    /// Without, a drawing that needs only depths and slopes (an unshaded one) writes a third
    /// less memory; depths and slopes are the same either way. Turning it on resets the faces
    /// to [`NO_FACE`]; redraw before reading them.
    pub fn set_keep_faces(&mut self, keep: bool) {
        if !keep {
            self.face = Vec::new();
        } else if self.face.is_empty() {
            self.face = vec![NO_FACE; self.depth.len()];
        }
    }

    /// All depths, row by row from the top.
    pub fn depths(&self) -> &[f32] {
        &self.depth
    }

    /// Resets every pixel to background (infinite depth), keeping the allocation.
    pub fn clear(&mut self) {
        self.depth.fill(f32::INFINITY);
        self.slope.fill(0.0);
        self.face.fill(NO_FACE);
    }

    /// Pass 1: draws every triangle of `surf` into the buffer, keeping the nearest depth per
    /// pixel centre (the buffer is not cleared first). Depth is interpolated perspective-correctly
    /// (1/depth linear in screen space for perspective projection, depth itself for
    /// orthographic); triangles with a corner at depth <= [`NEAR_DEPTH`] or a non-finite corner
    /// are skipped. Both windings are drawn (no back-face culling). Pixel centres exactly on an
    /// edge shared by two triangles belong to exactly one of them. Runs on the rayon pool in
    /// bands of rows; the result does not depend on the number of threads (ties between equal
    /// depths go to the lower face index).
    pub fn rasterize(&mut self, surf: &SurfaceRef, proj: &Projector) {
        self.rasterize_with(surf, proj, &mut RasterScratch::default(), false);
    }

    /// [`Self::rasterize`] with reused working memory: the projected positions (pixels and
    /// depth) are left in `scratch`. With `fresh` the buffer's old contents are ignored (each
    /// band of rows is reset to background just before it is drawn), as if cleared first.
    pub(super) fn rasterize_with(
        &mut self,
        surf: &SurfaceRef,
        proj: &Projector,
        scratch: &mut RasterScratch,
        fresh: bool,
    ) {
        scratch.screen.clear();
        scratch
            .screen
            .par_extend(surf.positions.par_iter().map(|&p| proj.project(p)));
        let screen = std::mem::take(&mut scratch.screen);
        self.rasterize_projected(surf, &screen, proj.is_perspective(), scratch, fresh);
        scratch.screen = screen;
    }

    pub(super) fn rasterize_projected(
        &mut self,
        surf: &SurfaceRef,
        screen: &[Vec3],
        perspective: bool,
        scratch: &mut RasterScratch,
        fresh: bool,
    ) {
        let lean = surf.faces.len() > LEAN_FACES;
        self.rasterize_lists(surf, screen, perspective, scratch, fresh, lean);
    }

    /// [`Self::rasterize_projected`], keeping face ids (`lean`) or set-up triangles between
    /// binning and drawing: the same depths either way.
    fn rasterize_lists(
        &mut self,
        surf: &SurfaceRef,
        screen: &[Vec3],
        perspective: bool,
        scratch: &mut RasterScratch,
        fresh: bool,
        lean: bool,
    ) {
        let (w, h) = (self.width, self.height);
        if fresh {
            // Bands are reset as they are drawn; without faces, nothing is drawn.
            if surf.faces.is_empty() {
                self.clear();
            }
        }
        if w == 0 || h == 0 || surf.faces.is_empty() {
            return;
        }
        let nbands = (h as usize).div_ceil(BAND_ROWS);
        // Set-up triangles (or face ids), per chunk of faces and per band of rows they reach,
        // in face order. The chunks and bands are fixed sizes: each band draws its triangles
        // in face order, and every pixel keeps the nearest depth, ties to the lowest face
        // index, whatever the number of threads.
        let faces = Faces {
            faces: surf.faces,
            screen,
            perspective,
            width: w,
            height: h,
        };
        if lean {
            scratch.tris.clear();
            faces.bin(&mut scratch.ids, nbands);
            self.draw_bands(&scratch.ids, &faces, fresh);
        } else {
            scratch.ids.clear();
            faces.bin(&mut scratch.tris, nbands);
            self.draw_bands(&scratch.tris, &faces, fresh);
        }
    }

    /// Draws each band of rows from its lists, in parallel.
    fn draw_bands<T: Listed>(&mut self, lists: &[Vec<Vec<T>>], faces: &Faces, fresh: bool) {
        let row = self.width as usize;
        let chunk = row * BAND_ROWS;
        let bands = self
            .depth
            .par_chunks_mut(chunk)
            .zip(self.slope.par_chunks_mut(chunk))
            .enumerate();
        if self.face.is_empty() {
            bands.for_each(|(b, (depth, slope))| {
                Band::new(b, row, depth, slope, &mut [], fresh)
                    .draw_lists::<false, T>(b, lists, faces)
            });
        } else {
            bands
                .zip(self.face.par_chunks_mut(chunk))
                .for_each(|((b, (depth, slope)), face)| {
                    Band::new(b, row, depth, slope, face, fresh)
                        .draw_lists::<true, T>(b, lists, faces)
                });
        }
    }

    /// Whether an image-space point (x, y in pixels, depth along the view axis) is in front of
    /// the surface, within the bias: true if, for any of the four pixel centres nearest to
    /// (x, y), `depth <= d + bias * (s + 1e-4 d)` with that pixel's depth `d` and slope `s`
    /// (background pixels pass any depth). Looking at four pixels keeps points on a silhouette,
    /// where the neighbouring pixel is background or much farther, visible. Points outside the
    /// image or with non-finite coordinates are visible (not occluded); they are clipped when
    /// drawn.
    pub fn is_visible(&self, p: Vec3) -> bool {
        if !(p.x.is_finite() && p.y.is_finite()) || p.is_nan() {
            return true;
        }
        let (w, h) = (self.width as f32, self.height as f32);
        if !(p.x >= 0.0 && p.y >= 0.0 && p.x < w && p.y < h) {
            return true;
        }
        let i0 = floor_f32(p.x - 0.5) as i64;
        let j0 = floor_f32(p.y - 0.5) as i64;
        for j in j0..=j0 + 1 {
            if j < 0 || j >= self.height as i64 {
                continue;
            }
            for i in i0..=i0 + 1 {
                if i < 0 || i >= self.width as i64 {
                    continue;
                }
                let k = j as usize * self.width as usize + i as usize;
                let d = self.depth[k];
                if p.z <= d + self.bias * (self.slope[k] + BIAS_UNITS_REL * d) {
                    return true;
                }
            }
        }
        false
    }
}

/// The rows of pixel centres face `face` may cover (`y0..=y1`, clamped to the image), by
/// [`setup`]'s operations, or `None` where `setup` rejects it for a corner (bad index,
/// non-finite, at or behind the near depth) or for its rows; `setup` may still reject it for
/// its columns or area.
#[inline]
fn row_range(face: &[u32; 3], screen: &[Vec3], height: u32) -> Option<(u32, u32)> {
    let v = corners(face, screen)?;
    let (y0, y1) = pixel_span([v[0].y, v[1].y, v[2].y], height);
    (y0 <= y1).then_some((y0 as u32, y1 as u32))
}

/// The projected corners of a face, or `None` for a bad index, a non-finite corner or one at
/// or behind the near depth.
#[inline]
fn corners(face: &[u32; 3], screen: &[Vec3]) -> Option<[Vec3; 3]> {
    let mut v = [Vec3::ZERO; 3];
    for (k, &i) in face.iter().enumerate() {
        let p = *screen.get(i as usize)?;
        if !p.is_finite() || p.z <= NEAR_DEPTH {
            return None;
        }
        v[k] = p;
    }
    Some(v)
}

/// The first and last pixel centres (as floats, clamped to `0..size`) between the least and
/// the greatest of three coordinates: centres i + 0.5 inside [min, max] are i in
/// [ceil(min - 0.5), floor(max - 0.5)] (a zero's sign does not matter: both ends become
/// integers). Empty where first > last.
#[inline]
fn pixel_span(c: [f32; 3], size: u32) -> (f32, f32) {
    let (min, max) = (c[0].min(c[1]).min(c[2]), c[0].max(c[1]).max(c[2]));
    (
        ceil_f32(min - 0.5).max(0.0),
        floor_f32(max - 0.5).min(size as f32 - 1.0),
    )
}

/// Sets up face `f` for rasterisation, or `None` if it is degenerate, off-screen, has a bad
/// index, a non-finite corner or a corner at or behind the near depth.
fn setup(
    f: u32,
    face: &[u32; 3],
    screen: &[Vec3],
    perspective: bool,
    width: u32,
    height: u32,
) -> Option<Tri> {
    let v = corners(face, screen)?;
    let s = [v[0].truncate(), v[1].truncate(), v[2].truncate()];
    let (x0, x1) = pixel_span([s[0].x, s[1].x, s[2].x], width);
    let (y0, y1) = pixel_span([s[0].y, s[1].y, s[2].y], height);
    if x0 > x1 || y0 > y1 {
        return None;
    }
    let area2 = (s[1] - s[0]).perp_dot(s[2] - s[0]).abs();
    if !area2.is_finite() || area2 <= 0.0 {
        return None;
    }
    let [(e0, c0), (e1, c1), (e2, c2)] = [
        Edge::new(&s, 1, 2, 0),
        Edge::new(&s, 2, 0, 1),
        Edge::new(&s, 0, 1, 2),
    ];
    let edges = [e0, e1, e2];
    let w = if perspective {
        [1.0 / v[0].z, 1.0 / v[1].z, 1.0 / v[2].z]
    } else {
        [v[0].z, v[1].z, v[2].z]
    };
    // Gradient of the barycentric weight l_k = e_k / area2 is the edge function's gradient.
    let mut grad = Vec2::ZERO;
    for k in 0..3 {
        let e = &edges[k];
        grad += w[k] * e.sign * Vec2::new(-e.d.y, e.d.x);
    }
    grad /= area2;
    Some(Tri {
        v: s,
        edge_codes: [c0, c1, c2],
        area2,
        w,
        grad_len: grad.length(),
        x0: x0 as u32,
        x1: x1 as u32,
        y0: y0 as u32,
        y1: y1 as u32,
        face: f,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic stream of floats in [0, 1).
    fn uniform(seed: u64) -> impl FnMut() -> f32 {
        let mut s = seed;
        move || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
            (s >> 40) as f32 / (1u64 << 24) as f32
        }
    }

    #[test]
    fn four_pixels_at_a_time_equal_one_at_a_time() {
        // Triangles of every size over a 37x21 image (rows not a multiple of four, bands that
        // end early), corners on pixel centres and edges through them (edge values of exactly
        // zero), some slivers, drawn over one another: both ways, bit for bit.
        let mut r = uniform(2024);
        let screen: Vec<Vec3> = (0..900)
            .map(|i| {
                let (x, y) = (r() * 50.0 - 6.0, r() * 32.0 - 5.0);
                let z = r() * 3.0 + 0.05;
                match i % 3 {
                    // On a pixel centre.
                    0 => Vec3::new(x.floor() + 0.5, y.floor() + 0.5, z),
                    // Near the one before: small triangles.
                    1 => Vec3::new(x * 0.1 + 10.0, y * 0.1 + 8.0, z),
                    _ => Vec3::new(x, y, z),
                }
            })
            .collect();
        let faces: Vec<[u32; 3]> = (0..3000u32)
            .map(|i| [(i * 7) % 900, (i * 13 + 1) % 900, (i * 31 + 2) % 900])
            .collect();
        for perspective in [false, true] {
            let tris: Vec<Tri> = faces
                .iter()
                .enumerate()
                .filter_map(|(f, face)| setup(f as u32, face, &screen, perspective, 37, 21))
                .collect();
            assert!(tris.len() > 1500, "{}", tris.len());
            let draw = |wide: bool, faces: bool| {
                let mut db = DepthBuffer::new(37, 21);
                db.set_keep_faces(faces);
                let row = db.width as usize;
                let chunk = row * BAND_ROWS;
                // The face ids not yet handed to a band (none without faces).
                let mut face_rest = &mut db.face[..];
                for (b, (depth, slope)) in db
                    .depth
                    .chunks_mut(chunk)
                    .zip(db.slope.chunks_mut(chunk))
                    .enumerate()
                {
                    let take = if faces { depth.len() } else { 0 };
                    let (face, rest) = std::mem::take(&mut face_rest).split_at_mut(take);
                    face_rest = rest;
                    let mut band = Band::new(b, row, depth, slope, face, true);
                    for t in &tris {
                        match (faces, wide) {
                            (true, true) => band.draw::<true, true>(t, perspective),
                            (true, false) => band.draw::<true, false>(t, perspective),
                            (false, true) => band.draw::<false, true>(t, perspective),
                            (false, false) => band.draw::<false, false>(t, perspective),
                        }
                    }
                }
                db
            };
            for faces in [false, true] {
                let (a, b) = (draw(true, faces), draw(false, faces));
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert!(a.depth.iter().filter(|d| d.is_finite()).count() > 500);
                assert_eq!(bits(&a.depth), bits(&b.depth));
                assert_eq!(bits(&a.slope), bits(&b.slope));
                assert_eq!(a.face, b.face);
            }
        }
    }

    #[test]
    fn lean_lists_draw_the_same_depths_slopes_and_faces() {
        // Overlapping triangles at many depths, larger than a band, partly off the image, on
        // a 97x61 image (bands that end early), drawn both ways, over a dirty buffer too.
        let mut r = uniform(99);
        let screen: Vec<Vec3> = (0..600)
            .map(|_| Vec3::new(r() * 120.0 - 10.0, r() * 80.0 - 10.0, r() * 3.0 + 0.1))
            .collect();
        let faces: Vec<[u32; 3]> = (0..3000)
            .map(|i| [(i * 7) % 600, (i * 13 + 1) % 600, (i * 31 + 2) % 600])
            .collect();
        let surf = SurfaceRef {
            positions: &[],
            normals: [&[]; 3],
            faces: &faces,
        };
        for perspective in [false, true] {
            for fresh in [false, true] {
                let draw = |lean: bool| {
                    let mut db = DepthBuffer::new(97, 61);
                    db.set_keep_faces(true);
                    db.depth.fill(0.7);
                    let mut scratch = RasterScratch::default();
                    db.rasterize_lists(&surf, &screen, perspective, &mut scratch, fresh, lean);
                    (db.depth, db.slope, db.face)
                };
                let (a, b) = (draw(false), draw(true));
                assert!(a.0.iter().filter(|d| d.is_finite() && **d != 0.7).count() > 1000);
                assert_eq!(
                    a.0.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                    b.0.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
                );
                assert_eq!(
                    a.1.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                    b.1.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
                );
                assert_eq!(a.2, b.2);
            }
        }
    }

    #[test]
    fn row_ranges_are_the_rows_setup_gives_and_reject_only_what_setup_rejects() {
        // Corners scattered over and around a 40x30 image, some behind the near depth, some
        // non-finite, one index out of range.
        let mut r = uniform(12345);
        let mut screen: Vec<Vec3> = (0..300)
            .map(|_| Vec3::new(r() * 60.0 - 10.0, r() * 50.0 - 10.0, r() * 4.0 - 0.5))
            .collect();
        screen[7].x = f32::NAN;
        screen[8].y = f32::INFINITY;
        let faces: Vec<[u32; 3]> = (0..2000)
            .map(|i| [(i * 7) % 300, (i * 13 + 1) % 300, (i * 31 + 2) % 301])
            .collect();
        let (mut set_up, mut ranged) = (0, 0);
        for (f, face) in faces.iter().enumerate() {
            for perspective in [false, true] {
                let tri = setup(f as u32, face, &screen, perspective, 40, 30);
                let rows = row_range(face, &screen, 30);
                if let Some(t) = tri {
                    assert_eq!(rows, Some((t.y0, t.y1)), "face {f}");
                    set_up += 1;
                }
                ranged += rows.is_some() as usize;
            }
        }
        assert!(set_up > 200 && ranged > set_up, "{set_up} {ranged}");
    }

    #[test]
    fn shared_edge_pixels_are_counted_once() {
        // Two triangles forming a square whose diagonal passes exactly through pixel centres.
        let screen = [
            Vec3::new(0.5, 0.5, 1.0),
            Vec3::new(8.5, 0.5, 1.0),
            Vec3::new(8.5, 8.5, 1.0),
            Vec3::new(0.5, 8.5, 1.0),
        ];
        let faces = [[0u32, 1, 2], [0, 2, 3]];
        let surf = SurfaceRef {
            positions: &[],
            normals: [&[]; 3],
            faces: &faces,
        };
        let tris: Vec<Tri> = faces
            .iter()
            .enumerate()
            .filter_map(|(f, face)| setup(f as u32, face, &screen, false, 10, 10))
            .collect();
        assert_eq!(tris.len(), 2);
        let mut counts = [[0u8; 10]; 10];
        for tri in &tris {
            for j in 0..10u32 {
                for i in 0..10u32 {
                    let p = Vec2::new(i as f32 + 0.5, j as f32 + 0.5);
                    if tri.edges().iter().all(|e| e.inside(e.eval(p))) {
                        counts[j as usize][i as usize] += 1;
                    }
                }
            }
        }
        for (j, row) in counts.iter().enumerate() {
            for (i, &c) in row.iter().enumerate() {
                // Centres on the shared diagonal inside the square: exactly one owner.
                if i == j && (1..8).contains(&i) {
                    assert_eq!(c, 1, "pixel ({i},{j})");
                }
                assert!(c <= 1, "pixel ({i},{j}) counted {c} times");
            }
        }
        // And the rasteriser agrees: the whole 8x8 block of interior centres is covered.
        let mut db = DepthBuffer::new(10, 10);
        db.rasterize_projected(&surf, &screen, false, &mut RasterScratch::default(), false);
        for i in 1..8 {
            assert_eq!(db.depth_at(i, i), 1.0, "diagonal pixel {i}");
            assert_eq!(db.depth_at(i, 8 - i), 1.0);
        }
        // Centres (i + 0.5) with i in 0..=8 lie in [0.5, 8.5]: at most 81, at least the 49
        // strictly inside plus the 7 inner diagonal ones.
        let covered = db.depths().iter().filter(|d| d.is_finite()).count();
        assert!((56..=81).contains(&covered), "{covered}");
    }

    #[test]
    fn without_faces_depths_and_slopes_are_the_same() {
        // A fan of overlapping triangles at different depths, perspective.
        let screen: Vec<Vec3> = (0..12)
            .map(|i| {
                let a = i as f32 * 0.9;
                Vec3::new(
                    20.0 + 15.0 * a.cos(),
                    17.0 + 12.0 * a.sin(),
                    1.0 + 0.1 * i as f32,
                )
            })
            .chain([Vec3::new(20.0, 17.0, 0.8)])
            .collect();
        let faces: Vec<[u32; 3]> = (0..12).map(|i| [12, i, (i + 5) % 12]).collect();
        let surf = SurfaceRef {
            positions: &[],
            normals: [&[]; 3],
            faces: &faces,
        };
        let mut with = DepthBuffer::new(40, 34);
        let mut without = DepthBuffer::new(40, 34);
        without.set_keep_faces(false);
        let mut scratch = RasterScratch::default();
        with.rasterize_projected(&surf, &screen, true, &mut scratch, true);
        without.rasterize_projected(&surf, &screen, true, &mut scratch, true);
        assert_eq!(with.depth, without.depth);
        assert_eq!(with.slope, without.slope);
        let seen = (0..34).flat_map(|j| (0..40).map(move |i| (i, j)));
        assert!(seen.clone().any(|(i, j)| with.face_at(i, j) != NO_FACE));
        assert!(seen.clone().all(|(i, j)| without.face_at(i, j) == NO_FACE));
        // Faces back on: kept again after the next drawing.
        without.set_keep_faces(true);
        without.rasterize_projected(&surf, &screen, true, &mut scratch, true);
        assert_eq!(with, without);
    }

    #[test]
    fn orthographic_depth_is_linear_and_slope_is_gradient() {
        // A plane tilted so that depth grows by 0.5 per pixel in x.
        let screen = [
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(20.0, 0.0, 11.0),
            Vec3::new(0.0, 20.0, 1.0),
        ];
        let faces = [[0u32, 1, 2]];
        let surf = SurfaceRef {
            positions: &[],
            normals: [&[]; 3],
            faces: &faces,
        };
        let mut db = DepthBuffer::new(20, 20);
        db.rasterize_projected(&surf, &screen, false, &mut RasterScratch::default(), false);
        assert!((db.depth_at(4, 2) - (1.0 + 0.5 * 4.5)).abs() < 1e-5);
        assert!((db.slope_at(4, 2) - 0.5).abs() < 1e-5);
        assert_eq!(db.face_at(4, 2), 0);
        assert_eq!(db.face_at(19, 19), NO_FACE);
        assert!(db.depth_at(19, 19).is_infinite());
    }
}
