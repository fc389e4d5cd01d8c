//! The covariance estimators of `reprise_core::promp` (issue 8): maximum likelihood and the
//! Normal-inverse-Wishart posterior mean. Reference values derived by hand; property tests with a
//! fixed seed (`SEED`; `REPRISE_PROPTEST_SEED` explores other cases).
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use nalgebra::{Matrix2, SMatrix, SVector, Vector2};
use proptest::prelude::*;
use reprise_core::linalg::is_spd;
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
    // One demonstration: the posterior is the prior.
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
