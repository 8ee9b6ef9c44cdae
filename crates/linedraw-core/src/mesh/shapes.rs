//! Procedural meshes: analytic surfaces for tests (sphere, torus, ellipsoid) and the built-in
//! shapes, among them the swirl that `linedraw render` draws when given no model.

use crate::mesh::Mesh;
use glam::Vec3;
use std::collections::HashMap;

/// Icosphere: an icosahedron subdivided `levels` times (20 · 4^levels faces) with every vertex
/// pushed onto the sphere of `radius` about the origin. Outward, counter-clockwise.
pub fn icosphere(radius: f32, levels: u32) -> Mesh {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut pos: Vec<Vec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::with_capacity(faces.len() * 4);
        let mut midpoint = |a: u32, b: u32, pos: &mut Vec<Vec3>| -> u32 {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                pos.push((pos[a as usize] + pos[b as usize]).normalize());
                (pos.len() - 1) as u32
            })
        };
        for [a, b, c] in faces {
            let ab = midpoint(a, b, &mut pos);
            let bc = midpoint(b, c, &mut pos);
            let ca = midpoint(c, a, &mut pos);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    for p in &mut pos {
        *p *= radius;
    }
    Mesh::new(pos, faces)
}

/// Torus about the z axis: tube centre radius `major`, tube radius `minor`, `nu` segments
/// around the axis and `nv` around the tube. The vertex at (i, j) is
/// ((R + r cos v) cos u, (R + r cos v) sin u, r sin v) with u = 2πi/nu, v = 2πj/nv.
pub fn torus(major: f32, minor: f32, nu: u32, nv: u32) -> Mesh {
    let mut pos = Vec::with_capacity((nu * nv) as usize);
    for i in 0..nu {
        let u = std::f32::consts::TAU * i as f32 / nu as f32;
        for j in 0..nv {
            let v = std::f32::consts::TAU * j as f32 / nv as f32;
            let rr = major + minor * v.cos();
            pos.push(Vec3::new(rr * u.cos(), rr * u.sin(), minor * v.sin()));
        }
    }
    let id = |i: u32, j: u32| (i % nu) * nv + (j % nv);
    let mut faces = Vec::with_capacity((2 * nu * nv) as usize);
    for i in 0..nu {
        for j in 0..nv {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            faces.push([a, b, c]);
            faces.push([a, c, d]);
        }
    }
    Mesh::new(pos, faces)
}

/// Ellipsoid x²/a² + y²/b² + z²/c² = 1: an icosphere of `levels` scaled by (a, b, c).
pub fn ellipsoid(a: f32, b: f32, c: f32, levels: u32) -> Mesh {
    let mut m = icosphere(1.0, levels);
    for p in &mut m.positions {
        *p *= Vec3::new(a, b, c);
    }
    m
}

/// `n` points of the unit sphere on a Fibonacci (golden-angle) spiral, numbered: point `k` at
/// height `y = 1 - (2k + 1) / n` and longitude `k · π (3 - √5)` (the bump centres of
/// [`builtin_blob`] and [`builtin_swirl`]).
fn fibonacci_points(n: usize) -> impl Iterator<Item = (usize, Vec3)> {
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    (0..n).map(move |k| {
        let y = 1.0 - 2.0 * (k as f32 + 0.5) / n as f32;
        let rho = (1.0 - y * y).sqrt();
        let a = golden * k as f32;
        (k, Vec3::new(rho * a.cos(), y, rho * a.sin()))
    })
}

/// A smooth blob (`builtin:blob`, the default shape before the swirl): a sphere with twelve
/// Gaussian bulges of varied size on a Fibonacci spiral, whose valleys between the bulges carry
/// many suggestive contours. 81,920 faces (an icosphere of level 6 displaced along its radii).
pub fn builtin_blob() -> Mesh {
    let bumps: Vec<(Vec3, f32)> = fibonacci_points(12)
        .map(|(k, c)| (c, 0.22 + 0.14 * ((k * 7) % 5) as f32 / 4.0))
        .collect();
    let mut m = icosphere(1.0, 6);
    for p in &mut m.positions {
        let d = *p;
        let mut r = 0.85;
        for &(c, a) in &bumps {
            r += a * (-(d - c).length_squared() / 0.07).exp();
        }
        *p = d * r;
    }
    m
}

