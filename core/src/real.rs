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
