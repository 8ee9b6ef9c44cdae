//! Timing of the whole PNG and SVG render at 1440x900 on a ~100k triangle sphere with ~5k
//! segments. Ignored by default; run with
//! `cargo test --release -p linedraw-core --test render_timing -- --ignored --nocapture`.

#[path = "render_geom.rs"]
mod geom;

use geom::*;
use glam::Vec3;
use linedraw_core::render::{DrawOptions, HiddenLines, Shading, render_png, render_svg};
use linedraw_core::{Camera, LineType};
use std::time::Instant;

#[test]
#[ignore]
fn timing_1440x900() {
    let s = uv_sphere(224, 224);
    let cam = Camera::rtsc_default(Vec3::ZERO, 1.0, 1440, 900);
    let mut segs = mesh_contour(&s, cam.eye);
    let n_contour = segs.len();
    // Suggestive-like lines on the sphere: latitude circles, front and back.
    for k in 0..12 {
        let y = -0.9 + 0.15 * k as f32;
        let r = (1.0 - y * y).sqrt() * 1.0005;
        segs.extend(polyline(
            &sample(380, 0.0, std::f32::consts::TAU, |t| {
                Vec3::new(r * t.cos(), y, r * t.sin())
            }),
            LineType::Suggestive,
        ));
    }
    println!(
        "{} triangles, {} segments ({} contour)",
        s.faces.len(),
        segs.len(),
        n_contour
    );
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        for (name, opts) in [
            ("lines only", DrawOptions::default()),
            (
                "dashed + gray",
                DrawOptions {
                    hidden: HiddenLines::Dashed,
                    shading: Shading::Gray,
                    ..DrawOptions::default()
                },
            ),
        ] {
            let mut best = f64::INFINITY;
            let mut bytes = 0;
            for _ in 0..5 {
                let t = Instant::now();
                let png = pool.install(|| render_png(&s.surf(), &segs, &cam, &opts));
                best = best.min(t.elapsed().as_secs_f64());
                bytes = png.len();
            }
            println!(
                "{threads} thread(s), render_png {name}: {:.1} ms ({bytes} bytes)",
                best * 1e3
            );
            if threads == 2 && opts.shading == Shading::Gray {
                let png = render_png(&s.surf(), &segs, &cam, &opts);
                let path = std::env::temp_dir().join("linedraw-render-timing.png");
                std::fs::write(&path, png).unwrap();
                println!("wrote {}", path.display());
            }
        }
        let t = Instant::now();
        let svg = pool.install(|| render_svg(&s.surf(), &segs, &cam, &DrawOptions::default()));
        println!(
            "{threads} thread(s), render_svg: {:.1} ms ({} bytes)",
            t.elapsed().as_secs_f64() * 1e3,
            svg.len()
        );
    }
}
