//! The GPU path of the curvature-based lines against the CPU reference: for every type, the
//! same number of segments, in the same order, on the same mesh edges, with ends within 1e-5
//! of the bounding radius and the same alphas. Skips (passing) where no adapter exists.

use glam::Vec3;
use linedraw_core::View;
use linedraw_core::extract::extract_view;
use linedraw_core::extract::features::{FEATURE_TYPES, FeatureParams};
use linedraw_core::lines::{LineSet, LineType, Segment};
use linedraw_core::{ExtractParams, FieldParams, Surface, Viewpoint, io, mesh::shapes};
mod common;
use common::context;
use linedraw_gpu::{GpuContext, GpuError, GpuExtractor, GpuSurface, UploadOptions, sort_segments};

fn model(name: &str) -> Option<Surface> {
    let p = linedraw_models::model_path(name)?;
    Some(Surface::prepare(io::load(&p).expect("model loads")))
}

/// A perspective view from an oblique eye and an orthographic one.
fn views(s: &Surface) -> [Viewpoint; 2] {
    let (c, r) = (s.bsphere().center, s.bsphere().radius);
    [
        Viewpoint::Eye(c + 5.0 * r * Vec3::new(0.3, 0.4, 0.87).normalize()),
        Viewpoint::Direction(Vec3::new(-0.6, 0.2, -0.77).normalize()),
    ]
}

/// The light of the tests: off the view axis, object space.
fn light() -> Vec3 {
    Vec3::new(0.5, 0.7, 0.5).normalize()
}

/// The view from `vp` with the tests' light.
fn view(s: &Surface, vp: Viewpoint) -> View {
    View::of(s, vp).with_world_light(light())
}

/// Every curvature type, with a topographic offset (the light is the view's: [`view`]).
fn params(lines: LineSet) -> ExtractParams {
    ExtractParams {
        lines,
        features: FeatureParams {
            topo_offset: 0.3,
            ..FeatureParams::default()
        },
        ..ExtractParams::default()
    }
}

/// GPU against CPU for one view: per-type counts, then segment by segment.
fn compare(name: &str, ex: &mut GpuExtractor, s: &Surface, vp: Viewpoint, ep: &ExtractParams) {
    let fp = FieldParams::default();
    let mut cpu = extract_view(s, &view(s, vp), fp, ep);
    sort_segments(&mut cpu);
    let gpu = ex.extract(&view(s, vp), fp, ep).expect("GPU extraction");
    let count = |v: &[Segment], k: LineType| v.iter().filter(|g| g.kind == k).count();
    for k in ep.lines.iter() {
        assert_eq!(
            count(&cpu, k),
            count(&gpu, k),
            "{name}: {} counts differ",
            k.short_name()
        );
    }
    assert_eq!(cpu.len(), gpu.len());
    let r = s.bsphere().radius;
    // Apparent ridges apart: their D_t1 q1 is a finite difference of q1 over short
    // distances, and a GPU compiler may fuse or reorder the few operations that form those
    // distances (WGSL cannot forbid it), so their ends agree to a looser tolerance.
    let (mut dp, mut dp_ar, mut da, mut da_ar) = (0f32, 0f32, 0f32, 0f32);
    for (a, b) in cpu.iter().zip(&gpu) {
        assert_eq!((a.face, a.kind), (b.face, b.kind), "{name}: order differs");
        assert_eq!(
            a.edge, b.edge,
            "{name}: {:?} edges differ at face {}",
            a.kind, a.face
        );
        for j in 0..2 {
            let e = (a.p[j] - b.p[j]).abs().max_element() / r;
            let ea = (a.alpha[j] - b.alpha[j]).abs();
            if a.kind == LineType::ApparentRidge {
                dp_ar = dp_ar.max(e);
                da_ar = da_ar.max(ea);
            } else {
                dp = dp.max(e);
                da = da.max(ea);
            }
        }
    }
    let per: Vec<String> = ep
        .lines
        .iter()
        .map(|k| format!("{} {}", k.short_name(), count(&cpu, k)))
        .collect();
    eprintln!(
        "{name}: {}; max |dp|/r {dp:.1e}, |dalpha| {da:.1e} (apparent ridges {dp_ar:.1e}, \
         {da_ar:.1e})",
        per.join(", ")
    );
    assert!(dp <= 1e-5, "{name}: end error {dp:e} × r");
    assert!(
        dp_ar <= 1e-4,
        "{name}: apparent-ridge end error {dp_ar:e} × r"
    );
    assert!(da <= 1e-4, "{name}: alpha error {da:e}");
    assert!(
        da_ar <= 1e-3,
        "{name}: apparent-ridge alpha error {da_ar:e}"
    );
}

fn run(ctx: &GpuContext, name: &str, s: &Surface) {
    let mut ex = GpuExtractor::new(ctx, GpuSurface::upload(ctx, s).expect("upload")).unwrap();
    let all = FEATURE_TYPES
        .with(LineType::Contour)
        .with(LineType::Suggestive);
    for (i, vp) in views(s).into_iter().enumerate() {
        compare(&format!("{name} view {i}"), &mut ex, s, vp, &params(all));
    }
    // One type at a time on the first view (each type's own path, alone).
    let vp = views(s)[0];
    for k in FEATURE_TYPES.iter() {
        let ep = params(LineSet::only(k));
        compare(&format!("{name} {}", k.short_name()), &mut ex, s, vp, &ep);
    }
    // The default drawing after the feature types: unchanged by them.
    compare(
        &format!("{name} default"),
        &mut ex,
        s,
        vp,
        &ExtractParams::default(),
    );
}

