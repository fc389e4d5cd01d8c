//! Small dense linear algebra on fixed-size matrices: Cholesky factorisation, symmetric
//! positive-definite repair (the covariance floor), and triangular solves.
//!
//! Written out here rather than taken from nalgebra's decompositions so that every operation uses
//! [`Real::sqrt_`] and plain multiply-then-add arithmetic (no fused multiply-add), which keeps results
//! bit-identical between the host and the Cortex-M4F.

use crate::Real;
use nalgebra::{SMatrix, SVector};

/// The lower-triangular Cholesky factor `L` of a symmetric matrix `A = L L^T`, or `None` when `A` is
/// not (numerically) positive definite or holds a non-finite value.
pub fn cholesky<T: Real, const N: usize>(a: &SMatrix<T, N, N>) -> Option<SMatrix<T, N, N>> {
    let mut l = SMatrix::<T, N, N>::zeros();
    for j in 0..N {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if !(d.finite() && d > T::zero()) {
            return None;
        }
        let ljj = d.sqrt_();
        l[(j, j)] = ljj;
        for i in (j + 1)..N {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            let v = s / ljj;
            if !v.finite() {
                return None;
            }
            l[(i, j)] = v;
        }
    }
    Some(l)
}

/// `true` when `a` is exactly symmetric, finite and its Cholesky factorisation succeeds.
pub fn is_spd<T: Real, const N: usize>(a: &SMatrix<T, N, N>) -> bool {
    for i in 0..N {
        for j in 0..N {
            if !a[(i, j)].finite() || a[(i, j)] != a[(j, i)] {
                return false;
            }
        }
    }
    cholesky(a).is_some()
}

/// Symmetrise `a` as `(A + A^T) / 2` and add `floor` to its diagonal: the covariance floor used after
/// every estimate so that a covariance stays symmetric positive definite even when the data are
/// degenerate (fewer samples than dimensions, identical samples).
pub fn symmetrise_with_floor<T: Real, const N: usize>(a: &mut SMatrix<T, N, N>, floor: T) {
    let half = T::of(0.5);
    for i in 0..N {
        for j in (i + 1)..N {
            let m = (a[(i, j)] + a[(j, i)]) * half;
            a[(i, j)] = m;
            a[(j, i)] = m;
        }
        a[(i, i)] += floor;
    }
}

/// Solve `A x = b` for symmetric positive-definite `A`, given its Cholesky factor `L`.
pub fn cholesky_solve<T: Real, const N: usize, const C: usize>(
    l: &SMatrix<T, N, N>,
    b: &SMatrix<T, N, C>,
) -> SMatrix<T, N, C> {
    let mut x = *b;
    for c in 0..C {
        // forward: L y = b
        for i in 0..N {
            let mut s = x[(i, c)];
            for k in 0..i {
                s -= l[(i, k)] * x[(k, c)];
            }
            x[(i, c)] = s / l[(i, i)];
        }
        // backward: L^T x = y
        for i in (0..N).rev() {
            let mut s = x[(i, c)];
            for k in (i + 1)..N {
                s -= l[(k, i)] * x[(k, c)];
            }
            x[(i, c)] = s / l[(i, i)];
        }
    }
    x
}

/// `L v`, for a lower-triangular `L`, written without fused operations.
pub fn lower_mul<T: Real, const N: usize>(
    l: &SMatrix<T, N, N>,
    v: &SVector<T, N>,
) -> SVector<T, N> {
    let mut out = SVector::<T, N>::zeros();
    for i in 0..N {
        let mut s = T::zero();
        for k in 0..=i {
            s += l[(i, k)] * v[k];
        }
        out[i] = s;
    }
    out
}

/// The largest entry of a matrix (the paper's `max(Sigma_k)`).
pub fn max_entry<T: Real, const R: usize, const C: usize>(a: &SMatrix<T, R, C>) -> T {
    let mut m = a[(0, 0)];
    for v in a.iter() {
        if *v > m {
            m = *v;
        }
    }
    m
}

/// `true` when every entry is finite.
pub fn all_finite<T: Real, const R: usize, const C: usize>(a: &SMatrix<T, R, C>) -> bool {
    a.iter().all(|v| v.finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    #[test]
    fn cholesky_of_a_hand_example() {
        // A = [[4, 2, 2], [2, 5, 3], [2, 3, 6]]  ->  L = [[2,0,0],[1,2,0],[1,1,2]]
        let a = Matrix3::new(4.0, 2.0, 2.0, 2.0, 5.0, 3.0, 2.0, 3.0, 6.0);
        let l = cholesky(&a).unwrap();
        let expect = Matrix3::new(2.0, 0.0, 0.0, 1.0, 2.0, 0.0, 1.0, 1.0, 2.0);
        assert_eq!(l, expect);
        let x = cholesky_solve(&l, &Vector3::new(8.0, 10.0, 11.0));
        assert!((a * x - Vector3::new(8.0, 10.0, 11.0)).norm() < 1e-12);
        assert_eq!(
            lower_mul(&l, &Vector3::new(1.0, 1.0, 1.0)),
            Vector3::new(2.0, 3.0, 4.0)
        );
    }

    #[test]
    fn cholesky_rejects_indefinite_and_nan() {
        let a = Matrix3::new(1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        assert!(cholesky(&a).is_none());
        let mut b = Matrix3::<f64>::identity();
        b[(1, 1)] = f64::NAN;
        assert!(cholesky(&b).is_none());
        assert!(!is_spd(&b));
    }
}
