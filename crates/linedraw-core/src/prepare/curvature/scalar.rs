//! The preparation's per-face fits and per-vertex sums written one face or vertex at a time,
//! as trimesh2 writes them: the oracle that the eight-lane passes of the parent module must
//! match bit for bit (tests only).

use super::{Curvature, diagonalize_curv, initial_frame, next, prev, proj_curv, proj_dcurv};
use crate::mesh::topology::CornerLists;
use crate::prepare::linalg::solve_spd;
use crate::prepare::normals::normalize_or_x;
use glam::Vec3;
use rayon::prelude::*;

/// A fit as trimesh2 keeps it: in its face frame (t, b), with t zero where the system was
/// singular (the eight-lane passes keep the coefficients only, and make the frame again).
#[derive(Clone, Copy, Debug, Default)]
pub struct ScalarFit {
    t: Vec3,
    b: Vec3,
    k: [f32; 4],
}

impl ScalarFit {
    /// The fit, or None where its system was singular.
    pub fn get(&self) -> Option<(Vec3, Vec3, [f32; 4])> {
        (self.t != Vec3::ZERO).then_some((self.t, self.b, self.k))
    }
}

/// The inputs of the per-vertex sums, as the passes take them.
pub struct Sums<'a> {
    pub positions: &'a [Vec3],
    pub faces: &'a [[u32; 3]],
    pub normals: &'a [Vec3],
    pub corner_areas: &'a [[f32; 3]],
    pub point_areas: &'a [f32],
    pub topo: &'a CornerLists,
    pub fits: &'a [ScalarFit],
}

/// The face frame of trimesh2: t along edge 0 (corner 1 → corner 2), b = n × t in the face
/// plane, and the three edge vectors e[j] opposite corner j.
#[inline]
fn face_frame(positions: &[Vec3], f: &[u32; 3]) -> ([Vec3; 3], Vec3, Vec3) {
    let e = face_edges(positions, f);
    let t = normalize_or_x(e[0]);
    let n = e[0].cross(e[1]);
    let b = normalize_or_x(n.cross(t));
    (e, t, b)
}

/// The three edge vectors of a face, e[j] opposite corner j (as in [`face_frame`]).
#[inline]
fn face_edges(positions: &[Vec3], f: &[u32; 3]) -> [Vec3; 3] {
    let v = [
        positions[f[0] as usize],
        positions[f[1] as usize],
        positions[f[2] as usize],
    ];
    [v[2] - v[1], v[0] - v[2], v[1] - v[0]]
}

/// The scalar twin of [`super::curvature_fits`].
pub fn curvature_fits(
    positions: &[Vec3],
    faces: &[[u32; 3]],
    normals: &[Vec3],
    fits: &mut Vec<ScalarFit>,
) {
    faces
        .par_iter()
        .map(|f| {
            let (e, t, b) = face_frame(positions, f);
            let mut m = [0.0f64; 3];
            let mut w = [[0.0f64; 3]; 3];
            for j in 0..3 {
                let (u, v) = (e[j].dot(t) as f64, e[j].dot(b) as f64);
                w[0][0] += u * u;
                w[0][1] += u * v;
                w[2][2] += v * v;
                let dn = normals[f[prev(j)] as usize] - normals[f[next(j)] as usize];
                let (dnu, dnv) = (dn.dot(t) as f64, dn.dot(b) as f64);
                m[0] += dnu * u;
                m[1] += dnu * v + dnv * u;
                m[2] += dnv * v;
            }
            w[1][1] = w[0][0] + w[2][2];
            w[1][2] = w[0][1];
            match solve_spd(w, m) {
                Some(k) => ScalarFit {
                    t,
                    b,
                    k: [k[0] as f32, k[1] as f32, k[2] as f32, 0.0],
                },
                None => ScalarFit::default(),
            }
        })
        .collect_into_vec(fits);
}

