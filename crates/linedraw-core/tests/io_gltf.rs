//! glTF 2.0 input against answers known independently: positions written by the tests' own
//! builder, transforms worked out by hand, the specification's strip and fan rules, welding to
//! a closed cube, material groups, and the FlightHelmet sample's published figures.

#[path = "common/gltf_builder.rs"]
mod gltf_builder;

use glam::Vec3;
use gltf_builder::*;
use linedraw_core::extract::{ExtractParams, extract_view};
use linedraw_core::io::{Format, GltfStats, LoadReport, load_bytes_with_report, load_with_report};
use linedraw_core::view::FieldParams;
use linedraw_core::view::camera::Viewpoint;
use linedraw_core::{LineSet, LineType, Mesh, Surface, View};
use linedraw_models::model_path;
use serde_json::json;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("linedraw-io-gltf-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Loads a file built in memory as a `.gltf` with a data URI.
fn load_data_uri(g: &Gltf) -> (Mesh, LoadReport) {
    load_bytes_with_report(&g.data_uri(), Format::Gltf, Path::new("test.gltf"))
        .unwrap_or_else(|e| panic!("{e}"))
}

fn stats(r: &LoadReport) -> GltfStats {
    r.gltf.expect("glTF stats")
}

fn v(p: [f32; 3]) -> Vec3 {
    Vec3::from_array(p)
}

/// Six times the signed volume enclosed by the faces (positive when they are counter-clockwise
/// seen from outside).
fn signed_volume6(m: &Mesh) -> f64 {
    m.faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|i| m.positions[i as usize].as_dvec3());
            a.dot(b.cross(c))
        })
        .sum()
}

