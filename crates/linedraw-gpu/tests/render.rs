//! The GPU render passes against the analytic silhouette and the CPU renderer
//! (`linedraw_core::raster::render_rgb`). Skips (passing) where no adapter exists.

use glam::Vec3;
use linedraw_core::extract::extract_view;
use linedraw_core::raster::{DrawOptions, HiddenLines, SurfaceRef, render_rgb};
use linedraw_core::{
    Camera, ExtractParams, FieldParams, Mesh, Projection, Surface, io, mesh::shapes,
};
use linedraw_core::{Light, View};
mod common;
use common::context;
use linedraw_gpu::render::GpuRenderer;
use linedraw_gpu::{GpuContext, GpuExtractor, GpuSurface};

const FOV: f32 = 40.0;

fn camera(eye: Vec3, target: Vec3, w: u32, h: u32) -> Camera {
    Camera {
        eye,
        target,
        up: Vec3::Y,
        projection: Projection::Perspective { fov_y_deg: FOV },
        width: w,
        height: h,
    }
}

/// GPU and CPU images of one view.
fn both(ctx: &GpuContext, surf: &Surface, cam: &Camera) -> (Vec<u8>, Vec<u8>) {
    let (fp, ep, opts) = (
        FieldParams::default(),
        ExtractParams::default(),
        DrawOptions::default(),
    );
    let mut ex = GpuExtractor::new(ctx, GpuSurface::upload(ctx, surf).unwrap()).unwrap();
    let mut r = GpuRenderer::new(ctx, cam.width, cam.height).unwrap();
    let gpu = r
        .render(
            &mut ex,
            cam,
            &View::from_camera(cam, surf.bsphere().center, Light::HEADLIGHT),
            fp,
            &ep,
            &opts,
        )
        .expect("GPU render");
    let segs = extract_view(surf, &View::of(surf, cam.viewpoint()), fp, &ep);
    let sref = SurfaceRef::of(surf);
    let cpu = render_rgb(&sref, &segs, cam, &opts);
    assert_eq!(gpu.len(), cpu.len());
    (gpu, cpu)
}

/// Dark pixels: mean of the channels below 128.
fn dark(rgb: &[u8]) -> Vec<bool> {
    rgb.chunks_exact(3)
        .map(|p| (p[0] as u32 + p[1] as u32 + p[2] as u32) < 3 * 128)
        .collect()
}

fn iou(a: &[bool], b: &[bool]) -> f64 {
    let i = a.iter().zip(b).filter(|(x, y)| **x && **y).count();
    let u = a.iter().zip(b).filter(|(x, y)| **x || **y).count();
    if u == 0 { 1.0 } else { i as f64 / u as f64 }
}

fn compare(ctx: &GpuContext, name: &str, surf: &Surface, w: u32, h: u32) -> f64 {
    let (c, r) = (surf.bsphere().center, surf.bsphere().radius);
    let cam = camera(c + Vec3::new(0.0, 0.0, 5.0 * r), c, w, h);
    let (gpu, cpu) = both(ctx, surf, &cam);
    let (g, k) = (dark(&gpu), dark(&cpu));
    let v = iou(&g, &k);
    eprintln!(
        "{name}: IoU of dark pixels {v:.3} (GPU {}, CPU {})",
        g.iter().filter(|x| **x).count(),
        k.iter().filter(|x| **x).count()
    );
    v
}

#[test]
fn sphere_silhouette_ring() {
    let Some(ctx) = context() else { return };
    let surf = Surface::prepare(shapes::icosphere(1.0, 5));
    let (w, h) = (320u32, 240u32);
    let cam = camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, w, h);
    let (gpu, _) = both(&ctx, &surf, &cam);
    let d = dark(&gpu);
    let (mut sum, mut n) = (0.0f64, 0usize);
    for j in 0..h {
        for i in 0..w {
            if d[(j * w + i) as usize] {
                let (x, y) = (i as f64 + 0.5 - 160.0, j as f64 + 0.5 - 120.0);
                sum += (x * x + y * y).sqrt();
                n += 1;
            }
        }
    }
    assert!(n > 100, "{n} dark pixels");
    let mean = sum / n as f64;
    // Tangent cone from distance 4 to a unit sphere: tan α = 1 / sqrt(15).
    let scale = 0.5 * h as f64 / (0.5 * (FOV as f64).to_radians()).tan();
    let radius = scale / 15f64.sqrt();
    eprintln!("mean ring radius {mean:.2} px, analytic {radius:.2} px, {n} dark pixels");
    assert!((mean - radius).abs() < 2.0, "{mean} vs {radius}");
    let px = |i: u32, j: u32| &gpu[3 * (j * w + i) as usize..][..3];
    for (i, j) in [(160, 120), (0, 0), (w - 1, 0), (0, h - 1), (w - 1, h - 1)] {
        assert_eq!(px(i, j), [255, 255, 255], "pixel {i},{j}");
    }
}

