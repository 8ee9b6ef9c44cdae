//! glTF input from the command line: `info` prints the scene's counts, `render` draws a `.glb`,
//! and a truncated `.glb` is a non-zero exit whose message names the file.

mod common;
#[path = "../../linedraw-core/tests/common/gltf_builder.rs"]
mod gltf_builder;

use common::{linedraw, stdout, tmpdir};
use gltf_builder::tetra_file;
use linedraw_models::model_path;
use serde_json::json;

#[test]
fn info_prints_the_flight_helmet_counts() {
    let Some(p) = model_path("gltf/FlightHelmet/FlightHelmet.gltf") else {
        return;
    };
    let p = p.to_str().unwrap();
    let text = stdout(&linedraw(&["info", p]));
    // ../shared/models/README.md: 94,722 triangles, 6 primitives, 6 nodes, 6 materials,
    // 55,392 vertices as stored.
    for want in [
        "faces                 94722\n",
        "face groups           6\n",
        "gltf primitives       6\n",
        "gltf instances        6\n",
        "gltf materials        6\n",
        "vertices before weld  55392\n",
    ] {
        assert!(text.contains(want), "{want:?} not in\n{text}");
    }
    let doc: serde_json::Value =
        serde_json::from_str(&stdout(&linedraw(&["info", p, "--format", "json"]))).unwrap();
    let g = &doc["gltf"];
    assert_eq!(g["primitives"], 6);
    assert_eq!(g["instances"], 6);
    assert_eq!(g["vertices_before_weld"], 55_392);
    assert_eq!(g["vertices_after_weld"], doc["vertices"]);
    assert_eq!(doc["faces"], 94_722);
}

#[test]
fn render_a_glb_to_svg_and_report_skipped_primitives() {
    let d = tmpdir("gltf-render");
    let mut g = tetra_file(json!({"rotation": [0.2, 0.3, 0.1, 0.927]}));
    // A second primitive of points, skipped with a note.
    let pos = g.meshes[0]["primitives"][0]["attributes"]["POSITION"].clone();
    g.meshes[0]["primitives"]
        .as_array_mut()
        .unwrap()
        .push(json!({"attributes": {"POSITION": pos}, "mode": 0}));
    let glb = d.join("tetra.glb");
    std::fs::write(&glb, g.glb()).unwrap();
    let svg = d.join("tetra.svg");
    let o = linedraw(&["render", glb.to_str().unwrap(), "-o", svg.to_str().unwrap()]);
    stdout(&o);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<?xml") || text.starts_with("<svg"),
        "{text:.80}"
    );
    assert!(text.contains("<path"), "no lines drawn");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("tetra.glb") && err.contains("POINTS skipped"),
        "{err}"
    );
    let info = stdout(&linedraw(&["info", glb.to_str().unwrap()]));
    assert!(info.contains("skipped primitives    1\n"), "{info}");
    assert!(info.contains("faces                 4\n"), "{info}");
}

#[test]
fn a_truncated_glb_fails_naming_the_file() {
    let d = tmpdir("gltf-truncated");
    let bytes = tetra_file(json!({})).glb();
    let glb = d.join("cut.glb");
    std::fs::write(&glb, &bytes[..bytes.len() - 20]).unwrap();
    let svg = d.join("cut.svg");
    let o = linedraw(&["render", glb.to_str().unwrap(), "-o", svg.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("cut.glb") && err.contains("GLB header"),
        "{err}"
    );
    assert!(!svg.exists(), "no output file for a bad input");
}
