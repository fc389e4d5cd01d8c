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

/// `true` when every entry of `a` is finite and `a` is exactly symmetric (`a[(i, j)] == a[(j, i)]`,
/// bit for bit up to the sign of zero): the one symmetry rule of every covariance in the crate
/// ([`is_spd`], [`crate::ProMp::new`], [`crate::MvNormal::new`]).
pub fn is_symmetric<T: Real, const N: usize>(a: &SMatrix<T, N, N>) -> bool {
    for i in 0..N {
        for j in 0..N {
            if !a[(i, j)].finite() || a[(i, j)] != a[(j, i)] {
                return false;
            }
        }
    }
    true
}

/// `true` when `a` is exactly symmetric, finite ([`is_symmetric`]) and its Cholesky factorisation
/// succeeds.
pub fn is_spd<T: Real, const N: usize>(a: &SMatrix<T, N, N>) -> bool {
    is_symmetric(a) && cholesky(a).is_some()
}

/// The floor relative to the data: a floor is raised to at least this many rounding steps
/// (`epsilon` of the scalar type) of the largest diagonal entry (see [`effective_floor`]).
///
/// Measured: a rank-deficient covariance (D = 18 from 5 samples with f64 parameters of scale 1e5, or
/// from 8 samples of standard deviation 33 in f32) factorised in 2000 of 2000 random cases from 4
/// steps on (410 and 158 failures at 1 step, 1 at 2); 8 leaves a margin of 2. It is small enough
/// that ordinary inputs keep the requested floor bit for bit: 8 epsilon times a diagonal of 1 is
/// 1.8e-15 in f64 (below a floor of 1e-8 up to diagonals of 5.6e6) and 9.5e-7 in f32 (below a floor
/// of 1e-6 up to diagonals of 1.05).
pub const FLOOR_ULPS: f64 = 8.0;

/// The floor actually added by [`symmetrise_with_floor`]: `floor` itself, or, when `floor > 0` and
/// the matrix is so large that `floor` would be lost in the rounding of its diagonal,
/// `FLOOR_ULPS * epsilon * max_i |a_ii|`. A zero floor stays zero (pure symmetrisation).
///
/// On ordinary inputs (covariances of order 1e-4 to 1 with a floor of 1e-8 or 1e-6) this is exactly
/// `floor`, so results are bit-identical to adding `floor`; without it a floor below the rounding step
/// of the largest entry (a covariance of 1e10 and a floor of 1e-8 in f64) vanishes, and a
/// rank-deficient estimate is reported as not positive definite although a floor was asked for.
pub fn effective_floor<T: Real, const N: usize>(a: &SMatrix<T, N, N>, floor: T) -> T {
    if floor <= T::zero() {
        return floor;
    }
    let mut largest = T::zero();
    for i in 0..N {
        let d = a[(i, i)].abs();
        if d > largest {
            largest = d;
        }
    }
    let relative = T::of(FLOOR_ULPS) * T::default_epsilon() * largest;
    if relative > floor { relative } else { floor }
}

