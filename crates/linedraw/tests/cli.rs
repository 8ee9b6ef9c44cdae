//! The command-line contract, run as a user would run it.

use std::path::Path;
use std::process::Command;

mod common;
use common::{linedraw, linedraw_exact_gpu, stdout, tmpdir};

fn png_size(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let mut r = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn render_builtin_shape_to_svg_and_png() {
    let d = tmpdir("render");
    // A bare `linedraw render` draws the default shape, the swirl, to swirl.svg here.
    stdout(
        &Command::new(env!("CARGO_BIN_EXE_linedraw"))
            .arg("render")
            .current_dir(&d)
            .output()
            .unwrap(),
    );
    let svg = d.join("swirl.svg");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("viewBox=\"0 0 1440 900\""));
    assert!(text.contains("id=\"contour-visible\"") && text.contains("id=\"suggestive-visible\""));
    let subpaths = text.matches('M').count();
    assert!(subpaths > 5, "{subpaths} subpaths");

    let png = d.join("swirl.png");
    stdout(&linedraw(&[
        "render",
        "-o",
        png.to_str().unwrap(),
        "--size",
        "320x200",
        "--shading",
        "toon",
        "--hidden",
        "dashed",
    ]));
    let (w, h, px) = png_size(&std::fs::read(&png).unwrap());
    assert_eq!((w, h), (320, 200));
    // Lines are dark; the corner is background.
    assert!(
        px.chunks(3).any(|c| c.iter().all(|&v| v < 60)),
        "no dark line pixel"
    );
    assert_eq!(&px[..3], &[255, 255, 255]);
    // Nothing but the two outputs was left in the directory (atomic writes).
    let mut names: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["swirl.png", "swirl.svg"]);

    // To stdout, same document as to a file for the same arguments.
    let o = linedraw(&["render", "-o", "-", "--format", "svg"]);
    assert_eq!(stdout(&o), text);
}

#[test]
fn lines_tsv_and_json_agree_and_a_sphere_has_only_its_contour() {
    let o = linedraw(&["lines", "builtin:sphere", "--eye", "0,0,4"]);
    let tsv = stdout(&o);
    let rows: Vec<Vec<&str>> = tsv
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split('\t').collect())
        .collect();
    assert!(rows.len() > 100);
    for r in &rows {
        assert_eq!(r.len(), 9, "{r:?}");
        assert_eq!(r[0], "c");
        let z: Vec<f32> = [r[3], r[6]].iter().map(|v| v.parse().unwrap()).collect();
        // Contour of the unit sphere seen from (0, 0, 4): the circle z = 1/4.
        assert!(z.iter().all(|z| (z - 0.25).abs() < 2e-3), "{r:?}");
    }
    let j = stdout(&linedraw(&[
        "lines",
        "builtin:sphere",
        "--eye",
        "0,0,4",
        "--format",
        "json",
    ]));
    let v: serde_json::Value = serde_json::from_str(&j).unwrap();
    let segs = v["segments"].as_array().unwrap();
    assert_eq!(segs.len(), rows.len());
    assert_eq!(segs[0]["type"], "c");
    assert_eq!(
        segs[0]["p0"][2].as_f64().unwrap() as f32,
        rows[0][3].parse::<f32>().unwrap()
    );
    // --lines selects types.
    let only_sc = stdout(&linedraw(&[
        "lines",
        "builtin:torus",
        "--eye",
        "0,-3,2",
        "--lines",
        "sc",
        "--sug-thresh",
        "0",
    ]));
    let types: std::collections::BTreeSet<_> = only_sc
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split('\t').next().unwrap().to_string())
        .collect();
    assert_eq!(types.into_iter().collect::<Vec<_>>(), ["sc"]);
}

#[test]
fn curvature_table_of_the_sphere() {
    let t = stdout(&linedraw(&["curvature", "builtin:sphere"]));
    let mut lines = t.lines();
    let header: Vec<_> = lines.next().unwrap().split('\t').collect();
    assert_eq!(header.len(), 19);
    assert_eq!(
        header[..9],
        ["index", "x", "y", "z", "nx", "ny", "nz", "curv1", "curv2"]
    );
    let rows: Vec<Vec<f32>> = lines
        .map(|l| l.split('\t').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 40962);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r[0] as usize, i);
        assert!(
            (r[7] - 1.0).abs() < 1e-3 && (r[8] - 1.0).abs() < 1e-3,
            "{r:?}"
        );
    }
}

fn model(name: &str) -> Option<String> {
    linedraw_models::model_path(name).map(|p| p.to_string_lossy().into_owned())
}

