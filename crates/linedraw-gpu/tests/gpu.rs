//! The GPU path against the CPU reference (`linedraw_core::extract::extract_view`): same
//! segments per type, same fields. Skips (passing) where no adapter exists.

use glam::Vec3;
use linedraw_core::extract::extract_view;
use linedraw_core::lines::{LineType, Segment};
use linedraw_core::{
    ExtractParams, FieldParams, Surface, ViewFields, Viewpoint, io, models, shapes,
};
mod common;
use common::context;
use linedraw_gpu::{GpuContext, GpuExtractor, GpuSurface, sort_segments};
use std::time::Instant;

fn model(name: &str) -> Option<Surface> {
    let p = models::model_path(name)?;
    Some(Surface::prepare(io::load(&p).expect("model loads")))
}

/// rtsc's default eye (bounding-sphere centre + 5r along z) and an oblique one.
fn eyes(s: &Surface) -> [Viewpoint; 2] {
    let (c, r) = (s.bsphere.center, s.bsphere.radius);
    [
        Viewpoint::Eye(c + Vec3::new(0.0, 0.0, 5.0 * r)),
        Viewpoint::Eye(c + 5.0 * r * Vec3::new(0.7, 0.45, -0.55).normalize()),
    ]
}

/// Parameter sets: defaults; θc = 30°; t_d > 0; both.
fn param_sets() -> [(FieldParams, ExtractParams); 4] {
    let td = FieldParams {
        sug_thresh: 0.01,
        td: TD,
    };
    let theta = ExtractParams {
        theta_c_deg: 30.0,
        ..Default::default()
    };
    [
        (FieldParams::default(), ExtractParams::default()),
        (FieldParams::default(), theta),
        (td, ExtractParams::default()),
        (td, theta),
    ]
}

/// The t_d of the tests: cuts suggestive contours partway on the test shapes.
const TD: f32 = 0.005;

/// Compares GPU and CPU segments for one view; returns (max end error / r, max alpha error).
fn compare(
    name: &str,
    ex: &mut GpuExtractor,
    surf: &Surface,
    vp: Viewpoint,
    fp: FieldParams,
    ep: &ExtractParams,
) -> (f32, f32) {
    let t = Instant::now();
    let mut cpu = extract_view(surf, vp, fp, ep);
    let cpu_time = t.elapsed();
    sort_segments(&mut cpu);
    let t = Instant::now();
    let gpu = ex.extract(vp, fp, ep).expect("GPU extraction");
    let gpu_time = t.elapsed();
    let count = |v: &[Segment], k: LineType| v.iter().filter(|s| s.kind == k).count();
    let counts: Vec<(usize, usize)> = LineType::ALL
        .iter()
        .map(|&k| (count(&cpu, k), count(&gpu, k)))
        .collect();
    let trimmed = gpu
        .iter()
        .flat_map(|s| s.edge)
        .filter(|&e| e == linedraw_core::NO_EDGE)
        .count();
    let r = surf.bsphere.radius;
    let (mut dp, mut da) = (0f32, 0f32);
    if cpu.len() == gpu.len() {
        for (a, b) in cpu.iter().zip(&gpu) {
            assert_eq!((a.face, a.kind), (b.face, b.kind), "{name}: order differs");
            assert_eq!(a.edge, b.edge, "{name}: edges differ at face {}", a.face);
            for j in 0..2 {
                dp = dp.max((a.p[j] - b.p[j]).abs().max_element() / r);
                da = da.max((a.alpha[j] - b.alpha[j]).abs());
            }
        }
    }
    eprintln!(
        "{name}: counts (cpu, gpu) c {:?} sc {:?} bdy {:?}; max |dp|/r {dp:.2e}, max |dalpha| \
         {da:.2e}; {trimmed} trimmed ends; cpu {cpu_time:.2?}, gpu+readback {gpu_time:.2?}; passes {:?}",
        counts[0],
        counts[1],
        counts[2],
        ex.pass_timings().ok().flatten()
    );
    for (k, (c, g)) in LineType::ALL.iter().zip(&counts) {
        assert_eq!(c, g, "{name}: {} counts differ", k.short_name());
    }
    assert!(dp <= 1e-5, "{name}: end error {dp:e} × r");
    assert!(da <= 1e-4, "{name}: alpha error {da:e}");
    (dp, da)
}

