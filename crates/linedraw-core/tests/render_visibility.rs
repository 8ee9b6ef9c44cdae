//! Pass 1 (depth buffer) and pass 2 (visibility splitting) against a sphere with known answers.

#[path = "common/render_geom.rs"]
mod geom;

use geom::*;
use glam::{Vec2, Vec3};
use linedraw_core::raster::{DepthBuffer, Piece, split_visibility};
use linedraw_core::{Camera, LineType, Projection};

const W: u32 = 400;
const H: u32 = 300;

fn sphere_buffer() -> (Shape, Camera, DepthBuffer) {
    let s = uv_sphere(100, 100);
    let cam = camera(W, H);
    let mut db = DepthBuffer::new(W, H);
    db.rasterize(&s.surf(), &cam.projector());
    (s, cam, db)
}

fn split(segs: &[linedraw_core::Segment], cam: &Camera, db: &DepthBuffer) -> Vec<Piece> {
    let mut out = vec![];
    split_visibility(segs, &cam.projector(), db, &mut out);
    out
}

/// Visible and hidden screen length of pieces.
fn lengths(pieces: &[Piece]) -> (f32, f32) {
    let mut v = (0.0, 0.0);
    for p in pieces {
        let l = (p.b.truncate() - p.a.truncate()).length();
        if p.visible { v.0 += l } else { v.1 += l }
    }
    v
}

#[test]
fn sphere_depth_buffer_matches_analytic_values() {
    let (s, _cam, db) = sphere_buffer();
    assert!(s.faces.len() > 19_000, "{}", s.faces.len());
    // Centre pixel sees the sphere's front point at depth 4 (the mesh is inscribed: a bit
    // farther, by much less than 1e-2).
    let d = db.depth_at(W / 2, H / 2);
    assert!((d - 4.0).abs() < 1e-2, "{d}");
    assert!(d >= 4.0 - 1e-4, "{d}");
    assert!(db.depth_at(0, 0).is_infinite());
    assert!(db.depth_at(W - 1, H - 1).is_infinite());
    // Head-on, the depth slope is nearly zero; near the rim, large.
    assert!(
        db.slope_at(W / 2, H / 2) < 1e-3,
        "{}",
        db.slope_at(W / 2, H / 2)
    );
    // Coverage matches the analytic projected disc.
    let r = disc_radius_px(H);
    let covered = db.depths().iter().filter(|d| d.is_finite()).count() as f32;
    let r_eff = (covered / std::f32::consts::PI).sqrt();
    assert!(
        (r_eff - r).abs() < 1.5,
        "coverage radius {r_eff} vs analytic {r}"
    );
    // And pixel by pixel: everything well inside is covered, everything well outside is not.
    let c = Vec2::new(W as f32 / 2.0, H as f32 / 2.0);
    for j in 0..H {
        for i in 0..W {
            let q = Vec2::new(i as f32 + 0.5, j as f32 + 0.5);
            let dist = (q - c).length();
            let fin = db.depth_at(i, j).is_finite();
            if dist < r - 1.5 {
                assert!(fin, "hole at ({i},{j})");
            } else if dist > r + 1.5 {
                assert!(!fin, "spill at ({i},{j})");
            }
        }
    }
}

#[test]
fn near_side_visible_far_side_hidden() {
    let (_s, cam, db) = sphere_buffer();
    // Arcs on the unit sphere, 0.01 rad apart, around (0,0,1) and (0,0,-1).
    let front = sample(60, -0.3, 0.3, |t| {
        Vec3::new(t.sin(), 0.1, t.cos()).normalize()
    });
    let back = sample(60, -0.3, 0.3, |t| {
        Vec3::new(t.sin(), 0.1, -t.cos()).normalize()
    });
    let pf = split(&polyline(&front, LineType::Suggestive), &cam, &db);
    let pb = split(&polyline(&back, LineType::Suggestive), &cam, &db);
    assert_eq!(pf.len(), 60);
    assert!(pf.iter().all(|p| p.visible));
    assert!(pb.iter().all(|p| !p.visible));
    assert_eq!(pb.len(), 60);
    assert!(pf.iter().all(|p| p.kind == LineType::Suggestive));
    // Pieces are in image space: the front arc passes the image centre at depth ~4.
    let mid = pf[30].a;
    assert!(
        (mid.x - W as f32 / 2.0).abs() < 0.1 && (mid.z - 4.0).abs() < 1e-2,
        "{mid}"
    );
}

