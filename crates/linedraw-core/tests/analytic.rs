//! Analytic truth: curvature and lines of a sphere and a torus, whose exact answers are known.

use glam::Vec3;
use linedraw_core::View;
use linedraw_core::extract::{ExtractParams, extract_view};
use linedraw_core::mesh::shapes::{icosphere, torus};
use linedraw_core::view::FieldParams;
use linedraw_core::view::camera::Viewpoint;
use linedraw_core::{LineType, NO_EDGE, Surface};

/// Suggestive contours by their definition, without rtsc's default threshold.
const PURE: FieldParams = FieldParams {
    sug_thresh: 0.0,
    td: 0.0,
    ..FieldParams::DEFAULT
};

#[test]
fn sphere_curvature_is_one_over_radius() {
    let r = 1.5f32;
    let s = Surface::prepare(icosphere(r, 6));
    assert_eq!(s.face_count(), 81920);
    let c = s.view_inputs();
    for i in 0..s.vertex_count() {
        assert!(
            (c.curv1()[i] - 1.0 / r).abs() < 1e-3,
            "curv1[{i}] = {}",
            c.curv1()[i]
        );
        assert!(
            (c.curv2()[i] - 1.0 / r).abs() < 1e-3,
            "curv2[{i}] = {}",
            c.curv2()[i]
        );
        // The principal frame is orthonormal and tangent.
        let (n, d1, d2) = (c.normal(i), c.pdir1(i), c.pdir2(i));
        assert!(
            n.dot(d1).abs() < 1e-4 && d1.dot(d2).abs() < 1e-4 && (d1.length() - 1.0).abs() < 1e-4
        );
        assert!((n - s.positions()[i] / r).length() < 1e-4);
        // Constant curvature: its derivative vanishes.
        assert!(
            c.dcurv(i).iter().all(|d| d.abs() < 2e-2),
            "dcurv[{i}] = {:?}",
            c.dcurv(i)
        );
    }
    assert!((s.bsphere().radius - r).abs() < 1e-5 && s.bsphere().center.length() < 1e-5);
    // rtsc's feature size: min(0.01 / (1/r), 0.05 r).
    assert!((s.feature_size() - (0.01 * r).min(0.05 * r)).abs() < 1e-5);
}

#[test]
fn sphere_contour_is_the_exact_circle_and_there_are_no_suggestive_contours() {
    let r = 1.0f32;
    let d = 4.0f32;
    let s = Surface::prepare(icosphere(r, 6));
    let segs = extract_view(
        &s,
        &View::of(&s, Viewpoint::Eye(Vec3::new(0.0, 0.0, d))),
        FieldParams::default(),
        &ExtractParams::default(),
    );
    assert!(
        segs.iter().all(|g| g.kind == LineType::Contour),
        "a sphere has no suggestive contours"
    );
    // The contour generator seen from (0, 0, d): the circle z = r²/d, radius r sqrt(1 - r²/d²).
    let (z0, rho) = (r * r / d, r * (1.0 - r * r / (d * d)).sqrt());
    let mut length = 0.0;
    for g in &segs {
        for p in g.p {
            assert!((p.z - z0).abs() < 2e-3, "z = {} (expected {z0})", p.z);
            assert!((p.truncate().length() - rho).abs() < 2e-3);
        }
        // Contour ends lie on mesh edges (the kr ≥ 0 trim never cuts on a sphere).
        assert!(g.edge.iter().all(|&e| e != NO_EDGE) && g.alpha == [1.0, 1.0]);
        length += (g.p[1] - g.p[0]).length();
    }
    let circumference = std::f32::consts::TAU * rho;
    assert!(
        (length / circumference - 1.0).abs() < 0.01,
        "length {length} vs {circumference}"
    );
}

