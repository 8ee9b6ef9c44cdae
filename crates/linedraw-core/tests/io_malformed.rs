//! A corpus of malformed files, written by the tests into a temporary directory: each must give
//! the right error kind, with a message naming the file and the element or line.

#[path = "common/gltf_builder.rs"]
mod gltf_builder;

use glam::Vec3;
use gltf_builder::{FLOAT, Gltf, UNSIGNED_SHORT, tetra_file};
use linedraw_core::io::{load, write_ply};
use linedraw_core::{LoadError, Mesh};
use serde_json::json;
use std::path::PathBuf;
use std::sync::OnceLock;

/// The corpus directory, shared by the tests of this file (created once, per process):
/// `LINEDRAW_MALFORMED_DIR` when set (`fuzz/seed.sh` keeps the corpus there as fuzz seeds),
/// else a fresh temporary one.
fn dir() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        if let Some(d) = std::env::var_os("LINEDRAW_MALFORMED_DIR") {
            let d = PathBuf::from(d);
            std::fs::create_dir_all(&d).unwrap();
            return d;
        }
        let d = std::env::temp_dir().join(format!("linedraw-io-malformed-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    })
}

fn load_file(name: &str, bytes: &[u8]) -> Result<Mesh, LoadError> {
    let p = dir().join(name);
    std::fs::write(&p, bytes).unwrap();
    load(&p)
}

/// Loads `bytes` as file `name`, expects a parse error, and checks that the message names the
/// file and that the location starts with `location`. Returns the message.
fn parse_error(name: &str, bytes: &[u8], location: &str) -> String {
    match load_file(name, bytes) {
        Err(e @ LoadError::Parse { .. }) => {
            let text = e.to_string();
            let LoadError::Parse { location: loc, .. } = &e else {
                unreachable!()
            };
            assert!(
                text.contains(name),
                "{name}: message does not name the file: {text}"
            );
            assert!(
                loc.starts_with(location),
                "{name}: location {loc:?} should start with {location:?} ({text})"
            );
            text
        }
        other => panic!("{name}: expected a parse error, got {other:?}"),
    }
}

fn assert_contains(text: &str, want: &str) {
    assert!(text.contains(want), "{text:?} should contain {want:?}");
}

/// A unit cube: 8 vertices, 12 triangles.
fn cube() -> Mesh {
    let positions = (0..8)
        .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
        .collect();
    let faces = vec![
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    Mesh::new(positions, faces)
}

const PLY_HEAD: &str = "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\n\
    property float y\nproperty float z\nelement face 4\nproperty list uchar int vertex_indices\n\
    end_header\n";
const CUBE_VERTS: &str = "0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n";

fn ascii_ply(vertices: &str, faces: &str) -> Vec<u8> {
    format!("{PLY_HEAD}{vertices}{faces}").into_bytes()
}

const OBJ_CUBE_VERTS: &str =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n";

fn off(vertices: &str, faces: &str, nf: usize) -> Vec<u8> {
    format!("OFF\n# cube\n8 {nf} 0\n{vertices}{faces}").into_bytes()
}

// ---------------------------------------------------------------------------------------------
// Truncation and absurd counts

#[test]
fn truncated_binary_ply() {
    let full = write_ply(&cube());
    let header_end = full.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
    // Cut in the faces (the last face is 13 bytes).
    let t = parse_error("trunc-faces.ply", &full[..full.len() - 5], "face 11");
    assert_contains(&t, "unexpected end of file");
    // Cut in the vertices.
    let t = parse_error("trunc-verts.ply", &full[..header_end + 30], "vertex 2");
    assert_contains(&t, "truncated");
    // Nothing after the header.
    parse_error("trunc-body.ply", &full[..header_end], "vertex 0");
    // Cut in the header.
    let t = parse_error("trunc-header.ply", &full[..header_end - 4], "header line");
    assert_contains(&t, "end_header");
}

#[test]
fn truncated_ascii_ply() {
    // All vertices, 2 of the 4 faces; the faces' byte minimum is met, so the reader runs out.
    let t = parse_error(
        "trunc-ascii.ply",
        &ascii_ply(CUBE_VERTS, "3 0 2 1\n3 1 2 3\n3 4 5"),
        "face",
    );
    assert!(t.contains("end of file") || t.contains("truncated"), "{t}");
    // Only 3 vertices: too short for what the header declares.
    let t = parse_error(
        "trunc-ascii2.ply",
        &ascii_ply("0 0 0\n1 0 0\n0 1 0\n", ""),
        "vertex",
    );
    assert_contains(&t, "truncated");
}

#[test]
fn absurd_counts_are_rejected_without_allocating() {
    let t = parse_error(
        "absurd.ply",
        b"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n\
          property float y\nproperty float z\nelement face 4000000000\n\
          property list uchar int vertex_indices\nend_header\n\0\0\0\0",
        "",
    );
    assert!(t.contains("absurd") || t.contains("truncated"), "{t}");
    let t = parse_error(
        "absurd2.ply",
        b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\n\
          property float y\nproperty float z\nelement face 18446744073709551615\n\
          property list uchar int vertex_indices\nend_header\n",
        "",
    );
    assert_contains(&t, "truncated");
    let t = parse_error(
        "absurd3.ply",
        b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
          property float z\nelement face 99999999999999999999999\n\
          property list uchar int vertex_indices\nend_header\n",
        "header line 7",
    );
    assert_contains(&t, "bad count");
    // A list claiming 2^31 entries in a small binary file.
    let mut b = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n\
        property float y\nproperty float z\nelement tristrips 1\n\
        property list int int vertex_indices\nend_header\n"
        .to_vec();
    b.extend([0u8; 36]);
    b.extend(i32::MAX.to_le_bytes());
    b.extend(0i32.to_le_bytes());
    let t = parse_error("absurd-strip.ply", &b, "tristrips 0");
    assert_contains(&t, "end of file");
    // OFF and STL counts beyond the file size.
    let t = parse_error(
        "absurd.off",
        b"OFF\n1000000000 1000000000 0\n0 0 0\n",
        "vertex 1",
    );
    assert_contains(&t, "end of file");
    let mut stl = vec![0u8; 80];
    stl.extend(u32::MAX.to_le_bytes());
    stl.extend([0u8; 50]);
    let t = parse_error("absurd.stl", &stl, "facet 1");
    assert_contains(&t, "truncated");
}

// ---------------------------------------------------------------------------------------------
// Headers

#[test]
fn wrong_or_missing_headers() {
    let t = parse_error(
        "magic.ply",
        b"plyx\nformat ascii 1.0\nend_header\n",
        "header",
    );
    assert_contains(&t, "not a PLY file");
    let t = parse_error(
        "format.ply",
        b"ply\nformat binary_middle_endian 1.0\nend_header\n",
        "header line 2",
    );
    assert_contains(&t, "unknown PLY format 'binary_middle_endian'");
    let t = parse_error(
        "version.ply",
        b"ply\nformat ascii 2.0\nend_header\n",
        "header line 2",
    );
    assert_contains(&t, "version");
    let t = parse_error(
        "noformat.ply",
        b"ply\nelement vertex 0\nproperty float x\nend_header\n",
        "header",
    );
    assert_contains(&t, "format");
    let t = parse_error(
        "type.ply",
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float16 x\nend_header\n",
        "header line 4",
    );
    assert_contains(&t, "unknown property type 'float16'");
    let t = parse_error(
        "listtype.ply",
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
          property float z\nelement face 1\nproperty list uchar half vertex_indices\nend_header\n",
        "header line 8",
    );
    assert_contains(&t, "'half'");
    let t = parse_error(
        "noz.ply",
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
          end_header\n0 0\n",
        "header",
    );
    assert_contains(&t, "'z'");
    let t = parse_error(
        "nolist.ply",
        b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
          property float z\nelement face 1\nproperty list uchar int corners\nend_header\n",
        "header",
    );
    assert_contains(&t, "vertex_indices");
    let t = parse_error(
        "keyword.ply",
        b"ply\nformat ascii 1.0\nelemant vertex 1\nend_header\n",
        "header line 3",
    );
    assert_contains(&t, "elemant");
    let t = parse_error("header.off", b"OF\n3 1 0\n", "line 1");
    assert_contains(&t, "OFF");
    let t = parse_error("4d.off", b"4OFF\n3 1 0\n", "line 1");
    assert_contains(&t, "not supported");
    let t = parse_error("counts.off", b"OFF\nthree 1 0\n", "line 2");
    assert_contains(&t, "vertex count");
    let t = parse_error("short.stl", b"hello", "header");
    assert_contains(&t, "not an STL file");
}

#[test]
fn empty_files() {
    parse_error("empty.ply", b"", "header");
    parse_error("empty.off", b"", "header");
    parse_error("empty.stl", b"", "header");
    assert!(matches!(
        load_file("empty.obj", b""),
        Err(LoadError::NoFaces { .. })
    ));
    assert!(matches!(
        load_file("empty.unknown", b""),
        Err(LoadError::UnknownFormat { .. })
    ));
}

#[test]
fn unknown_extension_with_junk_contents() {
    let junk: Vec<u8> = (0..1000u32)
        .map(|i| (i.wrapping_mul(2654435761) >> 13) as u8)
        .collect();
    match load_file("junk.xyz", &junk) {
        Err(e @ LoadError::UnknownFormat { .. }) => assert_contains(&e.to_string(), "junk.xyz"),
        other => panic!("expected UnknownFormat, got {other:?}"),
    }
    assert!(matches!(
        load_file("text.mesh", b"hello\nworld\n"),
        Err(LoadError::UnknownFormat { .. })
    ));
}

#[test]
fn missing_file_is_an_io_error_naming_it() {
    match load(&dir().join("does-not-exist.ply")) {
        Err(e @ LoadError::Io { .. }) => assert_contains(&e.to_string(), "does-not-exist.ply"),
        other => panic!("expected Io, got {other:?}"),
    }
}

// ---------------------------------------------------------------------------------------------
// Indices

#[test]
fn index_out_of_range_in_each_format() {
    // Binary PLY: the exact message.
    let mut m = cube();
    m.faces[3] = [5, 17, 6];
    let t = parse_error("bad.ply", &write_ply(&m), "face 3");
    assert!(
        t.ends_with("bad.ply: face 3: vertex index 17 out of range (mesh has 8 vertices)"),
        "{t}"
    );
    // ASCII PLY (with the line), negative index.
    let t = parse_error(
        "bad-ascii.ply",
        &ascii_ply(CUBE_VERTS, "3 0 2 1\n3 1 -1 3\n3 0 1 4\n3 1 5 4\n"),
        "face 1",
    );
    assert_contains(
        &t,
        "vertex index -1 out of range (mesh has 8 vertices) (line 19)",
    );
    // Big-endian PLY through the generic path (uint indices, ushort counts).
    let mut b = b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\n\
        property float y\nproperty float z\nelement face 1\n\
        property list ushort uint vertex_indices\nend_header\n"
        .to_vec();
    b.extend([0u8; 36]);
    b.extend(3u16.to_be_bytes());
    for i in [0u32, 1, 3] {
        b.extend(i.to_be_bytes());
    }
    let t = parse_error("bad-be.ply", &b, "face 0");
    assert_contains(&t, "vertex index 3 out of range (mesh has 3 vertices)");
    // Tristrips.
    let t = parse_error(
        "bad-strip.ply",
        b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
          property float z\nelement tristrips 1\nproperty list int int vertex_indices\n\
          end_header\n0 0 0\n1 0 0\n0 1 0\n5 0 1 2 -1 9\n",
        "tristrips 0: entry 4",
    );
    assert_contains(&t, "vertex index 9 out of range");
    let t = parse_error(
        "bad-strip2.ply",
        b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
          property float z\nelement tristrips 1\nproperty list int int vertex_indices\n\
          end_header\n0 0 0\n1 0 0\n0 1 0\n4 0 1 -2 2\n",
        "tristrips 0: entry 2",
    );
    assert_contains(&t, "vertex index -2 out of range");
    // OBJ: positive, forward reference never defined, relative, zero.
    let t = parse_error(
        "bad.obj",
        format!("{OBJ_CUBE_VERTS}f 1 2 3\nf 1 9 3\n").as_bytes(),
        "line 10",
    );
    assert_contains(&t, "vertex index 9 out of range (file has 8 vertices)");
    let t = parse_error(
        "bad-rel.obj",
        b"v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n",
        "line 3",
    );
    assert_contains(&t, "relative vertex index -3 out of range");
    let t = parse_error(
        "bad-zero.obj",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
        "line 4",
    );
    assert_contains(&t, "index 0");
    // A face naming a vertex defined later is fine.
    assert!(load_file("forward.obj", b"f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n").is_ok());
    // OFF.
    let t = parse_error(
        "bad.off",
        &off(CUBE_VERTS, "3 0 2 1\n3 1 2 8\n", 2),
        "face 1 (line 13)",
    );
    assert_contains(&t, "vertex index 8 out of range (mesh has 8 vertices)");
}

#[test]
fn faces_with_fewer_than_three_corners() {
    let t = parse_error(
        "two.ply",
        &ascii_ply(CUBE_VERTS, "3 0 2 1\n3 1 2 3\n2 0 1\n3 1 5 4\n"),
        "face 2",
    );
    assert_contains(&t, "face with 2 corners");
    let mut bin = write_ply(&cube());
    let first_face = bin.len() - 12 * 13;
    bin[first_face + 13] = 2; // face 1: count 2 (then the reader is misaligned: never reached)
    let t = parse_error("two-bin.ply", &bin, "face 1");
    assert_contains(&t, "face with 2 corners");
    let t = parse_error(
        "two.obj",
        format!("{OBJ_CUBE_VERTS}f 1 2\n").as_bytes(),
        "line 9",
    );
    assert_contains(&t, "face with 2 corners");
    let t = parse_error("two.off", &off(CUBE_VERTS, "3 0 2 1\n2 1 2\n", 2), "face 1");
    assert_contains(&t, "face with 2 corners");
    let t = parse_error(
        "two.stl",
        b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid x\n",
        "line 6",
    );
    assert_contains(&t, "facet 0: face with 2 corners");
}

// ---------------------------------------------------------------------------------------------
// Coordinates

#[test]
fn nan_and_infinite_coordinates_name_the_vertex() {
    let faces = "3 0 2 1\n3 1 2 3\n3 4 5 6\n3 5 7 6\n";
    let verts = CUBE_VERTS.replace("1 0 1\n", "1 nan 1\n");
    let t = parse_error("nan.ply", &ascii_ply(&verts, faces), "vertex 5");
    assert_contains(&t, "non-finite");
    let verts = CUBE_VERTS.replace("0 1 0\n", "0 1 -inf\n");
    let t = parse_error("inf.ply", &ascii_ply(&verts, faces), "vertex 2");
    assert_contains(&t, "non-finite");
    let mut m = cube();
    m.positions[6].y = f32::INFINITY;
    let t = parse_error("inf-bin.ply", &write_ply(&m), "vertex 6");
    assert_contains(&t, "non-finite");
    m.positions[6].y = f32::NAN;
    parse_error("nan-bin.ply", &write_ply(&m), "vertex 6");

    let obj = format!(
        "{}f 1 2 3\n",
        OBJ_CUBE_VERTS.replace("v 1 1 0", "v 1 inf 0")
    );
    let t = parse_error("inf.obj", obj.as_bytes(), "line 4");
    assert_contains(&t, "vertex 4 has a non-finite coordinate");
    let t = parse_error(
        "nan.off",
        &off(&CUBE_VERTS.replace("0 0 1\n", "NaN 0 1\n"), "3 0 1 2\n", 1),
        "vertex 4 (line 8)",
    );
    assert_contains(&t, "non-finite");

    let t = parse_error(
        "nan.stl",
        b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 nan\nvertex 0 1 0\n\
          endloop\nendfacet\nendsolid x\n",
        "line 5",
    );
    assert_contains(&t, "facet 0: non-finite");
    let mut stl = vec![0u8; 80];
    stl.extend(2u32.to_le_bytes());
    stl.extend([0u8; 50]);
    let mut rec = [0u8; 50];
    rec[24..28].copy_from_slice(&f32::NAN.to_le_bytes());
    stl.extend(rec);
    let t = parse_error("nan-bin.stl", &stl, "facet 1");
    assert_contains(&t, "non-finite");
}

#[test]
fn bad_numbers_name_the_line() {
    let t = parse_error(
        "word.ply",
        &ascii_ply(&CUBE_VERTS.replace("1 1 1\n", "1 one 1\n"), "3 0 1 2\n"),
        "vertex 7",
    );
    assert_contains(&t, "bad number 'one' (line 17)");
    let t = parse_error(
        "word.obj",
        b"v 0 0 0\nv 1 0 0\nv 0 1 zero\nf 1 2 3\n",
        "line 3",
    );
    assert_contains(&t, "'zero'");
    let t = parse_error(
        "corner.obj",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x/1\n",
        "line 4",
    );
    assert_contains(&t, "'x/1'");
    let t = parse_error("short.obj", b"v 0 0\n", "line 1");
    assert_contains(&t, "3 coordinates");
    let t = parse_error(
        "word.stl",
        b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n\
          endloop\nendfacet\nfacet normal 0 0 1\nouter ring\n",
        "line 10",
    );
    assert_contains(&t, "facet 1: expected 'loop', found 'ring'");
}

// ---------------------------------------------------------------------------------------------
// No faces

#[test]
fn files_without_faces_are_no_faces_errors() {
    let no_faces = |name: &str, bytes: &[u8]| match load_file(name, bytes) {
        Err(e @ LoadError::NoFaces { .. }) => assert_contains(&e.to_string(), name),
        other => panic!("{name}: expected NoFaces, got {other:?}"),
    };
    no_faces(
        "nofaces.ply",
        &format!("{}{CUBE_VERTS}", PLY_HEAD.replace("face 4", "face 0")).into_bytes(),
    );
    no_faces(
        "points.ply",
        format!(
            "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n\
             property float z\nend_header\n{CUBE_VERTS}"
        )
        .as_bytes(),
    );
    no_faces("nofaces.obj", OBJ_CUBE_VERTS.as_bytes());
    no_faces("nofaces.off", &off(CUBE_VERTS, "", 0));
    no_faces("nofaces.stl", b"solid empty\nendsolid empty\n");
    let mut stl = vec![b' '; 80];
    stl.extend(0u32.to_le_bytes());
    no_faces("nofaces-bin.stl", &stl);
    let mut m = cube();
    m.faces.clear();
    no_faces("nofaces-bin.ply", &write_ply(&m));
}

// ---------------------------------------------------------------------------------------------
// glTF: every case names the file and the chunk, accessor, buffer view, buffer or URI, node or
// primitive.

/// A valid one-tetrahedron file (accessor 0 POSITION, 1 indices; bufferViews 0, 1).
fn tetra() -> Gltf {
    tetra_file(json!({}))
}

/// `g` as a `.gltf` with a data URI, after `edit` on its JSON.
fn gltf_edited(g: &Gltf, edit: impl FnOnce(&mut serde_json::Value)) -> Vec<u8> {
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        gltf_builder::base64(&g.bin)
    );
    let mut j = g.json(Some(uri));
    edit(&mut j);
    serde_json::to_vec(&j).unwrap()
}

#[test]
fn truncated_glb_names_the_header_or_chunk() {
    let glb = tetra().glb();
    assert!(load_file("whole.glb", &glb).is_ok());
    let t = parse_error("cut.glb", &glb[..glb.len() / 2], "GLB header");
    assert_contains(&t, "truncated");
    let t = parse_error("tiny.glb", &glb[..7], "GLB header");
    assert_contains(&t, "12");
    // The header's length made to match the cut, so that the BIN chunk itself is short.
    let mut cut = glb[..glb.len() - 8].to_vec();
    let n = cut.len() as u32;
    cut[8..12].copy_from_slice(&n.to_le_bytes());
    let t = parse_error("cut-bin.glb", &cut, "GLB chunk 1 (BIN)");
    assert_contains(&t, "truncated");
    // A declared length under the header's own size, and a wrong version.
    let mut bad = glb.clone();
    bad[8..12].copy_from_slice(&4u32.to_le_bytes());
    parse_error("short-length.glb", &bad, "GLB header");
    let mut v1 = glb.clone();
    v1[4..8].copy_from_slice(&1u32.to_le_bytes());
    let t = parse_error("v1.glb", &v1, "GLB header");
    assert_contains(&t, "version 1");
    // The first chunk is not JSON.
    let mut swapped = glb.clone();
    swapped[16..20].copy_from_slice(b"BIN\0");
    parse_error("bin-first.glb", &swapped, "GLB chunk 0");
}

#[test]
fn json_errors_name_the_line() {
    let t = parse_error(
        "broken.gltf",
        b"{\"asset\": {\"version\": \"2.0\"},\n \"meshes\": [\n",
        "JSON",
    );
    assert_contains(&t, "line 3");
    let t = parse_error("no-asset.gltf", b"{\"meshes\": []}", "JSON");
    assert_contains(&t, "asset");
    let t = parse_error(
        "gltf1.gltf",
        b"{\"asset\": {\"version\": \"1.0\"}}",
        "asset",
    );
    assert_contains(&t, "1.0");
}

#[test]
fn buffers_shorter_than_declared_or_missing() {
    let g = tetra();
    let b = gltf_edited(&g, |j| j["buffers"][0]["byteLength"] = json!(4096));
    let t = parse_error("short-buffer.gltf", &b, "buffer 0 (data URI");
    assert_contains(&t, "4096");
    // A GLB whose BIN chunk is shorter than buffer 0 says.
    let mut j = g.json(None);
    j["buffers"][0]["byteLength"] = json!(g.bin.len() + 100);
    let glb = gltf_builder::glb(&serde_json::to_vec(&j).unwrap(), Some(&g.bin));
    let t = parse_error("short-bin.glb", &glb, "buffer 0 (GLB BIN chunk)");
    assert_contains(&t, "shorter");
    // A buffer view past the end of its buffer.
    let b = gltf_edited(&g, |j| j["bufferViews"][1]["byteOffset"] = json!(1000));
    parse_error("view-past.gltf", &b, "bufferView 1");
    // A missing external file: the URI and the path tried.
    let dir = dir().join("missing-bin");
    std::fs::create_dir_all(&dir).unwrap();
    let p = g.write_external(&dir, "m");
    std::fs::remove_file(dir.join("m.bin")).unwrap();
    let e = load(&p).unwrap_err();
    let t = e.to_string();
    assert!(matches!(e, LoadError::Parse { .. }), "{t}");
    assert_contains(&t, "m.gltf");
    assert_contains(&t, "buffer 0 (uri 'm.bin')");
    // An external file shorter than declared, and an undecodable data URI.
    let p = g.write_external(&dir, "s");
    std::fs::write(dir.join("s.bin"), &g.bin[..10]).unwrap();
    let t = load(&p).unwrap_err().to_string();
    assert_contains(&t, "buffer 0 (uri 's.bin')");
    assert_contains(&t, "shorter");
    let b = gltf_edited(&g, |j| {
        j["buffers"][0]["uri"] = json!("data:application/octet-stream;base64,AA*A")
    });
    let t = parse_error("bad-base64.gltf", &b, "buffer 0 (data URI");
    assert_contains(&t, "base64");
    let b = gltf_edited(&g, |j| {
        j["buffers"][0]["uri"] = json!("https://example.com/x.bin")
    });
    parse_error(
        "remote.gltf",
        &b,
        "buffer 0 (uri 'https://example.com/x.bin')",
    );
}

#[test]
fn accessor_offset_stride_and_count_past_the_view() {
    let g = tetra();
    let b = gltf_edited(&g, |j| j["accessors"][0]["byteOffset"] = json!(40));
    let t = parse_error("acc-offset.gltf", &b, "accessor 0");
    assert_contains(&t, "POSITION of mesh 0 primitive 0");
    assert_contains(&t, "past the end of bufferView 0");
    let b = gltf_edited(&g, |j| j["accessors"][1]["count"] = json!(13));
    let t = parse_error("acc-count.gltf", &b, "accessor 1");
    assert_contains(&t, "indices of mesh 0 primitive 0");
    let b = gltf_edited(&g, |j| j["bufferViews"][0]["byteStride"] = json!(8));
    let t = parse_error("stride-small.gltf", &b, "accessor 0");
    assert_contains(&t, "byteStride 8");
    let b = gltf_edited(&g, |j| j["bufferViews"][0]["byteStride"] = json!(256));
    parse_error("stride-big.gltf", &b, "bufferView 0");
    let b = gltf_edited(&g, |j| j["bufferViews"][0]["byteStride"] = json!(16));
    parse_error("stride-past.gltf", &b, "accessor 0");
}

#[test]
fn wrong_component_types() {
    let g = tetra();
    let b = gltf_edited(&g, |j| {
        j["accessors"][0]["componentType"] = json!(UNSIGNED_SHORT)
    });
    let t = parse_error("pos-ushort.gltf", &b, "accessor 0");
    assert_contains(&t, "must be FLOAT VEC3, found UNSIGNED_SHORT VEC3");
    let b = gltf_edited(&g, |j| j["accessors"][0]["type"] = json!("VEC2"));
    parse_error("pos-vec2.gltf", &b, "accessor 0");
    let b = gltf_edited(&g, |j| j["accessors"][1]["componentType"] = json!(FLOAT));
    let t = parse_error("idx-float.gltf", &b, "accessor 1");
    assert_contains(&t, "found FLOAT SCALAR");
    let b = gltf_edited(&g, |j| j["accessors"][1]["componentType"] = json!(1234));
    parse_error("idx-unknown.gltf", &b, "accessor 1");
    let b = gltf_edited(&g, |j| j["accessors"][0]["normalized"] = json!(true));
    parse_error("pos-normalized.gltf", &b, "accessor 0");
    let b = gltf_edited(&g, |j| j["meshes"][0]["primitives"][0]["mode"] = json!(9));
    parse_error("bad-mode.gltf", &b, "mesh 0 primitive 0");
}

#[test]
fn gltf_index_out_of_range_names_the_row() {
    let mut g = Gltf::default();
    let (p, _) = gltf_builder::tetrahedron();
    let pos = g.positions(&p);
    let idx = g.indices(&[0, 1, 2, 0, 3, 7], UNSIGNED_SHORT);
    let m = g.mesh(vec![
        json!({"attributes": {"POSITION": pos}, "indices": idx}),
    ]);
    let n = g.node(json!({ "mesh": m }));
    g.scene = Some(vec![n]);
    let t = parse_error("index-range.gltf", &g.data_uri(), "accessor 1");
    assert_contains(&t, "row 5: index 7 out of range");
    // References to things that do not exist (the `gltf` crate's own validation panics on an
    // out-of-range POSITION accessor: a regression test).
    let g = tetra();
    let b = gltf_edited(&g, |j| {
        j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(9)
    });
    let t = parse_error("position-missing.gltf", &b, "accessor 9");
    assert_contains(&t, "does not exist");
    let b = gltf_edited(&g, |j| j["accessors"][0]["bufferView"] = json!(5));
    parse_error("view-missing.gltf", &b, "accessor 0");
    let b = gltf_edited(&g, |j| j["bufferViews"][0]["buffer"] = json!(3));
    parse_error("buffer-missing.gltf", &b, "bufferView 0");
    let b = gltf_edited(&g, |j| j["nodes"][0]["mesh"] = json!(4));
    parse_error("mesh-missing.gltf", &b, "node 0");
    let b = gltf_edited(&g, |j| j["scene"] = json!(2));
    parse_error("scene-missing.gltf", &b, "scene");
    let b = gltf_edited(&g, |j| j["scenes"][0]["nodes"] = json!([3]));
    parse_error("scene-node-missing.gltf", &b, "scene 0");
    let b = gltf_edited(&g, |j| {
        j["meshes"][0]["primitives"][0]["material"] = json!(2)
    });
    parse_error("material-missing.gltf", &b, "mesh 0 primitive 0");
    let b = gltf_edited(&g, |j| {
        j["meshes"][0]["primitives"][0]["attributes"] = json!({})
    });
    parse_error("no-position.gltf", &b, "mesh 0 primitive 0");
}

#[test]
fn node_cycles_and_shared_children_are_errors() {
    let g = tetra();
    let b = gltf_edited(&g, |j| {
        j["nodes"] = json!([{"mesh": 0, "children": [1]}, {"children": [0]}])
    });
    let t = parse_error("cycle.gltf", &b, "node");
    assert_contains(&t, "cycle");
    let b = gltf_edited(&g, |j| j["nodes"][0]["children"] = json!([0]));
    parse_error("self-child.gltf", &b, "node 0");
    let b = gltf_edited(&g, |j| {
        j["nodes"] = json!([{"mesh": 0}, {"children": [0]}, {"children": [0]}]);
        j["scenes"][0]["nodes"] = json!([1, 2]);
    });
    let t = parse_error("two-parents.gltf", &b, "node 0");
    assert_contains(&t, "two parents");
    let b = gltf_edited(&g, |j| {
        j["nodes"][0]["rotation"] = json!([0.0, 0.0, 0.0, 0.0])
    });
    parse_error("zero-rotation.gltf", &b, "node 0");
}

#[test]
fn huge_gltf_counts_fail_fast_without_allocating() {
    let g = tetra();
    let start = std::time::Instant::now();
    for (name, count) in [
        ("huge-count.gltf", json!(1u64 << 62)),
        ("max-count.gltf", json!(u64::MAX)),
        ("big-count.gltf", json!(4_000_000_000u64)),
    ] {
        let b = gltf_edited(&g, |j| j["accessors"][0]["count"] = count);
        parse_error(name, &b, "accessor 0");
        let b = gltf_edited(&g, |j| j["accessors"][1]["count"] = json!(4_000_000_000u64));
        parse_error(&format!("idx-{name}"), &b, "accessor 1");
    }
    // A sparse accessor without a buffer view claiming billions of zeros.
    let b = gltf_edited(&g, |j| {
        j["accessors"][0] = json!({"componentType": FLOAT, "count": 3_000_000_000u64,
            "type": "VEC3", "sparse": {"count": 1,
            "indices": {"bufferView": 1, "componentType": UNSIGNED_SHORT},
            "values": {"bufferView": 0}}});
    });
    parse_error("huge-sparse.gltf", &b, "accessor 0");
    // A huge byteLength for a data URI.
    let b = gltf_edited(&g, |j| j["buffers"][0]["byteLength"] = json!(u64::MAX));
    parse_error("huge-buffer.gltf", &b, "buffer 0");
    assert!(start.elapsed().as_secs_f64() < 2.0, "{:?}", start.elapsed());
}

#[test]
fn compressed_gltf_names_the_extension() {
    let g = tetra();
    for ext in ["KHR_draco_mesh_compression", "EXT_meshopt_compression"] {
        let b = gltf_edited(&g, |j| {
            j["extensionsUsed"] = json!([ext]);
            j["extensionsRequired"] = json!([ext]);
        });
        let t = parse_error(&format!("required-{ext}.gltf"), &b, "extensionsRequired");
        assert_contains(&t, ext);
    }
    let b = gltf_edited(&g, |j| {
        j["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
        j["meshes"][0]["primitives"][0]["extensions"] =
            json!({"KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": 0}}});
    });
    let t = parse_error("draco-primitive.gltf", &b, "mesh 0 primitive 0");
    assert_contains(&t, "KHR_draco_mesh_compression");
    let b = gltf_edited(&g, |j| {
        j["extensionsUsed"] = json!(["EXT_meshopt_compression"]);
        j["bufferViews"][0]["extensions"] = json!({"EXT_meshopt_compression": {"buffer": 0,
            "byteLength": 48, "byteStride": 12, "count": 4, "mode": "ATTRIBUTES"}});
    });
    let t = parse_error("meshopt-view.gltf", &b, "bufferView 0");
    assert_contains(&t, "EXT_meshopt_compression");
}

