//! Multivariate normal sampling through a Cholesky factor: `w = mu + L e`, `e ~ N(0, I)`,
//! `Sigma = L L^T`. A covariance that does not factorise is an error, never NaN and never a panic.

use crate::linalg::{all_finite, cholesky, is_symmetric, lower_mul};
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
    /// The covariance must be exactly symmetric, finite and positive definite: the rule of
    /// [`crate::ProMp::new`] and [`crate::linalg::is_spd`] (the factorisation reads only the lower
    /// triangle, so a non-symmetric matrix would otherwise be taken for its lower half).
    ///
    /// # Errors
    /// [`NotPositiveDefinite`] when the mean or covariance is not finite, the covariance is not exactly
    /// symmetric, or the factorisation fails.
    pub fn new(mean: SVector<T, D>, cov: &SMatrix<T, D, D>) -> Result<Self, NotPositiveDefinite> {
        if !all_finite(&mean) || !is_symmetric(cov) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::is_spd;
    use nalgebra::{Matrix2, Vector2};

    #[test]
    fn a_sample_is_the_mean_plus_the_factor_times_the_next_normals() {
        // w = mu + L e with e the rng's next D standard normals in index order (the module's
        // definition; a symmetric distribution would not tell mu + L e from mu - L e)
        let cov = Matrix2::new(4.0, 2.0, 2.0, 5.0); // L = [[2, 0], [1, 2]]
        let mu = Vector2::new(1.0, -1.0);
        let n = MvNormal::new(mu, &cov).unwrap();
        let mut rng = Rng::from_seed(99);
        let mut twin = rng.clone();
        let w = n.sample(&mut rng);
        let (e0, e1) = (twin.gaussian(), twin.gaussian());
        assert_eq!(w, mu + Vector2::new(2.0 * e0, e0 + 2.0 * e1));
    }

    #[test]
    fn the_error_says_what_is_wrong() {
        use std::string::ToString;
        assert!(
            NotPositiveDefinite
                .to_string()
                .contains("not symmetric positive definite")
        );
    }

    /// `MvNormal::new` once read only the lower triangle and accepted a matrix that
    /// `ProMp::new` (through `is_spd`) refuses; both now apply the exact-symmetry rule.
    #[test]
    fn a_non_symmetric_covariance_is_refused_like_promp_new() {
        let lopsided = Matrix2::new(1.0, 5.0, 0.5, 1.0);
        assert!(!is_spd(&lopsided));
        assert_eq!(
            MvNormal::new(Vector2::zeros(), &lopsided),
            Err(NotPositiveDefinite)
        );
        let basis = crate::Basis::<f64, 2>::with_default_width(1.0).unwrap();
        assert!(crate::ProMp::<f64, 1, 2, 2>::new(basis, Vector2::zeros(), lopsided, 0.0).is_err());
        // The symmetric matrix with the same lower triangle is accepted by both.
        let fine = Matrix2::new(1.0, 0.5, 0.5, 1.0);
        assert!(MvNormal::new(Vector2::zeros(), &fine).is_ok());
        assert!(crate::ProMp::<f64, 1, 2, 2>::new(basis, Vector2::zeros(), fine, 0.0).is_ok());
    }
}