#[test]
fn info_and_bench_json_on_the_bunny() {
    let Some(bunny) = model("stanford-bunny.ply") else {
        return;
    };
    let v: serde_json::Value =
        serde_json::from_str(&stdout(&linedraw(&["info", &bunny, "--format", "json"]))).unwrap();
    assert_eq!(v["vertices"], 35947);
    assert_eq!(v["faces"], 69451);
    assert_eq!(v["unreferenced_vertices"], 1113);
    assert_eq!(v["boundary_edges"], 223);
    let r = v["bounding_sphere"]["radius"].as_f64().unwrap();
    assert!(r > 0.09 && r < 0.11, "{r}");
    let fs = v["feature_size"].as_f64().unwrap();
    assert!(fs > 0.0 && fs <= 0.05 * r + 1e-9);
    let b: serde_json::Value = serde_json::from_str(&stdout(&linedraw(&[
        "bench", &bunny, "--frames", "5", "--format", "json",
    ])))
    .unwrap();
    assert_eq!(b["frames"], 5);
    for k in ["prepare_ms", "fields_ms_median", "extract_ms_median"] {
        assert!(b[k].as_f64().unwrap() > 0.0, "{k}");
    }
    assert!(b["segments_median"].as_f64().unwrap() > 1000.0);
}