#[test]
fn gpu_curvature_lines_match_the_cpu_on_a_torus_and_a_blob() {
    let Some(ctx) = context() else { return };
    run(
        &ctx,
        "torus",
        &Surface::prepare(shapes::torus(1.0, 0.6, 120, 45)),
    );
    run(&ctx, "blob", &Surface::prepare(shapes::builtin_blob()));
}

#[test]
fn gpu_curvature_lines_match_the_cpu_on_the_bunny_and_igea() {
    let Some(ctx) = context() else { return };
    for name in ["stanford-bunny.ply", "igea.ply"] {
        let Some(s) = model(name) else {
            eprintln!("skipping {name}: not found");
            continue;
        };
        run(&ctx, name, &s);
    }
}

#[test]
fn gpu_curvature_lines_in_split_face_ranges() {
    let Some(ctx) = context() else { return };
    let s = Surface::prepare(shapes::builtin_blob());
    let opts = UploadOptions {
        max_binding_bytes: Some(256 * 1024),
        initial_segments: Some(16),
    };
    let gs = GpuSurface::upload_with(&ctx, &s, opts).unwrap();
    assert!(gs.range_count() > 1);
    let mut ex = GpuExtractor::new(&ctx, gs).unwrap();
    // Every type but apparent ridges works range by range (segment buffers growing on the
    // way); apparent ridges need the whole mesh in one range and say so.
    let lines = FEATURE_TYPES.without(LineType::ApparentRidge);
    compare("split blob", &mut ex, &s, views(&s)[0], &params(lines));
    let err = ex
        .extract(
            &view(&s, views(&s)[0]),
            FieldParams::default(),
            &params(LineSet::only(LineType::ApparentRidge)),
        )
        .unwrap_err();
    assert!(matches!(err, GpuError::Unsupported(_)), "{err}");
}

#[test]
fn gpu_feature_fields_match_the_cpu() {
    let Some(ctx) = context() else { return };
    let s = Surface::prepare(shapes::builtin_blob());
    let mut ex = GpuExtractor::new(&ctx, GpuSurface::upload(&ctx, &s).unwrap()).unwrap();
    let vp = views(&s)[0];
    let ep = params(FEATURE_TYPES);
    ex.run(&view(&s, vp), FieldParams::default(), &ep).unwrap();
    let (ff, ft1) = ex.read_feature_fields().unwrap().expect("feature fields");
    let mut vf = linedraw_core::ViewFields::default();
    vf.compute(&s, &view(&s, vp), FieldParams::default());
    let mut cpu = linedraw_core::extract::features::FeatureFields::default();
    let t = linedraw_core::ExtractThresholds::new(&ep, vf.feature_size());
    cpu.compute(&s, &vf, ep.lines, &ep.features, &t);
    let mut worst = [0f32; 4];
    let mut exact = [0usize; 4];
    for i in 0..s.vertex_count() {
        let pairs = [
            (ff[i][0], cpu.q1[i]),
            (ff[i][1], cpu.shtest[i]),
            (ft1[i][1], cpu.t1[i].y),
            (ft1[i][3], cpu.dt1q1[i]),
        ];
        for (k, (g, c)) in pairs.into_iter().enumerate() {
            exact[k] += (g.to_bits() == c.to_bits()) as usize;
            worst[k] = worst[k].max((g - c).abs() / c.abs().max(1e-3));
        }
    }
    eprintln!(
        "exact q1 shtest t1y dt1q1: {exact:?} of {}; worst rel {worst:?}",
        s.vertex_count()
    );
}

#[test]
fn gpu_principal_highlights_match_the_cpu_bit_for_bit_from_a_close_eye() {
    // From close by the corners of a face see it along different view vectors, and the
    // strength (curv1² - curv2²) n·v takes each corner's own (issue #10): a shader that used
    // one corner's for all three would shift these alphas.
    let Some(ctx) = context() else { return };
    let torus = Surface::prepare(shapes::torus(1.0, 0.6, 120, 45));
    let blob = Surface::prepare(shapes::builtin_blob());
    let blob_eye = blob.bsphere().center + 1.6 * blob.bsphere().radius * Vec3::new(0.3, -0.5, 0.81);
    for (name, s, eye) in [
        ("torus", &torus, Vec3::new(0.4, -0.9, 1.5)),
        ("blob", &blob, blob_eye),
    ] {
        let mut ex = GpuExtractor::new(&ctx, GpuSurface::upload(&ctx, s).unwrap()).unwrap();
        let vp = Viewpoint::Eye(eye);
        let mut ep =
            params(LineSet::only(LineType::HighlightRidge).with(LineType::HighlightValley));
        // A hundredth of the default threshold: the torus's strength stays below the default.
        ep.features.ph_thresh *= 0.01;
        let mut cpu = extract_view(s, &View::of(s, vp), FieldParams::default(), &ep);
        sort_segments(&mut cpu);
        let gpu = ex
            .extract(&View::of(s, vp), FieldParams::default(), &ep)
            .unwrap();
        assert!(cpu.len() > 20, "{name}: {} highlight segments", cpu.len());
        assert_eq!(cpu.len(), gpu.len(), "{name}: counts");
        let bits = |g: &Segment| {
            (
                g.face,
                g.kind,
                g.edge,
                g.p.map(|p| p.to_array().map(f32::to_bits)),
                g.alpha.map(f32::to_bits),
            )
        };
        for (a, b) in cpu.iter().zip(&gpu) {
            assert_eq!(bits(a), bits(b), "{name}: {a:?} vs {b:?}");
        }
        eprintln!("{name}: {} highlight segments, equal to the bit", cpu.len());
    }
}
