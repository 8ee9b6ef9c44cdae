//! Small hand-written files of every format with known contents, and the PLY writer's round
//! trip.

use glam::Vec3;
use linedraw_core::Mesh;
use linedraw_core::io::{Format, load, load_bytes, write_ply};
use std::path::{Path, PathBuf};

fn parse(bytes: &[u8], format: Format) -> Mesh {
    load_bytes(bytes, format, Path::new("test")).unwrap_or_else(|e| panic!("{e}"))
}

fn v(x: f32, y: f32, z: f32) -> Vec3 {
    Vec3::new(x, y, z)
}

/// A fresh temporary directory for one test.
fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("linedraw-io-formats-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

// ---------------------------------------------------------------------------------------------
// PLY

/// The mesh every PLY variant below encodes: 5 vertices, a quad and a triangle.
fn ply_expected() -> Mesh {
    Mesh {
        positions: vec![
            v(0.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(1.0, 1.0, 0.0),
            v(0.0, 1.0, 0.0),
            v(0.5, 0.5, 1.25),
        ],
        // The quad 0 1 2 3 fan-triangulated in place, then the triangle.
        faces: vec![[0, 1, 2], [0, 2, 3], [3, 2, 4]],
        normals: Some(vec![
            v(0.0, 0.0, -1.0),
            v(0.0, 0.0, -1.0),
            v(0.0, 0.0, -1.0),
            v(0.0, 0.0, -1.0),
            v(0.0, 1.0, 0.0),
        ]),
        groups: None,
    }
}

/// An ASCII PLY of `ply_expected` with extra vertex properties (a scalar and a list), an extra
/// element between vertices and faces, extra face properties, comments and `obj_info`.
const PLY_ASCII: &str = "ply
format ascii 1.0
comment hand written
obj_info made for tests
element vertex 5
property double x
property int confidence
property float y
property list uchar short extra
property float z
property float nx
property float ny
property float nz
element material 2
property uchar red
property list uint8 float32 coefficients
element face 2
property uchar flags
property list uint16 uint32 vertex_index
property float quality
end_header
0 5 0 2 7 8 0 0 0 -1
1 5 0 0 0 0 0 -1
1 -5 1 1 9 0 0 0 -1
0 5 1 0 0 0 0 -1
0.5 5 0.5 3 1 2 3 1.25 0 1 0
255 3 0.1 0.2 0.3
0 0
1 4 0 1 2 3 0.5
7 3 3 2 4 -2
";

#[test]
fn ascii_ply_with_extra_properties_and_elements() {
    let m = parse(PLY_ASCII.as_bytes(), Format::Ply);
    assert_eq!(m, ply_expected());
}

#[test]
fn ascii_ply_with_crlf_line_ends() {
    let text = PLY_ASCII.replace('\n', "\r\n");
    assert_eq!(parse(text.as_bytes(), Format::Ply), ply_expected());
}

/// Writes `ply_expected` in a binary PLY of the given byte order with mixed property types,
/// extra properties (scalar and list) and an extra element.
fn ply_binary(big_endian: bool) -> Vec<u8> {
    let fmt = if big_endian {
        "binary_big_endian"
    } else {
        "binary_little_endian"
    };
    let header = format!(
        "ply\nformat {fmt} 1.0\ncomment mixed types\n\
         element vertex 5\nproperty float64 x\nproperty uchar red\nproperty float y\n\
         property list uchar int extra\nproperty double z\n\
         property float nx\nproperty float ny\nproperty float nz\n\
         element edge 2\nproperty int vertex1\nproperty list int short more\nproperty int vertex2\n\
         element face 2\nproperty char flags\nproperty list ushort int vertex_indices\n\
         property list uchar double texcoord\n\
         end_header\n"
    );
    let mut b = header.into_bytes();
    macro_rules! put {
        ($v:expr) => {
            if big_endian {
                b.extend_from_slice(&$v.to_be_bytes())
            } else {
                b.extend_from_slice(&$v.to_le_bytes())
            }
        };
    }
    let m = ply_expected();
    let normals = m.normals.clone().unwrap();
    for (i, (p, n)) in m.positions.iter().zip(&normals).enumerate() {
        put!(p.x as f64);
        put!(200u8);
        put!(p.y);
        put!(i as u8); // list length i
        for k in 0..i {
            put!(k as i32 * 1000);
        }
        put!(p.z as f64);
        put!(n.x);
        put!(n.y);
        put!(n.z);
    }
    for e in 0..2i32 {
        put!(e);
        put!(3i32);
        for k in 0..3i16 {
            put!(k);
        }
        put!(e + 1);
    }
    // Face 0: the quad; face 1: the triangle. Each with 2 texcoords.
    for (flags, corners) in [(1i8, &[0i32, 1, 2, 3][..]), (-1, &[3, 2, 4])] {
        put!(flags);
        put!(corners.len() as u16);
        for &c in corners {
            put!(c);
        }
        put!(2u8);
        put!(0.25f64);
        put!(0.75f64);
    }
    b
}

#[test]
fn binary_little_and_big_endian_ply_with_mixed_types() {
    let le = parse(&ply_binary(false), Format::Ply);
    let be = parse(&ply_binary(true), Format::Ply);
    assert_eq!(le, ply_expected());
    assert_eq!(be, ply_expected());
    // And the ASCII file with the same contents agrees.
    assert_eq!(parse(PLY_ASCII.as_bytes(), Format::Ply).faces, le.faces);
}

#[test]
fn binary_ply_common_layout_and_polygons() {
    // float xyz; uchar/int faces (the fast paths), with a pentagon and a degenerate triangle.
    let pos = [
        [0.0f32, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.5, 1.0, 0.0],
        [0.5, 2.0, 0.0],
        [-0.5, 1.0, 0.0],
    ];
    for (fmt, be) in [("binary_little_endian", false), ("binary_big_endian", true)] {
        for index_type in ["int", "uint"] {
            let mut b = format!(
                "ply\nformat {fmt} 1.0\nelement vertex 5\nproperty float x\n\
                 property float y\nproperty float z\nelement face 2\n\
                 property list uchar {index_type} vertex_indices\nend_header\n"
            )
            .into_bytes();
            let mut put = |bytes: [u8; 4]| {
                if be {
                    b.extend(bytes.iter().rev());
                } else {
                    b.extend(bytes);
                }
            };
            for p in pos {
                for c in p {
                    put(c.to_le_bytes());
                }
            }
            let mut faces = Vec::new();
            faces.push(5u8);
            for i in [0i32, 1, 2, 3, 4] {
                faces.extend(if be { i.to_be_bytes() } else { i.to_le_bytes() });
            }
            faces.push(3);
            for i in [4i32, 4, 0] {
                faces.extend(if be { i.to_be_bytes() } else { i.to_le_bytes() });
            }
            b.extend(faces);
            let m = parse(&b, Format::Ply);
            assert_eq!(m.positions, pos.map(Vec3::from_array).to_vec(), "{fmt}");
            // Fan-triangulated in place; the degenerate triangle is kept as it is.
            assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4], [4, 4, 0]]);
            assert_eq!(m.normals, None);
        }
    }
}

