//! Episodic Relative Entropy Policy Search (Peters et al. 2010; Deisenroth et al. 2013, section 2.4.2;
//! section III.B of the paper).
//!
//! Given `S` parameter samples `theta_i` drawn from the current search distribution `q` and their
//! returns `R_i` (higher is better), REPS finds the new distribution `pi ∝ q exp(R / eta)` whose KL
//! divergence to `q` is at most `epsilon`. On the samples, `pi` is the weighting
//!
//! ```text
//! p_i = exp((R_i - R_max) / eta) / sum_k exp((R_k - R_max) / eta)
//! ```
//!
//! with the temperature `eta` minimising the dual (log-sum-exp stabilised by `R_max`)
//!
//! ```text
//! g(eta) = eta epsilon + eta ln( (1/S) sum_i exp((R_i - R_max) / eta) ) + R_max.
//! ```
//!
//! Since `g'(eta) = epsilon - KL(p || u)` with `u` the uniform weighting of the samples and
//! `KL(p || u) = sum_i p_i ln(S p_i)` decreasing in `eta`, the minimiser solves `KL(eta) = epsilon`. It is
//! found by bisection on `ln eta` over a fixed bracket, with returns rescaled to `[-1, 0]` first: a
//! bounded number of iterations ([`MAX_ITERATIONS`]) and the upper end of the final bracket returned, so
//! that the achieved KL is `<= epsilon` by construction. When even the greediest `eta` in the bracket
//! stays under the bound (few distinct best samples) the greediest is taken.
//!
//! The new mean and covariance are the weighted maximum-likelihood estimates
//!
//! ```text
//! mu'    = sum_i p_i theta_i
//! Sigma' = sum_i p_i (theta_i - mu')(theta_i - mu')^T + floor I
//! ```
//!
//! All returns equal: uniform weights and `eta = +inf` (nothing to prefer), no division by zero.
//!
//! # Example
//! ```
//! use nalgebra::SVector;
//! use reprise_core::reps::update;
//! let samples: [SVector<f64, 1>; 3] = [[0.0].into(), [1.0].into(), [2.0].into()];
//! let returns = [-4.0, -1.0, 0.0]; // the best sample is at 2
//! let step = update(&samples, &returns, 0.5, 1e-6).unwrap();
//! assert!(step.mean[0] > 1.0 && step.kl <= 0.5 + 1e-9);
//! ```

use crate::Real;
use crate::linalg::{all_finite, is_spd, symmetrise_with_floor};
use nalgebra::{SMatrix, SVector};

/// The smallest KL bound [`update`] accepts.
///
/// The achieved KL is computed as `sum p a / eta - ln(sum w / S)`, two terms of order `|a| / eta`
/// whose difference is the KL; near the uniform weighting (small `epsilon`, large `eta`) they cancel
/// and the rounding of `ln(sum w / S)` leaves an absolute error of about 1e-16 (issue 10, item 16).
/// Measured on 20 random returns, against a centred `expm1`/`log1p` evaluation of the same KL: the
/// relative error is 3e-10 at `epsilon = 1e-6`, 1e-7 at 1e-9, 1e-3 at 1e-13, 0.3 at 1e-15, and from
/// 1e-16 on the computed KL rounds to 0 while the true KL of the returned weights exceeds the bound
/// (1.7e-16 for a bound of 1e-16). At `1e-6` the bound holds to a relative 1e-9, the bisection's own
/// tolerance. A bound this small is no useful setting anyway (the defaults use 0.5).
pub const MIN_EPSILON: f64 = 1e-6;

/// Bisection steps on `ln eta` (the bracket spans `ln(1e-8) .. ln(1e8)`; 200 halvings reach far below
/// `f64` resolution, so exhausting them means the input was pathological).
pub const MAX_ITERATIONS: u32 = 200;
const LN_ETA_MIN: f64 = -18.420_680_743_952_367; // ln 1e-8
const LN_ETA_MAX: f64 = 18.420_680_743_952_367; // ln 1e8
const LN_ETA_TOL: f64 = 1e-10;

/// Why a REPS update was refused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RepsError {
    /// No samples.
    Empty,
    /// Different numbers of samples and returns.
    LengthMismatch {
        /// Number of parameter samples.
        samples: usize,
        /// Number of returns.
        returns: usize,
    },
    /// Return `index` is NaN or infinite.
    NonFiniteReturn {
        /// Index of the offending return.
        index: usize,
    },
    /// Sample `index` holds a NaN or infinite parameter.
    NonFiniteSample {
        /// Index of the offending sample.
        index: usize,
    },
    /// `epsilon` is not finite and positive, or the floor is negative.
    BadParameter,
    /// `epsilon` is positive but below [`MIN_EPSILON`], where the KL cannot be computed accurately.
    EpsilonTooSmall {
        /// The `epsilon` given (as `f64`).
        epsilon: f64,
    },
    /// The returns are finite but so far apart that their range `R_max - R_min` overflows.
    ReturnRangeOverflow,
    /// The weighted mean or covariance overflowed (samples too large for the scalar type).
    EstimateOverflow,
    /// The bisection did not reach its tolerance within [`MAX_ITERATIONS`].
    NotConverged {
        /// Iterations used.
        iterations: u32,
    },
    /// The weighted estimate is not positive definite (only possible with a zero floor: a positive
    /// floor is raised relative to the covariance's size, see [`crate::linalg::effective_floor`]).
    NotPositiveDefinite,
}

