//! What loading and preparing a model costs, stage by stage: the file load, then each step of
//! [`Surface::prepare`] run on its own (the vertex → corner lists, bounding sphere, the
//! normals with the corner and point areas in one pass, corner weights, curvature, dcurv,
//! then the edges, feature size, view inputs), then the whole `Surface::prepare` (whose
//! stages overlap). Prints the best of N runs of each, in milliseconds: wall clock, and the
//! CPU time of the whole process (Linux; all threads together, which leaves out the time other
//! processes had the cores, so that figures on a busy machine stay comparable).
//!
//! ```sh
//! cargo run --release -p linedraw-core --example prepare_cost -- [-n N] [MODEL...]
//! ```
//!
//! MODEL is a path, `builtin:NAME` or a shared model's file name (default: `igea.ply` and
//! `stanford-dragon.ply`). N defaults to 10. The stages run on a rayon pool of
//! `RAYON_NUM_THREADS` threads (default: one per core), from one of its workers, as the
//! `linedraw` binary runs them. The wall clock is noisy on a shared machine: compare builds by
//! alternating runs, and read the best of N rather than one run.

#[path = "common/cpu_time.rs"]
mod cpu_time;

use linedraw_core::mesh::topology::{CornerLists, Topology};
use linedraw_core::prepare::bsphere::smallest_enclosing_sphere;
use linedraw_core::prepare::curvature::{curvatures, dcurv};
use linedraw_core::prepare::feature_size::feature_size;
use linedraw_core::prepare::normals::vertex_normals_and_areas;
use linedraw_core::prepare::pointareas::corner_weights;
use linedraw_core::prepare::view_inputs::ViewInputs;
use linedraw_core::{Surface, io};
use std::path::PathBuf;
use std::time::Instant;

/// Large blocks on transparent huge pages: fewer page faults and TLB misses in the
/// preparation of big meshes (see `linedraw_core::alloc`).
#[global_allocator]
static ALLOC: linedraw_core::alloc::HugePages = linedraw_core::alloc::HugePages;

type Err = Box<dyn std::error::Error + Send + Sync>;

const MODELS: &[&str] = &["igea.ply", "stanford-dragon.ply"];

/// The stages timed, in the order printed.
const STAGES: &[&str] = &[
    "load",
    "corner_lists",
    "bsphere",
    "normals_areas",
    "corner_weights",
    "curvature",
    "dcurv",
    "edges",
    "feature_size",
    "view_inputs",
    "prepare",
    "load+prepare",
    "file_order",
    "first_use",
];

/// A model argument resolved: a path, `builtin:NAME`, or a shared model's file name.
fn resolve(arg: &str) -> String {
    if arg.starts_with("builtin:") || PathBuf::from(arg).exists() {
        return arg.to_string();
    }
    match linedraw_models::model_path(arg) {
        Some(p) => p.display().to_string(),
        None => arg.to_string(),
    }
}

/// The process's CPU time, nanoseconds (0 where it cannot be read).
fn process_cpu_ns() -> u64 {
    cpu_time::cpu_ns(cpu_time::PROCESS).unwrap_or(0)
}

/// A start time on both clocks.
#[derive(Clone, Copy)]
struct Start(Instant, u64);

fn now() -> Start {
    Start(Instant::now(), process_cpu_ns())
}

/// (wall, CPU) milliseconds since `t`.
fn ms(t: Start) -> (f64, f64) {
    (
        t.0.elapsed().as_secs_f64() * 1e3,
        process_cpu_ns().saturating_sub(t.1) as f64 * 1e-6,
    )
}

/// One run of every stage: (wall, CPU) milliseconds, in the order of [`STAGES`].
fn run_once(spec: &str) -> Result<Vec<(f64, f64)>, Err> {
    let mut out = Vec::with_capacity(STAGES.len());
    let t = now();
    let (_, mesh) = io::load_spec(spec)?;
    out.push(ms(t));
    let (p, f) = (&mesh.positions, &mesh.faces);
    let nv = p.len();

    let t = now();
    let topo = CornerLists::build(nv, f);
    out.push(ms(t));
    let t = now();
    let bs = smallest_enclosing_sphere(p);
    out.push(ms(t));
    let t = now();
    let (n, pa, ca) = vertex_normals_and_areas(p, f, &topo);
    out.push(ms(t));
    let t = now();
    let w = corner_weights(ca, &pa, f);
    out.push(ms(t));
    let t = now();
    let curv = curvatures(p, f, &n, &w, &topo);
    out.push(ms(t));
    let t = now();
    let dc = dcurv(p, f, &n, &curv, &w, &topo);
    out.push(ms(t));
    // As in the preparation: the edges after the curvature passes, from the corner lists,
    // which they drop.
    let t = now();
    let edges = Topology::from_corners(topo, f);
    out.push(ms(t));
    let t = now();
    let fs = feature_size(&curv.curv1, &curv.curv2, bs.radius);
    out.push(ms(t));
    let t = now();
    let vi = ViewInputs::new(p, n, curv, dc);
    out.push(ms(t));
    std::hint::black_box((fs, vi, edges, pa));

    let t = now();
    let s = Surface::prepare(mesh);
    out.push(ms(t));
    drop(s);

    let t = now();
    let (_, mesh) = io::load_spec(spec)?;
    let s = Surface::prepare(mesh);
    out.push(ms(t));
    drop(s);

    // The whole preparation in each vertex order, whatever the mesh's size.
    let (_, mesh) = io::load_spec(spec)?;
    let t = now();
    drop(Surface::prepare_in_file_order(mesh));
    out.push(ms(t));
    let (_, mesh) = io::load_spec(spec)?;
    let t = now();
    drop(Surface::prepare_in_first_use_order(mesh));
    out.push(ms(t));
    Ok(out)
}

fn main() -> Result<(), Err> {
    // As the `linedraw` binary does.
    linedraw_core::alloc::tune_heap();
    let mut runs = 10usize;
    let mut models = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "-n" {
            runs = args.next().ok_or("-n needs a number")?.parse()?;
        } else {
            models.push(resolve(&a));
        }
    }
    if models.is_empty() {
        for m in MODELS {
            match linedraw_models::model_path(m) {
                Some(p) => models.push(p.display().to_string()),
                None => eprintln!("{m}: not found (set LINEDRAW_MODELS); skipped"),
            }
        }
    }
    let pool = rayon::ThreadPoolBuilder::new().build()?;
    println!("threads {}, best of {runs}", pool.current_num_threads());
    for spec in &models {
        let (nv, nf) = {
            let (_, m) = io::load_spec(spec)?;
            (m.vertex_count(), m.face_count())
        };
        let mut best = vec![(f64::INFINITY, f64::INFINITY); STAGES.len()];
        for _ in 0..runs.max(1) {
            let r = pool.install(|| run_once(spec))?;
            for (b, x) in best.iter_mut().zip(r) {
                *b = (b.0.min(x.0), b.1.min(x.1));
            }
        }
        println!("{spec}: {nv} vertices, {nf} faces");
        println!("  {:<14} {:>9}    {:>9}", "stage", "wall", "cpu");
        for (name, b) in STAGES.iter().zip(&best) {
            println!("  {name:<14} {:9.2} ms {:9.2} ms", b.0, b.1);
        }
    }
    Ok(())
}
