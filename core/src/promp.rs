//! Probabilistic Movement Primitives (Paraschos et al. 2013; section III.A of the paper).
//!
//! A ProMP over `J` joints with `B` basis functions per joint keeps a Gaussian over the `D = J B`
//! stacked weights, `w ~ N(mu_w, Sigma_w)`, laid out joint-major: `w[j B + b]` weights basis `b` of
//! joint `j`. The feature matrix at phase `z` is block-diagonal, `Phi_z = blockdiag(psi(z), …, psi(z))`
//! (`D x J`), so that
//!
//! ```text
//! tau_z = Phi_z^T w                                           (joint positions)
//! p(tau_z; theta) = N(tau_z | Phi_z^T mu_w, Phi_z^T Sigma_w Phi_z + Sigma_y),   Sigma_y = sigma_y^2 I
//! ```
//!
//! and the joint velocities are `dPhi_z^T w` with the basis' time derivatives.
//!
//! **Fitting one demonstration** (`N` samples at phases `z_n = n / (N - 1)`) is ridge regression, per
//! joint `j`: `w_j = (Psi^T Psi + lambda I)^-1 Psi^T y_j` with `Psi` the `N x B` basis matrix and the
//! regulariser `lambda` ([`DEFAULT_RIDGE`] = 1e-6 unless given).
//!
//! **Fitting M demonstrations.** The weight mean is the sample mean `mu_w = (1/M) sum_m w_m`; with the
//! scatter `S = sum_m (w_m - mu_w)(w_m - mu_w)^T` the covariance comes from a [`CovarianceEstimator`]:
//!
//! - [`CovarianceEstimator::MaximumLikelihood`]: `Sigma_w = S / M + floor I` (the paper's choice). With
//!   fewer demonstrations than weights (`M <= D`) `S / M` has rank `M - 1 < D`: the floor
//!   ([`DEFAULT_FLOOR`]) keeps it positive definite, but every direction the demonstrations did not
//!   happen to vary gets only the floor's variance.
//! - [`CovarianceEstimator::InverseWishart`]: the posterior mean of `Sigma_w` under a conjugate
//!   Normal-inverse-Wishart prior (Gelman et al., *Bayesian Data Analysis*, 3rd ed., section 3.6; used
//!   for ProMPs from few demonstrations by Gomez-Gonzalez et al., *Adaptation and Robust Learning of
//!   Probabilistic Movement Primitives*, IEEE T-RO 2020). With a non-informative prior on the mean
//!   (`kappa_0 -> 0`, so `mu_w` stays the sample mean) and `Sigma_w ~ IW(nu Sigma_0, nu + D + 1)`,
//!   whose mean is the prior covariance `Sigma_0 = sigma_0^2 I`, the posterior is
//!   `IW(nu Sigma_0 + S, nu + D + 1 + M)` with mean
//!
//!   ```text
//!   Sigma_w = (nu sigma_0^2 I + S) / (nu + M)
//!   ```
//!
//!   a convex combination of the maximum-likelihood `S / M` (weight `M / (nu + M)`) and the prior
//!   (weight `nu / (nu + M)`): the same form as linear shrinkage towards a scaled identity (Ledoit and
//!   Wolf 2004), with the intensity set by `nu`, the prior's strength in demonstrations. It is
//!   symmetric positive definite for every `M >= 1` (for `M = 1`, where `S = 0`, it is
//!   `nu / (nu + 1) sigma_0^2 I`, the prior's covariance shrunk by `nu / (nu + 1)`) and tends to the
//!   maximum-likelihood estimate as `nu -> 0`. It keeps the demonstrations' directions, and every
//!   direction `v` they did not vary (`v^T S v = 0`; at least `D - M + 1` independent ones) gets the
//!   variance `nu sigma_0^2 / (nu + M)`, the prior's share, not the prior's `sigma_0^2`. The
//!   hyperparameters `nu` (`prior_weight`) and `sigma_0^2` (`prior_variance`, rad²) travel with the
//!   skill (the host's skill files record them).
//!
//! The maximum-likelihood estimate is then symmetrised and floored by
//! [`crate::linalg::symmetrise_with_floor`]. The inverse-Wishart one needs no floor; only if the prior's
//! share is lost in the rounding of a scatter far larger than it does it get a floor relative to that
//! rounding, [`crate::linalg::FLOOR_ULPS`] rounding steps (`epsilon` of the scalar type) of the
//! estimate's largest diagonal entry.
//!
//! **Conditioning on a via-point** `y*` at phase `z` with variance `Sigma*` (Paraschos et al. 2013,
//! eq. 5):
//!
//! ```text
//! K = Sigma_w Phi_z (Sigma* + Phi_z^T Sigma_w Phi_z)^-1
//! mu_w'    = mu_w + K (y* - Phi_z^T mu_w)
//! Sigma_w' = Sigma_w - K Phi_z^T Sigma_w          (then symmetrised, plus the floor)
//! ```
//!
//! # Example
//! ```
//! use nalgebra::{SMatrix, SVector};
//! use reprise_core::{Basis, ProMp};
//! let basis = Basis::<f64, 6>::with_default_width(5.0).unwrap();
//! let mean = SVector::<f64, 12>::from_element(0.5);
//! let promp = ProMp::<f64, 2, 6, 12>::new(basis, mean, SMatrix::identity(), 1e-4).unwrap();
//! let state = promp.mean_at(0.25);
//! assert!((state.position[0] - 0.5).abs() < 1e-12); // weights all 0.5 and sum(psi) = 1
//! ```

