//! Analytic truth for the curvature-based lines: where ridges, valleys, apparent ridges,
//! highlights, K = 0, H = 0, isophotes and topographic lines of spheres, ellipsoids, tori and
//! cylinders must lie, derived from the shapes' equations (never from a previous run).

use glam::Vec3;
use linedraw_core::View;
use linedraw_core::extract::features::{FEATURE_TYPES, FeatureParams};
use linedraw_core::extract::{ExtractParams, extract_view};
use linedraw_core::mesh::shapes::{icosphere, torus};
use linedraw_core::view::FieldParams;
use linedraw_core::view::camera::Viewpoint;
use linedraw_core::{LineType, Mesh, NO_EDGE, Segment, Surface};

/// The segments of the types `kinds` of `s` seen from `vp`.
fn lines(s: &Surface, vp: Viewpoint, kinds: &[LineType], fp: FeatureParams) -> Vec<Segment> {
    lines_in(s, &View::of(s, vp), kinds, fp)
}

/// [`lines`] in a given view (for a light of its own).
fn lines_in(s: &Surface, view: &View, kinds: &[LineType], fp: FeatureParams) -> Vec<Segment> {
    let segs = extract_view(
        s,
        view,
        FieldParams::default(),
        &ExtractParams {
            lines: kinds.iter().copied().collect(),
            features: fp,
            ..ExtractParams::default()
        },
    );
    assert!(
        segs.iter().all(|g| kinds.contains(&g.kind)),
        "only the selected types are extracted"
    );
    segs
}

fn of(segs: &[Segment], k: LineType) -> Vec<Segment> {
    segs.iter().filter(|g| g.kind == k).copied().collect()
}

fn length(segs: &[Segment]) -> f32 {
    segs.iter().map(|g| (g.p[1] - g.p[0]).length()).sum()
}

/// Every segment is well formed: finite ends, alphas in [0, 1], at least one end on a mesh
/// edge of its face (field lines always start on one).
fn well_formed(s: &Surface, segs: &[Segment]) {
    for g in segs {
        assert!(g.p.iter().all(|p| p.is_finite()), "{g:?}");
        assert!(g.alpha.iter().all(|a| (0.0..=1.0).contains(a)), "{g:?}");
        let fe = s.topology().face_edges[g.face as usize];
        assert!(g.edge[0] != NO_EDGE || g.edge[1] != NO_EDGE, "{g:?}");
        for e in g.edge {
            assert!(
                e == NO_EDGE || fe.contains(&e),
                "{g:?}: edge {e} not of its face"
            );
        }
    }
}

/// The same mesh with every face turned over (normals point inwards, curvatures change sign).
fn inverted(mut m: Mesh) -> Mesh {
    for f in &mut m.faces {
        f.swap(1, 2);
    }
    m
}

/// An open elliptic tube along y: x = a sin t, z = c cos t, |y| ≤ half_len, `nt` steps around
/// (half a step off t = 0, so that the crests run inside faces, not along edges) and `ny`
/// along, faces counter-clockwise seen from outside.
fn elliptic_tube(a: f32, c: f32, half_len: f32, nt: u32, ny: u32) -> Mesh {
    let mut pos = Vec::new();
    for j in 0..=ny {
        let y = -half_len + 2.0 * half_len * j as f32 / ny as f32;
        for i in 0..nt {
            let t = std::f32::consts::TAU * (i as f32 + 0.5) / nt as f32;
            pos.push(Vec3::new(a * t.sin(), y, c * t.cos()));
        }
    }
    let id = |i: u32, j: u32| j * nt + i % nt;
    let mut faces = Vec::new();
    for j in 0..ny {
        for i in 0..nt {
            let (p, q, r, s) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            // Outward normal: (∂/∂t) × (∂/∂y), t turning from +z towards +x.
            faces.push([p, q, s]);
            faces.push([q, r, s]);
        }
    }
    Mesh::new(pos, faces)
}

