//! Vector output of strokes: SVG structure and geometry, silhouette fill, PDF content and
//! pen-plotter ordering.

use glam::{Vec2, Vec3};
use linedraw_core::raster::{DepthBuffer, HiddenLines, SurfaceRef};
use linedraw_core::vector::Stroke;
use linedraw_core::vector::fill::{ring_area, silhouette_polygons};
use linedraw_core::vector::pdf::{PT_PER_MM, PageOptions, strokes_to_pdf};
use linedraw_core::vector::plotter::{PenStats, PlotterOptions, pen_stats, plot_order};
use linedraw_core::vector::svg::{OPACITY_LEVELS, Units, VectorOptions, strokes_to_svg};
use linedraw_core::{Camera, LineType, Projection};
use std::collections::BTreeMap;
use std::f32::consts::PI;
use svg_doc::{group_ids, parse, paths, subpaths};

#[path = "common/svg_doc.rs"]
mod svg_doc;

const W: u32 = 400;
const H: u32 = 300;

fn stroke(kind: LineType, visible: bool, closed: bool, pts: &[(f32, f32)]) -> Stroke {
    Stroke {
        kind,
        chain: 0,
        visible,
        qi: u32::from(!visible),
        closed,
        points: pts.iter().map(|&(x, y)| Vec3::new(x, y, 1.0)).collect(),
        alpha: vec![1.0; pts.len()],
    }
}

/// A small deterministic generator (xorshift).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, a: f32, b: f32) -> f32 {
        a + (b - a) * self.next()
    }
}

// ---------------------------------------------------------------------------------------------
// SVG

fn mixed_strokes() -> Vec<Stroke> {
    vec![
        stroke(
            LineType::Contour,
            true,
            false,
            &[(10.0, 10.0), (100.0, 20.0)],
        ),
        stroke(
            LineType::Contour,
            true,
            true,
            &[(50.0, 50.0), (150.0, 50.0), (150.0, 150.0), (50.0, 150.0)],
        ),
        stroke(
            LineType::Contour,
            false,
            false,
            &[(200.0, 10.0), (210.0, 30.0), (220.0, 10.0)],
        ),
        stroke(
            LineType::Suggestive,
            true,
            false,
            &[(300.0, 200.0), (350.0, 250.0)],
        ),
        stroke(
            LineType::Suggestive,
            false,
            false,
            &[(300.0, 100.0), (320.0, 120.0)],
        ),
        stroke(
            LineType::Boundary,
            true,
            false,
            &[(5.0, 290.0), (395.0, 290.0)],
        ),
    ]
}

#[test]
fn svg_size_in_px_and_mm() {
    let s = mixed_strokes();
    for (units, w, h) in [
        (Units::Px, "400", "300"),
        (Units::Mm { px_per_mm: 4.0 }, "100mm", "75mm"),
        (Units::PageWidthMm(200.0), "200mm", "150mm"),
    ] {
        let opts = VectorOptions {
            units,
            ..VectorOptions::default()
        };
        let (root, _) = parse(&strokes_to_svg(&s, W, H, &opts));
        assert_eq!(root["width"], w, "{units:?}");
        assert_eq!(root["height"], h, "{units:?}");
        assert_eq!(root["viewBox"], "0 0 400 300", "{units:?}");
        assert_eq!(root["xmlns"], "http://www.w3.org/2000/svg");
        assert!(root.contains_key("xmlns:inkscape"));
    }
}

#[test]
fn svg_groups_follow_hidden_mode() {
    let s = mixed_strokes();
    let visible = ["contour-visible", "suggestive-visible", "boundary-visible"];
    let all = [
        "contour-visible",
        "contour-hidden",
        "suggestive-visible",
        "suggestive-hidden",
        "boundary-visible",
        "boundary-hidden",
    ];
    for hidden in [HiddenLines::None, HiddenLines::Dashed, HiddenLines::Show] {
        let opts = VectorOptions {
            hidden,
            ..VectorOptions::default()
        };
        let (_, elems) = parse(&strokes_to_svg(&s, W, H, &opts));
        let ids = group_ids(&elems);
        if hidden == HiddenLines::None {
            assert_eq!(ids, visible);
        } else {
            assert_eq!(ids, all);
        }
        for g in elems.iter().filter(|e| e.name == "g") {
            let a = &g.attrs;
            assert_eq!(a["inkscape:groupmode"], "layer");
            assert_eq!(a["inkscape:label"], a["id"]);
            assert_eq!(a["fill"], "none");
            assert_eq!(a["stroke-linecap"], "round");
            assert_eq!(a["stroke-linejoin"], "round");
            let hid = a["id"].ends_with("-hidden");
            assert_eq!(
                a.contains_key("stroke-dasharray"),
                hid && hidden == HiddenLines::Dashed,
                "{}",
                a["id"]
            );
            assert_eq!(a.contains_key("opacity"), hid, "{}", a["id"]);
            if hid {
                assert_eq!(a["opacity"], "0.35");
            }
        }
        let c = &elems
            .iter()
            .find(|e| e.attrs.get("id").map(String::as_str) == Some("contour-visible"))
            .unwrap()
            .attrs;
        assert_eq!(c["stroke"], "#000000");
        assert_eq!(c["stroke-width"], "2");
    }
}

