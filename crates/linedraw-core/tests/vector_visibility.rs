//! Ray-cast visibility of vector strokes (`vector::visibility`) and its BVH (`spatial::bvh`):
//! analytic answers on spheres, quantitative invisibility, agreement with the depth-buffer
//! method on the shared models, thread independence, and the BVH against brute force.

use glam::Vec3;
use linedraw_core::View;
use linedraw_core::extract::{ExtractParams, extract_view};
use linedraw_core::mesh::shapes::{builtin_blob, icosphere, torus};
use linedraw_core::raster::{DepthBuffer, Piece, SurfaceRef, split_visibility};
use linedraw_core::spatial::bvh::Bvh;
use linedraw_core::vector::visibility::{VisibilityOptions, segment_chains, strokes};
use linedraw_core::vector::{Chain, Stroke};
use linedraw_core::view::FieldParams;
use linedraw_core::view::camera::Viewpoint;
use linedraw_core::{Camera, LineType, Mesh, Projection, Segment, Surface, io};
use linedraw_models::model_path;
use std::time::Instant;

fn surf(s: &Surface) -> SurfaceRef<'_> {
    SurfaceRef::of(s)
}

/// Small deterministic generator (xorshift64*), uniform in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 40) as f32) / (1u64 << 24) as f32
    }

    fn in_box(&mut self, lo: Vec3, hi: Vec3) -> Vec3 {
        lo + (hi - lo) * Vec3::new(self.next(), self.next(), self.next())
    }
}

fn visible_length(strokes: &[Stroke]) -> (f32, f32) {
    let mut v = (0.0, 0.0);
    for s in strokes {
        if s.visible {
            v.0 += s.length();
        } else {
            v.1 += s.length();
        }
    }
    v
}

fn piece_lengths(pieces: &[Piece]) -> (f32, f32) {
    let mut v = (0.0, 0.0);
    for p in pieces {
        let l = p.a.truncate().distance(p.b.truncate());
        if p.visible {
            v.0 += l;
        } else {
            v.1 += l;
        }
    }
    v
}

/// The unit icosphere (level 5, 20480 faces) seen by rtsc's default camera from (0, 0, 5).
fn unit_sphere() -> (Surface, Bvh, Camera) {
    let s = Surface::prepare(icosphere(1.0, 5));
    let bvh = Bvh::new(s.positions(), s.faces());
    let cam = Camera::rtsc_default(Vec3::ZERO, 1.0, 800, 600);
    (s, bvh, cam)
}

/// The point of the mesh seen from `origin` in direction `dir` and its face.
fn on_mesh(bvh: &Bvh, origin: Vec3, dir: Vec3) -> (Vec3, u32) {
    let to = origin + dir.normalize() * 10.0;
    let h = bvh
        .first_hit(origin, to, |_| false)
        .expect("ray hits the mesh");
    (origin.lerp(to, h.t), h.face)
}

/// A chain through the points of the sphere mesh in directions `dirs` from the origin.
fn chain_on_sphere(bvh: &Bvh, dirs: &[Vec3], closed: bool) -> Chain {
    let (points, faces): (Vec<Vec3>, Vec<u32>) =
        dirs.iter().map(|&d| on_mesh(bvh, Vec3::ZERO, d)).unzip();
    let n = points.len();
    let nseg = if closed { n } else { n - 1 };
    Chain {
        kind: LineType::Contour,
        id: 7,
        closed,
        alpha: vec![1.0; n],
        faces: faces[..nseg].to_vec(),
        points,
    }
}

