//! Eight-lane arithmetic for the preparation's hot loops: the same IEEE operations as the
//! scalar code (glam's `Vec3` and plain `f32`/`f64`), done on [`LANES`] faces or corners at a
//! time, so that the compiler turns them into vector instructions.
//!
//! Every operation here is the lane-wise twin of one scalar operation, written in the same
//! order (glam's `dot` is `(x·x' + y·y') + z·z'`, its `cross` `y·z' − y'·z`, ...), with no
//! fused multiply-add: each lane's result is bit for bit the scalar one. Branches of the scalar
//! code become [`M`] masks and [`F::select`]; a lane that the scalar code would have left early
//! computes on (garbage that is thrown away, never an exception: floats do not trap).

// Loops over lane indices, not iterators and closures (`array::from_fn`, `map`): a closure
// is compiled apart, not always inlined, and then not for AVX2 with its caller.
#![allow(clippy::needless_range_loop)]

use glam::Vec3;
use std::ops::{Add, Div, Mul, Sub};

/// Lanes per operation: eight f32 fill a 256-bit register (AVX), two 128-bit ones (SSE2).
pub const LANES: usize = 8;

/// Declares `$avx2`, the function `$plain` compiled for AVX2 (an unsafe function: call it
/// only where the CPU has AVX2). On other targets it is `$plain` itself, never called.
macro_rules! avx2_twin {
    ($avx2:ident = $plain:ident($($arg:ident: $ty:ty),*)) => {
        #[doc = concat!("[`", stringify!($plain), "`] compiled for AVX2.")]
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        fn $avx2($($arg: $ty),*) {
            $plain($($arg),*)
        }
        #[doc = concat!("[`", stringify!($plain), "`] (AVX2 is x86-64's).")]
        #[cfg(not(target_arch = "x86_64"))]
        unsafe fn $avx2($($arg: $ty),*) {
            $plain($($arg),*)
        }
    };
}

/// Whether this CPU runs AVX2 (the lane passes then use 256-bit registers; the results are
/// the same either way, only the instructions differ).
pub fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::arch::is_x86_feature_detected!("avx2");
    #[cfg(not(target_arch = "x86_64"))]
    false
}

pub(crate) use avx2_twin;

/// Eight f32 lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct F(pub [f32; LANES]);

/// Eight f64 lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct D(pub [f64; LANES]);

/// Eight booleans, one per lane (a comparison's result).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct M(pub [bool; LANES]);

/// Eight 3-vectors, structure of arrays (lane `i` is `(x[i], y[i], z[i])`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3 {
    /// x of each lane.
    pub x: F,
    /// y of each lane.
    pub y: F,
    /// z of each lane.
    pub z: F,
}

macro_rules! lanewise {
    ($t:ident, $op:ident, $f:ident, $sym:tt) => {
        impl $op for $t {
            type Output = $t;
            #[inline(always)]
            fn $f(self, rhs: $t) -> $t {
                let (a, b) = (self.0, rhs.0);
                let mut out = a;
                for i in 0..LANES {
                    out[i] = a[i] $sym b[i];
                }
                $t(out)
            }
        }
    };
}
lanewise!(F, Add, add, +);
lanewise!(F, Sub, sub, -);
lanewise!(F, Mul, mul, *);
lanewise!(F, Div, div, /);
lanewise!(D, Add, add, +);
lanewise!(D, Sub, sub, -);
lanewise!(D, Mul, mul, *);
lanewise!(D, Div, div, /);

