//! A tiny glTF 2.0 writer for the tests: one binary buffer, buffer views, accessors, meshes and
//! nodes, written as `.gltf` with a base64 data URI, as `.gltf` with an external `.bin`, or as
//! `.glb`. Written from the specification, independently of the reader.

#![allow(dead_code)]

use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// glTF component types.
pub const BYTE: u32 = 5120;
pub const UNSIGNED_BYTE: u32 = 5121;
pub const SHORT: u32 = 5122;
pub const UNSIGNED_SHORT: u32 = 5123;
pub const UNSIGNED_INT: u32 = 5125;
pub const FLOAT: u32 = 5126;

/// The pieces of a glTF file being built.
#[derive(Clone, Default)]
pub struct Gltf {
    /// The binary buffer (buffer 0).
    pub bin: Vec<u8>,
    pub views: Vec<Value>,
    pub accessors: Vec<Value>,
    pub meshes: Vec<Value>,
    pub nodes: Vec<Value>,
    pub materials: usize,
    /// The default scene's root nodes (`None`: no `scenes` at all).
    pub scene: Option<Vec<usize>>,
    /// Extra top-level members (`extensionsRequired`, ...), merged last.
    pub extra: serde_json::Map<String, Value>,
}

impl Gltf {
    /// Appends `bytes` to the buffer (aligned to 4) as a new buffer view.
    pub fn view(&mut self, bytes: &[u8], stride: Option<usize>) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut v = json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()});
        if let Some(s) = stride {
            v["byteStride"] = json!(s);
        }
        self.bin.extend_from_slice(bytes);
        self.views.push(v);
        self.views.len() - 1
    }

    /// Adds an accessor and returns its index.
    pub fn accessor(&mut self, a: Value) -> usize {
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    /// A FLOAT VEC3 accessor (tightly packed, with min and max) of `p`.
    pub fn positions(&mut self, p: &[[f32; 3]]) -> usize {
        let bytes: Vec<u8> = p.iter().flatten().flat_map(|c| c.to_le_bytes()).collect();
        let v = self.view(&bytes, None);
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for q in p {
            for k in 0..3 {
                lo[k] = lo[k].min(q[k]);
                hi[k] = hi[k].max(q[k]);
            }
        }
        self.accessor(
            json!({"bufferView": v, "componentType": FLOAT, "count": p.len(),
            "type": "VEC3", "min": lo, "max": hi}),
        )
    }

    /// A SCALAR index accessor of component type `ct` (UNSIGNED_BYTE, _SHORT or _INT).
    pub fn indices(&mut self, idx: &[u32], ct: u32) -> usize {
        let bytes: Vec<u8> = match ct {
            UNSIGNED_BYTE => idx.iter().map(|&i| i as u8).collect(),
            UNSIGNED_SHORT => idx.iter().flat_map(|&i| (i as u16).to_le_bytes()).collect(),
            _ => idx.iter().flat_map(|&i| i.to_le_bytes()).collect(),
        };
        let v = self.view(&bytes, None);
        self.accessor(
            json!({"bufferView": v, "componentType": ct, "count": idx.len(),
            "type": "SCALAR"}),
        )
    }

    /// A mesh of the given primitives; returns its index.
    pub fn mesh(&mut self, primitives: Vec<Value>) -> usize {
        self.meshes.push(json!({ "primitives": primitives }));
        self.meshes.len() - 1
    }

    /// A node; returns its index.
    pub fn node(&mut self, n: Value) -> usize {
        self.nodes.push(n);
        self.nodes.len() - 1
    }

    /// The JSON document, buffer 0 at `uri` (`None`: the GLB BIN chunk).
    pub fn json(&self, uri: Option<String>) -> Value {
        let mut buffer = json!({"byteLength": self.bin.len()});
        if let Some(u) = uri {
            buffer["uri"] = json!(u);
        }
        let mut root = json!({
            "asset": {"version": "2.0", "generator": "linedraw tests"},
            "buffers": [buffer],
            "bufferViews": self.views,
            "accessors": self.accessors,
            "meshes": self.meshes,
            "nodes": self.nodes,
            "materials": (0..self.materials).map(|i| json!({"name": format!("m{i}")})).collect::<Vec<_>>(),
        });
        if let Some(s) = &self.scene {
            root["scene"] = json!(0);
            root["scenes"] = json!([{ "nodes": s }]);
        }
        for (k, v) in &self.extra {
            root[k] = v.clone();
        }
        root
    }

    /// `.gltf` bytes with the buffer as a base64 data URI.
    pub fn data_uri(&self) -> Vec<u8> {
        let uri = format!("data:application/octet-stream;base64,{}", base64(&self.bin));
        serde_json::to_vec_pretty(&self.json(Some(uri))).unwrap()
    }

    /// Writes `NAME.gltf` and `NAME.bin` into `dir`; returns the `.gltf` path.
    pub fn write_external(&self, dir: &Path, name: &str) -> PathBuf {
        let bin = format!("{name}.bin");
        std::fs::write(dir.join(&bin), &self.bin).unwrap();
        let p = dir.join(format!("{name}.gltf"));
        std::fs::write(&p, serde_json::to_vec(&self.json(Some(bin))).unwrap()).unwrap();
        p
    }

    /// `.glb` bytes: header, JSON chunk (space padded), BIN chunk (zero padded).
    pub fn glb(&self) -> Vec<u8> {
        glb(
            &serde_json::to_vec(&self.json(None)).unwrap(),
            Some(&self.bin),
        )
    }
}

/// A GLB container around a JSON text and an optional binary chunk.
pub fn glb(json: &[u8], bin: Option<&[u8]>) -> Vec<u8> {
    let mut j = json.to_vec();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut chunks = Vec::new();
    chunks.extend((j.len() as u32).to_le_bytes());
    chunks.extend(b"JSON");
    chunks.extend(&j);
    if let Some(b) = bin {
        let mut b = b.to_vec();
        while !b.len().is_multiple_of(4) {
            b.push(0);
        }
        chunks.extend((b.len() as u32).to_le_bytes());
        chunks.extend(b"BIN\0");
        chunks.extend(&b);
    }
    let mut out = b"glTF".to_vec();
    out.extend(2u32.to_le_bytes());
    out.extend((12 + chunks.len() as u32).to_le_bytes());
    out.extend(chunks);
    out
}

/// Standard base64 with padding (RFC 4648).
pub fn base64(b: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in b.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// A regular tetrahedron's corners and its faces, counter-clockwise seen from outside.
pub fn tetrahedron() -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    (
        vec![
            [1.0, 1.0, 1.0],
            [1.0, -1.0, -1.0],
            [-1.0, 1.0, -1.0],
            [-1.0, -1.0, 1.0],
        ],
        vec![[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]],
    )
}

/// A one-primitive file: the tetrahedron under one node (`node` merged into it).
pub fn tetra_file(node: Value) -> Gltf {
    let (p, f) = tetrahedron();
    let mut g = Gltf::default();
    let pos = g.positions(&p);
    let idx = g.indices(&f.concat(), UNSIGNED_SHORT);
    let m = g.mesh(vec![
        json!({"attributes": {"POSITION": pos}, "indices": idx}),
    ]);
    let mut n = json!({ "mesh": m });
    if let Value::Object(extra) = node {
        for (k, v) in extra {
            n[k] = v;
        }
    }
    let n = g.node(n);
    g.scene = Some(vec![n]);
    g
}
