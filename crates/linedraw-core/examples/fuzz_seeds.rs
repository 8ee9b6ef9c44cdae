//! Writes the fuzz seeds into `DIR/<target>/`: the small valid files of every format that the
//! fuzz tests mutate (`tests/common/fuzz_seeds.rs`) and two small shapes, each written in every
//! format but glTF. `fuzz/seed.sh` runs it; see `fuzz/README.md`.
//!
//!     cargo run --release -p linedraw-core --example fuzz_seeds -- fuzz/seeds

#[path = "../tests/common/fuzz_seeds.rs"]
mod fuzz_seeds;
#[path = "../tests/common/gltf_builder.rs"]
mod gltf_builder;

use linedraw_core::io::write_ply;
use linedraw_core::mesh::shapes;
use std::fmt::Write as _;
use std::path::PathBuf;

/// The fuzz target that reads a file of this extension.
fn target(name: &str) -> &'static str {
    match name.rsplit('.').next() {
        Some("ply") => "ply",
        Some("obj") => "obj",
        Some("off") => "off",
        Some("stl") => "stl",
        _ => "gltf",
    }
}

/// A mesh as ASCII OBJ, OFF and STL.
fn as_text(mesh: &linedraw_core::Mesh) -> [(&'static str, String); 3] {
    let (mut obj, mut off, mut stl) = (String::new(), String::new(), String::from("solid s\n"));
    let _ = writeln!(off, "OFF\n{} {} 0", mesh.positions.len(), mesh.faces.len());
    for p in &mesh.positions {
        let _ = writeln!(obj, "v {} {} {}", p.x, p.y, p.z);
        let _ = writeln!(off, "{} {} {}", p.x, p.y, p.z);
    }
    for f in &mesh.faces {
        let _ = writeln!(obj, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1);
        let _ = writeln!(off, "3 {} {} {}", f[0], f[1], f[2]);
        stl.push_str("facet normal 0 0 0\nouter loop\n");
        for &i in f {
            let p = mesh.positions[i as usize];
            let _ = writeln!(stl, "vertex {} {} {}", p.x, p.y, p.z);
        }
        stl.push_str("endloop\nendfacet\n");
    }
    stl.push_str("endsolid s\n");
    [("obj", obj), ("off", off), ("stl", stl)]
}

fn main() -> std::io::Result<()> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "fuzz/seeds".into()),
    );
    let mut files = fuzz_seeds::all()
        .into_iter()
        .map(|(name, bytes)| (name.to_string(), bytes))
        .collect::<Vec<_>>();
    // Small closed shapes (an icosahedron, a coarse torus), each in every format.
    for (name, mesh) in [
        ("icosahedron", shapes::icosphere(1.0, 0)),
        ("torus", shapes::torus(1.0, 0.4, 6, 4)),
    ] {
        files.push((format!("{name}.ply"), write_ply(&mesh)));
        for (ext, text) in as_text(&mesh) {
            files.push((format!("{name}.{ext}"), text.into_bytes()));
        }
    }
    for (name, bytes) in files {
        let d = dir.join(target(&name));
        std::fs::create_dir_all(&d)?;
        std::fs::write(d.join(&name), bytes)?;
    }
    println!("fuzz seeds written under {}", dir.display());
    Ok(())
}
