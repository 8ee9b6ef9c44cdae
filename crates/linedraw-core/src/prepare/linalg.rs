//! Small dense linear algebra for the curvature fits: LDLᵀ decomposition and solve of
//! symmetric positive-definite N x N systems (trimesh2's `ldltdc`/`ldltsl`, in the correct
//! form of trimesh2 2.12; computed in f64).

/// Decomposes the symmetric matrix `a` (its upper triangle is read) in place into L D Lᵀ:
/// the strict lower triangle receives L, `rdiag` the reciprocals of D. Returns false, leaving
/// `a` partly overwritten, if the matrix is not positive definite.
#[allow(clippy::needless_range_loop)] // index form mirrors the textbook algorithm
pub fn ldlt_decompose<const N: usize>(a: &mut [[f64; N]; N], rdiag: &mut [f64; N]) -> bool {
    let mut v = [0.0f64; N];
    for i in 0..N {
        for k in 0..i {
            v[k] = a[i][k] * rdiag[k];
        }
        for j in i..N {
            let mut sum = a[i][j];
            for k in 0..i {
                sum -= v[k] * a[j][k];
            }
            if i == j {
                if sum <= 0.0 || !sum.is_finite() {
                    return false;
                }
                rdiag[i] = 1.0 / sum;
            } else {
                a[j][i] = sum;
            }
        }
    }
    true
}

/// Solves A x = b given the decomposition from [`ldlt_decompose`].
#[allow(clippy::needless_range_loop)]
pub fn ldlt_solve<const N: usize>(a: &[[f64; N]; N], rdiag: &[f64; N], b: &[f64; N]) -> [f64; N] {
    let mut x = [0.0f64; N];
    for i in 0..N {
        let mut sum = b[i];
        for k in 0..i {
            sum -= a[i][k] * x[k];
        }
        x[i] = sum * rdiag[i];
    }
    for i in (0..N).rev() {
        let mut sum = 0.0;
        for k in i + 1..N {
            sum += a[k][i] * x[k];
        }
        x[i] -= sum * rdiag[i];
    }
    x
}

/// Solves the symmetric positive-definite system A x = b (upper triangle of `a` read), or
/// None if A is not positive definite.
pub fn solve_spd<const N: usize>(mut a: [[f64; N]; N], b: [f64; N]) -> Option<[f64; N]> {
    let mut rdiag = [0.0; N];
    ldlt_decompose(&mut a, &mut rdiag).then(|| ldlt_solve(&a, &rdiag, &b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_3x3_with_off_diagonal_corner() {
        // A full 3x3 SPD matrix with a non-zero (0, 2) entry: the case trimesh2 2.13-2.16's
        // special-cased solve gets wrong.
        let a = [[4.0, 1.0, 2.0], [1.0, 3.0, 0.5], [2.0, 0.5, 5.0]];
        let x_true = [1.0, -2.0, 0.5];
        let b: [f64; 3] = std::array::from_fn(|i| (0..3).map(|j| a[i][j] * x_true[j]).sum());
        let x = solve_spd(a, b).unwrap();
        for i in 0..3 {
            assert!((x[i] - x_true[i]).abs() < 1e-12, "{x:?}");
        }
    }

    #[test]
    fn solves_4x4_and_rejects_singular() {
        let a = [
            [2.0, 0.3, 0.0, 0.0],
            [0.3, 5.0, 0.6, 0.0],
            [0.0, 0.6, 4.0, 0.3],
            [0.0, 0.0, 0.3, 1.0],
        ];
        let x_true = [0.25, 1.0, -1.0, 3.0];
        let b: [f64; 4] = std::array::from_fn(|i| (0..4).map(|j| a[i][j] * x_true[j]).sum());
        let x = solve_spd(a, b).unwrap();
        for i in 0..4 {
            assert!((x[i] - x_true[i]).abs() < 1e-12);
        }
        assert!(solve_spd([[1.0, 1.0], [1.0, 1.0]], [1.0, 2.0]).is_none());
    }
}
