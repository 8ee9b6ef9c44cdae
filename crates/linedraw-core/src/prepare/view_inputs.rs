//! The per-vertex inputs of the per-view kernel ([`crate::view::ViewFields::compute`]) in
//! structure-of-arrays form, split from the prepared quantities once per surface.

use crate::prepare::curvature::Curvature;
use glam::Vec3;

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
    /// Splits the surface's per-vertex quantities into arrays.
    pub fn new(positions: &[Vec3], normals: &[Vec3], curv: &Curvature, dcurv: &[[f32; 4]]) -> Self {
        let split3 = |v: &[Vec3]| {
            [
                v.iter().map(|p| p.x).collect(),
                v.iter().map(|p| p.y).collect(),
                v.iter().map(|p| p.z).collect(),
            ]
        };
        ViewInputs {
            p: split3(positions),
            n: split3(normals),
            d1: split3(&curv.pdir1),
            d2: split3(&curv.pdir2),
            k: [curv.curv1.clone(), curv.curv2.clone()],
            c: std::array::from_fn(|i| dcurv.iter().map(|d| d[i]).collect()),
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
