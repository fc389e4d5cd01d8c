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
//! found by bisection on `ln eta` to a bracket 1e-10 wide, in a bounded number of steps
//! ([`MAX_ITERATIONS`]), and the upper end of the final bracket is returned, so that the achieved KL
//! is `<= epsilon` by construction and within [`KL_TOLERANCE`] (relative) of it.
//!
//! The bisection runs first over a fixed bracket, `eta` from `1e-8` to `1e8` for the returns rescaled
//! to `a_i = (R_i - R_max) / (R_max - R_min)` in `[-1, 0]` (39 steps); an input whose root lies there
//! is done. Otherwise the bracket's greediest `eta`, `1e-8`, keeps the KL at or below the bound, and it
//! is taken when its KL is within [`KL_TOLERANCE`] of the target: `epsilon`, or the largest KL
//! `ln(S / #best)` (all weight on the best sample or samples) when that is smaller, so that the bound
//! cannot be reached (several best samples tied, or `ln S < epsilon`). Else the root lies below the
//! bracket (the best returns are spread by less than about `1e-8` of the range, as converged returns
//! next to one failed rollout are) and the bisection runs again in the returns' own units, from
//! `eta = g e^-7`, `g` the smallest gap `R_max - R_i > 0`, where every sample below the best has the
//! weight `exp(-e^7)`, 0 in `f64`, and the KL is the largest, up to the fixed bracket's greediest `eta`,
//! `1e-8 (R_max - R_min)` (at most 44 steps). When the bound cannot be reached, `g e^-7` is taken.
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

/// The smallest KL bound [`update`] accepts, compared in the scalar type: `epsilon >= T::of(MIN_EPSILON)`,
/// so that `MIN_EPSILON` given as `f32` (9.99999997e-7, the nearest `f32`) is accepted too.
///
/// The achieved KL is computed as `sum p a / eta - ln(sum w / S)`, two terms of order `|a| / eta`
/// whose difference is the KL; near the uniform weighting (small `epsilon`, large `eta`) they cancel
/// and the rounding of `ln(sum w / S)` leaves an absolute error of about 1e-16.
/// Measured on 20 random returns, against a centred `expm1`/`log1p` evaluation of the same KL: the
/// relative error is 3e-10 at `epsilon = 1e-6`, 1e-7 at 1e-9, 1e-3 at 1e-13, 0.3 at 1e-15, and from
/// 1e-16 on the computed KL rounds to 0 while the true KL of the returned weights exceeds the bound
/// (1.7e-16 for a bound of 1e-16). At `1e-6` the bound holds to a relative 1e-9, the bisection's own
/// tolerance. A bound this small is no useful setting anyway (the defaults use 0.5).
pub const MIN_EPSILON: f64 = 1e-6;

/// Bisection steps on `ln eta` (the fixed bracket spans `ln(1e-8) .. ln(1e8)` and takes 39, the one
/// below it is at most 1443 wide and takes at most 44; 200 halvings reach far below `f64` resolution,
/// so exhausting them means the input was pathological).
pub const MAX_ITERATIONS: u32 = 200;
const LN_ETA_MIN: f64 = -18.420_680_743_952_367; // ln 1e-8
const LN_ETA_MAX: f64 = 18.420_680_743_952_367; // ln 1e8
const LN_ETA_TOL: f64 = 1e-10;

/// How close to its target the achieved KL is, relative: it lies in `[(1 - KL_TOLERANCE) t, t]` for
/// the target `t`, `epsilon` or the largest KL `ln(S / #best)` when that is smaller (see the module
/// docs).
///
/// Measured on 1.4 million random inputs of 2 to 61 samples (400,000 with ordinary, rounded, tied,
/// converged and outlying returns and `epsilon` from 1e-6 to 3, 1,000,000 more with `epsilon` from
/// 1e-6 to 1e-5): the largest shortfall of the fixed bracket's bisection is 1.9e-9, at `epsilon` near
/// [`MIN_EPSILON`] where the rounding of the KL is largest, that of the bisection below it 2.2e-10.
/// The fixed bracket's greediest `eta` is kept whenever it falls short by less than the tolerance.
pub const KL_TOLERANCE: f64 = 1e-8;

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
    /// `epsilon` is positive but below [`MIN_EPSILON`] (rounded to the scalar type), where the KL
    /// cannot be computed accurately.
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
    /// Bisection iterations used (those of the search below the fixed bracket when it ran).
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

