//! CMA-ES, the covariance matrix adaptation evolution strategy, as an update of a Gaussian search
//! distribution from evaluated samples: the drop-in for REPS that section III.B of the paper names.
//!
//! The algorithm and its default parameters are those of N. Hansen, *The CMA Evolution Strategy: A
//! Tutorial*, arXiv:1604.00772 (2016), Table 1 and Fig. 6 (weighted recombination with negative
//! weights, cumulative step-size adaptation, rank-one and rank-mu updates). The search distribution
//! is `N(m, sigma^2 C)`; one update from `lambda` samples `x_i` with returns `R_i` (higher is better;
//! rank 0 is the best, ties broken by index) is, with `y_i = (x_i - m) / sigma`:
//!
//! ```text
//! m'    = m + sigma sum_{i <= mu} w_i y_(i)                              (c_m = 1)
//! p_s'  = (1 - c_s) p_s + sqrt(c_s (2 - c_s) mu_eff) C^-1/2 (m' - m) / sigma
//! h_s   = |p_s'|^2 / (1 - (1 - c_s)^(2 (g + 1))) / n < 2 + 4 / (n + 1)
//! p_c'  = (1 - c_c) p_c + h_s sqrt(c_c (2 - c_c) mu_eff) (m' - m) / sigma
//! C'    = (1 + c_1 delta(h_s) - c_1 - c_mu sum_j w_j) C + c_1 p_c' p_c'^T
//!         + c_mu sum_i w°_i y_(i) y_(i)^T,   delta(h_s) = (1 - h_s) c_c (2 - c_c)
//! w°_i  = w_i if w_i >= 0, else w_i n / (|C^-1/2 y_(i)| + 1e-9)^2
//! sigma' = sigma exp(clamp((c_s / d_s) (|p_s'| / E|N(0, I)| - 1), -1, 1))
//! ```
//!
//! `C^-1/2 = B diag(1 / sqrt(d)) B^T` from the eigendecomposition of `C`
//! ([`crate::linalg::symmetric_eigen`]). Four choices follow pycma (Hansen's own implementation)
//! where the tutorial leaves room: `h_s` in its squared form, `E|N(0, I)|` exact
//! (`sqrt 2 Gamma((n + 1) / 2) / Gamma(n / 2)`, not the tutorial's series), the change of
//! `ln sigma` clamped to `±1` per update, and the offset [`NEGATIVE_NORM_OFFSET`] in the negative
//! weights' Mahalanobis norm (without it, one update's `C` differs from pycma's by 2e-10). The parameters ([`CmaParams::new`], Table 1):
//!
//! ```text
//! w'_i  = ln((lambda + 1) / 2) - ln i,   i = 1..lambda;   mu = floor(lambda / 2)
//! c_s   = (mu_eff + 2) / (n + mu_eff + 5)
//! d_s   = 1 + 2 max(0, sqrt((mu_eff - 1) / (n + 1)) - 1) + c_s
//! c_c   = (4 + mu_eff / n) / (n + 4 + 2 mu_eff / n)
//! c_1   = 2 / ((n + 1.3)^2 + mu_eff)
//! c_mu  = min(1 - c_1, 2 (mu_eff - 2 + 1 / mu_eff) / ((n + 2)^2 + mu_eff))
//! w_i   = w'_i / sum|w'+|  (w'_i >= 0),   w'_i min(1 + c_1 / c_mu, 1 + 2 mu_eff- / (mu_eff + 2),
//!                                               (1 - c_1 - c_mu) / (n c_mu)) / sum|w'-|  (w'_i < 0)
//! ```
//!
//! A start from any Gaussian `N(mu, Sigma)` ([`CmaEs::from_gaussian`]) takes the scale as the step
//! size and the shape as the matrix: `sigma^2 = tr(Sigma) / n`, `C = Sigma / sigma^2` (mean
//! eigenvalue 1, as the identity has), paths at zero. This is how a transfer's start (section III.C)
//! becomes a CMA-ES start, the warm start of WS-CMA-ES (Nomura et al., AAAI 2021) without its
//! prior-fitting step. The update needs no sample from its own sampler: it recovers `y_i` from the
//! samples given, so any sampler of `N(m, sigma^2 C)` serves ([`CmaEs::search_covariance`]).
//!
//! Computed in `f64` (learning runs on the host); nothing allocates: the ranks are counted (`O(lambda^2)`
//! comparisons, nothing beside the samples' evaluation), the weights computed from the rank.
//!
//! # Example
//! ```
//! use nalgebra::{SMatrix, SVector};
//! use reprise_core::cmaes::{CmaEs, CmaParams};
//! use reprise_core::{MvNormal, Rng};
//! // minimise |x - (1, 2)|^2 from N(0, I): the return is its negative
//! let f = |x: &SVector<f64, 2>| -(x - SVector::<f64, 2>::new(1.0, 2.0)).norm_squared();
//! let params = CmaParams::new(2, 8)?;
//! let mut es = CmaEs::from_gaussian(SVector::zeros(), &SMatrix::identity())?;
//! for g in 0..60 {
//!     let dist = MvNormal::new(es.mean, &es.search_covariance()).unwrap();
//!     let mut rng = Rng::with_stream(1, g);
//!     let xs: [SVector<f64, 2>; 8] = core::array::from_fn(|_| dist.sample(&mut rng));
//!     let rs: [f64; 8] = core::array::from_fn(|i| f(&xs[i]));
//!     es.update(&xs, &rs, &params)?;
//! }
//! assert!(f(&es.mean) > -1e-8);
//! # Ok::<(), reprise_core::cmaes::CmaError>(())
//! ```

