//! A loader's notes reach the index rows: a glTF file whose points primitive is skipped says so
//! in every row of its drawings, and its triangles are still drawn.

use linedraw_batch::options::Settings;
use linedraw_batch::plan::expand;
use linedraw_batch::run::run_item;

/// A tetrahedron (4 vertices, 4 outward faces, u16 indices) and a POINTS primitive over the
/// same vertices, in one base64 buffer: 48 bytes of positions, then 24 bytes of indices.
const GLTF: &str = r#"{
  "asset": {"version": "2.0"},
  "scene": 0,
  "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [
    {"attributes": {"POSITION": 0}, "indices": 1},
    {"attributes": {"POSITION": 0}, "mode": 0}
  ]}],
  "buffers": [{"byteLength": 72, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAAAAAAAAAAAIA/AAACAAEAAAABAAMAAAADAAIAAQACAAMA"}],
  "bufferViews": [
    {"buffer": 0, "byteOffset": 0, "byteLength": 48},
    {"buffer": 0, "byteOffset": 48, "byteLength": 24}
  ],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
     "min": [0, 0, 0], "max": [1, 1, 1]},
    {"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"}
  ]
}"#;

#[test]
fn gltf_notes_are_in_every_row() {
    let dir = std::env::temp_dir().join(format!("linedraw-batch-notes-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let model = dir.join("tetra.gltf");
    std::fs::write(&model, GLTF).unwrap();
    let out = dir.join("out");
    let mut settings = Settings::DEFAULT;
    settings.set("views", "2").unwrap();
    settings.set("format", "svg").unwrap();
    settings.validate().unwrap();
    let items = expand(&[model.to_string_lossy().into_owned()]).unwrap();
    assert_eq!(items.len(), 1);
    let rows = run_item(&items[0], &settings, &out);
    assert_eq!(rows.len(), 2);
    for row in &rows {
        let json = row.to_json();
        assert!(json.contains("\"status\":\"ok\""), "{json}");
        assert_eq!(row.notes.len(), 1, "{json}");
        assert!(row.notes[0].contains("POINTS"), "{:?}", row.notes);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