#[test]
fn gltf_nan_and_infinite_coordinates_name_the_accessor_and_row() {
    for (name, bad) in [("nan.gltf", f32::NAN), ("inf.gltf", f32::INFINITY)] {
        let mut g = tetra();
        // Vertex 2's y coordinate.
        let at = 2 * 12 + 4;
        g.bin[at..at + 4].copy_from_slice(&bad.to_le_bytes());
        let t = parse_error(name, &g.data_uri(), "accessor 0");
        assert_contains(&t, "row 2");
        assert_contains(&t, "non-finite");
    }
    // Finite positions that a node's scale sends to infinity.
    let g = tetra_file(json!({"scale": [1e38, 1.0, 1.0], "translation": [3e38, 0.0, 0.0]}));
    let t = parse_error("overflow.gltf", &g.data_uri(), "node 0");
    assert_contains(&t, "not finite");
}

#[test]
fn gltf_without_triangles_is_a_no_faces_error() {
    let g = tetra();
    let b = gltf_edited(&g, |j| j["meshes"][0]["primitives"][0]["mode"] = json!(0));
    match load_file("points.gltf", &b) {
        Err(e @ LoadError::NoFaces { .. }) => assert_contains(&e.to_string(), "points.gltf"),
        other => panic!("expected NoFaces, got {other:?}"),
    }
}