#[test]
fn bad_input_and_usage_errors() {
    let d = tmpdir("errors");
    // A missing file: exit 1, the file named.
    let o = linedraw(&["info", "/nonexistent/x.ply"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("/nonexistent/x.ply"), "{err}");
    // The system's reason once, not again as the error's cause.
    assert_eq!(err.matches("os error 2").count(), 1, "{err}");
    // A truncated PLY: exit 1, file and element named, no output file written.
    let bad = d.join("bad.ply");
    std::fs::write(&bad, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n").unwrap();
    let out = d.join("out.svg");
    let o = linedraw(&["render", bad.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.ply") && err.contains("vertex"), "{err}");
    assert!(!Path::new(&out).exists());
    // Writing into a directory that does not exist: exit 1, nothing left behind.
    let o = linedraw(&["render", "-o", d.join("no/such/dir.svg").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    // Usage errors exit 2.
    assert_eq!(
        linedraw(&["render", "--lines", "c,zz"]).status.code(),
        Some(2)
    );
    assert_eq!(linedraw(&["render", "--size", "10"]).status.code(), Some(2));
    assert_eq!(linedraw(&["render", "--eye", "1,2"]).status.code(), Some(2));
    assert_eq!(linedraw(&["nonsense"]).status.code(), Some(2));
    // An unknown output extension is an error, not a guess.
    assert_eq!(
        linedraw(&["render", "-o", d.join("x.bmp").to_str().unwrap()])
            .status
            .code(),
        Some(1)
    );
}

#[test]
fn coherence_of_a_sphere_is_nearly_perfect_and_the_table_is_complete() {
    let o = linedraw(&[
        "coherence",
        "builtin:sphere",
        "--frames",
        "8",
        "--size",
        "400x300",
        "--format",
        "json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let configs = v["configs"].as_array().unwrap();
    let names: Vec<_> = configs
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["plain", "fade", "fade+lod"]);
    for c in configs {
        // The sphere's contour only grows and shrinks a little as the camera moves: almost
        // nothing appears or disappears, while the visible length is the whole outline.
        let pct = c["changed_percent"].as_f64().unwrap();
        assert!(pct < 2.0, "{c}");
        assert!(c["visible_px_mean"].as_f64().unwrap() > 300.0, "{c}");
    }
    // Big steps around a torus (its axis is z, the orbit about y) change the drawing a lot.
    let t = stdout(&linedraw(&[
        "coherence",
        "builtin:torus",
        "--frames",
        "4",
        "--size",
        "400x300",
        "--step",
        "20",
        "--format",
        "json",
    ]));
    let v: serde_json::Value = serde_json::from_str(&t).unwrap();
    let pct = v["configs"][0]["changed_percent"].as_f64().unwrap();
    assert!(pct > 5.0, "{pct}");
}

#[test]
fn vector_output_chains_and_plotter_order_on_the_bunny() {
    let Some(bunny) = model("stanford-bunny.ply") else {
        return;
    };
    let d = tmpdir("vector");
    // Exact visibility, chained: far fewer paths than segments.
    let svg = d.join("bunny.svg");
    let o = linedraw(&[
        "render",
        &bunny,
        "-o",
        svg.to_str().unwrap(),
        "--hidden",
        "dashed",
    ]);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{err}");
    let segments: usize = err
        .split('(')
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .unwrap()
        .parse()
        .unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    let paths = text.matches("<path").count();
    assert!(
        paths > 50 && paths * 3 < segments,
        "{paths} paths for {segments} segments"
    );
    for id in [
        "contour-visible",
        "contour-hidden",
        "suggestive-visible",
        "boundary-visible",
    ] {
        assert!(text.contains(&format!("id=\"{id}\"")), "{id}");
    }
    assert!(text.contains("stroke-dasharray"));
    // PDF: a vector page.
    let pdf = d.join("bunny.pdf");
    stdout(&linedraw(&[
        "render",
        &bunny,
        "-o",
        pdf.to_str().unwrap(),
        "--page",
        "A5",
        "--margin",
        "5",
    ]));
    let bytes = std::fs::read(&pdf).unwrap();
    assert!(bytes.starts_with(b"%PDF-"));
    // A5 landscape (the drawing is wider than tall): 210 x 148 mm = 595.3 x 419.5 pt.
    let head = String::from_utf8_lossy(&bytes);
    assert!(
        head.contains("/MediaBox [0 0 595.2") || head.contains("/MediaBox [0 0 595.3"),
        "no A5 landscape MediaBox"
    );
    // Plotter mode shortens pen-up travel and reports it.
    let o = linedraw(&[
        "render",
        &bunny,
        "-o",
        d.join("plot.svg").to_str().unwrap(),
        "--plotter",
    ]);
    let report = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{report}");
    let row = |name: &str| -> Vec<f64> {
        let line = report
            .lines()
            .find(|l| l.starts_with(name))
            .unwrap_or_else(|| panic!("{report}"));
        line.split_whitespace()
            .skip(1)
            .map(|v| v.parse().unwrap())
            .collect()
    };
    let (before, after) = (row("before"), row("after"));
    assert!(
        after[2] < 0.5 * before[2],
        "pen-up {} -> {}",
        before[2],
        after[2]
    );
    assert!(
        (after[1] - before[1]).abs() < 0.02 * before[1],
        "pen-down {} -> {}",
        before[1],
        after[1]
    );
}

#[test]
fn subdivide_writes_a_ply_with_four_times_the_faces() {
    let d = tmpdir("subdivide");
    let out = d.join("torus2.ply");
    let v = subdivided_info("builtin:torus", 2, &out);
    // builtin:torus has 256 x 96 x 2 faces; two levels make 16 times as many, still closed.
    assert_eq!(v["faces"], 256 * 96 * 2 * 16);
    assert_eq!(v["boundary_edges"], 0);
    assert_eq!(v["components"], 1);
    // More faces than 32-bit ids number: refused before the work starts, nothing written.
    let far = d.join("far.ply");
    let o = linedraw(&[
        "subdivide",
        "builtin:torus",
        "--levels",
        "8",
        "-o",
        far.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("8 levels of 49152 faces would make 3221225472 faces, more than 32-bit"),
        "{err}"
    );
    assert!(!far.exists());
    // More memory than there is (a limit set below the estimate): refused, nothing written.
    let o = Command::new(env!("CARGO_BIN_EXE_linedraw"))
        .env("LINEDRAW_MEMORY_LIMIT", "64M")
        .args(["subdivide", "builtin:torus", "--levels", "4", "-o"])
        .arg(&far)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("4 levels make 12582912 faces and need about")
            && err.contains("more than the 64 MiB available"),
        "{err}"
    );
    assert!(!far.exists());
    // Levels are bounded: a usage error, not an attempt.
    assert_eq!(
        linedraw(&[
            "subdivide",
            "builtin:torus",
            "--levels",
            "20",
            "-o",
            "x.ply"
        ])
        .status
        .code(),
        Some(2)
    );
}

#[test]
fn gpu_and_cpu_backends_print_the_same_lines() {
    let Some(bunny) = model("stanford-bunny.ply") else {
        return;
    };
    let gpu = linedraw_exact_gpu(&["lines", &bunny, "--backend", "gpu", "--eye", "0.2,0.3,0.4"]);
    if !gpu.status.success() {
        let err = String::from_utf8_lossy(&gpu.stderr);
        assert!(err.contains("no GPU adapter"), "{err}");
        eprintln!("skipping: no GPU adapter ({})", err.trim());
        return;
    }
    let cpu = stdout(&linedraw(&[
        "lines",
        &bunny,
        "--backend",
        "cpu",
        "--eye",
        "0.2,0.3,0.4",
    ]));
    assert_eq!(String::from_utf8(gpu.stdout).unwrap(), cpu);
    assert!(cpu.lines().filter(|l| l.starts_with("sc\t")).count() > 1000);
    // auto takes the GPU here and gives the same drawing.
    let auto = stdout(&linedraw(&[
        "lines",
        &bunny,
        "--backend",
        "auto",
        "--eye",
        "0.2,0.3,0.4",
    ]));
    assert_eq!(auto, cpu);
}

#[test]
fn bench_table1_prints_every_row_with_numbers() {
    if model("stanford-bunny.ply").is_none() {
        return;
    }
    let o = linedraw(&[
        "bench",
        "--table1",
        "--backend",
        "gpu",
        "--frames",
        "1",
        "--size",
        "96x60",
    ]);
    if !o.status.success() {
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("no GPU adapter"), "{err}");
        eprintln!("skipping: no GPU adapter ({})", err.trim());
        return;
    }
    let text = String::from_utf8(o.stdout).unwrap();
    eprintln!("{text}");
    let lines: Vec<&str> = text.lines().collect();
    assert!(
        lines[0].starts_with("Table 1") && lines[0].contains("96x60"),
        "{}",
        lines[0]
    );
    let header: Vec<&str> = lines[1].split_whitespace().collect();
    assert_eq!(
        header,
        [
            "model",
            "faces",
            "ranges",
            "segments",
            "fields_ms",
            "extract_ms",
            "depth_ms",
            "lines_ms",
            "frame_ms",
            "fps",
            "paper_fps"
        ]
    );
    let rows = [
        ("bunny", 69_451, Some(113.0)),
        ("dragon", 100_000, Some(86.9)),
        ("igea x4", 1_074_744, None),
        ("brain x64", 2_352_128, Some(6.68)),
    ];
    for (line, (name, faces, paper)) in lines[2..].iter().zip(rows) {
        let rest = line.strip_prefix(name).unwrap_or_else(|| panic!("{line}"));
        let cols: Vec<&str> = rest.split_whitespace().collect();
        assert_eq!(cols.len(), 10, "{line}");
        let cols = {
            let mut c = cols;
            assert_eq!(c[0].parse::<u64>().unwrap(), faces, "{line}");
            // At least one face range; the 69k-face bunny's buffers fit in one on every
            // device (wgpu's least storage-binding limit, 128 MiB).
            let ranges = c.remove(1).parse::<u64>().unwrap();
            assert!(ranges >= 1 && (name != "bunny" || ranges == 1), "{line}");
            c
        };
        assert!(cols[1].parse::<f64>().unwrap() > 100.0, "{line}: segments");
        // Pass times are "-" only where the device has no timestamp queries.
        for c in &cols[2..6] {
            assert!(*c == "-" || c.parse::<f64>().unwrap() >= 0.0, "{line}: {c}");
        }
        let (frame, fps) = (
            cols[6].parse::<f64>().unwrap(),
            cols[7].parse::<f64>().unwrap(),
        );
        // fps = 1000 / frame_ms, up to the printed rounding (2 decimals each).
        assert!(
            frame > 0.0 && (fps - 1000.0 / frame).abs() <= 0.006 + fps * 0.0051 / frame,
            "{line}"
        );
        match paper {
            Some(p) => assert_eq!(cols[8].parse::<f64>().unwrap(), p, "{line}"),
            None => assert_eq!(cols[8], "-", "{line}"),
        }
    }
    assert!(lines.len() >= 6);
    // --table1 measures the GPU: the CPU backend is a usage error.
    let cpu = linedraw(&["bench", "--table1", "--backend", "cpu"]);
    assert_eq!(cpu.status.code(), Some(1));
    // --large adds a row to --table1 and means nothing without it.
    let large = linedraw(&["bench", "--large", "builtin:torus"]);
    assert_eq!(large.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&large.stderr).contains("--table1"),
        "{}",
        String::from_utf8_lossy(&large.stderr)
    );
}

#[test]
fn gpu_png_with_gooch_and_dashed_hidden_lines() {
    let d = tmpdir("gpu-gooch");
    let png = d.join("swirl.png");
    let o = linedraw(&[
        "render",
        "-o",
        png.to_str().unwrap(),
        "--size",
        "240x160",
        "--shading",
        "gooch",
        "--hidden",
        "dashed",
        "--backend",
        "gpu",
    ]);
    if !o.status.success() {
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("no GPU adapter"), "{err}");
        eprintln!("skipping: no GPU adapter ({})", err.trim());
        return;
    }
    let (w, h, px) = png_size(&std::fs::read(&png).unwrap());
    assert_eq!((w, h), (240, 160));
    // Gooch: bluish and yellowish pixels; lines: dark ones.
    let n = |f: &dyn Fn(&[u8]) -> bool| px.chunks_exact(3).filter(|p| f(p)).count();
    assert!(n(&|p| p[2] as i32 > p[0] as i32 + 40) > 50);
    assert!(n(&|p| p[0] as i32 > p[2] as i32 + 40) > 500);
    assert!(n(&|p| (p[0] as u32 + p[1] as u32 + p[2] as u32) < 150) > 100);
    // The CPU draws the same kind of picture.
    let cpu = d.join("cpu.png");
    stdout(&linedraw(&[
        "render",
        "-o",
        cpu.to_str().unwrap(),
        "--size",
        "240x160",
        "--shading",
        "gooch",
        "--hidden",
        "dashed",
    ]));
    let (_, _, cpx) = png_size(&std::fs::read(&cpu).unwrap());
    let diff: u64 = px
        .iter()
        .zip(&cpx)
        .map(|(a, b)| a.abs_diff(*b) as u64)
        .sum();
    let mean = diff as f64 / px.len() as f64;
    assert!(mean < 3.0, "mean GPU/CPU difference {mean}");
}

#[test]
fn without_an_adapter_gpu_fails_clearly_and_auto_falls_back() {
    // Vulkan only, with no Vulkan driver to load: no adapter at all.
    let run = |backend: &str| {
        Command::new(env!("CARGO_BIN_EXE_linedraw"))
            .args(["lines", "builtin:sphere", "--backend", backend])
            .env("WGPU_BACKEND", "vulkan")
            .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
            .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
            .output()
            .expect("run linedraw")
    };
    let gpu = run("gpu");
    let err = String::from_utf8_lossy(&gpu.stderr);
    assert_eq!(gpu.status.code(), Some(1), "{err}");
    assert!(err.contains("--backend gpu: no GPU adapter"), "{err}");
    let auto = run("auto");
    let err = String::from_utf8_lossy(&auto.stderr);
    assert!(auto.status.success(), "{err}");
    let notices: Vec<&str> = err
        .lines()
        .filter(|l| l.contains("using the CPU"))
        .collect();
    assert_eq!(notices.len(), 1, "{err}");
    let cpu = stdout(&linedraw(&["lines", "builtin:sphere", "--backend", "cpu"]));
    assert_eq!(String::from_utf8(auto.stdout).unwrap(), cpu);
}

/// The data rows of a `lines` TSV, split into fields.
fn tsv_rows(tsv: &str) -> Vec<Vec<String>> {
    tsv.lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split('\t').map(str::to_string).collect())
        .collect()
}

#[test]
fn lines_prints_every_curvature_line_type_by_short_and_long_name() {
    let names = [
        "ridge", "valley", "ar", "phr", "phv", "sh", "k0", "h0", "dwkr", "iso", "topo",
    ];
    let tsv = stdout(&linedraw(&[
        "lines",
        "builtin:blob",
        "--eye",
        "0.5,1,4",
        "--lines",
        &names.join(","),
        // The blob is smooth: its valleys and valley highlights are faint, below rtsc's
        // default thresholds.
        "--rv-thresh",
        "0.02",
        "--ph-thresh",
        "0",
    ]));
    let rows = tsv_rows(&tsv);
    let types: std::collections::BTreeSet<_> = rows.iter().map(|r| r[0].as_str()).collect();
    let want: std::collections::BTreeSet<_> = names.into_iter().collect();
    assert_eq!(types, want, "every selected type and only those");
    for r in &rows {
        assert_eq!(r.len(), 9, "{r:?}");
        let alpha: Vec<f32> = [&r[7], &r[8]].iter().map(|v| v.parse().unwrap()).collect();
        assert!(alpha.iter().all(|a| (0.0..=1.0).contains(a)), "{r:?}");
    }
    // Long names select the same lines; JSON carries faces and the mesh edges the ends lie on.
    for (short, long) in [
        ("ar", "apparent-ridge"),
        ("phr", "highlight-ridge"),
        ("sh", "suggestive-highlight"),
        ("k0", "parabolic"),
        ("h0", "mean-zero"),
        ("dwkr", "dwkr-threshold"),
        ("iso", "isophote"),
        ("topo", "topographic"),
    ] {
        let by = |n: &str| stdout(&linedraw(&["lines", "builtin:blob", "--lines", n]));
        assert_eq!(by(short), by(long), "{short} / {long}");
    }
    let j = stdout(&linedraw(&[
        "lines",
        "builtin:blob",
        "--lines",
        "valley,iso",
        "--rv-thresh",
        "0.02",
        "--format",
        "json",
    ]));
    let v: serde_json::Value = serde_json::from_str(&j).unwrap();
    let segs = v["segments"].as_array().unwrap();
    assert!(segs.iter().any(|s| s["type"] == "valley"));
    assert!(segs.iter().any(|s| s["type"] == "iso"));
    // Isophote ends always lie on mesh edges; valley ends too unless they meet a face's
    // centroid (three crossings in one face).
    assert!(
        segs.iter()
            .filter(|s| s["type"] == "iso")
            .all(|s| s["edges"][0].is_u64() && s["edges"][1].is_u64())
    );
    assert!(segs.iter().all(|s| s["edges"][0].is_u64()));
}

#[test]
fn isophote_light_frames_and_topographic_levels_on_the_unit_sphere() {
    let rows = |extra: &[&str]| {
        let mut a = vec!["lines", "builtin:sphere", "--eye", "0,0,5"];
        a.extend_from_slice(extra);
        tsv_rows(&stdout(&linedraw(&a)))
    };
    // Seen from +z with +y up, the camera frame is the world frame: x right, z to the viewer.
    for l in ["1,0,0", "0,0.6,0.8", "0,0,1"] {
        let cam = rows(&["--lines", "iso", "--niso", "4", "--light", l]);
        let world = rows(&[
            "--lines",
            "iso",
            "--niso",
            "4",
            "--light",
            l,
            "--light-frame",
            "world",
        ]);
        assert!(!cam.is_empty());
        assert_eq!(cam, world, "light {l}");
    }
    // Light along +x: n·l = x on the unit sphere, so every end lies at x = ±k/4.
    let iso = rows(&[
        "--lines",
        "iso",
        "--niso",
        "4",
        "--light",
        "1,0,0",
        "--light-frame",
        "world",
    ]);
    for r in &iso {
        for x in [&r[1], &r[4]] {
            let x: f32 = x.parse().unwrap();
            let level = (x * 4.0).round() / 4.0;
            assert!((x - level).abs() < 2e-3 && level.abs() < 1.0, "{r:?}");
        }
    }
    // Topographic lines: 4 levels across the sphere (radius 1) along z, offset by half a
    // spacing: z = 2 (k + 0.5) / 4 - 1 = -0.75, -0.25, 0.25, 0.75; the back ones are culled.
    let topo = rows(&["--lines", "topo", "--ntopo", "4", "--topo-offset", "0.5"]);
    let mut seen = std::collections::BTreeSet::new();
    for r in &topo {
        for z in [&r[3], &r[6]] {
            let z: f32 = z.parse().unwrap();
            let k = ((z + 1.0) * 2.0 - 0.5).round();
            assert!((z - (2.0 * (k + 0.5) / 4.0 - 1.0)).abs() < 1e-3, "{r:?}");
            seen.insert(k as i32);
        }
    }
    assert_eq!(seen.into_iter().collect::<Vec<_>>(), [2, 3]);
}

#[test]
fn curvature_line_flags_are_documented_checked_and_rendered() {
    let help = stdout(&linedraw(&["render", "--help"]));
    for flag in [
        "--rv-thresh",
        "--ar-thresh",
        "--ph-thresh",
        "--sh-thresh",
        "--niso",
        "--light",
        "--light-frame",
        "--ntopo",
        "--topo-offset",
    ] {
        assert!(help.contains(flag), "{flag} missing from --help");
    }
    for bad in [
        &["--niso", "0"][..],
        &["--ntopo", "0"],
        &["--light", "0,0,0"],
        &["--rv-thresh", "nan"],
        &["--topo-offset", "inf"],
    ] {
        let mut a = vec!["lines", "builtin:sphere", "--lines", "iso,topo,ridge"];
        a.extend_from_slice(bad);
        let o = linedraw(&a);
        assert_eq!(o.status.code(), Some(1), "{bad:?} accepted");
    }
    // A raised threshold removes lines; the default draws some.
    let n = |t: &str| {
        tsv_rows(&stdout(&linedraw(&[
            "lines",
            "builtin:blob",
            "--lines",
            "ridge,valley",
            "--rv-thresh",
            t,
        ])))
        .len()
    };
    assert!(n("0.1") > n("1") && n("1000") == 0);
    // Every new type draws into a PNG.
    let d = tmpdir("curvlines");
    let png = d.join("all.png");
    stdout(&linedraw(&[
        "render",
        "-o",
        png.to_str().unwrap(),
        "--size",
        "240x160",
        "--lines",
        "c,ridge,valley,ar,phr,phv,sh,k0,h0,dwkr,iso,topo",
    ]));
    let (w, h, px) = png_size(&std::fs::read(&png).unwrap());
    assert_eq!((w, h), (240, 160));
    // Coloured pixels: the types' default colours, not just black contours.
    let coloured = px
        .chunks(px.len() / (w * h) as usize)
        .filter(|p| p[0].abs_diff(p[1]) > 40 || p[1].abs_diff(p[2]) > 40)
        .count();
    assert!(coloured > 200, "{coloured} coloured pixels");
}

#[test]
fn gpu_backend_prints_the_cpu_curvature_lines() {
    // Apparent ridges aside (their finite differences agree to a tolerance, not to the bit),
    // the GPU prints the CPU's lines exactly.
    let args = |backend: &str| {
        linedraw_exact_gpu(&[
            "lines",
            "builtin:torus",
            "--eye",
            "0.5,-2,2.5",
            "--backend",
            backend,
            "--lines",
            "c,sc,ridge,valley,phr,phv,sh,k0,h0,dwkr,iso,topo",
            "--rv-thresh",
            "0.01",
        ])
    };
    let gpu = args("gpu");
    if !gpu.status.success() {
        let err = String::from_utf8_lossy(&gpu.stderr);
        assert!(err.contains("no GPU adapter"), "{err}");
        eprintln!("skipping: no GPU adapter ({})", err.trim());
        return;
    }
    let cpu = stdout(&args("cpu"));
    assert!(tsv_rows(&cpu).len() > 1000);
    assert_eq!(String::from_utf8(gpu.stdout).unwrap(), cpu);
}

/// `linedraw subdivide MODEL --levels LEVELS -o OUT`, then `linedraw info OUT` as JSON.
fn subdivided_info(model: &str, levels: u32, out: &Path) -> serde_json::Value {
    let levels = levels.to_string();
    let out = out.to_str().unwrap();
    stdout(&linedraw(&[
        "subdivide",
        model,
        "--levels",
        &levels,
        "-o",
        out,
    ]));
    serde_json::from_str(&stdout(&linedraw(&["info", out, "--format", "json"]))).unwrap()
}

/// `big.ply` in `dir`: the level-6 icosphere subdivided twice, 1,310,720 faces.
fn big_sphere(dir: &Path) -> std::path::PathBuf {
    let big = dir.join("big.ply");
    stdout(&linedraw(&[
        "subdivide",
        "builtin:sphere",
        "--levels",
        "2",
        "-o",
        big.to_str().unwrap(),
    ]));
    big
}

/// The memory estimate covers the measured peak (where Linux reports it) of a real mesh of a
/// million faces whose vertices the preparation renumbers for locality (Igea after one Loop
/// level, 1.07M faces; with 32 MiB for the program the estimate was 4% under its peak), and
/// stays within 1.5x of it.
#[test]
fn the_memory_estimate_covers_a_renumbered_million_face_mesh() {
    let Some(igea) = model("igea.ply") else {
        return;
    };
    let d = tmpdir("memory-igea");
    let doc = subdivided_info(&igea, 1, &d.join("igea1.ply"));
    assert_eq!(doc["faces"], 1_074_744);
    let estimate = doc["memory_estimate_bytes"].as_u64().unwrap();
    if let Some(peak) = doc["peak_memory_bytes"].as_u64() {
        assert!(
            peak <= estimate && 2 * estimate < 3 * peak,
            "{peak} {estimate}"
        );
    }
}

#[test]
fn big_meshes_show_their_stages_on_a_terminal_only() {
    let d = tmpdir("progress");
    let big = big_sphere(&d);
    let bin = env!("CARGO_BIN_EXE_linedraw");
    // Not a terminal: the report alone, nothing on standard error.
    let out = linedraw(&["info", big.to_str().unwrap()]);
    assert!(out.status.success());
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("faces                 1310720"));
    // On a terminal (a pseudo-terminal from util-linux's `script`), a bar of the six stages.
    let Ok(tty) = Command::new("script")
        .args([
            "-qec",
            &format!("{bin} info {}", big.display()),
            "/dev/null",
        ])
        .output()
    else {
        eprintln!("skipped: no `script` (util-linux) to give the command a terminal");
        return;
    };
    assert!(tty.status.success());
    let text = String::from_utf8_lossy(&tty.stdout);
    for want in [
        "big.ply: loading",
        "/6 big.ply: preparing 1310720 faces: ",
        "faces: curvatures",
        "faces                 1310720",
    ] {
        assert!(text.contains(want), "no {want:?} in {text}");
    }
    // The bar is cleared once done: the report ends the output.
    let last = text.trim_end().lines().last().unwrap_or("");
    assert!(last.starts_with("memory estimate"), "{text}");
}

#[test]
fn a_mesh_that_will_not_fit_is_refused_before_the_work_starts() {
    let d = tmpdir("memory");
    let big = big_sphere(&d);
    let big_s = big.to_str().unwrap();
    // The estimate the check uses covers the peak `info` measures (where Linux reports it),
    // without doubling it.
    let doc: serde_json::Value =
        serde_json::from_str(&stdout(&linedraw(&["info", big_s, "--format", "json"]))).unwrap();
    let estimate = doc["memory_estimate_bytes"].as_u64().unwrap();
    if let Some(peak) = doc["peak_memory_bytes"].as_u64() {
        assert!(peak <= estimate && estimate < 2 * peak, "{peak} {estimate}");
    }
    let bin = env!("CARGO_BIN_EXE_linedraw");
    let run = |limit: &str, args: &[&str]| {
        Command::new(bin)
            .env("LINEDRAW_MEMORY_LIMIT", limit)
            .args(args)
            .output()
            .unwrap()
    };
    // A refusal: a failure whose error holds each of `wants`.
    let refused = |limit: &str, args: &[&str], wants: &[&str]| {
        let o = run(limit, args);
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(wants.iter().all(|w| err.contains(w)), "{err}");
    };
    // Refused from the PLY header, before loading: the error names the file, the faces and
    // both sizes; nothing is written.
    let svg = d.join("out.svg");
    let svg_s = svg.to_str().unwrap();
    refused(
        "100M",
        &["render", big_s, "-o", svg_s],
        &[
            "big.ply: preparing 1310720 faces needs about",
            "more than the 100 MiB available",
        ],
    );
    assert!(!svg.exists());
    // With room for it, the same command draws.
    let o = run("8G", &["render", big_s, "-o", svg_s]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(svg.exists());
    // Room for the preparation and a PNG but not for exact visibility's hierarchy: the PNG is
    // drawn, the SVG refused before loading (nothing written), and drawn with depth visibility.
    std::fs::remove_file(&svg).unwrap();
    let (v, f, _) = linedraw_core::io::header_counts(&big).unwrap();
    let limit =
        linedraw_core::memory::prepare_bytes(v, f) + linedraw_core::memory::visibility_bytes(f) / 2;
    let limit = limit.to_string();
    let png = d.join("out.png");
    let o = run(&limit, &["render", big_s, "-o", png.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    refused(
        &limit,
        &["render", big_s, "-o", svg_s],
        &[
            "big.ply: exact visibility on 1310720 faces needs about",
            "--visibility depth",
        ],
    );
    assert!(!svg.exists());
    let o = run(
        &limit,
        &["render", big_s, "-o", svg_s, "--visibility", "depth"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(svg.exists());
    // An OBJ declares no counts: refused once loaded, before preparing.
    let obj = d.join("tet.obj");
    std::fs::write(
        &obj,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    refused(
        "1M",
        &["info", obj.to_str().unwrap()],
        &["tet.obj: preparing 4 faces needs about"],
    );
    // Room to prepare it but not for exact visibility besides: refused once prepared (an OBJ
    // declares no counts), before the hierarchy is built.
    let tet_limit = (linedraw_core::memory::prepare_bytes(4, 4)
        + linedraw_core::memory::visibility_bytes(4) / 2)
        .to_string();
    let tet_svg = d.join("tet.svg");
    refused(
        &tet_limit,
        &[
            "render",
            obj.to_str().unwrap(),
            "-o",
            tet_svg.to_str().unwrap(),
        ],
        &["tet.obj: exact visibility on 4 faces needs about"],
    );
    assert!(!tet_svg.exists());
    // A limit that is not a size is an error, not ignored.
    refused(
        "lots",
        &["render", "builtin:blob", "-o", svg_s],
        &["LINEDRAW_MEMORY_LIMIT=lots"],
    );
    // One view of each model at 120x90 in `format` into `dir`, and the rows of its index.
    let batch = |limit: &str, models: &[&str], dir: &str, format: &str| {
        let out = d.join(dir);
        let mut args = vec!["batch"];
        args.extend_from_slice(models);
        args.extend_from_slice(&[
            "-o",
            out.to_str().unwrap(),
            "--views",
            "1",
            "--size",
            "120x90",
            "--format",
            format,
        ]);
        let o = run(limit, &args);
        let index = std::fs::read_to_string(out.join("index.jsonl")).unwrap_or_default();
        let rows: Vec<serde_json::Value> = index
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        (o, index, rows)
    };
    // A batch records the refusal in its index and draws the rest.
    let (o, index, rows) = batch("100M", &["builtin:blob", big_s], "batch", "svg");
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(rows.len(), 2);
    let refused: Vec<_> = rows.iter().filter(|r| r["status"] == "error").collect();
    assert_eq!(refused.len(), 1, "{index}");
    assert!(
        refused[0]["error"]
            .as_str()
            .unwrap()
            .contains("needs about")
    );
    // Room to prepare the big mesh but not for its hierarchy besides: its SVG is refused once
    // prepared (in the index), its PNG drawn, and the small model drawn in both.
    let (o, index, rows) = batch(&limit, &["builtin:blob", big_s], "batch2", "svg");
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let errors: Vec<String> = rows
        .iter()
        .filter(|r| r["status"] == "error")
        .map(|r| r["error"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(errors.len(), 1, "{index}");
    assert!(
        errors[0].contains("big.ply: exact visibility on 1310720 faces"),
        "{index}"
    );
    let (o, _, _) = batch(&limit, &[big_s], "batch3", "png");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
