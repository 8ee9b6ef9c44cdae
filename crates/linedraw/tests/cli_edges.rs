//! The edge and global line types on the command line: `crease`, `material`, `isect`, `sil`
//! in `--lines` of `lines` and `render`, and `--crease-angle`.

mod common;
use common::{linedraw, stdout, tmpdir};

/// OBJ text of an axis-aligned cube [0, s]³ shifted by `o`, with vertex numbers from `base`
/// (1-based), under material `mtl`.
fn cube_obj(o: [f32; 3], s: f32, base: usize, mtl: &str) -> String {
    let mut t = String::new();
    for k in 0..8 {
        let (x, y, z) = ((k & 1) as f32, ((k >> 1) & 1) as f32, ((k >> 2) & 1) as f32);
        t += &format!("v {} {} {}\n", o[0] + s * x, o[1] + s * y, o[2] + s * z);
    }
    t += &format!("usemtl {mtl}\n");
    // Corners numbered x + 2y + 4z; quads counter-clockwise from outside.
    for q in [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ] {
        let q = q.map(|i| i + base);
        t += &format!("f {} {} {} {}\n", q[0], q[1], q[2], q[3]);
    }
    t
}

/// Counts the TSV rows of each type.
fn count(tsv: &str, kind: &str) -> usize {
    tsv.lines()
        .filter(|l| l.split('\t').next() == Some(kind))
        .count()
}

#[test]
fn each_new_name_prints_its_lines() {
    let d = tmpdir("names");
    // Two unit cubes in different materials overlapping by half in every axis.
    let two = d.join("two.obj");
    let text = cube_obj([0.0; 3], 1.0, 1, "a") + &cube_obj([0.5, 0.4, 0.3], 1.0, 9, "b");
    std::fs::write(&two, text).unwrap();
    let two = two.to_str().unwrap();
    let eye = ["--eye", "3.1,2.3,4.2"];
    let run = |l: &str, extra: &[&str]| {
        let mut a = vec!["lines", two, "--lines", l];
        a.extend_from_slice(&eye);
        a.extend_from_slice(extra);
        stdout(&linedraw(&a))
    };
    // 12 crease edges a cube (the diagonals of its faces are flat).
    let t = run("crease", &[]);
    assert_eq!(count(&t, "crease"), 24, "{t}");
    assert!(
        t.lines()
            .filter(|l| !l.starts_with('#'))
            .all(|l| l.starts_with("crease\t"))
    );
    // Above 90° no edge is a crease; the long name works too.
    assert_eq!(
        count(&run("crease", &["--crease-angle", "95"]), "crease"),
        0
    );
    assert_eq!(
        count(&run("crease", &["--crease-angle", "89"]), "crease"),
        24
    );
    // The cubes are separate components of different materials: no edge joins the two.
    assert_eq!(count(&run("material", &[]), "material"), 0);
    // They pierce each other: the intersection is a closed polygon of segments on both.
    let t = run("isect", &[]);
    let n = count(&t, "isect");
    assert!(n >= 6, "{n} intersection segments");
    let t = run("intersection", &[]);
    assert_eq!(count(&t, "isect"), n);
    // Silhouette: a single sphere's is all of its contour.
    let sphere = stdout(&linedraw(&["lines", "builtin:sphere", "--lines", "c,sil"]));
    let (c, s) = (count(&sphere, "c"), count(&sphere, "sil"));
    assert!(c > 100 && s == c, "{c} contour, {s} silhouette");
    let only = stdout(&linedraw(&["lines", "builtin:sphere", "--lines", "sil"]));
    assert_eq!((count(&only, "sil"), count(&only, "c")), (s, 0));
}

#[test]
fn material_boundaries_from_an_obj_with_two_materials() {
    let d = tmpdir("mtl");
    let p = d.join("strip.obj");
    std::fs::write(
        &p,
        "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 1 1 0\nv 2 1 0\n\
         usemtl red\nf 1 2 5 4\nusemtl blue\nf 2 3 6 5\n",
    )
    .unwrap();
    let t = stdout(&linedraw(&[
        "lines",
        p.to_str().unwrap(),
        "--lines",
        "material",
        "--eye",
        "1,0.5,4",
    ]));
    let rows: Vec<&str> = t.lines().filter(|l| l.starts_with("material\t")).collect();
    assert_eq!(rows.len(), 1, "{t}");
    let v: Vec<f32> = rows[0]
        .split('\t')
        .skip(1)
        .map(|x| x.parse().unwrap())
        .collect();
    // From (1, 0, 0) to (1, 1, 0), either way round.
    let ends = [[v[0], v[1], v[2]], [v[3], v[4], v[5]]];
    assert!(
        ends.contains(&[1.0, 0.0, 0.0]) && ends.contains(&[1.0, 1.0, 0.0]),
        "{ends:?}"
    );
    // `info` counts the groups and the edges between them.
    let info = stdout(&linedraw(&[
        "info",
        p.to_str().unwrap(),
        "--format",
        "json",
    ]));
    let doc: serde_json::Value = serde_json::from_str(&info).unwrap();
    assert_eq!(doc["face_groups"], 2);
    assert_eq!(doc["material_edges"], 1);
}