#[test]
fn tetrahedron_round_trips_in_all_three_containers() {
    let (p, f) = tetrahedron();
    let g = tetra_file(json!({}));
    let expected = Mesh::new(p.iter().copied().map(v).collect(), f.clone());
    let d = dir();
    let glb_path = d.join("tetra.glb");
    std::fs::write(&glb_path, g.glb()).unwrap();
    let uri_path = d.join("tetra-data.gltf");
    std::fs::write(&uri_path, g.data_uri()).unwrap();
    let ext_path = g.write_external(&d, "tetra-ext");
    // An unknown extension: found by its contents.
    let detected = d.join("tetra.model");
    std::fs::write(&detected, g.glb()).unwrap();
    let detected_json = d.join("tetra-json.model");
    std::fs::write(&detected_json, g.data_uri()).unwrap();
    for path in [glb_path, uri_path, ext_path, detected, detected_json] {
        let (m, r) = load_with_report(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(m, expected, "{}", path.display());
        assert_eq!(
            stats(&r),
            GltfStats {
                primitives: 1,
                instances: 1,
                materials: 0,
                vertices_before_weld: 4,
                vertices_after_weld: 4,
                skipped_primitives: 0,
            }
        );
        assert!(r.notes.is_empty(), "{:?}", r.notes);
    }
    assert!((signed_volume6(&expected) - 16.0).abs() < 1e-9);
}

#[test]
fn every_index_type_and_strided_views_read_the_same() {
    let (p, f) = tetrahedron();
    for ct in [UNSIGNED_BYTE, UNSIGNED_SHORT, UNSIGNED_INT] {
        let mut g = Gltf::default();
        // Positions interleaved with a 4-byte tag, stride 16.
        let bytes: Vec<u8> = p
            .iter()
            .flat_map(|q| {
                q.iter()
                    .flat_map(|c| c.to_le_bytes())
                    .chain(0xdead_beef_u32.to_le_bytes())
            })
            .collect();
        let view = g.view(&bytes, Some(16));
        let pos = g.accessor(
            json!({"bufferView": view, "componentType": FLOAT, "count": 4,
            "type": "VEC3"}),
        );
        let idx = g.indices(&f.concat(), ct);
        let m = g.mesh(vec![
            json!({"attributes": {"POSITION": pos}, "indices": idx}),
        ]);
        let n = g.node(json!({ "mesh": m }));
        g.scene = Some(vec![n]);
        let (mesh, _) = load_data_uri(&g);
        assert_eq!(mesh.positions, p.iter().copied().map(v).collect::<Vec<_>>());
        assert_eq!(mesh.faces, f, "component type {ct}");
    }
}

#[test]
fn node_transforms_compose_down_the_hierarchy() {
    let (p, f) = tetrahedron();
    let mut g = Gltf::default();
    let pos = g.positions(&p);
    let idx = g.indices(&f.concat(), UNSIGNED_SHORT);
    let m = g.mesh(vec![
        json!({"attributes": {"POSITION": pos}, "indices": idx}),
    ]);
    // Child: matrix (column-major) scaling x by 3 and translating by (0, 0, 5).
    let child = g.node(
        json!({"mesh": m, "matrix": [3.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0,
        0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 5.0, 1.0]}),
    );
    // Parent: T (1, 2, 3) · R (90° about z) · S 2.
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let parent = g.node(json!({"children": [child], "translation": [1.0, 2.0, 3.0],
        "rotation": [0.0, 0.0, h, h], "scale": [2.0, 2.0, 2.0]}));
    g.scene = Some(vec![parent]);
    let (mesh, r) = load_data_uri(&g);
    // By hand: M (x, y, z) = (3x, y, z + 5); S: (6x, 2y, 2z + 10); R: (x, y) -> (-y, x), so
    // (-2y, 6x, 2z + 10); T: (1 - 2y, 2 + 6x, 2z + 13).
    let want: Vec<Vec3> = p
        .iter()
        .map(|&[x, y, z]| Vec3::new(1.0 - 2.0 * y, 2.0 + 6.0 * x, 2.0 * z + 13.0))
        .collect();
    assert_eq!(mesh.positions.len(), 4);
    for (a, b) in mesh.positions.iter().zip(&want) {
        assert!((*a - *b).length() < 1e-5, "{a} vs {b}");
    }
    // A proper transform (det = +12 · 8 > 0) keeps the winding: volume scaled by 3 · 8.
    assert_eq!(mesh.faces, f);
    assert!((signed_volume6(&mesh) - 16.0 * 24.0).abs() < 1e-3);
    assert_eq!(stats(&r).instances, 1);
}

#[test]
fn a_mirroring_node_keeps_the_faces_counter_clockwise() {
    for node in [
        json!({"scale": [-1.0, 1.0, 1.0]}),
        json!({"matrix": [1.0, 0.0, 0.0, 0.0, 0.0, -2.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0,
            0.0, 0.0, 0.0, 1.0]}),
    ] {
        let (mesh, _) = load_data_uri(&tetra_file(node.clone()));
        let vol = signed_volume6(&mesh);
        let scale = if node.get("scale").is_some() {
            1.0
        } else {
            2.0
        };
        assert!(
            (vol - 16.0 * scale).abs() < 1e-4,
            "{node}: six times the signed volume {vol}"
        );
    }
}

#[test]
fn a_mesh_placed_by_two_nodes_is_expanded_twice() {
    let (p, f) = tetrahedron();
    let mut g = Gltf::default();
    let pos = g.positions(&p);
    let idx = g.indices(&f.concat(), UNSIGNED_SHORT);
    let m = g.mesh(vec![
        json!({"attributes": {"POSITION": pos}, "indices": idx}),
    ]);
    let a = g.node(json!({"mesh": m, "translation": [10.0, 0.0, 0.0]}));
    let b = g.node(json!({"mesh": m, "translation": [-10.0, 0.0, 0.0]}));
    g.scene = Some(vec![a, b]);
    let (mesh, r) = load_data_uri(&g);
    assert_eq!(mesh.faces.len(), 8);
    assert_eq!(mesh.positions.len(), 8);
    for (i, q) in p.iter().enumerate() {
        assert_eq!(mesh.positions[i], v(*q) + Vec3::X * 10.0);
        assert_eq!(mesh.positions[4 + i], v(*q) - Vec3::X * 10.0);
    }
    let second: Vec<[u32; 3]> = f.iter().map(|t| t.map(|i| i + 4)).collect();
    assert_eq!(mesh.faces[4..], second[..]);
    let s = stats(&r);
    assert_eq!((s.primitives, s.instances), (1, 2));
    assert_eq!((s.vertices_before_weld, s.vertices_after_weld), (8, 8));
}

#[test]
fn gpu_instancing_places_one_copy_per_instance() {
    let mut g = tetra_file(json!({}));
    let t: Vec<u8> = [[0.0f32, 0.0, 0.0], [5.0, 0.0, 0.0], [0.0, 7.0, 0.0]]
        .iter()
        .flatten()
        .flat_map(|c| c.to_le_bytes())
        .collect();
    let view = g.view(&t, None);
    let acc = g.accessor(
        json!({"bufferView": view, "componentType": FLOAT, "count": 3,
        "type": "VEC3"}),
    );
    g.nodes[0]["extensions"] =
        json!({"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": acc}}});
    let (mesh, r) = load_data_uri(&g);
    assert_eq!(mesh.faces.len(), 12);
    assert_eq!(stats(&r).instances, 3);
    let (p, _) = tetrahedron();
    assert_eq!(mesh.positions[4 + 2], v(p[2]) + Vec3::X * 5.0);
    assert_eq!(mesh.positions[8 + 3], v(p[3]) + Vec3::Y * 7.0);
}

