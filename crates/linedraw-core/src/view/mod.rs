//! Per-view fields at every vertex (DESIGN.md, "Per view"): n·v, κr and the suggestive
//! contour test, computed every frame on all cores, into buffers reused between frames.

pub mod camera;

pub use crate::params::FieldParams;
use crate::params::FieldThresholds;
use crate::prepare::Surface;
use crate::prepare::view_inputs::ViewInputs;
use crate::view::camera::{View, Viewpoint};
use glam::Vec3;
use rayon::prelude::*;
use std::mem::MaybeUninit;

/// Vertices per parallel work item.
const CHUNK: usize = 2048;

/// The per-view quantities of one vertex.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VertexView {
    /// n · v.
    pub ndotv: f32,
    /// κr sin²θ = curv1 u² + curv2 w² (rtsc keeps it undivided).
    pub kr: f32,
    /// Numerator of the suggestive-contour test: tanθ·DwKr - scthresh = num / ndotv, with
    /// num = (u³C111 + 3u²wC112 + 3uw²C122 + w³C222)/(u² + w²) - 2 ndotv tr² - scthresh ndotv.
    pub sctest_num: f32,
    /// The paper's eq. 5 test: sin²θ DwKr - t_d / fs² (positive where kept).
    pub td_test: f32,
}

/// DESIGN.md's per-vertex formulas, in one place: `v` the unit view vector, `n` the unit
/// normal, (pdir1, curv1), (pdir2, curv2) the principal frame, `c` = (C111, C112, C122, C222),
/// `scthresh` = sug_thresh / fs² and `tdthresh` = t_d / fs². In two halves, the view's
/// projections ([`view_projections`]) and what follows from them ([`view_from_projections`]),
/// which the per-view pass runs as separate loops (shorter chains of dependent operations,
/// more of which the processor overlaps); the operations are the same either way.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn vertex_view(
    v: Vec3,
    n: Vec3,
    pdir1: Vec3,
    pdir2: Vec3,
    curv1: f32,
    curv2: f32,
    c: [f32; 4],
    scthresh: f32,
    tdthresh: f32,
) -> VertexView {
    view_from_projections(
        view_projections(v, n, pdir1, pdir2),
        curv1,
        curv2,
        c,
        scthresh,
        tdthresh,
    )
}

/// The first half of [`vertex_view`]: n·v and the view vector's components u = v·pdir1 and
/// w = v·pdir2 in the tangent plane, as `[ndotv, u, w]`.
#[inline(always)]
pub fn view_projections(v: Vec3, n: Vec3, pdir1: Vec3, pdir2: Vec3) -> [f32; 3] {
    [v.dot(n), v.dot(pdir1), v.dot(pdir2)]
}

/// The second half of [`vertex_view`], from `[ndotv, u, w]` ([`view_projections`]).
#[inline(always)]
pub fn view_from_projections(
    [ndotv, u, w]: [f32; 3],
    curv1: f32,
    curv2: f32,
    c: [f32; 4],
    scthresh: f32,
    tdthresh: f32,
) -> VertexView {
    let (u2, w2) = (u * u, w * w);
    let kr = curv1 * u2 + curv2 * w2;
    let csc2theta = 1.0 / (u2 + w2);
    let dwii = (u2 * (u * c[0] + 3.0 * w * c[1]) + w2 * (3.0 * u * c[2] + w * c[3])) * csc2theta;
    let tr = (curv2 - curv1) * u * w * csc2theta;
    // sinθ · DwKr, with DwKr = C(ŵ,ŵ,ŵ) - 2 tr² cotθ.
    let sin_dwkr = dwii - 2.0 * ndotv * tr * tr;
    VertexView {
        ndotv,
        kr,
        sctest_num: sin_dwkr - scthresh * ndotv,
        td_test: (u2 + w2).sqrt() * sin_dwkr - tdthresh,
    }
}

/// Sign bits of a vertex's fields, for the extraction's quick rejection of faces.
pub mod sign {
    /// n·v > 0.
    pub const NDOTV_POS: u8 = 1;
    /// n·v < 0.
    pub const NDOTV_NEG: u8 = 2;
    /// κr > 0.
    pub const KR_POS: u8 = 4;
    /// κr < 0.
    pub const KR_NEG: u8 = 8;
    /// sctest_num > 0.
    pub const SCTEST_POS: u8 = 16;
}

/// Per-view fields of every vertex, stored as `[ndotv, kr, sctest_num, td_test]` per vertex
/// (the suggestive test's denominator is ndotv itself), plus the sign bits of ndotv and kr.
/// Reused across frames: `compute` allocates only when the vertex count grows.
#[derive(Clone, Debug, Default)]
pub struct ViewFields {
    /// `[ndotv, kr, sctest_num, td_test]` per vertex, in vertex order.
    pub values: Vec<[f32; 4]>,
    /// [`sign`] bits of ndotv and kr per vertex.
    pub signs: Vec<u8>,
    /// The parameters the values were computed with.
    params: FieldParams,
    /// Their object-space thresholds (with the feature size they were scaled by).
    thresholds: FieldThresholds,
    /// The view the values were computed for.
    view: View,
}

