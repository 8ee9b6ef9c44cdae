//! What one model of a `linedraw batch` costs, stage by stage: load, prepare once, then for 8
//! views on a Fibonacci sphere at 5 bounding radii extract the default lines and draw a PNG at
//! 1440x900 as [`export_image`] does. Prints the milliseconds of each stage and drawings per
//! second, load and preparation included.
//!
//! ```sh
//! RAYON_NUM_THREADS=1 cargo run --release -p linedraw-core --example batch_cost -- [--out DIR] [MODEL...]
//! ```
//!
//! MODEL is a path, `builtin:NAME` or a shared model's file name (default: the five ~100k-face
//! models of issue #11). `--out DIR` writes the PNGs there.
//!
//! Load, prepare, extract and the whole drawing are timed with the CPU time of the calling
//! thread (Linux; elsewhere the wall clock), which leaves out the time other processes had the
//! core, so that figures on a busy machine stay comparable: run it with one thread, where all
//! the work is on that thread. The steps of a drawing (depth pass, split, drawing, PNG
//! encoding) are [`render_png_timed`]'s, by the same clock.

#[path = "common/cpu_time.rs"]
mod cpu_time;

use linedraw_core::export::{ImageFormat, VectorSettings, export_image};
use linedraw_core::raster::{DrawOptions, SurfaceRef, render_png_timed};
use linedraw_core::{Camera, ExtractParams, Extractor, FieldParams, Light, Surface, View};
use linedraw_core::{ViewFields, io};
use std::path::PathBuf;
use std::time::{Duration, Instant};

type Err = Box<dyn std::error::Error + Send + Sync>;

const MODELS: &[&str] = &[
    "stanford-dragon.ply",
    "armadillo.ply",
    "max-planck.ply",
    "horse.ply",
    "lucy.ply",
];
const VIEWS: usize = 8;
const EYE_RADII: f32 = 5.0;
const SIZE: (u32, u32) = (1440, 900);

/// Milliseconds spent per stage, summed over views.
#[derive(Default, Clone, Copy)]
struct Cost {
    load: f64,
    prepare: f64,
    extract: f64,
    export: f64,
    depth: f64,
    split: f64,
    draw: f64,
    encode: f64,
    drawings: usize,
}

impl Cost {
    fn add(&mut self, o: &Cost) {
        self.load += o.load;
        self.prepare += o.prepare;
        self.extract += o.extract;
        self.export += o.export;
        self.depth += o.depth;
        self.split += o.split;
        self.draw += o.draw;
        self.encode += o.encode;
        self.drawings += o.drawings;
    }

    fn print(&self, name: &str) {
        let n = self.drawings.max(1) as f64;
        let total = self.load + self.prepare + self.extract + self.export;
        print!(
            "{name:<20} load {:6.1} prepare {:6.1} | a drawing: extract {:5.2} png {:6.2} \
             (depth {:5.2} split {:5.2} draw {:5.2} encode {:5.2})",
            self.load,
            self.prepare,
            self.extract / n,
            self.export / n,
            self.depth / n,
            self.split / n,
            self.draw / n,
            self.encode / n
        );
        println!(
            " | all in {:6.2} ms = {:5.2} drawings/s",
            total / n,
            1000.0 * n / total
        );
    }
}

/// A start time: this thread's CPU time where the platform tells it (Linux), which leaves out
/// the time other processes had the core, so that figures on a busy machine stay comparable;
/// else the wall clock.
#[derive(Clone, Copy)]
enum Start {
    Cpu(u64),
    Wall(Instant),
}

/// This thread's CPU time, nanoseconds, where it can be read.
fn thread_cpu_ns() -> Option<u64> {
    cpu_time::cpu_ns(cpu_time::THREAD)
}

fn now() -> Start {
    match thread_cpu_ns() {
        Some(ns) => Start::Cpu(ns),
        None => Start::Wall(Instant::now()),
    }
}

/// Milliseconds since `t`.
fn ms(t: Start) -> f64 {
    match t {
        Start::Cpu(ns) => thread_cpu_ns().map_or(0.0, |n| n.saturating_sub(ns) as f64 * 1e-6),
        Start::Wall(t) => t.elapsed().as_secs_f64() * 1e3,
    }
}