#[test]
fn sphere_near_side_visible_far_side_hidden_with_qi_one() {
    let (s, bvh, cam) = unit_sphere();
    let opts = VisibilityOptions {
        qi: true,
        ..Default::default()
    };
    let ring = |z: f32| -> Vec<Vec3> {
        (0..64)
            .map(|k| {
                let a = std::f32::consts::TAU * k as f32 / 64.0;
                Vec3::new(0.4 * a.cos(), 0.4 * a.sin(), z)
            })
            .collect()
    };
    let near = chain_on_sphere(&bvh, &ring(1.0), true);
    let far = chain_on_sphere(&bvh, &ring(-1.0), true);
    let out = strokes(&[near.clone(), far.clone()], &surf(&s), &bvh, &cam, &opts);
    assert_eq!(out.len(), 2, "{out:?}");
    let (a, b) = (&out[0], &out[1]);
    assert!(a.visible && a.qi == 0 && a.closed && a.points.len() == 64);
    assert!(!b.visible && b.qi == 1 && b.closed && b.points.len() == 64);
    assert!(a.chain == 7 && a.kind == LineType::Contour);
    // Points are the projected chain points.
    let p0 = cam.projector().project(near.points[0]);
    assert!((a.points[0] - p0).length() < 1e-4);
    // Without qi, hidden strokes report one layer.
    let out = strokes(
        &[near.clone(), far.clone()],
        &surf(&s),
        &bvh,
        &cam,
        &VisibilityOptions::default(),
    );
    assert!(out.len() == 2 && out[0].visible && !out[1].visible && out[1].qi == 1);
    // The same with an orthographic camera (rays along the view direction).
    let ortho = Camera {
        projection: Projection::Orthographic { height: 3.0 },
        ..cam
    };
    let out = strokes(&[near, far], &surf(&s), &bvh, &ortho, &opts);
    assert!(out.len() == 2 && out[0].visible && !out[1].visible && out[1].qi == 1);
}

#[test]
fn great_circle_arc_is_cut_once_at_the_silhouette() {
    let (s, bvh, cam) = unit_sphere();
    // Front pole to back pole through +x, in the x-z plane.
    let n = 300;
    let dirs: Vec<Vec3> = (0..=n)
        .map(|k| {
            let phi = std::f32::consts::PI * k as f32 / n as f32;
            Vec3::new(phi.sin(), 0.0, phi.cos())
        })
        .collect();
    let mut chain = chain_on_sphere(&bvh, &dirs, false);
    chain.alpha = (0..=n).map(|k| k as f32 / n as f32).collect();
    for qi in [false, true] {
        let opts = VisibilityOptions {
            qi,
            ..Default::default()
        };
        let out = strokes(std::slice::from_ref(&chain), &surf(&s), &bvh, &cam, &opts);
        assert_eq!(out.len(), 2, "qi {qi}: {out:?}");
        assert!(out[0].visible && !out[1].visible && out[1].qi == 1);
        let cut = *out[0].points.last().unwrap();
        assert_eq!(cut, out[1].points[0]);
        // The silhouette seen from distance 5: cos(phi) = 1/5.
        let phi = 0.2f32.acos();
        let want = cam
            .projector()
            .project(Vec3::new(phi.sin(), 0.0, phi.cos()));
        let d = cut.truncate().distance(want.truncate());
        assert!(d < 2.0, "cut {cut} vs silhouette {want}: {d} px");
        // Alpha is interpolated at the cut, and continuous across it.
        let (a0, a1) = (*out[0].alpha.last().unwrap(), out[1].alpha[0]);
        assert_eq!(a0, a1);
        // (The cut's screen position is quadratic in phi there, so phi itself is looser.)
        assert!((a0 - phi / std::f32::consts::PI).abs() < 0.03, "{a0}");
    }
}

#[test]
fn sphere_own_contour_is_visible() {
    let (s, bvh, cam) = unit_sphere();
    let segs = extract_view(
        &s,
        &View::of(&s, Viewpoint::Eye(cam.eye)),
        FieldParams::default(),
        &ExtractParams::default(),
    );
    assert!(segs.len() > 200);
    let chains = segment_chains(&segs);
    assert_eq!(chains[3].id, 3);
    assert_eq!(chains[3].points, segs[3].p.to_vec());
    for qi in [false, true] {
        let opts = VisibilityOptions {
            qi,
            ..Default::default()
        };
        let out = strokes(&chains, &surf(&s), &bvh, &cam, &opts);
        let (vis, hid) = visible_length(&out);
        assert!(vis > 1000.0, "{vis}");
        assert!(vis >= 0.99 * (vis + hid), "visible {vis} hidden {hid}");
    }
}