#[test]
fn matches_cpu_renderer() {
    let Some(ctx) = context() else { return };
    let sphere = Surface::prepare(shapes::icosphere(1.0, 5));
    let cam = camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 320, 240);
    let (gpu, cpu) = both(&ctx, &sphere, &cam);
    let v = iou(&dark(&gpu), &dark(&cpu));
    eprintln!("icosphere: IoU of dark pixels {v:.3}");
    assert!(v >= 0.7, "icosphere IoU {v}");
    let blob = Surface::prepare(shapes::builtin_blob());
    let v = compare(&ctx, "blob", &blob, 640, 480);
    assert!(v >= 0.7, "blob IoU {v}");
    if let Some(p) = linedraw_models::model_path("stanford-bunny.ply") {
        let bunny = Surface::prepare(io::load(&p).expect("bunny loads"));
        let v = compare(&ctx, "bunny", &bunny, 1440, 900);
        assert!(v >= 0.7, "bunny IoU {v}");
    } else {
        eprintln!("bunny not found; skipped");
    }
}

/// A unit sphere and a small square (its boundary a segment loop) at z = `z`.
fn sphere_and_square(z: f32) -> Surface {
    let s = shapes::icosphere(1.0, 4);
    let mut pos = s.positions.clone();
    let mut faces = s.faces.clone();
    let b = pos.len() as u32;
    for (x, y) in [(-0.3, -0.3), (0.3, -0.3), (0.3, 0.3), (-0.3, 0.3)] {
        pos.push(Vec3::new(x, y, z));
    }
    faces.push([b, b + 1, b + 2]);
    faces.push([b, b + 2, b + 3]);
    Surface::prepare(Mesh::new(pos, faces))
}

/// Pixels of the boundary colour (blue well above red).
fn blue(rgb: &[u8]) -> usize {
    rgb.chunks_exact(3)
        .filter(|p| p[2] as i32 > p[0] as i32 + 60)
        .count()
}

#[test]
fn segment_behind_sphere_is_hidden() {
    let Some(ctx) = context() else { return };
    let cam = camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 320, 240);
    // Behind: the square's boundary is occluded by the sphere.
    let (gpu, cpu) = both(&ctx, &sphere_and_square(-2.0), &cam);
    assert_eq!(blue(&cpu), 0);
    assert_eq!(blue(&gpu), 0, "hidden boundary drawn");
    let (g, k) = (dark(&gpu), dark(&cpu));
    // No dark pixel where the CPU has none within one pixel.
    let (w, h) = (320i32, 240i32);
    let near_cpu = |i: i32, j: i32| {
        (-1..=1).any(|dj| {
            (-1..=1).any(|di| {
                let (x, y) = (i + di, j + dj);
                x >= 0 && y >= 0 && x < w && y < h && k[(y * w + x) as usize]
            })
        })
    };
    let stray = (0..h)
        .flat_map(|j| (0..w).map(move |i| (i, j)))
        .filter(|&(i, j)| g[(j * w + i) as usize] && !near_cpu(i, j))
        .count();
    assert_eq!(stray, 0, "{stray} dark GPU pixels away from the CPU's");
    // In front: drawn by both.
    let (gpu, cpu) = both(&ctx, &sphere_and_square(2.0), &cam);
    eprintln!(
        "front square: blue pixels GPU {}, CPU {}",
        blue(&gpu),
        blue(&cpu)
    );
    assert!(blue(&cpu) > 50 && blue(&gpu) > 50);
}