use crate::linalg::{all_finite, cholesky, cholesky_solve, is_spd, symmetrise_with_floor};
use crate::{Basis, MvNormal, Real};
use nalgebra::{SMatrix, SVector};

/// Default ridge regulariser `lambda` for fitting one demonstration.
pub const DEFAULT_RIDGE: f64 = 1e-6;
/// Default covariance floor of the maximum-likelihood estimator.
pub const DEFAULT_FLOOR: f64 = 1e-6;

/// How the weight covariance `Sigma_w` is estimated from the weights of `M` demonstrations (see the
/// module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CovarianceEstimator<T> {
    /// `S / M + floor I`.
    MaximumLikelihood {
        /// Added to the diagonal (finite, `>= 0`).
        floor: T,
    },
    /// The Normal-inverse-Wishart posterior mean `(nu sigma_0^2 I + S) / (nu + M)`.
    InverseWishart {
        /// `nu`: the prior's strength in demonstrations (finite, `> 0`).
        prior_weight: T,
        /// `sigma_0^2`: the prior's variance of every weight (rad², finite, `> 0`).
        prior_variance: T,
    },
}

impl<T: Real> CovarianceEstimator<T> {
    /// Maximum likelihood with the [`DEFAULT_FLOOR`].
    pub fn maximum_likelihood() -> Self {
        Self::MaximumLikelihood {
            floor: T::of(DEFAULT_FLOOR),
        }
    }

    /// `Err(BadParameter)` unless the hyperparameters are finite and in range.
    ///
    /// # Errors
    /// [`PrompError::BadParameter`].
    pub fn validate(&self) -> Result<(), PrompError> {
        let ok = match *self {
            Self::MaximumLikelihood { floor } => floor.finite() && floor >= T::zero(),
            Self::InverseWishart {
                prior_weight,
                prior_variance,
            } => {
                prior_weight.finite()
                    && prior_weight > T::zero()
                    && prior_variance.finite()
                    && prior_variance > T::zero()
            }
        };
        if ok {
            Ok(())
        } else {
            Err(PrompError::BadParameter)
        }
    }

