//! The `.npz` of a view read back by an independent reader: python3's standard `zipfile` and a
//! hand parse of each `.npy` header, with the values compared to the segments written.
//! Skipped without python3 unless `LINEDRAW_REQUIRE_PYTHON=1`.

use glam::{Mat4, Vec3};
use linedraw_batch::npz::{crc32, lines_npz};
use linedraw_core::{LineType, NO_EDGE, Segment};
use std::process::Command;

const READER: &str = r#"
import json, struct, sys, zipfile
z = zipfile.ZipFile(sys.argv[1])
assert z.testzip() is None, "CRC mismatch"
out = {"names": z.namelist()}
for name in z.namelist():
    b = z.read(name)
    assert b[:6] == b"\x93NUMPY" and b[6:8] == b"\x01\x00", name
    hlen = struct.unpack("<H", b[8:10])[0]
    assert (10 + hlen) % 64 == 0, name
    h = eval(b[10:10 + hlen].decode("latin1"))
    assert h["fortran_order"] is False
    shape = list(h["shape"])
    n = 1
    for s in shape:
        n *= s
    body = b[10 + hlen:]
    d = h["descr"]
    if d.startswith("<U"):
        w = int(d[2:])
        vals = [body[4 * w * i: 4 * w * (i + 1)].decode("utf-32-le").rstrip("\0") for i in range(n)]
    else:
        code = {"|u1": "B", "<u4": "I", "<i8": "q", "<f4": "f"}[d]
        assert len(body) == n * struct.calcsize(code), name
        vals = list(struct.unpack("<%d%s" % (n, code), body))
    out[name] = {"descr": d, "shape": shape, "values": vals}
print(json.dumps(out))
"#;

fn python() -> Option<&'static str> {
    let ok = Command::new("python3")
        .arg("-c")
        .arg("pass")
        .status()
        .is_ok_and(|s| s.success());
    if !ok && std::env::var("LINEDRAW_REQUIRE_PYTHON").as_deref() == Ok("1") {
        panic!("python3 is needed (LINEDRAW_REQUIRE_PYTHON=1)");
    }
    ok.then_some("python3")
}

#[test]
fn npz_reads_back_in_python() {
    assert_eq!(
        crc32(b"The quick brown fox jumps over the lazy dog"),
        0x414f_a339
    );
    let Some(py) = python() else {
        eprintln!("skipping: no python3");
        return;
    };
    let segs = vec![
        Segment {
            kind: LineType::Suggestive,
            face: 7,
            p: [Vec3::new(0.5, -1.25, 3.0), Vec3::new(1e-3, 2.0, -0.75)],
            edge: [12, NO_EDGE],
            alpha: [0.25, 1.0],
        },
        Segment {
            kind: LineType::Intersection,
            face: 4_000_000_000,
            p: [Vec3::ZERO, Vec3::ONE],
            edge: [NO_EDGE, 3],
            alpha: [1.0, 0.5],
        },
    ];
    let view = Mat4::look_at_rh(Vec3::new(0.0, 1.0, 5.0), Vec3::ZERO, Vec3::Y);
    let proj = Mat4::perspective_rh_gl(0.7, 1.6, 0.5, 9.0);
    let bytes = lines_npz(&segs, &view, &proj, (640, 400)).unwrap();
    assert_eq!(
        lines_npz(&segs, &view, &proj, (640, 400)).unwrap(),
        bytes,
        "deterministic"
    );
    let path = std::env::temp_dir().join(format!("linedraw-npz-{}.npz", std::process::id()));
    std::fs::write(&path, &bytes).unwrap();
    let o = Command::new(py)
        .arg("-c")
        .arg(READER)
        .arg(&path)
        .output()
        .unwrap();
    std::fs::remove_file(&path).unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let names: Vec<&str> = v["names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "type.npy",
            "type_names.npy",
            "p0.npy",
            "p1.npy",
            "alpha.npy",
            "face.npy",
            "edge.npy",
            "view_matrix.npy",
            "projection_matrix.npy",
            "image_size.npy"
        ]
    );
    let arr = |n: &str| -> (Vec<u64>, Vec<f64>) {
        let a = &v[format!("{n}.npy")];
        let shape = a["shape"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_u64().unwrap())
            .collect();
        let vals = a["values"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        (shape, vals)
    };
    assert_eq!(arr("type"), (vec![2], vec![1.0, 17.0]));
    assert_eq!(
        arr("p0"),
        (vec![2, 3], vec![0.5, -1.25, 3.0, 0.0, 0.0, 0.0])
    );
    let (s, p1) = arr("p1");
    assert_eq!(s, [2, 3]);
    assert_eq!(p1[0] as f32, 1e-3);
    assert_eq!(arr("alpha"), (vec![2, 2], vec![0.25, 1.0, 1.0, 0.5]));
    assert_eq!(arr("face"), (vec![2], vec![7.0, 4e9]));
    assert_eq!(arr("edge"), (vec![2, 2], vec![12.0, -1.0, -1.0, 3.0]));
    assert_eq!(arr("image_size"), (vec![2], vec![640.0, 400.0]));
    let (s, m) = arr("view_matrix");
    assert_eq!(s, [4, 4]);
    // Row-major: row 2, column 3 is the translation's z.
    assert_eq!(m[2 * 4 + 3] as f32, view.row(2).w);
    let (_, pm) = arr("projection_matrix");
    assert_eq!(pm[3 * 4 + 2] as f32, -1.0, "OpenGL perspective: w = -z");
    let names = &v["type_names.npy"];
    assert_eq!(names["shape"][0].as_u64(), Some(LineType::COUNT as u64));
    assert_eq!(names["values"][1].as_str(), Some("sc"));
    assert_eq!(
        names["values"][17].as_str(),
        Some(LineType::Intersection.short_name())
    );
}
