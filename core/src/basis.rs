//! Normalised Gaussian basis functions over the phase.
//!
//! A movement of duration `T` is parameterised by the phase `z = t / T` in `[0, 1]`. The `B` centres
//! are spread linearly over the phase, `c_b = b / (B - 1)`, and every basis function has the same
//! width `h` (a standard deviation in phase units):
//!
//! ```text
//! b_b(z)   = exp(-(z - c_b)^2 / (2 h^2))
//! psi_b(z) = b_b(z) / sum_k b_k(z)                     (normalised: sum_b psi_b(z) = 1)
//! ```
//!
//! The default width is the centre spacing, `h = 1 / (B - 1)` ([`Basis::with_default_width`]): neighbouring
//! functions overlap at `exp(-1/2)`, so the span is smooth but each weight still dominates its own part
//! of the movement, as in Paraschos et al. (2013) and section III.A of the paper.
//!
//! Time derivatives come from the quotient rule. With `a_b(z) = -(z - c_b) / h^2` (so that
//! `d b_b / dz = a_b b_b`):
//!
//! ```text
//! d psi_b / dz = psi_b (a_b - sum_k psi_k a_k),        d psi_b / dt = (d psi_b / dz) / T
//! ```
//!
//! # Example
//! ```
//! use reprise_core::Basis;
//! let basis = Basis::<f64, 6>::with_default_width(5.0).unwrap();
//! let (psi, _dpsi) = basis.eval(0.3);
//! let sum: f64 = psi.iter().sum();
//! assert!((sum - 1.0).abs() < 1e-12);
//! ```

use crate::Real;

/// Why a basis could not be built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BasisError {
    /// Fewer than two basis functions: no spacing is defined.
    TooFewFunctions,
    /// The width is not finite and positive.
    BadWidth,
    /// The duration is not finite and positive.
    BadDuration,
}

impl core::fmt::Display for BasisError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::TooFewFunctions => write!(f, "a basis needs at least two functions"),
            Self::BadWidth => write!(f, "basis width must be finite and positive"),
            Self::BadDuration => write!(f, "movement duration must be finite and positive"),
        }
    }
}

impl core::error::Error for BasisError {}

/// `B` normalised Gaussian basis functions over the phase of a movement lasting `duration` seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Basis<T, const B: usize> {
    centres: [T; B],
    width: T,
    duration: T,
}

impl<T: Real, const B: usize> Basis<T, B> {
    /// A basis with centres `b / (B - 1)` and width `width` (phase units), for a movement of
    /// `duration` seconds.
    ///
    /// # Errors
    /// [`BasisError`] when `B < 2`, or the width or duration is not finite and positive.
    pub fn new(width: T, duration: T) -> Result<Self, BasisError> {
        if B < 2 {
            return Err(BasisError::TooFewFunctions);
        }
        if !(width.finite() && width > T::zero()) {
            return Err(BasisError::BadWidth);
        }
        if !(duration.finite() && duration > T::zero()) {
            return Err(BasisError::BadDuration);
        }
        let last = T::of((B - 1) as f64);
        let mut centres = [T::zero(); B];
        for (b, c) in centres.iter_mut().enumerate() {
            *c = T::of(b as f64) / last;
        }
        Ok(Self {
            centres,
            width,
            duration,
        })
    }

    /// The default basis: width equal to the centre spacing, `1 / (B - 1)`.
    ///
    /// # Errors
    /// As [`Basis::new`].
    pub fn with_default_width(duration: T) -> Result<Self, BasisError> {
        if B < 2 {
            return Err(BasisError::TooFewFunctions);
        }
        Self::new(T::one() / T::of((B - 1) as f64), duration)
    }

    /// The centres `c_b`.
    pub fn centres(&self) -> &[T; B] {
        &self.centres
    }

    /// The width `h` in phase units.
    pub fn width(&self) -> T {
        self.width
    }

    /// The movement duration `T` in seconds.
    pub fn duration(&self) -> T {
        self.duration
    }

    /// `psi_b(z)` and `d psi_b / dt` (per second) at phase `z`. Phases outside `[0, 1]` are clamped,
    /// so the basis never extrapolates; a NaN phase is treated as 0.
    pub fn eval(&self, z: T) -> ([T; B], [T; B]) {
        let z = clamp_phase(z);
        let inv_h2 = T::one() / (self.width * self.width);
        let half = T::of(0.5);
        let mut g = [T::zero(); B];
        let mut a = [T::zero(); B];
        let mut sum = T::zero();
        for b in 0..B {
            let d = z - self.centres[b];
            g[b] = (-(d * d) * inv_h2 * half).exp_();
            a[b] = -d * inv_h2;
            sum += g[b];
        }
        // sum > 0: the nearest centre is at most half a spacing away, and the width is positive,
        // but an absurdly narrow width could underflow every term; fall back to the nearest centre.
        let mut psi = [T::zero(); B];
        if sum > T::zero() {
            for b in 0..B {
                psi[b] = g[b] / sum;
            }
        } else {
            psi[self.nearest(z)] = T::one();
        }
        let mut mean_a = T::zero();
        for b in 0..B {
            mean_a += psi[b] * a[b];
        }
        let mut dpsi = [T::zero(); B];
        for b in 0..B {
            dpsi[b] = psi[b] * (a[b] - mean_a) / self.duration;
        }
        (psi, dpsi)
    }

    fn nearest(&self, z: T) -> usize {
        let mut best = 0;
        for b in 1..B {
            if (z - self.centres[b]).abs() < (z - self.centres[best]).abs() {
                best = b;
            }
        }
        best
    }
}