    /// `Sigma_w` from the scatter `S` of `m >= 1` weight vectors, symmetrised and floored.
    ///
    /// # Errors
    /// [`PrompError::BadParameter`] for bad hyperparameters, [`PrompError::NonFinite`] when the
    /// estimate overflows, [`PrompError::NotPositiveDefinite`] when it does not factorise (only
    /// possible for maximum likelihood with a zero floor).
    pub fn estimate<const D: usize>(
        &self,
        scatter: &SMatrix<T, D, D>,
        m: usize,
    ) -> Result<SMatrix<T, D, D>, PrompError> {
        self.validate()?;
        let m = T::of(m as f64);
        let mut cov = match *self {
            Self::MaximumLikelihood { floor } => {
                let mut c = scatter / m;
                symmetrise_with_floor(&mut c, floor);
                c
            }
            Self::InverseWishart {
                prior_weight,
                prior_variance,
            } => {
                let n = prior_weight + m;
                let mut c = scatter / n;
                let prior = prior_weight * prior_variance / n;
                for i in 0..D {
                    c[(i, i)] += prior;
                }
                c
            }
        };
        if !all_finite(&cov) {
            return Err(PrompError::NonFinite);
        }
        if let (Self::InverseWishart { .. }, false) = (self, is_spd(&cov)) {
            // Positive definite in exact arithmetic; only a prior share below the rounding of the
            // scatter's largest entries can break the factorisation: then add the floor relative to
            // that rounding, `FLOOR_ULPS` rounding steps of the largest diagonal entry
            // (`linalg::effective_floor` raises the positive floor given, `1 / T::MAX`, to that;
            // the given floor itself is only left where the relative one underflows, on a diagonal
            // below 3e-294 in f64 and 3e-33 in f32, and keeps it positive there).
            let tiny = T::max_value().map_or(T::zero(), |max| T::one() / max);
            symmetrise_with_floor(&mut cov, tiny);
        }
        if !is_spd(&cov) {
            return Err(PrompError::NotPositiveDefinite);
        }
        Ok(cov)
    }
}

/// Why a ProMP operation failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PrompError {
    /// A weight, covariance entry or input value is NaN or infinite.
    NonFinite,
    /// The covariance is not symmetric positive definite (its Cholesky factorisation failed).
    NotPositiveDefinite,
    /// A demonstration has fewer than two samples.
    TooFewSamples,
    /// No demonstrations were given.
    NoDemonstrations,
    /// The observation variance or regulariser is negative or not finite.
    BadParameter,
}

impl core::fmt::Display for PrompError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NonFinite => write!(f, "non-finite value in ProMP input"),
            Self::NotPositiveDefinite => write!(f, "covariance is not symmetric positive definite"),
            Self::TooFewSamples => write!(f, "a demonstration needs at least two samples"),
            Self::NoDemonstrations => write!(f, "no demonstrations given"),
            Self::BadParameter => {
                write!(f, "variance or regulariser must be finite and non-negative")
            }
        }
    }
}

impl core::error::Error for PrompError {}

/// Joint positions (rad) and velocities (rad/s) at one phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointState<T, const J: usize> {
    /// Joint positions.
    pub position: SVector<T, J>,
    /// Joint velocities (per second).
    pub velocity: SVector<T, J>,
}

/// Positions and velocities of the trajectory with weights `w` at phase `z`: `Phi_z^T w`, `dPhi_z^T w`.
pub fn evaluate<T: Real, const J: usize, const B: usize, const D: usize>(
    basis: &Basis<T, B>,
    w: &SVector<T, D>,
    z: T,
) -> JointState<T, J> {
    const { assert!(D == J * B, "D must equal J * B") };
    let (psi, dpsi) = basis.eval(z);
    let mut position = SVector::<T, J>::zeros();
    let mut velocity = SVector::<T, J>::zeros();
    for j in 0..J {
        let (mut p, mut v) = (T::zero(), T::zero());
        for b in 0..B {
            p += psi[b] * w[j * B + b];
            v += dpsi[b] * w[j * B + b];
        }
        position[j] = p;
        velocity[j] = v;
    }
    JointState { position, velocity }
}

/// The block-diagonal feature matrix `Phi_z` (`D x J`) at phase `z`.
pub fn features<T: Real, const J: usize, const B: usize, const D: usize>(
    basis: &Basis<T, B>,
    z: T,
) -> SMatrix<T, D, J> {
    const { assert!(D == J * B, "D must equal J * B") };
    let (psi, _) = basis.eval(z);
    let mut phi = SMatrix::<T, D, J>::zeros();
    for j in 0..J {
        for b in 0..B {
            phi[(j * B + b, j)] = psi[b];
        }
    }
    phi
}