use crate::linalg::{all_finite, symmetric_eigen};
use nalgebra::{SMatrix, SVector};

/// Added to `|C^-1/2 y|` before it divides a negative weight, as pycma does (`sampler.py`,
/// `GaussFullSampler.update`): a sample at the mean gets a large, finite weight, not infinity.
pub const NEGATIVE_NORM_OFFSET: f64 = 1e-9;

/// Why a CMA-ES step was refused; the state is unchanged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CmaError {
    /// A population of fewer than two samples (nothing to rank).
    TooFewSamples {
        /// The population size given.
        lambda: usize,
    },
    /// The dimension is 0.
    NoDimension,
    /// The number of samples differs from the parameters' population or from the returns.
    LengthMismatch {
        /// Samples given.
        samples: usize,
        /// Returns given.
        returns: usize,
        /// The population the parameters were computed for.
        lambda: usize,
    },
    /// A sample or return is NaN or infinite.
    NonFinite {
        /// Its index.
        index: usize,
    },
    /// The start's or the state's covariance is not symmetric positive definite, its step size not
    /// finite and positive, or a state vector not finite.
    InvalidState,
    /// The update produced a non-finite or indefinite distribution.
    Diverged,
}

impl core::fmt::Display for CmaError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::TooFewSamples { lambda } => {
                write!(
                    f,
                    "CMA-ES needs at least 2 samples per update, got {lambda}"
                )
            }
            Self::NoDimension => write!(f, "CMA-ES needs at least one parameter"),
            Self::LengthMismatch {
                samples,
                returns,
                lambda,
            } => write!(
                f,
                "{samples} samples and {returns} returns for a CMA-ES population of {lambda}"
            ),
            Self::NonFinite { index } => {
                write!(f, "sample or return {index} is not finite")
            }
            Self::InvalidState => write!(
                f,
                "CMA-ES state: the matrix is not symmetric positive definite, or the step size or a \
                 path is not finite and positive"
            ),
            Self::Diverged => write!(
                f,
                "the CMA-ES update is not finite or not positive definite"
            ),
        }
    }
}

impl core::error::Error for CmaError {}

