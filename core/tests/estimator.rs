//! The covariance estimators of `reprise_core::promp`: maximum likelihood and the
//! Normal-inverse-Wishart posterior mean. Reference values derived by hand; property tests with a
//! fixed seed (`SEED`; `REPRISE_PROPTEST_SEED` explores other cases).
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use nalgebra::{Matrix2, SMatrix, SVector, Vector2};
use proptest::prelude::*;
use reprise_core::linalg::{FLOOR_ULPS, is_spd, symmetrise_with_floor};
use reprise_core::promp::weight_statistics;
use reprise_core::{CovarianceEstimator, PrompError, Rng};

const SEED: u64 = 0xE571;

#[path = "../src/testing.rs"]
mod testing;

fn config() -> ProptestConfig {
    testing::seeded(128, SEED)
}

fn niw(prior_weight: f64, prior_variance: f64) -> CovarianceEstimator<f64> {
    CovarianceEstimator::InverseWishart {
        prior_weight,
        prior_variance,
    }
}

fn weights(seed: u64, m: usize, scale: f64) -> Vec<SVector<f64, 18>> {
    let mut rng = Rng::from_seed(seed);
    (0..m)
        .map(|_| SVector::<f64, 18>::from_fn(|_, _| scale * rng.gaussian()))
        .collect()
}

/// Two weight vectors (0, 0) and (2, 4): mean (1, 2), scatter S = 2 [[1, 2], [2, 4]] = [[2, 4], [4, 8]].
/// Maximum likelihood: S / 2 = [[1, 2], [2, 4]] (+ floor). Inverse-Wishart with nu = 2, sigma_0^2 = 0.5:
/// (2 * 0.5 I + S) / (2 + 2) = [[3, 4], [4, 9]] / 4.
#[test]
fn both_estimators_by_hand() {
    let ws = [Vector2::new(0.0, 0.0), Vector2::new(2.0, 4.0)];
    let (mean, ml) =
        weight_statistics(&ws, &CovarianceEstimator::MaximumLikelihood { floor: 0.25 }).unwrap();
    assert_eq!(mean, Vector2::new(1.0, 2.0));
    assert_eq!(ml, Matrix2::new(1.25, 2.0, 2.0, 4.25));
    let (_, post) = weight_statistics(&ws, &niw(2.0, 0.5)).unwrap();
    assert_eq!(post, Matrix2::new(0.75, 1.0, 1.0, 2.25));
    // One demonstration (S = 0): nu / (nu + 1) sigma_0^2 I.
    let (_, one) = weight_statistics(&ws[..1], &niw(3.0, 0.2)).unwrap();
    assert_eq!(one, Matrix2::identity() * (3.0 * 0.2 / 4.0));
}

#[test]
fn bad_hyperparameters_are_refused() {
    let ws = weights(1, 3, 1.0);
    for e in [
        niw(0.0, 1.0),
        niw(-1.0, 1.0),
        niw(f64::NAN, 1.0),
        niw(1.0, 0.0),
        niw(1.0, f64::INFINITY),
        CovarianceEstimator::MaximumLikelihood { floor: -1e-9 },
        CovarianceEstimator::MaximumLikelihood { floor: f64::NAN },
    ] {
        assert_eq!(
            weight_statistics(&ws, &e),
            Err(PrompError::BadParameter),
            "{e:?}"
        );
    }
    assert_eq!(
        weight_statistics::<f64, 18>(&[], &niw(1.0, 1.0)),
        Err(PrompError::NoDemonstrations)
    );
}

