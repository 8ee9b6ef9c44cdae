//! SVG output: structure, groups, subpath counts, file size.

#[path = "common/render_geom.rs"]
mod geom;

use geom::*;
use glam::Vec3;
use linedraw_core::render::{
    DepthBuffer, DrawOptions, HiddenLines, Piece, chain_pieces, pieces_to_svg, render_svg,
    split_visibility,
};
use linedraw_core::{Camera, LineSet, LineType, Segment};
use std::collections::BTreeMap;
use svg::node::element::path::{Command, Data};
use svg::parser::Event;

const W: u32 = 400;
const H: u32 = 300;

/// What the tests look at in a parsed document.
#[derive(Debug, Default)]
struct Parsed {
    root: BTreeMap<String, String>,
    /// Group id -> (attributes, number of paths, number of M commands, number of L commands).
    groups: BTreeMap<String, (BTreeMap<String, String>, usize, usize, usize)>,
    rects: usize,
}

fn parse(doc: &str) -> Parsed {
    let mut out = Parsed::default();
    let mut current: Option<String> = None;
    for ev in svg::read(doc).unwrap() {
        match ev {
            Event::Tag(name, ty, attrs) => {
                let attrs: BTreeMap<String, String> = attrs
                    .iter()
                    .map(|(k, v)| (k.clone(), v.to_string()))
                    .collect();
                use svg::node::element::tag::Type;
                match (name, ty) {
                    ("svg", Type::Start) => out.root = attrs,
                    ("rect", _) => out.rects += 1,
                    ("g", Type::Start) => {
                        let id = attrs["id"].clone();
                        out.groups.insert(id.clone(), (attrs, 0, 0, 0));
                        current = Some(id);
                    }
                    ("g", Type::Empty) => {
                        out.groups.insert(attrs["id"].clone(), (attrs, 0, 0, 0));
                    }
                    ("g", Type::End) => current = None,
                    ("path", _) => {
                        let g = out
                            .groups
                            .get_mut(current.as_ref().expect("path in group"))
                            .unwrap();
                        g.1 += 1;
                        let data = Data::parse(&attrs["d"]).unwrap();
                        for c in data.iter() {
                            match c {
                                Command::Move(..) => g.2 += 1,
                                Command::Line(..) => g.3 += 1,
                                other => panic!("unexpected command {other:?}"),
                            }
                        }
                    }
                    _ => {}
                }
            }
            Event::Error(e) => panic!("{e}"),
            _ => {}
        }
    }
    out
}

fn scene() -> (Shape, Camera, Vec<Segment>) {
    let s = uv_sphere(100, 100);
    let cam = camera(W, H);
    let mut segs = mesh_contour(&s, cam.eye);
    // A suggestive line crossing behind the sphere: visible, hidden, visible.
    segs.extend(polyline(
        &sample(100, -2.0, 2.0, |t| Vec3::new(t, 0.2, -1.5)),
        LineType::Suggestive,
    ));
    // A boundary square in front.
    let sq = [
        Vec3::new(-0.3, -0.3, 1.5),
        Vec3::new(0.3, -0.3, 1.5),
        Vec3::new(0.3, 0.3, 1.5),
        Vec3::new(-0.3, 0.3, 1.5),
        Vec3::new(-0.3, -0.3, 1.5),
    ];
    segs.extend(polyline(&sq, LineType::Boundary));
    (s, cam, segs)
}

fn pieces(s: &Shape, cam: &Camera, segs: &[Segment]) -> Vec<Piece> {
    let mut db = DepthBuffer::new(cam.width, cam.height);
    db.rasterize(&s.surf(), &cam.projector());
    let mut out = vec![];
    split_visibility(segs, &cam.projector(), &db, &mut out);
    out
}

