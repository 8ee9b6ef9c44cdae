//! Small valid files of every format, the seeds of the fuzz tests (`io_fuzz.rs`) and of the
//! cargo-fuzz corpus (`examples/fuzz_seeds.rs`, `fuzz/README.md`): each exercises many parser
//! paths (comments, CRLF, extra properties and elements, polygons, strips, both PLY endiannesses,
//! OBJ relative indices and line continuations, glTF strides, sparse accessors and transforms).

#![allow(dead_code)]

pub fn ply_ascii() -> Vec<u8> {
    b"ply\r\nformat ascii 1.0\r\ncomment c\r\nelement vertex 4\r\nproperty float x\r\n\
      property float y\r\nproperty float z\r\nproperty list uchar int extra\r\n\
      element other 1\r\nproperty double w\r\nelement face 2\r\n\
      property list uchar int vertex_indices\r\nelement tristrips 1\r\n\
      property list int int vertex_indices\r\nend_header\r\n\
      0 0 0 0\r\n1 0 0 1 5\r\n1 1 0 2 5 6\r\n0 1 0 0\r\n2.5\r\n4 0 1 2 3\r\n3 3 2 0\r\n\
      6 0 1 2 3 -1 0\r\n"
        .to_vec()
}

pub fn ply_binary(big_endian: bool) -> Vec<u8> {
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

/// A quad as two triangles, with stored normals.
pub fn quad_mesh() -> linedraw_core::Mesh {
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

pub const OBJ: &[u8] = b"# c\nv 0 0 0\nv 1 0 0 1\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n\
    f 1/1/1 2/1/1 3/1/1 4/1/1\nf -1//1 -2//1 \\\n -3//1\ng x\n";
pub const OFF: &[u8] = b"NOFF # c\n4 2 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n1 1 0 0 0 1\n0 1 0 0 0 1\n\
    4 0 1 2 3 1 0 0\n3 3 2 0\n";
pub const STL: &[u8] =
    b"solid q\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n\
    vertex 1 1 0\n endloop\nendfacet\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n\
    vertex 1 1 0\n  vertex 0 1 0\n endloop\nendfacet\nendsolid q\n";

pub fn stl_binary() -> Vec<u8> {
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

/// A small glTF scene: two nodes (TRS and matrix) placing a strided, sparse, indexed mesh with
/// two materials, plus a strip.
pub fn gltf_scene() -> super::gltf_builder::Gltf {
    use super::gltf_builder::*;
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

/// A small glTF scene in `KHR_mesh_quantization`'s integers: the tetrahedron's positions as
/// normalized SHORT VEC3 (padded to 8 bytes) under a scaling node, placed twice by
/// `EXT_mesh_gpu_instancing` with UNSIGNED_BYTE translations and normalized BYTE rotations.
pub fn gltf_quantized() -> super::gltf_builder::Gltf {
    use super::gltf_builder::*;
    use serde_json::json;
    let (p, f) = tetrahedron();
    let mut g = Gltf::default();
    let bytes: Vec<u8> = p
        .iter()
        .flat_map(|q| {
            q.iter()
                .flat_map(|&c| ((c * 32767.0) as i16).to_le_bytes())
                .chain([0u8; 2])
        })
        .collect();
    let view = g.view(&bytes, Some(8));
    let pos = g.accessor(
        json!({"bufferView": view, "componentType": SHORT, "count": 4,
        "type": "VEC3", "normalized": true}),
    );
    let idx = g.indices(&f.concat(), UNSIGNED_BYTE);
    let t = g.view(&[0, 0, 0, 0, 3, 1, 0, 0], Some(4));
    let tr = g.accessor(
        json!({"bufferView": t, "componentType": UNSIGNED_BYTE, "count": 2,
        "type": "VEC3"}),
    );
    let r = g.view(&[0, 0, 0, 127, 0, 90, 0, 90], None);
    let rot = g.accessor(json!({"bufferView": r, "componentType": BYTE, "count": 2,
        "type": "VEC4", "normalized": true}));
    let m = g.mesh(vec![
        json!({"attributes": {"POSITION": pos}, "indices": idx}),
    ]);
    let n = g.node(json!({"mesh": m, "scale": [2.0, 2.0, 2.0],
        "extensions": {"EXT_mesh_gpu_instancing":
            {"attributes": {"TRANSLATION": tr, "ROTATION": rot}}}}));
    g.scene = Some(vec![n]);
    let exts = json!(["KHR_mesh_quantization", "EXT_mesh_gpu_instancing"]);
    g.extra.insert("extensionsUsed".into(), exts.clone());
    g.extra.insert("extensionsRequired".into(), exts);
    g
}

/// Every seed: a file name (its extension names the format) and its bytes.
pub fn all() -> Vec<(&'static str, Vec<u8>)> {
    let g = gltf_scene();
    vec![
        ("ascii.ply", ply_ascii()),
        ("little.ply", ply_binary(false)),
        ("big.ply", ply_binary(true)),
        ("written.ply", linedraw_core::io::write_ply(&quad_mesh())),
        ("quad.obj", OBJ.to_vec()),
        ("quad.off", OFF.to_vec()),
        ("ascii.stl", STL.to_vec()),
        ("binary.stl", stl_binary()),
        ("scene.gltf", g.data_uri()),
        ("scene.glb", g.glb()),
        ("quantized.glb", gltf_quantized().glb()),
    ]
}
