//! Every shared model loads and prepares with the topology its README lists, and yields lines.

use linedraw_core::View;
use linedraw_core::extract::{ExtractParams, extract_view};
use linedraw_core::view::FieldParams;
use linedraw_core::view::camera::Viewpoint;
use linedraw_core::{LineType, Surface, io};
use linedraw_models::{SHARED_MODELS, model_path};

#[test]
fn shared_models_have_their_readme_topology_and_draw() {
    for info in SHARED_MODELS {
        let Some(path) = model_path(info.file) else {
            continue;
        };
        let mesh = io::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let s = Surface::prepare(mesh);
        let t = &s.topology();
        let got = (
            s.vertex_count(),
            s.face_count(),
            t.unreferenced_vertices,
            t.boundary_edges,
            t.nonmanifold_edges,
            t.components(s.faces()),
        );
        let want = (
            info.vertices,
            info.faces,
            info.unreferenced,
            info.boundary_edges,
            info.nonmanifold_edges,
            info.components,
        );
        assert_eq!(
            got, want,
            "{}: (vertices, faces, unreferenced, boundary, non-manifold, components)",
            info.file
        );
        // Every referenced vertex has finite curvature; the feature size is positive and at most
        // 0.05 r.
        for v in 0..s.vertex_count() {
            if !s.corner_lists().corners(v).is_empty() {
                assert!(
                    s.view_inputs().curv1()[v].is_finite()
                        && s.view_inputs().dcurv(v).iter().all(|d| d.is_finite()),
                    "{}: vertex {v}",
                    info.file
                );
            }
        }
        assert!(
            s.feature_size() > 0.0 && s.feature_size() <= 0.05 * s.bsphere().radius * 1.0001,
            "{}",
            info.file
        );
        // rtsc's default view shows contours, and boundaries where the mesh has them.
        let eye = s.bsphere().center + glam::Vec3::new(0.0, 0.0, 5.0 * s.bsphere().radius);
        let segs = extract_view(
            &s,
            &View::of(&s, Viewpoint::Eye(eye)),
            FieldParams::default(),
            &ExtractParams::default(),
        );
        assert!(
            segs.iter().any(|g| g.kind == LineType::Contour),
            "{}: no contours",
            info.file
        );
        let bdy = segs.iter().filter(|g| g.kind == LineType::Boundary).count();
        assert_eq!(
            bdy, info.boundary_edges,
            "{}: one boundary segment per boundary edge",
            info.file
        );
        for g in &segs {
            assert!(
                g.p.iter().all(|p| p.is_finite())
                    && g.alpha.iter().all(|a| (0.0..=1.0).contains(a)),
                "{}: {g:?}",
                info.file
            );
        }
    }
}