#[test]
fn svg_structure_and_subpaths_match_chains() {
    let (s, cam, segs) = scene();
    let doc = render_svg(&s.surf(), &segs, &cam, &DrawOptions::default());
    let p = parse(&doc);
    assert_eq!(p.root["width"], W.to_string());
    assert_eq!(p.root["height"], H.to_string());
    assert_eq!(p.root["viewBox"], format!("0 0 {W} {H}"));
    assert_eq!(p.rects, 1);
    let ids: Vec<&str> = p.groups.keys().map(String::as_str).collect();
    assert_eq!(
        ids,
        ["boundary-visible", "contour-visible", "suggestive-visible"]
    );
    let (attrs, _, _, _) = &p.groups["contour-visible"];
    assert_eq!(attrs["stroke"], "#000000");
    assert_eq!(attrs["stroke-width"], "2");
    assert_eq!(attrs["stroke-linecap"], "round");
    assert_eq!(attrs["fill"], "none");
    assert!(!attrs.contains_key("stroke-dasharray"));

    // One M per visible chain of each kind (all alphas are 1: one opacity level).
    let pcs = pieces(&s, &cam, &segs);
    let chains = chain_pieces(&pcs);
    for kind in LineSet::DEFAULT.iter() {
        let want = chains
            .iter()
            .filter(|c| pcs[c[0].piece].kind == kind && pcs[c[0].piece].visible)
            .count();
        let want_l: usize = chains
            .iter()
            .filter(|c| pcs[c[0].piece].kind == kind && pcs[c[0].piece].visible)
            .map(Vec::len)
            .sum();
        let g = &p.groups[&format!("{}-visible", kind.long_name())];
        assert_eq!(g.2, want, "{kind:?} M commands");
        assert_eq!(g.3, want_l, "{kind:?} L commands");
        assert_eq!(g.1, 1, "{kind:?}: one path per opacity level");
    }
    // The square is one closed chain; the suggestive line is cut into visible, hidden,
    // visible: two visible chains. The mesh contour closes into a few chains at most.
    assert_eq!(p.groups["boundary-visible"].2, 1);
    assert_eq!(p.groups["suggestive-visible"].2, 2);
    assert!(
        p.groups["contour-visible"].2 <= 4,
        "{}",
        p.groups["contour-visible"].2
    );
    assert!(p.groups["contour-visible"].3 > 150);
}

#[test]
fn hidden_groups_only_when_asked_and_dashed() {
    let (s, cam, segs) = scene();
    for hidden in [HiddenLines::Dashed, HiddenLines::Show] {
        let o = DrawOptions {
            hidden,
            ..DrawOptions::default()
        };
        let p = parse(&render_svg(&s.surf(), &segs, &cam, &o));
        let ids: Vec<&str> = p.groups.keys().map(String::as_str).collect();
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
        let g = &p.groups["suggestive-hidden"];
        assert_eq!(g.2, 1, "one hidden chain behind the sphere");
        assert_eq!(g.0["opacity"], "0.35");
        assert_eq!(
            g.0.contains_key("stroke-dasharray"),
            hidden == HiddenLines::Dashed
        );
        assert!(
            !p.groups["suggestive-visible"]
                .0
                .contains_key("stroke-dasharray")
        );
        // Nothing of the boundary square is hidden.
        assert_eq!(p.groups["boundary-hidden"].1, 0);
    }
}

#[test]
fn many_pieces_few_paths_small_file() {
    // 20 000 disjoint short segments with fading alpha, no surface.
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
    let surf = linedraw_core::render::SurfaceRef {
        positions: &[],
        normals: &[],
        faces: &[],
    };
    let cam = camera(W, H);
    let doc = render_svg(&surf, &segs, &cam, &DrawOptions::default());
    let p = parse(&doc);
    let g = &p.groups["suggestive-visible"];
    assert!(g.1 <= 15, "{} paths", g.1);
    // Every piece but the nearly transparent ones (mean alpha < 1/30) is one subpath.
    let faint = segs
        .iter()
        .filter(|s| 0.5 * (s.alpha[0] + s.alpha[1]) < 0.5 / 15.0)
        .count();
    assert_eq!(g.2, segs.len() - faint);
    // Small: well under 30 bytes per segment.
    assert!(doc.len() < 30 * segs.len(), "{} bytes", doc.len());
}

#[test]
fn pieces_to_svg_clamps_size_and_skips_bad_pieces() {
    let bad = Piece {
        kind: LineType::Contour,
        a: Vec3::new(f32::NAN, 1.0, 1.0),
        b: Vec3::new(1.0, 1.0, 1.0),
        alpha: [1.0; 2],
        visible: true,
    };
    let off = Piece {
        a: Vec3::new(-100.0, -100.0, 1.0),
        b: Vec3::new(-50.0, -100.0, 1.0),
        ..bad
    };
    let doc = pieces_to_svg(&[bad, off], 0, 0, &DrawOptions::default());
    let p = parse(&doc);
    assert_eq!(p.root["viewBox"], "0 0 1 1");
    assert!(p.groups.values().all(|g| g.1 == 0));
}
