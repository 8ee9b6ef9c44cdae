//! The smallest enclosing sphere of a point set (Welzl 1991, move-to-front iterative form),
//! computed in f64. trimesh2 (and so rtsc) uses the exact smallest sphere of all vertices to
//! frame the default view and to scale the feature size.

use glam::{DVec3, Vec3};

/// A sphere, object space.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: Vec3,
    /// Radius (object units).
    pub radius: f32,
}

#[derive(Clone, Copy)]
struct Ball {
    c: DVec3,
    r2: f64,
}

impl Ball {
    fn contains(&self, p: DVec3) -> bool {
        // A relative tolerance keeps rounding from sending points on the sphere back in.
        p.distance_squared(self.c) <= self.r2 * (1.0 + 1e-10) + 1e-300
    }
    fn from1(a: DVec3) -> Ball {
        Ball { c: a, r2: 0.0 }
    }
    fn from2(a: DVec3, b: DVec3) -> Ball {
        let c = 0.5 * (a + b);
        Ball {
            c,
            r2: a.distance_squared(c),
        }
    }
    /// Smallest ball with a, b, c on its boundary: the circumcircle, in their plane.
    fn from3(a: DVec3, b: DVec3, c: DVec3) -> Ball {
        let (ab, ac) = (b - a, c - a);
        let n = ab.cross(ac);
        let d = 2.0 * n.length_squared();
        if d <= 1e-300 {
            // Collinear: the diametral ball of the farthest pair.
            let cands = [Ball::from2(a, b), Ball::from2(a, c), Ball::from2(b, c)];
            return cands
                .into_iter()
                .max_by(|x, y| x.r2.total_cmp(&y.r2))
                .unwrap_or(Ball::from1(a));
        }
        let off = (ab.length_squared() * ac.cross(n) + ac.length_squared() * n.cross(ab)) / d;
        Ball {
            c: a + off,
            r2: off.length_squared(),
        }
    }
    /// Ball with a, b, c, d on its boundary: the circumsphere.
    fn from4(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> Ball {
        let (u, v, w) = (b - a, c - a, d - a);
        let det = 2.0 * u.dot(v.cross(w));
        if det.abs() <= 1e-300 {
            // Coplanar: best of the triangles.
            let cands = [
                Ball::from3(a, b, c),
                Ball::from3(a, b, d),
                Ball::from3(a, c, d),
                Ball::from3(b, c, d),
            ];
            return cands
                .into_iter()
                .filter(|x| [a, b, c, d].iter().all(|&p| x.contains(p)))
                .min_by(|x, y| x.r2.total_cmp(&y.r2))
                .unwrap_or(Ball::from3(a, b, c));
        }
        let off = (u.length_squared() * v.cross(w)
            + v.length_squared() * w.cross(u)
            + w.length_squared() * u.cross(v))
            / det;
        Ball {
            c: a + off,
            r2: off.length_squared(),
        }
    }
}

/// The smallest sphere enclosing all `points` (empty input gives radius 0 at the origin).
///
/// Points are visited in a fixed pseudo-random order, so the result is deterministic.
pub fn smallest_enclosing_sphere(points: &[Vec3]) -> Sphere {
    if points.is_empty() {
        return Sphere {
            center: Vec3::ZERO,
            radius: 0.0,
        };
    }
    let mut p: Vec<DVec3> = points.iter().map(|v| v.as_dvec3()).collect();
    // Deterministic shuffle (expected linear time needs a random order).
    let mut q: u64 = 0x9E37_79B9_7F4A_7C15;
    for i in (1..p.len()).rev() {
        q ^= q << 13;
        q ^= q >> 7;
        q ^= q << 17;
        p.swap(i, (q % (i as u64 + 1)) as usize);
    }
    let mut ball = Ball::from1(p[0]);
    for i in 1..p.len() {
        if ball.contains(p[i]) {
            continue;
        }
        ball = Ball::from1(p[i]);
        for j in 0..i {
            if ball.contains(p[j]) {
                continue;
            }
            ball = Ball::from2(p[i], p[j]);
            for k in 0..j {
                if ball.contains(p[k]) {
                    continue;
                }
                ball = Ball::from3(p[i], p[j], p[k]);
                for l in 0..k {
                    if !ball.contains(p[l]) {
                        ball = Ball::from4(p[i], p[j], p[k], p[l]);
                    }
                }
            }
        }
    }
    // Round the radius up so every f32 point is inside.
    let center = ball.c.as_vec3();
    let mut r2 = ball.r2;
    for v in points {
        r2 = r2.max(v.as_dvec3().distance_squared(center.as_dvec3()));
    }
    Sphere {
        center,
        radius: r2.sqrt() as f32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cube_corners_and_interior_points() {
        let mut pts = Vec::new();
        for i in 0..8 {
            pts.push(
                Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32) * 2.0 + 1.0,
            );
        }
        for i in 0..100 {
            let t = i as f32 * 0.01;
            pts.push(Vec3::new(1.5 + t, 2.0, 2.5 - t));
        }
        let s = smallest_enclosing_sphere(&pts);
        assert!((s.center - Vec3::splat(2.0)).length() < 1e-5, "{:?}", s);
        assert!((s.radius - 3f32.sqrt()).abs() < 1e-5);
    }

    #[test]
    fn two_far_points_define_the_diameter() {
        let pts = [
            Vec3::new(-3.0, 0.0, 0.0),
            Vec3::new(0.1, 0.2, 0.3),
            Vec3::new(5.0, 0.0, 0.0),
        ];
        let s = smallest_enclosing_sphere(&pts);
        assert!((s.center - Vec3::new(1.0, 0.0, 0.0)).length() < 1e-6);
        assert!((s.radius - 4.0).abs() < 1e-6);
    }

    #[test]
    fn regular_tetrahedron_is_the_circumsphere() {
        let pts = [
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(1.0, -1.0, -1.0),
            Vec3::new(-1.0, 1.0, -1.0),
            Vec3::new(-1.0, -1.0, 1.0),
        ];
        let s = smallest_enclosing_sphere(&pts);
        assert!(s.center.length() < 1e-6 && (s.radius - 3f32.sqrt()).abs() < 1e-6);
    }
}