#[test]
fn hidden_lines_shown_faintly() {
    let Some(ctx) = context() else { return };
    let cam = camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 320, 240);
    let surf = sphere_and_square(-2.0);
    let opts = DrawOptions {
        hidden: HiddenLines::Show,
        ..Default::default()
    };
    let (fp, ep) = (FieldParams::default(), ExtractParams::default());
    let mut ex = GpuExtractor::new(&ctx, GpuSurface::upload(&ctx, &surf).unwrap()).unwrap();
    let mut r = GpuRenderer::new(&ctx, 320, 240).unwrap();
    let gpu = r
        .render(
            &mut ex,
            &cam,
            &View::from_camera(&cam, surf.bsphere().center, Light::HEADLIGHT),
            fp,
            &ep,
            &opts,
        )
        .unwrap();
    let segs = extract_view(&surf, &View::of(&surf, cam.viewpoint()), fp, &ep);
    let sref = SurfaceRef::of(&surf);
    let cpu = render_rgb(&sref, &segs, &cam, &opts);
    // The hidden square's boundary: bluish, light (35 % opacity).
    let tint = |rgb: &[u8]| {
        rgb.chunks_exact(3)
            .filter(|p| p[2] as i32 > p[0] as i32 + 20 && p[0] > 128)
            .count()
    };
    let (g, c) = (tint(&gpu), tint(&cpu));
    eprintln!("hidden square shown: tinted pixels GPU {g}, CPU {c}");
    assert!(c > 50 && g as f64 > 0.8 * c as f64 && (g as f64) < 1.25 * c as f64);
    // No full-strength blue: the square stays hidden.
    let strong = gpu
        .chunks_exact(3)
        .filter(|p| p[2] as i32 > p[0] as i32 + 60 && p[0] < 128)
        .count();
    assert_eq!(strong, 0, "hidden boundary drawn at full strength");
}