#[test]
fn svg_one_path_per_stroke_and_closed_ends_with_z() {
    let s = mixed_strokes();
    for hidden in [HiddenLines::None, HiddenLines::Dashed] {
        let opts = VectorOptions {
            hidden,
            ..VectorOptions::default()
        };
        let (_, elems) = parse(&strokes_to_svg(&s, W, H, &opts));
        let n_paths = elems.iter().filter(|e| e.name == "path").count();
        let expected = s
            .iter()
            .filter(|s| s.visible || hidden != HiddenLines::None)
            .count();
        assert_eq!(n_paths, expected, "{hidden:?}");
        // Per group, too.
        for st in &s {
            if !st.visible && hidden == HiddenLines::None {
                continue;
            }
            let id = format!(
                "{}-{}",
                st.kind.long_name(),
                if st.visible { "visible" } else { "hidden" }
            );
            let want = s
                .iter()
                .filter(|t| t.kind == st.kind && t.visible == st.visible)
                .count();
            assert_eq!(paths(&elems, &id).len(), want, "{id}");
        }
    }
    let opts = VectorOptions::default();
    let (_, elems) = parse(&strokes_to_svg(&s, W, H, &opts));
    let cv = paths(&elems, "contour-visible");
    let mut closed_seen = 0;
    for p in cv {
        let d = &p.attrs["d"];
        let sp = subpaths(d);
        assert_eq!(sp.len(), 1);
        if sp[0].0.len() == 4 {
            assert!(d.trim_end().ends_with('Z'), "{d}");
            assert!(sp[0].1);
            assert_eq!(sp[0].0[2], Vec2::new(150.0, 150.0));
            closed_seen += 1;
        } else {
            assert!(!d.contains('Z'), "{d}");
        }
    }
    assert_eq!(closed_seen, 1);
}

#[test]
fn svg_coordinates_have_two_decimals() {
    let s = vec![stroke(
        LineType::Contour,
        true,
        false,
        &[(1.23456, 7.891011), (100.0 / 3.0, 2.0 / 3.0)],
    )];
    let doc = strokes_to_svg(&s, W, H, &VectorOptions::default());
    let (_, elems) = parse(&doc);
    assert_eq!(
        paths(&elems, "contour-visible")[0].attrs["d"],
        "M1.23 7.89 L33.33 0.67"
    );
}

/// Levels of the segments of an open stroke as the writer computes them.
fn levels(alpha: &[f32]) -> Vec<u32> {
    alpha
        .windows(2)
        .map(|w| (0.5 * (w[0] + w[1]) * OPACITY_LEVELS as f32).round() as u32)
        .collect()
}

#[test]
fn svg_alpha_runs_become_paths_with_quantised_opacity() {
    let n = 60;
    let pts: Vec<(f32, f32)> = (0..n).map(|i| (10.0 + 5.0 * i as f32, 100.0)).collect();
    let mut s = stroke(LineType::Suggestive, true, false, &pts);
    // Fades in from 0 to 1 and back down to 0.3.
    s.alpha = (0..n)
        .map(|i| {
            let t = i as f32 / (n - 1) as f32;
            if t < 0.6 {
                t / 0.6
            } else {
                1.0 - (t - 0.6) / 0.4 * 0.7
            }
        })
        .collect();
    let lv = levels(&s.alpha);
    let mut runs: Vec<(u32, usize)> = Vec::new();
    for &l in &lv {
        match runs.last_mut() {
            Some(r) if r.0 == l => r.1 += 1,
            _ => runs.push((l, 1)),
        }
    }
    let drawn: Vec<&(u32, usize)> = runs.iter().filter(|r| r.0 > 0).collect();
    assert!(drawn.len() >= 8, "{runs:?}");
    let (_, elems) = parse(&strokes_to_svg(
        &[s.clone()],
        W,
        H,
        &VectorOptions::default(),
    ));
    let ps = paths(&elems, "suggestive-visible");
    assert_eq!(ps.len(), drawn.len());
    for (p, r) in ps.iter().zip(&drawn) {
        let sp = subpaths(&p.attrs["d"]);
        assert_eq!(sp[0].0.len(), r.1 + 1, "run of {} segments", r.1);
        let op: f32 = p
            .attrs
            .get("stroke-opacity")
            .map_or(1.0, |v| v.parse().unwrap());
        assert!((op - r.0 as f32 / OPACITY_LEVELS as f32).abs() < 1e-6);
    }
    // Runs join up: each starts where the previous one ended (when both are drawn).
    let all: Vec<Vec<Vec2>> = ps
        .iter()
        .map(|p| subpaths(&p.attrs["d"])[0].0.clone())
        .collect();
    for w in all.windows(2) {
        assert_eq!(w[0].last(), w[1].first());
    }
    // Without opacity_from_alpha it is one path of every point.
    let opts = VectorOptions {
        opacity_from_alpha: false,
        ..VectorOptions::default()
    };
    let (_, elems) = parse(&strokes_to_svg(&[s], W, H, &opts));
    let ps = paths(&elems, "suggestive-visible");
    assert_eq!(ps.len(), 1);
    assert_eq!(subpaths(&ps[0].attrs["d"])[0].0.len(), n);
    assert!(!ps[0].attrs.contains_key("stroke-opacity"));
}