/// Symmetrise `a` as `(A + A^T) / 2` and add the floor ([`effective_floor`]: `floor`, raised relative
/// to the data only where `floor` would be lost in rounding) to its diagonal: the covariance floor used
/// after every estimate so that a covariance stays symmetric positive definite even when the data are
/// degenerate (fewer samples than dimensions, identical samples).
pub fn symmetrise_with_floor<T: Real, const N: usize>(a: &mut SMatrix<T, N, N>, floor: T) {
    let half = T::of(0.5);
    for i in 0..N {
        for j in (i + 1)..N {
            let m = (a[(i, j)] + a[(j, i)]) * half;
            a[(i, j)] = m;
            a[(j, i)] = m;
        }
    }
    let floor = effective_floor(a, floor);
    for i in 0..N {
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

/// Sweeps of [`symmetric_eigen`] before it gives up (cyclic Jacobi converges quadratically: a
/// well-conditioned 128 x 128 matrix takes about 10).
pub const JACOBI_MAX_SWEEPS: usize = 64;

/// The eigendecomposition `A = V diag(lambda) V^T` of a symmetric matrix by cyclic Jacobi rotations
/// (Golub & Van Loan, *Matrix Computations*, 4th ed., section 8.5.2; the rotation of Numerical
/// Recipes, 3rd ed., section 11.1): `(lambda, V)` with `V` orthogonal, its columns the eigenvectors,
/// eigenvalues in no particular order. Jacobi computes small eigenvalues of a positive-definite
/// matrix to high relative accuracy, which is what a covariance's inverse square root needs.
///
/// `None` when `a` holds a non-finite value or the rotations did not bring the off-diagonal mass
/// below `eps^2` of the whole in [`JACOBI_MAX_SWEEPS`] sweeps. Only the upper triangle is read.
pub fn symmetric_eigen<T: Real, const N: usize>(
    a: &SMatrix<T, N, N>,
) -> Option<(SVector<T, N>, SMatrix<T, N, N>)> {
    let mut m = SMatrix::<T, N, N>::zeros();
    for i in 0..N {
        for j in i..N {
            m[(i, j)] = a[(i, j)];
            m[(j, i)] = a[(i, j)];
        }
    }
    if !all_finite(&m) {
        return None;
    }
    let mut v = SMatrix::<T, N, N>::identity();
    let eps = T::default_epsilon();
    let mut total = T::zero();
    for x in m.iter() {
        total += *x * *x;
    }
    for _ in 0..JACOBI_MAX_SWEEPS {
        let mut off = T::zero();
        for p in 0..N {
            for q in (p + 1)..N {
                off += m[(p, q)] * m[(p, q)];
            }
        }
        if off <= eps * eps * total {
            return Some((SVector::from_fn(|i, _| m[(i, i)]), v));
        }
        for p in 0..N {
            for q in (p + 1)..N {
                let apq = m[(p, q)];
                if apq == T::zero() {
                    continue;
                }
                let theta = (m[(q, q)] - m[(p, p)]) / (T::of(2.0) * apq);
                // t = tan of the rotation angle, the smaller root of t^2 + 2 t theta - 1 = 0
                let t = if theta.abs() > T::of(1e150) {
                    T::one() / (T::of(2.0) * theta)
                } else {
                    let t = T::one() / (theta.abs() + (theta * theta + T::one()).sqrt_());
                    if theta < T::zero() { -t } else { t }
                };
                let c = T::one() / (t * t + T::one()).sqrt_();
                let s = t * c;
                for k in 0..N {
                    let (kp, kq) = (m[(k, p)], m[(k, q)]);
                    m[(k, p)] = c * kp - s * kq;
                    m[(k, q)] = s * kp + c * kq;
                }
                for k in 0..N {
                    let (pk, qk) = (m[(p, k)], m[(q, k)]);
                    m[(p, k)] = c * pk - s * qk;
                    m[(q, k)] = s * pk + c * qk;
                }
                for k in 0..N {
                    let (kp, kq) = (v[(k, p)], v[(k, q)]);
                    v[(k, p)] = c * kp - s * kq;
                    v[(k, q)] = s * kp + c * kq;
                }
            }
        }
        if !all_finite(&m) {
            return None;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};
    use proptest::prelude::*;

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

    /// The diagonal of the factor is `sqrt` of the pivot, bit for bit: for a diagonal matrix, exactly
    /// the square roots of its entries. (Computing it as `d / sqrt(d)` differs by an ulp for 2, 3, 6
    /// and 7; cargo-mutants found that unpinned.)
    #[test]
    fn the_factor_of_a_diagonal_matrix_is_the_exact_square_roots() {
        let a = Matrix3::<f64>::from_diagonal(&Vector3::new(2.0, 3.0, 7.0));
        let l = cholesky(&a).unwrap();
        for (i, v) in [2.0f64, 3.0, 7.0].into_iter().enumerate() {
            assert_eq!(l[(i, i)].to_bits(), v.sqrt().to_bits(), "pivot {i}");
        }
        assert_eq!(l[(1, 0)], 0.0);
        assert_eq!(l[(2, 1)], 0.0);
    }

    #[test]
    fn cholesky_refuses_a_last_pivot_that_is_not_positive() {
        // the last pivot has no column below it to turn a NaN into a refusal, so its own check
        // must: 1 - 2^2 = -3 (indefinite), 1 - 1 = 0 (singular), and a NaN pivot
        let indefinite = nalgebra::Matrix2::new(1.0, 2.0, 2.0, 1.0);
        assert_eq!(cholesky(&indefinite), None);
        let singular = nalgebra::Matrix2::new(1.0, 1.0, 1.0, 1.0);
        assert_eq!(cholesky(&singular), None);
        let nan = nalgebra::Matrix2::new(1.0, 0.0, 0.0, f64::NAN);
        assert_eq!(cholesky(&nan), None);
        // and a positive last pivot is taken: 2 - 1 = 1
        let fine = nalgebra::Matrix2::new(1.0, 1.0, 1.0, 2.0);
        assert_eq!(
            cholesky(&fine),
            Some(nalgebra::Matrix2::new(1.0, 0.0, 1.0, 1.0))
        );
    }

    /// The floor as it was added before it became relative: `floor` itself, always.
    fn old_symmetrise_with_floor<T: Real, const N: usize>(a: &mut SMatrix<T, N, N>, floor: T) {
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

    /// Random sample covariances (5 to 40 samples of 18 parameters) with the largest diagonal entry
    /// scaled to `scale`.
    fn ordinary<T: Real>(rng: &mut crate::Rng, scale: f64) -> SMatrix<T, 18, 18> {
        let n = 5 + (rng.next_u32() % 36) as usize;
        let mut c = SMatrix::<f64, 18, 18>::zeros();
        for _ in 0..n {
            let v = SVector::<f64, 18>::from_fn(|_, _| rng.gaussian());
            c += v * v.transpose();
        }
        let largest = (0..18).map(|i| c[(i, i)]).fold(0.0, f64::max);
        c *= scale / largest;
        c.map(T::of)
    }

    /// The other half of the relative floor: on ordinary inputs (largest diagonal entry 1e-4 to 1, floor
    /// 1e-8 or 1e-6 in f64, 1e-6 in f32) the data-relative floor is the requested floor, so every
    /// result is bit for bit what it was.
    #[test]
    fn the_floor_is_unchanged_on_ordinary_inputs() {
        let mut rng = crate::Rng::from_seed(17);
        for case in 0..400 {
            let scale = 10f64.powf(-4.0 * f64::from(case % 100) / 99.0);
            for floor in [1e-8, 1e-6] {
                let c = ordinary::<f64>(&mut rng, scale);
                let (mut new, mut old) = (c, c);
                symmetrise_with_floor(&mut new, floor);
                old_symmetrise_with_floor(&mut old, floor);
                assert!(
                    new.iter()
                        .zip(old.iter())
                        .all(|(a, b)| a.to_bits() == b.to_bits()),
                    "f64 case {case}, scale {scale:e}, floor {floor:e}"
                );
            }
            let c = ordinary::<f32>(&mut rng, scale);
            let (mut new, mut old) = (c, c);
            symmetrise_with_floor(&mut new, 1e-6);
            old_symmetrise_with_floor(&mut old, 1e-6);
            assert!(
                new.iter()
                    .zip(old.iter())
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "f32 case {case}, scale {scale:e}"
            );
        }
    }

    /// The floor of a maximum-likelihood covariance of 5 samples of 18 parameters
    /// of scale 1e5 was lost in rounding (1e-8 against entries of 1e10), and the estimate failed.
    #[test]
    fn weight_statistics_keep_a_floor_on_large_parameters() {
        for seed in 0..20 {
            let mut rng = crate::Rng::from_seed(seed);
            let ws: [SVector<f64, 18>; 5] =
                core::array::from_fn(|_| SVector::from_fn(|_, _| 1e5 * rng.gaussian()));
            let (_, cov) = crate::promp::weight_statistics(
                &ws,
                &crate::CovarianceEstimator::MaximumLikelihood { floor: 1e-8 },
            )
            .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
            assert!(is_spd(&cov));
        }
        // A zero floor stays zero: the same data are singular.
        let mut rng = crate::Rng::from_seed(0);
        let ws: [SVector<f64, 18>; 5] =
            core::array::from_fn(|_| SVector::from_fn(|_, _| 1e5 * rng.gaussian()));
        assert!(
            crate::promp::weight_statistics(
                &ws,
                &crate::CovarianceEstimator::MaximumLikelihood { floor: 0.0 }
            )
            .is_err()
        );
        assert_eq!(effective_floor(&SMatrix::<f64, 2, 2>::identity(), 0.0), 0.0);
    }

    proptest! {
        #![proptest_config(crate::testing::seeded(64, 0x6a63))]
        /// `V diag(lambda) V^T` rebuilds the matrix, `V` is orthogonal, and the eigenvalues of a
        /// covariance `G G^T + d I` are at least `d` (its smallest possible eigenvalue).
        #[test]
        fn symmetric_eigen_rebuilds_the_matrix(
            g in proptest::collection::vec(-3.0f64..3.0, 36),
            d in 1e-6f64..1.0,
        ) {
            let g = SMatrix::<f64, 6, 6>::from_iterator(g);
            let a = g * g.transpose() + SMatrix::<f64, 6, 6>::identity() * d;
            let (lambda, v) = symmetric_eigen(&a).unwrap();
            let rebuilt = v * SMatrix::<f64, 6, 6>::from_diagonal(&lambda) * v.transpose();
            let scale = max_entry(&a);
            prop_assert!((rebuilt - a).abs().max() <= 1e-13 * scale, "{}", (rebuilt - a).abs().max());
            let vtv = v.transpose() * v - SMatrix::<f64, 6, 6>::identity();
            prop_assert!(vtv.abs().max() <= 1e-14);
            prop_assert!(lambda.iter().all(|&l| l >= d * (1.0 - 1e-9) - 1e-13 * scale));
        }
    }

    /// Hand-derived: `[[2, 1], [1, 2]]` has eigenvalues 1 and 3 with eigenvectors `(1, -1)/sqrt 2`
    /// and `(1, 1)/sqrt 2`; a diagonal matrix needs no rotation.
    #[test]
    fn symmetric_eigen_of_small_matrices() {
        let a = SMatrix::<f64, 2, 2>::new(2.0, 1.0, 1.0, 2.0);
        let (l, v) = symmetric_eigen(&a).unwrap();
        let (lo, hi) = if l[0] < l[1] { (0, 1) } else { (1, 0) };
        assert!((l[lo] - 1.0).abs() < 1e-15 && (l[hi] - 3.0).abs() < 1e-15);
        let r = core::f64::consts::FRAC_1_SQRT_2;
        assert!((v[(0, hi)].abs() - r).abs() < 1e-15);
        assert!((v[(0, hi)] - v[(1, hi)]).abs() < 1e-15);
        assert!((v[(0, lo)] + v[(1, lo)]).abs() < 1e-15);
        let d = SMatrix::<f64, 3, 3>::from_diagonal(&SVector::<f64, 3>::new(4.0, 1e-12, 7.0));
        let (l, v) = symmetric_eigen(&d).unwrap();
        assert_eq!(l, SVector::<f64, 3>::new(4.0, 1e-12, 7.0));
        assert_eq!(v, SMatrix::<f64, 3, 3>::identity());
        let mut bad = d;
        bad[(0, 2)] = f64::NAN;
        assert!(symmetric_eigen(&bad).is_none());
    }
}
