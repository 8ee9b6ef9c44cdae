//! Creases and material boundaries on the GPU against the CPU reference: the same segments,
//! bit for bit (they are copies of vertex positions), in the same order. Skips (passing) where
//! no adapter exists.

use glam::Vec3;
use linedraw_core::View;
use linedraw_core::extract::extract_view;
use linedraw_core::lines::{LineSet, LineType, Segment};
use linedraw_core::{ExtractParams, FieldParams, Mesh, Surface, Viewpoint, io, mesh::shapes};
mod common;
use common::context;
use linedraw_gpu::{GpuContext, GpuExtractor, GpuSurface, UploadOptions, sort_segments};

fn lines() -> LineSet {
    [
        LineType::Contour,
        LineType::Boundary,
        LineType::Crease,
        LineType::Material,
    ]
    .into_iter()
    .collect()
}

/// CPU and GPU segments of `surf` for each crease angle, from an oblique eye; returns the
/// number of crease and material segments seen.
fn compare(ctx: &GpuContext, name: &str, surf: &Surface, opts: UploadOptions) -> (usize, usize) {
    let gs = GpuSurface::upload_with(ctx, surf, opts).expect("upload");
    let mut ex = GpuExtractor::new(ctx, gs).expect("extractor");
    let (c, r) = (surf.bsphere().center, surf.bsphere().radius);
    let vp = Viewpoint::Eye(c + 5.0 * r * Vec3::new(0.7, 0.45, -0.55).normalize());
    let (mut creases, mut materials) = (0, 0);
    for deg in [0.0, 20.0, 30.0, 60.0, 180.0] {
        let ep = ExtractParams {
            lines: lines(),
            crease_angle_deg: deg,
            ..ExtractParams::default()
        };
        let fp = FieldParams::default();
        let mut cpu = extract_view(surf, &View::of(surf, vp), fp, &ep);
        sort_segments(&mut cpu);
        let gpu = ex
            .extract(&View::of(surf, vp), fp, &ep)
            .expect("GPU extraction");
        let of = |v: &[Segment], k: LineType| -> Vec<Segment> {
            v.iter().filter(|s| s.kind == k).copied().collect()
        };
        for k in [LineType::Boundary, LineType::Crease, LineType::Material] {
            assert_eq!(of(&gpu, k), of(&cpu, k), "{name} at {deg}°: {k:?} segments");
        }
        assert_eq!(gpu.len(), cpu.len(), "{name} at {deg}°");
        let order = |v: &[Segment]| v.iter().map(|s| (s.face, s.kind)).collect::<Vec<_>>();
        assert_eq!(order(&gpu), order(&cpu), "{name} at {deg}°: order");
        creases += of(&cpu, LineType::Crease).len();
        materials += of(&cpu, LineType::Material).len();
        if deg == 180.0 {
            assert!(of(&cpu, LineType::Crease).is_empty());
        }
    }
    (creases, materials)
}

/// An icosphere whose faces are in three groups by the sign pattern of their centroid's x and
/// y, with a hole (faces removed) so it also has boundaries.
fn grouped_sphere() -> Mesh {
    let s = shapes::icosphere(1.0, 3);
    let keep: Vec<[u32; 3]> = s
        .faces
        .iter()
        .copied()
        .filter(|t| {
            let c: Vec3 = t.iter().map(|&v| s.positions[v as usize]).sum::<Vec3>() / 3.0;
            c.z < 0.8
        })
        .collect();
    let groups = keep
        .iter()
        .map(|t| {
            let c: Vec3 = t.iter().map(|&v| s.positions[v as usize]).sum::<Vec3>() / 3.0;
            u32::from(c.x > 0.1) + 2 * u32::from(c.y > 0.3)
        })
        .collect();
    let mut m = Mesh::new(s.positions, keep);
    m.groups = Some(groups);
    m
}

#[test]
fn creases_and_materials_match_the_cpu() {
    let Some(ctx) = context() else { return };
    let s = Surface::prepare(grouped_sphere());
    let (c, m) = compare(&ctx, "grouped sphere", &s, UploadOptions::default());
    assert!(c > 0 && m > 0, "{c} creases, {m} material segments");
    // The same split into several face ranges.
    let small = UploadOptions {
        max_binding_bytes: Some(16 * 256),
        ..Default::default()
    };
    let split = GpuSurface::upload_with(&ctx, &s, small).unwrap();
    assert!(split.range_count() > 1, "split into ranges");
    compare(&ctx, "grouped sphere, split", &s, small);
    for name in ["fandisk.ply", "rocker-arm.ply"] {
        let Some(p) = linedraw_models::model_path(name) else {
            continue;
        };
        let s = Surface::prepare(io::load(&p).unwrap());
        let (c, _) = compare(&ctx, name, &s, UploadOptions::default());
        assert!(c > 500, "{name}: {c} creases");
    }
}
