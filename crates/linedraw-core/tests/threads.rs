//! Results do not depend on the number of threads.

use glam::Vec3;
use linedraw_core::View;
use linedraw_core::extract::{ExtractParams, extract_view};
use linedraw_core::mesh::shapes::builtin_blob;
use linedraw_core::view::FieldParams;
use linedraw_core::view::camera::Viewpoint;
use linedraw_core::{Segment, Surface};

fn run(threads: usize) -> (Surface, Vec<Segment>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let s = Surface::prepare(builtin_blob());
        let segs = extract_view(
            &s,
            &View::of(&s, Viewpoint::Eye(Vec3::new(1.0, 2.0, 6.0))),
            FieldParams::default(),
            &ExtractParams {
                // Every field line, the curvature-based ones with their per-view passes too.
                lines: linedraw_core::LineSet::DEFAULT
                    .iter()
                    .chain(linedraw_core::extract::features::FEATURE_TYPES.iter())
                    .collect(),
                ..ExtractParams::default()
            },
        );
        (s, segs)
    })
}

#[test]
fn same_surface_and_segments_with_one_and_two_threads() {
    let (a, sa) = run(1);
    let (b, sb) = run(2);
    assert_eq!(a.normals(), b.normals());
    assert_eq!(a.curvature().curv1, b.curvature().curv1);
    assert_eq!(a.curvature().curv2, b.curvature().curv2);
    assert_eq!(a.curvature().pdir1, b.curvature().pdir1);
    assert_eq!(a.dcurv(), b.dcurv());
    assert_eq!(a.feature_size(), b.feature_size());
    assert!(sa.len() > 100);
    assert_eq!(sa, sb);
}