#[test]
fn sphere_behind_sphere_has_quantitative_invisibility_two() {
    // Front sphere at the origin, a second one behind it along the view axis, shifted so that
    // its silhouette is partly behind the front one.
    let a = icosphere(1.0, 5);
    let b = icosphere(1.0, 5);
    let nf = a.faces.len() as u32;
    let nv = a.positions.len() as u32;
    let shift = Vec3::new(1.2, 0.0, -3.0);
    let mut positions = a.positions.clone();
    positions.extend(b.positions.iter().map(|&p| p + shift));
    let mut faces = a.faces.clone();
    faces.extend(b.faces.iter().map(|f| f.map(|v| v + nv)));
    let s = Surface::prepare(Mesh::new(positions, faces));
    let bvh = Bvh::new(s.positions(), s.faces());
    let cam = Camera::rtsc_default(Vec3::ZERO, 1.0, 800, 600);
    let segs: Vec<Segment> = extract_view(
        &s,
        &View::of(&s, Viewpoint::Eye(cam.eye)),
        FieldParams::default(),
        &ExtractParams::default(),
    )
    .into_iter()
    .filter(|s| s.kind == LineType::Contour)
    .collect();
    let back: Vec<Segment> = segs.iter().copied().filter(|s| s.face >= nf).collect();
    let front: Vec<Segment> = segs.iter().copied().filter(|s| s.face < nf).collect();
    assert!(back.len() > 100 && front.len() > 100);
    let opts = VisibilityOptions {
        qi: true,
        ..Default::default()
    };
    let out = strokes(&segment_chains(&back), &surf(&s), &bvh, &cam, &opts);
    // The front sphere's disc in the image.
    let pr = cam.projector();
    let c = pr.project(Vec3::ZERO).truncate();
    let r_px = {
        // Tangent point seen from distance 5: at angle acos(1/5) from the view axis.
        let phi = 0.2f32.acos();
        pr.project(Vec3::new(phi.sin(), 0.0, phi.cos()))
            .truncate()
            .distance(c)
    };
    let (mut vis, mut hid) = (0.0, 0.0);
    for st in &out {
        let mid = st.points[st.points.len() / 2].truncate();
        let inside = mid.distance(c) - r_px;
        if st.visible {
            vis += st.length();
            assert_eq!(st.qi, 0);
            assert!(
                inside > -1.0,
                "visible stroke at {mid} inside the disc by {inside}"
            );
        } else {
            hid += st.length();
            assert_eq!(st.qi, 2, "hidden stroke at {mid}: {st:?}");
            assert!(
                inside < 1.0,
                "hidden stroke at {mid} outside the disc by {inside}"
            );
        }
    }
    assert!(vis > 200.0 && hid > 100.0, "visible {vis} hidden {hid}");
    // The front sphere's contour is wholly visible.
    let out = strokes(&segment_chains(&front), &surf(&s), &bvh, &cam, &opts);
    let (vis, hid) = visible_length(&out);
    assert!(hid <= 0.005 * vis, "front: visible {vis} hidden {hid}");
}

