//! Multivariate normal sampling through a Cholesky factor: `w = mu + L e`, `e ~ N(0, I)`,
//! `Sigma = L L^T`. A covariance that does not factorise is an error, never NaN and never a panic.

use crate::linalg::{all_finite, cholesky, lower_mul};
use crate::{Real, Rng};
use nalgebra::{SMatrix, SVector};

/// The covariance given to [`MvNormal::new`] is not symmetric positive definite or not finite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NotPositiveDefinite;

impl core::fmt::Display for NotPositiveDefinite {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "covariance is not symmetric positive definite")
    }
}

impl core::error::Error for NotPositiveDefinite {}

/// `N(mu, Sigma)` with the Cholesky factor of `Sigma` computed once.
#[derive(Debug, Clone, PartialEq)]
pub struct MvNormal<T, const D: usize> {
    mean: SVector<T, D>,
    chol: SMatrix<T, D, D>,
}

impl<T: Real, const D: usize> MvNormal<T, D> {
    /// # Errors
    /// [`NotPositiveDefinite`] when the mean or covariance is not finite or the factorisation fails.
    pub fn new(mean: SVector<T, D>, cov: &SMatrix<T, D, D>) -> Result<Self, NotPositiveDefinite> {
        if !all_finite(&mean) {
            return Err(NotPositiveDefinite);
        }
        let chol = cholesky(cov).ok_or(NotPositiveDefinite)?;
        Ok(Self { mean, chol })
    }

    /// The mean.
    pub fn mean(&self) -> &SVector<T, D> {
        &self.mean
    }

    /// The lower Cholesky factor `L`.
    pub fn cholesky_factor(&self) -> &SMatrix<T, D, D> {
        &self.chol
    }

    /// One sample, drawing `D` standard normals from `rng` in index order.
    pub fn sample(&self, rng: &mut Rng) -> SVector<T, D> {
        let mut e = SVector::<T, D>::zeros();
        for v in e.iter_mut() {
            *v = T::of(rng.gaussian());
        }
        self.mean + lower_mul(&self.chol, &e)
    }
}
