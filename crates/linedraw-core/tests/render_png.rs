//! PNG output: size, lines, shading, dashes, fading, determinism.

#[path = "common/render_geom.rs"]
mod geom;

use geom::*;
use glam::Vec3;
use linedraw_core::raster::{
    DrawOptions, HiddenLines, Shading, SurfaceRef, render_png, render_rgb,
};
use linedraw_core::{Camera, LineType, Segment};

const W: u32 = 320;
const H: u32 = 240;

fn empty_surf() -> SurfaceRef<'static> {
    SurfaceRef {
        positions: &[],
        normals: [&[]; 3],
        faces: &[],
    }
}

/// A horizontal segment through the image centre (object space y = 0, z = 0).
fn centre_line(alpha: f32) -> Vec<Segment> {
    let mut s = polyline(
        &[Vec3::new(-0.5, 0.0, 0.0), Vec3::new(0.5, 0.0, 0.0)],
        LineType::Contour,
    );
    s[0].alpha = [alpha; 2];
    s
}

fn gray(p: [u8; 3]) -> u8 {
    ((p[0] as u32 + p[1] as u32 + p[2] as u32) / 3) as u8
}

#[test]
fn png_has_the_camera_size_and_draws_lines() {
    let bytes = render_png(
        &empty_surf(),
        &centre_line(1.0),
        &camera(W, H),
        &DrawOptions::default(),
    );
    let (w, h, rgb) = decode_png(&bytes);
    assert_eq!((w, h), (W, H));
    // The line runs along y = H/2 (between rows H/2 - 1 and H/2), 2 px wide: both rows black.
    for i in [W / 2 - 20, W / 2, W / 2 + 20] {
        assert!(
            gray(px(&rgb, w, i, H / 2)) < 10,
            "{:?}",
            px(&rgb, w, i, H / 2)
        );
        assert!(gray(px(&rgb, w, i, H / 2 - 1)) < 10);
        // Three pixels away, background.
        assert_eq!(px(&rgb, w, i, H / 2 + 3), [255; 3]);
        assert_eq!(px(&rgb, w, i, H / 2 - 4), [255; 3]);
    }
    assert_eq!(px(&rgb, w, 5, 5), [255; 3]);
    // Anti-aliased: moved down to run through the centres of row H/2, the rows beside it are
    // at distance 1 from the line, half covered (radius 1 with a 1-pixel falloff).
    let scale = 0.5 * H as f32 / (0.5 * FOV_Y_DEG.to_radians()).tan();
    let y = -0.5 * 5.0 / scale;
    let seg = polyline(
        &[Vec3::new(-0.5, y, 0.0), Vec3::new(0.5, y, 0.0)],
        LineType::Contour,
    );
    let rgb = render_rgb(&empty_surf(), &seg, &camera(W, H), &DrawOptions::default());
    assert!(gray(px(&rgb, W, W / 2, H / 2)) < 3);
    for j in [H / 2 - 1, H / 2 + 1] {
        let g = gray(px(&rgb, W, W / 2, j));
        assert!((g as i32 - 128).abs() <= 4, "row {j}: {g}");
    }
    assert_eq!(px(&rgb, W, W / 2, H / 2 + 2), [255; 3]);
    // Colour per type: the same line as a boundary is blue-ish.
    let mut b = centre_line(1.0);
    b[0].kind = LineType::Boundary;
    let rgb = render_rgb(&empty_surf(), &b, &camera(W, H), &DrawOptions::default());
    let p = px(&rgb, W, W / 2, H / 2);
    assert!(p[2] > p[0] + 100, "{p:?}");
}

#[test]
fn faded_line_is_lighter() {
    let o = DrawOptions::default();
    let full = render_rgb(&empty_surf(), &centre_line(1.0), &camera(W, H), &o);
    let faded = render_rgb(&empty_surf(), &centre_line(0.3), &camera(W, H), &o);
    let (a, b) = (
        gray(px(&full, W, W / 2, H / 2)),
        gray(px(&faded, W, W / 2, H / 2)),
    );
    assert!(a < 10, "{a}");
    // 30 % black over white: about 178.
    assert!((b as i32 - 178).abs() <= 3, "{b}");
}