impl F {
    /// Every lane `x`.
    #[inline(always)]
    pub fn splat(x: f32) -> F {
        F([x; LANES])
    }
    /// Lane `i` is `f(i)`.
    #[inline(always)]
    pub fn from_fn(mut f: impl FnMut(usize) -> f32) -> F {
        let mut out = [0.0; LANES];
        for (i, x) in out.iter_mut().enumerate() {
            *x = f(i);
        }
        F(out)
    }
    /// Square root of each lane.
    #[inline(always)]
    pub fn sqrt(self) -> F {
        let mut out = self.0;
        for x in &mut out {
            *x = x.sqrt();
        }
        F(out)
    }
    /// Each lane widened to f64 (exact).
    #[inline(always)]
    pub fn to_f64(self) -> D {
        let mut out = [0.0; LANES];
        for i in 0..LANES {
            out[i] = f64::from(self.0[i]);
        }
        D(out)
    }
    /// `mask ? a : b`, lane by lane.
    #[inline(always)]
    pub fn select(mask: M, a: F, b: F) -> F {
        let mut out = [0.0; LANES];
        for i in 0..LANES {
            out[i] = if mask.0[i] { a.0[i] } else { b.0[i] };
        }
        F(out)
    }
    /// `self > rhs`, lane by lane.
    #[inline(always)]
    pub fn gt(self, rhs: F) -> M {
        let mut out = [false; LANES];
        for i in 0..LANES {
            out[i] = self.0[i] > rhs.0[i];
        }
        M(out)
    }
    /// Whether each lane is finite (`f32::is_finite`), as `x - x == 0` (zero for every finite
    /// x, NaN for an infinity or a NaN): a subtraction and a compare, which vectorise, where
    /// the compiler turns `is_finite` into a test of the bits lane by lane in integer registers.
    #[inline(always)]
    #[allow(clippy::eq_op)] // x - x is the finiteness test itself, not a zero
    pub fn is_finite(self) -> M {
        let mut out = [false; LANES];
        for i in 0..LANES {
            let x = self.0[i];
            out[i] = x - x == 0.0;
        }
        M(out)
    }
}

impl D {
    /// Every lane `x`.
    #[inline(always)]
    pub fn splat(x: f64) -> D {
        D([x; LANES])
    }
    /// Each lane rounded to f32 (`as f32`).
    #[inline(always)]
    pub fn to_f32(self) -> F {
        let mut out = [0.0; LANES];
        for i in 0..LANES {
            out[i] = self.0[i] as f32;
        }
        F(out)
    }
    /// Whether each lane is positive and finite (`x > 0.0 && x.is_finite()`), as
    /// `(x > 0) & (x - x == 0)`: see [`F::is_finite`] (the compiler turns the first form into
    /// a test of the bits, lane by lane in integer registers).
    #[inline(always)]
    #[allow(clippy::eq_op)] // x - x is the finiteness test itself, not a zero
    pub fn positive_finite(self) -> M {
        let mut out = [false; LANES];
        for i in 0..LANES {
            let x = self.0[i];
            out[i] = (x > 0.0) & (x - x == 0.0);
        }
        M(out)
    }
}

impl M {
    /// Lane-wise and.
    #[inline(always)]
    pub fn and(self, rhs: M) -> M {
        let mut out = self.0;
        for i in 0..LANES {
            out[i] &= rhs.0[i];
        }
        M(out)
    }
}