/// The temperature of the weights `exp(x_i)`: `eta` over the scaled advantages (`x_i = a_i / eta`,
/// the bracket `1e-8 .. 1e8`), or, below that bracket, `eta` in the returns' own units.
#[derive(Clone, Copy)]
enum Temperature {
    Scaled(f64),
    Absolute(Absolute),
}

/// `eta = 2^e m` in the returns' units, for `x_i = -(R_max - R_i) / eta`. The power of two is split
/// off so that `(R_max - R_i) 2^-e` is exact (or overflows to a weight of 0, or underflows to a
/// weight of 1) whatever the size of the gaps: an `eta` far below the smallest normal float, or a
/// gap `2^1000` times the smallest one, loses no precision in the exponents.
#[derive(Clone, Copy)]
struct Absolute {
    e: i32,
    m: f64,
}

impl Absolute {
    /// The temperature `eta = exp(ln_eta)`.
    fn at(ln_eta: f64) -> Self {
        let e = libm::floor(ln_eta / core::f64::consts::LN_2);
        Self {
            e: e as i32,
            m: libm::exp(ln_eta - e * core::f64::consts::LN_2),
        }
    }

    /// `x = -gap / eta` for `gap = R_max - R_i >= 0`.
    fn exponent(self, gap: f64) -> f64 {
        -(libm::scalbn(gap, -self.e) / self.m)
    }

    /// `eta` itself (rounded to 0 below the smallest subnormal float).
    fn eta(self) -> f64 {
        libm::scalbn(self.m, self.e)
    }
}

/// The KL of the weights `w_i = exp(x_i)` for the exponents of `t` (weights that underflow to
/// 0 are left out, so that an exponent of `-inf` adds nothing).
fn absolute_kl(gaps: impl Iterator<Item = f64>, n: f64, t: Absolute) -> f64 {
    let mut sw = 0.0;
    let mut swx = 0.0;
    for d in gaps {
        let x = t.exponent(d);
        let w = libm::exp(x);
        if w > 0.0 {
            sw += w;
            swx += w * x;
        }
    }
    let kl = swx / sw - libm::log(sw / n);
    if kl > 0.0 { kl } else { 0.0 }
}