#[test]
fn render_shaders_validate() {
    use linedraw_gpu::render::{ARGS_WGSL, DEPTH_WGSL, LINES_WGSL};
    for (name, src) in [
        ("depth.wgsl", DEPTH_WGSL),
        ("lines.wgsl", LINES_WGSL),
        ("args.wgsl", ARGS_WGSL),
    ] {
        let module = naga::front::wgsl::parse_str(src)
            .unwrap_or_else(|e| panic!("{name}: parse error:\n{}", e.emit_to_string(src)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}: validation error:\n{}", e.emit_to_string(src)));
    }
}

/// The renderer draws every face range: a bunny split by a forced 192 KiB binding limit (and
/// segment buffers starting at 16 segments, so the first frame must grow and redraw) gives
/// the same image as the unsplit upload.
#[test]
fn split_ranges_render_alike() {
    use linedraw_gpu::UploadOptions;
    let Some(ctx) = context() else { return };
    let Some(p) = linedraw_models::model_path("stanford-bunny.ply") else {
        eprintln!("bunny not found; skipped");
        return;
    };
    let surf = Surface::prepare(io::load(&p).expect("bunny loads"));
    let (c, r) = (surf.bsphere().center, surf.bsphere().radius);
    let cam = camera(c + Vec3::new(0.0, 0.0, 5.0 * r), c, 480, 300);
    let (fp, ep, opts) = (
        FieldParams::default(),
        ExtractParams::default(),
        DrawOptions::default(),
    );
    let mut one = GpuExtractor::new(&ctx, GpuSurface::upload(&ctx, &surf).unwrap()).unwrap();
    let split = GpuSurface::upload_with(
        &ctx,
        &surf,
        UploadOptions {
            max_binding_bytes: Some(192 * 1024),
            initial_segments: Some(16),
        },
    )
    .unwrap();
    assert!(split.range_count() > 10);
    let mut many = GpuExtractor::new(&ctx, split).unwrap();
    let mut r = GpuRenderer::new(&ctx, 480, 300).unwrap();
    let a = r
        .render(
            &mut one,
            &cam,
            &View::from_camera(&cam, surf.bsphere().center, Light::HEADLIGHT),
            fp,
            &ep,
            &opts,
        )
        .unwrap();
    let b = r
        .render(
            &mut many,
            &cam,
            &View::from_camera(&cam, surf.bsphere().center, Light::HEADLIGHT),
            fp,
            &ep,
            &opts,
        )
        .unwrap();
    assert!(many.regrows > 0);
    let dark_a = dark(&a).iter().filter(|x| **x).count();
    assert!(dark_a > 500, "{dark_a} dark pixels");
    let differ = a
        .chunks_exact(3)
        .zip(b.chunks_exact(3))
        .filter(|(x, y)| x != y)
        .count();
    assert_eq!(
        differ, 0,
        "{differ} pixels differ between split and unsplit"
    );
}

/// GPU and CPU images of one view with the given options.
fn both_with(
    ctx: &GpuContext,
    surf: &Surface,
    cam: &Camera,
    opts: &DrawOptions,
) -> (Vec<u8>, Vec<u8>) {
    let (fp, ep) = (FieldParams::default(), ExtractParams::default());
    let mut ex = GpuExtractor::new(ctx, GpuSurface::upload(ctx, surf).unwrap()).unwrap();
    let mut r = GpuRenderer::new(ctx, cam.width, cam.height).unwrap();
    let gpu = r
        .render(
            &mut ex,
            cam,
            &View::from_camera(cam, surf.bsphere().center, Light::HEADLIGHT),
            fp,
            &ep,
            opts,
        )
        .expect("GPU render");
    let segs = extract_view(surf, &View::of(surf, cam.viewpoint()), fp, &ep);
    let sref = SurfaceRef::of(surf);
    (gpu, render_rgb(&sref, &segs, cam, opts))
}

/// Mean absolute difference per channel, 0..255.
fn mean_diff(a: &[u8], b: &[u8]) -> f64 {
    let s: u64 = a.iter().zip(b).map(|(x, y)| x.abs_diff(*y) as u64).sum();
    s as f64 / a.len() as f64
}

/// Shaded base meshes: gray, toon and Gooch on the GPU against the CPU raster. With the lines
/// off, the mean colour difference between GPU and CPU (per channel, over the image) is at most
/// a tenth of the difference the shading itself makes to the CPU image (they differ at the
/// silhouette's anti-aliasing and where toon bands fall between interpolated normals). With
/// the lines on, the pixels the lines darken (by over 40 levels a channel on average against
/// the same renderer's lines-off image) overlap with IoU ≥ 0.7. Gooch must be visibly
/// cool-to-warm: bluish pixels at the silhouette and yellowish ones facing the eye, in both.
#[test]
fn shading_matches_cpu() {
    use linedraw_core::raster::Shading;
    let Some(ctx) = context() else { return };
    let surf = Surface::prepare(shapes::builtin_blob());
    let (c, r) = (surf.bsphere().center, surf.bsphere().radius);
    let cam = camera(c + Vec3::new(0.0, 0.0, 5.0 * r), c, 480, 360);
    let (_, cpu_plain) = both_with(&ctx, &surf, &cam, &DrawOptions::default());
    for shading in [Shading::Gray, Shading::Toon, Shading::Gooch] {
        let opts = DrawOptions {
            shading,
            ..Default::default()
        };
        let mut bare = opts;
        for w in &mut bare.style.lines {
            w.width_px = 0.0;
        }
        let (gpu, cpu) = both_with(&ctx, &surf, &cam, &opts);
        let (gpu_bare, cpu_bare) = both_with(&ctx, &surf, &cam, &bare);
        let d = mean_diff(&gpu_bare, &cpu_bare);
        let effect = mean_diff(&cpu_bare, &cpu_plain);
        let darkened = |with: &[u8], without: &[u8]| -> Vec<bool> {
            with.chunks_exact(3)
                .zip(without.chunks_exact(3))
                .map(|(a, b)| {
                    let (sa, sb) = (
                        a.iter().map(|&x| x as i32).sum::<i32>(),
                        b.iter().map(|&x| x as i32).sum::<i32>(),
                    );
                    sb - sa > 120
                })
                .collect()
        };
        let v = iou(&darkened(&gpu, &gpu_bare), &darkened(&cpu, &cpu_bare));
        eprintln!(
            "{shading:?}: mean |GPU - CPU| {d:.2}/255 (shading itself {effect:.1}), line IoU {v:.3}"
        );
        assert!(effect > 3.0, "{shading:?} draws no base mesh");
        assert!(
            d <= 0.1 * effect,
            "{shading:?}: mean difference {d}, shading itself {effect}"
        );
        assert!(v >= 0.7, "{shading:?}: IoU {v}");
        if shading == Shading::Gooch {
            let bluish = |img: &[u8]| {
                img.chunks_exact(3)
                    .filter(|p| p[2] as i32 > p[0] as i32 + 40)
                    .count()
            };
            let yellowish = |img: &[u8]| {
                img.chunks_exact(3)
                    .filter(|p| p[0] as i32 > p[2] as i32 + 40 && p[1] as i32 > p[2] as i32 + 40)
                    .count()
            };
            for (name, img) in [("GPU", &gpu_bare), ("CPU", &cpu_bare)] {
                let (b, y) = (bluish(img), yellowish(img));
                eprintln!("Gooch {name}: {b} bluish, {y} yellowish pixels");
                assert!(b > 500 && y > 5000, "{name}: {b} bluish, {y} yellowish");
            }
        }
    }
}

/// Dashed hidden lines: the hidden square behind the sphere drawn dashed covers about half the
/// pixels it covers drawn solid (4 px dash, 4 px gap), on both renderers, and the GPU's dashed
/// coverage is within 30 % of the CPU's (the GPU measures dashes along each segment's major
/// axis, the CPU along the line); the visible lines match.
#[test]
fn dashed_hidden_lines_match_cpu() {
    let Some(ctx) = context() else { return };
    let cam = camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 320, 240);
    let surf = sphere_and_square(-2.0);
    let tint = |rgb: &[u8]| {
        rgb.chunks_exact(3)
            .filter(|p| p[2] as i32 > p[0] as i32 + 20 && p[0] > 128)
            .count()
    };
    let mut counts = Vec::new();
    for hidden in [HiddenLines::Show, HiddenLines::Dashed] {
        let opts = DrawOptions {
            hidden,
            ..Default::default()
        };
        let (gpu, cpu) = both_with(&ctx, &surf, &cam, &opts);
        let (g, c) = (tint(&gpu), tint(&cpu));
        eprintln!("{hidden:?}: hidden-line pixels GPU {g}, CPU {c}");
        counts.push((g as f64, c as f64));
        let v = iou(&dark(&gpu), &dark(&cpu));
        assert!(v >= 0.7, "{hidden:?}: visible-line IoU {v}");
    }
    let ((gs, cs), (gd, cd)) = (counts[0], counts[1]);
    assert!(cs > 100.0 && gs > 100.0);
    for (name, r) in [("GPU", gd / gs), ("CPU", cd / cs)] {
        assert!((0.3..=0.7).contains(&r), "{name}: dashed/solid {r:.2}");
    }
    assert!(
        gd > 0.7 * cd && gd < 1.3 * cd,
        "dashed GPU {gd} vs CPU {cd}"
    );
}