/// A strip of `n` triangles over `n + 2` vertices (binary PLY, 13-byte face records): enough
/// faces for the parallel decoding of the binary reader.
fn strip(n: usize) -> Mesh {
    let positions = (0..n + 2)
        .map(|i| Vec3::new((i / 2) as f32, (i % 2) as f32, 0.0))
        .collect();
    let faces = (0..n as u32)
        .map(|i| {
            if i % 2 == 0 {
                [i, i + 1, i + 2]
            } else {
                [i + 1, i, i + 2]
            }
        })
        .collect();
    Mesh {
        positions,
        faces,
        normals: None,
        groups: None,
    }
}

#[test]
fn big_binary_ply_errors_name_the_face_as_the_serial_reader_does() {
    let n = 100_000;
    let mesh = strip(n);
    let full = write_ply(&mesh);
    // Read whole and in parallel: the same mesh back.
    assert_eq!(load_file("strip.ply", &full).unwrap(), mesh);
    let faces_at = full.len() - 13 * n;
    // A bad index far into the faces, a truncated last face, a quad in the middle (which
    // shifts every record after it).
    let mut bad = full.clone();
    let f = 77_777;
    bad[faces_at + 13 * f + 5..faces_at + 13 * f + 9]
        .copy_from_slice(&(n as u32 + 9).to_le_bytes());
    let t = parse_error("strip-bad-index.ply", &bad, &format!("face {f}"));
    assert_contains(&t, "out of range");
    parse_error(
        "strip-truncated.ply",
        &full[..full.len() - 3],
        &format!("face {}", n - 1),
    );
    let mut quad = full[..faces_at + 13 * 50_000].to_vec();
    quad.extend_from_slice(&[4]);
    for v in [0u32, 1, 3, 2] {
        quad.extend_from_slice(&v.to_le_bytes());
    }
    quad.extend_from_slice(&full[faces_at + 13 * 50_001..]);
    // The quad makes two triangles, and the parallel lane gives way to the serial loop.
    let m = load_file("strip-quad.ply", &quad).unwrap();
    assert_eq!(m.faces.len(), n + 1);
    assert_eq!(m.faces[50_000..50_002], [[0, 1, 3], [0, 3, 2]]);
    assert_eq!(m.faces[50_002..], mesh.faces[50_001..]);
    parse_error(
        "strip-quad-truncated.ply",
        &quad[..quad.len() - 3],
        &format!("face {}", n - 1),
    );
    assert_eq!(m.faces[..50_000], mesh.faces[..50_000]);
}