/// What the per-vertex kernel needs besides the surface: the view and both thresholds
/// already divided by fs².
#[derive(Clone, Copy)]
struct Kernel {
    vp: Viewpoint,
    scthresh: f32,
    tdthresh: f32,
}

/// The kernel over one chunk of vertices starting at `base`; written so that it vectorises
/// (no branches in the loop body).
#[inline(always)]
fn fields_chunk<'a>(
    inp: &'a ViewInputs,
    base: usize,
    k: Kernel,
    out: &mut [[f32; 4]],
    signs: &mut [u8],
) {
    let Kernel {
        vp,
        scthresh: sc,
        tdthresh: td,
    } = k;
    let n = out.len();
    let r = base..base + n;
    let part = |a: &'a [Vec<f32>; 3]| (&a[0][r.clone()], &a[1][r.clone()], &a[2][r.clone()]);
    let ((px, py, pz), (nx, ny, nz)) = (part(&inp.p), part(&inp.n));
    let (ax, ay, az) = part(&inp.d1);
    let (k1, k2) = (&inp.k[0][r.clone()], &inp.k[1][r.clone()]);
    let (c0, c1, c2, c3) = (
        &inp.c[0][r.clone()],
        &inp.c[1][r.clone()],
        &inp.c[2][r.clone()],
        &inp.c[3][r],
    );
    let (eye, dir, persp) = match vp {
        Viewpoint::Eye(c) => (c, Vec3::ZERO, 1.0f32),
        Viewpoint::Direction(d) => (Vec3::ZERO, d, 0.0f32),
    };
    // Three loops over the chunk, each a shorter chain of dependent operations than the whole
    // (so the processor overlaps more of them): the unit view vectors, then their
    // projections (in place of the vectors), then the rest. The scratch rows are left
    // uninitialised (zeroing them cost a 24 KiB memset a chunk, about as many instructions as
    // the kernel): the first loop writes every one of their first `n` entries, the later
    // loops read only those.
    let mut proj = [[MaybeUninit::<f32>::uninit(); CHUNK]; 3];
    let [pn, pu, pw] = &mut proj;
    let (pn, pu, pw) = (&mut pn[..n], &mut pu[..n], &mut pw[..n]);
    for i in 0..n {
        // v = normalize(c - p) for perspective, the constant direction otherwise.
        let v = Vec3::new(eye.x - px[i], eye.y - py[i], eye.z - pz[i]);
        let v = v * (persp / v.length()) + dir;
        [pn[i], pu[i], pw[i]] = [v.x, v.y, v.z].map(MaybeUninit::new);
    }
    // SAFETY (both loops below): entry i < n of each row was written by the first loop.
    for i in 0..n {
        let v = unsafe {
            Vec3::new(
                pn[i].assume_init(),
                pu[i].assume_init(),
                pw[i].assume_init(),
            )
        };
        // pdir2 = normal × pdir1 ([`ViewInputs::pdir2`]).
        let (nrm, d1) = (
            Vec3::new(nx[i], ny[i], nz[i]),
            Vec3::new(ax[i], ay[i], az[i]),
        );
        [pn[i], pu[i], pw[i]] = view_projections(v, nrm, d1, nrm.cross(d1)).map(MaybeUninit::new);
    }
    for i in 0..n {
        let f = view_from_projections(
            unsafe {
                [
                    pn[i].assume_init(),
                    pu[i].assume_init(),
                    pw[i].assume_init(),
                ]
            },
            k1[i],
            k2[i],
            [c0[i], c1[i], c2[i], c3[i]],
            sc,
            td,
        );
        out[i] = [f.ndotv, f.kr, f.sctest_num, f.td_test];
        let bit = |b: bool, v: u8| (b as u8) * v;
        signs[i] = bit(f.ndotv > 0.0, sign::NDOTV_POS)
            | bit(f.ndotv < 0.0, sign::NDOTV_NEG)
            | bit(f.kr > 0.0, sign::KR_POS)
            | bit(f.kr < 0.0, sign::KR_NEG)
            | bit(f.sctest_num > 0.0, sign::SCTEST_POS);
    }
}

/// The same kernel compiled for AVX-512 (16 lanes), chosen at run time where the processor
/// has it.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512bw,avx2,fma")]
fn fields_chunk_avx512(
    inp: &ViewInputs,
    base: usize,
    k: Kernel,
    out: &mut [[f32; 4]],
    signs: &mut [u8],
) {
    fields_chunk(inp, base, k, out, signs)
}