#[test]
fn overlapping_pieces_do_not_double_darken() {
    // Two half-transparent segments sharing an end: the joint is no darker than the middle.
    let pts = [
        Vec3::new(-0.5, 0.0, 0.0),
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(0.5, 0.0, 0.0),
    ];
    let mut segs = polyline(&pts, LineType::Suggestive);
    for s in &mut segs {
        s.alpha = [0.5; 2];
    }
    let rgb = render_rgb(&empty_surf(), &segs, &camera(W, H), &DrawOptions::default());
    let joint = gray(px(&rgb, W, W / 2, H / 2));
    let middle = gray(px(&rgb, W, W / 2 + 15, H / 2));
    assert!(joint.abs_diff(middle) <= 2, "joint {joint} middle {middle}");
}

#[test]
fn gray_shading_fills_the_disc() {
    let s = uv_sphere(100, 100);
    let o = DrawOptions {
        shading: Shading::Gray,
        ..DrawOptions::default()
    };
    let bytes = render_png(&s.surf(), &[], &camera(W, H), &o);
    let (w, h, rgb) = decode_png(&bytes);
    assert_eq!((w, h), (W, H));
    // Centre: seen head-on, the brightest gray (0.95).
    let c = px(&rgb, w, W / 2, H / 2);
    assert!(c[0] == c[1] && c[1] == c[2], "{c:?}");
    assert!((c[0] as i32 - 242).abs() <= 2, "{c:?}");
    // Towards the rim, darker, but not below 0.35.
    let r = disc_radius_px(H);
    let near_rim = px(&rgb, w, W / 2 + (0.97 * r) as u32, H / 2);
    assert!(near_rim[0] < 180 && near_rim[0] >= 89, "{near_rim:?}");
    for (i, j) in [(0, 0), (W - 1, 0), (0, H - 1), (W - 1, H - 1)] {
        assert_eq!(px(&rgb, w, i, j), [255; 3]);
    }
    // Toon shading: only three gray levels inside the disc.
    let o = DrawOptions {
        shading: Shading::Toon,
        ..o
    };
    let rgb = render_rgb(&s.surf(), &[], &camera(W, H), &o);
    let mut levels: Vec<u8> = rgb
        .chunks_exact(3)
        .map(|p| p[0])
        .filter(|&g| g != 255)
        .collect();
    levels.sort_unstable();
    levels.dedup();
    assert_eq!(levels.len(), 3, "{levels:?}");
}

/// Runs of consecutive pixels along row `j` from `i0` to `i1` classified dark (< 235) or
/// light (> 250); pixels in between end no run.
fn runs(rgb: &[u8], j: u32, i0: u32, i1: u32) -> Vec<(bool, u32)> {
    let mut out: Vec<(bool, u32)> = vec![];
    for i in i0..i1 {
        let g = gray(px(rgb, W, i, j));
        let dark = if g < 235 {
            true
        } else if g > 250 {
            false
        } else {
            continue;
        };
        match out.last_mut() {
            Some((d, n)) if *d == dark => *n += 1,
            _ => out.push((dark, 1)),
        }
    }
    out
}