#[test]
fn svg_taper_outline_has_twice_the_vertices_and_full_width_in_the_middle() {
    let width = 3.0;
    let mut opts = VectorOptions {
        taper: true,
        ..VectorOptions::default()
    };
    opts.style.for_kind_mut(LineType::Contour).width_px = width;
    // A straight stroke sampled every pixel, and a circular arc sampled every 0.7 degrees.
    let straight: Vec<(f32, f32)> = (0..=200).map(|i| (50.0 + i as f32, 100.0)).collect();
    let arc: Vec<(f32, f32)> = (0..=200)
        .map(|i| {
            let t = i as f32 * 0.7f32.to_radians();
            (200.0 + 80.0 * t.cos(), 150.0 + 80.0 * t.sin())
        })
        .collect();
    for pts in [&straight, &arc] {
        let n = pts.len();
        let s = stroke(LineType::Contour, true, false, pts);
        let (_, elems) = parse(&strokes_to_svg(&[s], W, H, &opts));
        let g = elems
            .iter()
            .find(|e| e.attrs.get("id").map(String::as_str) == Some("contour-visible"))
            .unwrap();
        assert_eq!(g.attrs["fill"], "#000000");
        assert_eq!(g.attrs["stroke"], "none");
        let ps = paths(&elems, "contour-visible");
        assert_eq!(ps.len(), 1);
        let sp = subpaths(&ps[0].attrs["d"]);
        assert_eq!(sp.len(), 1);
        let (ring, closed) = &sp[0];
        assert!(*closed);
        // Left side forward (n points, tips included once), right side back (n - 2).
        assert_eq!(ring.len(), 2 * n - 2, "vertices");
        // Tips lie on the stroke's ends.
        let (a, b) = (Vec2::from(pts[0]), Vec2::from(pts[n - 1]));
        assert!(ring[0].distance(a) < 0.01);
        assert!(ring[n - 1].distance(b) < 0.01);
        // In the middle, the left point i and right point i (index 2n - 2 - i) are one width
        // apart, on either side of the stroke point.
        let i = n / 2;
        let (l, r) = (ring[i], ring[2 * n - 2 - i]);
        assert!((l.distance(r) - width).abs() < 0.02, "{}", l.distance(r));
        assert!(((l + r) * 0.5).distance(Vec2::from(pts[i])) < 0.01);
        // Near a tip the outline is narrower.
        let (l, r) = (ring[3], ring[2 * n - 5]);
        assert!(l.distance(r) < 0.8 * width);
        assert!(l.distance(r) > 0.0);
    }
    // Sparse points: the tapered ends are resampled, so there are more vertices than 2n.
    let s = stroke(
        LineType::Contour,
        true,
        false,
        &[(10.0, 10.0), (300.0, 10.0)],
    );
    let (_, elems) = parse(&strokes_to_svg(&[s], W, H, &opts));
    let sp = subpaths(&paths(&elems, "contour-visible")[0].attrs["d"]);
    assert!(sp[0].0.len() >= 10);
    // Dashed hidden lines stay stroked.
    let opts = VectorOptions {
        hidden: HiddenLines::Dashed,
        ..opts
    };
    let s = stroke(
        LineType::Contour,
        false,
        false,
        &[(10.0, 10.0), (300.0, 10.0)],
    );
    let (_, elems) = parse(&strokes_to_svg(&[s], W, H, &opts));
    let g = elems
        .iter()
        .find(|e| e.attrs.get("id").map(String::as_str) == Some("contour-hidden"))
        .unwrap();
    assert_eq!(g.attrs["fill"], "none");
    assert_eq!(g.attrs["stroke-dasharray"], "4 4");
}

#[test]
fn svg_tapered_closed_stroke_is_a_ring_pair() {
    let n = 100;
    let pts: Vec<(f32, f32)> = (0..n)
        .map(|i| {
            let t = 2.0 * PI * i as f32 / n as f32;
            (200.0 + 50.0 * t.cos(), 150.0 + 50.0 * t.sin())
        })
        .collect();
    let opts = VectorOptions {
        taper: true,
        ..VectorOptions::default()
    };
    let s = stroke(LineType::Contour, true, true, &pts);
    let (_, elems) = parse(&strokes_to_svg(&[s], W, H, &opts));
    let sp = subpaths(&paths(&elems, "contour-visible")[0].attrs["d"]);
    assert_eq!(sp.len(), 2);
    for (ring, closed) in &sp {
        assert!(closed);
        assert_eq!(ring.len(), n);
    }
    let c = Vec2::new(200.0, 150.0);
    let r0 = sp[0].0[0].distance(c);
    let r1 = sp[1].0[0].distance(c);
    assert!(((r0 - r1).abs() - 2.0).abs() < 0.02, "{r0} {r1}");
}

#[test]
fn svg_fill_is_drawn_before_the_lines() {
    let square = vec![
        Vec2::new(10.0, 10.0),
        Vec2::new(90.0, 10.0),
        Vec2::new(90.0, 90.0),
        Vec2::new(10.0, 90.0),
    ];
    let hole = vec![
        Vec2::new(40.0, 40.0),
        Vec2::new(60.0, 40.0),
        Vec2::new(60.0, 60.0),
    ];
    let opts = VectorOptions {
        fill: Some(([200, 210, 220], vec![square, hole])),
        ..VectorOptions::default()
    };
    let doc = strokes_to_svg(&mixed_strokes(), W, H, &opts);
    let (_, elems) = parse(&doc);
    let ids = group_ids(&elems);
    assert_eq!(ids[0], "fill");
    let fill_pos = elems
        .iter()
        .position(|e| e.name == "path" && e.group.as_deref() == Some("fill"))
        .unwrap();
    let first_line = elems
        .iter()
        .position(|e| e.name == "path" && e.group.as_deref() != Some("fill"))
        .unwrap();
    assert!(fill_pos < first_line);
    // The background rectangle is below everything.
    let rect = elems.iter().position(|e| e.name == "rect").unwrap();
    assert!(rect < fill_pos);
    let f = &elems[fill_pos].attrs;
    assert_eq!(f["fill"], "#c8d2dc");
    assert_eq!(f["fill-rule"], "evenodd");
    let sp = subpaths(&f["d"]);
    assert_eq!(sp.len(), 2);
    assert!(sp.iter().all(|s| s.1));
    // Still one path per stroke in the line groups.
    let lines = elems
        .iter()
        .filter(|e| e.name == "path" && e.group.as_deref() != Some("fill"))
        .count();
    assert_eq!(lines, 4);
}

// ---------------------------------------------------------------------------------------------
// Silhouette fill

/// A depth buffer of `w` x `h` pixels covered where a flat annulus (or disc, inner radius 0)
/// centred at pixel `c` with radii in pixels projects.
fn coverage(w: u32, h: u32, c: Vec2, r_in: f32, r_out: f32) -> DepthBuffer {
    let mut db = DepthBuffer::new(w, h);
    add_annulus(&mut db, c, r_in, r_out);
    db
}