impl core::fmt::Display for RepsError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Empty => write!(f, "REPS needs at least one sample"),
            Self::LengthMismatch { samples, returns } => {
                write!(f, "{samples} samples but {returns} returns")
            }
            Self::NonFiniteReturn { index } => write!(f, "return {index} is not finite"),
            Self::NonFiniteSample { index } => write!(f, "sample {index} is not finite"),
            Self::BadParameter => {
                write!(f, "epsilon must be finite and positive, floor non-negative")
            }
            Self::EpsilonTooSmall { epsilon } => write!(
                f,
                "epsilon {epsilon:e} is below the smallest KL bound REPS computes accurately, {MIN_EPSILON:e}"
            ),
            Self::ReturnRangeOverflow => {
                write!(f, "the returns are so far apart that their range overflows")
            }
            Self::EstimateOverflow => write!(
                f,
                "the weighted mean or covariance overflows (samples too large)"
            ),
            Self::NotConverged { iterations } => {
                write!(f, "REPS dual did not converge in {iterations} iterations")
            }
            Self::NotPositiveDefinite => write!(f, "REPS covariance is not positive definite"),
        }
    }
}

impl core::error::Error for RepsError {}

/// The result of one REPS update.
#[derive(Debug, Clone, PartialEq)]
pub struct RepsUpdate<T, const D: usize> {
    /// New search mean `mu'`.
    pub mean: SVector<T, D>,
    /// New search covariance `Sigma'` (symmetric positive definite).
    pub cov: SMatrix<T, D, D>,
    /// The temperature `eta`, in the units of the returns (`+inf` when all returns are equal).
    pub eta: T,
    /// The achieved `KL(p || u)` of the sample weights against the uniform weighting (`<= epsilon`).
    pub kl: T,
    /// Bisection iterations used.
    pub iterations: u32,
}

/// Scaled advantages `a_i = (R_i - R_max) / (R_max - R_min)` and the unnormalised weights
/// `exp(a_i / eta)`; returns `(sum w, sum w a, KL)`.
fn weights_kl(adv: impl Iterator<Item = f64> + Clone, n: f64, eta: f64) -> (f64, f64, f64) {
    let mut sw = 0.0;
    let mut swa = 0.0;
    for a in adv {
        let w = libm::exp(a / eta);
        sw += w;
        swa += w * a;
    }
    // KL = sum p a / eta - ln(sum w / n)
    let kl = swa / (sw * eta) - libm::log(sw / n);
    (sw, swa, if kl > 0.0 { kl } else { 0.0 })
}

