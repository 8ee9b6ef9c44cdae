//! The shared meshes (`shared/models/`) load with the counts of their README rows, and the
//! files in `originals/` load to the same meshes as their processed twins (or to the exact
//! relation the README states). Skipped, with a message, where the meshes are absent.

use linedraw_core::Mesh;
use linedraw_core::io::load;
use linedraw_models::{SHARED_MODELS, model_path, models_dir, shared_model};

fn unreferenced(m: &Mesh) -> usize {
    let mut used = vec![false; m.positions.len()];
    for f in &m.faces {
        for &i in f {
            used[i as usize] = true;
        }
    }
    used.iter().filter(|u| !**u).count()
}

fn load_model(name: &str) -> Option<Mesh> {
    let path = model_path(name)?;
    Some(load(&path).unwrap_or_else(|e| panic!("{name}: {e}")))
}

#[test]
fn readme_table_is_copied_exactly() {
    let Some(dir) = models_dir() else {
        eprintln!("skipping: models directory not found (set LINEDRAW_MODELS)");
        return;
    };
    let Ok(readme) = std::fs::read_to_string(dir.join("README.md")) else {
        eprintln!("skipping: README.md not found in {}", dir.display());
        return;
    };
    let num = |s: &str| s.trim().replace(',', "").parse::<usize>().ok();
    let mut rows = Vec::new();
    for line in readme.lines().filter(|l| l.starts_with('|')) {
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        if cells.len() < 7 {
            continue;
        }
        let Some(nums) = cells[1..7]
            .iter()
            .map(|c| num(c))
            .collect::<Option<Vec<_>>>()
        else {
            continue; // the title and separator rows
        };
        rows.push((format!("{}.ply", cells[0]), nums));
    }
    assert_eq!(rows.len(), SHARED_MODELS.len(), "number of README rows");
    for ((file, n), m) in rows.iter().zip(SHARED_MODELS) {
        assert_eq!(file, m.file);
        let ours = [
            m.vertices,
            m.faces,
            m.unreferenced,
            m.boundary_edges,
            m.nonmanifold_edges,
            m.components,
        ];
        assert_eq!(n[..], ours[..], "{file}");
    }
}

#[test]
fn every_ply_in_the_models_directory_has_a_row() {
    let Some(dir) = models_dir() else {
        eprintln!("skipping: models directory not found (set LINEDRAW_MODELS)");
        return;
    };
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        if name.ends_with(".ply") {
            assert!(
                shared_model(&name).is_some(),
                "{name} has no SHARED_MODELS row"
            );
            n += 1;
        }
    }
    assert_eq!(n, SHARED_MODELS.len());
}

#[test]
fn shared_models_load_with_their_readme_counts() {
    for info in SHARED_MODELS {
        let Some(m) = load_model(info.file) else {
            continue;
        };
        assert_eq!(m.vertex_count(), info.vertices, "{} vertices", info.file);
        assert_eq!(m.face_count(), info.faces, "{} faces", info.file);
        assert_eq!(
            unreferenced(&m),
            info.unreferenced,
            "{} unreferenced",
            info.file
        );
        assert!(m.normals.is_none(), "{}: no normals stored", info.file);
        assert!(m.positions.iter().all(|p| p.is_finite()));
    }
}

#[test]
fn every_original_loads() {
    let Some(dir) = models_dir() else {
        eprintln!("skipping: models directory not found (set LINEDRAW_MODELS)");
        return;
    };
    let Ok(entries) = std::fs::read_dir(dir.join("originals")) else {
        eprintln!("skipping: no originals/ directory");
        return;
    };
    let mut n = 0;
    for e in entries {
        let path = e.unwrap().path();
        let m = load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            m.face_count() > 0 && m.vertex_count() > 0,
            "{}",
            path.display()
        );
        n += 1;
    }
    assert!(n >= 7, "expected the 7 originals of the README, found {n}");
}

/// Loads `originals/NAME` and its processed twin; positions must be bitwise equal.
fn twins(original: &str, processed: &str) -> Option<(Mesh, Mesh)> {
    let a = load_model(original)?;
    let b = load_model(processed)?;
    assert_eq!(
        a.vertex_count(),
        b.vertex_count(),
        "{original}: vertex count"
    );
    assert_eq!(a.face_count(), b.face_count(), "{original}: face count");
    let bits = |m: &Mesh| -> Vec<[u32; 3]> {
        m.positions
            .iter()
            .map(|p| p.to_array().map(f32::to_bits))
            .collect()
    };
    assert!(
        bits(&a) == bits(&b),
        "{original}: positions differ from {processed}"
    );
    Some((a, b))
}

#[test]
fn tristrips_unroll_to_exactly_the_faces_of_the_triangle_files() {
    for name in ["igea.ply", "cow.ply"] {
        let Some((strips, tris)) = twins(&format!("originals/{name}"), name) else {
            continue;
        };
        // Same triangles, same order, same first corner: nothing dropped, nothing reordered.
        assert!(strips.faces == tris.faces, "{name}: unrolled strips differ");
        // The strips alternate: a triangle from an even strip position is written
        // (s[i-1], s[i-2], s[i]); check that the file really exercises both cases.
        let flipped = tris
            .faces
            .windows(2)
            .filter(|w| w[0][1] == w[1][1] && w[0][2] == w[1][0])
            .count();
        assert!(flipped > tris.face_count() / 4, "{name}: {flipped}");
    }
}

#[test]
fn ascii_bunny_is_the_binary_bunny_with_faces_reversed() {
    let Some((orig, bin)) = twins("originals/stanford-bunny.ply", "stanford-bunny.ply") else {
        return;
    };
    // The original winds inward; the processed file swaps the last two corners of each face.
    assert!(orig.faces != bin.faces);
    for (i, (a, b)) in orig.faces.iter().zip(&bin.faces).enumerate() {
        assert_eq!([a[0], a[2], a[1]], *b, "face {i}");
    }
    assert_eq!(unreferenced(&orig), 1113);
}

#[test]
fn off_and_obj_originals_equal_their_twins() {
    for (orig, twin) in [
        ("originals/elephant.off", "elephant.ply"),
        ("originals/octopus.obj", "octopus.ply"),
        ("originals/spot.obj", "spot.ply"),
        ("originals/teapot.obj", "teapot.ply"),
    ] {
        let Some((a, b)) = twins(orig, twin) else {
            continue;
        };
        assert!(a.faces == b.faces, "{orig}: faces differ from {twin}");
    }
}

#[test]
fn missing_model_is_skipped_not_found() {
    // Unless LINEDRAW_REQUIRE_MODELS=1, where this panics by design.
    if std::env::var("LINEDRAW_REQUIRE_MODELS").is_ok_and(|v| v == "1") {
        return;
    }
    assert!(model_path("no-such-model.ply").is_none());
}