/// Rasterises a flat annulus into `db` (see [`coverage`]).
fn add_annulus(db: &mut DepthBuffer, c: Vec2, r_in: f32, r_out: f32) {
    let (w, h) = (db.width(), db.height());
    let cam = Camera {
        eye: Vec3::new(0.0, 0.0, 5.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        projection: Projection::Orthographic { height: h as f32 },
        width: w,
        height: h,
    };
    // Orthographic, one object unit per pixel, image centre at the origin.
    let to_obj = |p: Vec2| Vec3::new(p.x - 0.5 * w as f32, 0.5 * h as f32 - p.y, 0.0);
    let segs = 720;
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    for k in 0..segs {
        let t = 2.0 * PI * k as f32 / segs as f32;
        let d = Vec2::new(t.cos(), t.sin());
        positions.push(to_obj(c + d * r_out));
        positions.push(to_obj(c + d * r_in));
    }
    for k in 0..segs as u32 {
        let (a, b) = (2 * k, 2 * ((k + 1) % segs as u32));
        faces.push([a, b, a + 1]);
        faces.push([b, b + 1, a + 1]);
    }
    let surf = SurfaceRef {
        positions: &positions,
        normals: [&[]; 3],
        faces: &faces,
    };
    db.rasterize(&surf, &cam.projector());
}

#[test]
fn fill_disc_area_is_pi_r_squared() {
    let r = 90.0;
    let db = coverage(256, 240, Vec2::new(130.0, 118.0), 0.0, r);
    let covered = db.depths().iter().filter(|d| d.is_finite()).count() as f32;
    assert!((covered / (PI * r * r) - 1.0).abs() < 0.01, "raster sanity");
    let rings = silhouette_polygons(&db);
    assert_eq!(rings.len(), 1);
    let a = ring_area(&rings[0]);
    assert!((a.abs() / (PI * r * r) - 1.0).abs() < 0.01, "area {a}");
    // Simplified: far fewer points than boundary pixels (each 45-degree staircase or straight
    // run is one side), and every point on a pixel border midpoint or corner-cut.
    assert!(
        rings[0].len() < (2.0 * PI * r) as usize,
        "{}",
        rings[0].len()
    );
    for p in &rings[0] {
        assert!((p.distance(Vec2::new(130.0, 118.0)) - r).abs() < 1.5, "{p}");
        assert_eq!((p.x * 2.0).fract(), 0.0);
        assert_eq!((p.y * 2.0).fract(), 0.0);
    }
}

#[test]
fn fill_annulus_gives_outer_ring_and_hole() {
    let (ri, ro) = (40.0, 100.0);
    let db = coverage(240, 240, Vec2::new(120.0, 120.0), ri, ro);
    let mut rings = silhouette_polygons(&db);
    assert_eq!(rings.len(), 2);
    rings.sort_by(|a, b| ring_area(b).abs().total_cmp(&ring_area(a).abs()));
    let (ao, ai) = (ring_area(&rings[0]), ring_area(&rings[1]));
    assert!((ao.abs() / (PI * ro * ro) - 1.0).abs() < 0.01, "outer {ao}");
    assert!((ai.abs() / (PI * ri * ri) - 1.0).abs() < 0.02, "hole {ai}");
    // Outer and hole rings run opposite ways.
    assert!(ao * ai < 0.0);
    // Even-odd area matches the covered pixel count.
    let covered = db.depths().iter().filter(|d| d.is_finite()).count() as f32;
    assert!(((ao.abs() - ai.abs()) / covered - 1.0).abs() < 0.01);
}

#[test]
fn fill_edge_cases() {
    // Nothing covered: no rings. Everything covered: the image border with its four corners
    // cut (the outline joins midpoints between centres), outer ring negative.
    assert!(silhouette_polygons(&DepthBuffer::new(20, 10)).is_empty());
    let db = coverage(20, 10, Vec2::new(10.0, 5.0), 0.0, 100.0);
    let rings = silhouette_polygons(&db);
    assert_eq!(rings.len(), 1);
    assert_eq!(rings[0].len(), 8, "{:?}", rings[0]);
    assert!(rings[0].contains(&Vec2::new(0.0, 0.5)));
    assert!(rings[0].contains(&Vec2::new(19.5, 10.0)));
    assert!((ring_area(&rings[0]) + 199.5).abs() < 1e-3);
    // A single pixel: a diamond through its edge midpoints.
    let db = coverage(3, 3, Vec2::new(1.5, 1.5), 0.0, 0.45);
    let rings = silhouette_polygons(&db);
    assert_eq!(rings.len(), 1);
    assert_eq!(rings[0].len(), 4);
    assert!((ring_area(&rings[0]) + 0.5).abs() < 1e-6);
    // Two separate discs: two rings of the same orientation; touching diagonally: one.
    let mut db = coverage(200, 100, Vec2::new(50.0, 50.0), 0.0, 30.0);
    add_annulus(&mut db, Vec2::new(150.0, 50.0), 0.0, 30.0);
    let rings = silhouette_polygons(&db);
    assert_eq!(rings.len(), 2);
    assert!(ring_area(&rings[0]) * ring_area(&rings[1]) > 0.0);
}

// ---------------------------------------------------------------------------------------------
// PDF

/// The bytes of the (only) content stream.
fn content_stream(pdf: &[u8]) -> String {
    let s = String::from_utf8_lossy(pdf).to_string();
    let a = s.find("stream\n").expect("a stream") + "stream\n".len();
    let b = s[a..].find("endstream").expect("endstream") + a;
    s[a..b].to_string()
}

fn count_ops(content: &str, op: &str) -> usize {
    content
        .split_ascii_whitespace()
        .filter(|t| *t == op)
        .count()
}

#[test]
fn pdf_header_media_box_and_path_operators() {
    let s = mixed_strokes();
    let opts = VectorOptions::default();
    let page = PageOptions::default();
    let pdf = strokes_to_pdf(&s, W, H, &opts, &page);
    assert!(pdf.starts_with(b"%PDF-"));
    let text = String::from_utf8_lossy(&pdf).to_string();
    let mb = text.find("/MediaBox [").expect("MediaBox") + "/MediaBox [".len();
    let end = text[mb..].find(']').unwrap() + mb;
    let nums: Vec<f32> = text[mb..end]
        .split_ascii_whitespace()
        .map(|t| t.parse().unwrap())
        .collect();
    assert_eq!(nums.len(), 4);
    assert_eq!(&nums[..2], &[0.0, 0.0]);
    assert!((nums[2] - 210.0 * PT_PER_MM).abs() < 0.01, "{nums:?}");
    assert!((nums[3] - 297.0 * PT_PER_MM).abs() < 0.01, "{nums:?}");
    assert!((nums[2] - 595.28).abs() < 0.01);

    let c = content_stream(&pdf);
    let drawn: Vec<&Stroke> = s.iter().filter(|s| s.visible).collect();
    assert_eq!(count_ops(&c, "m"), drawn.len());
    let ls: usize = drawn.iter().map(|s| s.points.len() - 1).sum();
    assert_eq!(count_ops(&c, "l"), ls);
    assert_eq!(count_ops(&c, "h"), 1, "one closed stroke");
    assert_eq!(count_ops(&c, "S"), drawn.len());
    assert_eq!(count_ops(&c, "d"), 0, "no dashes without hidden lines");
    assert_eq!(count_ops(&c, "q"), count_ops(&c, "Q"));
    assert!(pdf.ends_with(b"%%EOF") || pdf.ends_with(b"%%EOF\n"));
}

/// The operands of every `m` in order.
fn move_tos(content: &str) -> Vec<(f32, f32)> {
    let toks: Vec<&str> = content.split_ascii_whitespace().collect();
    toks.iter()
        .enumerate()
        .filter(|(_, t)| **t == "m")
        .map(|(i, _)| (toks[i - 2].parse().unwrap(), toks[i - 1].parse().unwrap()))
        .collect()
}

#[test]
fn pdf_fits_centres_and_flips() {
    // One stroke from the image's top-left corner to its bottom-right corner.
    let s = vec![stroke(
        LineType::Contour,
        true,
        false,
        &[(0.0, 0.0), (400.0, 300.0)],
    )];
    let page = PageOptions {
        size_mm: (297.0, 210.0),
        margin_mm: 20.0,
        fit: true,
    };
    let pdf = strokes_to_pdf(&s, W, H, &VectorOptions::default(), &page);
    let c = content_stream(&pdf);
    let (pw, ph) = (297.0 * PT_PER_MM, 210.0 * PT_PER_MM);
    let m = 20.0 * PT_PER_MM;
    // Landscape A4 with 20 mm margins: the height limits, scale = (ph - 2m) / 300.
    let scale = ((pw - 2.0 * m) / 400.0).min((ph - 2.0 * m) / 300.0);
    assert!((scale - (ph - 2.0 * m) / 300.0).abs() < 1e-6);
    let (x0, y0) = move_tos(&c)[0];
    assert!((x0 - 0.5 * (pw - 400.0 * scale)).abs() < 0.01, "{x0}");
    assert!(
        (y0 - (ph - m)).abs() < 0.01,
        "top of the image at the top margin: {y0}"
    );
    let toks: Vec<&str> = c.split_ascii_whitespace().collect();
    let li = toks.iter().position(|t| *t == "l").unwrap();
    let (x1, y1): (f32, f32) = (toks[li - 2].parse().unwrap(), toks[li - 1].parse().unwrap());
    assert!((x1 - (pw - x0)).abs() < 0.01, "centred: {x1}");
    assert!(
        (y1 - m).abs() < 0.01,
        "bottom of the image at the bottom margin: {y1}"
    );
    // Width scaled with the drawing: 2 px contours.
    let wi = toks.iter().position(|t| *t == "w").unwrap();
    let w: f32 = toks[wi - 1].parse().unwrap();
    assert!((w - 2.0 * scale).abs() < 1e-3, "{w}");
    // Not fitted, pixel units: 0.75 pt per pixel, still centred.
    let page = PageOptions { fit: false, ..page };
    let c = content_stream(&strokes_to_pdf(&s, W, H, &VectorOptions::default(), &page));
    let (x0, y0) = move_tos(&c)[0];
    assert!((x0 - 0.5 * (pw - 300.0)).abs() < 0.01);
    assert!((y0 - 0.5 * (ph + 225.0)).abs() < 0.01);
}

#[test]
fn pdf_dashes_opacity_and_fill() {
    let s = mixed_strokes();
    let opts = VectorOptions {
        hidden: HiddenLines::Dashed,
        ..VectorOptions::default()
    };
    let pdf = strokes_to_pdf(&s, W, H, &opts, &PageOptions::default());
    let c = content_stream(&pdf);
    assert_eq!(count_ops(&c, "m"), s.len());
    let ls: usize = s.iter().map(|s| s.points.len() - 1).sum();
    assert_eq!(count_ops(&c, "l"), ls);
    // Two hidden layers with strokes, each dashed.
    assert_eq!(count_ops(&c, "d"), 2);
    assert!(count_ops(&c, "gs") >= 2);
    let text = String::from_utf8_lossy(&pdf).to_string();
    assert!(text.contains("/ExtGState"));
    assert!(text.contains("/CA 0.35"), "hidden opacity as CA");
    // Show: faint but not dashed.
    let opts = VectorOptions {
        hidden: HiddenLines::Show,
        ..VectorOptions::default()
    };
    let c = content_stream(&strokes_to_pdf(&s, W, H, &opts, &PageOptions::default()));
    assert_eq!(count_ops(&c, "d"), 0);
    assert!(count_ops(&c, "gs") >= 2);
    // Fill and taper: filled with even-odd, one m per ring, no stroking.
    let opts = VectorOptions {
        taper: true,
        fill: Some((
            [220, 220, 220],
            vec![vec![
                Vec2::new(0.0, 0.0),
                Vec2::new(10.0, 0.0),
                Vec2::new(10.0, 10.0),
            ]],
        )),
        ..VectorOptions::default()
    };
    let vis: Vec<Stroke> = s.iter().filter(|s| s.visible).cloned().collect();
    let c = content_stream(&strokes_to_pdf(&vis, W, H, &opts, &PageOptions::default()));
    assert_eq!(count_ops(&c, "S"), 0);
    // One fill for the silhouette, one per tapered stroke.
    assert_eq!(count_ops(&c, "f*"), 1 + vis.len());
    // Closed tapered stroke: two rings.
    assert_eq!(count_ops(&c, "m"), 1 + vis.len() + 1);
}

// ---------------------------------------------------------------------------------------------
// Plotter

fn no_processing() -> PlotterOptions {
    PlotterOptions {
        min_alpha: 0.0,
        merge_tol_px: -1.0,
        min_length_px: 0.0,
        simplify_tol_px: 0.0,
        ..PlotterOptions::default()
    }
}

fn random_strokes(rng: &mut Rng, n: usize, layers: bool) -> Vec<Stroke> {
    (0..n)
        .map(|i| {
            let k = 2 + (rng.next() * 4.0) as usize;
            let mut p = Vec2::new(rng.range(0.0, 1000.0), rng.range(0.0, 800.0));
            let mut pts = vec![(p.x, p.y)];
            for _ in 1..k {
                p += Vec2::new(rng.range(-15.0, 15.0), rng.range(-15.0, 15.0));
                pts.push((p.x, p.y));
            }
            let kind = if layers {
                LineType::ALL[i % 3]
            } else {
                LineType::Contour
            };
            let visible = !layers || i % 5 != 0;
            let mut s = stroke(kind, visible, layers && i % 7 == 0 && k > 2, &pts);
            s.chain = i as u64;
            s.alpha = (0..k).map(|j| j as f32 / k as f32).collect();
            s
        })
        .collect()
}

/// Every point (x, y, depth bits) with its alpha, sorted.
fn point_multiset(strokes: &[Stroke]) -> Vec<(u32, u32, u32, u32)> {
    let mut v: Vec<_> = strokes
        .iter()
        .flat_map(|s| {
            s.points
                .iter()
                .zip(&s.alpha)
                .map(|(p, a)| (p.x.to_bits(), p.y.to_bits(), p.z.to_bits(), a.to_bits()))
        })
        .collect();
    v.sort_unstable();
    v
}

#[test]
fn plot_order_never_travels_more_and_keeps_every_point() {
    for seed in 1..6u64 {
        let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let s = random_strokes(&mut rng, 400, true);
        let before = pen_stats(&s);
        let (out, rep) = plot_order(s.clone(), &no_processing());
        assert_eq!(rep.before, before);
        assert_eq!(rep.after, pen_stats(&out));
        assert_eq!(out.len(), s.len());
        assert!(rep.after.pen_up_px <= rep.before.pen_up_px, "{rep}");
        assert!(rep.after.pen_up_px < 0.5 * rep.before.pen_up_px, "{rep}");
        assert!(
            (rep.after.pen_down_px - before.pen_down_px).abs() < 1e-6 * before.pen_down_px + 1e-2
        );
        assert_eq!(point_multiset(&out), point_multiset(&s));
        // Layers come out in the fixed order, each stroke with its own kind and visibility.
        let idx = |s: &Stroke| s.kind as usize * 2 + usize::from(!s.visible);
        assert!(out.windows(2).all(|w| idx(&w[0]) <= idx(&w[1])));
        // Each output stroke is an input stroke, maybe reversed or (closed) rotated.
        let by_chain: BTreeMap<u64, &Stroke> = s.iter().map(|s| (s.chain, s)).collect();
        for o in &out {
            let i = by_chain[&o.chain];
            assert_eq!(o.closed, i.closed);
            let n = i.points.len();
            let ok = if i.closed {
                (0..n).any(|r| (0..n).all(|k| o.points[k] == i.points[(k + r) % n]))
            } else {
                o.points == i.points || o.points.iter().eq(i.points.iter().rev())
            };
            assert!(ok, "stroke {} changed", o.chain);
        }
    }
}

#[test]
fn plot_order_shuffled_grid_gets_much_shorter() {
    let mut rng = Rng(42);
    let mut s = Vec::new();
    for j in 0..30 {
        for i in 0..30 {
            let (x, y) = (10.0 + 10.0 * i as f32, 10.0 + 10.0 * j as f32);
            s.push(stroke(
                LineType::Contour,
                true,
                false,
                &[(x, y), (x + 3.0, y)],
            ));
        }
    }
    // Fisher–Yates.
    for i in (1..s.len()).rev() {
        let j = (rng.next() * (i + 1) as f32) as usize % (i + 1);
        s.swap(i, j);
    }
    let (out, rep) = plot_order(s, &no_processing());
    assert_eq!(out.len(), 900);
    assert!(rep.after.pen_up_px < rep.before.pen_up_px);
    // A boustrophedon tour needs about 900 * 7 px; random order needs far more.
    assert!(rep.after.pen_up_px < 1.3 * 900.0 * 7.0 + 400.0, "{rep}");
    assert!(rep.after.pen_up_px < 0.1 * rep.before.pen_up_px, "{rep}");
}

#[test]
fn two_opt_never_increases_travel_over_nearest_neighbour() {
    for seed in 1..9u64 {
        let mut rng = Rng(seed * 7919 + 3);
        let s = random_strokes(&mut rng, 300 + 50 * seed as usize, seed % 2 == 0);
        let nn = PlotterOptions {
            two_opt: false,
            ..no_processing()
        };
        let (_, a) = plot_order(s.clone(), &nn);
        let (_, b) = plot_order(s, &no_processing());
        assert!(
            b.after.pen_up_px <= a.after.pen_up_px + 1e-3,
            "seed {seed}: 2-opt {} > nn {}",
            b.after.pen_up_px,
            a.after.pen_up_px
        );
        // And on random strokes it does find something.
        assert!(b.after.pen_up_px < 0.99 * a.after.pen_up_px, "seed {seed}");
        assert_eq!(a.after.strokes, b.after.strokes);
    }
}

#[test]
fn merge_joins_strokes_whose_ends_meet() {
    let a = stroke(
        LineType::Contour,
        true,
        false,
        &[(0.0, 0.0), (10.0, 0.0), (20.0, 0.0)],
    );
    // Ends at a's end: must be reversed to join.
    let b = stroke(
        LineType::Contour,
        true,
        false,
        &[(30.0, 5.0), (25.0, 2.0), (20.0, 0.0)],
    );
    // Same place but hidden: another layer, not merged.
    let c = stroke(
        LineType::Contour,
        false,
        false,
        &[(20.0, 0.0), (20.0, 10.0)],
    );
    // Starts 0.3 px from b's free end: merged, the gap drawn.
    let d = stroke(LineType::Contour, true, false, &[(30.3, 5.0), (40.0, 5.0)]);
    let input = vec![a, b, c, d];
    let before = pen_stats(&input);
    let opts = PlotterOptions {
        merge_tol_px: 0.5,
        ..no_processing()
    };
    let (out, rep) = plot_order(input.clone(), &opts);
    assert_eq!(rep.merged, 2);
    assert_eq!(out.len(), 2);
    let merged = out.iter().find(|s| s.visible).unwrap();
    assert_eq!(merged.points.len(), 3 + 2 + 2, "the shared point once");
    assert!(!merged.closed);
    assert_eq!(merged.alpha.len(), merged.points.len());
    let gap = 0.3;
    assert!(
        (rep.after.pen_down_px - (before.pen_down_px + gap)).abs() < 1e-3,
        "{rep}"
    );
    // Without the far stroke, the pen-down length is exactly the same.
    let (out, rep) = plot_order(input[..3].to_vec(), &opts);
    assert_eq!(out.len(), 2);
    assert_eq!(rep.merged, 1);
    assert!((rep.after.pen_down_px - pen_stats(&input[..3]).pen_down_px).abs() < 1e-3);
    // Merging disabled: nothing joined.
    let (out, _) = plot_order(input, &no_processing());
    assert_eq!(out.len(), 4);
}

#[test]
fn merge_closes_a_loop() {
    let a = stroke(
        LineType::Boundary,
        true,
        false,
        &[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0)],
    );
    let b = stroke(
        LineType::Boundary,
        true,
        false,
        &[(10.0, 10.0), (0.0, 10.0), (0.0, 0.0)],
    );
    let (out, rep) = plot_order(
        vec![a, b],
        &PlotterOptions {
            merge_tol_px: 0.1,
            ..no_processing()
        },
    );
    assert_eq!(out.len(), 1);
    assert!(out[0].closed);
    assert_eq!(out[0].points.len(), 4);
    assert!((rep.after.pen_down_px - 40.0).abs() < 1e-4);
    assert!((rep.before.pen_down_px - 40.0).abs() < 1e-4);
}

