//! SVG with depth-buffer visibility (`render ... --visibility depth`), through the one output
//! stack: edge-id chains (`vector::chain`), the depth test of chains
//! (`vector::depth_visibility`) and the SVG writer (`vector::svg`), as `export_image` runs
//! them. Structure, groups, one path per stroke, and the scene's strokes where they belong.

#[path = "common/render_geom.rs"]
mod geom;
#[path = "common/svg_doc.rs"]
mod svg_doc;

use geom::*;
use glam::{Vec2, Vec3};
use linedraw_core::View;
use linedraw_core::export::{ImageFormat, VectorSettings, Visibility, export_image};
use linedraw_core::extract::{ExtractParams, extract_view};
use linedraw_core::mesh::Mesh;
use linedraw_core::raster::{DepthBuffer, DrawOptions, HiddenLines};
use linedraw_core::vector::{Stroke, chain, depth_visibility};
use linedraw_core::view::FieldParams;
use linedraw_core::view::camera::Viewpoint;
use linedraw_core::{Camera, LineSet, LineType, Segment, Surface};
use svg_doc::{Elem, group_ids, parse, paths, subpaths};

const W: u32 = 400;
const H: u32 = 300;

/// A unit sphere and, in front of it, a square patch (z = 1.5, [-0.3, 0.3]^2) whose edges are
/// the mesh's only boundary.
fn scene_surface() -> Surface {
    let s = uv_sphere(100, 100);
    let mut positions = s.positions.clone();
    let mut faces = s.faces.clone();
    let o = positions.len() as u32;
    positions.extend([
        Vec3::new(-0.3, -0.3, 1.5),
        Vec3::new(0.3, -0.3, 1.5),
        Vec3::new(0.3, 0.3, 1.5),
        Vec3::new(-0.3, 0.3, 1.5),
    ]);
    faces.extend([[o, o + 1, o + 2], [o, o + 2, o + 3]]);
    Surface::prepare(Mesh::new(positions, faces))
}

/// The scene's segments: the extracted contour of the sphere and boundary of the square, and
/// a hand-made suggestive line crossing behind the sphere (visible, hidden, visible), its
/// segments joined end to end through made-up edge ids as an extractor joins them.
fn scene() -> (Surface, Camera, Vec<Segment>) {
    let surf = scene_surface();
    let cam = camera(W, H);
    let ep = ExtractParams {
        lines: LineSet::only(LineType::Contour).with(LineType::Boundary),
        ..ExtractParams::default()
    };
    let mut segs = extract_view(
        &surf,
        &View::of(&surf, Viewpoint::Eye(cam.eye)),
        FieldParams::default(),
        &ep,
    );
    assert!(segs.iter().any(|s| s.kind == LineType::Contour));
    assert_eq!(
        segs.iter().filter(|s| s.kind == LineType::Boundary).count(),
        4,
        "the square's four edges"
    );
    let mut line = polyline(
        &sample(100, -2.0, 2.0, |t| Vec3::new(t, 0.2, -1.5)),
        LineType::Suggestive,
    );
    for (i, s) in line.iter_mut().enumerate() {
        s.edge = [i as u32, i as u32 + 1];
    }
    segs.extend(line);
    (surf, cam, segs)
}

fn depth_svg(surf: &Surface, segs: &[Segment], cam: &Camera, opts: &DrawOptions) -> String {
    let vs = VectorSettings {
        visibility: Visibility::Depth,
        ..VectorSettings::default()
    };
    let out = export_image(surf, segs, cam, opts, &vs, ImageFormat::Svg).unwrap();
    assert!(out.plotter_report.is_none());
    String::from_utf8(out.bytes).unwrap()
}

/// The strokes the export should have drawn, computed stage by stage here.
fn expected_strokes(surf: &Surface, segs: &[Segment], cam: &Camera) -> Vec<Stroke> {
    let chains = chain::chain_segments(segs, surf.topology(), surf.faces());
    let mut db = DepthBuffer::new(cam.width, cam.height);
    db.set_bias(DrawOptions::default().depth_bias);
    db.rasterize(&geom_surf(surf), &cam.projector());
    depth_visibility::strokes(&chains, cam, &db)
}

fn geom_surf(s: &Surface) -> linedraw_core::raster::SurfaceRef<'_> {
    linedraw_core::raster::SurfaceRef::of(s)
}

