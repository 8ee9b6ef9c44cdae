//! Finding the shared test and benchmark meshes (`shared/models/`, beside the workspace).
//!
//! Tests and benchmarks call [`model_path`] and skip (with a message on stderr) when the meshes
//! are not present, so that the crate builds and tests anywhere. Set `LINEDRAW_MODELS` to the
//! directory holding them if it is elsewhere, and `LINEDRAW_REQUIRE_MODELS=1` to make a missing
//! mesh a test failure instead of a skip.
//!
//! A development crate of the workspace (`publish = false`), kept out of `linedraw-core`'s
//! public API: the core's, the GPU crate's and the CLI's tests and benchmarks use it as a
//! dev-dependency, and the CLI's `bench --table1` to find the paper's meshes.

#![warn(missing_docs)]

use std::path::{Path, PathBuf};

/// Facts about one shared model, copied from the table of `shared/models/README.md`.
///
/// Counts are of the processed binary PLY file `file` as loaded (faces are triangles).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModelInfo {
    /// File name inside the models directory, e.g. `stanford-bunny.ply`.
    pub file: &'static str,
    /// Number of vertices in the file (unreferenced ones included).
    pub vertices: usize,
    /// Number of triangles.
    pub faces: usize,
    /// Vertices used by no face.
    pub unreferenced: usize,
    /// Edges with exactly one adjacent face.
    pub boundary_edges: usize,
    /// Edges with more than two adjacent faces.
    pub nonmanifold_edges: usize,
    /// Connected components (of faces sharing edges or vertices, as counted by the README).
    pub components: usize,
}

/// Every row of the `shared/models/README.md` table, in its order.
pub const SHARED_MODELS: &[ModelInfo] = &[
    ModelInfo {
        file: "stanford-bunny.ply",
        vertices: 35947,
        faces: 69451,
        unreferenced: 1113,
        boundary_edges: 223,
        nonmanifold_edges: 0,
        components: 1,
    },
    ModelInfo {
        file: "igea.ply",
        vertices: 134345,
        faces: 268686,
        unreferenced: 0,
        boundary_edges: 0,
        nonmanifold_edges: 0,
        components: 1,
    },
    ModelInfo {
        file: "stanford-dragon.ply",
        vertices: 50000,
        faces: 100000,
        unreferenced: 0,
        boundary_edges: 0,
        nonmanifold_edges: 0,
        components: 1,
    },
    ModelInfo {
        file: "elephant.ply",
        vertices: 24955,
        faces: 49918,
        unreferenced: 0,
        boundary_edges: 0,
        nonmanifold_edges: 0,
        components: 1,
    },
    ModelInfo {
        file: "octopus.ply",
        vertices: 6970,
        faces: 13936,
        unreferenced: 0,
        boundary_edges: 0,
        nonmanifold_edges: 0,
        components: 1,
    },
    ModelInfo {
        file: "golfball.ply",
        vertices: 15122,
        faces: 30240,
        unreferenced: 0,
        boundary_edges: 0,
        nonmanifold_edges: 0,
        components: 1,
    },
    ModelInfo {
        file: "brain.ply",
        vertices: 18844,
        faces: 36752,
        unreferenced: 0,
        boundary_edges: 920,
        nonmanifold_edges: 0,
        components: 14,
    },
    ModelInfo {
        file: "hand.ply",
        vertices: 38219,
        faces: 76438,
        unreferenced: 0,
        boundary_edges: 0,
        nonmanifold_edges: 0,
        components: 1,
    },
    ModelInfo {
        file: "armadillo.ply",
        vertices: 49999,
        faces: 99994,
        unreferenced: 0,
        boundary_edges: 0,
        nonmanifold_edges: 0,
        components: 1,
    },
    ModelInfo {
        file: "happy-buddha.ply",
        vertices: 56389,
        faces: 112876,
        unreferenced: 0,
        boundary_edges: 0,
        nonmanifold_edges: 46,
        components: 1,
    },
    ModelInfo {
        file: "max-planck.ply",
        vertices: 49132,
        faces: 98260,
        unreferenced: 0,
        boundary_edges: 0,
        nonmanifold_edges: 0,
        components: 1,
    },
    ModelInfo {
        file: "lucy.ply",
        vertices: 49987,
        faces: 99970,
        unreferenced: 0,
        boundary_edges: 0,
        nonmanifold_edges: 0,
        components: 1,
    },
    ModelInfo {
        file: "horse.ply",
        vertices: 48485,
        faces: 96966,
        unreferenced: 0,
        boundary_edges: 0,
        nonmanifold_edges: 0,
        components: 1,
    },
    ModelInfo {
        file: "cow.ply",
        vertices: 2903,
        faces: 5804,
        unreferenced: 0,
        boundary_edges: 0,
        nonmanifold_edges: 0,
        components: 1,
    },
    ModelInfo {
        file: "feline.ply",
        vertices: 20531,
        faces: 41066,
        unreferenced: 0,
        boundary_edges: 0,
        nonmanifold_edges: 0,
        components: 1,
    },
    ModelInfo {
        file: "rocker-arm.ply",
        vertices: 10044,
        faces: 20088,
        unreferenced: 0,
        boundary_edges: 0,
        nonmanifold_edges: 0,
        components: 1,
    },
    ModelInfo {
        file: "fandisk.ply",
        vertices: 6475,
        faces: 12946,
        unreferenced: 0,
        boundary_edges: 0,
        nonmanifold_edges: 0,
        components: 1,
    },
    ModelInfo {
        file: "spot.ply",
        vertices: 2930,
        faces: 5856,
        unreferenced: 0,
        boundary_edges: 0,
        nonmanifold_edges: 0,
        components: 1,
    },
    ModelInfo {
        file: "ogre.ply",
        vertices: 62194,
        faces: 124008,
        unreferenced: 0,
        boundary_edges: 236,
        nonmanifold_edges: 0,
        components: 44,
    },
    ModelInfo {
        file: "beast.ply",
        vertices: 32311,
        faces: 64618,
        unreferenced: 0,
        boundary_edges: 0,
        nonmanifold_edges: 2,
        components: 1,
    },
    ModelInfo {
        file: "teapot.ply",
        vertices: 3644,
        faces: 6320,
        unreferenced: 0,
        boundary_edges: 1036,
        nonmanifold_edges: 0,
        components: 4,
    },
];