#[test]
fn strips_and_fans_follow_the_specification_and_points_and_lines_are_skipped() {
    let p: Vec<[f32; 3]> = (0..5).map(|i| [i as f32, (i * i) as f32, 0.0]).collect();
    let mut g = Gltf::default();
    let pos = g.positions(&p);
    let strip = g.indices(&[0, 1, 2, 3, 4], UNSIGNED_BYTE);
    let fan = g.indices(&[0, 1, 2, 3], UNSIGNED_BYTE);
    let m = g.mesh(vec![
        json!({"attributes": {"POSITION": pos}, "indices": strip, "mode": 5}),
        json!({"attributes": {"POSITION": pos}, "indices": fan, "mode": 6}),
        json!({"attributes": {"POSITION": pos}, "mode": 0}),
        json!({"attributes": {"POSITION": pos}, "indices": fan, "mode": 1}),
        // No indices: vertices 0..n in order; 5 vertices as a strip.
        json!({"attributes": {"POSITION": pos}, "mode": 5}),
    ]);
    let n = g.node(json!({ "mesh": m }));
    g.scene = Some(vec![n]);
    let (mesh, r) = load_data_uri(&g);
    // glTF 2.0 section 3.7.2.1: strip p_i = {v_i, v_{i+(1+i%2)}, v_{i+(2-i%2)}}; fan
    // p_i = {v_{i+1}, v_{i+2}, v_0}.
    let strip_tris = [[0, 1, 2], [1, 3, 2], [2, 3, 4]];
    let fan_tris = [[1, 2, 0], [2, 3, 0]];
    let mut want = strip_tris.to_vec();
    want.extend(fan_tris);
    want.extend(strip_tris);
    assert_eq!(mesh.faces, want);
    assert_eq!(
        mesh.positions.len(),
        5,
        "all primitives share the welded vertices"
    );
    let s = stats(&r);
    assert_eq!((s.primitives, s.skipped_primitives), (3, 2));
    // One POSITION accessor shared by the three triangle primitives.
    assert_eq!(s.vertices_before_weld, 5);
    assert!(
        r.notes
            .iter()
            .any(|n| n.contains("primitive 2") && n.contains("POINTS"))
    );
    assert!(
        r.notes
            .iter()
            .any(|n| n.contains("primitive 3") && n.contains("LINES"))
    );
}

