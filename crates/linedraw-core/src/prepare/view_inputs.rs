//! The per-vertex quantities of a prepared surface in structure-of-arrays form: the inputs of
//! the per-view kernel ([`crate::view::ViewFields::compute`]) and the one place the surface
//! keeps its normals, curvatures and their derivatives. The preparation computes them as
//! arrays of vectors (each vertex's values together, as its per-face passes read them), then
//! moves them here once, freeing each array of vectors as soon as it is split.

use crate::prepare::curvature::Curvature;
use glam::Vec3;
use rayon::prelude::*;

/// The per-vertex quantities of a prepared surface, one array per scalar, so that the loop
/// over vertices runs in SIMD lanes. Built once by
/// [`Surface::prepare`](crate::prepare::Surface::prepare); object space. The methods read one
/// vertex's values as vectors.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ViewInputs {
    /// Position x, y, z (a copy of the surface's positions, which stay an array of vectors).
    pub p: [Vec<f32>; 3],
    /// Unit normal x, y, z.
    pub n: [Vec<f32>; 3],
    /// pdir1 x, y, z. (pdir2 is not stored: it is normal × pdir1, bit for bit as the
    /// curvature pass made it, see [`ViewInputs::pdir2`].)
    pub d1: [Vec<f32>; 3],
    /// curv1, curv2 (1 / object units).
    pub k: [Vec<f32>; 2],
    /// C111, C112, C122, C222 (1 / object units²).
    pub c: [Vec<f32>; 4],
}

/// Splits an array of vectors into one array per component (the components in parallel);
/// `get(value, i)` reads component `i`.
fn split<T: Sync, const N: usize>(
    values: &[T],
    get: impl Fn(&T, usize) -> f32 + Sync,
) -> [Vec<f32>; N] {
    let parts: Vec<Vec<f32>> = (0..N)
        .into_par_iter()
        .map(|i| values.iter().map(|v| get(v, i)).collect())
        .collect();
    let mut parts = parts.into_iter();
    std::array::from_fn(|_| parts.next().unwrap_or_default())
}

/// [`split`] for vectors.
fn split3(values: &[Vec3]) -> [Vec<f32>; 3] {
    split(values, |v, i| v[i])
}

impl ViewInputs {
    /// Takes the surface's per-vertex quantities (copying the positions, moving the rest):
    /// each array of vectors is freed once split, so that at most one is held twice. `pdir2`
    /// is not among them ([`Curvature::pdir2`]): [`Self::pdir2`] computes it as the curvature
    /// pass does, normal × pdir1 (the same operations, so the same bits).
    pub fn new(
        positions: &[Vec3],
        normals: Vec<Vec3>,
        curv: Curvature,
        dcurv: Vec<[f32; 4]>,
    ) -> Self {
        let Curvature {
            curv1,
            curv2,
            pdir1,
        } = curv;
        // Each array of vectors is dropped as soon as it is split.
        let p = split3(positions);
        let n = split3(&normals);
        drop(normals);
        let d1 = split3(&pdir1);
        drop(pdir1);
        let c = split(&dcurv, |d, i| d[i]);
        drop(dcurv);
        ViewInputs {
            p,
            n,
            d1,
            k: [curv1, curv2],
            c,
        }
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.p[0].len()
    }

    /// True when there are no vertices.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Position of vertex `v`, object space.
    #[inline]
    pub fn position(&self, v: usize) -> Vec3 {
        vec3(&self.p, v)
    }

    /// Unit normal of vertex `v`, object space.
    #[inline]
    pub fn normal(&self, v: usize) -> Vec3 {
        vec3(&self.n, v)
    }

    /// Unit direction of curv1 at vertex `v`, tangent to the surface, object space.
    #[inline]
    pub fn pdir1(&self, v: usize) -> Vec3 {
        vec3(&self.d1, v)
    }

    /// Unit direction of curv2 at vertex `v`, normal × pdir1 (computed, not stored), object
    /// space.
    #[inline]
    pub fn pdir2(&self, v: usize) -> Vec3 {
        self.normal(v).cross(self.pdir1(v))
    }

    /// pdir2 x, y, z of every vertex ([`Self::pdir2`]), one array per component.
    pub fn pdir2_columns(&self) -> [Vec<f32>; 3] {
        let d2: Vec<Vec3> = (0..self.len())
            .into_par_iter()
            .with_min_len(4096)
            .map(|v| self.pdir2(v))
            .collect();
        split3(&d2)
    }

    /// Principal curvature of larger magnitude at each vertex (1 / object units).
    #[inline]
    pub fn curv1(&self) -> &[f32] {
        &self.k[0]
    }

    /// The other principal curvature at each vertex (1 / object units).
    #[inline]
    pub fn curv2(&self) -> &[f32] {
        &self.k[1]
    }

    /// Derivative of curvature at vertex `v`: (C111, C112, C122, C222) in the (pdir1, pdir2)
    /// frame (1 / object units²).
    #[inline]
    pub fn dcurv(&self, v: usize) -> [f32; 4] {
        self.c.each_ref().map(|c| c[v])
    }
}

#[inline]
fn vec3(a: &[Vec<f32>; 3], v: usize) -> Vec3 {
    Vec3::new(a[0][v], a[1][v], a[2][v])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_array_holds_its_component_and_the_accessors_read_them_back() {
        let v = |k: f32| -> Vec<Vec3> {
            (0..5)
                .map(|i| Vec3::new(k + i as f32, k + 0.25, k + 0.5))
                .collect()
        };
        let (p, n, d1) = (v(1.0), v(2.0), v(3.0));
        // pdir2 as the curvature pass makes it: normal × pdir1.
        let d2: Vec<Vec3> = n.iter().zip(&d1).map(|(n, d)| n.cross(*d)).collect();
        let curv = Curvature {
            curv1: (0..5).map(|i| 10.0 + i as f32).collect(),
            curv2: (0..5).map(|i| 20.0 + i as f32).collect(),
            pdir1: d1,
        };
        let dc: Vec<[f32; 4]> = (0..5)
            .map(|i| [i as f32, 1.0, 2.0, 3.0 + i as f32])
            .collect();
        let vi = ViewInputs::new(&p, n.clone(), curv.clone(), dc.clone());
        assert_eq!(vi.len(), 5);
        for (arr, src) in [
            (&vi.p, &p),
            (&vi.n, &n),
            (&vi.d1, &curv.pdir1),
            (&vi.pdir2_columns(), &d2),
        ] {
            for (c, a) in arr.iter().enumerate() {
                let want: Vec<f32> = src.iter().map(|x| x[c]).collect();
                assert_eq!(a, &want);
            }
        }
        assert_eq!(vi.k, [curv.curv1.clone(), curv.curv2.clone()]);
        for (c, a) in vi.c.iter().enumerate() {
            let want: Vec<f32> = dc.iter().map(|d| d[c]).collect();
            assert_eq!(a, &want);
        }
        for i in 0..5 {
            assert_eq!(vi.position(i), p[i]);
            assert_eq!(vi.normal(i), n[i]);
            assert_eq!(vi.pdir1(i), curv.pdir1[i]);
            assert_eq!(vi.pdir2(i), d2[i]);
            assert_eq!(curv.pdir2(i, n[i]), d2[i]);
            assert_eq!(vi.dcurv(i), dc[i]);
        }
        assert_eq!(vi.curv1(), curv.curv1);
        assert_eq!(vi.curv2(), curv.curv2);
    }
}