/// One episodic REPS update (see the module docs).
///
/// # Errors
/// [`RepsError`]: empty or mismatched input, a non-finite return or sample (naming its index), a bad
/// `epsilon`/`floor` or an `epsilon` below [`MIN_EPSILON`], returns whose range overflows, an
/// estimate that overflows, or a dual that did not converge.
pub fn update<T: Real, const D: usize>(
    samples: &[SVector<T, D>],
    returns: &[T],
    epsilon: T,
    floor: T,
) -> Result<RepsUpdate<T, D>, RepsError> {
    if samples.is_empty() {
        return Err(RepsError::Empty);
    }
    if samples.len() != returns.len() {
        return Err(RepsError::LengthMismatch {
            samples: samples.len(),
            returns: returns.len(),
        });
    }
    if !(epsilon.finite() && epsilon > T::zero() && floor.finite() && floor >= T::zero()) {
        return Err(RepsError::BadParameter);
    }
    if epsilon.f64() < MIN_EPSILON {
        return Err(RepsError::EpsilonTooSmall {
            epsilon: epsilon.f64(),
        });
    }
    for (index, r) in returns.iter().enumerate() {
        if !r.finite() {
            return Err(RepsError::NonFiniteReturn { index });
        }
    }
    for (index, s) in samples.iter().enumerate() {
        if !all_finite(s) {
            return Err(RepsError::NonFiniteSample { index });
        }
    }
    let eps = epsilon.f64();
    let n = samples.len() as f64;
    let (mut r_max, mut r_min) = (returns[0].f64(), returns[0].f64());
    for r in returns {
        let r = r.f64();
        if r > r_max {
            r_max = r;
        }
        if r < r_min {
            r_min = r;
        }
    }
    let range = r_max - r_min;
    if !range.is_finite() {
        return Err(RepsError::ReturnRangeOverflow);
    }
    let adv = returns.iter().map(move |r| {
        if range > 0.0 {
            (r.f64() - r_max) / range
        } else {
            0.0
        }
    });

    let (eta_scaled, kl, iterations) = if range > 0.0 {
        let (_, _, kl_greedy) = weights_kl(adv.clone(), n, libm::exp(LN_ETA_MIN));
        if kl_greedy <= eps {
            (libm::exp(LN_ETA_MIN), kl_greedy, 0)
        } else {
            // Invariant: KL(exp(lo)) > eps >= KL(exp(hi)).
            let (mut lo, mut hi) = (LN_ETA_MIN, LN_ETA_MAX);
            let mut kl_hi = weights_kl(adv.clone(), n, libm::exp(hi)).2;
            let mut it = 0;
            while hi - lo > LN_ETA_TOL {
                if it == MAX_ITERATIONS {
                    return Err(RepsError::NotConverged { iterations: it });
                }
                it += 1;
                let mid = 0.5 * (lo + hi);
                let kl_mid = weights_kl(adv.clone(), n, libm::exp(mid)).2;
                if kl_mid > eps {
                    lo = mid;
                } else {
                    hi = mid;
                    kl_hi = kl_mid;
                }
            }
            (libm::exp(hi), kl_hi, it)
        }
    } else {
        (f64::INFINITY, 0.0, 0)
    };

    // Weighted maximum likelihood.
    let (sw, _, _) = weights_kl(adv.clone(), n, eta_scaled);
    let p = |a: f64| T::of(libm::exp(a / eta_scaled) / sw);
    let mut mean = SVector::<T, D>::zeros();
    for (s, a) in samples.iter().zip(adv.clone()) {
        mean += s * p(a);
    }
    let mut cov = SMatrix::<T, D, D>::zeros();
    for (s, a) in samples.iter().zip(adv) {
        let d = s - mean;
        cov += d * d.transpose() * p(a);
    }
    if !all_finite(&mean) || !all_finite(&cov) {
        return Err(RepsError::EstimateOverflow);
    }
    symmetrise_with_floor(&mut cov, floor);
    if !all_finite(&cov) {
        return Err(RepsError::EstimateOverflow);
    }
    if !is_spd(&cov) {
        return Err(RepsError::NotPositiveDefinite);
    }
    Ok(RepsUpdate {
        mean,
        cov,
        eta: if range > 0.0 {
            T::of(eta_scaled * range)
        } else {
            T::of(f64::INFINITY)
        },
        kl: T::of(kl),
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rng;
    use crate::linalg::is_spd;

    /// The reproducing input of issue 10, item 16: 20 samples and returns from seed 0.
    fn seed0() -> ([SVector<f64, 2>; 20], [f64; 20]) {
        let mut rng = Rng::from_seed(0);
        let samples = core::array::from_fn(|_| SVector::from_fn(|_, _| rng.gaussian()));
        let returns = core::array::from_fn(|_| rng.gaussian());
        (samples, returns)
    }

    /// Issue 10, item 16: with `epsilon = 1e-16` the update used to report `kl = 0` while the KL of
    /// its weights was 1.7e-16, above the bound. Bounds below `MIN_EPSILON` are refused; the minimum
    /// itself works and keeps its bound.
    #[test]
    fn an_epsilon_below_the_minimum_is_refused() {
        let (samples, returns) = seed0();
        assert_eq!(
            update(&samples, &returns, 1e-16, 1e-8),
            Err(RepsError::EpsilonTooSmall { epsilon: 1e-16 })
        );
        assert!(matches!(
            update(&samples, &returns, 1e-7, 1e-8),
            Err(RepsError::EpsilonTooSmall { .. })
        ));
        let step = update(&samples, &returns, MIN_EPSILON, 1e-8).unwrap();
        assert!(step.kl > 0.0 && step.kl <= MIN_EPSILON, "kl {}", step.kl);
    }

    /// The bisection halves the bracket `ln 1e-8 .. ln 1e8` (36.84 wide) until it is narrower than
    /// 1e-10: `ceil(log2(36.84 / 1e-10)) = 39` steps whenever the bound is active, and none when the
    /// greediest `eta` already keeps it (one best sample among identical others).
    #[test]
    fn the_bisection_takes_the_steps_its_bracket_needs() {
        let (samples, returns) = seed0();
        let width = LN_ETA_MAX - LN_ETA_MIN;
        let steps = libm::ceil(libm::log2(width / LN_ETA_TOL)) as u32;
        assert_eq!(steps, 39);
        let step = update(&samples, &returns, 0.5, 1e-8).unwrap();
        assert_eq!(step.iterations, steps);
        // 20 samples, one better than the 19 equal others: all weight on it has KL ln 20 = 3.0
        let mut two = [0.0; 20];
        two[3] = 1.0;
        let step = update(&samples, &two, 3.5, 1e-8).unwrap();
        assert_eq!(step.iterations, 0);
        assert!((step.kl - libm::log(20.0)).abs() < 1e-9, "kl {}", step.kl);
    }

    /// Mutation testing (issue 14): a negative or infinite floor and a bad epsilon are refused, each
    /// alone (a mutant joining the checks with `||` accepted a floor of -1).
    #[test]
    fn each_bad_parameter_is_refused_alone() {
        let (samples, returns) = seed0();
        for (eps, floor) in [
            (0.5, -1.0),
            (0.5, f64::INFINITY),
            (0.5, f64::NAN),
            (0.0, 1e-8),
            (-0.5, 1e-8),
            (f64::INFINITY, 1e-8),
            (f64::NAN, 1e-8),
        ] {
            assert_eq!(
                update(&samples, &returns, eps, floor),
                Err(RepsError::BadParameter),
                "epsilon {eps}, floor {floor}"
            );
        }
        assert!(update(&samples, &returns, 0.5, 0.0).is_ok());
    }

    /// Every refusal says what is wrong, with its values.
    #[test]
    fn errors_name_their_cause() {
        use std::string::ToString;
        let cases = [
            (RepsError::Empty, "at least one sample"),
            (
                RepsError::LengthMismatch {
                    samples: 3,
                    returns: 2,
                },
                "3 samples but 2 returns",
            ),
            (RepsError::NonFiniteReturn { index: 4 }, "return 4"),
            (RepsError::NonFiniteSample { index: 5 }, "sample 5"),
            (RepsError::BadParameter, "epsilon must be"),
            (RepsError::EpsilonTooSmall { epsilon: 1e-9 }, "1e-9"),
            (RepsError::ReturnRangeOverflow, "range overflows"),
            (RepsError::EstimateOverflow, "overflows"),
            (RepsError::NotConverged { iterations: 7 }, "7 iterations"),
            (RepsError::NotPositiveDefinite, "not positive definite"),
        ];
        for (e, want) in cases {
            let text = e.to_string();
            assert!(text.contains(want), "{e:?}: {text:?}");
        }
    }

    /// Issue 10, item 17: returns of +-1e308 overflow their range; this was reported as a covariance
    /// that is not positive definite.
    #[test]
    fn returns_whose_range_overflows_name_the_cause() {
        let samples = [
            nalgebra::Vector2::new(0.0, 1.0),
            nalgebra::Vector2::new(1.0, 0.0),
        ];
        assert_eq!(
            update(&samples, &[1e308, -1e308], 0.5, 1e-8),
            Err(RepsError::ReturnRangeOverflow)
        );
        // Huge returns whose range fits are fine.
        assert!(update(&samples, &[1e307, -1e307], 0.5, 1e-8).is_ok());
        // Samples so large that the covariance overflows are named as such.
        let huge = [
            nalgebra::Vector2::new(1e200, 0.0),
            nalgebra::Vector2::new(-1e200, 0.0),
        ];
        assert_eq!(
            update(&huge, &[0.0, 1.0], 0.5, 1e-8),
            Err(RepsError::EstimateOverflow)
        );
    }

    /// Issue 10, item 17: a floor below the rounding step of the covariance's largest entry was lost,
    /// so few samples of large parameters (f64: D = 18, 5 samples of scale 1e5; f32: D = 18, 8 samples
    /// of standard deviation 33) gave `NotPositiveDefinite` although a floor was asked for.
    #[test]
    fn a_floor_survives_large_parameters() {
        for seed in 0..20 {
            let mut rng = Rng::from_seed(seed);
            let samples: [SVector<f64, 18>; 5] =
                core::array::from_fn(|_| SVector::from_fn(|_, _| 1e5 * rng.gaussian()));
            let returns: [f64; 5] = core::array::from_fn(|_| rng.gaussian());
            let step = update(&samples, &returns, 0.5, 1e-8)
                .unwrap_or_else(|e| panic!("f64 seed {seed}: {e}"));
            assert!(is_spd(&step.cov));

            let mut rng = Rng::from_seed(seed);
            let samples: [SVector<f32, 18>; 8] =
                core::array::from_fn(|_| SVector::from_fn(|_, _| (33.0 * rng.gaussian()) as f32));
            let returns: [f32; 8] = core::array::from_fn(|_| rng.gaussian() as f32);
            let step = update(&samples, &returns, 0.5, 1e-6)
                .unwrap_or_else(|e| panic!("f32 seed {seed}: {e}"));
            assert!(is_spd(&step.cov));
        }
    }
}
