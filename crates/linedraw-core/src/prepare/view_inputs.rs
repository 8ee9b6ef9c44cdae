//! The per-vertex inputs of the per-view kernel ([`crate::view::ViewFields::compute`]) in
//! structure-of-arrays form, split from the prepared quantities once per surface.

use crate::prepare::curvature::Curvature;
use glam::Vec3;
use rayon::prelude::*;

/// The per-vertex inputs of the per-view kernel in structure-of-arrays form (one array per
/// scalar), so that the loop over vertices runs in SIMD lanes. Built once by
/// [`Surface::prepare`](crate::prepare::Surface::prepare); object space.
#[derive(Clone, Debug, Default)]
pub struct ViewInputs {
    /// Position x, y, z.
    pub p: [Vec<f32>; 3],
    /// Unit normal x, y, z.
    pub n: [Vec<f32>; 3],
    /// pdir1 x, y, z.
    pub d1: [Vec<f32>; 3],
    /// pdir2 x, y, z.
    pub d2: [Vec<f32>; 3],
    /// curv1, curv2.
    pub k: [Vec<f32>; 2],
    /// C111, C112, C122, C222.
    pub c: [Vec<f32>; 4],
}

impl ViewInputs {
    /// Splits the surface's per-vertex quantities into arrays (the 18 arrays in parallel).
    pub fn new(positions: &[Vec3], normals: &[Vec3], curv: &Curvature, dcurv: &[[f32; 4]]) -> Self {
        let vecs = [positions, normals, &curv.pdir1, &curv.pdir2];
        let arrays: Vec<Vec<f32>> = (0..18)
            .into_par_iter()
            .map(|i| match i {
                0..12 => vecs[i / 3].iter().map(|p| p[i % 3]).collect(),
                12 => curv.curv1.clone(),
                13 => curv.curv2.clone(),
                _ => dcurv.iter().map(|d| d[i - 14]).collect(),
            })
            .collect();
        // In the order of the fields.
        let mut arrays = arrays.into_iter();
        let mut next = |_| arrays.next().unwrap_or_default();
        ViewInputs {
            p: std::array::from_fn(&mut next),
            n: std::array::from_fn(&mut next),
            d1: std::array::from_fn(&mut next),
            d2: std::array::from_fn(&mut next),
            k: std::array::from_fn(&mut next),
            c: std::array::from_fn(&mut next),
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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_array_holds_its_component() {
        let v = |k: f32| {
            (0..5)
                .map(|i| Vec3::new(k + i as f32, k + 0.25, k + 0.5))
                .collect()
        };
        let (p, n): (Vec<Vec3>, Vec<Vec3>) = (v(1.0), v(2.0));
        let curv = Curvature {
            curv1: (0..5).map(|i| 10.0 + i as f32).collect(),
            curv2: (0..5).map(|i| 20.0 + i as f32).collect(),
            pdir1: v(3.0),
            pdir2: v(4.0),
        };
        let dc: Vec<[f32; 4]> = (0..5)
            .map(|i| [i as f32, 1.0, 2.0, 3.0 + i as f32])
            .collect();
        let vi = ViewInputs::new(&p, &n, &curv, &dc);
        assert_eq!(vi.len(), 5);
        for (arr, src) in [
            (&vi.p, &p),
            (&vi.n, &n),
            (&vi.d1, &curv.pdir1),
            (&vi.d2, &curv.pdir2),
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
    }
}