/// Clamp a phase to `[0, 1]`; NaN becomes 0.
pub(crate) fn clamp_phase<T: Real>(z: T) -> T {
    if z > T::one() {
        T::one()
    } else if z >= T::zero() {
        z
    } else {
        T::zero()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn rejects_bad_parameters() {
        assert_eq!(
            Basis::<f64, 1>::with_default_width(1.0),
            Err(BasisError::TooFewFunctions)
        );
        assert_eq!(Basis::<f64, 6>::new(0.0, 1.0), Err(BasisError::BadWidth));
        assert_eq!(
            Basis::<f64, 6>::new(f64::NAN, 1.0),
            Err(BasisError::BadWidth)
        );
        assert_eq!(
            Basis::<f64, 6>::new(0.2, -1.0),
            Err(BasisError::BadDuration)
        );
    }

    #[test]
    fn accessors_return_what_was_built() {
        let b = Basis::<f64, 5>::new(0.3, 2.5).unwrap();
        assert_eq!(b.width(), 0.3);
        assert_eq!(b.duration(), 2.5);
        assert_eq!(b.centres(), &[0.0, 0.25, 0.5, 0.75, 1.0]);
    }

    #[test]
    fn errors_say_what_is_wrong() {
        use std::string::ToString;
        let text = |e: BasisError| e.to_string();
        assert!(text(BasisError::TooFewFunctions).contains("two functions"));
        assert!(text(BasisError::BadWidth).contains("width"));
        assert!(text(BasisError::BadDuration).contains("duration"));
    }

    #[test]
    fn an_underflowing_width_falls_back_to_the_nearest_centre() {
        // h = 1e-3 and centres 0.25 apart: 0.05 or more from every centre, each
        // exp(-d^2 / (2 h^2)) <= exp(-1250) underflows to 0, so psi is the nearest centre's one-hot
        // vector (and its derivative 0); a tie (0.375, halfway between 0.25 and 0.5) goes to the
        // lower index
        let basis = Basis::<f64, 5>::new(1e-3, 2.0).unwrap();
        for (z, want) in [(0.7, 3), (0.93, 4), (0.08, 0), (0.375, 1), (0.6, 2)] {
            let (psi, dpsi) = basis.eval(z);
            for b in 0..5 {
                let one_hot = if b == want { 1.0 } else { 0.0 };
                assert_eq!(psi[b], one_hot, "z = {z}, b = {b}: {psi:?}");
                assert_eq!(dpsi[b], 0.0, "z = {z}, b = {b}: {dpsi:?}");
            }
        }
    }

    #[test]
    fn phases_are_clamped_to_the_unit_interval() {
        assert_eq!(clamp_phase(1.5f64), 1.0);
        assert_eq!(clamp_phase(f64::INFINITY), 1.0);
        assert_eq!(clamp_phase(1.0f64), 1.0);
        assert_eq!(clamp_phase(0.3f64), 0.3);
        assert_eq!(clamp_phase(0.0f64), 0.0);
        assert_eq!(clamp_phase(-0.5f64), 0.0);
        assert_eq!(clamp_phase(f64::NAN), 0.0);
        // and eval uses it: beyond the ends, the values at the ends
        let basis = Basis::<f64, 6>::with_default_width(5.0).unwrap();
        assert_eq!(basis.eval(1.7), basis.eval(1.0));
        assert_eq!(basis.eval(-0.2), basis.eval(0.0));
    }

    #[test]
    fn hand_computed_values_at_a_centre() {
        // B = 3, h = 0.5, at z = 0: raw values 1, exp(-0.5), exp(-2).
        let basis = Basis::<f64, 3>::new(0.5, 1.0).unwrap();
        let (psi, _) = basis.eval(0.0);
        let raw = [1.0, (-0.5f64).exp(), (-2.0f64).exp()];
        let s: f64 = raw.iter().sum();
        for b in 0..3 {
            assert!((psi[b] - raw[b] / s).abs() < 1e-12, "psi[{b}]");
        }
    }

    proptest! {
        #![proptest_config(crate::testing::seeded(256, 1))]

        #[test]
        fn sums_to_one_and_derivative_sums_to_zero(z in -0.5f64..1.5, width in 0.02f64..2.0, t in 0.1f64..20.0) {
            let basis = Basis::<f64, 6>::new(width, t).unwrap();
            let (psi, dpsi) = basis.eval(z);
            let s: f64 = psi.iter().sum();
            let ds: f64 = dpsi.iter().sum();
            prop_assert!((s - 1.0).abs() < 1e-12, "sum {s}");
            prop_assert!(ds.abs() < 1e-9 * (1.0 + dpsi.iter().map(|d| d.abs()).sum::<f64>()), "dsum {ds}");
            prop_assert!(psi.iter().all(|p| *p >= 0.0 && *p <= 1.0));
        }

        #[test]
        fn derivative_matches_finite_difference(z in 0.05f64..0.95) {
            let basis = Basis::<f64, 6>::with_default_width(5.0).unwrap();
            let e = 1e-6;
            let (lo, _) = basis.eval(z - e);
            let (hi, _) = basis.eval(z + e);
            let (_, d) = basis.eval(z);
            for b in 0..6 {
                let fd = (hi[b] - lo[b]) / (2.0 * e) / 5.0;
                prop_assert!((fd - d[b]).abs() < 1e-6, "b={b} fd={fd} d={}", d[b]);
            }
        }

        #[test]
        fn f32_sums_to_one(z in 0.0f32..=1.0) {
            let basis = Basis::<f32, 6>::with_default_width(5.0).unwrap();
            let (psi, _) = basis.eval(z);
            let s: f32 = psi.iter().sum();
            prop_assert!((s - 1.0).abs() < 1e-6);
        }
    }
}
