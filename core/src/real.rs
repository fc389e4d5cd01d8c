//! The scalar type of every algorithm: `f32` on the microcontroller, `f64` for host-side learning.
//!
//! Transcendental functions go through [`libm`] explicitly. On the host, `f32::exp` and friends call
//! the platform's maths library, whose last bits differ from libm's; calling libm on both sides is what
//! makes the Cortex-M4F and the x86-64 host produce bit-identical setpoints. No code in this crate uses
//! a fused multiply-add (`mul_add`), for the same reason.

use nalgebra::RealField;

/// A real scalar with explicitly libm-backed transcendental functions.
pub trait Real: RealField + Copy + core::fmt::Debug + Default {
    /// `e^self` (libm).
    fn exp_(self) -> Self;
    /// Natural logarithm (libm).
    fn ln_(self) -> Self;
    /// Square root (libm; IEEE correctly rounded on every platform).
    fn sqrt_(self) -> Self;
    /// Cosine (libm).
    fn cos_(self) -> Self;
    /// Sine (libm).
    fn sin_(self) -> Self;
    /// Conversion from `f64` (rounding to nearest for `f32`).
    fn of(x: f64) -> Self;
    /// Widening conversion to `f64`.
    fn f64(self) -> f64;
    /// `true` when neither NaN nor infinite.
    fn finite(self) -> bool;
}

impl Real for f32 {
    fn exp_(self) -> Self {
        libm::expf(self)
    }
    fn ln_(self) -> Self {
        libm::logf(self)
    }
    fn sqrt_(self) -> Self {
        libm::sqrtf(self)
    }
    fn cos_(self) -> Self {
        libm::cosf(self)
    }
    fn sin_(self) -> Self {
        libm::sinf(self)
    }
    fn of(x: f64) -> Self {
        x as f32
    }
    fn f64(self) -> f64 {
        f64::from(self)
    }
    fn finite(self) -> bool {
        self.is_finite()
    }
}

impl Real for f64 {
    fn exp_(self) -> Self {
        libm::exp(self)
    }
    fn ln_(self) -> Self {
        libm::log(self)
    }
    fn sqrt_(self) -> Self {
        libm::sqrt(self)
    }
    fn cos_(self) -> Self {
        libm::cos(self)
    }
    fn sin_(self) -> Self {
        libm::sin(self)
    }
    fn of(x: f64) -> Self {
        x
    }
    fn f64(self) -> f64 {
        self
    }
    fn finite(self) -> bool {
        self.is_finite()
    }
}

#[cfg(test)]
mod tests {
    use super::Real;

    /// Each function against values known by hand (`ln e = 1`, `cos 0 = 1`, `sin(pi/2) = 1`, …),
    /// in both precisions: the wrappers must call the function they are named after.
    #[test]
    fn the_functions_are_the_ones_named() {
        fn check<T: Real>(tol: f64) {
            let close = |a: T, b: f64| (a.f64() - b).abs() <= tol * (1.0 + b.abs());
            let half_pi = T::of(core::f64::consts::FRAC_PI_2);
            assert!(close(T::of(1.0).exp_(), core::f64::consts::E));
            assert!(close(T::of(core::f64::consts::E).ln_(), 1.0));
            assert!(close(T::of(8.0).ln_(), 3.0 * core::f64::consts::LN_2));
            assert!(close(T::of(2.25).sqrt_(), 1.5));
            assert!(close(T::of(0.0).cos_(), 1.0));
            assert!(close(half_pi.cos_(), 0.0));
            assert!(close(half_pi.sin_(), 1.0));
            assert!(close(T::of(0.5).sin_(), 0.479_425_538_604_203));
            assert!(close(T::of(0.5).cos_(), 0.877_582_561_890_372_8));
            assert!(T::of(1.0).finite() && !T::of(f64::NAN).finite());
        }
        check::<f64>(1e-15);
        check::<f32>(1e-6);
    }
}