/// One shared model: visible length by ray casting against the depth buffer's.
fn compare_with_depth_buffer(name: &str) -> Option<(f32, f32)> {
    let path = model_path(name)?;
    let s = Surface::prepare(io::load(&path).unwrap_or_else(|e| panic!("{name}: {e}")));
    let cam = Camera::rtsc_default(s.bsphere().center, s.bsphere().radius, 1440, 900);
    let segs = extract_view(
        &s,
        &View::of(&s, Viewpoint::Eye(cam.eye)),
        FieldParams::default(),
        &ExtractParams::default(),
    );
    let sr = surf(&s);
    let t = Instant::now();
    let mut db = DepthBuffer::new(1440, 900);
    db.rasterize(&sr, &cam.projector());
    let mut pieces = Vec::new();
    split_visibility(&segs, &cam.projector(), &db, &mut pieces);
    let t_db = t.elapsed();
    let (db_vis, db_hid) = piece_lengths(&pieces);

    let t = Instant::now();
    let bvh = Bvh::new(s.positions(), s.faces());
    let t_bvh = t.elapsed();
    let chains = segment_chains(&segs);
    let t = Instant::now();
    let out = strokes(&chains, &sr, &bvh, &cam, &VisibilityOptions::default());
    let t_rays = t.elapsed();
    let t = Instant::now();
    let out_qi = strokes(
        &chains,
        &sr,
        &bvh,
        &cam,
        &VisibilityOptions {
            qi: true,
            ..Default::default()
        },
    );
    let t_qi = t.elapsed();
    let (vis, hid) = visible_length(&out);
    let (vis_qi, _) = visible_length(&out_qi);
    let rel = (vis - db_vis) / db_vis;
    eprintln!(
        "{name}: {} faces, {} segments: visible {vis:.1} px (hidden {hid:.1}) by rays, \
         {db_vis:.1} px (hidden {db_hid:.1}) by depth buffer: {:+.3}%; qi on: visible \
         {vis_qi:.1}; bvh build {:.1} ms ({} nodes), strokes {:.1} ms, with qi {:.1} ms, \
         depth buffer {:.1} ms",
        s.faces().len(),
        segs.len(),
        100.0 * rel,
        t_bvh.as_secs_f64() * 1e3,
        bvh.node_count(),
        t_rays.as_secs_f64() * 1e3,
        t_qi.as_secs_f64() * 1e3,
        t_db.as_secs_f64() * 1e3,
    );
    // Visibility is the same whether layers are counted or not.
    assert!(
        (vis_qi - vis).abs() <= 1e-3 * vis,
        "{name}: {vis_qi} vs {vis}"
    );
    Some((vis, db_vis))
}

#[test]
fn visible_length_agrees_with_depth_buffer_on_shared_models() {
    for name in ["stanford-bunny.ply", "igea.ply", "stanford-dragon.ply"] {
        let Some((vis, db)) = compare_with_depth_buffer(name) else {
            continue;
        };
        assert!(
            (vis - db).abs() <= 0.01 * db,
            "{name}: visible {vis} px by rays vs {db} px by depth buffer"
        );
    }
}

fn run_threads(threads: usize, s: &Surface, segs: &[Segment], cam: &Camera) -> (Bvh, Vec<Stroke>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let bvh = Bvh::new(s.positions(), s.faces());
        let opts = VisibilityOptions {
            qi: true,
            ..Default::default()
        };
        let out = strokes(&segment_chains(segs), &surf(s), &bvh, cam, &opts);
        (bvh, out)
    })
}

#[test]
fn same_strokes_with_one_and_two_threads() {
    let mut surfaces = vec![Surface::prepare(builtin_blob())];
    if let Some(p) = model_path("stanford-bunny.ply") {
        surfaces.push(Surface::prepare(io::load(&p).unwrap()));
    }
    for s in &surfaces {
        let cam = Camera::rtsc_default(s.bsphere().center, s.bsphere().radius, 1440, 900);
        let segs = extract_view(
            s,
            &View::of(s, Viewpoint::Eye(cam.eye)),
            FieldParams::default(),
            &ExtractParams::default(),
        );
        let (b1, s1) = run_threads(1, s, &segs, &cam);
        let (b2, s2) = run_threads(2, s, &segs, &cam);
        assert!(b1 == b2, "BVH differs between 1 and 2 threads");
        assert!(s1.len() >= segs.len());
        assert!(s1.iter().any(|s| !s.visible));
        assert_eq!(s1, s2);
    }
}