#[test]
fn rdp_removes_wiggles_below_tolerance_only() {
    let pts: Vec<(f32, f32)> = (0..=100)
        .map(|i| (i as f32, 50.0 + if i % 2 == 0 { 0.01 } else { -0.01 }))
        .collect();
    let opts = PlotterOptions {
        simplify_tol_px: 0.1,
        ..no_processing()
    };
    let s = stroke(LineType::Contour, true, false, &pts);
    let (out, rep) = plot_order(vec![s], &opts);
    assert_eq!(out[0].points.len(), 2);
    assert_eq!(rep.points_removed, 99);
    let ends = [out[0].points[0].x, out[0].points[1].x];
    assert!(ends.contains(&0.0) && ends.contains(&100.0));
    // A bump above the tolerance survives.
    let mut pts = pts;
    pts[50].1 += 1.0;
    let (out, _) = plot_order(vec![stroke(LineType::Contour, true, false, &pts)], &opts);
    assert_eq!(out[0].points.len(), 5, "ends, bump and its two neighbours");
    assert!(out[0].points.iter().any(|p| p.x == 50.0));
    // Alpha follows the kept points.
    assert_eq!(out[0].alpha.len(), out[0].points.len());
    // A closed square with many points on its sides keeps its four corners.
    let mut sq = Vec::new();
    for k in 0..4 {
        for i in 0..10 {
            let t = i as f32;
            sq.push(match k {
                0 => (t, 0.0),
                1 => (10.0, t),
                2 => (10.0 - t, 10.0),
                _ => (0.0, 10.0 - t),
            });
        }
    }
    let (out, _) = plot_order(vec![stroke(LineType::Contour, true, true, &sq)], &opts);
    assert!(out[0].closed);
    assert_eq!(out[0].points.len(), 4, "{:?}", out[0].points);
    assert!((out[0].length() - 40.0).abs() < 1e-4);
}