#[test]
fn torus_principal_curvatures() {
    let (big, small) = (2.0f32, 0.5f32);
    let s = Surface::prepare(torus(big, small, 256, 64));
    let c = s.view_inputs();
    let mut worst = 0.0f32;
    for (i, p) in s.positions().iter().enumerate() {
        // Around the tube: 1/r; along the ring: cos v / (R + r cos v), cos v = (ρ - R) / r.
        let rho = p.truncate().length();
        let cos_v = (rho - big) / small;
        let k_ring = cos_v / (big + small * cos_v);
        worst = worst
            .max((c.curv1()[i] - 1.0 / small).abs())
            .max((c.curv2()[i] - k_ring).abs());
        // pdir1 runs around the tube: perpendicular to the ring direction (-y, x, 0).
        let ring = Vec3::new(-p.y, p.x, 0.0).normalize();
        assert!(
            c.pdir1(i).dot(ring).abs() < 0.02,
            "vertex {i}: pdir1 {}",
            c.pdir1(i)
        );
    }
    assert!(worst < 0.02, "largest curvature error {worst}");
}

#[test]
fn oblique_torus_has_suggestive_contours_on_its_inner_side_only() {
    let (big, small) = (2.0f32, 0.6f32);
    let s = Surface::prepare(torus(big, small, 200, 60));
    let eye = Vec3::new(0.0, -7.0, 5.0);
    // The definition itself (κr = 0, DwKr > 0): no threshold on the test.
    let segs = extract_view(
        &s,
        &View::of(&s, Viewpoint::Eye(eye)),
        PURE,
        &ExtractParams::default(),
    );
    let sc: Vec<_> = segs
        .iter()
        .filter(|g| g.kind == LineType::Suggestive)
        .collect();
    assert!(sc.len() > 20, "only {} suggestive segments", sc.len());
    for g in &sc {
        for p in g.p {
            // Inner (hyperbolic) side: closer to the axis than the tube's centre circle.
            assert!(
                p.truncate().length() < big + 1e-3,
                "suggestive contour at {p}"
            );
        }
        assert!(g.alpha.iter().all(|a| (0.0..=1.0).contains(a)));
    }
    // And the occluding contours exist on both sides.
    let c = segs.iter().filter(|g| g.kind == LineType::Contour).count();
    assert!(c > 100);
}

#[test]
fn theta_c_and_td_only_trim_suggestive_contours() {
    let s = Surface::prepare(torus(2.0, 0.6, 200, 60));
    let vp = Viewpoint::Eye(Vec3::new(0.0, -7.0, 5.0));
    let base = extract_view(&s, &View::of(&s, vp), PURE, &ExtractParams::default());
    assert!(base.iter().any(|g| g.kind == LineType::Suggestive));
    let count = |v: &[linedraw_core::Segment], k| v.iter().filter(|g| g.kind == k).count();
    let mut prev = base.clone();
    // Raising t_d trims lines: each face's kept piece lies inside the previous one.
    for td in [0.001f32, 0.01, 0.05] {
        let cur = extract_view(
            &s,
            &View::of(&s, vp),
            FieldParams { td, ..PURE },
            &ExtractParams::default(),
        );
        assert_eq!(
            count(&cur, LineType::Contour),
            count(&base, LineType::Contour)
        );
        assert!(count(&cur, LineType::Suggestive) <= count(&prev, LineType::Suggestive));
        for g in cur.iter().filter(|g| g.kind == LineType::Suggestive) {
            let outer: Vec<_> = prev
                .iter()
                .filter(|h| h.kind == LineType::Suggestive && h.face == g.face)
                .collect();
            assert!(
                !outer.is_empty(),
                "face {} gained a line as t_d rose",
                g.face
            );
            let inside = outer.iter().any(|h| {
                let (a, b) = (h.p[0], h.p[1]);
                let len = (b - a).length();
                g.p.iter().all(|&p| {
                    let t = (p - a).dot(b - a) / (len * len).max(1e-30);
                    (-1e-4..=1.0001).contains(&t)
                        && (a + t * (b - a) - p).length() < 1e-4 * (1.0 + len)
                })
            });
            assert!(
                inside,
                "face {}: trimmed piece is not inside the untrimmed one",
                g.face
            );
        }
        prev = cur;
    }
    // θc = 90° leaves only back-facing points: none of the front-facing suggestive contours.
    let none = extract_view(
        &s,
        &View::of(&s, vp),
        PURE,
        &ExtractParams {
            theta_c_deg: 89.9,
            ..ExtractParams::default()
        },
    );
    assert!(count(&none, LineType::Suggestive) < count(&base, LineType::Suggestive) / 10);
}
