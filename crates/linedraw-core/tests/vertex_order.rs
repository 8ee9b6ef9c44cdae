//! A surface whose vertices the preparation renumbered in order of first use
//! ([`linedraw_core::mesh::vertex_order`], [`Surface::prepare_in_first_use_order`]; `prepare`
//! does so from [`Surface::RENUMBER_MIN_VERTICES`]) gives the same values at each file vertex, the same
//! edges and the same lines, chains and drawings, bit for bit, as one prepared in the file's
//! order ([`Surface::prepare_in_file_order`]).

use glam::Vec3;
use linedraw_core::export::{ImageFormat, VectorSettings, export_image};
use linedraw_core::extract::features::FEATURE_TYPES;
use linedraw_core::extract::{ExtractParams, extract_view};
use linedraw_core::mesh::Mesh;
use linedraw_core::raster::DrawOptions;
use linedraw_core::vector::chain::chain_segments;
use linedraw_core::view::FieldParams;
use linedraw_core::{Camera, Light, LineSet, LineType, Surface, View, io};
use linedraw_models::model_path;

/// Every line type, in one extraction of an oblique view.
fn all_lines(s: &Surface, cam: &Camera) -> Vec<linedraw_core::Segment> {
    let b = *s.bsphere();
    let view = View::from_camera(cam, b.center, Light::HEADLIGHT);
    let lines: LineSet = LineSet::DEFAULT
        .iter()
        .chain(FEATURE_TYPES.iter())
        .chain([
            LineType::Crease,
            LineType::Material,
            LineType::Intersection,
            LineType::Silhouette,
        ])
        .collect();
    extract_view(
        s,
        &view,
        FieldParams::default(),
        &ExtractParams {
            lines,
            ..ExtractParams::default()
        },
    )
}

fn compare(name: &str, mesh: Mesh) {
    let a = Surface::prepare_in_first_use_order(mesh.clone());
    let b = Surface::prepare_in_file_order(mesh.clone());
    let ids = a
        .file_vertex_ids()
        .unwrap_or_else(|| panic!("{name} is renumbered"));
    assert!(b.file_vertex_ids().is_none());
    assert!(
        ids.iter().enumerate().any(|(v, &i)| v as u32 != i),
        "{name}: not the identity"
    );
    // Each file vertex: the same position and values.
    let order = a.vertices_in_file_order();
    let (va, vb) = (a.view_inputs(), b.view_inputs());
    for (i, &v) in order.iter().enumerate() {
        let v = v as usize;
        assert_eq!(ids[v] as usize, i);
        assert_eq!(a.positions()[v], mesh.positions[i], "{name} vertex {i}");
        assert_eq!(va.normal(v), vb.normal(i), "{name} vertex {i}");
        assert_eq!(va.pdir1(v), vb.pdir1(i), "{name} vertex {i}");
        assert_eq!(va.pdir2(v), vb.pdir2(i), "{name} vertex {i}");
        assert_eq!(va.curv1()[v], vb.curv1()[i], "{name} vertex {i}");
        assert_eq!(va.curv2()[v], vb.curv2()[i], "{name} vertex {i}");
        assert_eq!(va.dcurv(v), vb.dcurv(i), "{name} vertex {i}");
    }
    // Faces in the file's order, naming the same vertices; the same edges.
    for (fa, fm) in a.faces().iter().zip(&mesh.faces) {
        assert_eq!(fa.map(|v| ids[v as usize]), *fm);
    }
    let (ta, tb) = (a.topology(), b.topology());
    assert!(ta.face_edges == tb.face_edges, "{name}: edge ids differ");
    assert!(
        ta.edge_faces == tb.edge_faces,
        "{name}: edge face counts differ"
    );
    assert!(
        ta.boundary_sides == tb.boundary_sides,
        "{name}: boundary sides differ"
    );
    assert_eq!(a.bsphere().center, b.bsphere().center);
    assert_eq!(a.bsphere().radius, b.bsphere().radius);
    assert_eq!(a.feature_size(), b.feature_size(), "{name}");
    // The same lines, chains and drawings.
    let bs = *a.bsphere();
    let mut cam = Camera::rtsc_default(bs.center, bs.radius, 640, 480);
    cam.eye = bs.center + Vec3::new(3.0, 2.0, 4.0).normalize() * 5.0 * bs.radius;
    let (sa, sb) = (all_lines(&a, &cam), all_lines(&b, &cam));
    assert!(sa.len() > 100, "{name}: {} segments", sa.len());
    // (`assert!`, not `assert_eq!`: the lists are long to print.)
    assert!(sa == sb, "{name}: segments differ");
    let (ca, cb) = (
        chain_segments(&sa, a.topology(), a.faces()),
        chain_segments(&sb, b.topology(), b.faces()),
    );
    assert!(ca == cb, "{name}: chains differ");
    for format in [ImageFormat::Svg, ImageFormat::Png] {
        let draw = |s: &Surface, segs| {
            export_image(
                s,
                segs,
                &cam,
                &DrawOptions::default(),
                &VectorSettings::default(),
                format,
            )
            .expect("drawn")
            .bytes
        };
        assert!(draw(&a, &sa) == draw(&b, &sb), "{name}: {format:?} differs");
    }
}

