//! The README's gallery is what `scripts/gallery.sh` makes: every command of its list runs,
//! and the README's table is the one the list gives (commands and file names).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;
use common::tmpdir;

/// The workspace root (where README.md and scripts/ are).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `scripts/gallery.sh --check` with this test's binary and the shared models, reading the
/// README at `readme`; `None` (after saying so) where the models are missing.
fn check(readme: &Path) -> Option<Output> {
    // The gallery's models: spot and FlightHelmet (CC0), besides the built-in shapes.
    let spot = linedraw_models::model_path("spot.ply")?;
    linedraw_models::model_path("gltf/FlightHelmet/FlightHelmet.gltf")?;
    let models = spot.parent().unwrap();
    Some(
        Command::new("bash")
            .arg(root().join("scripts/gallery.sh"))
            .arg("--check")
            .arg(env!("CARGO_BIN_EXE_linedraw"))
            .env("LINEDRAW_MODELS", models)
            .env("GALLERY_README", readme)
            .output()
            .expect("run bash"),
    )
}

#[test]
fn readme_gallery_is_what_the_script_makes_and_a_changed_table_fails() {
    let readme = root().join("README.md");
    let Some(o) = check(&readme) else {
        eprintln!("skipped: shared models not found (set LINEDRAW_MODELS)");
        return;
    };
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "gallery --check failed:\n{err}");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("matches"), "{out}");

    // The check compares: a README whose table shows another command fails, naming the line.
    let text = std::fs::read_to_string(&readme).unwrap();
    let changed = text.replacen(
        "--eye 5,1,2 --hidden dashed",
        "--eye 5,1,2 --hidden show",
        1,
    );
    assert_ne!(changed, text, "the README shows the dashed spot");
    let d = tmpdir("gallery");
    let copy = d.join("README.md");
    std::fs::write(&copy, changed).unwrap();
    let o = check(&copy).unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "a changed table passed:\n{err}");
    assert!(err.contains("--hidden show"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}