/// The dual's root below the bracket, when the greediest `eta` of the bracket (`1e-8` scaled, whose
/// KL is `kl_greedy <= eps`) falls short of the target, `epsilon` or the largest KL if that is
/// smaller, by more than [`KL_TOLERANCE`]: `Some((eta, KL, iterations))`, else `None` (that greediest
/// `eta` stands).
///
/// The bracket runs in the returns' units from `eta = g e^-7`, with `g` the smallest gap
/// `R_max - R_i > 0`, where every sample below the best has the weight `exp(-e^7) = 0` and the KL is
/// the largest, `ln(S / #best)`, up to the greediest `eta` of the fixed bracket, `1e-8 (R_max -
/// R_min)`. Its width is below 1443 (`ln(1e-8 f64::MAX / 5e-324) + 7`), so bisection takes at most 44
/// steps. When the largest KL is `<= epsilon`, its `eta`, the lower end, is taken.
fn below_bracket(
    gaps: impl Iterator<Item = f64> + Clone,
    n: f64,
    eps: f64,
    range: f64,
    kl_greedy: f64,
) -> Result<Option<(Absolute, f64, u32)>, RepsError> {
    let mut g = f64::INFINITY;
    for d in gaps.clone() {
        if d > 0.0 && d < g {
            g = d;
        }
    }
    let mut lo = libm::log(g) - 7.0;
    let kl_max = absolute_kl(gaps.clone(), n, Absolute::at(lo));
    let target = if kl_max < eps { kl_max } else { eps };
    if kl_greedy >= target * (1.0 - KL_TOLERANCE) {
        return Ok(None);
    }
    if kl_max <= eps {
        return Ok(Some((Absolute::at(lo), kl_max, 0)));
    }
    // Invariant: KL(exp(lo)) > eps >= KL(exp(hi)).
    let mut hi = LN_ETA_MIN + libm::log(range);
    let mut kl_hi = absolute_kl(gaps.clone(), n, Absolute::at(hi));
    if kl_hi > eps {
        // The same eta as the fixed bracket's greediest, whose KL was below eps: only a rounding
        // difference of the two evaluations can put it above; that greediest eta stands.
        return Ok(None);
    }
    let mut it = 0;
    while hi - lo > LN_ETA_TOL {
        if it == MAX_ITERATIONS {
            return Err(RepsError::NotConverged { iterations: it });
        }
        it += 1;
        let mid = 0.5 * (lo + hi);
        let kl_mid = absolute_kl(gaps.clone(), n, Absolute::at(mid));
        if kl_mid > eps {
            lo = mid;
        } else {
            hi = mid;
            kl_hi = kl_mid;
        }
    }
    Ok(Some((Absolute::at(hi), kl_hi, it)))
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
    if epsilon < T::of(MIN_EPSILON) {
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

    let gaps = returns.iter().map(move |r| r_max - r.f64());

    let (temperature, kl, iterations) = if range > 0.0 {
        let (_, _, kl_greedy) = weights_kl(adv.clone(), n, libm::exp(LN_ETA_MIN));
        if kl_greedy <= eps {
            match below_bracket(gaps.clone(), n, eps, range, kl_greedy)? {
                Some((t, kl, it)) => (Temperature::Absolute(t), kl, it),
                None => (Temperature::Scaled(libm::exp(LN_ETA_MIN)), kl_greedy, 0),
            }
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
            (Temperature::Scaled(libm::exp(hi)), kl_hi, it)
        }
    } else {
        (Temperature::Scaled(f64::INFINITY), 0.0, 0)
    };

    // Weighted maximum likelihood, with the weights exp(x_i) / sum_k exp(x_k).
    let x = |(a, d): (f64, f64)| match temperature {
        Temperature::Scaled(eta) => a / eta,
        Temperature::Absolute(t) => t.exponent(d),
    };
    let mut sw = 0.0;
    for ad in adv.clone().zip(gaps.clone()) {
        sw += libm::exp(x(ad));
    }
    let p = |ad: (f64, f64)| T::of(libm::exp(x(ad)) / sw);
    let mut mean = SVector::<T, D>::zeros();
    for (s, ad) in samples.iter().zip(adv.clone().zip(gaps.clone())) {
        mean += s * p(ad);
    }
    let mut cov = SMatrix::<T, D, D>::zeros();
    for (s, ad) in samples.iter().zip(adv.zip(gaps)) {
        let d = s - mean;
        cov += d * d.transpose() * p(ad);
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
        eta: match temperature {
            Temperature::Scaled(eta) if range > 0.0 => T::of(eta * range),
            Temperature::Scaled(_) => T::of(f64::INFINITY),
            Temperature::Absolute(t) => T::of(t.eta()),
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

    /// The input that reproduces a too-small KL bound: 20 samples and returns from seed 0.
    fn seed0() -> ([SVector<f64, 2>; 20], [f64; 20]) {
        let mut rng = Rng::from_seed(0);
        let samples = core::array::from_fn(|_| SVector::from_fn(|_, _| rng.gaussian()));
        let returns = core::array::from_fn(|_| rng.gaussian());
        (samples, returns)
    }

    /// At `epsilon = 1e-16` the update's weights would have a KL of 1.7e-16, above the bound,
    /// while it reports `kl = 0`: bounds below `MIN_EPSILON` are refused; the minimum itself works
    /// and keeps its bound.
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

    /// Mutation testing: a negative or infinite floor and a bad epsilon are refused, each
    /// alone (a mutant joining the checks with `||` accepted a floor of -1).
    /// `MIN_EPSILON` itself is accepted in both scalar types, and the next smaller bound refused: in
    /// f32, 1e-6 rounds to 9.99999997e-7, below the f64 constant.
    #[test]
    fn the_minimum_epsilon_is_accepted_in_f32_and_f64() {
        let (samples, returns) = seed0();
        let step = update(&samples, &returns, MIN_EPSILON, 1e-8).unwrap();
        assert!(step.kl > 0.0 && step.kl <= MIN_EPSILON, "kl {}", step.kl);
        let below = MIN_EPSILON.next_down();
        assert_eq!(
            update(&samples, &returns, below, 1e-8),
            Err(RepsError::EpsilonTooSmall { epsilon: below })
        );

        let samples: [SVector<f32, 2>; 20] = samples.map(|s| s.map(|v| v as f32));
        let returns: [f32; 20] = returns.map(|r| r as f32);
        let min = MIN_EPSILON as f32;
        assert!(f64::from(min) < MIN_EPSILON);
        let step = update(&samples, &returns, min, 1e-6).unwrap();
        assert!(step.kl > 0.0 && step.kl <= min, "kl {}", step.kl);
        assert!(
            f64::from(step.kl) >= f64::from(min) * (1.0 - KL_TOLERANCE),
            "kl {}",
            step.kl
        );
        let below = min.next_down();
        assert_eq!(
            update(&samples, &returns, below, 1e-6),
            Err(RepsError::EpsilonTooSmall {
                epsilon: f64::from(below)
            })
        );
    }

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

    /// Returns of +-1e308 overflow their range; this was reported as a covariance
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

    /// A floor below the rounding step of the covariance's largest entry was lost,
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

    /// FNV-1a over the bit patterns of an update's mean and covariance.
    fn digest<T: Real, const D: usize>(step: &RepsUpdate<T, D>) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for v in step.mean.iter().chain(step.cov.iter()) {
            for b in v.f64().to_bits().to_le_bytes() {
                h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
        h
    }

    /// Inputs whose dual has its root inside the bracket `1e-8 .. 1e8` (scaled units), or whose
    /// greediest `eta` there already reaches the bound or the largest KL: with `(returns, epsilon)`
    /// from seed `k` of [`Rng`], D = 2 samples.
    fn pinned_input(k: usize) -> (std::vec::Vec<SVector<f64, 2>>, std::vec::Vec<f64>, f64) {
        let mut rng = Rng::from_seed(100 + k as u64);
        let n = [20, 60, 5, 20, 20, 6, 20, 60][k];
        let samples = (0..n)
            .map(|_| SVector::from_fn(|_, _| rng.gaussian()))
            .collect();
        let mut returns: std::vec::Vec<f64> = (0..n).map(|_| rng.gaussian()).collect();
        let eps = match k {
            // ordinary returns and bounds, including the smallest and a greedy one
            0 => 0.5,
            1 => {
                returns.iter_mut().for_each(|r| *r *= 1e6);
                0.5
            }
            2 => MIN_EPSILON,
            3 => 2.5,
            // the largest KL, ln 20, is below the bound: the greediest eta is taken
            4 => 3.5,
            // a moderate outlier: the others spread by 1e-6 of the range, the root still inside
            5 => {
                returns = std::vec![0.1, -0.3, 0.5, 1.2, -1e6, 0.0];
                0.5
            }
            // half the returns tied at the best: the largest KL is ln 2 < epsilon
            6 => {
                returns.iter_mut().take(10).for_each(|r| *r = 3.0);
                1.0
            }
            // returns spread by 1e-7 of the range above an outlier, root near the lower end
            _ => {
                returns.iter_mut().for_each(|r| *r *= 1e-7);
                returns[0] = -1.0;
                0.5
            }
        };
        (samples, returns, eps)
    }

    /// Results of inputs whose root lies in the fixed bracket, or whose greediest `eta` there already
    /// reaches the target: `(eta, kl, iterations, digest of mean and covariance)` as bit patterns,
    /// for [`pinned_input`] 0 to 7 (f64, floor 1e-8) and an f32 update. Recorded from the update
    /// whose dual was searched in the fixed bracket alone (commit 3d3e638, before the search below
    /// the bracket existed), by printing these bit patterns; the search below the bracket must not
    /// move any of them.
    #[test]
    fn results_inside_the_fixed_bracket_keep_their_bits() {
        const PINNED: [(u64, u64, u32, u64); 8] = [
            (
                0x3fe98253eea9e3ca,
                0x3fdffffffff31b4c,
                39,
                0x590de157d9f3498f,
            ),
            (
                0x41282ff4bcd95d2f,
                0x3fdfffffffff9674,
                39,
                0x9cbcd68fd5b97d25,
            ),
            (
                0x407e9c2f9e66f906,
                0x3eb0c6f7a0aa9400,
                39,
                0xeb698f91df83cfbf,
            ),
            (
                0x3fc3b90f4e4945be,
                0x4003ffffffffbfee,
                39,
                0xc814ed47e72133b0,
            ),
            (
                0x3e67b7331167c4f7,
                0x4007f7427b73e391,
                0,
                0xae928ec9042062cd,
            ),
            (
                0x3fe6313f0eb964e9,
                0x3fdfffffffff9098,
                39,
                0xb7d7887b7b301b39,
            ),
            (
                0x3e631d564c5a93d7,
                0x3fe62e42fefa39ef,
                0,
                0xe10ec2016fca7e28,
            ),
            (
                0x3e7577f14d94d1dc,
                0x3fdffffffffd4c5a,
                39,
                0xdba6d41b8a9f4ead,
            ),
        ];
        for (k, want) in PINNED.into_iter().enumerate() {
            let (s, r, eps) = pinned_input(k);
            let step = update(&s, &r, eps, 1e-8).unwrap();
            let got = (
                step.eta.to_bits(),
                step.kl.to_bits(),
                step.iterations,
                digest(&step),
            );
            assert_eq!(got, want, "input {k}: eta {:e}, kl {}", step.eta, step.kl);
        }
        let mut rng = Rng::from_seed(200);
        let s: [SVector<f32, 3>; 8] =
            core::array::from_fn(|_| SVector::from_fn(|_, _| rng.gaussian() as f32));
        let r: [f32; 8] = core::array::from_fn(|_| rng.gaussian() as f32);
        let step = update(&s, &r, 0.5, 1e-6).unwrap();
        let got = (
            step.eta.to_bits(),
            step.kl.to_bits(),
            step.iterations,
            digest(&step),
        );
        assert_eq!(got, (0x3f5d5c23, 0x3f000000, 39, 0xc700dea12bf43713));
    }

    /// The dual's root far below the fixed bracket: converged returns next to one failed rollout,
    /// spread by 1.5e-12 and 2e-10 of their range. At the fixed bracket's greediest `eta`, `1e-8`
    /// of the range, the converged samples are still weighted almost uniformly (KL `ln(6/5) = 0.18`
    /// and `ln(20/19) = 0.05`). Reference values from an independent 60-digit evaluation (Python
    /// `decimal` on the exact binary values of the returns, bisection on `ln eta`): `eta = 0.6935115134776`,
    /// mean of the samples `0, 1, ..., 5` 2.541132888323; `eta = 2.753566395896e-10`, mean of
    /// `0, ..., 19` 13.94694710023.
    #[test]
    fn a_root_below_the_fixed_bracket_is_found() {
        let close = |got: f64, want: f64, tol: f64| {
            assert!((got - want).abs() <= tol * want.abs(), "{got} != {want}");
        };
        let returns = [0.1, -0.3, 0.5, 1.2, -1e12, 0.0];
        let samples: [SVector<f64, 1>; 6] = core::array::from_fn(|i| [i as f64].into());
        let step = update(&samples, &returns, 0.5, 1e-8).unwrap();
        assert!(
            step.kl <= 0.5 && step.kl >= 0.5 * (1.0 - KL_TOLERANCE),
            "kl {}",
            step.kl
        );
        close(step.eta, 0.693_511_513_477_6, 1e-9);
        close(step.mean[0], 2.541_132_888_323, 1e-9);

        let returns: [f64; 20] = core::array::from_fn(|i| {
            if i < 19 {
                1.0 + i as f64 * (1e-9 / 18.0)
            } else {
                -5.0
            }
        });
        let samples: [SVector<f64, 1>; 20] = core::array::from_fn(|i| [i as f64].into());
        let step = update(&samples, &returns, 0.5, 1e-8).unwrap();
        assert!(
            step.kl <= 0.5 && step.kl >= 0.5 * (1.0 - KL_TOLERANCE),
            "kl {}",
            step.kl
        );
        close(step.eta, 2.753_566_395_896e-10, 1e-9);
        close(step.mean[0], 13.946_947_100_23, 1e-9);
        assert!(step.iterations <= 44, "{} steps", step.iterations);

        // f32: the same returns rounded to f32 (0.1, 0.5 and 1.2 move by up to 2e-8)
        let returns = [0.1f32, -0.3, 0.5, 1.2, -1e12, 0.0];
        let samples: [SVector<f32, 1>; 6] = core::array::from_fn(|i| [i as f32].into());
        let step = update(&samples, &returns, 0.5, 1e-8).unwrap();
        assert!(
            step.kl <= 0.5 && f64::from(step.kl) >= 0.5 * (1.0 - 1e-6),
            "kl {}",
            step.kl
        );
        close(f64::from(step.mean[0]), 2.541_132_888, 1e-6);
    }

    /// The largest KL, all weight on the best sample(s), below `epsilon`: no root. With returns
    /// spread by 1e-12 of their range it is still reached (6 samples, one best: `ln 6`), and with
    /// 3 of 6 tied at the best `ln 2`; the fixed bracket's greediest `eta` gives 0.18 for both.
    #[test]
    fn an_unreachable_bound_takes_all_weight_on_the_best() {
        let samples: [SVector<f64, 1>; 6] = core::array::from_fn(|i| [i as f64].into());
        let step = update(&samples, &[0.1, -0.3, 0.5, 1.2, -1e12, 0.0], 2.0, 1e-8).unwrap();
        assert!((step.kl - libm::log(6.0)).abs() <= 1e-15, "kl {}", step.kl);
        assert_eq!(step.mean[0], 3.0);
        assert_eq!(step.iterations, 0);
        let tied = [1.2, 1.2 - 1e-12, 1.2, -1e12, 1.2 - 2e-12, 1.2];
        let step = update(&samples, &tied, 1.0, 1e-8).unwrap();
        assert!((step.kl - libm::log(2.0)).abs() <= 1e-15, "kl {}", step.kl);
        assert!(
            (step.mean[0] - 7.0 / 3.0).abs() <= 1e-15,
            "mean {}",
            step.mean[0]
        );
    }

    proptest::proptest! {
        #![proptest_config(crate::testing::seeded(512, 16))]

        /// For finite returns, converged ones spread by 1e-15 to 1 of their size, next to up to two
        /// outliers up to 1e15 below and with up to three ties at the best, the achieved KL is
        /// `<= epsilon` and within [`KL_TOLERANCE`] of its target: `epsilon`, or the largest KL
        /// `ln(S / #best)` when that is smaller. The KL of the weights recomputed from the reported
        /// `eta` is the reported one.
        #[test]
        fn the_bound_is_reached_wherever_the_root_lies(
            seed in proptest::prelude::any::<u64>(),
            n in 2usize..40,
            centre in -1e3f64..1e3,
            log_spread in -15.0f64..0.0,
            outliers in 0usize..3,
            log_drop in 0.0f64..15.0,
            ties in 0usize..4,
            log_eps in -5.9f64..0.6,
        ) {
            let mut rng = Rng::from_seed(seed);
            let size = centre.abs() + 1.0;
            let spread = libm::pow(10.0, log_spread) * size;
            let mut returns: std::vec::Vec<f64> =
                (0..n).map(|_| centre + spread * (2.0 * rng.uniform() - 1.0)).collect();
            for r in returns.iter_mut().take(outliers.min(n - 1)) {
                *r = centre - libm::pow(10.0, log_drop) * size * (1.0 + rng.uniform());
            }
            let best = returns.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            for r in returns.iter_mut().rev().take(ties.min(n - 1)) {
                *r = best;
            }
            let samples: std::vec::Vec<SVector<f64, 1>> = (0..n).map(|i| [i as f64].into()).collect();
            let eps = libm::pow(10.0, log_eps);
            let step = update(&samples, &returns, eps, 1e-8).unwrap();

            let n_best = returns.iter().filter(|r| **r == best).count();
            let kl_max = libm::log(n as f64 / n_best as f64);
            let target = if kl_max < eps { kl_max } else { eps };
            proptest::prop_assert!(step.kl <= eps, "kl {} > eps {eps}", step.kl);
            proptest::prop_assert!(
                step.kl >= target * (1.0 - KL_TOLERANCE),
                "kl {} short of {target} (eps {eps}, largest {kl_max})", step.kl
            );
            proptest::prop_assert!(step.iterations <= 44);

            let w: std::vec::Vec<f64> = returns.iter().map(|r| libm::exp((r - best) / step.eta)).collect();
            let total: f64 = w.iter().sum();
            let kl: f64 = w
                .iter()
                .map(|w| w / total)
                .filter(|p| *p > 0.0)
                .map(|p| p * libm::log(n as f64 * p))
                .sum();
            proptest::prop_assert!(
                (kl - step.kl).abs() <= 1e-9 * (1.0 + kl),
                "recomputed KL {kl} != reported {}", step.kl
            );
        }
    }
}