/// A stroke's points as the SVG writer keeps them: x, y with consecutive repeats removed.
fn drawn_points(s: &Stroke) -> Vec<Vec2> {
    let mut v: Vec<Vec2> = Vec::new();
    for p in &s.points {
        let q = p.truncate();
        if v.last().is_none_or(|l| l.distance_squared(q) >= 1e-12) {
            v.push(q);
        }
    }
    v
}

fn group<'a>(elems: &'a [Elem], id: &str) -> &'a Elem {
    elems
        .iter()
        .find(|e| e.name == "g" && e.attrs["id"] == id)
        .unwrap_or_else(|| panic!("no group {id}"))
}

#[test]
fn svg_structure_and_one_path_per_depth_tested_stroke() {
    let (surf, cam, segs) = scene();
    let doc = depth_svg(&surf, &segs, &cam, &DrawOptions::default());
    let (root, elems) = parse(&doc);
    assert_eq!(root["width"], W.to_string());
    assert_eq!(root["height"], H.to_string());
    assert_eq!(root["viewBox"], format!("0 0 {W} {H}"));
    assert_eq!(elems.iter().filter(|e| e.name == "rect").count(), 1);
    let mut ids = group_ids(&elems);
    ids.sort();
    assert_eq!(
        ids,
        ["boundary-visible", "contour-visible", "suggestive-visible"]
    );
    let attrs = &group(&elems, "contour-visible").attrs;
    assert_eq!(attrs["stroke"], "#000000");
    assert_eq!(attrs["stroke-width"], "2");
    assert_eq!(attrs["stroke-linecap"], "round");
    assert_eq!(attrs["fill"], "none");
    assert!(!attrs.contains_key("stroke-dasharray"));

    // One path per visible stroke, in stroke order, with the stroke's points (two decimals)
    // and Z exactly for closed strokes (all alphas are 1: no opacity runs).
    let strokes = expected_strokes(&surf, &segs, &cam);
    for kind in LineSet::DEFAULT.iter() {
        let want: Vec<&Stroke> = strokes
            .iter()
            .filter(|s| s.kind == kind && s.visible)
            .collect();
        let got = paths(&elems, &format!("{}-visible", kind.long_name()));
        assert_eq!(got.len(), want.len(), "{kind:?} paths");
        for (p, s) in got.iter().zip(&want) {
            assert!(!p.attrs.contains_key("stroke-opacity"), "{kind:?}");
            let sub = subpaths(&p.attrs["d"]);
            assert_eq!(sub.len(), 1, "{kind:?}: one subpath a stroke");
            let (pts, closed) = &sub[0];
            assert_eq!(*closed, s.closed, "{kind:?}");
            let wp = drawn_points(s);
            assert_eq!(pts.len(), wp.len(), "{kind:?}");
            for (a, b) in pts.iter().zip(&wp) {
                assert!((*a - *b).abs().max_element() <= 0.0051, "{a} vs {b}");
            }
        }
    }
    // The square is one closed chain, all visible; the suggestive line is cut into visible,
    // hidden, visible: two visible strokes. The sphere's contour is one closed loop of mesh
    // edges, cut by the depth test in a few places at most.
    let bdy = paths(&elems, "boundary-visible");
    assert_eq!(bdy.len(), 1);
    let sub = subpaths(&bdy[0].attrs["d"]);
    assert!(sub[0].1, "closed");
    assert_eq!(sub[0].0.len(), 4);
    assert_eq!(paths(&elems, "suggestive-visible").len(), 2);
    let contour = paths(&elems, "contour-visible");
    assert!(
        !contour.is_empty() && contour.len() <= 4,
        "{}",
        contour.len()
    );
    let vertices: usize = contour
        .iter()
        .map(|p| subpaths(&p.attrs["d"])[0].0.len())
        .sum();
    assert!(vertices > 150, "{vertices}");
    let contour_chains = chain::chain_segments(&segs, surf.topology(), surf.faces())
        .into_iter()
        .filter(|c| c.kind == LineType::Contour)
        .count();
    assert_eq!(contour_chains, 1, "the sphere's contour is one chain");
}

