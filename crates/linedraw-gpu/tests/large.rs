//! A mesh of over four million faces: the bunny after three levels of Loop subdivision
//! (69,451 · 64 = 4,444,864 faces). Its worst-case segment buffer (3 segments a face, 48
//! bytes each: 640 MB) is far past lavapipe's 128 MiB storage-binding limit, so the upload
//! splits it into face ranges; GPU and CPU extraction must still agree per type (counts equal,
//! ends within 1e-5 of the bounding radius). Skips where no adapter exists, or where the bunny
//! is missing unless `LINEDRAW_REQUIRE_MODELS=1`.

use glam::Vec3;
use linedraw_core::View;
use linedraw_core::extract::extract_view;
use linedraw_core::lines::LineType;
use linedraw_core::{ExtractParams, FieldParams, Surface, Viewpoint, io, mesh::subdivide};
mod common;
use linedraw_gpu::{GpuExtractor, GpuSurface, sort_segments};
use std::time::Instant;

#[test]
fn four_million_faces_match_cpu() {
    let Some(ctx) = common::context() else { return };
    let Some(p) = linedraw_models::model_path("stanford-bunny.ply") else {
        return;
    };
    let t = Instant::now();
    let mesh = subdivide::loop_subdivide_n(&io::load(&p).expect("bunny loads"), 3);
    let surf = Surface::prepare(mesh);
    assert_eq!(surf.face_count(), 69_451 * 64);
    assert!(surf.face_count() > 4_000_000);
    let prep = t.elapsed();
    let t = Instant::now();
    let gs = GpuSurface::upload(&ctx, &surf).expect("upload");
    let ranges = gs.range_count();
    let limit = gs.binding_limit();
    // Split exactly when the worst case does not fit one binding.
    let worst = surf
        .topology()
        .boundary_sides
        .iter()
        .map(|b| 3 + b.count_ones() as u64)
        .sum::<u64>();
    assert_eq!(
        ranges > 1,
        worst * 48 > limit,
        "{ranges} ranges, limit {limit}"
    );
    let mut ex = GpuExtractor::new(&ctx, gs).expect("pipelines");
    let upload = t.elapsed();
    let (c, r) = (surf.bsphere().center, surf.bsphere().radius);
    let vp = Viewpoint::Eye(c + 5.0 * r * Vec3::new(0.3, 0.2, 0.93).normalize());
    let (fp, ep) = (FieldParams::default(), ExtractParams::default());
    let t = Instant::now();
    let gpu = ex
        .extract(&View::of(&surf, vp), fp, &ep)
        .expect("GPU extraction");
    let gpu_time = t.elapsed();
    let t = Instant::now();
    let mut cpu = extract_view(&surf, &View::of(&surf, vp), fp, &ep);
    sort_segments(&mut cpu);
    let cpu_time = t.elapsed();
    for k in LineType::ALL {
        let n = |v: &[linedraw_core::Segment]| v.iter().filter(|s| s.kind == k).count();
        eprintln!("{}: cpu {}, gpu {}", k.short_name(), n(&cpu), n(&gpu));
        assert_eq!(n(&cpu), n(&gpu), "{} counts differ", k.short_name());
    }
    assert!(cpu.len() > 10_000, "{} segments", cpu.len());
    let mut worst_end = 0f32;
    for (a, b) in cpu.iter().zip(&gpu) {
        assert_eq!((a.face, a.kind), (b.face, b.kind), "order differs");
        for j in 0..2 {
            worst_end = worst_end.max((a.p[j] - b.p[j]).abs().max_element() / r);
        }
    }
    eprintln!(
        "{} faces, {ranges} face ranges (binding limit {limit} B), {} regrows; subdivide+prepare \
         {prep:.2?}, upload+pipelines {upload:.2?}, GPU extract+read-back {gpu_time:.2?}, CPU \
         {cpu_time:.2?}; {} segments, worst end error {worst_end:.2e} r",
        surf.face_count(),
        ex.regrows,
        cpu.len()
    );
    assert!(worst_end <= 1e-5, "end error {worst_end:e} r");
}