/// A unit cube [0, 1]³ as glTF stores it: four vertices per face (split at every corner, as
/// for per-face normals), two triangles each, outward; face `k`'s material is `materials[k]`
/// (one primitive per face).
fn split_cube(materials: [Option<usize>; 6]) -> Gltf {
    let mut g = Gltf::default();
    // Each face: axis, side, and four corners counter-clockwise seen from outside.
    let faces: [[[f32; 3]; 4]; 6] = [
        [
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
            [1.0, 0.0, 0.0],
        ], // z = 0
        [
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
            [0.0, 1.0, 1.0],
        ], // z = 1
        [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 0.0, 1.0],
            [0.0, 0.0, 1.0],
        ], // y = 0
        [
            [0.0, 1.0, 0.0],
            [0.0, 1.0, 1.0],
            [1.0, 1.0, 1.0],
            [1.0, 1.0, 0.0],
        ], // y = 1
        [
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 1.0, 1.0],
            [0.0, 1.0, 0.0],
        ], // x = 0
        [
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [1.0, 1.0, 1.0],
            [1.0, 0.0, 1.0],
        ], // x = 1
    ];
    let p: Vec<[f32; 3]> = faces.iter().flatten().copied().collect();
    let pos = g.positions(&p);
    let mut prims = Vec::new();
    for (k, mat) in materials.iter().enumerate() {
        let b = 4 * k as u32;
        let idx = g.indices(&[b, b + 1, b + 2, b, b + 2, b + 3], UNSIGNED_SHORT);
        let mut prim = json!({"attributes": {"POSITION": pos}, "indices": idx});
        if let Some(m) = mat {
            prim["material"] = json!(m);
        }
        prims.push(prim);
    }
    g.materials = materials.iter().flatten().map(|m| m + 1).max().unwrap_or(0);
    let m = g.mesh(prims);
    let n = g.node(json!({ "mesh": m }));
    g.scene = Some(vec![n]);
    g
}

#[test]
fn a_cube_split_at_every_corner_welds_to_a_closed_surface() {
    let (mesh, r) = load_data_uri(&split_cube([None; 6]));
    assert_eq!(mesh.positions.len(), 8);
    assert_eq!(mesh.faces.len(), 12);
    let s = stats(&r);
    // One POSITION accessor shared by the six primitives: 24 vertices, welded to 8.
    assert_eq!((s.vertices_before_weld, s.vertices_after_weld), (24, 8));
    assert_eq!(mesh.groups, None, "one group (no material): no groups");
    // The eight distinct corners of the cube, numbered in order of first appearance.
    let corners: BTreeSet<[u32; 3]> = mesh
        .positions
        .iter()
        .map(|p| p.to_array().map(|c| c as u32))
        .collect();
    assert_eq!(corners.len(), 8);
    assert_eq!(
        mesh.positions[..4],
        [Vec3::ZERO, Vec3::Y, Vec3::new(1.0, 1.0, 0.0), Vec3::X]
    );
    let surf = Surface::prepare(mesh.clone());
    let t = surf.topology();
    assert_eq!(t.boundary_edges, 0);
    assert_eq!(t.nonmanifold_edges, 0);
    assert_eq!(t.edge_count(), 18);
    assert_eq!(t.components(surf.faces()), 1);
    assert!((signed_volume6(&mesh) - 6.0).abs() < 1e-6);
}

#[test]
fn two_materials_give_two_groups_and_material_lines_around_the_top() {
    // The top face (y = 1) has material 1, every other face material 0.
    let mut mats = [Some(0); 6];
    mats[3] = Some(1);
    let (mesh, r) = load_data_uri(&split_cube(mats));
    assert_eq!(stats(&r).materials, 2);
    let groups = mesh.groups.clone().expect("groups");
    assert_eq!(groups, vec![0, 0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0]);
    let s = Surface::prepare(mesh);
    let ep = ExtractParams {
        lines: LineSet::only(LineType::Material),
        ..ExtractParams::default()
    };
    let view = View::of(&s, Viewpoint::Eye(Vec3::new(3.0, 4.0, 5.0)));
    let segs = extract_view(&s, &view, FieldParams::default(), &ep);
    // The four edges of the square y = 1, each once, along its mesh edge.
    let mut found = BTreeSet::new();
    for g in &segs {
        assert_eq!(g.kind, LineType::Material);
        let key = |p: Vec3| p.to_array().map(|c| c as i32);
        let (a, b) = (key(g.p[0]), key(g.p[1]));
        assert!(found.insert((a.min(b), a.max(b))), "edge emitted twice");
    }
    let want: BTreeSet<([i32; 3], [i32; 3])> = [
        ([0, 1, 0], [0, 1, 1]),
        ([0, 1, 1], [1, 1, 1]),
        ([1, 1, 0], [1, 1, 1]),
        ([0, 1, 0], [1, 1, 0]),
    ]
    .into_iter()
    .collect();
    assert_eq!(found, want);
}

