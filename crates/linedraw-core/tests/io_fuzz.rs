//! Fuzz-style robustness: every truncation and thousands of random byte mutations of a valid
//! file of each format must give `Ok` or `Err`, never a panic (nor a huge allocation or an
//! endless loop, which would show as a test timeout or abort).

#[path = "common/fuzz_seeds.rs"]
mod fuzz_seeds;
#[path = "common/gltf_builder.rs"]
mod gltf_builder;

use fuzz_seeds::*;
use linedraw_core::io::{Format, load_bytes, write_ply};
use linedraw_models::model_path;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

const FORMATS: [Format; 5] = [
    Format::Ply,
    Format::Obj,
    Format::Off,
    Format::Stl,
    Format::Gltf,
];

/// xorshift64*: deterministic pseudo-random numbers.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Parses `bytes` as every format (its own first) and runs detection; panics name the input.
fn try_all(label: &str, bytes: &[u8], own: Format) {
    let r = catch_unwind(AssertUnwindSafe(|| {
        let _ = load_bytes(bytes, own, Path::new("fuzz"));
        for f in FORMATS.into_iter().filter(|&f| f != own) {
            let _ = load_bytes(bytes, f, Path::new("fuzz"));
        }
        let _ = Format::detect(bytes);
    }));
    if r.is_err() {
        panic!(
            "{label}: panicked on input ({} bytes): {:?}",
            bytes.len(),
            String::from_utf8_lossy(&bytes[..bytes.len().min(400)])
        );
    }
}

/// A mutation of `base`: flipped bits, replaced bytes, interesting bytes, deleted or duplicated
/// ranges.
fn mutate(base: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut b = base.to_vec();
    for _ in 0..1 + rng.below(4) {
        if b.is_empty() {
            break;
        }
        let i = rng.below(b.len());
        match rng.below(6) {
            0 => b[i] ^= 1 << rng.below(8),
            1 => b[i] = rng.next() as u8,
            2 => {
                b[i] = *b"0123456789-.e \n\xff\x00#/"
                    .get(rng.below(19))
                    .unwrap_or(&b'9')
            }
            3 => {
                let n = rng.below(16).min(b.len() - i);
                b.drain(i..i + n);
            }
            4 => {
                let n = rng.below(16).min(b.len() - i);
                let copy: Vec<u8> = b[i..i + n].to_vec();
                b.splice(i..i, copy);
            }
            _ => {
                // Large values in binary fields.
                let n = 4.min(b.len() - i);
                for k in &mut b[i..i + n] {
                    *k = 0xff;
                }
            }
        }
    }
    b
}

/// Mutations per file: `LINEDRAW_FUZZ_ITERS` if set (for longer runs), else `default`.
fn iterations(default: usize) -> usize {
    std::env::var("LINEDRAW_FUZZ_ITERS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn fuzz(label: &str, base: &[u8], own: Format, mutations: usize, seed: u64) {
    let mutations = iterations(mutations);
    // The valid file itself loads.
    load_bytes(base, own, Path::new(label)).unwrap_or_else(|e| panic!("{label}: {e}"));
    for len in 0..base.len() {
        try_all(label, &base[..len], own);
    }
    let mut rng = Rng(seed);
    for _ in 0..mutations {
        try_all(label, &mutate(base, &mut rng), own);
    }
}

#[test]
fn fuzz_ply_ascii() {
    fuzz("ply ascii", &ply_ascii(), Format::Ply, 10000, 1);
}

#[test]
fn fuzz_ply_binary() {
    fuzz("ply le", &ply_binary(false), Format::Ply, 10000, 2);
    fuzz("ply be", &ply_binary(true), Format::Ply, 10000, 3);
    fuzz(
        "ply written",
        &write_ply(&quad_mesh()),
        Format::Ply,
        4000,
        4,
    );
}

#[test]
fn fuzz_obj() {
    fuzz("obj", OBJ, Format::Obj, 10000, 5);
}

#[test]
fn fuzz_off() {
    fuzz("off", OFF, Format::Off, 10000, 6);
}

#[test]
fn fuzz_stl() {
    fuzz("stl ascii", STL, Format::Stl, 10000, 7);
    fuzz("stl binary", &stl_binary(), Format::Stl, 10000, 8);
}

#[test]
fn fuzz_gltf() {
    let g = gltf_scene();
    fuzz("gltf data uri", &g.data_uri(), Format::Gltf, 4000, 9);
    fuzz("glb", &g.glb(), Format::Gltf, 10000, 10);
    // KHR_mesh_quantization's integer positions, instanced with integer columns.
    fuzz(
        "quantized glb",
        &gltf_quantized().glb(),
        Format::Gltf,
        10000,
        11,
    );
}

#[test]
fn fuzz_real_files() {
    // A few truncations and mutations of real files (fewer: each parse is a whole mesh).
    for name in ["cow.ply", "originals/cow.ply"] {
        let Some(p) = model_path(name) else {
            continue;
        };
        let base = std::fs::read(p).unwrap();
        let mut rng = Rng(99);
        for _ in 0..40 {
            let len = rng.below(base.len());
            try_all(name, &base[..len], Format::Ply);
            try_all(name, &mutate(&base, &mut rng), Format::Ply);
        }
    }
}

#[test]
fn fuzz_random_bytes() {
    let mut rng = Rng(12345);
    for _ in 0..2000 {
        let n = rng.below(300);
        let mut b: Vec<u8> = (0..n).map(|_| rng.next() as u8).collect();
        // Sometimes behind a plausible header.
        match rng.below(5) {
            4 => b.splice(0..0, b"glTF\x02\0\0\0".iter().copied()),
            0 => b.splice(
                0..0,
                b"ply\nformat binary_little_endian 1.0\n".iter().copied(),
            ),
            1 => b.splice(0..0, b"OFF\n".iter().copied()),
            2 => b.splice(0..0, b"solid x\n".iter().copied()),
            _ => b.splice(0..0, b"v 1 2 3\n".iter().copied()),
        };
        try_all("random", &b, Format::Ply);
    }
}