impl V3 {
    /// Every lane `v`.
    #[inline(always)]
    pub fn splat(v: Vec3) -> V3 {
        V3 {
            x: F::splat(v.x),
            y: F::splat(v.y),
            z: F::splat(v.z),
        }
    }
    /// Lane `i` is `f(i)`.
    #[inline(always)]
    pub fn from_fn(mut f: impl FnMut(usize) -> Vec3) -> V3 {
        let mut out = V3::splat(Vec3::ZERO);
        for i in 0..LANES {
            let v = f(i);
            (out.x.0[i], out.y.0[i], out.z.0[i]) = (v.x, v.y, v.z);
        }
        out
    }
    /// Lane `i` as a `Vec3`.
    #[inline(always)]
    pub fn lane(&self, i: usize) -> Vec3 {
        Vec3::new(self.x.0[i], self.y.0[i], self.z.0[i])
    }
    /// glam's `Vec3::dot`: `(x·x' + y·y') + z·z'`.
    #[inline(always)]
    pub fn dot(self, r: V3) -> F {
        self.x * r.x + self.y * r.y + self.z * r.z
    }
    /// glam's `Vec3::cross`.
    #[inline(always)]
    pub fn cross(self, r: V3) -> V3 {
        V3 {
            x: self.y * r.z - r.y * self.z,
            y: self.z * r.x - r.z * self.x,
            z: self.x * r.y - r.x * self.y,
        }
    }
    /// glam's `Vec3::length`.
    #[inline(always)]
    pub fn length(self) -> F {
        self.dot(self).sqrt()
    }
    /// Each lane times the lane's scalar (glam's `Vec3 * f32`, or `f32 * Vec3`: the same
    /// products).
    #[inline(always)]
    pub fn scale(self, s: F) -> V3 {
        V3 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
    /// Each lane divided by the lane's scalar (glam's `Vec3 / f32`).
    #[inline(always)]
    pub fn unscale(self, s: F) -> V3 {
        V3 {
            x: self.x / s,
            y: self.y / s,
            z: self.z / s,
        }
    }
    /// `mask ? a : b`, lane by lane.
    #[inline(always)]
    pub fn select(mask: M, a: V3, b: V3) -> V3 {
        V3 {
            x: F::select(mask, a.x, b.x),
            y: F::select(mask, a.y, b.y),
            z: F::select(mask, a.z, b.z),
        }
    }
    /// [`normalize_or_x`](crate::prepare::normals::normalize_or_x) of each lane.
    #[inline(always)]
    pub fn normalize_or_x(self) -> V3 {
        let l = self.length();
        let ok = l.gt(F::splat(0.0)).and(l.is_finite());
        V3::select(ok, self.unscale(l), V3::splat(Vec3::X))
    }
}

impl Add for V3 {
    type Output = V3;
    #[inline(always)]
    fn add(self, r: V3) -> V3 {
        V3 {
            x: self.x + r.x,
            y: self.y + r.y,
            z: self.z + r.z,
        }
    }
}

impl Sub for V3 {
    type Output = V3;
    #[inline(always)]
    fn sub(self, r: V3) -> V3 {
        V3 {
            x: self.x - r.x,
            y: self.y - r.y,
            z: self.z - r.z,
        }
    }
}

/// Lane `l` of a chunk of `n` items: the item itself, or the chunk's last one for the lanes
/// past its end (they compute again what their last item computes, and are not stored).
#[inline(always)]
pub(crate) fn lane_items(n: usize) -> [usize; LANES] {
    std::array::from_fn(|l| l.min(n - 1))
}

/// The positions (or any per-vertex vectors) at corner `k` of eight faces.
#[inline(always)]
pub(crate) fn gather(points: &[Vec3], f: &[[u32; 3]; LANES], k: usize) -> V3 {
    let mut out = V3::splat(Vec3::ZERO);
    for l in 0..LANES {
        let p = points[f[l][k] as usize];
        (out.x.0[l], out.y.0[l], out.z.0[l]) = (p.x, p.y, p.z);
    }
    out
}

/// [`solve_spd`](crate::prepare::linalg::solve_spd) on eight systems at once: the solutions,
/// and which lanes' matrices were positive definite (the others' solutions are meaningless).
/// The operations are `ldlt_decompose` and `ldlt_solve`'s, in their order.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // index form mirrors the scalar algorithm
pub fn solve_spd<const N: usize>(mut a: [[D; N]; N], b: [D; N]) -> ([D; N], M) {
    let mut ok = M([true; LANES]);
    let mut rdiag = [D::splat(0.0); N];
    let mut v = [D::splat(0.0); N];
    for i in 0..N {
        for k in 0..i {
            v[k] = a[i][k] * rdiag[k];
        }
        for j in i..N {
            let mut sum = a[i][j];
            for k in 0..i {
                sum = sum - v[k] * a[j][k];
            }
            if i == j {
                ok = ok.and(sum.positive_finite());
                rdiag[i] = D::splat(1.0) / sum;
            } else {
                a[j][i] = sum;
            }
        }
    }
    let mut x = [D::splat(0.0); N];
    for i in 0..N {
        let mut sum = b[i];
        for k in 0..i {
            sum = sum - a[i][k] * x[k];
        }
        x[i] = sum * rdiag[i];
    }
    for i in (0..N).rev() {
        let mut sum = D::splat(0.0);
        for k in i + 1..N {
            sum = sum + a[k][i] * x[k];
        }
        x[i] = x[i] - sum * rdiag[i];
    }
    (x, ok)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::prepare::linalg;
    use crate::prepare::normals::normalize_or_x;

    /// A deterministic stream of awkward floats: ordinary values, tiny and huge ones, zeros of
    /// both signs, and now and then a NaN or an infinity.
    pub(crate) fn floats(seed: u64, n: usize) -> Vec<f32> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let r = (s >> 33) as u32;
                match r % 23 {
                    0 => 0.0,
                    1 => -0.0,
                    2 => f32::NAN,
                    3 => f32::INFINITY,
                    4 => 1e-30 * (r as f32),
                    5 => 1e30 * (r as f32) / u32::MAX as f32,
                    _ => (r as f32 / u32::MAX as f32) * 4.0 - 2.0,
                }
            })
            .collect()
    }

    fn v3s(seed: u64) -> (V3, [Vec3; LANES]) {
        let f = floats(seed, 3 * LANES);
        let s: [Vec3; LANES] =
            std::array::from_fn(|i| Vec3::new(f[3 * i], f[3 * i + 1], f[3 * i + 2]));
        (V3::from_fn(|i| s[i]), s)
    }

    fn same(a: f32, b: f32) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    #[test]
    fn finiteness_tests_match_std_on_every_kind_of_float() {
        let specials = [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 4.0, // subnormal
            -f64::MIN_POSITIVE / 4.0,
            1.0,
            -1.0,
            f64::MAX,
            -f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            f64::from(f32::MAX) * 2.0, // finite in f64, infinite once rounded to f32
        ];
        for x in specials
            .into_iter()
            .chain(floats(7, 400).into_iter().map(f64::from))
        {
            let d = D::splat(x).positive_finite();
            assert_eq!(d.0, [x > 0.0 && x.is_finite(); LANES], "{x}");
            let y = x as f32;
            assert_eq!(F::splat(y).is_finite().0, [y.is_finite(); LANES], "{y}");
        }
    }

    #[test]
    fn vector_operations_match_glam_bit_for_bit() {
        for seed in 0..200 {
            let (a, sa) = v3s(seed);
            let (b, sb) = v3s(seed + 1000);
            for i in 0..LANES {
                let (x, y) = (sa[i], sb[i]);
                assert!(same(a.dot(b).0[i], x.dot(y)));
                let c = a.cross(b).lane(i);
                let d = x.cross(y);
                assert!(same(c.x, d.x) && same(c.y, d.y) && same(c.z, d.z));
                let n = a.normalize_or_x().lane(i);
                let m = normalize_or_x(x);
                assert!(same(n.x, m.x) && same(n.y, m.y) && same(n.z, m.z), "{x}");
                assert!(same(a.scale(b.x).lane(i).y, x.y * y.x));
            }
        }
    }

    #[test]
    #[allow(clippy::needless_range_loop)] // lanes and matrix entries by index, as in the solver
    fn eight_solves_match_the_scalar_solver_and_its_failures() {
        for seed in 0..300 {
            let f = floats(seed, 16 * LANES);
            // Lane i: a 4x4 upper triangle from the stream, made positive definite in most
            // lanes by a dominant diagonal, and left as it is in some.
            let sys: [([[f64; 4]; 4], [f64; 4]); LANES] = std::array::from_fn(|l| {
                let g = |k: usize| f[16 * l + k] as f64;
                let mut a = [[0.0; 4]; 4];
                for i in 0..4 {
                    for j in i..4 {
                        a[i][j] = g(4 * i + j);
                    }
                    if l % 3 != 0 {
                        a[i][i] = a[i][i].abs() + 8.0;
                    }
                }
                (a, std::array::from_fn(|i| g(12 + i)))
            });
            let (x, ok) = solve_spd::<4>(
                std::array::from_fn(|i| {
                    std::array::from_fn(|j| D(std::array::from_fn(|l| sys[l].0[i][j])))
                }),
                std::array::from_fn(|i| D(std::array::from_fn(|l| sys[l].1[i]))),
            );
            for l in 0..LANES {
                match linalg::solve_spd(sys[l].0, sys[l].1) {
                    Some(s) => {
                        assert!(ok.0[l]);
                        for i in 0..4 {
                            assert_eq!(s[i].to_bits(), x[i].0[l].to_bits());
                        }
                    }
                    None => assert!(!ok.0[l]),
                }
            }
        }
    }
}