#[test]
fn tristrips_unroll_with_alternating_winding() {
    let text = "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n\
        property float z\nelement tristrips 1\nproperty list int int vertex_indices\nend_header\n\
        0 0 0\n0 1 0\n1 0 0\n1 1 0\n2 0 0\n5 5 5\n6 6 6\n7 7 7\n\
        10 0 1 2 3 4 -1 5 6 7 -1\n";
    let m = parse(text.as_bytes(), Format::Ply);
    // 0 1 2 -> (0,1,2); 3 -> (2,1,3); 4 -> (2,3,4); -1 resets; 5 6 7 -> (5,6,7).
    assert_eq!(m.faces, vec![[0, 1, 2], [2, 1, 3], [2, 3, 4], [5, 6, 7]]);
    // The strip's triangles all wind the same way.
    let normal = |f: [u32; 3]| {
        let [a, b, c] = f.map(|i| m.positions[i as usize]);
        (b - a).cross(c - a).z.signum()
    };
    assert_eq!(normal(m.faces[0]), normal(m.faces[1]));
    assert_eq!(normal(m.faces[1]), normal(m.faces[2]));
}

#[test]
fn faces_and_tristrips_together_in_file_order() {
    let text = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
        property float z\nelement face 1\nproperty list uchar int vertex_indices\n\
        element tristrips 1\nproperty list int int vertex_indices\nend_header\n\
        0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n4 0 1 2 3\n";
    let m = parse(text.as_bytes(), Format::Ply);
    assert_eq!(m.faces, vec![[0, 1, 2], [0, 1, 2], [2, 1, 3]]);
}