#[test]
fn segment_passing_behind_the_sphere_is_cut_at_its_outline() {
    let (_s, cam, db) = sphere_buffer();
    let proj = cam.projector();
    // A straight segment behind the sphere, from outside its outline to the middle.
    let (p0, p1) = (Vec3::new(-3.0, 0.3, -1.0), Vec3::new(0.0, 0.3, -1.0));
    let seg = polyline(&[p0, p1], LineType::Boundary);
    let pieces = split(&seg, &cam, &db);
    assert_eq!(pieces.len(), 2, "{pieces:?}");
    assert!(pieces[0].visible && !pieces[1].visible);
    assert_eq!(pieces[0].b, pieces[1].a);
    assert_eq!(pieces[0].a, proj.project(p0));
    // Analytic cut: where the projection crosses the outline circle.
    let r = disc_radius_px(H);
    let c = Vec2::new(W as f32 / 2.0, H as f32 / 2.0);
    let (mut lo, mut hi) = (0.0f32, 1.0f32);
    for _ in 0..40 {
        let m = 0.5 * (lo + hi);
        if (proj.project(p0.lerp(p1, m)).truncate() - c).length() > r {
            lo = m;
        } else {
            hi = m;
        }
    }
    let want = proj.project(p0.lerp(p1, lo)).truncate();
    let got = pieces[0].b.truncate();
    assert!((got - want).length() < 2.0, "cut at {got}, analytic {want}");
}

#[test]
fn arc_over_the_contour_is_cut_once_at_the_contour() {
    let (_s, cam, db) = sphere_buffer();
    let proj = cam.projector();
    // Great circle in the x-z plane from the front (t = 0.3) over the contour to the back.
    let pts = sample(400, 0.3, 2.3, |t| Vec3::new(t.sin(), 0.0, t.cos()));
    let pieces = split(&polyline(&pts, LineType::Contour), &cam, &db);
    let changes = pieces
        .windows(2)
        .filter(|w| w[0].visible != w[1].visible)
        .count();
    assert_eq!(changes, 1);
    assert!(pieces[0].visible && !pieces.last().unwrap().visible);
    let k = pieces.iter().position(|p| !p.visible).unwrap();
    let cut = pieces[k].a.truncate();
    // The contour point: n·v = 0 at z = 1/5.
    let tc = 0.2f32.acos();
    let want = proj.project(Vec3::new(tc.sin(), 0.0, tc.cos())).truncate();
    assert!(
        (cut - want).length() < 2.0,
        "cut at {cut}, contour at {want}"
    );
}

#[test]
fn true_contour_circle_is_visible() {
    let (_s, cam, db) = sphere_buffer();
    let proj = cam.projector();
    let rho = (1.0f32 - 1.0 / 25.0).sqrt();
    let n = 2000;
    let vis = (0..n)
        .filter(|&k| {
            let a = std::f32::consts::TAU * k as f32 / n as f32;
            db.is_visible(proj.project(Vec3::new(rho * a.cos(), rho * a.sin(), 0.2)))
        })
        .count();
    assert!(vis as f32 >= 0.98 * n as f32, "{vis} of {n}");
    // The same circle pushed just behind the outline (z = -0.3 on the sphere) is hidden.
    let rho2 = (1.0f32 - 0.09).sqrt();
    let hid = (0..n)
        .filter(|&k| {
            let a = std::f32::consts::TAU * k as f32 / n as f32;
            !db.is_visible(proj.project(Vec3::new(rho2 * a.cos(), rho2 * a.sin(), -0.3)))
        })
        .count();
    assert!(hid as f32 >= 0.98 * n as f32, "{hid} of {n}");
}

#[test]
fn mesh_contour_lies_on_its_own_surface_and_stays_visible() {
    // The contour as an extractor finds it lies on mesh faces seen nearly edge-on: the slope
    // term of the bias must keep it visible, without an exact test it would flicker.
    let (s, cam, mut db) = sphere_buffer();
    let segs = mesh_contour(&s, cam.eye);
    assert!(segs.len() > 150, "{}", segs.len());
    let pieces = split(&segs, &cam, &db);
    let (v, h) = lengths(&pieces);
    eprintln!("bias default: visible {v} hidden {h}");
    assert!(v >= 0.98 * (v + h), "visible {v} hidden {h}");
    // Total length is about the outline's circumference.
    let circ = std::f32::consts::TAU * disc_radius_px(H);
    assert!(((v + h) - circ).abs() < 0.05 * circ, "{} vs {circ}", v + h);
    // With no bias at all, a sizeable part of it is lost.
    db.set_bias(0.0);
    let (v0, h0) = lengths(&split(&segs, &cam, &db));
    eprintln!("bias 0: visible {v0} hidden {h0}");
    assert!(h0 > 0.5 * (v0 + h0), "bias 0: visible {v0} hidden {h0}");
}