#[test]
fn a_skinned_mesh_is_drawn_in_its_bind_pose_without_its_node_transform() {
    let mut g = tetra_file(json!({"translation": [100.0, 0.0, 0.0], "skin": 0}));
    g.extra.insert("skins".into(), json!([{"joints": [0]}]));
    let (mesh, r) = load_data_uri(&g);
    let (p, _) = tetrahedron();
    assert_eq!(mesh.positions, p.iter().copied().map(v).collect::<Vec<_>>());
    assert!(r.notes.iter().any(|n| n.contains("bind pose")));
}

#[test]
fn without_scenes_every_root_node_is_drawn() {
    let (p, f) = tetrahedron();
    let mut g = Gltf::default();
    let pos = g.positions(&p);
    let idx = g.indices(&f.concat(), UNSIGNED_SHORT);
    let m = g.mesh(vec![
        json!({"attributes": {"POSITION": pos}, "indices": idx}),
    ]);
    let child = g.node(json!({"mesh": m, "translation": [0.0, 0.0, 4.0]}));
    g.node(json!({"children": [child]}));
    g.node(json!({"mesh": m}));
    g.scene = None;
    let (mesh, r) = load_data_uri(&g);
    assert_eq!(stats(&r).instances, 2);
    assert_eq!(mesh.positions[0], v(p[0]) + Vec3::Z * 4.0);
    assert_eq!(mesh.positions[4], v(p[0]));
}

#[test]
fn sparse_positions_replace_their_rows() {
    let (p, f) = tetrahedron();
    let mut g = tetra_file(json!({}));
    let idx = g.view(&[3u8, 0, 0, 0], None);
    let vals: Vec<u8> = [0.0f32, 0.0, 9.0]
        .iter()
        .flat_map(|c| c.to_le_bytes())
        .collect();
    let vals = g.view(&vals, None);
    g.accessors[0]["sparse"] = json!({"count": 1,
        "indices": {"bufferView": idx, "componentType": UNSIGNED_BYTE},
        "values": {"bufferView": vals}});
    let (mesh, _) = load_data_uri(&g);
    let mut want: Vec<Vec3> = p.iter().copied().map(v).collect();
    want[3] = Vec3::new(0.0, 0.0, 9.0);
    assert_eq!(mesh.positions, want);
    assert_eq!(mesh.faces, f);
}

#[test]
fn flight_helmet_matches_its_published_figures() {
    let Some(path) = model_path("gltf/FlightHelmet/FlightHelmet.gltf") else {
        return;
    };
    let (mesh, r) = load_with_report(&path).unwrap_or_else(|e| panic!("{e}"));
    let s = stats(&r);
    // ../shared/models/README.md: 6 meshes, 6 primitives, 6 nodes, 6 materials, 55,392
    // vertices as stored, 94,722 triangles, bounding box (-0.2036, 0, -0.1715) to
    // (0.1629, 0.716, 0.2).
    assert_eq!(mesh.faces.len(), 94_722);
    assert_eq!((s.primitives, s.instances, s.materials), (6, 6, 6));
    assert_eq!(s.vertices_before_weld, 55_392);
    assert_eq!(s.vertices_after_weld, mesh.positions.len());
    let groups: BTreeSet<u32> = mesh.groups.iter().flatten().copied().collect();
    assert_eq!(groups, (0..6).collect());
    let (lo, hi) = mesh.positions.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let near = |a: Vec3, b: Vec3| (a - b).abs().max_element() < 1e-3;
    assert!(near(lo, Vec3::new(-0.2036, 0.0, -0.1715)), "{lo}");
    assert!(near(hi, Vec3::new(0.1629, 0.716, 0.2)), "{hi}");
    // Welding closes the UV seams: fewer vertices and far fewer than the 15,826 boundary
    // edges of the file as stored.
    let surf = Surface::prepare(mesh);
    let t = surf.topology();
    eprintln!(
        "FlightHelmet: {} vertices after welding (55,392 before), {} boundary edges, {} components",
        s.vertices_after_weld,
        t.boundary_edges,
        t.components(surf.faces())
    );
    assert!(s.vertices_after_weld < 55_392);
    assert!(t.boundary_edges < 15_826);
}