/// Ridge-regression weights (`D = J B`) of one demonstration sampled at evenly spaced phases
/// `z_n = n / (N - 1)`, see the module docs.
///
/// # Errors
/// [`PrompError::TooFewSamples`] for fewer than two samples, [`PrompError::NonFinite`] for a non-finite
/// sample, [`PrompError::BadParameter`] for a negative or non-finite `ridge`.
pub fn fit_weights<T: Real, const J: usize, const B: usize, const D: usize>(
    basis: &Basis<T, B>,
    demo: &[SVector<T, J>],
    ridge: T,
) -> Result<SVector<T, D>, PrompError> {
    const { assert!(D == J * B, "D must equal J * B") };
    if demo.len() < 2 {
        return Err(PrompError::TooFewSamples);
    }
    if !(ridge.finite() && ridge >= T::zero()) {
        return Err(PrompError::BadParameter);
    }
    let last = T::of((demo.len() - 1) as f64);
    let mut gram = SMatrix::<T, B, B>::zeros();
    let mut rhs = SMatrix::<T, B, J>::zeros();
    for (n, y) in demo.iter().enumerate() {
        if !all_finite(y) {
            return Err(PrompError::NonFinite);
        }
        let (psi, _) = basis.eval(T::of(n as f64) / last);
        for a in 0..B {
            for b in 0..B {
                gram[(a, b)] += psi[a] * psi[b];
            }
            for j in 0..J {
                rhs[(a, j)] += psi[a] * y[j];
            }
        }
    }
    for a in 0..B {
        gram[(a, a)] += ridge;
    }
    let l = cholesky(&gram).ok_or(PrompError::NotPositiveDefinite)?;
    let sol = cholesky_solve(&l, &rhs);
    let mut w = SVector::<T, D>::zeros();
    for j in 0..J {
        for b in 0..B {
            w[j * B + b] = sol[(b, j)];
        }
    }
    if !all_finite(&w) {
        return Err(PrompError::NonFinite);
    }
    Ok(w)
}

/// The sample mean and the estimated covariance ([`CovarianceEstimator`]) of weight vectors (see the
/// module docs).
///
/// # Errors
/// [`PrompError::NoDemonstrations`] for an empty slice, [`PrompError::NonFinite`] for a non-finite
/// weight or an overflowing estimate, as [`CovarianceEstimator::estimate`] otherwise.
pub fn weight_statistics<T: Real, const D: usize>(
    weights: &[SVector<T, D>],
    estimator: &CovarianceEstimator<T>,
) -> Result<(SVector<T, D>, SMatrix<T, D, D>), PrompError> {
    if weights.is_empty() {
        return Err(PrompError::NoDemonstrations);
    }
    estimator.validate()?;
    let m = T::of(weights.len() as f64);
    let mut mean = SVector::<T, D>::zeros();
    for w in weights {
        if !all_finite(w) {
            return Err(PrompError::NonFinite);
        }
        mean += w;
    }
    mean /= m;
    if !all_finite(&mean) {
        return Err(PrompError::NonFinite);
    }
    let mut scatter = SMatrix::<T, D, D>::zeros();
    for w in weights {
        let d = w - mean;
        scatter += d * d.transpose();
    }
    let cov = estimator.estimate(&scatter, weights.len())?;
    Ok((mean, cov))
}

/// A ProMP: basis, weight mean `mu_w`, weight covariance `Sigma_w` and observation variance `sigma_y^2`.
#[derive(Debug, Clone, PartialEq)]
pub struct ProMp<T, const J: usize, const B: usize, const D: usize> {
    basis: Basis<T, B>,
    mean: SVector<T, D>,
    cov: SMatrix<T, D, D>,
    obs_var: T,
}

