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
    // Normals, curvatures, directions and derivatives, every array.
    assert_eq!(a.view_inputs(), b.view_inputs());
    assert_eq!(a.view_inputs().len(), a.vertex_count());
    assert_eq!(a.feature_size(), b.feature_size());
    assert!(sa.len() > 100);
    assert_eq!(sa, sb);
}

/// PNG drawings of the blob with every option that changes the drawing path (shading, hidden
/// lines dashed or shown), two image sizes, on a pool of `threads`. Each is drawn twice on
/// the same pool, so that the second reuses the buffers the first left on its thread.
fn drawings(threads: usize) -> Vec<Vec<u8>> {
    use linedraw_core::raster::{DrawOptions, HiddenLines, Shading, SurfaceRef, render_png};
    use linedraw_core::{Camera, Light};
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let s = Surface::prepare(builtin_blob());
        let b = *s.bsphere();
        let surf = SurfaceRef::of(&s);
        let mut out = Vec::new();
        for (w, h) in [(400, 300), (160, 240)] {
            let mut cam = Camera::rtsc_default(b.center, b.radius, w, h);
            cam.eye = b.center + Vec3::new(1.0, 2.0, 4.0).normalize() * 5.0 * b.radius;
            let view = View::from_camera(&cam, b.center, Light::HEADLIGHT);
            let segs = extract_view(&s, &view, FieldParams::default(), &ExtractParams::default());
            for (hidden, shading) in [
                (HiddenLines::None, Shading::None),
                (HiddenLines::Dashed, Shading::Gooch),
                (HiddenLines::Show, Shading::Toon),
            ] {
                let opts = DrawOptions {
                    hidden,
                    shading,
                    ..DrawOptions::default()
                };
                let first = render_png(&surf, &segs, &cam, &opts);
                let again = render_png(&surf, &segs, &cam, &opts);
                assert_eq!(first, again, "{w}x{h} {hidden:?} {shading:?} drawn again");
                out.push(first);
            }
        }
        out
    })
}

#[test]
fn same_png_drawings_with_one_two_and_three_threads() {
    let one = drawings(1);
    assert_eq!(one.len(), 6);
    // The options do change the drawing.
    assert_ne!(one[0], one[1]);
    assert_ne!(one[1], one[2]);
    assert_eq!(one, drawings(2));
    assert_eq!(one, drawings(3));
}

/// Views of the blob drawn as a batch does: several drawings at once on a pool of `threads`
/// (each drawing parallel inside too, so that a thread may start one while inside another).
fn batch(threads: usize) -> Vec<Vec<u8>> {
    use linedraw_core::raster::{DrawOptions, Shading, SurfaceRef, render_png};
    use linedraw_core::{Camera, Light};
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let s = Surface::prepare(builtin_blob());
        let b = *s.bsphere();
        let surf = SurfaceRef::of(&s);
        (0..8)
            .into_par_iter()
            .map(|v| {
                let a = v as f32 * 0.8;
                let mut cam = Camera::rtsc_default(b.center, b.radius, 320, 200);
                cam.eye = b.center + Vec3::new(a.cos(), 0.3, a.sin()).normalize() * 5.0 * b.radius;
                let view = View::from_camera(&cam, b.center, Light::HEADLIGHT);
                let segs =
                    extract_view(&s, &view, FieldParams::default(), &ExtractParams::default());
                let opts = DrawOptions {
                    shading: if v % 2 == 0 {
                        Shading::None
                    } else {
                        Shading::Gray
                    },
                    ..DrawOptions::default()
                };
                render_png(&surf, &segs, &cam, &opts)
            })
            .collect()
    })
}

#[test]
fn drawings_in_parallel_equal_drawings_one_at_a_time() {
    let one = batch(1);
    assert_ne!(one[0], one[2], "the views differ");
    assert_eq!(one, batch(2));
    assert_eq!(one, batch(3));
}