#[test]
fn short_strokes_are_dropped_exactly_below_the_threshold() {
    let lengths = [0.5f32, 1.0, 1.9, 2.0, 2.1, 5.0, 0.0, 3.0];
    let s: Vec<Stroke> = lengths
        .iter()
        .enumerate()
        .map(|(i, &l)| {
            let y = 20.0 * i as f32;
            let mut s = stroke(LineType::Suggestive, true, false, &[(0.0, y), (l, y)]);
            s.chain = i as u64;
            s
        })
        .collect();
    let opts = PlotterOptions {
        min_length_px: 2.0,
        ..no_processing()
    };
    let (out, rep) = plot_order(s, &opts);
    let mut kept: Vec<u64> = out.iter().map(|s| s.chain).collect();
    kept.sort_unstable();
    assert_eq!(kept, vec![3, 4, 5, 7]);
    assert_eq!(rep.dropped, 4);
    assert_eq!(rep.after.strokes, 4);
}

#[test]
fn simplification_keeps_points_and_length_within_tolerance() {
    let mut rng = Rng(99);
    let s: Vec<Stroke> = (0..200)
        .map(|i| {
            let mut p = Vec2::new(rng.range(0.0, 500.0), rng.range(0.0, 500.0));
            let dir = Vec2::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)).normalize_or(Vec2::X);
            let pts: Vec<(f32, f32)> = (0..30)
                .map(|_| {
                    p += dir * 2.0 + dir.perp() * rng.range(-0.4, 0.4);
                    (p.x, p.y)
                })
                .collect();
            let mut s = stroke(LineType::Contour, true, i % 10 == 0, &pts);
            s.chain = i;
            s
        })
        .collect();
    let tol = 0.5;
    let opts = PlotterOptions {
        simplify_tol_px: tol,
        ..no_processing()
    };
    let before = pen_stats(&s);
    let (out, rep) = plot_order(s.clone(), &opts);
    assert!(rep.points_removed > 1000, "{rep}");
    let total_in: usize = s.iter().map(|s| s.points.len()).sum();
    let total_out: usize = out.iter().map(|s| s.points.len()).sum();
    assert_eq!(total_in - total_out, rep.points_removed);
    // Every kept point is an input point of the same stroke (multiset inclusion).
    let input = point_multiset(&s);
    let output = point_multiset(&out);
    let mut it = input.iter();
    for p in &output {
        assert!(it.any(|q| q == p), "point {p:?} not in the input");
    }
    // Simplifying shortens a polyline, by at most twice the tolerance per removed point.
    let d = before.pen_down_px - rep.after.pen_down_px;
    assert!(d >= -1e-2, "{d}");
    assert!(d <= 2.0 * tol as f64 * rep.points_removed as f64, "{d}");
}

