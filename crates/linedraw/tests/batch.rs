//! `linedraw batch` as a user runs it: files and rows for built-in shapes and shared models,
//! the same PNG and SVG bytes as `linedraw render` with the row's camera, the row's matrices
//! registered with the image, resuming and --force, error rows and the exit code, shards, a
//! symbolic link in the output folder refused, no temporary left behind.

mod common;

use common::{linedraw, tmpdir};
use glam::{Mat4, Vec3, Vec4};
use linedraw_batch::index::{Row, Status, read};
use std::path::{Path, PathBuf};

fn rows(out: &Path) -> Vec<Row> {
    read(&out.join("index.jsonl")).unwrap()
}

fn code(o: &std::process::Output) -> i32 {
    o.status.code().expect("exited")
}

/// Every file under `dir`, recursively.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(files(&p));
        } else {
            out.push(p);
        }
    }
    out.sort();
    out
}

fn v3(a: [f32; 3]) -> String {
    format!("{},{},{}", a[0], a[1], a[2])
}

fn mtimes(paths: &[PathBuf]) -> Vec<std::time::SystemTime> {
    paths
        .iter()
        .map(|p| std::fs::metadata(p).unwrap().modified().unwrap())
        .collect()
}

#[test]
fn batch_draws_what_render_draws_and_resumes() {
    let out = tmpdir("batch-main");
    let mut inputs = vec!["builtin:sphere".to_string(), "builtin:torus".to_string()];
    for m in ["cow.ply", "spot.ply"] {
        if let Some(p) = linedraw_models::model_path(m) {
            inputs.push(p.display().to_string());
        }
    }
    let o_s = out.display().to_string();
    let mut args: Vec<&str> = vec!["batch"];
    args.extend(inputs.iter().map(String::as_str));
    args.extend([
        "-o",
        &o_s,
        "--views",
        "3",
        "--size",
        "240x160",
        "--format",
        "png,svg,npz",
    ]);
    let o = linedraw(&args);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let rs = rows(&out);
    assert_eq!(rs.len(), 3 * inputs.len());
    for (i, r) in rs.iter().enumerate() {
        assert_eq!(r.status, Status::Ok, "{r:?}");
        assert_eq!(r.view, i % 3);
        assert_eq!(r.model, inputs[i / 3]);
        assert_eq!(r.files.len(), 3);
        for f in &r.files {
            assert!(out.join(f).is_file(), "{f}");
        }
        assert!(
            out.join(&r.name)
                .join(format!("v{:03}.json", r.view))
                .is_file()
        );
        assert_eq!(r.segments, r.counts.values().sum::<u64>());
        // The row re-read equals the one beside the drawing, and survives a round trip.
        let side = std::fs::read_to_string(out.join(&r.name).join(format!("v{:03}.json", r.view)));
        assert_eq!(&Row::from_json(&side.unwrap()).unwrap(), r);
        assert_eq!(&Row::from_json(&r.to_json()).unwrap(), r);
    }
    // The same bytes as `linedraw render` with the row's camera.
    for r in rs.iter().filter(|r| r.view == 1) {
        let c = r.camera.as_ref().unwrap();
        for ext in ["png", "svg"] {
            let mine = out.join(format!("render-{}.{ext}", r.name));
            let m_s = mine.display().to_string();
            let (eye, target, up, fov) =
                (v3(c.eye), v3(c.target), v3(c.up), c.fov_y_deg.to_string());
            let size = format!("{}x{}", c.width, c.height);
            let o = linedraw(&[
                "render", &r.model, "-o", &m_s, "--eye", &eye, "--target", &target, "--up", &up,
                "--fov", &fov, "--size", &size,
            ]);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let batch = std::fs::read(out.join(&r.name).join(format!("v001.{ext}"))).unwrap();
            assert!(
                std::fs::read(&mine).unwrap() == batch,
                "{}: batch {ext} differs from render's",
                r.name
            );
            std::fs::remove_file(&mine).unwrap();
        }
    }
    // The row's matrices put the sphere's contour (all of it visible) on the drawn pixels, at
    // the pixel the core's camera gives.
    let r = &rs[1];
    let c = r.camera.as_ref().unwrap();
    let eye = v3(c.eye);
    let o = linedraw(&[
        "lines",
        "builtin:sphere",
        "--eye",
        &eye,
        "--format",
        "json",
        "--lines",
        "c",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&common::stdout(&o).into_bytes()).unwrap();
    let m = Mat4::from_cols_array_2d(&c.projection_matrix).transpose()
        * Mat4::from_cols_array_2d(&c.view_matrix).transpose();
    let cam = linedraw_core::Camera {
        eye: Vec3::from(c.eye),
        target: Vec3::from(c.target),
        up: Vec3::from(c.up),
        projection: linedraw_core::Projection::Perspective {
            fov_y_deg: c.fov_y_deg,
        },
        width: c.width,
        height: c.height,
    };
    let pr = cam.projector();
    let png = png::Decoder::new(std::io::Cursor::new(
        std::fs::read(out.join("sphere/v001.png")).unwrap(),
    ));
    let mut reader = png.read_info().unwrap();
    let mut rgb = vec![0; reader.output_buffer_size()];
    reader.next_frame(&mut rgb).unwrap();
    let dark = |x: f32, y: f32| {
        let (xi, yi) = (x.floor() as i64, y.floor() as i64);
        (-1..=1).any(|dy| {
            (-1..=1).any(|dx| {
                let (px, py) = (xi + dx, yi + dy);
                px >= 0
                    && py >= 0
                    && px < c.width as i64
                    && py < c.height as i64
                    && rgb[3 * (py as usize * c.width as usize + px as usize)] < 128
            })
        })
    };
    let segs = v["segments"].as_array().unwrap();
    assert!(segs.len() > 50);
    let mut on_line = 0;
    for s in segs {
        let p: Vec<f32> = s["p0"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap() as f32)
            .collect();
        let p = Vec3::new(p[0], p[1], p[2]);
        let clip = m * Vec4::from((p, 1.0));
        let ndc = clip.truncate() / clip.w;
        let (x, y) = (
            (ndc.x + 1.0) * 0.5 * c.width as f32,
            (1.0 - ndc.y) * 0.5 * c.height as f32,
        );
        let want = pr.project(p);
        assert!(
            (x - want.x).abs() < 1e-2 && (y - want.y).abs() < 1e-2,
            "({x}, {y}) vs {want}"
        );
        on_line += usize::from(dark(x, y));
    }
    assert!(
        on_line * 10 >= segs.len() * 9,
        "{on_line} of {} ends on drawn pixels",
        segs.len()
    );

    // A rerun keeps everything: no file is rewritten.
    let all = files(&out);
    let before = mtimes(&all);
    std::thread::sleep(std::time::Duration::from_millis(20));
    let o = linedraw(&args);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let again = rows(&out);
    assert!(
        again
            .iter()
            .all(|r| r.status == Status::Skipped && r.resumed)
    );
    let kept: Vec<_> = all
        .iter()
        .filter(|p| !p.ends_with("index.jsonl"))
        .cloned()
        .collect();
    assert_eq!(mtimes(&kept), mtimes(&kept), "stable");
    let kept_before: Vec<_> = all
        .iter()
        .zip(&before)
        .filter(|(p, _)| !p.ends_with("index.jsonl"))
        .map(|(_, t)| *t)
        .collect();
    assert_eq!(
        mtimes(&kept),
        kept_before,
        "a rerun rewrote a finished drawing"
    );
    // Changed settings redraw (another fingerprint), and so does --force.
    let mut forced = args.clone();
    forced.push("--force");
    let o = linedraw(&forced);
    assert_eq!(code(&o), 0);
    let redrawn = rows(&out);
    assert!(redrawn.iter().all(|r| r.status == Status::Ok && !r.resumed));
    assert!(
        mtimes(&kept).iter().zip(&kept_before).all(|(a, b)| a > b),
        "--force redraws"
    );
    // A killed run's temporary files never count, and go: drop in one of a dead writer (a pid
    // above the kernel's largest, 2^22) and one of a live one (this test), and delete a
    // drawing's file.
    let dead = out.join("sphere/.v000.png.tmp4194305-0");
    let live = out.join(format!("sphere/.v001.png.tmp{}-0", std::process::id()));
    std::fs::write(&dead, b"partial").unwrap();
    std::fs::write(&live, b"partial").unwrap();
    std::fs::remove_file(out.join("sphere/v002.svg")).unwrap();
    let o = linedraw(&args);
    assert_eq!(code(&o), 0);
    let after = rows(&out);
    let redone: Vec<_> = after.iter().filter(|r| r.status == Status::Ok).collect();
    assert_eq!(
        redone.len(),
        1,
        "only the drawing missing a file is redrawn"
    );
    assert_eq!((redone[0].name.as_str(), redone[0].view), ("sphere", 2));
    assert!(!dead.exists(), "a dead writer's temporary is removed");
    assert!(live.exists(), "a live writer's temporary is kept");
    std::fs::remove_file(&live).unwrap();
    // No temporary is left behind by the batch itself.
    for f in files(&out) {
        let n = f.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            !n.starts_with('.') && !n.contains(".tmp"),
            "{}",
            f.display()
        );
    }
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn bad_inputs_become_error_rows_and_the_exit_code_counts_them() {
    let out = tmpdir("batch-bad");
    let dir = tmpdir("batch-bad-in");
    // NaN coordinates, a missing file, a manifest with a view inside the model and a bad row.
    let nan = dir.join("nan.off");
    std::fs::write(&nan, "OFF\n3 1 0\n0 0 0\nnan 1 0\n0 0 1\n3 0 1 2\n").unwrap();
    let manifest = dir.join("list.jsonl");
    std::fs::write(
        &manifest,
        "{\"path\": \"builtin:sphere\", \"views\": [{\"azimuth\": 0}, {\"azimuth\": 90, \"distance\": 0.5}]}\n\
         {\"path\": \"builtin:torus\", \"views\": [{\"elevation\": 100}]}\n",
    )
    .unwrap();
    let missing = dir.join("missing.ply");
    let (o_s, n_s, m_s, x_s) = (
        out.display().to_string(),
        nan.display().to_string(),
        manifest.display().to_string(),
        missing.display().to_string(),
    );
    let o = linedraw(&[
        "batch", &n_s, &x_s, &m_s, "-o", &o_s, "--views", "2", "--size", "120x90", "--format",
        "svg",
    ]);
    let rs = rows(&out);
    let failed: Vec<&Row> = rs.iter().filter(|r| r.status == Status::Error).collect();
    // nan: 2 views, missing: 2 views, the sphere's inside view, the torus's bad row (whose
    // views are unknown: the batch's 2).
    assert_eq!(failed.len(), 7, "{rs:#?}");
    assert_eq!(code(&o), 7, "{}", String::from_utf8_lossy(&o.stderr));
    let err = |r: &Row| r.error.clone().unwrap();
    assert!(err(failed[0]).contains("nan.off") && err(failed[0]).contains("non-finite"));
    assert!(err(failed[2]).contains("missing.ply"));
    let inside = rs
        .iter()
        .find(|r| r.name == "sphere" && r.view == 1)
        .unwrap();
    assert_eq!(inside.status, Status::Error);
    assert!(
        err(inside).contains("list.jsonl line 1") && err(inside).contains("inside"),
        "{}",
        err(inside)
    );
    let sphere0 = rs
        .iter()
        .find(|r| r.name == "sphere" && r.view == 0)
        .unwrap();
    assert_eq!(
        sphere0.status,
        Status::Ok,
        "the good view of the model is drawn"
    );
    let torus = rs.iter().find(|r| r.name == "torus").unwrap();
    assert!(err(torus).contains("list.jsonl line 2") && err(torus).contains("elevation"));
    // No output of a failed drawing: no folder for the models that did not load, no file of
    // the inside view.
    assert!(!out.join("nan").exists() && !out.join("missing").exists());
    assert!(!out.join("sphere/v001.svg").exists() && !out.join("sphere/v001.json").exists());
    // Stderr names each error once.
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("missing.ply") && e.contains("7 of 8 drawings failed"),
        "{e}"
    );
    // A batch that cannot start exits 101.
    for bad in [
        vec!["batch", "-o", &o_s],
        vec!["batch", "builtin:sphere", "-o", &o_s, "--distance", "0.9"],
        vec!["batch", "builtin:sphere", "-o", &n_s],
        vec![
            "batch",
            "builtin:sphere",
            "-o",
            &o_s,
            "--qi",
            "--format",
            "png",
        ],
        vec!["batch", "builtin:sphere", "-o", &o_s, "--merge-tol=-1"],
    ] {
        let o = linedraw(&bad);
        assert_eq!(
            code(&o),
            101,
            "{bad:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let o = linedraw(&["batch", "builtin:sphere", "-o", &o_s, "--distance", "0.9"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("--distance must be more than 1"));
    std::fs::remove_dir_all(&out).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn shards_split_the_plan_and_symlinks_are_refused() {
    let out = tmpdir("batch-shard");
    let o_s = out.display().to_string();
    let inputs = ["builtin:sphere", "builtin:torus", "builtin:blob"];
    for k in 0..2 {
        let shard = format!("{k}/2");
        let mut args = vec!["batch"];
        args.extend(inputs);
        args.extend([
            "-o", &o_s, "--views", "1", "--size", "64x48", "--format", "svg", "--shard", &shard,
        ]);
        let o = linedraw(&args);
        assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    }
    let a = read(&out.join("index.shard-0-of-2.jsonl")).unwrap();
    let b = read(&out.join("index.shard-1-of-2.jsonl")).unwrap();
    let names = |rs: &[Row]| rs.iter().map(|r| r.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(&a), ["sphere", "blob"]);
    assert_eq!(names(&b), ["torus"]);
    assert!(!out.join("index.jsonl").exists());

    // A symbolic link where a model's folder goes is refused, not followed out of OUTDIR.
    #[cfg(unix)]
    {
        let elsewhere = tmpdir("batch-elsewhere");
        let o2 = tmpdir("batch-link");
        std::os::unix::fs::symlink(&elsewhere, o2.join("sphere")).unwrap();
        let o2_s = o2.display().to_string();
        let o = linedraw(&[
            "batch",
            "builtin:sphere",
            "-o",
            &o2_s,
            "--views",
            "2",
            "--size",
            "64x48",
            "--format",
            "svg",
        ]);
        assert_eq!(code(&o), 2);
        let rs = rows(&o2);
        assert!(
            rs.iter()
                .all(|r| r.error.as_deref().unwrap().contains("symbolic link"))
        );
        assert_eq!(
            std::fs::read_dir(&elsewhere).unwrap().count(),
            0,
            "nothing written through it"
        );
        std::fs::remove_dir_all(&o2).unwrap();
        std::fs::remove_dir_all(&elsewhere).unwrap();
    }
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn two_runs_of_the_same_batch_at_once_leave_one_whole_set() {
    let out = tmpdir("batch-twice");
    let o_s = out.display().to_string();
    let args = [
        "batch",
        "builtin:sphere",
        "builtin:torus",
        "-o",
        &o_s,
        "--views",
        "4",
        "--size",
        "160x100",
        "--format",
        "png,svg,npz",
        "--force",
    ];
    let spawn = || {
        std::process::Command::new(env!("CARGO_BIN_EXE_linedraw"))
            .args(args)
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap()
    };
    let (mut a, mut b) = (spawn(), spawn());
    assert!(a.wait().unwrap().success() && b.wait().unwrap().success());
    let rs = rows(&out);
    assert_eq!(rs.len(), 8);
    for r in &rs {
        assert_eq!(r.status, Status::Ok);
        // Each file whole: the PNG decodes, the row beside it parses and names its files.
        let png = std::fs::read(out.join(&r.files[0])).unwrap();
        let mut dec = png::Decoder::new(std::io::Cursor::new(png))
            .read_info()
            .unwrap();
        let mut buf = vec![0; dec.output_buffer_size()];
        dec.next_frame(&mut buf).unwrap();
        let side = std::fs::read_to_string(out.join(&r.name).join(format!("v{:03}.json", r.view)));
        assert_eq!(Row::from_json(&side.unwrap()).unwrap().files, r.files);
    }
    let all = files(&out);
    assert_eq!(all.len(), 1 + 8 * 4, "{all:?}");
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn a_changed_model_file_is_redrawn() {
    let dir = tmpdir("batch-changed");
    let off = dir.join("octa.off");
    let octa = |s: f32| {
        format!(
            "OFF\n6 8 0\n{s} 0 0\n-{s} 0 0\n0 {s} 0\n0 -{s} 0\n0 0 {s}\n0 0 -{s}\n\
             3 0 2 4\n3 2 1 4\n3 1 3 4\n3 3 0 4\n3 2 0 5\n3 1 2 5\n3 3 1 5\n3 0 3 5\n"
        )
    };
    std::fs::write(&off, octa(1.0)).unwrap();
    let (o_s, f_s) = (
        dir.join("out").display().to_string(),
        off.display().to_string(),
    );
    let args = [
        "batch", &f_s, "-o", &o_s, "--views", "2", "--size", "64x48", "--format", "svg",
    ];
    assert_eq!(code(&linedraw(&args)), 0);
    assert_eq!(code(&linedraw(&args)), 0);
    assert!(
        rows(&dir.join("out"))
            .iter()
            .all(|r| r.status == Status::Skipped)
    );
    // Another file under the same name: drawn again.
    std::fs::write(&off, octa(2.5)).unwrap();
    assert_eq!(code(&linedraw(&args)), 0);
    let rs = rows(&dir.join("out"));
    assert!(
        rs.iter().all(|r| r.status == Status::Ok && !r.resumed),
        "{rs:?}"
    );
    assert!(
        rs[0]
            .input
            .as_deref()
            .unwrap()
            .starts_with(&format!("{}:", octa(2.5).len()))
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