/// The [`SHARED_MODELS`] row of a file name such as `igea.ply`.
pub fn shared_model(file: &str) -> Option<&'static ModelInfo> {
    SHARED_MODELS.iter().find(|m| m.file == file)
}

/// The directory of the shared meshes: `$LINEDRAW_MODELS` if set and a directory, else
/// `<workspace root>/../shared/models` if it exists, else `../shared/models` relative to the
/// current directory if it exists; `None` otherwise.
pub fn models_dir() -> Option<PathBuf> {
    candidates().into_iter().find(|p| p.is_dir())
}

/// The places [`models_dir`] looks, in order.
fn candidates() -> Vec<PathBuf> {
    let mut c = Vec::new();
    if let Some(dir) = std::env::var_os("LINEDRAW_MODELS") {
        c.push(PathBuf::from(dir));
    }
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    c.push(workspace.join("../shared/models"));
    c.push(PathBuf::from("../shared/models"));
    c
}

/// The path of the shared mesh `name` (e.g. `stanford-bunny.ply` or `originals/igea.ply`) if
/// the file exists.
///
/// For tests and benchmarks: when the file is missing this prints
/// `skipping: model NAME not found (set LINEDRAW_MODELS)` to stderr and returns `None`, so
/// that a test can do `let Some(p) = model_path("x.ply") else { return };`. With the
/// environment variable `LINEDRAW_REQUIRE_MODELS=1` it panics instead, naming the file and the
/// places it looked, so that a missing mesh fails the test run.
pub fn model_path(name: &str) -> Option<PathBuf> {
    if let Some(dir) = models_dir() {
        let p = dir.join(name);
        if p.is_file() {
            return Some(p);
        }
    }
    if std::env::var("LINEDRAW_REQUIRE_MODELS").is_ok_and(|v| v == "1") {
        let looked: Vec<String> = match models_dir() {
            Some(dir) => vec![dir.join(name).display().to_string()],
            None => candidates()
                .iter()
                .map(|p| p.display().to_string())
                .collect(),
        };
        panic!(
            "model {name} not found (LINEDRAW_REQUIRE_MODELS=1); looked in: {}",
            looked.join(", ")
        );
    }
    eprintln!("skipping: model {name} not found (set LINEDRAW_MODELS)");
    None
}