impl<T: Real, const J: usize, const B: usize, const D: usize> ProMp<T, J, B, D> {
    /// A validated ProMP. `D != J * B` is rejected at compile time.
    ///
    /// # Errors
    /// [`PrompError::NonFinite`] for a non-finite mean or covariance, [`PrompError::NotPositiveDefinite`]
    /// for a covariance that is not exactly symmetric and positive definite, [`PrompError::BadParameter`]
    /// for a negative or non-finite `obs_var`.
    pub fn new(
        basis: Basis<T, B>,
        mean: SVector<T, D>,
        cov: SMatrix<T, D, D>,
        obs_var: T,
    ) -> Result<Self, PrompError> {
        const { assert!(D == J * B, "D must equal J * B") };
        if !all_finite(&mean) || !all_finite(&cov) {
            return Err(PrompError::NonFinite);
        }
        if !(obs_var.finite() && obs_var >= T::zero()) {
            return Err(PrompError::BadParameter);
        }
        if !is_spd(&cov) {
            return Err(PrompError::NotPositiveDefinite);
        }
        Ok(Self {
            basis,
            mean,
            cov,
            obs_var,
        })
    }

    /// Fit a ProMP to `M` demonstrations: ridge regression per demonstration, the sample mean of the
    /// weights and the covariance by `estimator` (see the module docs).
    ///
    /// # Errors
    /// As [`fit_weights`] and [`weight_statistics`].
    pub fn fit(
        basis: Basis<T, B>,
        demos: &[&[SVector<T, J>]],
        ridge: T,
        estimator: &CovarianceEstimator<T>,
        obs_var: T,
    ) -> Result<Self, PrompError> {
        if demos.is_empty() {
            return Err(PrompError::NoDemonstrations);
        }
        estimator.validate()?;
        let m = T::of(demos.len() as f64);
        // Two passes keep the memory fixed: the mean first, then the scatter around it.
        let mut mean = SVector::<T, D>::zeros();
        for demo in demos {
            mean += fit_weights::<T, J, B, D>(&basis, demo, ridge)?;
        }
        mean /= m;
        let mut scatter = SMatrix::<T, D, D>::zeros();
        for demo in demos {
            let d = fit_weights::<T, J, B, D>(&basis, demo, ridge)? - mean;
            scatter += d * d.transpose();
        }
        let cov = estimator.estimate(&scatter, demos.len())?;
        Self::new(basis, mean, cov, obs_var)
    }

    /// The basis.
    pub fn basis(&self) -> &Basis<T, B> {
        &self.basis
    }

    /// The weight mean `mu_w`.
    pub fn mean(&self) -> &SVector<T, D> {
        &self.mean
    }

    /// The weight covariance `Sigma_w`.
    pub fn cov(&self) -> &SMatrix<T, D, D> {
        &self.cov
    }

    /// The observation variance `sigma_y^2`.
    pub fn obs_var(&self) -> T {
        self.obs_var
    }

    /// Mean joint positions and velocities at phase `z`.
    pub fn mean_at(&self, z: T) -> JointState<T, J> {
        evaluate::<T, J, B, D>(&self.basis, &self.mean, z)
    }

    /// Trajectory covariance at phase `z`: `Phi_z^T Sigma_w Phi_z + sigma_y^2 I` (`J x J`).
    pub fn variance_at(&self, z: T) -> SMatrix<T, J, J> {
        let phi = features::<T, J, B, D>(&self.basis, z);
        let mut v = phi.transpose() * self.cov * phi;
        for j in 0..J {
            v[(j, j)] += self.obs_var;
        }
        v
    }