/// The fields buffer against `ViewFields` for a sample of vertices.
fn compare_fields(
    name: &str,
    ex: &mut GpuExtractor,
    surf: &Surface,
    vp: Viewpoint,
    fp: FieldParams,
) {
    ex.run(vp, fp, &ExtractParams::default()).expect("run");
    let gpu = ex.read_fields().expect("read fields");
    let mut cpu = ViewFields::default();
    cpu.compute(surf, vp, fp);
    assert_eq!(gpu.len(), cpu.values.len());
    // Each component's scale: its largest magnitude, for values that are near zero.
    let mut scale = [0f32; 4];
    for v in &cpu.values {
        for k in 0..4 {
            if v[k].is_finite() {
                scale[k] = scale[k].max(v[k].abs());
            }
        }
    }
    let step = (gpu.len() / 2000).max(1);
    let mut worst = 0f32;
    let mut exact = 0usize;
    let mut n = 0usize;
    let mut nan = 0usize;
    for i in (0..gpu.len()).step_by(step) {
        n += 1;
        let bits = |v: [f32; 4]| v.map(f32::to_bits);
        exact += (bits(gpu[i]) == bits(cpu.values[i])) as usize;
        nan += cpu.values[i].iter().any(|x| x.is_nan()) as usize;
        for k in 0..4 {
            let (g, c) = (gpu[i][k], cpu.values[i][k]);
            if c.is_nan() {
                assert!(g.is_nan(), "{name}: vertex {i} field {k}: gpu {g}, cpu NaN");
                continue;
            }
            let rel = (g - c).abs() / c.abs().max(1e-3 * scale[k]).max(f32::MIN_POSITIVE);
            worst = worst.max(rel);
            assert!(
                rel <= 1e-5,
                "{name}: vertex {i} field {k}: gpu {g}, cpu {c}"
            );
        }
    }
    eprintln!(
        "{name}: fields of {n} vertices: {exact} bit-identical ({nan} with NaN on both), \
         worst relative {worst:.2e}"
    );
}

fn check_surface(name: &str, ctx: &GpuContext, surf: &Surface, views: &[Viewpoint]) {
    let t = Instant::now();
    let gs = GpuSurface::upload(ctx, surf).expect("upload");
    let mut ex = GpuExtractor::new(ctx, gs).expect("pipelines");
    eprintln!(
        "{name}: {} vertices, {} faces; upload+pipelines {:.2?}",
        surf.vertex_count(),
        surf.face_count(),
        t.elapsed()
    );
    for (i, &vp) in views.iter().enumerate() {
        for (j, (fp, ep)) in param_sets().iter().enumerate() {
            compare(
                &format!("{name} view {i} params {j}"),
                &mut ex,
                surf,
                vp,
                *fp,
                ep,
            );
        }
        compare_fields(
            &format!("{name} view {i}"),
            &mut ex,
            surf,
            vp,
            FieldParams::default(),
        );
    }
}

#[test]
fn icosphere_matches_cpu() {
    let Some(ctx) = context() else { return };
    let s = Surface::prepare(shapes::icosphere(1.0, 5));
    check_surface(
        "icosphere",
        &ctx,
        &s,
        &[Viewpoint::Eye(Vec3::new(0.0, 0.0, 4.0))],
    );
}

#[test]
fn torus_matches_cpu() {
    let Some(ctx) = context() else { return };
    let s = Surface::prepare(shapes::torus(2.0, 0.6, 200, 60));
    let gs = GpuSurface::upload(&ctx, &s).expect("upload");
    let mut ex = GpuExtractor::new(&ctx, gs).expect("pipelines");
    let vp = Viewpoint::Eye(Vec3::new(0.0, -7.0, 5.0));
    let fp = FieldParams {
        sug_thresh: 0.0,
        td: 0.0,
    };
    compare("torus", &mut ex, &s, vp, fp, &ExtractParams::default());
    let ep = ExtractParams {
        theta_c_deg: 30.0,
        ..Default::default()
    };
    compare(
        "torus θc",
        &mut ex,
        &s,
        vp,
        FieldParams {
            sug_thresh: 0.0,
            td: 0.0005,
        },
        &ep,
    );
    // An orthographic view too.
    let dir = Viewpoint::Direction(Vec3::new(0.0, -7.0, 5.0).normalize());
    compare(
        "torus ortho",
        &mut ex,
        &s,
        dir,
        fp,
        &ExtractParams::default(),
    );
    compare_fields("torus", &mut ex, &s, vp, fp);
}

#[test]
fn blob_matches_cpu() {
    let Some(ctx) = context() else { return };
    let s = Surface::prepare(shapes::builtin_blob());
    let views = eyes(&s);
    check_surface("blob", &ctx, &s, &views);
}

#[test]
fn bunny_matches_cpu() {
    let Some(ctx) = context() else { return };
    let Some(s) = model("stanford-bunny.ply") else {
        return;
    };
    let views = eyes(&s);
    check_surface("bunny", &ctx, &s, &views);
}

#[test]
fn igea_matches_cpu() {
    let Some(ctx) = context() else { return };
    let Some(s) = model("igea.ply") else { return };
    let views = eyes(&s);
    check_surface("igea", &ctx, &s, &views);
}

/// The 2D dispatch: at most 7 workgroups along x, so both passes index rows along y.
#[test]
fn dispatch_2d_matches_1d() {
    let Some(ctx) = context() else { return };
    let s = Surface::prepare(shapes::builtin_blob());
    let vp = eyes(&s)[0];
    let (fp, ep) = param_sets()[0];
    let mut one = GpuExtractor::new(&ctx, GpuSurface::upload(&ctx, &s).unwrap()).unwrap();
    let mut two =
        GpuExtractor::with_max_workgroups_x(&ctx, GpuSurface::upload(&ctx, &s).unwrap(), 7)
            .unwrap();
    let a = one.extract(vp, fp, &ep).unwrap();
    let b = two.extract(vp, fp, &ep).unwrap();
    assert!(!a.is_empty());
    assert_eq!(a, b);
    assert_eq!(one.read_fields().unwrap(), two.read_fields().unwrap());
    compare("blob 2D dispatch", &mut two, &s, vp, fp, &ep);
    assert_eq!(two.segment_count().unwrap() as usize, b.len());
}