#[test]
fn external_buffers_are_found_relative_to_the_file_with_percent_escapes() {
    let d = dir().join("external-escapes");
    let bins = d.join("bins");
    std::fs::create_dir_all(d.join("scene")).unwrap();
    std::fs::create_dir_all(&bins).unwrap();
    let g = tetra_file(json!({}));
    std::fs::write(bins.join("my mesh.bin"), &g.bin).unwrap();
    let p = d.join("scene").join("t.gltf");
    let j = g.json(Some("../bins/my%20mesh.bin".into()));
    std::fs::write(&p, serde_json::to_vec(&j).unwrap()).unwrap();
    let (m, _) = load_with_report(&p).unwrap_or_else(|e| panic!("{e}"));
    let (pos, f) = tetrahedron();
    assert_eq!(m, Mesh::new(pos.into_iter().map(v).collect(), f));
}

#[test]
fn glb_json_padded_with_nuls_loads() {
    let g = tetra_file(json!({}));
    let mut j = serde_json::to_vec(&g.json(None)).unwrap();
    // 1 to 4 NULs up to a multiple of 4 bytes, so that the container adds no spaces.
    let pad = 4 - j.len() % 4;
    j.extend(std::iter::repeat_n(0u8, pad));
    let glb = glb(&j, Some(&g.bin));
    let (m, _) = load_bytes_with_report(&glb, Format::Gltf, Path::new("t.glb")).unwrap();
    assert_eq!(m.faces.len(), 4);
}

#[test]
fn large_external_buffers_are_mapped_and_checked_against_their_length() {
    use linedraw_core::io::FileBytes;
    let d = dir().join("external-large");
    std::fs::create_dir_all(&d).unwrap();
    // The tetrahedron with its buffer padded past the size from which files are mapped.
    let mut g = tetra_file(json!({}));
    g.bin.resize(FileBytes::MAP_FROM as usize + 4096, 0xA5);
    let p = g.write_external(&d, "tetra-large");
    let (m, _) = load_with_report(&p).unwrap_or_else(|e| panic!("{e}"));
    let (pos, f) = tetrahedron();
    assert_eq!(m, Mesh::new(pos.into_iter().map(v).collect(), f));
    // A longer file is read up to the declared byteLength; a shorter one is an error that
    // names the file and both lengths.
    let bin = d.join("tetra-large.bin");
    let mut longer = g.bin.clone();
    longer.extend_from_slice(&[7; 1000]);
    std::fs::write(&bin, &longer).unwrap();
    assert_eq!(load_with_report(&p).unwrap().0.faces.len(), 4);
    std::fs::write(&bin, &g.bin[..g.bin.len() - 1]).unwrap();
    let e = load_with_report(&p).unwrap_err().to_string();
    assert!(
        e.contains("tetra-large.bin") && e.contains(&format!("{}", g.bin.len())),
        "{e}"
    );
}

