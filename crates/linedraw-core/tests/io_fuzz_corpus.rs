//! Replays the cargo-fuzz corpus on stable, as an ordinary test: every saved input of every
//! fuzz target (`fuzz/corpus/<target>/`, minimised by libFuzzer's merge, findings included
//! once fixed) must satisfy the loader's contract that the fuzz targets check
//! (`fuzz/src/check.rs`, included here): an error naming the file, or a mesh whose faces index
//! its vertices, with finite positions. See `fuzz/README.md`.

#[path = "../../../fuzz/src/check.rs"]
mod check;

use linedraw_core::io::Format;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

const TARGETS: [(&str, Format); 5] = [
    ("ply", Format::Ply),
    ("obj", Format::Obj),
    ("off", Format::Off),
    ("stl", Format::Stl),
    ("gltf", Format::Gltf),
];

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

/// The files of `dir`, sorted (none if it does not exist).
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|rd| rd.filter_map(|e| e.ok()).map(|e| e.path()).collect())
        .unwrap_or_default();
    v.retain(|p| p.is_file());
    v.sort();
    v
}

/// Checks every file of `dir` as `format`; returns how many there were.
fn replay(dir: &Path, format: Format) -> usize {
    let inputs = files(dir);
    for p in &inputs {
        let bytes = std::fs::read(p).unwrap();
        if catch_unwind(AssertUnwindSafe(|| check::check(&bytes, format))).is_err() {
            panic!("{}: breaks the loader's contract (see above)", p.display());
        }
    }
    inputs.len()
}

#[test]
fn saved_corpus_keeps_the_loader_contract() {
    for (target, format) in TARGETS {
        let n = replay(&fuzz_dir().join("corpus").join(target), format);
        // The committed corpus of each target is hundreds of inputs: a missing or emptied
        // folder fails here rather than passing with nothing replayed.
        assert!(n >= 50, "fuzz/corpus/{target}: only {n} inputs");
    }
}