/// The scalar twin of [`super::dcurv_fits`].
pub fn dcurv_fits(
    positions: &[Vec3],
    faces: &[[u32; 3]],
    curv: &Curvature,
    pdir2: &[Vec3],
    fits: &mut Vec<ScalarFit>,
) {
    if fits.len() != faces.len() {
        fits.clear();
        fits.resize(faces.len(), ScalarFit::default());
    }
    fits.par_iter_mut()
        .zip(faces.par_iter())
        .for_each(|(fit, f)| {
            let (e, t, b) = match fit.get() {
                Some((t, b, _)) => (face_edges(positions, f), t, b),
                None => face_frame(positions, f),
            };
            let fcurv: [[f32; 3]; 3] = std::array::from_fn(|j| {
                let v = f[j] as usize;
                proj_curv(
                    curv.pdir1[v],
                    pdir2[v],
                    [curv.curv1[v], 0.0, curv.curv2[v]],
                    t,
                    b,
                )
            });
            let mut m = [0.0f64; 4];
            let mut w = [[0.0f64; 4]; 4];
            for j in 0..3 {
                let d: [f64; 3] =
                    std::array::from_fn(|i| (fcurv[prev(j)][i] - fcurv[next(j)][i]) as f64);
                let (u, v) = (e[j].dot(t) as f64, e[j].dot(b) as f64);
                w[0][0] += u * u;
                w[0][1] += u * v;
                w[3][3] += v * v;
                m[0] += u * d[0];
                m[1] += v * d[0] + 2.0 * u * d[1];
                m[2] += 2.0 * v * d[1] + u * d[2];
                m[3] += v * d[2];
            }
            w[1][1] = 2.0 * w[0][0] + w[3][3];
            w[1][2] = 2.0 * w[0][1];
            w[2][2] = w[0][0] + 2.0 * w[3][3];
            w[2][3] = w[0][1];
            *fit = match solve_spd(w, m) {
                Some(c) => ScalarFit {
                    t,
                    b,
                    k: c.map(|x| x as f32),
                },
                None => ScalarFit::default(),
            };
        });
}

/// The scalar twin of [`super::accumulate_curvature`], one vertex at a time, with pdir2 as
/// trimesh2 keeps it (stored, from its diagonalisation).
pub(super) fn accumulate_curvature(a: &Sums) -> (Curvature, Vec<Vec3>) {
    let mut out = Curvature::zeros(a.positions.len());
    let mut pdir2 = vec![Vec3::ZERO; a.positions.len()];
    (
        out.curv1.par_iter_mut(),
        out.curv2.par_iter_mut(),
        out.pdir1.par_iter_mut(),
        pdir2.par_iter_mut(),
    )
        .into_par_iter()
        .enumerate()
        .with_min_len(512)
        .for_each(|(v, (k1, k2, d1, d2))| {
            let (u0, v0) = initial_frame(v, a.positions, a.faces, a.normals[v], a.topo);
            let mut k = [0.0f32; 3];
            for &c in a.topo.corners(v) {
                let (f, j) = (c as usize / 3, c as usize % 3);
                if let Some((t, b, fk)) = a.fits[f].get() {
                    let wt = a.corner_areas[f][j] / a.point_areas[v];
                    let pk = proj_curv(t, b, [fk[0], fk[1], fk[2]], u0, v0);
                    for i in 0..3 {
                        k[i] += wt * pk[i];
                    }
                }
            }
            (*d1, *d2, *k1, *k2) = diagonalize_curv(u0, v0, k, a.normals[v]);
        });
    (out, pdir2)
}

/// The scalar twin of [`super::accumulate_dcurv`], one vertex at a time.
pub(super) fn accumulate_dcurv(a: &Sums, curv: &Curvature, pdir2: &[Vec3]) -> Vec<[f32; 4]> {
    (0..curv.curv1.len())
        .into_par_iter()
        .with_min_len(512)
        .map(|v| {
            let mut acc = [0.0f32; 4];
            for &c in a.topo.corners(v) {
                let (f, j) = (c as usize / 3, c as usize % 3);
                if let Some((t, b, fd)) = a.fits[f].get() {
                    let wt = a.corner_areas[f][j] / a.point_areas[v];
                    let pd = proj_dcurv(t, b, fd, curv.pdir1[v], pdir2[v]);
                    for i in 0..4 {
                        acc[i] += wt * pd[i];
                    }
                }
            }
            acc
        })
        .collect()
}