// ---------------------------------------------------------------------------------------------
// OBJ

#[test]
fn obj_with_negative_indices_texture_and_normal_forms() {
    let text = "# comment\nmtllib x.mtl\no thing\ng group\ns 1\nusemtl red\n\
        v 0 0 0\nv 1 0 0 1.0\nv 1 1 0 0.5 0.5 0.5\nv 0 1 0\n\
        vt 0 0\nvt 1 0\nvn 0 0 1\n\
        f 1/1/1 2/2/1 3/1/1 4/2/1\n\
        f -4//1 -2//1 -1//1 # trailing comment\n\
        l 1 2\n\
        v 0.5 0.5 \\\n  2\n\
        f 5/1 -3/2 \\\n -2/1\r\n\
        f 1 2 5\n";
    let m = parse(text.as_bytes(), Format::Obj);
    assert_eq!(
        m.positions,
        vec![
            v(0.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(1.0, 1.0, 0.0),
            v(0.0, 1.0, 0.0),
            v(0.5, 0.5, 2.0)
        ]
    );
    assert_eq!(
        m.faces,
        vec![[0, 1, 2], [0, 2, 3], [0, 2, 3], [4, 2, 3], [0, 1, 4]]
    );
}

// ---------------------------------------------------------------------------------------------
// OFF

#[test]
fn off_with_comments_colours_and_polygons() {
    let text = "OFF # the header\n# a comment line\n\n4 2 5\n\
        0 0 0\n1 0 0 # a vertex comment\n1 1 0\n\n0 1 0\n\
        4 0 1 2 3 255 0 0\n3 3 2 0\n";
    let m = parse(text.as_bytes(), Format::Off);
    assert_eq!(
        m.positions,
        vec![
            v(0.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(1.0, 1.0, 0.0),
            v(0.0, 1.0, 0.0)
        ]
    );
    assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3], [3, 2, 0]]);
    assert_eq!(m.normals, None);
}

#[test]
fn noff_and_coff_variants() {
    let noff = "NOFF 3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 1 0\n3 0 1 2\n";
    let m = parse(noff.as_bytes(), Format::Off);
    assert_eq!(
        m.normals,
        Some(vec![v(0.0, 0.0, 1.0), v(0.0, 0.0, 1.0), v(0.0, 1.0, 0.0)])
    );
    let coff = "COFF\n3 1 0\n0 0 0 1 0 0 1\n1 0 0 0 1 0 1\n0 1 0 0 0 1 1\n3 0 1 2 0.5 0.5 0.5 1\n";
    let m = parse(coff.as_bytes(), Format::Off);
    assert_eq!(m.positions[1], v(1.0, 0.0, 0.0));
    assert_eq!(m.faces, vec![[0, 1, 2]]);
}

// ---------------------------------------------------------------------------------------------
// STL

const STL_ASCII: &str = "solid quad\n\
  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 0 0\n      vertex 1 1 0\n    endloop\n  endfacet\n\
  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 1 -0\n      vertex 0 1 0\n    endloop\n  endfacet\n\
endsolid quad\n";

fn stl_binary(header_starts_with_solid: bool) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    if header_starts_with_solid {
        b[..11].copy_from_slice(b"solid quad ");
    }
    b.extend_from_slice(&2u32.to_le_bytes());
    let tris = [
        [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
        [[-0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, -0.0]],
    ];
    for t in tris {
        for c in [0.0f32, 0.0, 1.0] {
            b.extend_from_slice(&c.to_le_bytes());
        }
        for p in t {
            for c in p {
                b.extend_from_slice(&c.to_le_bytes());
            }
        }
        b.extend_from_slice(&[0, 0]);
    }
    b
}