#[test]
fn plot_order_handles_five_thousand_strokes_quickly() {
    let mut rng = Rng(5);
    let s = random_strokes(&mut rng, 5000, true);
    let t = std::time::Instant::now();
    let (out, rep) = plot_order(s, &PlotterOptions::default());
    let dt = t.elapsed();
    eprintln!("{rep}\n5000 strokes in {dt:?}");
    assert!(dt.as_secs_f32() < 5.0, "{dt:?}");
    assert!(!out.is_empty());
    assert!(rep.after.pen_up_px < 0.2 * rep.before.pen_up_px);
    let table = rep.to_string();
    assert!(table.contains("before") && table.contains("after") && table.contains("pen-up"));
}

#[test]
fn pen_stats_counts_closing_side_and_start_travel() {
    let sq = stroke(
        LineType::Contour,
        true,
        true,
        &[(3.0, 4.0), (13.0, 4.0), (13.0, 14.0), (3.0, 14.0)],
    );
    let line = stroke(LineType::Contour, true, false, &[(3.0, 8.0), (3.0, 20.0)]);
    let st = pen_stats(&[sq, line]);
    assert_eq!(
        st,
        PenStats {
            pen_down_px: 52.0,
            pen_up_px: 5.0 + 4.0,
            strokes: 2
        }
    );
}