/// The strategy parameters of one population size in one dimension (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CmaParams {
    /// Dimension `n`.
    pub n: usize,
    /// Population size `lambda`.
    pub lambda: usize,
    /// Parents `mu` (the samples with positive weights).
    pub mu: usize,
    /// Variance effective selection mass of the positive weights.
    pub mu_eff: f64,
    /// Factor from the raw weights `w'_i >= 0` to the weights (`1 / sum|w'+|`).
    pub positive_scale: f64,
    /// Factor from the raw weights `w'_i < 0` to the weights.
    pub negative_scale: f64,
    /// Cumulation constant of the step-size path.
    pub c_s: f64,
    /// Damping of the step-size change.
    pub d_s: f64,
    /// Cumulation constant of the rank-one path.
    pub c_c: f64,
    /// Learning rate of the rank-one update.
    pub c_1: f64,
    /// Learning rate of the rank-mu update.
    pub c_mu: f64,
    /// `E|N(0, I)|` in `n` dimensions.
    pub chi_n: f64,
}

/// The population the tutorial recommends: `4 + floor(3 ln n)`.
pub fn default_population(n: usize) -> usize {
    4 + libm::floor(3.0 * libm::log(n.max(1) as f64)) as usize
}

/// `E|N(0, I)|` in `n` dimensions, `sqrt 2 Gamma((n + 1) / 2) / Gamma(n / 2)`.
pub fn expected_norm(n: usize) -> f64 {
    let n = n as f64;
    libm::sqrt(2.0) * libm::exp(libm::lgamma(0.5 * (n + 1.0)) - libm::lgamma(0.5 * n))
}

/// The raw weight of rank `r` (0-based): `ln((lambda + 1) / 2) - ln(r + 1)`.
fn raw_weight(lambda: usize, r: usize) -> f64 {
    libm::log((lambda as f64 + 1.0) / 2.0) - libm::log(r as f64 + 1.0)
}

impl CmaParams {
    /// The tutorial's default parameters for `n` parameters and `lambda` samples per update.
    ///
    /// # Errors
    /// [`CmaError::NoDimension`] for `n = 0`, [`CmaError::TooFewSamples`] for `lambda < 2`.
    pub fn new(n: usize, lambda: usize) -> Result<Self, CmaError> {
        if n == 0 {
            return Err(CmaError::NoDimension);
        }
        if lambda < 2 {
            return Err(CmaError::TooFewSamples { lambda });
        }
        let nf = n as f64;
        let (mut sp, mut sp2, mut sn, mut sn2) = (0.0, 0.0, 0.0, 0.0);
        let mut mu = 0;
        for r in 0..lambda {
            let w = raw_weight(lambda, r);
            if w > 0.0 {
                sp += w;
                sp2 += w * w;
                mu += 1;
            } else if w < 0.0 {
                sn -= w;
                sn2 += w * w;
            }
        }
        let mu_eff = sp * sp / sp2;
        let c_s = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_s = 1.0 + 2.0 * f64::max(0.0, libm::sqrt((mu_eff - 1.0) / (nf + 1.0)) - 1.0) + c_s;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let c_1 = 2.0 / ((nf + 1.3) * (nf + 1.3) + mu_eff);
        let c_mu = f64::min(
            1.0 - c_1,
            2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0) * (nf + 2.0) + mu_eff),
        );
        let negative_scale = if sn > 0.0 {
            let mu_eff_minus = sn * sn / sn2;
            let mut alpha = 1.0 + 2.0 * mu_eff_minus / (mu_eff + 2.0);
            if c_mu > 0.0 {
                alpha = alpha
                    .min(1.0 + c_1 / c_mu)
                    .min((1.0 - c_1 - c_mu) / (nf * c_mu));
            }
            alpha / sn
        } else {
            0.0
        };
        Ok(Self {
            n,
            lambda,
            mu,
            mu_eff,
            positive_scale: 1.0 / sp,
            negative_scale,
            c_s,
            d_s,
            c_c,
            c_1,
            c_mu,
            chi_n: expected_norm(n),
        })
    }

    /// The recombination weight of rank `r` (0 = best).
    pub fn weight(&self, r: usize) -> f64 {
        let w = raw_weight(self.lambda, r);
        if w >= 0.0 {
            w * self.positive_scale
        } else {
            w * self.negative_scale
        }
    }

    /// `sum_j w_j` over the whole population (the negative weights included).
    pub fn weight_sum(&self) -> f64 {
        (0..self.lambda).map(|r| self.weight(r)).sum()
    }
}