#[test]
fn slope_bias_is_not_too_lenient_on_a_steep_plane() {
    // A square seen almost edge-on (tilted 80 degrees), orthographic.
    let s = square();
    let rot = glam::Quat::from_rotation_x(80f32.to_radians());
    let positions: Vec<Vec3> = s.positions.iter().map(|&p| rot * p).collect();
    let normal = rot * Vec3::Z;
    let shape = Shape::new(positions, vec![normal; 4], s.faces.clone());
    let cam = Camera {
        projection: Projection::Orthographic { height: 3.0 },
        ..camera(W, H)
    };
    let mut db = DepthBuffer::new(W, H);
    db.rasterize(&shape.surf(), &cam.projector());
    let on = polyline(
        &[
            rot * Vec3::new(-0.8, 0.2, 0.0),
            rot * Vec3::new(0.8, 0.2, 0.0),
        ],
        LineType::Boundary,
    );
    let behind = polyline(
        &[
            rot * Vec3::new(-0.8, 0.2, 0.0) - 0.2 * Vec3::Z,
            rot * Vec3::new(0.8, 0.2, 0.0) - 0.2 * Vec3::Z,
        ],
        LineType::Boundary,
    );
    let p_on = split(&on, &cam, &db);
    let p_behind = split(&behind, &cam, &db);
    assert!(p_on.len() == 1 && p_on[0].visible, "{p_on:?}");
    assert!(p_behind.len() == 1 && !p_behind[0].visible, "{p_behind:?}");
    // Orthographic depth is distance along the view axis: the plane's centre is at depth 5.
    // Depth slope: tan(80 deg) object units of depth per object unit of height, 100 px per
    // unit; the centre pixel's centre is half a pixel off the image centre.
    let slope = db.slope_at(W / 2, H / 2);
    let want = 80f32.to_radians().tan() / 100.0;
    assert!((slope - want).abs() < 1e-2 * want, "{slope} vs {want}");
    let d = db.depth_at(W / 2, H / 2);
    assert!((d - 5.0).abs() < 0.5 * slope + 1e-4, "{d}");
}

#[test]
fn odd_inputs_do_not_panic() {
    let (s, cam, db) = sphere_buffer();
    let mut out = vec![Piece {
        kind: LineType::Contour,
        a: Vec3::ZERO,
        b: Vec3::ONE,
        alpha: [1.0; 2],
        visible: true,
    }];
    split_visibility(&[], &cam.projector(), &db, &mut out);
    assert!(out.is_empty());
    let bad = polyline(
        &[
            Vec3::new(f32::NAN, 0.0, 0.0),
            Vec3::ZERO,
            Vec3::new(0.0, 0.0, 5.0),
            Vec3::new(0.0, 0.0, 9.0),
        ],
        LineType::Contour,
    );
    split_visibility(&bad, &cam.projector(), &db, &mut out);
    // The NaN segment and the one wholly behind the eye give nothing; the one reaching the eye
    // is clipped to the near depth.
    assert_eq!(
        out.iter().filter(|p| p.a.is_nan() || p.b.is_nan()).count(),
        0
    );
    assert!(!out.is_empty());
    assert!(out.iter().all(|p| p.a.z > 0.0 && p.b.z > 0.0));
    // Zero-size buffers and surfaces with bad indices.
    let mut empty = DepthBuffer::new(0, 0);
    empty.rasterize(&s.surf(), &cam.projector());
    assert!(empty.is_visible(Vec3::new(0.0, 0.0, 1.0)));
    let faces = [[0u32, 1, 99]];
    let mut db2 = DepthBuffer::new(10, 10);
    db2.rasterize(
        &linedraw_core::raster::SurfaceRef {
            positions: &s.positions[..2],
            normals: [&[]; 3],
            faces: &faces,
        },
        &cam.projector(),
    );
    assert!(db2.depths().iter().all(|d| d.is_infinite()));
}

#[test]
fn same_buffer_and_pieces_with_one_and_two_threads() {
    let s = uv_sphere(100, 100);
    let cam = camera(W, H);
    let segs = mesh_contour(&s, cam.eye);
    let run = |n: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap();
        pool.install(|| {
            let mut db = DepthBuffer::new(W, H);
            db.rasterize(&s.surf(), &cam.projector());
            let mut out = vec![];
            split_visibility(&segs, &cam.projector(), &db, &mut out);
            (db, out)
        })
    };
    let (d1, p1) = run(1);
    let (d2, p2) = run(2);
    assert!(d1 == d2);
    assert_eq!(p1, p2);
}