#[test]
fn renumbered_shared_models_draw_as_in_file_order() {
    // Boundaries (bunny, teapot), self-intersections (teapot, hand), creases (fandisk), and a
    // closed scan numbered apart from its faces (elephant).
    for name in ["stanford-bunny", "teapot", "hand", "fandisk", "elephant"] {
        let Some(p) = model_path(&format!("{name}.ply")) else {
            eprintln!("skipped {name}: shared models not found");
            continue;
        };
        compare(name, io::load(&p).expect("loads"));
    }
}

#[test]
fn a_shuffled_open_shape_draws_as_in_file_order() {
    // A holed torus with its vertices shuffled, three of them used by no face.
    let m = linedraw_core::mesh::shapes::torus(1.0, 0.4, 48, 24);
    let mut faces = m.faces.clone();
    faces.retain(|f| f.iter().all(|&v| v % 97 != 5));
    let nv = m.positions.len() + 3;
    let mut perm: Vec<u32> = (0..nv as u32).collect();
    let mut q = 7u64;
    for i in (1..nv).rev() {
        q = q
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        perm.swap(i, (q >> 33) as usize % (i + 1));
    }
    let mut positions = vec![Vec3::new(9.0, 9.0, 9.0); nv];
    for (v, p) in m.positions.iter().enumerate() {
        positions[perm[v] as usize] = *p;
    }
    let faces = faces.iter().map(|f| f.map(|v| perm[v as usize])).collect();
    compare("shuffled torus", Mesh::new(positions, faces));
}

#[test]
fn prepare_renumbers_from_the_threshold_only() {
    // A grid whose faces use its vertices in reverse order: renumbered at the threshold,
    // not one vertex below it.
    for side in [511usize, 512] {
        let nv = side * side;
        let id = |i: usize, j: usize| (nv - 1 - (i * side + j)) as u32;
        let positions = (0..nv)
            .map(|k| {
                let (i, j) = ((nv - 1 - k) / side, (nv - 1 - k) % side);
                Vec3::new(i as f32, j as f32, ((i * j) % 7) as f32 * 0.1)
            })
            .collect();
        let mut faces = Vec::new();
        for i in 0..side - 1 {
            for j in 0..side - 1 {
                faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                faces.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        let s = Surface::prepare(Mesh::new(positions, faces));
        let renumbered = s.file_vertex_ids().is_some();
        assert_eq!(
            renumbered,
            nv >= Surface::RENUMBER_MIN_VERTICES,
            "{nv} vertices"
        );
    }
}