/// What one update did, for the run's record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CmaStep {
    /// The rank-one update was on (`h_s = 1`), not stalled by a long step-size path.
    pub h_sigma: bool,
    /// The new step size.
    pub sigma: f64,
    /// The largest eigenvalue of the new `C` divided by its smallest (the condition number).
    pub condition: f64,
}

/// The CMA-ES state: the search distribution `N(mean, sigma^2 C)`, the two evolution paths and the
/// number of updates done.
#[derive(Debug, Clone, PartialEq)]
pub struct CmaEs<const D: usize> {
    /// The mean `m`.
    pub mean: SVector<f64, D>,
    /// The step size `sigma`.
    pub sigma: f64,
    /// The covariance matrix `C` (symmetric positive definite).
    pub c: SMatrix<f64, D, D>,
    /// The step-size path `p_s`.
    pub p_s: SVector<f64, D>,
    /// The rank-one path `p_c`.
    pub p_c: SVector<f64, D>,
    /// Updates done, `g`.
    pub generation: u64,
}

impl<const D: usize> CmaEs<D> {
    /// A start from `N(mean, cov)`: `sigma^2 = tr(cov) / D`, `C = cov / sigma^2`, paths at zero.
    ///
    /// # Errors
    /// [`CmaError::NoDimension`] for `D = 0`; [`CmaError::InvalidState`] when `cov` is not symmetric
    /// positive definite or `mean` not finite.
    pub fn from_gaussian(
        mean: SVector<f64, D>,
        cov: &SMatrix<f64, D, D>,
    ) -> Result<Self, CmaError> {
        if D == 0 {
            return Err(CmaError::NoDimension);
        }
        let sigma = libm::sqrt(cov.trace() / D as f64);
        let state = Self {
            mean,
            sigma,
            c: cov / (sigma * sigma),
            p_s: SVector::zeros(),
            p_c: SVector::zeros(),
            generation: 0,
        };
        state.validate()?;
        Ok(state)
    }

    /// Check a state read from elsewhere (a checkpoint): finite vectors, a finite positive step
    /// size, a symmetric positive-definite `C`.
    ///
    /// # Errors
    /// [`CmaError::InvalidState`].
    pub fn validate(&self) -> Result<(), CmaError> {
        let ok = all_finite(&self.mean)
            && all_finite(&self.p_s)
            && all_finite(&self.p_c)
            && self.sigma.is_finite()
            && self.sigma > 0.0
            && crate::linalg::is_spd(&self.c)
            && crate::linalg::is_spd(&self.search_covariance());
        if ok {
            Ok(())
        } else {
            Err(CmaError::InvalidState)
        }
    }

    /// The search covariance `sigma^2 C` the next samples are drawn with.
    pub fn search_covariance(&self) -> SMatrix<f64, D, D> {
        self.c * (self.sigma * self.sigma)
    }

