//! The loader's contract on arbitrary bytes, checked by the fuzz targets and by the corpus
//! replay test on stable: parsing returns (no panic, no hang, no runaway allocation: those the
//! fuzzer itself catches) either an error that names the file, or a mesh whose every face
//! indexes an existing vertex, whose positions are finite and whose optional per-vertex normals
//! and per-face groups have one entry per vertex and per face.

use linedraw_core::io::{Format, load_bytes};
use std::path::Path;

/// The path the bytes are said to come from: in a folder that does not exist, so that a glTF
/// naming an external buffer gets an error and never reads a real file.
pub const FUZZ_PATH: &str = "/nonexistent-linedraw-fuzz/input";

/// Parses `data` as `format` and panics if the result breaks the loader's contract.
pub fn check(data: &[u8], format: Format) {
    match load_bytes(data, format, Path::new(FUZZ_PATH)) {
        Err(e) => {
            let msg = e.to_string();
            assert!(
                msg.contains(FUZZ_PATH),
                "error does not name the file: {msg}"
            );
        }
        Ok(mesh) => {
            let nv = mesh.positions.len();
            assert!(!mesh.faces.is_empty(), "a mesh without faces loaded");
            for (f, face) in mesh.faces.iter().enumerate() {
                assert!(
                    face.iter().all(|&i| (i as usize) < nv),
                    "face {f} {face:?} indexes past {nv} vertices"
                );
            }
            for (v, p) in mesh.positions.iter().enumerate() {
                assert!(p.is_finite(), "vertex {v} is not finite: {p}");
            }
            if let Some(n) = &mesh.normals {
                assert_eq!(n.len(), nv, "normals per vertex");
            }
            if let Some(g) = &mesh.groups {
                assert_eq!(g.len(), mesh.faces.len(), "groups per face");
            }
        }
    }
}