/// The same kernel compiled for AVX2 and FMA, chosen at run time where the processor has them.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn fields_chunk_avx2(
    inp: &ViewInputs,
    base: usize,
    k: Kernel,
    out: &mut [[f32; 4]],
    signs: &mut [u8],
) {
    fields_chunk(inp, base, k, out, signs)
}

impl ViewFields {
    /// Computes the fields of `surf` seen in `view`.
    pub fn compute(&mut self, surf: &Surface, view: &View, params: FieldParams) {
        let nv = surf.vertex_count();
        self.values.resize(nv, [0.0; 4]);
        self.signs.resize(nv, 0);
        let t = FieldThresholds::new(
            &params,
            surf.feature_size(),
            view.distance,
            surf.bsphere().radius,
        );
        self.params = params;
        self.thresholds = t;
        self.view = *view;
        let kernel = Kernel {
            vp: view.viewpoint,
            scthresh: t.scthresh,
            tdthresh: t.tdthresh,
        };
        let inp = &surf.view_inputs();
        #[cfg(target_arch = "x86_64")]
        let avx2 = std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma");
        #[cfg(target_arch = "x86_64")]
        let avx512 = avx2
            && std::is_x86_feature_detected!("avx512f")
            && std::is_x86_feature_detected!("avx512vl")
            && std::is_x86_feature_detected!("avx512bw");
        self.values
            .par_chunks_mut(CHUNK)
            .zip(self.signs.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(k, (out, signs))| {
                #[cfg(target_arch = "x86_64")]
                if avx512 {
                    // SAFETY: the processor supports these features (checked above).
                    unsafe { fields_chunk_avx512(inp, k * CHUNK, kernel, out, signs) };
                    return;
                }
                #[cfg(target_arch = "x86_64")]
                if avx2 {
                    // SAFETY: the processor supports AVX2 and FMA (checked above).
                    unsafe { fields_chunk_avx2(inp, k * CHUNK, kernel, out, signs) };
                    return;
                }
                fields_chunk(inp, k * CHUNK, kernel, out, signs);
            });
    }

    /// The parameters of the last [`Self::compute`].
    pub fn params(&self) -> &FieldParams {
        &self.params
    }

    /// The object-space thresholds of the last [`Self::compute`], with the feature size the
    /// view's lines are scaled by.
    pub fn thresholds(&self) -> &FieldThresholds {
        &self.thresholds
    }

    /// The feature size of the last [`Self::compute`] (object units): the override of its
    /// parameters or the surface's estimate.
    pub fn feature_size(&self) -> f32 {
        self.thresholds.feature_size
    }

    /// The view of the last [`Self::compute`].
    pub fn view(&self) -> &View {
        &self.view
    }

    /// n·v at vertex `i`.
    #[inline]
    pub fn ndotv(&self, i: usize) -> f32 {
        self.values[i][0]
    }

    /// κr sin²θ at vertex `i`.
    #[inline]
    pub fn kr(&self, i: usize) -> f32 {
        self.values[i][1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kr_is_normal_curvature_times_sin2() {
        // Saddle point with curv1 = 2 along x, curv2 = -1 along y, normal z; view from a
        // direction at 60° from the normal, azimuth 30° from pdir1.
        let (th, ph) = (60f32.to_radians(), 30f32.to_radians());
        let v = Vec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos());
        let f = vertex_view(v, Vec3::Z, Vec3::X, Vec3::Y, 2.0, -1.0, [0.0; 4], 0.0, 0.0);
        let kn = 2.0 * ph.cos().powi(2) - ph.sin().powi(2);
        assert!((f.ndotv - 0.5).abs() < 1e-6);
        assert!((f.kr - kn * th.sin().powi(2)).abs() < 1e-6);
        // DwKr = -2 tr² cotθ with tr = (k2 - k1) cosφ sinφ; test = sinθ DwKr.
        let tr = -3.0 * ph.cos() * ph.sin();
        let expect = th.sin() * (-2.0 * tr * tr * th.cos() / th.sin());
        assert!(
            (f.sctest_num - expect).abs() < 1e-5,
            "{} {}",
            f.sctest_num,
            expect
        );
        // A cubic term C111 along the view's tangent direction adds sinθ C(ŵ,ŵ,ŵ).
        let g = vertex_view(
            v,
            Vec3::Z,
            Vec3::X,
            Vec3::Y,
            1.0,
            1.0,
            [1.0, 0.0, 0.0, 0.0],
            0.5,
            0.0,
        );
        let expect = th.sin() * ph.cos().powi(3) - 0.5 * 0.5;
        assert!(
            (g.sctest_num - expect).abs() < 1e-5,
            "{} {}",
            g.sctest_num,
            expect
        );
        assert!((g.td_test - th.sin().powi(2) * ph.cos().powi(3)).abs() < 1e-5);
    }
}
