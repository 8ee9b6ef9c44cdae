//! Fuzz-style robustness: every truncation and thousands of random byte mutations of a valid
//! file of each format must give `Ok` or `Err`, never a panic (nor a huge allocation or an
//! endless loop, which would show as a test timeout or abort).

#[path = "common/gltf_builder.rs"]
mod gltf_builder;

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

fn ply_ascii() -> Vec<u8> {
    b"ply\r\nformat ascii 1.0\r\ncomment c\r\nelement vertex 4\r\nproperty float x\r\n\
      property float y\r\nproperty float z\r\nproperty list uchar int extra\r\n\
      element other 1\r\nproperty double w\r\nelement face 2\r\n\
      property list uchar int vertex_indices\r\nelement tristrips 1\r\n\
      property list int int vertex_indices\r\nend_header\r\n\
      0 0 0 0\r\n1 0 0 1 5\r\n1 1 0 2 5 6\r\n0 1 0 0\r\n2.5\r\n4 0 1 2 3\r\n3 3 2 0\r\n\
      6 0 1 2 3 -1 0\r\n"
        .to_vec()
}

fn ply_binary(big_endian: bool) -> Vec<u8> {
    let fmt = if big_endian { "big" } else { "little" };
    let mut b = format!(
        "ply\nformat binary_{fmt}_endian 1.0\nelement vertex 4\nproperty float x\n\
         property float y\nproperty float z\nproperty short s\nelement edge 1\n\
         property list uchar ushort ends\nelement face 2\nproperty list uchar int vertex_indices\n\
         element tristrips 1\nproperty list int uint vertex_indices\nend_header\n"
    )
    .into_bytes();
    macro_rules! put {
        ($v:expr) => {
            if big_endian {
                b.extend_from_slice(&$v.to_be_bytes())
            } else {
                b.extend_from_slice(&$v.to_le_bytes())
            }
        };
    }
    for p in [
        [0.0f32, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ] {
        for c in p {
            put!(c);
        }
        put!(-3i16);
    }
    put!(2u8);
    put!(0u16);
    put!(1u16);
    put!(4u8);
    for i in [0i32, 1, 2, 3] {
        put!(i);
    }
    put!(3u8);
    for i in [3i32, 2, 0] {
        put!(i);
    }
    put!(5i32);
    for i in [0u32, 1, 2, u32::MAX, 3] {
        put!(i);
    }
    b
}

fn quad_mesh() -> linedraw_core::Mesh {
    use glam::Vec3;
    linedraw_core::Mesh {
        positions: vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ],
        faces: vec![[0, 1, 2], [0, 2, 3]],
        normals: Some(vec![Vec3::Z; 4]),
        groups: None,
    }
}

const OBJ: &[u8] = b"# c\nv 0 0 0\nv 1 0 0 1\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n\
    f 1/1/1 2/1/1 3/1/1 4/1/1\nf -1//1 -2//1 \\\n -3//1\ng x\n";
const OFF: &[u8] = b"NOFF # c\n4 2 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n1 1 0 0 0 1\n0 1 0 0 0 1\n\
    4 0 1 2 3 1 0 0\n3 3 2 0\n";
const STL: &[u8] = b"solid q\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n\
    vertex 1 1 0\n endloop\nendfacet\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n\
    vertex 1 1 0\n  vertex 0 1 0\n endloop\nendfacet\nendsolid q\n";

fn stl_binary() -> Vec<u8> {
    let mut b = b"solid binary header".to_vec();
    b.resize(80, b' ');
    b.extend(2u32.to_le_bytes());
    for t in [
        [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0],
    ] {
        for c in [0.0f32, 0.0, 1.0].iter().chain(&t) {
            b.extend(c.to_le_bytes());
        }
        b.extend([0, 0]);
    }
    b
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

/// A small glTF scene: two nodes (TRS and matrix) placing a strided, sparse, indexed mesh with
/// two materials, plus a strip.
fn gltf_scene() -> gltf_builder::Gltf {
    use gltf_builder::*;
    use serde_json::json;
    let (p, f) = tetrahedron();
    let mut g = Gltf::default();
    let bytes: Vec<u8> = p
        .iter()
        .flat_map(|q| q.iter().flat_map(|c| c.to_le_bytes()).chain([0u8; 4]))
        .collect();
    let view = g.view(&bytes, Some(16));
    let pos = g.accessor(
        json!({"bufferView": view, "componentType": FLOAT, "count": 4,
        "type": "VEC3"}),
    );
    let sidx = g.view(&[1u8, 0, 0, 0], None);
    let sval = g.view(&[0u8; 12], None);
    g.accessors[pos]["sparse"] = json!({"count": 1,
        "indices": {"bufferView": sidx, "componentType": UNSIGNED_BYTE},
        "values": {"bufferView": sval}});
    let a = g.indices(&f[..2].concat(), UNSIGNED_SHORT);
    let b = g.indices(&f[2..].concat(), UNSIGNED_INT);
    let strip = g.indices(&[0, 1, 2, 3], UNSIGNED_BYTE);
    g.materials = 2;
    let m = g.mesh(vec![
        json!({"attributes": {"POSITION": pos}, "indices": a, "material": 0}),
        json!({"attributes": {"POSITION": pos}, "indices": b, "material": 1}),
        json!({"attributes": {"POSITION": pos}, "indices": strip, "mode": 5}),
        json!({"attributes": {"POSITION": pos}, "mode": 0}),
    ]);
    let child = g.node(
        json!({"mesh": m, "matrix": [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0,
        0.0, 0.0, -1.0, 0.0, 2.0, 0.0, 0.0, 1.0]}),
    );
    let top = g.node(
        json!({"mesh": m, "children": [child], "translation": [0.0, 1.0, 0.0],
        "rotation": [0.0, 0.6, 0.0, 0.8], "scale": [1.0, 2.0, 1.0]}),
    );
    g.scene = Some(vec![top]);
    g
}

#[test]
fn fuzz_gltf() {
    let g = gltf_scene();
    fuzz("gltf data uri", &g.data_uri(), Format::Gltf, 4000, 9);
    fuzz("glb", &g.glb(), Format::Gltf, 10000, 10);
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