/// The interactive path: frames drawn with `draw` (no read-back, no capacity wait) grow
/// segment buffers that start too small within a couple of frames, after which a frame holds
/// every segment (the blocking check then finds nothing to grow).
#[test]
fn interactive_frames_grow_without_waiting() {
    use linedraw_gpu::UploadOptions;
    let Some(ctx) = context() else { return };
    let surf = Surface::prepare(shapes::builtin_blob());
    let (c, r) = (surf.bsphere().center, surf.bsphere().radius);
    let cam = camera(c + Vec3::new(0.0, 0.0, 5.0 * r), c, 160, 120);
    let (fp, ep, opts) = (
        FieldParams::default(),
        ExtractParams::default(),
        DrawOptions::default(),
    );
    let opts_up = UploadOptions {
        max_binding_bytes: Some(64 * 1024),
        initial_segments: Some(4),
    };
    let gs = GpuSurface::upload_with(&ctx, &surf, opts_up).unwrap();
    assert!(gs.range_count() > 1);
    let mut ex = GpuExtractor::new(&ctx, gs).unwrap();
    let mut rd = GpuRenderer::new(&ctx, 160, 120).unwrap();
    for _ in 0..3 {
        rd.draw(
            &mut ex,
            &cam,
            &View::from_camera(&cam, surf.bsphere().center, Light::HEADLIGHT),
            fp,
            &ep,
            &opts,
        )
        .unwrap();
        // What the display's frame pacing would do: the frame finishes meanwhile.
        ctx.wait().unwrap();
    }
    assert!(ex.regrows > 0, "no buffer grew");
    rd.draw(
        &mut ex,
        &cam,
        &View::from_camera(&cam, surf.bsphere().center, Light::HEADLIGHT),
        fp,
        &ep,
        &opts,
    )
    .unwrap();
    assert!(!ex.ensure_capacity().unwrap(), "a frame still overflowed");
    let cpu = extract_view(&surf, &View::of(&surf, cam.viewpoint()), fp, &ep).len() as u64;
    assert_eq!(ex.last_segment_count(), cpu);
}