#[test]
fn hidden_lines_dropped_dashed_or_shown() {
    let s = uv_sphere(100, 100);
    // Behind the sphere, horizontal through the image centre, well inside the disc (the disc
    // radius is ~96 px; the segment spans about 60 px).
    let p0 = Vec3::new(-0.4, 0.0, -2.0);
    let p1 = Vec3::new(0.4, 0.0, -2.0);
    let one = polyline(&[p0, p1], LineType::Contour);
    // The same line as 40 short segments: dashes must run on across them.
    let many = polyline(&sample(40, 0.0, 1.0, |t| p0.lerp(p1, t)), LineType::Contour);
    let cam = camera(W, H);
    let x0 = cam.projector().project(p0).x as u32 + 2;
    let x1 = cam.projector().project(p1).x as u32 - 2;
    for segs in [&one, &many] {
        let none = render_rgb(&s.surf(), segs, &cam, &DrawOptions::default());
        assert!(
            runs(&none, H / 2, x0, x1).iter().all(|r| !r.0),
            "hidden line drawn"
        );

        let o = DrawOptions {
            hidden: HiddenLines::Dashed,
            ..DrawOptions::default()
        };
        let dashed = render_rgb(&s.surf(), segs, &cam, &o);
        let r = runs(&dashed, H / 2, x0, x1);
        let dark: Vec<u32> = r.iter().filter(|r| r.0).map(|r| r.1).collect();
        let light: Vec<u32> = r.iter().filter(|r| !r.0).map(|r| r.1).collect();
        assert!(dark.len() >= 5 && light.len() >= 5, "{r:?}");
        // Whole runs (not the first and last, cut by the window): 4 px dash, 4 px gap; the
        // half-covered pixels at dash ends count as dark.
        let inner = &r[1..r.len() - 1];
        assert!(inner.iter().all(|&(_, n)| (2..=6).contains(&n)), "{r:?}");
        assert!(
            inner.windows(2).all(|p| p[0].1 + p[1].1 == 8),
            "period: {r:?}"
        );
        // Dashes are drawn with the hidden opacity (0.35 of black: about 166), not black.
        let darkest = (x0..x1)
            .map(|i| gray(px(&dashed, W, i, H / 2)))
            .min()
            .unwrap();
        assert!((darkest as i32 - 166).abs() <= 4, "{darkest}");

        let o = DrawOptions {
            hidden: HiddenLines::Show,
            ..DrawOptions::default()
        };
        let shown = render_rgb(&s.surf(), segs, &cam, &o);
        let r = runs(&shown, H / 2, x0, x1);
        assert_eq!(r.len(), 1, "{r:?}");
        assert!(r[0].0);
    }
}

#[test]
fn same_png_with_one_and_two_threads() {
    let s = uv_sphere(100, 100);
    let cam = camera(W, H);
    let mut segs = mesh_contour(&s, cam.eye);
    segs.extend(polyline(
        &sample(200, -2.0, 2.0, |t| Vec3::new(t, 0.3 * t.sin(), -1.5)),
        LineType::Suggestive,
    ));
    let o = DrawOptions {
        hidden: HiddenLines::Dashed,
        shading: Shading::Gray,
        ..DrawOptions::default()
    };
    let run = |n: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap();
        pool.install(|| render_png(&s.surf(), &segs, &cam, &o))
    };
    let (a, b) = (run(1), run(2));
    assert!(a == b, "PNG bytes differ between 1 and 2 threads");
    // And the contour is drawn: dark pixels on the outline to the right of the centre.
    let (w, _, rgb) = decode_png(&a);
    let r = disc_radius_px(H);
    let i = (W as f32 / 2.0 + r) as u32;
    let darkest = (i - 2..=i + 2)
        .map(|i| gray(px(&rgb, w, i, H / 2)))
        .min()
        .unwrap();
    assert!(darkest < 40, "{darkest}");
}

#[test]
fn degenerate_inputs_give_valid_images() {
    let o = DrawOptions {
        hidden: HiddenLines::Dashed,
        shading: Shading::Toon,
        ..DrawOptions::default()
    };
    let cam = Camera {
        width: 0,
        height: 0,
        ..camera(W, H)
    };
    let (w, h, _) = decode_png(&render_png(&empty_surf(), &[], &cam, &o));
    assert_eq!((w, h), (1, 1));
    let mut bad = centre_line(1.0);
    bad[0].p[1] = Vec3::new(f32::NAN, 0.0, 0.0);
    bad.extend(polyline(
        &[Vec3::new(0.0, 0.0, 4.0), Vec3::new(0.0, 0.0, 6.0)],
        LineType::Boundary,
    ));
    bad.extend(polyline(
        &[Vec3::new(-1e9, 0.0, 0.0), Vec3::new(1e9, 1.0, 0.0)],
        LineType::Boundary,
    ));
    let (w, h, rgb) = decode_png(&render_png(&empty_surf(), &bad, &camera(W, H), &o));
    assert_eq!((w, h), (W, H));
    assert_eq!(rgb.len(), (3 * W * H) as usize);
}