fn with_alpha(mut s: Stroke, alpha: &[f32]) -> Stroke {
    assert_eq!(alpha.len(), s.points.len());
    s.alpha = alpha.to_vec();
    s
}

#[test]
fn plotter_keeps_or_drops_faded_segments_by_mean_alpha() {
    let pts: Vec<(f32, f32)> = (0..6).map(|i| (10.0 * i as f32, 5.0)).collect();
    // Segment means 1, 0.5, 0, 0.45, 0.95: the second is kept (>= 0.5), the third and fourth
    // left out (one faded run), so the stroke falls apart into points 0..=2 and 4..=5.
    let s = with_alpha(
        stroke(LineType::Suggestive, true, false, &pts),
        &[1.0, 1.0, 0.0, 0.0, 0.9, 1.0],
    );
    let opts = PlotterOptions {
        min_alpha: 0.5,
        ..no_processing()
    };
    let (out, rep) = plot_order(vec![s.clone()], &opts);
    assert_eq!(rep.faded, 1);
    assert_eq!(
        rep.before.strokes, 2,
        "before counts the strokes after the fade rule"
    );
    assert_eq!(rep.after.strokes, 2);
    let mut xs: Vec<Vec<f32>> = out
        .iter()
        .map(|s| {
            let mut v: Vec<f32> = s.points.iter().map(|p| p.x).collect();
            v.sort_by(f32::total_cmp);
            v
        })
        .collect();
    xs.sort_by(|a, b| a[0].total_cmp(&b[0]));
    assert_eq!(xs, vec![vec![0.0, 10.0, 20.0], vec![40.0, 50.0]]);
    assert!((rep.after.pen_down_px - 30.0).abs() < 1e-4);
    // min_alpha 0 keeps everything; min_alpha above every mean drops the whole stroke.
    let (out, rep) = plot_order(vec![s.clone()], &no_processing());
    assert_eq!((out.len(), rep.faded), (1, 0));
    let (out, rep) = plot_order(
        vec![s],
        &PlotterOptions {
            min_alpha: 1.5,
            ..no_processing()
        },
    );
    assert_eq!((out.len(), rep.faded), (0, 1));
    // The default rule is one half.
    assert_eq!(PlotterOptions::default().min_alpha, 0.5);
}

#[test]
fn plotter_fade_cuts_a_closed_stroke_into_one_open_run_around_the_cut() {
    let sq = [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)];
    // Segments 0-1, 1-2, 2-3, 3-0 with means 0.5, 0.125, 0.5, 0.875: only 1-2 is left out.
    let s = with_alpha(
        stroke(LineType::Contour, true, true, &sq),
        &[1.0, 0.0, 0.25, 0.75],
    );
    let (out, rep) = plot_order(
        vec![s],
        &PlotterOptions {
            min_alpha: 0.5,
            ..no_processing()
        },
    );
    assert_eq!(rep.faded, 1);
    assert_eq!(out.len(), 1);
    assert!(!out[0].closed);
    assert_eq!(out[0].points.len(), 4, "2 -> 3 -> 0 -> 1");
    assert!((rep.after.pen_down_px - 30.0).abs() < 1e-4);
}

#[test]
fn plotter_drops_strokes_too_short_to_draw_even_without_min_length() {
    let s = stroke(LineType::Contour, true, false, &[(1.0, 1.0), (1.0, 1.0)]);
    let (out, rep) = plot_order(vec![s], &no_processing());
    assert!(out.is_empty());
    assert_eq!(rep.dropped, 1);
}