proptest! {
    #![proptest_config(config())]

    /// Symmetric positive definite for every number of demonstrations from 1 on, in 18 dimensions
    /// (also for M = 1 and for identical demonstrations, where S = 0).
    #[test]
    fn niw_is_spd_for_every_m(seed in any::<u64>(), m in 1usize..40, nu in 0.1f64..50.0, var in 1e-6f64..1.0, identical in any::<bool>()) {
        let mut ws = weights(seed, m, 0.5);
        if identical {
            let first = ws[0];
            ws.fill(first);
        }
        let (_, cov) = weight_statistics(&ws, &niw(nu, var)).unwrap();
        prop_assert!(is_spd(&cov));
        // every direction keeps at least the prior's share of its variance
        for i in 0..18 {
            prop_assert!(cov[(i, i)] >= nu * var / (nu + m as f64) * (1.0 - 1e-12));
        }
    }

    /// As the prior's weight goes to 0 the estimate tends to maximum likelihood: the difference is
    /// nu / (nu + M) (sigma_0^2 I - S / M), so it shrinks linearly with nu.
    #[test]
    fn niw_tends_to_maximum_likelihood(seed in any::<u64>(), m in 2usize..30) {
        let ws = weights(seed, m, 0.3);
        let (_, ml) = weight_statistics(&ws, &CovarianceEstimator::MaximumLikelihood { floor: 0.0 }).unwrap_or_else(|_| {
            // rank-deficient S / M may not factorise without a floor; compare on the raw scatter instead
            let mean = ws.iter().sum::<SVector<f64, 18>>() / m as f64;
            let s = ws.iter().map(|w| (w - mean) * (w - mean).transpose()).sum::<SMatrix<f64, 18, 18>>();
            (mean, s / m as f64)
        });
        let mut last = f64::INFINITY;
        for nu in [1e-2, 1e-4, 1e-6, 1e-8] {
            let (_, post) = weight_statistics(&ws, &niw(nu, 0.1)).unwrap();
            let gap = (post - ml).abs().max();
            prop_assert!(gap < last, "nu {nu}: gap {gap} did not shrink from {last}");
            let bound = nu / (nu + m as f64) * (0.1 + ml.abs().max()) * (1.0 + 1e-9) + 1e-15;
            prop_assert!(gap <= bound, "nu {nu}: gap {gap} > {bound}");
            last = gap;
        }
    }

    /// The order of the demonstrations does not matter (up to the rounding of the sums).
    #[test]
    fn independent_of_the_order(seed in any::<u64>(), m in 1usize..20, rotate in 0usize..20) {
        let ws = weights(seed, m, 1.0);
        let mut permuted = ws.clone();
        permuted.rotate_left(rotate % m);
        permuted.reverse();
        for e in [niw(2.0, 0.05), CovarianceEstimator::MaximumLikelihood { floor: 1e-6 }] {
            let (m1, c1) = weight_statistics(&ws, &e).unwrap();
            let (m2, c2) = weight_statistics(&permuted, &e).unwrap();
            let scale = 1.0 + c1.abs().max();
            prop_assert!((m1 - m2).abs().max() <= 1e-14 * (1.0 + m1.abs().max()));
            prop_assert!((c1 - c2).abs().max() <= 1e-13 * scale, "{e:?}");
        }
    }

    /// Extreme but finite inputs give a finite SPD estimate or a clean error, never NaN or a panic.
    #[test]
    fn finite_for_extreme_inputs(seed in any::<u64>(), m in 1usize..10, exp in -150i32..150, nu_exp in -12i32..12, var_exp in -200i32..200) {
        let ws = weights(seed, m, 10f64.powi(exp));
        let e = niw(10f64.powi(nu_exp), 10f64.powi(var_exp));
        match weight_statistics(&ws, &e) {
            Ok((mean, cov)) => {
                prop_assert!(mean.iter().all(|x| x.is_finite()));
                prop_assert!(is_spd(&cov));
            }
            Err(err) => prop_assert!(matches!(err, PrompError::NonFinite | PrompError::NotPositiveDefinite), "{err:?}"),
        }
    }
}

/// The scatter of `ws` and the inverse-Wishart estimate before any floor, `S / (nu + M) + nu
/// sigma_0^2 / (nu + M) I`, computed with the estimator's own operations.
fn scatter_and_raw<T: reprise_core::Real, const D: usize>(
    ws: &[SVector<T, D>],
    nu: T,
    var: T,
) -> (SMatrix<T, D, D>, SMatrix<T, D, D>) {
    let m = T::of(ws.len() as f64);
    let mut mean = SVector::<T, D>::zeros();
    for w in ws {
        mean += w;
    }
    mean /= m;
    let mut s = SMatrix::<T, D, D>::zeros();
    for w in ws {
        let d = w - mean;
        s += d * d.transpose();
    }
    let n = nu + m;
    let mut raw = s / n;
    let prior = nu * var / n;
    for i in 0..D {
        raw[(i, i)] += prior;
    }
    (s, raw)
}

fn largest_diagonal<T: reprise_core::Real, const D: usize>(a: &SMatrix<T, D, D>) -> T {
    (0..D)
        .map(|i| a[(i, i)])
        .fold(T::zero(), |l, d| if d > l { d } else { l })
}

