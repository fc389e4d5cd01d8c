//! The deterministic random number generator: PCG32 (`rand_pcg::Pcg32`, O'Neill 2014) and Gaussian
//! variates by the Box–Muller transform.
//!
//! Uniforms: two consecutive `u32` outputs are joined into 64 bits, the top 53 kept, and mapped to
//! `u = (k + 1) / 2^53` in `(0, 1]`, so that `ln u` is always finite. Gaussians: from two uniforms
//! `u1, u2`,
//!
//! ```text
//! r = sqrt(-2 ln u1),   theta = 2 pi u2,   z0 = r cos(theta),   z1 = r sin(theta)
//! ```
//!
//! computed in `f64` with libm (so identical on every platform) and returned in order `z0, z1, …`.
//! A golden test pins the first values of the stream; any change to it is a breaking change of every
//! recorded experiment.
//!
//! # Example
//! ```
//! use reprise_core::Rng;
//! let mut a = Rng::from_seed(7);
//! let mut b = Rng::from_seed(7);
//! assert_eq!(a.gaussian().to_bits(), b.gaussian().to_bits());
//! ```

use rand_core::{Rng as _, SeedableRng};
use rand_pcg::Pcg32;

/// A seeded PCG32 stream with a Box–Muller Gaussian on top.
#[derive(Debug, Clone)]
pub struct Rng {
    pcg: Pcg32,
    spare: Option<f64>,
}

impl Rng {
    /// The stream of `seed` (PCG32's `seed_from_u64`).
    pub fn from_seed(seed: u64) -> Self {
        Self {
            pcg: Pcg32::seed_from_u64(seed),
            spare: None,
        }
    }

    /// An independent stream `stream` of `seed`: PCG32 with state `seed` and increment selected by
    /// `stream`. Used to give every (iteration, sample) its own stream, so that results do not depend
    /// on the order in which threads draw.
    pub fn with_stream(seed: u64, stream: u64) -> Self {
        Self {
            pcg: Pcg32::new(seed, stream),
            spare: None,
        }
    }

    /// The next raw 32-bit output.
    pub fn next_u32(&mut self) -> u32 {
        self.pcg.next_u32()
    }

    /// A uniform variate in `(0, 1]` with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        let hi = u64::from(self.next_u32());
        let lo = u64::from(self.next_u32());
        let k = ((hi << 32) | lo) >> 11;
        (k + 1) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }

    /// A standard normal variate (Box–Muller, see the module docs).
    pub fn gaussian(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let u1 = self.uniform();
        let u2 = self.uniform();
        let r = libm::sqrt(-2.0 * libm::log(u1));
        let theta = 2.0 * core::f64::consts::PI * u2;
        self.spare = Some(r * libm::sin(theta));
        r * libm::cos(theta)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Golden values of the stream (the first two Gaussians were cross-checked by redoing Box–Muller
    /// on the raw words in Python: 0.4984835532462299, 0.4677921039953202).
    /// Golden values of the stream. If this fails, the random stream changed and every recorded
    /// experiment changes with it; regenerate only on purpose, by printing the values below.
    #[test]
    fn golden_stream() {
        let mut rng = Rng::from_seed(42);
        let raw: [u32; 4] = core::array::from_fn(|_| rng.next_u32());
        let mut rng = Rng::from_seed(42);
        let g: [u64; 4] = core::array::from_fn(|_| rng.gaussian().to_bits());
        assert_eq!(raw, GOLDEN_RAW, "raw PCG32 stream changed: {raw:?}");
        assert_eq!(g, GOLDEN_GAUSS, "Gaussian stream changed: {g:?}");
    }

    const GOLDEN_RAW: [u32; 4] = [3400036912, 3349765444, 515166382, 4224707908];
    const GOLDEN_GAUSS: [u64; 4] = [
        4602651501296506087,
        4602098613298866657,
        4605419192974172531,
        13831348378007278559,
    ];

    #[test]
    fn uniform_is_in_half_open_unit_interval() {
        let mut rng = Rng::from_seed(1);
        for _ in 0..10_000 {
            let u = rng.uniform();
            assert!(u > 0.0 && u <= 1.0);
        }
    }

    #[test]
    fn gaussian_moments() {
        let mut rng = Rng::from_seed(3);
        let n = 200_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let z = rng.gaussian();
            s += z;
            s2 += z * z;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        // standard errors: 1/sqrt(n) = 0.0022 for the mean, sqrt(2/n) = 0.0032 for the variance
        assert!(mean.abs() < 0.011, "mean {mean}");
        assert!((var - 1.0).abs() < 0.016, "var {var}");
    }

    #[test]
    fn streams_differ() {
        let mut a = Rng::with_stream(5, 0);
        let mut b = Rng::with_stream(5, 1);
        assert_ne!(a.next_u32(), b.next_u32());
    }
}