/// `n` unit directions spread evenly over the sphere (Fibonacci spiral).
fn fibonacci_sphere(n: usize) -> Vec<glam::Vec3> {
    let golden = std::f32::consts::PI * (3.0 - 5.0f32.sqrt());
    (0..n)
        .map(|i| {
            let y = 1.0 - 2.0 * (i as f32 + 0.5) / n as f32;
            let r = (1.0 - y * y).sqrt();
            let phi = golden * i as f32;
            glam::Vec3::new(r * phi.cos(), y, r * phi.sin())
        })
        .collect()
}

fn run_model(spec: &str, out: Option<&PathBuf>) -> Result<Cost, Err> {
    let mut c = Cost::default();
    let t = now();
    let path = if spec.starts_with("builtin:") || std::path::Path::new(spec).exists() {
        PathBuf::from(spec)
    } else {
        linedraw_models::model_path(spec).ok_or_else(|| format!("{spec}: no such model"))?
    };
    let (_, mesh) = io::load_spec(&path.to_string_lossy())?;
    c.load = ms(t);
    let t = now();
    let surf = Surface::prepare(mesh);
    c.prepare = ms(t);

    let b = *surf.bsphere();
    let opts = DrawOptions::default();
    let vs = VectorSettings::default();
    let mut fields = ViewFields::default();
    let mut extractor = Extractor::new();
    let mut segs = Vec::new();
    let sref = SurfaceRef::of(&surf);
    // The clock of the steps of a drawing: the same as `ms`'s.
    let start = now();
    let clock = move || Duration::from_secs_f64(ms(start) * 1e-3);
    for (v, dir) in fibonacci_sphere(VIEWS).into_iter().enumerate() {
        let mut cam = Camera::rtsc_default(b.center, b.radius, SIZE.0, SIZE.1);
        cam.eye = b.center + dir * (EYE_RADII * b.radius);
        let view = View::from_camera(&cam, b.center, Light::HEADLIGHT);

        let t = now();
        fields.compute(&surf, &view, FieldParams::DEFAULT);
        extractor.extract_all(&surf, &fields, &ExtractParams::DEFAULT, &mut segs);
        c.extract += ms(t);

        // What `export_image` does for PNG, with the time of each step.
        let t = now();
        let (png, steps) = render_png_timed(&sref, &segs, &cam, &opts, &clock);
        c.export += ms(t);
        c.drawings += 1;
        c.depth += steps.depth.as_secs_f64() * 1e3;
        c.split += steps.split.as_secs_f64() * 1e3;
        c.draw += steps.draw.as_secs_f64() * 1e3;
        c.encode += steps.encode.as_secs_f64() * 1e3;
        if v == 0 {
            let exported = export_image(&surf, &segs, &cam, &opts, &vs, ImageFormat::Png)?;
            assert_eq!(
                exported.bytes, png,
                "render_png_timed differs from export_image"
            );
        }
        if let Some(dir) = out {
            let stem = path
                .file_stem()
                .map_or("model".into(), |s| s.to_string_lossy());
            std::fs::write(dir.join(format!("{stem}-{v}.png")), &png)?;
        }
    }
    Ok(c)
}

fn main() -> Result<(), Err> {
    let mut out = None;
    let mut models = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = Some(PathBuf::from(args.next().ok_or("--out needs a folder")?)),
            _ => models.push(a),
        }
    }
    if models.is_empty() {
        models = MODELS.iter().map(|s| s.to_string()).collect();
    }
    // Run on a worker of a rayon pool, as the `linedraw` binary does.
    let pool = rayon::ThreadPoolBuilder::new().build()?;
    let clock = match now() {
        Start::Cpu(_) => "CPU time of the thread",
        Start::Wall(_) => "wall clock",
    };
    println!(
        "{} thread(s), {VIEWS} views a model at {}x{}, times in ms ({clock})",
        pool.current_num_threads(),
        SIZE.0,
        SIZE.1
    );
    let mut all = Cost::default();
    pool.install(|| -> Result<(), Err> {
        for m in &models {
            let c = run_model(m, out.as_ref())?;
            c.print(m);
            all.add(&c);
        }
        Ok(())
    })?;
    all.print("all");
    Ok(())
}