/// A prior share lost in the rounding of a small scatter: weights of scale 1e-6 (variances near
/// 2e-12), nu = 1, sigma_0^2 = 1e-30 (a share of 3.3e-31 for M = 2), and in f32 weights of scale 1e-3
/// with sigma_0^2 = 1e-20. The estimate does not factorise, and the floor that makes it is
/// `FLOOR_ULPS` rounding steps of its largest diagonal entry (4e-27 in f64, about 2e-12 in f32), not
/// the scalar's epsilon (2.2e-16 and 1.2e-7: 1e-4 and 0.06 of the largest variances, 6e10 and 6e4
/// times the relative floor).
#[test]
fn a_lost_prior_share_gets_a_floor_relative_to_the_covariance() {
    fn check<T: reprise_core::Real>(scale: f64, var: f64) {
        for seed in 0..10 {
            for m in [2, 3, 5, 10] {
                let ws: Vec<SVector<T, 18>> = weights(seed, m, scale)
                    .iter()
                    .map(|w| w.map(T::of))
                    .collect();
                let (nu, var) = (T::of(1.0), T::of(var));
                let (s, raw) = scatter_and_raw(&ws, nu, var);
                assert!(!is_spd(&raw), "seed {seed}, M = {m}: no floor needed");
                let est = CovarianceEstimator::InverseWishart {
                    prior_weight: nu,
                    prior_variance: var,
                };
                let got = est.estimate(&s, m).unwrap();
                assert!(is_spd(&got));
                let floor = T::of(FLOOR_ULPS) * T::default_epsilon() * largest_diagonal(&raw);
                let mut want = raw;
                for i in 0..18 {
                    want[(i, i)] += floor;
                }
                assert!(
                    got == want,
                    "seed {seed}, M = {m}: added {:?}, not {floor:?}",
                    got[(0, 0)] - raw[(0, 0)]
                );
            }
        }
    }
    check::<f64>(1e-6, 1e-30);
    check::<f32>(1e-3, 1e-20);
    // A prior share that underflows to 0 on a zero scatter (one demonstration, nu sigma_0^2 =
    // 1e-400) leaves no size to be relative to: the estimate still factorises, with the floor
    // 1 / f64::MAX.
    let ws = weights(3, 1, 1.0);
    let (_, cov) = weight_statistics(&ws, &niw(1e-200, 1e-200)).unwrap();
    assert_eq!(cov, SMatrix::<f64, 18, 18>::identity() * (1.0 / f64::MAX));
}

/// Where the floor was already relative, covariances of scale 1/8 and more, the estimate keeps its
/// bits: the floor is the one `symmetrise_with_floor` gives for a floor of the scalar's epsilon (the
/// relative floor is the larger from a diagonal of 1/8 on). Weights of scale 0.5 to 1e5 in f64, 0.5
/// to 33 in f32, with a prior share lost in their rounding.
#[test]
fn a_floor_on_a_covariance_of_scale_one_eighth_and_more_keeps_its_bits() {
    fn check<T: reprise_core::Real>(scales: &[f64], var: f64) {
        let mut floored = 0;
        for &scale in scales {
            for seed in 0..10 {
                for m in [2, 5, 10] {
                    let ws: Vec<SVector<T, 18>> = weights(seed, m, scale)
                        .iter()
                        .map(|w| w.map(T::of))
                        .collect();
                    let (nu, var) = (T::of(1.0), T::of(var));
                    let (s, raw) = scatter_and_raw(&ws, nu, var);
                    if is_spd(&raw) || largest_diagonal(&raw) < T::of(0.125) {
                        continue;
                    }
                    floored += 1;
                    let est = CovarianceEstimator::InverseWishart {
                        prior_weight: nu,
                        prior_variance: var,
                    };
                    let got = est.estimate(&s, m).unwrap();
                    let mut want = raw;
                    symmetrise_with_floor(&mut want, T::default_epsilon());
                    let same = got
                        .iter()
                        .zip(want.iter())
                        .all(|(a, b)| a.f64().to_bits() == b.f64().to_bits());
                    assert!(same, "scale {scale}, seed {seed}, M = {m}");
                }
            }
        }
        assert!(floored >= 60, "only {floored} estimates needed a floor");
    }
    check::<f64>(&[0.5, 1.0, 1e2, 1e5], 1e-30);
    check::<f32>(&[0.5, 1.0, 33.0], 1e-14);
}

/// The doc's claims, exactly: for M = 1 (S = 0) the estimate is nu / (nu + 1) sigma_0^2 I, and a
/// direction the demonstrations did not vary (`v^T S v = 0`) gets nu sigma_0^2 / (nu + M), not the
/// prior's sigma_0^2. nu = 2, sigma_0^2 = 0.5, M = 3 demonstrations that vary in the first two of
/// four weights only: 0.2 there, and 2 * 0.5 / 3 = 1/3 for one demonstration.
#[test]
fn undemonstrated_directions_get_the_prior_share() {
    use nalgebra::{Matrix4, Vector4};
    let ws = [
        Vector4::new(0.0, 0.0, 0.7, -0.3),
        Vector4::new(2.0, 4.0, 0.7, -0.3),
        Vector4::new(1.0, -1.0, 0.7, -0.3),
    ];
    let (_, cov) = weight_statistics(&ws, &niw(2.0, 0.5)).unwrap();
    for i in 2..4 {
        assert_eq!(cov[(i, i)], 0.2, "direction {i}");
        for j in 0..4 {
            if j != i {
                assert_eq!(cov[(i, j)], 0.0);
            }
        }
    }
    let (_, one) = weight_statistics(&ws[..1], &niw(2.0, 0.5)).unwrap();
    assert_eq!(one, Matrix4::identity() * (2.0 * 0.5 / 3.0));
}