/// The default built-in shape: a swirl, a squashed sphere with nine spiral folds and nine
/// low bumps, drawn by `linedraw render` when given no model. Seen from rtsc's default view
/// (eye on +z), the folds turn away from the eye towards the rim, so that the drawing shows
/// contours where they overlap and suggestive contours continuing them along each fold's
/// flank (about 0.85 of the contours' length in object space, against 0.19 for
/// [`builtin_blob`]).
///
/// On the unit sphere, at polar angle θ from +z and azimuth φ about it, the radius is
/// 1 + 0.055 e(θ) sin(9φ + 7θ) plus Gaussian bumps a·exp(−|d − c|²/0.04) at nine points c of
/// a Fibonacci spiral (heights a from 0.07 to 0.13); e(θ) is a quintic smoothstep that rises
/// from 0 at 0.1 rad to 1 at 0.6 rad from either pole, so that the surface is smooth at the
/// poles, where φ is undefined. The result is scaled by (1, 0.8, 0.9): about 2.2 x 1.7 x 1.9
/// units, centred near the origin, bounding radius about 1.1. 81,920 faces (an icosphere of
/// level 6 displaced along its radii); closed, one component, not self-intersecting.
pub fn builtin_swirl() -> Mesh {
    const ARMS: f32 = 9.0;
    const TWIST: f32 = 7.0;
    const FOLD: f32 = 0.055;
    let envelope = |theta: f32| {
        let ramp = |x: f32| {
            let t = ((x - 0.1) / 0.5).clamp(0.0, 1.0);
            t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
        };
        ramp(theta) * ramp(std::f32::consts::PI - theta)
    };
    let bumps: Vec<(Vec3, f32)> = fibonacci_points(9)
        .map(|(k, c)| (c, 0.1 * (0.7 + 0.6 * ((k * 7) % 5) as f32 / 4.0)))
        .collect();
    let mut m = icosphere(1.0, 6);
    for p in &mut m.positions {
        let d = *p;
        let theta = d.z.clamp(-1.0, 1.0).acos();
        let phi = d.y.atan2(d.x);
        let mut r = 1.0 + FOLD * envelope(theta) * (ARMS * phi + TWIST * theta).sin();
        for &(c, a) in &bumps {
            r += a * (-(d - c).length_squared() / 0.04).exp();
        }
        *p = d * r * Vec3::new(1.0, 0.8, 0.9);
    }
    m
}

/// Names of the built-in shapes (`builtin:NAME` on the command line), the default first.
pub const BUILTIN_NAMES: [&str; 4] = ["swirl", "blob", "sphere", "torus"];

/// A built-in shape by name: `swirl` ([`builtin_swirl`], the default), `blob`
/// ([`builtin_blob`]), `sphere` (a level-6 icosphere of radius 1) or `torus` (radii 1 and
/// 0.35, 256 x 96); `None` for another name.
pub fn builtin(name: &str) -> Option<Mesh> {
    match name {
        "swirl" => Some(builtin_swirl()),
        "blob" => Some(builtin_blob()),
        "sphere" => Some(icosphere(1.0, 6)),
        "torus" => Some(torus(1.0, 0.35, 256, 96)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::topology::Topology;

    #[test]
    fn closed_manifold_shapes() {
        for (m, v, f) in [
            (icosphere(2.0, 2), 162, 320),
            (torus(2.0, 0.5, 16, 8), 128, 256),
            (builtin_blob(), 40962, 81920),
            (builtin_swirl(), 40962, 81920),
        ] {
            assert_eq!((m.positions.len(), m.faces.len()), (v, f));
            let t = Topology::build(m.positions.len(), &m.faces);
            assert_eq!(
                (
                    t.boundary_edges,
                    t.nonmanifold_edges,
                    t.components(&m.faces)
                ),
                (0, 0, 1)
            );
            // Euler characteristic: 2 for spheres, 0 for the torus.
            let chi = v as i64 - t.edge_count() as i64 + f as i64;
            assert_eq!(chi, if v == 128 { 0 } else { 2 });
        }
        assert!(
            icosphere(2.0, 1)
                .positions
                .iter()
                .all(|p| (p.length() - 2.0).abs() < 1e-5)
        );
    }
}