#[test]
fn stl_quad_welds_to_four_vertices() {
    let want_pos = vec![
        v(0.0, 0.0, 0.0),
        v(1.0, 0.0, 0.0),
        v(1.0, 1.0, 0.0),
        v(0.0, 1.0, 0.0),
    ];
    let want_faces = vec![[0, 1, 2], [0, 2, 3]];
    let a = parse(STL_ASCII.as_bytes(), Format::Stl);
    assert_eq!(
        (a.positions.clone(), a.faces.clone()),
        (want_pos.clone(), want_faces.clone())
    );
    for solid in [false, true] {
        let b = parse(&stl_binary(solid), Format::Stl);
        assert_eq!(
            b.positions, want_pos,
            "binary, header starts with solid: {solid}"
        );
        assert_eq!(b.faces, want_faces);
        // -0.0 is welded with 0.0; the first appearance's bits are kept.
        assert_eq!(b.positions[0].x.to_bits(), 0);
        assert_eq!(b.positions[3].z.to_bits(), (-0.0f32).to_bits());
    }
}

#[test]
fn stl_with_several_solids_and_no_final_newline() {
    let two = format!(
        "{}{}",
        STL_ASCII,
        STL_ASCII.replace("quad", "again").trim_end()
    );
    let m = parse(two.as_bytes(), Format::Stl);
    assert_eq!(m.positions.len(), 4);
    assert_eq!(m.faces.len(), 4);
    assert_eq!(m.faces[2..], m.faces[..2]);
}

// ---------------------------------------------------------------------------------------------
// Format selection

#[test]
fn format_from_extension_is_case_insensitive() {
    assert_eq!(Format::from_path(Path::new("a/b.PLY")), Some(Format::Ply));
    assert_eq!(Format::from_path(Path::new("b.Obj")), Some(Format::Obj));
    assert_eq!(Format::from_path(Path::new("b.off")), Some(Format::Off));
    assert_eq!(Format::from_path(Path::new("b.sTl")), Some(Format::Stl));
    assert_eq!(Format::from_path(Path::new("b.txt")), None);
    assert_eq!(Format::from_path(Path::new("ply")), None);
}

