//! Preparation and per-frame stages on the shared models (`cargo bench -p linedraw-core`).
//! The reference (rtsc 1.6, one core, this kind of machine): bunny 0.32 ms fields + 0.76 ms
//! extraction, Igea 1.28 + 3.02 ms; Igea load + prepare + one frame 0.23 s.

use divan::Bencher;
use glam::{Quat, Vec3};
use linedraw_core::View;
use linedraw_core::extract::{ExtractParams, Extractor};
use linedraw_core::raster::{DrawOptions, SurfaceRef, render_png};
use linedraw_core::view::{FieldParams, ViewFields};
use linedraw_core::{Camera, LineSet, LineType, Surface, Viewpoint, io};

fn main() {
    // Run on a worker of a rayon pool, as the `linedraw` binary does, so that each parallel
    // stage starts without a cross-thread hand-off.
    rayon::ThreadPoolBuilder::new()
        .build()
        .expect("thread pool")
        .install(divan::main);
}

fn surface(name: &str) -> Option<Surface> {
    let path = linedraw_models::model_path(name)?;
    Some(Surface::prepare(io::load(&path).expect("load")))
}

/// The bench command's camera: rtsc's default eye turned `deg` about +y through the centre.
fn view(s: &Surface, deg: f32) -> Viewpoint {
    let c = s.bsphere().center;
    Viewpoint::Eye(
        c + Quat::from_rotation_y(deg.to_radians()) * Vec3::new(0.0, 0.0, 5.0 * s.bsphere().radius),
    )
}

const MODELS: &[&str] = &["stanford-bunny.ply", "igea.ply"];

#[divan::bench(args = MODELS, sample_count = 200)]
fn fields(b: Bencher, name: &str) {
    let Some(s) = surface(name) else { return };
    let mut f = ViewFields::default();
    let mut deg = 0.0;
    b.bench_local(|| {
        deg += 0.5;
        f.compute(&s, &View::of(&s, view(&s, deg)), FieldParams::default());
    });
}

/// The per-view fields of icospheres of 2562, 40,962 and 163,842 vertices (levels 4, 6, 7; no
/// model file needed): their time a vertex shows whether the pass waits on memory (it would
/// grow with the size) or on its own chain of operations (it stays level).
#[divan::bench(args = [4, 6, 7], sample_count = 200)]
fn fields_icosphere(b: Bencher, level: u32) {
    let s = Surface::prepare(linedraw_core::mesh::shapes::icosphere(1.0, level));
    let mut f = ViewFields::default();
    let mut deg = 0.0;
    b.counter(divan::counter::ItemsCount::new(s.vertex_count()))
        .bench_local(|| {
            deg += 0.5;
            f.compute(&s, &View::of(&s, view(&s, deg)), FieldParams::default());
        });
}

#[divan::bench(args = MODELS, sample_count = 200)]
fn extraction(b: Bencher, name: &str) {
    let Some(s) = surface(name) else { return };
    let mut f = ViewFields::default();
    f.compute(&s, &View::of(&s, view(&s, 0.0)), FieldParams::default());
    let mut ex = Extractor::new();
    let params = ExtractParams {
        lines: LineSet::DEFAULT.without(LineType::Boundary),
        ..ExtractParams::default()
    };
    b.bench_local(|| ex.extract(&s, &f, &params));
}

/// Extraction of every curvature-based line type (ridges ... topographic lines), their
/// per-view fields included, without contours.
#[divan::bench(args = MODELS, sample_count = 50)]
fn extraction_curvature_lines(b: Bencher, name: &str) {
    let Some(s) = surface(name) else { return };
    let mut f = ViewFields::default();
    f.compute(&s, &View::of(&s, view(&s, 0.0)), FieldParams::default());
    let mut ex = Extractor::new();
    let params = ExtractParams {
        lines: linedraw_core::extract::features::FEATURE_TYPES,
        ..ExtractParams::default()
    };
    b.bench_local(|| ex.extract(&s, &f, &params));
}

#[divan::bench(sample_count = 10)]
fn load_and_prepare_igea(b: Bencher) {
    let Some(path) = linedraw_models::model_path("igea.ply") else {
        return;
    };
    b.bench_local(|| Surface::prepare(io::load(&path).expect("load")));
}

/// The bunny, rtsc's default camera at 1440x900 and the segments it sees.
fn bunny_drawing() -> Option<(Surface, Camera, Vec<linedraw_core::Segment>)> {
    let s = surface("stanford-bunny.ply")?;
    let cam = Camera::rtsc_default(s.bsphere().center, s.bsphere().radius, 1440, 900);
    let segs = linedraw_core::extract::extract_view(
        &s,
        &View::of(&s, cam.viewpoint()),
        FieldParams::default(),
        &ExtractParams::default(),
    );
    Some((s, cam, segs))
}

#[divan::bench(sample_count = 10)]
fn render_png_bunny_1440x900(b: Bencher) {
    let Some((s, cam, segs)) = bunny_drawing() else {
        return;
    };
    let surf = SurfaceRef::of(&s);
    b.bench_local(|| render_png(&surf, &segs, &cam, &DrawOptions::default()));
}

#[divan::bench(sample_count = 10)]
fn vector_bunny_chain_bvh_and_exact_visibility(b: Bencher) {
    use linedraw_core::spatial::bvh::Bvh;
    use linedraw_core::vector::{chain::chain_segments, visibility};
    let Some((s, cam, segs)) = bunny_drawing() else {
        return;
    };
    let surf = SurfaceRef::of(&s);
    b.bench_local(|| {
        let chains = chain_segments(&segs, s.topology(), s.faces());
        let bvh = Bvh::new(s.positions(), s.faces());
        visibility::strokes(
            &chains,
            &surf,
            &bvh,
            &cam,
            &visibility::VisibilityOptions::default(),
        )
    });
}
