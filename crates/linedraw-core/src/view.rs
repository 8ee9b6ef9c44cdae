//! Per-view fields at every vertex (DESIGN.md, "Per view"): n·v, κr and the suggestive
//! contour test, computed every frame on all cores, into buffers reused between frames.

use crate::camera::Viewpoint;
use crate::surface::Surface;
use glam::Vec3;
use rayon::prelude::*;

/// Vertices per parallel work item.
const CHUNK: usize = 4096;

/// Thresholds of the per-view fields, dimensionless (multiples of the feature size's powers,
/// as rtsc's sliders are).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldParams {
    /// Compute the suggestive-contour test (sctest) too.
    pub sctest: bool,
    /// rtsc's `sug_thresh`: the test is tanθ · DwKr > sug_thresh / fs². Default 0.01.
    pub sug_thresh: f32,
    /// The paper's t_d (eq. 5): keep where sin²θ · DwKr > t_d / fs²; 0 disables the field.
    pub td: f32,
}

impl Default for FieldParams {
    fn default() -> Self {
        FieldParams { sctest: true, sug_thresh: 0.01, td: 0.0 }
    }
}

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
/// `scthresh` = sug_thresh / fs² and `tdthresh` = t_d / fs².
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
    let ndotv = v.dot(n);
    let u = v.dot(pdir1);
    let w = v.dot(pdir2);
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

/// Per-view fields of every vertex, stored as `[ndotv, kr, sctest_num, td_test]` per vertex
/// (the suggestive test's denominator is ndotv itself). Reused across frames: `compute`
/// allocates only when the vertex count grows.
#[derive(Clone, Debug, Default)]
pub struct ViewFields {
    /// `[ndotv, kr, sctest_num, td_test]` per vertex, in vertex order.
    pub values: Vec<[f32; 4]>,
    /// The parameters the values were computed with.
    pub params: FieldParams,
    /// The feature size used (object units).
    pub feature_size: f32,
}

impl ViewFields {
    /// Computes the fields of `surf` seen from `vp`.
    pub fn compute(&mut self, surf: &Surface, vp: Viewpoint, params: FieldParams) {
        let nv = surf.vertex_count();
        self.values.resize(nv, [0.0; 4]);
        self.params = params;
        self.feature_size = surf.feature_size;
        let fs2 = surf.feature_size * surf.feature_size;
        let scthresh = params.sug_thresh / fs2;
        let tdthresh = params.td / fs2;
        let c = &surf.curvature;
        let sctest = params.sctest;
        self.values.par_chunks_mut(CHUNK).enumerate().for_each(|(k, out)| {
            let base = k * CHUNK;
            let range = base..base + out.len();
            let (pos, nrm) = (&surf.positions[range.clone()], &surf.normals[range.clone()]);
            let (d1, d2) = (&c.pdir1[range.clone()], &c.pdir2[range.clone()]);
            let (k1, k2, dc) = (&c.curv1[range.clone()], &c.curv2[range.clone()], &surf.dcurv[range]);
            let view = |i: usize| -> [f32; 4] {
                let v = vp.view_dir(pos[i]);
                if sctest {
                    let f = vertex_view(v, nrm[i], d1[i], d2[i], k1[i], k2[i], dc[i], scthresh, tdthresh);
                    [f.ndotv, f.kr, f.sctest_num, f.td_test]
                } else {
                    let (u, w) = (v.dot(d1[i]), v.dot(d2[i]));
                    [v.dot(nrm[i]), k1[i] * u * u + k2[i] * w * w, 0.0, 0.0]
                }
            };
            for (i, o) in out.iter_mut().enumerate() {
                *o = view(i);
            }
        });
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
        assert!((f.sctest_num - expect).abs() < 1e-5, "{} {}", f.sctest_num, expect);
        // A cubic term C111 along the view's tangent direction adds sinθ C(ŵ,ŵ,ŵ).
        let g = vertex_view(v, Vec3::Z, Vec3::X, Vec3::Y, 1.0, 1.0, [1.0, 0.0, 0.0, 0.0], 0.5, 0.0);
        let expect = th.sin() * ph.cos().powi(3) - 0.5 * 0.5;
        assert!((g.sctest_num - expect).abs() < 1e-5, "{} {}", g.sctest_num, expect);
        assert!((g.td_test - th.sin().powi(2) * ph.cos().powi(3)).abs() < 1e-5);
    }
}