#[test]
fn unknown_extension_is_detected_by_content() {
    let dir = temp_dir("detect");
    let cases: Vec<(&str, Vec<u8>, usize)> = vec![
        ("a.mesh", PLY_ASCII.as_bytes().to_vec(), 3),
        ("b.mesh", ply_binary(true), 3),
        (
            "c",
            b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n".to_vec(),
            1,
        ),
        (
            "d.txt",
            b"# obj\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec(),
            1,
        ),
        ("e.dat", STL_ASCII.as_bytes().to_vec(), 2),
        ("f.bin", stl_binary(true), 2),
        ("g.bin", stl_binary(false), 2),
    ];
    for (name, bytes, faces) in cases {
        let p = dir.join(name);
        std::fs::write(&p, &bytes).unwrap();
        let m = load(&p).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(m.face_count(), faces, "{name}");
    }
    assert_eq!(Format::detect(&stl_binary(true)), Some(Format::Stl));
    assert_eq!(
        Format::detect(b"ply\r\nformat ascii 1.0\r\n"),
        Some(Format::Ply)
    );
    assert_eq!(Format::detect(b"# x\nCOFF\n"), Some(Format::Off));
    assert_eq!(Format::detect(b"hello world\n"), None);
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---------------------------------------------------------------------------------------------
// write_ply

#[test]
fn write_ply_round_trips_exactly() {
    let mut m = ply_expected();
    m.positions[1] = v(-0.0, f32::MIN_POSITIVE, 1e-40); // signed zero and a subnormal survive
    let back = parse(&write_ply(&m), Format::Ply);
    assert_eq!(back, m);
    assert_eq!(back.positions[1].x.to_bits(), (-0.0f32).to_bits());
    let bytes = write_ply(&m);
    assert!(bytes.starts_with(b"ply\nformat binary_little_endian 1.0\n"));

    m.normals = None;
    let back = parse(&write_ply(&m), Format::Ply);
    assert_eq!(back, m);

    // Through a file as well.
    let dir = temp_dir("roundtrip");
    let p = dir.join("m.ply");
    std::fs::write(&p, write_ply(&m)).unwrap();
    assert_eq!(load(&p).unwrap(), m);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn streamed_ply_round_trips_across_blocks_and_a_failed_write_leaves_nothing() {
    use linedraw_core::io::write_ply_to;
    use linedraw_core::output::write_atomic_with;
    // More vertices and faces than one block of the stream (4096), with normals and groups,
    // so that each block's values come from their own rows.
    let n = 10_000u32;
    let positions: Vec<_> = (0..n)
        .map(|i| v(i as f32, -(i as f32), 0.5 * i as f32))
        .collect();
    let faces: Vec<[u32; 3]> = (0..n - 2).map(|i| [i, i + 1, (i * 7 + 2) % n]).collect();
    let mut m = linedraw_core::Mesh::new(positions, faces);
    m.normals = Some((0..n).map(|i| v(0.0, (i % 2) as f32, 1.0)).collect());
    m.groups = Some((0..n - 2).map(|i| i / 1000).collect());
    let dir = temp_dir("streamed");
    let p = dir.join("m.ply");
    write_atomic_with(&p, |w| write_ply_to(&m, w)).unwrap();
    assert_eq!(std::fs::read(&p).unwrap(), write_ply(&m));
    assert_eq!(load(&p).unwrap(), m);
    // A writer that fails part way: an error, the target and no temporary left behind.
    let q = dir.join("failed.ply");
    let e = write_atomic_with(&q, |w| {
        write_ply_to(&m, w)?;
        Err(std::io::Error::other("disk full"))
    })
    .unwrap_err();
    assert!(e.to_string().contains("failed.ply"), "{e}");
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names, ["m.ply"]);
    // Streamed into a writer that takes a few bytes at a time: the same bytes.
    struct Trickle(Vec<u8>);
    impl std::io::Write for Trickle {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            let k = b.len().min(7);
            self.0.extend_from_slice(&b[..k]);
            Ok(k)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let mut t = Trickle(Vec::new());
    write_ply_to(&m, &mut t).unwrap();
    assert_eq!(t.0, write_ply(&m));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn write_ply_round_trips_a_shared_model() {
    let Some(p) = linedraw_models::model_path("originals/stanford-bunny.ply") else {
        return;
    };
    let m = load(&p).unwrap();
    let bytes = write_ply(&m);
    assert_eq!(parse(&bytes, Format::Ply), m);
}

// ---------------------------------------------------------------------------------------------
// How files are read: mapped from `FileBytes::MAP_FROM` bytes, read below.

/// A binary PLY of a strip of `n` triangles over `n + 2` vertices (distinct positions).
fn strip(n: u32) -> Mesh {
    let positions = (0..n + 2)
        .map(|i| v(i as f32 * 0.5, (i % 2) as f32, (i % 7) as f32 * 0.25))
        .collect();
    let faces = (0..n).map(|i| [i, i + 1, i + 2]).collect();
    Mesh::new(positions, faces)
}

#[test]
fn mapped_and_read_files_give_the_bytes_and_meshes_of_the_file() {
    use linedraw_core::io::FileBytes;
    let dir = temp_dir("mapped");
    // 100k triangles: about 2.4 MB, mapped; 1k: 24 kB, read.
    for (n, mapped) in [(100_000, true), (1_000, false)] {
        let mesh = strip(n);
        let path = dir.join(format!("strip-{n}.ply"));
        std::fs::write(&path, write_ply(&mesh)).unwrap();
        let on_disk = std::fs::read(&path).unwrap();
        assert_eq!(on_disk.len() as u64 >= FileBytes::MAP_FROM, mapped);
        let bytes = FileBytes::open(&path).unwrap();
        assert_eq!(matches!(bytes, FileBytes::Mapped(_)), mapped, "{n}");
        assert_eq!(&*bytes, &on_disk[..]);
        drop(bytes);
        let loaded = load(&path).unwrap();
        assert_eq!(loaded.positions, mesh.positions);
        assert_eq!(loaded.faces, mesh.faces);
        // The input is left as it was.
        assert_eq!(std::fs::read(&path).unwrap(), on_disk);
    }
    // A directory and a missing file are errors naming the path, not a map.
    for bad in [dir.clone(), dir.join("missing.ply")] {
        assert!(FileBytes::open(&bad).is_err());
        let e = load(&bad).unwrap_err().to_string();
        assert!(e.contains(&*bad.to_string_lossy()), "{e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