#[test]
fn hidden_groups_only_when_asked_and_dashed() {
    let (surf, cam, segs) = scene();
    for hidden in [HiddenLines::Dashed, HiddenLines::Show] {
        let o = DrawOptions {
            hidden,
            ..DrawOptions::default()
        };
        let (_, elems) = parse(&depth_svg(&surf, &segs, &cam, &o));
        let mut ids = group_ids(&elems);
        ids.sort();
        assert_eq!(
            ids,
            [
                "boundary-hidden",
                "boundary-visible",
                "contour-hidden",
                "contour-visible",
                "suggestive-hidden",
                "suggestive-visible"
            ]
        );
        let g = group(&elems, "suggestive-hidden");
        assert_eq!(
            paths(&elems, "suggestive-hidden").len(),
            1,
            "one hidden stroke behind the sphere"
        );
        assert_eq!(g.attrs["opacity"], "0.35");
        assert_eq!(
            g.attrs.contains_key("stroke-dasharray"),
            hidden == HiddenLines::Dashed
        );
        assert!(
            !group(&elems, "suggestive-visible")
                .attrs
                .contains_key("stroke-dasharray")
        );
        // Nothing of the boundary square is hidden.
        assert!(paths(&elems, "boundary-hidden").is_empty());
    }
}

/// A single triangle behind the camera (at z = 6, the eye at z = 5 looking down -z): a
/// surface that hides nothing.
fn empty_view_surface() -> Surface {
    Surface::prepare(Mesh::new(
        vec![
            Vec3::new(0.0, 0.0, 6.0),
            Vec3::new(1.0, 0.0, 6.0),
            Vec3::new(0.0, 1.0, 6.0),
        ],
        vec![[0, 1, 2]],
    ))
}

#[test]
fn fading_disjoint_segments_one_path_each_with_quantised_opacity() {
    // 20 000 disjoint short segments with fading alpha, nothing in front of them.
    let mut segs = vec![];
    let mut x = 0x2545_f491u32;
    let mut rnd = || {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        x as f32 / u32::MAX as f32
    };
    for _ in 0..20_000 {
        let a = Vec3::new(2.0 * rnd() - 1.0, 1.5 * rnd() - 0.75, 0.0);
        let b = a + Vec3::new(0.01, 0.004, 0.0);
        segs.push(Segment {
            kind: LineType::Suggestive,
            face: 0,
            p: [a, b],
            edge: [linedraw_core::NO_EDGE; 2],
            alpha: [rnd(), rnd()],
        });
    }
    let surf = empty_view_surface();
    let cam = camera(W, H);
    let doc = depth_svg(&surf, &segs, &cam, &DrawOptions::default());
    let (_, elems) = parse(&doc);
    let ps = paths(&elems, "suggestive-visible");
    // Every segment is a chain of its own (no shared edges) and one path at the opacity level
    // of its mean alpha (tenths), except the nearly transparent ones (level 0).
    let level = |s: &Segment| (0.5 * (s.alpha[0] + s.alpha[1]) * 10.0).round() as u32;
    assert_eq!(ps.len(), segs.iter().filter(|s| level(s) > 0).count());
    let mut hist_want = [0usize; 11];
    for s in &segs {
        hist_want[level(s) as usize] += 1;
    }
    let mut hist_got = [0usize; 11];
    for p in &ps {
        let o: f32 = p
            .attrs
            .get("stroke-opacity")
            .map_or(1.0, |v| v.parse().unwrap());
        hist_got[(o * 10.0).round() as usize] += 1;
        assert_eq!(subpaths(&p.attrs["d"])[0].0.len(), 2);
    }
    hist_want[0] = 0;
    // Interpolation at a cut never happens here (nothing hides them), so the levels are the
    // segments' own.
    assert_eq!(hist_got, hist_want);
    // Small: well under 70 bytes per segment.
    assert!(doc.len() < 70 * segs.len(), "{} bytes", doc.len());
}

#[test]
fn empty_camera_clamps_size_and_bad_segments_draw_nothing() {
    let bad = Segment {
        kind: LineType::Contour,
        face: 0,
        p: [Vec3::new(f32::NAN, 0.0, 0.0), Vec3::new(0.1, 0.0, 0.0)],
        edge: [linedraw_core::NO_EDGE; 2],
        alpha: [1.0; 2],
    };
    let surf = empty_view_surface();
    let cam = camera(0, 0);
    let doc = depth_svg(&surf, &[bad], &cam, &DrawOptions::default());
    let (root, elems) = parse(&doc);
    assert_eq!(root["viewBox"], "0 0 1 1");
    assert!(elems.iter().all(|e| e.name != "path"), "{doc}");
}