#[test]
fn render_draws_the_new_types_in_every_format() {
    let d = tmpdir("render");
    let two = d.join("two.obj");
    let text = cube_obj([0.0; 3], 1.0, 1, "a") + &cube_obj([0.5, 0.4, 0.3], 1.0, 9, "b");
    std::fs::write(&two, text).unwrap();
    let two = two.to_str().unwrap();
    let lines = "c,crease,isect,sil";
    let out = |ext: &str| d.join(format!("two.{ext}"));
    for ext in ["svg", "pdf", "png"] {
        let o = out(ext);
        stdout(&linedraw(&[
            "render",
            two,
            "--lines",
            lines,
            // From below the offset cube: the intersection curve where cube 2's face y = 0.4
            // leaves cube 1 is in sight.
            "--eye",
            "4,-2.5,3",
            "--size",
            "320x240",
            "-o",
            o.to_str().unwrap(),
        ]));
        assert!(std::fs::metadata(&o).unwrap().len() > 100);
    }
    let svg = std::fs::read_to_string(out("svg")).unwrap();
    for id in [
        "crease-visible",
        "intersection-visible",
        "silhouette-visible",
    ] {
        assert!(svg.contains(&format!("id=\"{id}\"")), "{id} layer");
    }
    // The silhouette is drawn first, under the other lines.
    let first = |id: &str| svg.find(&format!("id=\"{id}\"")).unwrap();
    assert!(first("silhouette-visible") < first("contour-visible"));
    assert!(first("silhouette-visible") < first("crease-visible"));
    assert!(std::fs::read(out("pdf")).unwrap().starts_with(b"%PDF"));
    // PNG: the silhouette's thick black shows, and an empty drawing would be all white.
    let png = std::fs::read(out("png")).unwrap();
    let mut r = png::Decoder::new(std::io::Cursor::new(png.as_slice()))
        .read_info()
        .unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    let dark = buf[..info.buffer_size()]
        .chunks_exact(3)
        .filter(|p| p.iter().all(|&c| c < 60))
        .count();
    assert!(dark > 300, "{dark} dark pixels");
}

#[test]
fn bad_crease_angle_is_refused() {
    for bad in ["-1", "181", "nan"] {
        let o = linedraw(&[
            "lines",
            "builtin:sphere",
            "--lines",
            "crease",
            &format!("--crease-angle={bad}"),
        ]);
        assert!(!o.status.success(), "{bad} accepted");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("--crease-angle"), "{err}");
    }
}

fn model(name: &str) -> Option<String> {
    linedraw_models::model_path(name).map(|p| p.to_string_lossy().into_owned())
}

#[test]
fn gpu_and_cpu_backends_print_the_same_edge_and_global_lines() {
    let Some(fandisk) = model("fandisk.ply") else {
        return;
    };
    let args = |backend: &'static str| {
        vec![
            "lines",
            fandisk.as_str(),
            "--lines",
            "c,crease,material,isect,sil,bdy",
            "--eye",
            "14,22,9",
            "--backend",
            backend,
        ]
    };
    let gpu = linedraw(&args("gpu"));
    if !gpu.status.success() {
        let err = String::from_utf8_lossy(&gpu.stderr);
        assert!(err.contains("no GPU adapter"), "{err}");
        eprintln!("skipping: no GPU adapter ({})", err.trim());
        return;
    }
    let cpu = stdout(&linedraw(&args("cpu")));
    let gpu = String::from_utf8(gpu.stdout).unwrap();
    for kind in ["c", "crease", "material", "isect", "sil", "bdy"] {
        assert_eq!(count(&gpu, kind), count(&cpu, kind), "{kind} segments");
    }
    assert!(gpu == cpu, "the GPU's TSV differs from the CPU's");
    assert!(count(&cpu, "crease") > 500 && count(&cpu, "sil") > 100);
}
