//! View sets and cameras: the Fibonacci lattice is unit and well spread, grid angles are the
//! ones asked for, cameras sit where the view says, and the OpenGL matrices of a camera put a
//! point on the pixel the core's own projector gives.

use glam::{Vec3, Vec4};
use linedraw_batch::Settings;
use linedraw_batch::views::{
    ViewDir, ViewError, ViewSpec, camera_in, fibonacci, grid, near_far, orbit, projection_matrix,
    view_matrix,
};

fn angle(a: Vec3, b: Vec3) -> f32 {
    a.dot(b).clamp(-1.0, 1.0).acos()
}

#[test]
fn fibonacci_points_are_unit_and_well_spread() {
    for n in [2u32, 3, 8, 20, 50, 200, 1000] {
        let p: Vec<Vec3> = fibonacci(n).iter().map(ViewDir::vec).collect();
        assert_eq!(p.len(), n as usize);
        // The spacing of n evenly spread points: each owns 4π/n of the sphere.
        let s = (4.0 * std::f32::consts::PI / n as f32).sqrt();
        for v in &p {
            assert!((v.length() - 1.0).abs() < 1e-6, "{n}: {v}");
        }
        let mut min = f32::MAX;
        for i in 0..p.len() {
            for j in 0..i {
                min = min.min(angle(p[i], p[j]));
            }
        }
        assert!(min > 0.8 * s, "{n}: closest pair {min} rad, spacing {s}");
        // Covering: every direction has a view within 0.85 spacings (sampled on a
        // latitude-longitude net).
        let mut worst = 0f32;
        for a in 0..72 {
            for e in -35..=35 {
                let d = ViewDir::from_angles(5.0 * a as f32, 2.5 * e as f32).vec();
                let near = p.iter().map(|&q| angle(d, q)).fold(f32::MAX, f32::min);
                worst = worst.max(near);
            }
        }
        assert!(
            worst < 0.85 * s,
            "{n}: a direction {worst} rad from every view"
        );
        // The lattice is balanced: its mean is near the centre.
        let mean = p.iter().copied().sum::<Vec3>() / n as f32;
        assert!(mean.length() < 1.5 / n as f32 + 1e-5, "{n}: mean {mean}");
    }
    assert_eq!(fibonacci(8), fibonacci(8), "deterministic");
}

#[test]
fn directions_agree_with_their_angles() {
    for v in fibonacci(40) {
        let back = ViewDir::from_angles(v.azimuth_deg, v.elevation_deg).vec();
        assert!((back - v.vec()).length() < 1e-5, "{v:?}");
    }
}

#[test]
fn grid_and_orbit_angles() {
    let g = grid(4, &[0.0, 30.0, -90.0]);
    assert_eq!(g.len(), 12);
    let az: Vec<f32> = g[..4].iter().map(|v| v.azimuth_deg).collect();
    assert_eq!(az, [0.0, 90.0, 180.0, 270.0]);
    // Azimuth 0 is +z (rtsc's eye), 90 is +x; elevation 30 lifts the eye to y = sin 30°.
    assert!((g[0].vec() - Vec3::Z).length() < 1e-6);
    assert!((g[1].vec() - Vec3::X).length() < 1e-6);
    assert!((g[2].vec() + Vec3::Z).length() < 1e-6);
    for v in &g[4..8] {
        assert_eq!(v.elevation_deg, 30.0);
        assert!((v.vec().y - 0.5).abs() < 1e-6);
    }
    assert!((g[8].vec() + Vec3::Y).length() < 1e-6);
    assert_eq!(orbit(6, 15.0), grid(6, &[15.0]));
    let o = orbit(6, 15.0);
    for pair in o.windows(2) {
        let step = angle(
            Vec3::new(pair[0].vec().x, 0.0, pair[0].vec().z).normalize(),
            Vec3::new(pair[1].vec().x, 0.0, pair[1].vec().z).normalize(),
        );
        assert!((step.to_degrees() - 60.0).abs() < 1e-3);
    }
}

fn around(az: f32, el: f32, d: Option<f32>) -> ViewSpec {
    ViewSpec::Around {
        view: ViewDir::from_angles(az, el),
        distance_radii: d,
    }
}

#[test]
fn cameras_sit_where_the_view_says() {
    let (c, r) = (Vec3::new(1.0, -2.0, 0.5), 2.0);
    let s = Settings::DEFAULT;
    let cam = camera_in(c, r, &around(90.0, 0.0, None), &s).unwrap();
    assert!((cam.eye - (c + Vec3::X * 5.0 * r)).length() < 1e-5);
    assert_eq!(cam.target, c);
    assert_eq!(cam.up, Vec3::Y);
    assert_eq!((cam.width, cam.height), (1440, 900));
    // Straight above: up switches to -z, and the camera is still well defined.
    let top = camera_in(c, r, &around(0.0, 90.0, Some(3.0)), &s).unwrap();
    assert_eq!(top.up, Vec3::NEG_Z);
    assert!((top.eye.distance(c) - 6.0).abs() < 1e-5);
    // The eye inside (or on) the bounding sphere is an error, not a camera.
    for d in [0.5, 1.0] {
        let e = camera_in(c, r, &around(0.0, 0.0, Some(d)), &s).unwrap_err();
        assert!(matches!(e, ViewError::EyeInside { .. }), "{e}");
    }
    let inside = ViewSpec::Eye {
        eye: (c + Vec3::new(0.1, 0.0, 0.0)).to_array(),
        target: None,
        up: None,
    };
    assert!(matches!(
        camera_in(c, r, &inside, &s),
        Err(ViewError::EyeInside { .. })
    ));
    let parallel = ViewSpec::Eye {
        eye: [1.0, 10.0, 0.5],
        target: None,
        up: Some([0.0, 1.0, 0.0]),
    };
    assert_eq!(camera_in(c, r, &parallel, &s), Err(ViewError::UpParallel));
}

#[test]
fn matrices_project_onto_the_projector_s_pixels() {
    let (c, r) = (Vec3::new(0.3, 0.1, -0.2), 0.7);
    let mut s = Settings::DEFAULT;
    s.size = (640, 360);
    for ortho in [false, true] {
        s.ortho = ortho;
        for v in fibonacci(7).into_iter().chain(grid(2, &[90.0, -90.0])) {
            let spec = ViewSpec::Around {
                view: v,
                distance_radii: Some(3.0),
            };
            let cam = camera_in(c, r, &spec, &s).unwrap();
            let (near, far) = near_far(&cam, c, r);
            let m = projection_matrix(&cam, near, far) * view_matrix(&cam);
            let pr = cam.projector();
            for p in [
                c,
                c + Vec3::new(0.5, 0.2, -0.3) * r,
                c + Vec3::new(-0.4, 0.6, 0.1) * r,
            ] {
                let clip = m * Vec4::from((p, 1.0));
                let ndc = clip.truncate() / clip.w;
                let px = (ndc.x + 1.0) * 0.5 * cam.width as f32;
                let py = (1.0 - ndc.y) * 0.5 * cam.height as f32;
                let want = pr.project(p);
                assert!(
                    (px - want.x).abs() < 1e-2 && (py - want.y).abs() < 1e-2,
                    "ortho {ortho} {v:?}: ({px}, {py}) vs {want}"
                );
                // Inside the sphere, inside the clip range.
                assert!(ndc.z > -1.0 && ndc.z < 1.0, "{ndc}");
            }
        }
    }
}