    /// One CMA-ES update from `samples` of `N(mean, sigma^2 C)` and their `returns` (see the module
    /// docs). The state changes only on success.
    ///
    /// # Errors
    /// [`CmaError`]: a population that is not the parameters' (or of another dimension), a
    /// non-finite sample or return (naming its index), an invalid state, or a diverged update.
    pub fn update(
        &mut self,
        samples: &[SVector<f64, D>],
        returns: &[f64],
        params: &CmaParams,
    ) -> Result<CmaStep, CmaError> {
        let lambda = params.lambda;
        if samples.len() != lambda || returns.len() != lambda || params.n != D {
            return Err(CmaError::LengthMismatch {
                samples: samples.len(),
                returns: returns.len(),
                lambda,
            });
        }
        for i in 0..lambda {
            if !returns[i].is_finite() || !all_finite(&samples[i]) {
                return Err(CmaError::NonFinite { index: i });
            }
        }
        self.validate()?;
        let (eig, basis) = symmetric_eigen(&self.c).ok_or(CmaError::InvalidState)?;
        if !eig.iter().all(|&d| d > 0.0) {
            return Err(CmaError::InvalidState);
        }
        // C^-1/2 = B diag(1 / sqrt(d)) B^T
        let inv_sqrt = SVector::<f64, D>::from_fn(|i, _| 1.0 / libm::sqrt(eig[i]));
        let c_inv_sqrt = basis * SMatrix::<f64, D, D>::from_diagonal(&inv_sqrt) * basis.transpose();
        let rank = |i: usize| {
            (0..lambda)
                .filter(|&j| returns[j] > returns[i] || (returns[j] == returns[i] && j < i))
                .count()
        };
        let sigma = self.sigma;
        let mut step = SVector::<f64, D>::zeros();
        for i in 0..lambda {
            let r = rank(i);
            if r < params.mu {
                step += (samples[i] - self.mean) * params.weight(r);
            }
        }
        let mean = self.mean + step;
        let n = D as f64;
        let y_mean = step / sigma;
        let c_s = params.c_s;
        let p_s = self.p_s * (1.0 - c_s)
            + c_inv_sqrt * y_mean * libm::sqrt(c_s * (2.0 - c_s) * params.mu_eff);
        let g = self.generation.saturating_add(1);
        let decay = 1.0 - libm::pow(1.0 - c_s, 2.0 * g as f64);
        let h_sigma = p_s.norm_squared() / decay / n < 2.0 + 4.0 / (n + 1.0);
        let c_c = params.c_c;
        let mut p_c = self.p_c * (1.0 - c_c);
        if h_sigma {
            p_c += y_mean * libm::sqrt(c_c * (2.0 - c_c) * params.mu_eff);
        }
        let c_1a = params.c_1 * (1.0 - if h_sigma { 0.0 } else { c_c * (2.0 - c_c) });
        let mut c = self.c * (1.0 - c_1a - params.c_mu * params.weight_sum());
        c += p_c * p_c.transpose() * params.c_1;
        for i in 0..lambda {
            let r = rank(i);
            let mut w = params.weight(r);
            if w == 0.0 {
                continue;
            }
            let y = (samples[i] - self.mean) / sigma;
            if w < 0.0 {
                let norm = (c_inv_sqrt * y).norm() + NEGATIVE_NORM_OFFSET;
                w *= n / (norm * norm);
            }
            c += y * y.transpose() * (params.c_mu * w);
        }
        // exact symmetry (the sum of symmetric terms can differ in its last bits)
        for i in 0..D {
            for j in (i + 1)..D {
                let s = 0.5 * (c[(i, j)] + c[(j, i)]);
                c[(i, j)] = s;
                c[(j, i)] = s;
            }
        }
        let log_change = ((c_s / params.d_s) * (p_s.norm() / params.chi_n - 1.0)).clamp(-1.0, 1.0);
        let new = Self {
            mean,
            sigma: sigma * libm::exp(log_change),
            c,
            p_s,
            p_c,
            generation: g,
        };
        if new.validate().is_err() {
            return Err(CmaError::Diverged);
        }
        let (eig, _) = symmetric_eigen(&new.c).ok_or(CmaError::Diverged)?;
        let (lo, hi) = eig.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &d| {
            (lo.min(d), hi.max(d))
        });
        *self = new;
        Ok(CmaStep {
            h_sigma,
            sigma: self.sigma,
            condition: hi / lo,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{MvNormal, Rng};
    use proptest::prelude::*;

    /// Hand-computed for n = 2, lambda = 6 (the tutorial's formulas): raw weights ln 3.5 - ln i,
    /// mu = 3, mu_eff = (sum w')^2 / sum w'^2.
    #[test]
    fn default_parameters_by_hand() {
        let p = CmaParams::new(2, 6).unwrap();
        let w: [f64; 6] = core::array::from_fn(|i| libm::log(3.5) - libm::log(i as f64 + 1.0));
        assert_eq!(p.mu, 3);
        let sp = w[0] + w[1] + w[2];
        let mu_eff = sp * sp / (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
        assert!((p.mu_eff - mu_eff).abs() < 1e-15);
        assert!((p.mu_eff - 2.0286).abs() < 1e-4);
        assert!((p.c_s - (mu_eff + 2.0) / (mu_eff + 7.0)).abs() < 1e-15);
        assert!((p.c_1 - 2.0 / (3.3 * 3.3 + mu_eff)).abs() < 1e-15);
        assert!((p.chi_n - libm::sqrt(core::f64::consts::PI / 2.0)).abs() < 1e-15);
        assert!((expected_norm(1) - libm::sqrt(2.0 / core::f64::consts::PI)).abs() < 1e-15);
        // positive weights sum to 1; the negative ones to minus the smallest alpha
        let pos: f64 = (0..3).map(|r| p.weight(r)).sum();
        assert!((pos - 1.0).abs() < 1e-15);
        let neg: f64 = (3..6).map(|r| p.weight(r)).sum();
        let sn = -(w[3] + w[4] + w[5]);
        let mu_eff_minus = sn * sn / (w[3] * w[3] + w[4] * w[4] + w[5] * w[5]);
        let alpha = (1.0 + p.c_1 / p.c_mu)
            .min(1.0 + 2.0 * mu_eff_minus / (mu_eff + 2.0))
            .min((1.0 - p.c_1 - p.c_mu) / (2.0 * p.c_mu));
        assert!((neg + alpha).abs() < 1e-14, "{neg} {alpha}");
        assert_eq!(default_population(10), 10);
        assert_eq!(default_population(18), 12);
    }

    #[test]
    fn refuses_bad_input_and_keeps_its_state() {
        let p = CmaParams::new(2, 4).unwrap();
        let mut es = CmaEs::<2>::from_gaussian(SVector::zeros(), &SMatrix::identity()).unwrap();
        let before = es.clone();
        let xs = [SVector::<f64, 2>::zeros(); 4];
        assert_eq!(
            es.update(&xs[..3], &[0.0; 3], &p),
            Err(CmaError::LengthMismatch {
                samples: 3,
                returns: 3,
                lambda: 4
            })
        );
        assert_eq!(
            es.update(&xs, &[0.0, 1.0, f64::NAN, 0.0], &p),
            Err(CmaError::NonFinite { index: 2 })
        );
        assert_eq!(es, before);
        assert_eq!(
            CmaParams::new(2, 1),
            Err(CmaError::TooFewSamples { lambda: 1 })
        );
        assert_eq!(CmaParams::new(0, 4), Err(CmaError::NoDimension));
        let not_spd = SMatrix::<f64, 2, 2>::new(1.0, 2.0, 2.0, 1.0);
        assert_eq!(
            CmaEs::from_gaussian(SVector::zeros(), &not_spd),
            Err(CmaError::InvalidState)
        );
    }

    /// The start keeps the distribution: `sigma^2 C` is the given covariance.
    #[test]
    fn a_gaussian_start_keeps_the_distribution() {
        let cov = SMatrix::<f64, 2, 2>::new(4.0, 1.0, 1.0, 0.5);
        let es = CmaEs::from_gaussian(SVector::<f64, 2>::new(1.0, -1.0), &cov).unwrap();
        assert!((es.sigma * es.sigma - 2.25).abs() < 1e-15);
        assert!((es.search_covariance() - cov).abs().max() < 1e-15);
        assert!((es.c.trace() - 2.0).abs() < 1e-15);
    }

    fn run<const D: usize>(
        f: impl Fn(&SVector<f64, D>) -> f64,
        start: f64,
        sigma: f64,
        lambda: usize,
        seed: u64,
        max_updates: u64,
        target: f64,
    ) -> Option<u64> {
        let p = CmaParams::new(D, lambda).unwrap();
        let cov = SMatrix::<f64, D, D>::identity() * (sigma * sigma);
        let mut es = CmaEs::from_gaussian(SVector::repeat(start), &cov).unwrap();
        let mut xs = [SVector::<f64, D>::zeros(); 64];
        let mut rs = [0.0; 64];
        for g in 0..max_updates {
            let dist = MvNormal::new(es.mean, &es.search_covariance()).unwrap();
            let mut rng = Rng::with_stream(seed, g);
            for i in 0..lambda {
                xs[i] = dist.sample(&mut rng);
                rs[i] = f(&xs[i]);
                if rs[i] >= target {
                    return Some(g * lambda as u64 + i as u64 + 1);
                }
            }
            es.update(&xs[..lambda], &rs[..lambda], &p).unwrap();
        }
        None
    }

    /// The standard functions the tutorial's figures show: the sphere in 8 dimensions reaches 1e-8
    /// in about 1,000-1,500 evaluations with the default population (Hansen's Fig. 7 and pycma on the
    /// same function: about 1,200), and the ellipsoid of condition 1e6 and Rosenbrock are solved.
    #[test]
    fn solves_the_standard_functions() {
        let sphere = |x: &SVector<f64, 8>| -x.norm_squared();
        let evals = run(sphere, 1.0, 0.5, 10, 1, 1000, -1e-8).unwrap();
        assert!((700..=2000).contains(&evals), "{evals}");
        let elli = |x: &SVector<f64, 8>| {
            -(0..8)
                .map(|i| libm::pow(1e6, i as f64 / 7.0) * x[i] * x[i])
                .sum::<f64>()
        };
        assert!(run(elli, 1.0, 0.5, 10, 2, 2000, -1e-8).is_some());
        let rosen = |x: &SVector<f64, 8>| {
            -(0..7)
                .map(|i| {
                    let a = x[i + 1] - x[i] * x[i];
                    let b = 1.0 - x[i];
                    100.0 * a * a + b * b
                })
                .sum::<f64>()
        };
        assert!(run(rosen, 0.0, 0.5, 10, 3, 3000, -1e-8).is_some());
    }

    proptest! {
        #![proptest_config(crate::testing::seeded(48, 0xc3a))]
        /// Invariance: CMA-ES uses only the ranks, so a strictly increasing transform of the
        /// returns gives the same update bit for bit; and the update stays a valid distribution.
        #[test]
        fn the_update_depends_only_on_the_ranks(seed in 0u64..1000, lambda in 2usize..16) {
            let p = CmaParams::new(3, lambda).unwrap();
            let cov = SMatrix::<f64, 3, 3>::new(1.0, 0.3, 0.0, 0.3, 2.0, -0.4, 0.0, -0.4, 0.5);
            let mut a = CmaEs::from_gaussian(SVector::<f64, 3>::new(0.5, -1.0, 2.0), &cov).unwrap();
            let mut b = a.clone();
            let dist = MvNormal::new(a.mean, &a.search_covariance()).unwrap();
            let mut rng = Rng::from_seed(seed);
            let xs: [SVector<f64, 3>; 16] = core::array::from_fn(|_| dist.sample(&mut rng));
            let rs: [f64; 16] = core::array::from_fn(|i| -xs[i].norm_squared());
            let ts: [f64; 16] = core::array::from_fn(|i| libm::exp(rs[i]) * 3.0 - 7.0);
            a.update(&xs[..lambda], &rs[..lambda], &p).unwrap();
            b.update(&xs[..lambda], &ts[..lambda], &p).unwrap();
            prop_assert_eq!(&a, &b);
            prop_assert!(a.validate().is_ok());
            prop_assert_eq!(a.generation, 1);
        }
    }
}