/// The tetrahedron's corners as `KHR_mesh_quantization` stores them: components of type `ct`
/// (normalized or not), each vertex padded to a multiple of 4 bytes, under a node whose scale
/// and translation undo the quantization. Returns the file and the positions the
/// specification gives (its conversion, then the node transform in f64, rounded to f32).
fn quantized_tetra(ct: u32, normalized: bool, declare: bool) -> (Gltf, Vec<Vec3>) {
    let (_, f) = tetrahedron();
    // Per type: the extremes of its range, zero and an odd value, as the four corners.
    let (q, size, max): ([[i32; 3]; 4], usize, f64) = match ct {
        BYTE => (
            [[127, -128, 0], [-127, 5, 127], [0, 0, -1], [33, -64, 100]],
            1,
            127.0,
        ),
        UNSIGNED_BYTE => (
            [[255, 0, 128], [1, 254, 17], [0, 0, 255], [99, 200, 3]],
            1,
            255.0,
        ),
        SHORT => (
            [
                [32767, -32768, 0],
                [-32767, 5, 12345],
                [0, 0, -1],
                [333, -6400, 1000],
            ],
            2,
            32767.0,
        ),
        _ => (
            [
                [65535, 0, 32768],
                [1, 65534, 17],
                [0, 0, 65535],
                [999, 40000, 3],
            ],
            2,
            65535.0,
        ),
    };
    let stride = (3 * size).next_multiple_of(4);
    let bytes: Vec<u8> = q
        .iter()
        .flat_map(|row| {
            let mut b: Vec<u8> = row
                .iter()
                .flat_map(|&c| {
                    if size == 1 {
                        vec![c as u8]
                    } else {
                        (c as u16).to_le_bytes().to_vec()
                    }
                })
                .collect();
            b.resize(stride, 0);
            b
        })
        .collect();
    let mut g = Gltf::default();
    let view = g.view(&bytes, Some(stride));
    let pos = g.accessor(json!({"bufferView": view, "componentType": ct, "count": 4,
        "type": "VEC3", "normalized": normalized}));
    let idx = g.indices(&f.concat(), UNSIGNED_SHORT);
    let m = g.mesh(vec![
        json!({"attributes": {"POSITION": pos}, "indices": idx}),
    ]);
    let (scale, offset) = ([0.25, 2.0, 1.0], [1.0, -3.0, 0.5]);
    let n = g.node(json!({"mesh": m, "scale": scale, "translation": offset}));
    g.scene = Some(vec![n]);
    if declare {
        g.extra
            .insert("extensionsUsed".into(), json!(["KHR_mesh_quantization"]));
        g.extra.insert(
            "extensionsRequired".into(),
            json!(["KHR_mesh_quantization"]),
        );
    }
    let expected = q
        .iter()
        .map(|row| {
            let c = |k: usize| {
                let x = row[k] as f64;
                let value = if normalized { (x / max).max(-1.0) } else { x };
                // The specification's conversion gives an f32; the node transform then
                // applies in f64 and is rounded to f32.
                (value as f32 as f64 * scale[k] + offset[k]) as f32
            };
            Vec3::new(c(0), c(1), c(2))
        })
        .collect();
    (g, expected)
}

#[test]
fn quantized_positions_are_converted_by_the_specification_rules() {
    for ct in [BYTE, UNSIGNED_BYTE, SHORT, UNSIGNED_SHORT] {
        for normalized in [true, false] {
            let (g, expected) = quantized_tetra(ct, normalized, true);
            let (mesh, r) = load_data_uri(&g);
            assert_eq!(
                mesh.positions, expected,
                "type {ct}, normalized {normalized}"
            );
            assert_eq!(mesh.faces, tetrahedron().1);
            // Required, and supported: no note that it was ignored.
            assert!(r.notes.is_empty(), "{:?}", r.notes);
        }
    }
    // Normalized signed minimums clamp to -1: the BYTE file's first corner's y is -128, so
    // -1 scaled by 2 and moved by -3.
    let (g, _) = quantized_tetra(BYTE, true, true);
    let (mesh, _) = load_data_uri(&g);
    assert_eq!(mesh.positions[0].y, -5.0);
}

#[test]
fn quantized_positions_without_the_extension_are_an_error_naming_it() {
    let (g, _) = quantized_tetra(UNSIGNED_SHORT, true, false);
    let e = load_bytes_with_report(&g.data_uri(), Format::Gltf, Path::new("q.gltf"))
        .expect_err("integer positions without KHR_mesh_quantization");
    let msg = e.to_string();
    assert!(
        msg.contains("q.gltf")
            && msg.contains("accessor 0")
            && msg.contains("UNSIGNED_SHORT")
            && msg.contains("KHR_mesh_quantization"),
        "{msg}"
    );
}