/// Random segments through the mesh's bounding box: the BVH's counts equal brute force.
fn check_against_brute_force(s: &Surface, n: usize, seed: u64) {
    let bvh = Bvh::new(s.positions(), s.faces());
    assert_eq!(bvh.len(), s.faces().len());
    let (lo, hi) = bvh.bounds().unwrap();
    let pad = (hi - lo) * 0.25;
    let mut rng = Rng(seed);
    let mut total = 0;
    let mut skipped = 0;
    for k in 0..n {
        let a = rng.in_box(lo - pad, hi + pad);
        // Some segments end inside the mesh's box, some start at a mesh vertex.
        let b = if k % 3 == 0 {
            s.positions()[(rng.next() * s.positions().len() as f32) as usize]
        } else {
            rng.in_box(lo - pad, hi + pad)
        };
        let want = Bvh::occluders_brute_force(s.positions(), s.faces(), a, b, |_| false);
        let got = bvh.occluders(a, b, |_| false, u32::MAX);
        assert_eq!(got, want, "segment {k}: {a} -> {b}");
        // Stopping at max.
        assert_eq!(bvh.occluders(a, b, |_| false, 1), want.min(1));
        // Skipping even faces.
        let even = |f: u32| f.is_multiple_of(2);
        let want_odd = Bvh::occluders_brute_force(s.positions(), s.faces(), a, b, even);
        assert_eq!(bvh.occluders(a, b, even, u32::MAX), want_odd);
        skipped += want - want_odd;
        total += want;
    }
    assert!(
        total > n as u32 / 4,
        "too few crossings ({total}) to test anything"
    );
    assert!(skipped > 0 && skipped < total);
}

#[test]
fn bvh_counts_equal_brute_force() {
    check_against_brute_force(&Surface::prepare(torus(1.0, 0.4, 120, 48)), 400, 1);
    check_against_brute_force(&Surface::prepare(builtin_blob()), 300, 2);
    if let Some(p) = model_path("stanford-bunny.ply") {
        check_against_brute_force(&Surface::prepare(io::load(&p).unwrap()), 300, 3);
    }
}

#[test]
fn bvh_is_watertight_through_vertices_and_edges() {
    // From the centre of a closed convex mesh outwards, exactly through each vertex and each
    // edge midpoint: exactly one crossing every time, neither lost nor doubled.
    let m = icosphere(1.0, 3);
    let bvh = Bvh::new(&m.positions, &m.faces);
    let mut targets: Vec<Vec3> = m.positions.clone();
    for f in &m.faces {
        for k in 0..3 {
            let (a, b) = (
                m.positions[f[k] as usize],
                m.positions[f[(k + 1) % 3] as usize],
            );
            targets.push((a + b) * 0.5);
        }
    }
    for (i, &p) in targets.iter().enumerate() {
        let n = bvh.occluders(Vec3::ZERO, p * 3.0, |_| false, u32::MAX);
        assert_eq!(n, 1, "target {i} at {p}");
        let h = bvh.first_hit(Vec3::ZERO, p * 3.0, |_| false).unwrap();
        assert!((h.t * 3.0 - p.length()).abs() < 0.05, "{h:?}");
    }
    // Through the whole sphere along the same lines: two crossings.
    for &p in targets.iter().take(200) {
        assert_eq!(bvh.occluders(p * -3.0, p * 3.0, |_| false, u32::MAX), 2);
    }
}

#[test]
fn bvh_holds_every_face_and_bounds_the_mesh() {
    // Build speed is measured by the benchmarks (`cargo bench -p linedraw-core`), not here.
    let Some(p) = model_path("igea.ply") else {
        return;
    };
    let s = io::load(&p).unwrap();
    let bvh = Bvh::new(&s.positions, &s.faces);
    assert_eq!(bvh.len(), s.faces.len());
    assert!(bvh.node_count() < 2 * s.faces.len());
    let (lo, hi) = bvh.bounds().unwrap();
    let (mlo, mhi) = s.positions.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(a, b), &p| (a.min(p), b.max(p)),
    );
    assert_eq!((lo, hi), (mlo, mhi));
}