    /// Condition on the via-point `y` (joint positions) at phase `z` with covariance `y_cov`
    /// (see the module docs); the covariance is floored by `floor` afterwards.
    ///
    /// # Errors
    /// [`PrompError::NonFinite`] for a non-finite input, [`PrompError::NotPositiveDefinite`] when the
    /// innovation covariance or the result is not positive definite. On error `self` is unchanged.
    pub fn condition(
        &mut self,
        z: T,
        y: &SVector<T, J>,
        y_cov: &SMatrix<T, J, J>,
        floor: T,
    ) -> Result<(), PrompError> {
        if !z.finite() || !all_finite(y) || !all_finite(y_cov) || !floor.finite() {
            return Err(PrompError::NonFinite);
        }
        let phi = features::<T, J, B, D>(&self.basis, z);
        let sigma_phi = self.cov * phi; // D x J
        let innovation = y_cov + phi.transpose() * sigma_phi; // J x J
        let mut innovation_sym = innovation;
        symmetrise_with_floor(&mut innovation_sym, T::zero());
        let l = cholesky(&innovation_sym).ok_or(PrompError::NotPositiveDefinite)?;
        // K^T = S^-1 (Sigma Phi)^T  (S symmetric)
        let gain_t = cholesky_solve(&l, &sigma_phi.transpose()); // J x D
        let gain = gain_t.transpose();
        let mean = self.mean + gain * (y - phi.transpose() * self.mean);
        let mut cov = self.cov - gain * sigma_phi.transpose();
        symmetrise_with_floor(&mut cov, floor);
        if !all_finite(&mean) || !is_spd(&cov) {
            return Err(PrompError::NotPositiveDefinite);
        }
        self.mean = mean;
        self.cov = cov;
        Ok(())
    }

