//! The smallest enclosing sphere of a point set (Welzl 1991, move-to-front iterative form),
//! computed in f64. trimesh2 (and so rtsc) uses the exact smallest sphere of all vertices to
//! frame the default view and to scale the feature size.

use glam::{DVec3, Vec3};
use rayon::prelude::*;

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
        p.distance_squared(self.c) <= self.bound()
    }
    /// The largest squared distance from the centre that [`Self::contains`] accepts: a
    /// relative tolerance keeps rounding from sending points on the sphere back in.
    fn bound(&self) -> f64 {
        self.r2 * (1.0 + 1e-10) + 1e-300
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

/// Inputs of up to this many points go to Welzl's algorithm whole; larger ones through a
/// working set ([`smallest_enclosing_sphere`]).
const WHOLE: usize = 1 << 15;

/// Points of a large input taken, evenly spaced, as the first working set.
const SAMPLE: usize = 1024;

/// The smallest sphere enclosing all `points` (empty input gives radius 0 at the origin).
///
/// Points are visited in a fixed pseudo-random order, so the result is deterministic. Above
/// 32,768 points, Welzl's algorithm runs on a working set: an evenly spaced sample first,
/// then, as long as some point lies outside the working set's sphere, those points (found by a
/// parallel scan) are added and the sphere computed again. The sphere of the final set holds
/// every point and no smaller sphere holds that set, so it is the smallest of all the points,
/// found with a few parallel scans instead of a serial pass over a shuffled copy of them all.
pub fn smallest_enclosing_sphere(points: &[Vec3]) -> Sphere {
    if points.is_empty() {
        return Sphere {
            center: Vec3::ZERO,
            radius: 0.0,
        };
    }
    let ball = if points.len() <= WHOLE {
        welzl(points.iter().map(|v| v.as_dvec3()).collect())
    } else {
        let stride = points.len() / SAMPLE;
        let mut set: Vec<DVec3> = points
            .iter()
            .step_by(stride)
            .map(|v| v.as_dvec3())
            .collect();
        loop {
            let ball = welzl(set.clone());
            let outside = outside(points, &ball);
            if outside.is_empty() {
                break ball;
            }
            set.extend(outside);
        }
    };
    // Round the radius up so every f32 point is inside.
    let center = ball.c.as_vec3();
    let c = center.as_dvec3();
    let r2 = points
        .par_chunks(SCAN)
        .map(|run| farthest(run, c))
        .reduce(|| ball.r2, f64::max);
    Sphere {
        center,
        radius: r2.sqrt() as f32,
    }
}

/// Points a parallel scan of [`smallest_enclosing_sphere`] takes at a time.
const SCAN: usize = 4096;

/// The largest squared distance (f64) from `c` to a point of `run` (0 for none), in a form
/// the compiler vectorises (a compare and select, not `f64::max`, whose NaN rule it keeps
/// lane by lane; the points are finite).
fn farthest(run: &[Vec3], c: DVec3) -> f64 {
    run.iter()
        .map(|v| v.as_dvec3().distance_squared(c))
        .fold(0.0, |m, d| if d > m { d } else { m })
}

/// The points of `points` outside `ball` ([`Ball::contains`]), in order. Each run of
/// [`SCAN`] points is tested whole first ([`farthest`] against the test's bound: the same
/// comparison for finite points), so that only the few runs with a point outside are walked
/// point by point.
fn outside(points: &[Vec3], ball: &Ball) -> Vec<DVec3> {
    let bound = ball.bound();
    points
        .par_chunks(SCAN)
        .flat_map_iter(|run| {
            let walked = if farthest(run, ball.c) > bound {
                run
            } else {
                &[]
            };
            walked
                .iter()
                .map(|v| v.as_dvec3())
                .filter(|&p| !ball.contains(p))
        })
        .collect()
}

/// Welzl's smallest enclosing ball of `p` (not empty), visiting the points in a fixed
/// pseudo-random order.
fn welzl(mut p: Vec<DVec3>) -> Ball {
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
    ball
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

    /// A large cloud (the working-set path) gives the sphere of Welzl's algorithm on all the
    /// points, and holds every point.
    #[test]
    fn working_set_equals_welzl_on_all_points() {
        let mut q: u64 = 12345;
        let mut rnd = || {
            q ^= q << 13;
            q ^= q >> 7;
            q ^= q << 17;
            (q >> 40) as f32 / (1u64 << 24) as f32 - 0.5
        };
        // An ellipsoidal shell and its inside, clustered so that the sample misses the extremes.
        let pts: Vec<Vec3> = (0..200_000)
            .map(|i| {
                let p = Vec3::new(rnd(), rnd(), rnd()).normalize_or_zero();
                let r = if i % 7 == 0 { 1.0 } else { 0.5 + 0.4 * rnd() };
                p * r * Vec3::new(3.0, 1.0, 0.5) + Vec3::new(10.0, -2.0, 0.25)
            })
            .collect();
        assert!(pts.len() > WHOLE);
        let s = smallest_enclosing_sphere(&pts);
        let all = welzl(pts.iter().map(|v| v.as_dvec3()).collect());
        assert!((s.center.as_dvec3() - all.c).length() < 1e-5, "{s:?}");
        assert!((f64::from(s.radius) - all.r2.sqrt()).abs() < 1e-5, "{s:?}");
        assert!(pts.iter().all(|p| p.distance(s.center) <= s.radius));
    }

    #[test]
    fn the_run_by_run_scan_finds_the_points_the_test_finds_in_order() {
        // 3.5 runs of points on a line, so that a ball about the origin leaves out the points
        // past its radius: none, some runs' tails, whole runs, a part of the last run.
        let pts: Vec<Vec3> = (0..SCAN * 7 / 2)
            .map(|i| Vec3::new(i as f32 * 0.01, (i % 5) as f32, 0.0))
            .collect();
        for r in [1e9, 100.0, 61.44, 40.0, 3.0, 0.0] {
            let ball = Ball {
                c: DVec3::ZERO,
                r2: r * r,
            };
            let each: Vec<DVec3> = pts
                .iter()
                .map(|v| v.as_dvec3())
                .filter(|&p| !ball.contains(p))
                .collect();
            assert_eq!(outside(&pts, &ball), each, "radius {r}");
            let far = pts.iter().map(|v| v.as_dvec3().length_squared());
            assert_eq!(farthest(&pts, DVec3::ZERO), far.fold(0.0, f64::max));
        }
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