/// The ellipsoid x²/a² + y²/b² + z²/c² = 1 meshed symmetrically about its three principal
/// planes: an octahedron (corners on the axes, edges in the planes) subdivided `levels` times
/// into four, pushed onto the unit sphere and scaled by (a, b, c). Its mesh is mirror
/// symmetric in each plane, so the planes' own symmetry reaches the discrete curvature.
fn octa_ellipsoid(a: f32, b: f32, c: f32, levels: u32) -> Mesh {
    let mut pos = vec![Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    for _ in 0..levels {
        let mut mid = std::collections::HashMap::new();
        let mut midpoint = |i: u32, j: u32, pos: &mut Vec<Vec3>| {
            *mid.entry((i.min(j), i.max(j))).or_insert_with(|| {
                pos.push((pos[i as usize] + pos[j as usize]) * 0.5);
                pos.len() as u32 - 1
            })
        };
        let mut next = Vec::with_capacity(4 * faces.len());
        for [i, j, k] in faces {
            let (ij, jk, ki) = (
                midpoint(i, j, &mut pos),
                midpoint(j, k, &mut pos),
                midpoint(k, i, &mut pos),
            );
            next.extend([[i, ij, ki], [j, jk, ij], [k, ki, jk], [ij, jk, ki]]);
        }
        faces = next;
    }
    for p in &mut pos {
        *p = p.normalize() * Vec3::new(a, b, c);
    }
    Mesh::new(pos, faces)
}

const FROM_Z: Viewpoint = Viewpoint::Direction(Vec3::Z);

#[test]
fn ellipsoid_ridges_lie_on_its_principal_planes_and_valleys_when_turned_inside_out() {
    let (a, b, c) = (2.0f32, 1.5, 1.0);
    // No threshold: every extremum of the right flavour, to test where they lie.
    let fp = FeatureParams {
        rv_thresh: 0.0,
        ..FeatureParams::default()
    };
    let near_plane = |p: Vec3| (p.x / a).abs().min((p.y / b).abs()).min((p.z / c).abs());
    // The mesh is symmetric about the planes (an icosphere's is not: at its valence-5 corners
    // the estimated dcurv drifts, and unthresholded ridges follow the drift a little way).
    for (name, mesh, kind) in [
        ("outward", octa_ellipsoid(a, b, c, 6), LineType::Ridge),
        (
            "inward",
            inverted(octa_ellipsoid(a, b, c, 6)),
            LineType::Valley,
        ),
    ] {
        let s = Surface::prepare(mesh);
        let mut total = 0.0;
        for vp in [
            FROM_Z,
            Viewpoint::Direction(-Vec3::Z),
            Viewpoint::Direction(Vec3::new(1.0, 1.0, 1.0).normalize()),
            Viewpoint::Direction(Vec3::new(-1.0, 0.3, -0.5).normalize()),
        ] {
            let segs = lines(&s, vp, &[LineType::Ridge, LineType::Valley], fp);
            well_formed(&s, &segs);
            // A convex surface has curv1 > 0 everywhere (< 0 when turned over): one flavour only.
            assert!(segs.iter().all(|g| g.kind == kind), "{name}: wrong flavour");
            for g in &segs {
                for p in g.p {
                    assert!(
                        near_plane(p) < 0.03,
                        "{name}: {kind:?} point {p} is {} off the principal planes",
                        near_plane(p)
                    );
                }
            }
            total += length(&segs);
        }
        // The ridges are there: at least the principal ellipse arcs around the ends of the
        // longest axis (each view sees about half the surface).
        assert!(total > 4.0 * b, "{name}: ridge length {total}");
    }
}

#[test]
fn torus_has_no_ridges_where_curv1_is_negative_and_valleys_only_there() {
    // R < 2r: on the inner side around the equator, the ring curvature cos v / (R + r cos v)
    // outweighs 1/r, so curv1 < 0 there; that happens where cos v < -R / 2r, i.e. closer to
    // the axis than ρ = R + r cos v = R / 2.
    let (big, small) = (1.0f32, 0.6f32);
    let s = Surface::prepare(torus(big, small, 240, 90));
    let fp = FeatureParams {
        rv_thresh: 0.0,
        ..FeatureParams::default()
    };
    let boundary = big / 2.0;
    let (mut nr, mut nv) = (0, 0);
    for vp in [
        Viewpoint::Eye(Vec3::new(0.0, -3.0, 4.0)),
        Viewpoint::Eye(Vec3::new(0.5, 0.5, 5.0)),
        Viewpoint::Direction(Vec3::new(0.0, 0.6, 0.8)),
    ] {
        let segs = lines(&s, vp, &[LineType::Ridge, LineType::Valley], fp);
        well_formed(&s, &segs);
        for g in &segs {
            for p in g.p {
                let rho = p.truncate().length();
                match g.kind {
                    LineType::Ridge => assert!(rho > boundary - 0.01, "ridge at ρ = {rho}"),
                    _ => assert!(rho < boundary + 0.01, "valley at ρ = {rho}"),
                }
            }
        }
        nr += of(&segs, LineType::Ridge).len();
        nv += of(&segs, LineType::Valley).len();
    }
    // Both exist (ridges on the outer side, where curv1 = 1/r), each on its own side.
    assert!(nr > 0 && nv > 0, "{nr} ridge and {nv} valley segments");
}

#[test]
fn sphere_isophotes_are_circles_at_their_levels() {
    let r = 1.3f32;
    let s = Surface::prepare(icosphere(r, 6));
    let niso = 8u32;
    for (light, vp) in [
        (Vec3::X, FROM_Z),
        (Vec3::new(0.0, 0.6, 0.8), FROM_Z),
        (
            Vec3::new(1.0, -1.0, 1.0).normalize(),
            Viewpoint::Eye(Vec3::new(0.0, 0.0, 6.0)),
        ),
    ] {
        let fp = FeatureParams {
            niso,
            ..FeatureParams::default()
        };
        let view = View::of(&s, vp).with_world_light(light);
        let segs = lines_in(&s, &view, &[LineType::Isophote], fp);
        well_formed(&s, &segs);
        // n = p / r, so n·l = L puts a point at height p·l = r L along l.
        let levels: Vec<f32> = (0..niso)
            .map(|k| k as f32 / niso as f32)
            .chain((1..niso).map(|k| -(k as f32) / niso as f32))
            .collect();
        let mut per_level = vec![0.0f32; levels.len()];
        for g in &segs {
            let h = g.p.map(|p| p.dot(light) / r);
            let (k, err) = levels
                .iter()
                .enumerate()
                .map(|(k, &l)| (k, (h[0] - l).abs().max((h[1] - l).abs())))
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .unwrap();
            assert!(
                err < 2e-3,
                "isophote end at n·l {h:?}, nearest level {}",
                levels[k]
            );
            // And on the sphere.
            assert!(g.p.iter().all(|p| (p.length() - r).abs() < 1e-3 * r));
            per_level[k] += (g.p[1] - g.p[0]).length();
        }
        // Every level whose circle reaches well into the front-facing half of the sphere is
        // drawn, and none that lies well behind it (back faces are culled). On the circle
        // n = L l + √(1 - L²) u (u ⟂ l), n·v is at most L (l·v) + √(1 - L²) √(1 - (l·v)²).
        let v = match vp {
            Viewpoint::Direction(v) => v,
            Viewpoint::Eye(e) => e.normalize(),
        };
        let lv = light.dot(v);
        for (k, &l) in levels.iter().enumerate() {
            let front = l * lv + (1.0 - l * l).sqrt() * (1.0 - lv * lv).sqrt();
            if front > 0.2 {
                assert!(per_level[k] > 0.0, "level {l} missing");
            }
            if front < -0.05 {
                assert!(per_level[k] == 0.0, "back level {l} drawn");
            }
            // With the light across the view, each circle is cut in half by the contour: at
            // least its front half is drawn, not much more.
            if lv.abs() < 1e-6 && matches!(vp, Viewpoint::Direction(_)) {
                let half = std::f32::consts::PI * r * (1.0 - l * l).sqrt();
                assert!(
                    per_level[k] > 0.97 * half && per_level[k] < 1.1 * half,
                    "level {l}: length {} vs half circle {half}",
                    per_level[k]
                );
            }
        }
    }
}

#[test]
fn sphere_topographic_lines_are_at_their_depths() {
    let r = 0.8f32;
    let s = Surface::prepare(icosphere(r, 6));
    let n = 10u32;
    for (offset, axis) in [
        (0.0f32, Vec3::Z),
        (0.5, Vec3::Z),
        (-0.25, Vec3::new(1.0, 2.0, 2.0) / 3.0),
    ] {
        let fp = FeatureParams {
            ntopo: n,
            topo_offset: offset,
            ..FeatureParams::default()
        };
        let segs = lines(&s, Viewpoint::Direction(axis), &[LineType::Topo], fp);
        well_formed(&s, &segs);
        // rtsc's levels: depth · n / 2r + n / 2 - offset = k, k = 0 .. n-1, so depth =
        // r (2 (k + offset) / n - 1), spaced 2r / n.
        let levels: Vec<f32> = (0..n)
            .map(|k| r * (2.0 * (k as f32 + offset) / n as f32 - 1.0))
            .collect();
        let mut seen = vec![false; levels.len()];
        for g in &segs {
            let d = g.p.map(|p| p.dot(axis));
            let (k, err) = levels
                .iter()
                .enumerate()
                .map(|(k, &l)| (k, (d[0] - l).abs().max((d[1] - l).abs())))
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .unwrap();
            assert!(
                err < 1e-4,
                "topo end at depth {d:?}, nearest level {}",
                levels[k]
            );
            seen[k] = true;
        }
        // Back faces are culled: the levels in front of the centre are drawn, those clearly
        // behind it are not.
        for (k, &l) in levels.iter().enumerate() {
            if l > 0.05 * r && l < r {
                assert!(seen[k], "offset {offset}: level {l} missing");
            }
            if l < -0.05 * r {
                assert!(!seen[k], "offset {offset}: back level {l} drawn");
            }
        }
    }
}

#[test]
fn torus_parabolic_lines_are_its_top_and_bottom_circles_and_h0_is_where_derived() {
    // K = (1/r) · cos v / (R + r cos v) changes sign where cos v = 0: the circles z = ±r of
    // radius R. H = (1/r + cos v / (R + r cos v)) / 2 vanishes where cos v = -R / 2r (R < 2r):
    // circles of radius R / 2 at z = ±r √(1 - R² / 4r²).
    let (big, small) = (1.0f32, 0.6f32);
    let s = Surface::prepare(torus(big, small, 240, 90));
    let h_rho = big / 2.0;
    let h_z = small * (1.0 - big * big / (4.0 * small * small)).sqrt();
    for vp in [FROM_Z, Viewpoint::Direction(-Vec3::Z)] {
        let segs = lines(
            &s,
            vp,
            &[LineType::K0, LineType::H0],
            FeatureParams::default(),
        );
        well_formed(&s, &segs);
        let side = if vp == FROM_Z { 1.0 } else { -1.0 };
        let k0 = of(&segs, LineType::K0);
        let h0 = of(&segs, LineType::H0);
        for g in &k0 {
            for p in g.p {
                assert!((p.z - side * small).abs() < 2e-3, "K=0 at z = {}", p.z);
                assert!((p.truncate().length() - big).abs() < 0.03, "K=0 at ρ {p}");
            }
        }
        for g in &h0 {
            for p in g.p {
                assert!(
                    (p.z - side * h_z).abs() < 0.02,
                    "H=0 at z = {} vs {h_z}",
                    p.z
                );
                assert!((p.truncate().length() - h_rho).abs() < 0.02, "H=0 at {p}");
            }
        }
        // Only the circles facing the viewer (back faces culled), each drawn whole.
        let (lk, lh) = (length(&k0), length(&h0));
        let (ck, ch) = (std::f32::consts::TAU * big, std::f32::consts::TAU * h_rho);
        assert!((lk / ck - 1.0).abs() < 0.03, "K=0 length {lk} vs {ck}");
        assert!((lh / ch - 1.0).abs() < 0.03, "H=0 length {lh} vs {ch}");
    }
}

#[test]
fn sphere_apparent_ridges_are_only_its_contour() {
    // q1 = (κ sec θ)² grows monotonically towards the contour, so its only ridge is the contour
    // itself (Judd et al.: contours are apparent ridges); nothing in the interior.
    let r = 1.0f32;
    let s = Surface::prepare(icosphere(r, 6));
    let segs = lines(
        &s,
        FROM_Z,
        &[LineType::ApparentRidge],
        FeatureParams::default(),
    );
    well_formed(&s, &segs);
    assert!(!segs.is_empty());
    for g in &segs {
        for p in g.p {
            assert!(
                p.z.abs() < 0.05 * r,
                "apparent ridge inside the disc at {p}"
            );
        }
    }
}

#[test]
fn elliptic_tube_has_an_apparent_ridge_and_a_principal_highlight_along_its_crest() {
    // The tube x = a sin t, z = c cos t seen along z: at the crest (t = 0) the curvature is
    // c / a²; along the section the view-dependent curvature κ sec θ changes to second order in
    // s = sin² t by the factor 1 + s (3/2 - c²/a²), so for c > 1.22 a the crest is a maximum of
    // q1: an apparent ridge along x = 0, z = c. It is also where the view is perpendicular to
    // pdir1 (the section's direction), with (curv1² - curv2²) n·v = (c / a²)² > 0: a principal
    // highlight of the ridge flavour.
    let (a, c, half) = (0.5f32, 1.0f32, 2.0f32);
    let s = Surface::prepare(elliptic_tube(a, c, half, 160, 80));
    // Thresholds well below the crest's (c / a²)² = 16 (the tube's feature size is 0.05 r).
    let fs2 = s.feature_size() * s.feature_size();
    let fp = FeatureParams {
        ar_thresh: 1.0 * fs2,
        ph_thresh: 1.0 * fs2,
        ..FeatureParams::default()
    };
    let segs = lines(
        &s,
        FROM_Z,
        &[
            LineType::ApparentRidge,
            LineType::HighlightRidge,
            LineType::HighlightValley,
        ],
        fp,
    );
    well_formed(&s, &segs);
    let inner = |p: Vec3| p.y.abs() < half - 0.2;
    for kind in [LineType::ApparentRidge, LineType::HighlightRidge] {
        let mut crest = 0.0;
        for g in of(&segs, kind)
            .iter()
            .filter(|g| g.p.iter().all(|&p| inner(p)))
        {
            for p in g.p {
                // Apparent ridges are not back-face culled (rtsc): the far crest too.
                let on_crest = p.x.abs() < 0.02
                    && if kind == LineType::ApparentRidge {
                        (p.z.abs() - c).abs() < 0.01
                    } else {
                        (p.z - c).abs() < 0.01
                    };
                // Apparent ridges also run along the contour (x = ±a, z = 0).
                let on_contour = kind == LineType::ApparentRidge && p.z.abs() < 0.05;
                assert!(on_crest || on_contour, "{kind:?} at {p}");
            }
            if g.p.iter().all(|p| p.z > 0.5 * c) {
                crest += (g.p[1] - g.p[0]).length();
            }
        }
        let want = 2.0 * (half - 0.2);
        assert!(
            crest > 0.95 * want,
            "{kind:?}: crest length {crest} of {want}"
        );
    }
    // A convex tube has curv1 > 0: no valley-flavoured highlights.
    assert!(of(&segs, LineType::HighlightValley).is_empty());
}

#[test]
fn sphere_has_no_principal_or_suggestive_highlights() {
    // curv1 = curv2: the highlights' strength (curv1² - curv2²) n·v vanishes, below any
    // positive threshold; κr = κ sin²θ > 0 on the front: no zeros of κr for highlights.
    let s = Surface::prepare(icosphere(1.0, 5));
    let segs = lines(
        &s,
        Viewpoint::Eye(Vec3::new(1.0, 2.0, 5.0)),
        &[
            LineType::HighlightRidge,
            LineType::HighlightValley,
            LineType::SuggestiveHighlight,
        ],
        FeatureParams::default(),
    );
    assert!(segs.is_empty(), "{} highlight segments", segs.len());
}

#[test]
fn feature_lines_chain_through_shared_edges_and_do_not_change_the_default_lines() {
    let s = Surface::prepare(torus(1.0, 0.6, 120, 45));
    let vp = Viewpoint::Eye(Vec3::new(0.3, -2.0, 3.0));
    let base = lines(
        &s,
        vp,
        &[LineType::Contour, LineType::Suggestive],
        FeatureParams::default(),
    );
    let all: Vec<LineType> = FEATURE_TYPES
        .with(LineType::Contour)
        .with(LineType::Suggestive)
        .iter()
        .collect();
    let segs = lines(&s, vp, &all, FeatureParams::default());
    let cs: Vec<_> = segs
        .iter()
        .filter(|g| matches!(g.kind, LineType::Contour | LineType::Suggestive))
        .copied()
        .collect();
    assert_eq!(cs, base, "selecting more types leaves contours alone");
    // Isoline ends on a shared edge meet at the same point (the same crossing from both faces).
    for k in [
        LineType::K0,
        LineType::H0,
        LineType::Isophote,
        LineType::Topo,
    ] {
        let v = of(&segs, k);
        assert!(!v.is_empty(), "{k:?}");
        // Every end on an edge that a segment of the other face also reaches meets one of
        // that face's ends there (levels of one type may share an edge: match any of them).
        let mut by_edge = std::collections::HashMap::<u32, Vec<(u32, Vec3)>>::new();
        for g in &v {
            for j in 0..2 {
                by_edge.entry(g.edge[j]).or_default().push((g.face, g.p[j]));
            }
        }
        let mut matched = 0;
        for ends in by_edge.values() {
            for &(f, p) in ends {
                let others: Vec<Vec3> = ends.iter().filter(|e| e.0 != f).map(|e| e.1).collect();
                if !others.is_empty() {
                    assert!(
                        others.iter().any(|q| (p - *q).length() < 1e-5),
                        "{k:?}: end {p} of face {f} meets none of {others:?}"
                    );
                    matched += 1;
                }
            }
        }
        assert!(
            matched > v.len(),
            "{k:?}: {matched} joined ends of {} segments",
            v.len()
        );
    }
}

#[test]
fn isophote_chains_stay_on_one_level_where_levels_share_edges() {
    // A coarse sphere and many levels: n·l changes by more than 1/niso across many edges, so
    // several levels cross one edge; each chain must still follow a single level.
    let r = 1.0f32;
    let s = Surface::prepare(icosphere(r, 3));
    let niso = 20u32;
    let light = Vec3::new(0.3, 0.9, 0.3).normalize();
    let fp = FeatureParams {
        niso,
        ..FeatureParams::default()
    };
    let view = View::of(&s, FROM_Z).with_world_light(light);
    let segs = lines_in(&s, &view, &[LineType::Isophote], fp);
    let multi = segs
        .iter()
        .flat_map(|g| g.edge)
        .filter(|e| segs.iter().flat_map(|h| h.edge).filter(|x| x == e).count() > 2)
        .count();
    assert!(multi > 0, "the test needs edges crossed by several levels");
    let chains = linedraw_core::vector::chain::chain_segments(&segs, s.topology(), s.faces());
    let level = |p: Vec3| (p.dot(light) / r * niso as f32).round();
    let mut joined = 0;
    for c in &chains {
        let l0 = level(c.points[0]);
        for &p in &c.points {
            assert_eq!(level(p), l0, "chain {} leaves its level at {p}", c.id);
        }
        joined += c.points.len().saturating_sub(2);
    }
    assert!(
        joined > segs.len() / 2,
        "{joined} joints for {} segments",
        segs.len()
    );
}

#[test]
fn a_panned_camera_measures_topographic_depth_along_its_own_axis() {
    // The view of a camera looking past the centre (as after a pan in the viewer): the
    // levels lie across the camera's axis (eye − target), not across the direction from the
    // bounding-sphere centre to the eye, and the headlight follows the same axis. The viewer
    // once took the latter, so its isophotes and topographic lines differed from
    // `linedraw render`'s with the same camera.
    let r = 0.8f32;
    let s = Surface::prepare(icosphere(r, 5));
    let cam = linedraw_core::Camera {
        eye: Vec3::new(2.0, 0.5, 4.0),
        target: Vec3::new(1.2, 0.3, 0.0),
        up: Vec3::Y,
        projection: linedraw_core::Projection::Perspective { fov_y_deg: 40.0 },
        width: 64,
        height: 64,
    };
    let view = View::from_camera(&cam, s.bsphere().center, linedraw_core::Light::HEADLIGHT);
    let axis = (cam.eye - cam.target).normalize();
    let from_centre = (cam.eye - s.bsphere().center).normalize();
    assert!(
        axis.angle_between(from_centre) > 0.2,
        "the test needs a panned camera"
    );
    assert!((view.axis - axis).length() < 1e-6);
    assert!((view.light - axis).length() < 1e-6);
    let n = 10u32;
    let fp = FeatureParams {
        ntopo: n,
        ..FeatureParams::default()
    };
    let segs = lines_in(&s, &view, &[LineType::Topo], fp);
    assert!(segs.len() > 50, "{} topographic segments", segs.len());
    let c = s.bsphere().center;
    let spacing = 2.0 * s.bsphere().radius / n as f32;
    let off_level = |dir: Vec3| {
        segs.iter()
            .flat_map(|g| g.p)
            .map(|p| {
                let k = (p - c).dot(dir) / spacing;
                (k - k.round()).abs()
            })
            .fold(0f32, f32::max)
    };
    assert!(off_level(axis) < 1e-3, "ends off the camera-axis levels");
    assert!(
        off_level(from_centre) > 0.1,
        "ends also on centre-axis levels?"
    );
}

/// rtsc 1.6's `draw_face_ph`, written out here on its own: the principal-highlight segment of
/// every face of `s` seen from `eye` (ridge or valley flavour), with each corner's strength
/// (curv1² - curv2²) n·v taken with that corner's own view vector, or (`first_corner`) with
/// the first corner's at all three (the error issue #10 fixed). Returns, per face that has
/// one, its two ends and their alphas (faded, threshold `thresh` in object units).
fn reference_highlights(
    s: &Surface,
    eye: Vec3,
    ridge: bool,
    thresh: f32,
    first_corner: bool,
) -> std::collections::BTreeMap<u32, ([Vec3; 2], [f32; 2])> {
    let c = s.view_inputs();
    let mut out = std::collections::BTreeMap::new();
    for (f, t) in s.faces().iter().enumerate() {
        let v = t.map(|i| i as usize);
        let p = v.map(|i| s.positions()[i]);
        let view = p.map(|p| (eye - p).normalize());
        if (0..3).all(|j| view[j].dot(c.normal(v[j])) <= 0.0) {
            continue;
        }
        let k = v.map(|i| c.curv1()[i]);
        if (ridge && k.iter().any(|&k| k < 0.0)) || (!ridge && k.iter().any(|&k| k > 0.0)) {
            continue;
        }
        // pdir1 oriented like that of the corner of largest |curv1| (the first on ties); give
        // up where the directions turn by more than 45°.
        let jref = (1..3).fold(0, |m, j| if k[j].abs() > k[m].abs() { j } else { m });
        let dref = c.pdir1(v[jref]);
        let d = v.map(|i| {
            let d = c.pdir1(i);
            if d.dot(dref) < 0.0 { -d } else { d }
        });
        if d.iter()
            .any(|d| (d.dot(dref) as f64) < std::f64::consts::FRAC_1_SQRT_2)
        {
            continue;
        }
        let e: [f32; 3] = std::array::from_fn(|j| view[j].dot(d[j]));
        let strength: [f32; 3] = std::array::from_fn(|j| {
            let i = v[j];
            let w = if first_corner { view[0] } else { view[j] };
            (c.curv1()[i] * c.curv1()[i] - c.curv2()[i] * c.curv2()[i]) * w.dot(c.normal(i))
        });
        // The sides (j, j + 1) where v·pdir1 changes sign: a segment joins exactly two.
        let sides: Vec<usize> = (0..3).filter(|&j| e[j] * e[(j + 1) % 3] <= 0.0).collect();
        if sides.len() != 2 {
            continue;
        }
        let end = |j: usize| {
            let (a, b) = (j, (j + 1) % 3);
            let w = e[a].abs() / (e[a].abs() + e[b].abs());
            let kk = ((1.0 - w) * strength[a] + w * strength[b]).abs() - thresh;
            ((1.0 - w) * p[a] + w * p[b], kk.max(0.0))
        };
        let (q0, k0) = end(sides[0]);
        let (q1, k1) = end(sides[1]);
        if (k0 == 0.0 && k1 == 0.0) || !(q0.is_finite() && q1.is_finite()) {
            continue;
        }
        let alpha = |k: f32| k / (k + thresh);
        out.insert(f as u32, ([q0, q1], [alpha(k0), alpha(k1)]));
    }
    out
}

#[test]
fn principal_highlight_strength_uses_each_corners_own_view_vector() {
    // A close perspective eye, so that the view vectors of a face's corners differ: the
    // strength (curv1² - curv2²) n·v changes along the tube's crest and over the torus, and
    // alphas near the threshold depend on which corner's view vector each corner uses.
    // The torus's (curv1² - curv2²) n·v (at most 2.4) stays below the default threshold
    // (0.04 / fs² = 31 with its feature size 0.036): a hundredth of it there.
    let cases = [
        (
            "elliptic tube",
            Surface::prepare(elliptic_tube(0.5, 1.0, 2.0, 160, 80)),
            Vec3::new(0.0, 0.8, 1.6),
            FeatureParams::default().ph_thresh,
        ),
        (
            "torus",
            Surface::prepare(torus(1.0, 0.6, 120, 45)),
            Vec3::new(0.4, -0.9, 1.5),
            0.01 * FeatureParams::default().ph_thresh,
        ),
    ];
    for (name, s, eye, ph_thresh) in cases {
        let fp = FeatureParams {
            ph_thresh,
            ..FeatureParams::default()
        };
        let fs = s.feature_size();
        let thresh = fp.ph_thresh / (fs * fs);
        let r = s.bsphere().radius;
        for kind in [LineType::HighlightRidge, LineType::HighlightValley] {
            let ridge = kind == LineType::HighlightRidge;
            let segs = lines(&s, Viewpoint::Eye(eye), &[kind], fp);
            well_formed(&s, &segs);
            let got: std::collections::BTreeMap<u32, Segment> =
                segs.iter().map(|g| (g.face, *g)).collect();
            assert_eq!(got.len(), segs.len(), "{name} {kind:?}: one segment a face");
            let want = reference_highlights(&s, eye, ridge, thresh, false);
            let first = reference_highlights(&s, eye, ridge, thresh, true);
            assert_eq!(
                got.keys().collect::<Vec<_>>(),
                want.keys().collect::<Vec<_>>(),
                "{name} {kind:?}: the faces with a segment"
            );
            let (mut dp, mut da, mut da_first) = (0f32, 0f32, 0f32);
            for (f, g) in &got {
                let (q, a) = want[f];
                // The ends in either order.
                let swap = (g.p[0] - q[1]).length() < (g.p[0] - q[0]).length();
                let (q, a) = if swap {
                    ([q[1], q[0]], [a[1], a[0]])
                } else {
                    (q, a)
                };
                for j in 0..2 {
                    dp = dp.max((g.p[j] - q[j]).length() / r);
                    da = da.max((g.alpha[j] - a[j]).abs());
                }
                if let Some((qf, af)) = first.get(f) {
                    // Positions come from v·pdir1 alone: the same in both versions.
                    assert_eq!(*qf, want[f].0, "{name} {kind:?}: ends moved");
                    let af = if swap { [af[1], af[0]] } else { *af };
                    for (j, afj) in af.iter().enumerate() {
                        da_first = da_first.max((g.alpha[j] - afj).abs());
                    }
                }
            }
            let moved = want.keys().filter(|f| !first.contains_key(f)).count()
                + first.keys().filter(|f| !want.contains_key(f)).count();
            eprintln!(
                "{name} {kind:?}: {} segments; per-corner reference: |dp|/r {dp:.1e}, \
                 |dalpha| {da:.1e}; first-corner version: |dalpha| up to {da_first:.1e}, \
                 {moved} faces in or out",
                got.len()
            );
            assert!(dp < 1e-6, "{name} {kind:?}: end error {dp:e} × r");
            assert!(da < 1e-5, "{name} {kind:?}: alpha error {da:e}");
            if ridge {
                assert!(got.len() > 50, "{name}: {} ridge highlights", got.len());
                // The test can tell: with the first corner's view vector the alphas differ.
                assert!(
                    da_first > 100.0 * da.max(1e-6),
                    "{name}: first-corner alphas differ by only {da_first:e}"
                );
            }
        }
    }
}