    /// The weight distribution as a sampler (its Cholesky factor is computed once).
    ///
    /// # Errors
    /// [`PrompError::NotPositiveDefinite`] when the factorisation fails.
    pub fn sampler(&self) -> Result<MvNormal<T, D>, PrompError> {
        MvNormal::new(self.mean, &self.cov).map_err(|_| PrompError::NotPositiveDefinite)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // fixed, valid inputs
mod tests {
    //! Each check has a reference written out from the module docs' formulas, not from this module's
    //! code (cargo-mutants found `fit`, `fit_weights`' checks and ridge, `variance_at`, `obs_var` and
    //! `condition` unpinned; docs/testing.md).
    use super::*;
    use nalgebra::{Matrix2, Matrix3, Vector2};

    type P2 = ProMp<f64, 2, 3, 6>;

    fn basis() -> Basis<f64, 3> {
        Basis::with_default_width(1.0).unwrap()
    }

    /// A fixed SPD 6 x 6 covariance with off-diagonal coupling between the joints.
    fn cov6() -> SMatrix<f64, 6, 6> {
        let a = SMatrix::<f64, 6, 6>::from_fn(|i, j| ((3 * i + 5 * j) % 7) as f64 / 7.0 - 0.4);
        let mut c = a * a.transpose() * 0.2 + SMatrix::<f64, 6, 6>::identity() * 0.05;
        symmetrise_with_floor(&mut c, 0.0);
        c
    }

    fn mean6() -> SVector<f64, 6> {
        SVector::<f64, 6>::from_column_slice(&[0.3, -0.2, 0.5, 1.1, 0.9, -0.4])
    }

    /// `Phi_z` written out: column `j` holds `psi(z)` in rows `j B .. (j + 1) B`.
    fn phi_of(b: &Basis<f64, 3>, z: f64) -> SMatrix<f64, 6, 2> {
        let (psi, _) = b.eval(z);
        SMatrix::<f64, 6, 2>::from_fn(|r, c| if r / 3 == c { psi[r % 3] } else { 0.0 })
    }

    fn demo(k: f64) -> [SVector<f64, 2>; 7] {
        core::array::from_fn(|n| {
            let t = n as f64 / 6.0;
            Vector2::new((2.0 + k) * t - t * t, k.cos() - 0.7 * t * k)
        })
    }

    #[test]
    fn errors_name_their_cause() {
        use std::string::ToString;
        let text = |e: PrompError| e.to_string();
        assert!(text(PrompError::NonFinite).contains("non-finite"));
        assert!(text(PrompError::NotPositiveDefinite).contains("positive definite"));
        assert!(text(PrompError::TooFewSamples).contains("two samples"));
        assert!(text(PrompError::NoDemonstrations).contains("no demonstrations"));
        assert!(text(PrompError::BadParameter).contains("regulariser"));
    }

    #[test]
    fn fit_weights_needs_two_samples_and_a_finite_non_negative_ridge() {
        let b = basis();
        let d = demo(0.5);
        let fit =
            |demo: &[SVector<f64, 2>], ridge: f64| fit_weights::<f64, 2, 3, 6>(&b, demo, ridge);
        assert_eq!(fit(&[], 1e-6), Err(PrompError::TooFewSamples));
        assert_eq!(fit(&d[..1], 1e-6), Err(PrompError::TooFewSamples));
        assert!(fit(&d[..2], 1e-6).is_ok());
        assert!(fit(&d, 0.0).is_ok());
        for ridge in [-1e-6, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(
                fit(&d, ridge),
                Err(PrompError::BadParameter),
                "ridge {ridge}"
            );
        }
        let mut bad = d;
        bad[3].y = f64::NAN;
        assert_eq!(fit(&bad, 1e-6), Err(PrompError::NonFinite));
    }

    /// The weights solve the ridge normal equations `(Psi^T Psi + lambda I) w_j = Psi^T y_j` per joint,
    /// with `Psi` built from `basis.eval(n / (N - 1))`; a ridge as large as the Gram matrix's entries
    /// makes the `+ lambda` visible.
    #[test]
    fn fit_weights_solve_the_ridge_normal_equations() {
        let b = basis();
        let d = demo(0.8);
        // `Psi^T Psi` and `Psi^T y_j` (one column per joint), the same for every ridge.
        let mut gram = Matrix3::<f64>::zeros();
        let mut rhs = [[0.0; 3]; 2];
        for (n, y) in d.iter().enumerate() {
            let (psi, _) = b.eval(n as f64 / 6.0);
            for a in 0..3 {
                for c in 0..3 {
                    gram[(a, c)] += psi[a] * psi[c];
                }
                for (j, r) in rhs.iter_mut().enumerate() {
                    r[a] += psi[a] * y[j];
                }
            }
        }
        for ridge in [0.0, 0.5, 3.0] {
            let w = fit_weights::<f64, 2, 3, 6>(&b, &d, ridge).unwrap();
            for (j, rhs) in rhs.iter().enumerate() {
                for a in 0..3 {
                    let lhs: f64 = (0..3)
                        .map(|c| (gram[(a, c)] + if a == c { ridge } else { 0.0 }) * w[j * 3 + c])
                        .sum();
                    assert!(
                        (lhs - rhs[a]).abs() < 1e-9,
                        "ridge {ridge} joint {j} row {a}: {lhs} vs {}",
                        rhs[a]
                    );
                }
            }
        }
    }

    /// `fit` is the sample mean of the per-demonstration weights and, for maximum likelihood, their
    /// scatter around it over `M` plus the floor; with no floor, three demonstrations in six
    /// dimensions give a singular scatter, which is refused.
    #[test]
    fn fit_is_the_mean_and_scatter_of_the_fitted_weights() {
        let b = basis();
        let demos = [demo(0.1), demo(0.9), demo(-0.6)];
        let refs: [&[SVector<f64, 2>]; 3] = [&demos[0], &demos[1], &demos[2]];
        let ml = CovarianceEstimator::MaximumLikelihood { floor: 0.0 };
        let err = P2::fit(b, &refs, 1e-6, &ml, 1e-4).unwrap_err();
        assert_eq!(err, PrompError::NotPositiveDefinite);
        let ml = CovarianceEstimator::MaximumLikelihood { floor: 1e-3 };
        let p = P2::fit(b, &refs, 1e-6, &ml, 1e-4).unwrap();
        let w: [SVector<f64, 6>; 3] =
            core::array::from_fn(|i| fit_weights::<f64, 2, 3, 6>(&b, refs[i], 1e-6).unwrap());
        let mean = (w[0] + w[1] + w[2]) / 3.0;
        assert!((p.mean() - mean).amax() < 1e-12);
        let mut cov = SMatrix::<f64, 6, 6>::identity() * 1e-3;
        for wi in &w {
            cov += (wi - mean) * (wi - mean).transpose() / 3.0;
        }
        assert!((p.cov() - cov).amax() < 1e-12, "{}", (p.cov() - cov).amax());
        assert_eq!(p.obs_var(), 1e-4);
        assert_eq!(
            P2::fit(b, &[], 1e-6, &ml, 1e-4),
            Err(PrompError::NoDemonstrations)
        );
    }

    /// `variance_at(z) = Phi_z^T Sigma_w Phi_z + sigma_y^2 I`, with `Phi_z` written out.
    #[test]
    fn variance_at_is_the_projected_covariance_plus_the_observation_variance() {
        let b = basis();
        let p = P2::new(b, mean6(), cov6(), 0.25).unwrap();
        assert_eq!(p.obs_var(), 0.25);
        for z in [0.0, 0.3, 0.77, 1.0] {
            let phi = phi_of(&b, z);
            let want = phi.transpose() * cov6() * phi + Matrix2::identity() * 0.25;
            let v = p.variance_at(z);
            for j in 0..2 {
                for k in 0..2 {
                    assert!((v[(j, k)] - want[(j, k)]).abs() < 1e-12, "z {z} ({j}, {k})");
                }
            }
        }
    }

    /// Conditioning equals Gaussian conditioning written with a general inverse: with
    /// `S = Phi^T Sigma Phi`, `mu' = mu + Sigma Phi (S + R)^-1 (y - Phi^T mu)` and
    /// `Sigma' = Sigma - Sigma Phi (S + R)^-1 Phi^T Sigma`.
    #[test]
    fn condition_is_gaussian_conditioning() {
        let b = basis();
        for (z, r) in [(0.0, 1e-6), (0.4, 0.01), (0.9, 0.3), (1.0, 2.0)] {
            let mut p = P2::new(b, mean6(), cov6(), 1e-4).unwrap();
            let y = Vector2::new(-0.7, 1.9);
            let r = Matrix2::new(r, 0.2 * r, 0.2 * r, 1.5 * r);
            p.condition(z, &y, &r, 0.0).unwrap();
            let phi = phi_of(&b, z);
            let sp = cov6() * phi;
            let inv = (phi.transpose() * sp + r).try_inverse().unwrap();
            let mean = mean6() + sp * inv * (y - phi.transpose() * mean6());
            let cov = cov6() - sp * inv * sp.transpose();
            assert!(
                (p.mean() - mean).amax() < 1e-12,
                "z {z}: mean off by {}",
                (p.mean() - mean).amax()
            );
            assert!(
                (p.cov() - cov).amax() < 1e-12,
                "z {z}: cov off by {}",
                (p.cov() - cov).amax()
            );
        }
    }

    #[test]
    fn condition_refuses_each_non_finite_input_alone_and_leaves_the_promp_unchanged() {
        let b = basis();
        let p0 = P2::new(b, mean6(), cov6(), 1e-4).unwrap();
        let y = Vector2::new(0.1, 0.2);
        let r = Matrix2::identity() * 0.01;
        let mut bad_y = y;
        bad_y.x = f64::NAN;
        let mut bad_r = r;
        bad_r[(1, 0)] = f64::INFINITY;
        let cases = [
            (f64::NAN, y, r, 0.0),
            (0.5, bad_y, r, 0.0),
            (0.5, y, bad_r, 0.0),
            (0.5, y, r, f64::NAN),
        ];
        for (i, (z, y, r, floor)) in cases.into_iter().enumerate() {
            let mut p = p0.clone();
            assert_eq!(
                p.condition(z, &y, &r, floor),
                Err(PrompError::NonFinite),
                "case {i}"
            );
            assert_eq!(p, p0, "case {i}");
        }
    }

    /// A via-point so far from the mean that the update overflows leaves the covariance SPD (it does
    /// not depend on `y`) but the mean infinite: refused, and the ProMP kept.
    #[test]
    fn condition_refuses_an_overflowing_mean_even_when_the_covariance_is_sound() {
        let b = basis();
        let p0 = P2::new(b, SVector::repeat(-f64::MAX), cov6(), 1e-4).unwrap();
        let mut p = p0.clone();
        let y = Vector2::repeat(f64::MAX);
        let r = Matrix2::identity() * 0.01;
        assert_eq!(
            p.condition(0.5, &y, &r, 0.0),
            Err(PrompError::NotPositiveDefinite)
        );
        assert_eq!(p, p0);
    }
}
