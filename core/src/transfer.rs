//! Selection and transfer of source knowledge (section III.C of the paper).
//!
//! **Selection.** The distance between the new task `T*` and a library skill's descriptor `T_i` is the
//! Euclidean distance over all descriptor points, `D_{T_i} = ||T* - T_i||_2`. [`knn`] returns the
//! indices of the `k` nearest skills, nearest first, ties broken by the lower library index.
//!
//! **Combining k skills.** The paper does not say how `k` skills become one `(mu_k, Sigma_k)`. The mean is
//! always `mu_k = (1/k) sum_i mu_i`; for the covariance Reprise offers three rules ([`Combine`]):
//!
//! ```text
//! Combine::Mixture   Sigma_k = (1/k) sum_i (Sigma_i + (mu_i - mu_k)(mu_i - mu_k)^T)
//! Combine::Average   Sigma_k = (1/k) sum_i Sigma_i
//! Combine::Blend{p}  Sigma_k = (1/k) sum_i (Sigma_i + p/100 (mu_i - mu_k)(mu_i - mu_k)^T),  0 <= p <= 100
//! ```
//!
//! The mixture is the moment-matched equal-weight mixture of the `k` Gaussians (the mean and covariance
//! of a draw from a skill chosen uniformly at random): it keeps each skill's shape and adds the spread
//! between skills, which is what makes `k = 9` "wider" knowledge. The average keeps only the skills'
//! own shapes. The blend keeps the skills' shapes and `p` percent of the spread between them: `p = 0`
//! is the average and `p = 100` the mixture, bit for bit. With `k = 1` all three are the skill's own
//! covariance. Which one the experiments use is a measured choice (`docs/results.md`).
//!
//! **Initial search distributions**, with the hand-tuned scale `s`:
//!
//! ```text
//! partial transfer  I_p = (mu_k, s I)
//! full transfer     I_f = (mu_k, s / max(Sigma_k) Sigma_k)       max over all entries of Sigma_k
//! baseline          I_b = (mu_b, s I),  mu_b = lambda mu_N + (1 - lambda) mu_r   (element-wise)
//!                   mu_N = (1/N) sum_n mu_n over the whole library,
//!                   lambda^i = psi_0^i / max(psi_0)   (basis value of weight i at phase 0)
//! ```
//!
//! `mu_r` (the randomly drawn parameters) is an input, drawn by the caller from its own seeded stream.

use crate::linalg::{all_finite, is_spd, max_entry, symmetrise_with_floor};
use crate::skill::{Descriptor, Library};
use crate::{Basis, Real};
use nalgebra::{SMatrix, SVector};

/// Why a transfer could not be made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TransferError {
    /// `k` is zero or larger than the library.
    BadK {
        /// The requested `k`.
        k: usize,
        /// Skills in the library.
        library: usize,
    },
    /// The library is empty.
    EmptyLibrary,
    /// A selected index is not in the library.
    BadIndex {
        /// The offending index.
        index: usize,
    },
    /// The query descriptor, `mu_r` or the scale holds a non-finite or non-positive value, or a
    /// blend's share is above 100 %.
    BadInput,
    /// The combined covariance is not positive definite or its largest entry is not positive.
    NotPositiveDefinite,
    /// A combined mean or covariance (or the baseline's mean) overflows the scalar type: the
    /// library's means are too large (or too far apart) to combine.
    Overflow,
}

impl core::fmt::Display for TransferError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::BadK { k, library } => {
                write!(
                    f,
                    "k = {k} must be between 1 and the library size {library}"
                )
            }
            Self::EmptyLibrary => write!(f, "the skill library is empty"),
            Self::BadIndex { index } => write!(f, "skill index {index} is not in the library"),
            Self::BadInput => write!(
                f,
                "non-finite query, scale or random parameters, or a blend above 100 %"
            ),
            Self::NotPositiveDefinite => {
                write!(f, "transferred covariance is not positive definite")
            }
            Self::Overflow => write!(
                f,
                "the combined skills overflow: their means are too large or too far apart"
            ),
        }
    }
}

impl core::error::Error for TransferError {}

/// An initial REPS search distribution `(mean, cov)`.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferInit<T, const D: usize> {
    /// Initial search mean.
    pub mean: SVector<T, D>,
    /// Initial search covariance (symmetric positive definite).
    pub cov: SMatrix<T, D, D>,
}

/// Euclidean distance `||a - b||_2` between two descriptors.
///
/// Computed directly, `sqrt(sum dx^2 + dy^2)`; only when that sum overflows (coordinates beyond
/// about `1e154` in `f64`, `1e19` in `f32`) is it recomputed from coordinates scaled by a power of two
/// ([`scaled_distance`]), so ordinary inputs give the same bits as the plain formula and huge ones a
/// finite distance wherever the distance itself is representable.
pub fn distance<T: Real, const P: usize>(a: &Descriptor<T, P>, b: &Descriptor<T, P>) -> T {
    let s = squared_distance(a, b, T::one());
    if s.finite() {
        return s.sqrt_();
    }
    let c = scale_for(largest_coordinate(a).max(largest_coordinate(b)));
    scaled_distance(a, b, c) / c
}

/// `sum ((c p - c q)^2)` over every coordinate of two descriptors.
fn squared_distance<T: Real, const P: usize>(
    a: &Descriptor<T, P>,
    b: &Descriptor<T, P>,
    c: T,
) -> T {
    let mut s = T::zero();
    for (p, q) in a.iter().zip(b.iter()) {
        let dx = p[0] * c - q[0] * c;
        let dy = p[1] * c - q[1] * c;
        s += dx * dx + dy * dy;
    }
    s
}

/// `||c a - c b||_2`: the distance in units of `1 / c`. With `c` a power of two no larger than
/// `1 / (4 max |coordinate|)` no term overflows; multiplying by a power of two is exact, so
/// distances scaled by the same `c` order exactly as the true distances do.
pub fn scaled_distance<T: Real, const P: usize>(
    a: &Descriptor<T, P>,
    b: &Descriptor<T, P>,
    c: T,
) -> T {
    squared_distance(a, b, c).sqrt_()
}

/// The largest |coordinate| of a descriptor.
fn largest_coordinate<T: Real, const P: usize>(a: &Descriptor<T, P>) -> T {
    let mut m = T::zero();
    for v in a.iter().flatten() {
        if v.abs() > m {
            m = v.abs();
        }
    }
    m
}

/// A power of two `c` with `c m <= 1/4` for `m >= 1/2` (1 below): scaled coordinates are at most
/// 1/4, their differences at most 1/2, and a sum of `2 P` squares at most `P / 2`.
fn scale_for<T: Real>(m: T) -> T {
    let (_, e) = libm::frexp(m.f64());
    if e <= 0 {
        T::one()
    } else {
        T::of(libm::ldexp(1.0, -e - 2))
    }
}

/// The indices of the `k` skills nearest to `query`, nearest first, ties by lower index.
///
/// # Errors
/// [`TransferError::BadK`] unless `1 <= k <= library.len()`; [`TransferError::BadInput`] for a
/// non-finite query.
pub fn knn<
    T: Real,
    const J: usize,
    const B: usize,
    const D: usize,
    const P: usize,
    const N: usize,
>(
    library: &Library<T, J, B, D, P, N>,
    query: &Descriptor<T, P>,
    k: usize,
) -> Result<heapless::Vec<usize, N>, TransferError> {
    if k == 0 || k > library.len() {
        return Err(TransferError::BadK {
            k,
            library: library.len(),
        });
    }
    if query.iter().flatten().any(|v| !v.finite()) {
        return Err(TransferError::BadInput);
    }
    // Distances as `distance` computes them; when one overflows, all of them in the units of one
    // common power-of-two scale, so that the order is still exact (infinite
    // distances tied, and the lower index won even when it was the farther skill).
    let overflow = library
        .skills()
        .iter()
        .any(|s| !squared_distance(query, &s.descriptor, T::one()).finite());
    let c = if overflow {
        let mut m = largest_coordinate(query);
        for s in library.skills() {
            m = m.max(largest_coordinate(&s.descriptor));
        }
        scale_for(m)
    } else {
        T::one()
    };
    // Insertion sort of (distance, index): N is small and this needs no allocation.
    let mut order: heapless::Vec<(T, usize), N> = heapless::Vec::new();
    for (i, skill) in library.skills().iter().enumerate() {
        let d = scaled_distance(query, &skill.descriptor, c);
        let mut pos = order.len();
        while pos > 0 && order[pos - 1].0 > d {
            pos -= 1;
        }
        // Cannot fail: order has at most library.len() <= N entries.
        if order.insert(pos, (d, i)).is_err() {
            return Err(TransferError::EmptyLibrary);
        }
    }
    let mut out = heapless::Vec::new();
    for &(_, i) in order.iter().take(k) {
        if out.push(i).is_err() {
            return Err(TransferError::EmptyLibrary);
        }
    }
    Ok(out)
}

/// How the covariances of `k` selected skills become one `Sigma_k` (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Combine {
    /// The moment-matched mixture: the skills' covariances plus the spread of their means.
    #[default]
    Mixture,
    /// The average of the skills' covariances.
    Average,
    /// The average of the skills' covariances plus `percent` / 100 of the spread of their means
    /// (`0` is [`Combine::Average`], `100` is [`Combine::Mixture`]); above 100 is refused.
    Blend {
        /// The share of the between-skill spread, in percent.
        percent: u8,
    },
}

/// `(mu_k, Sigma_k)` of the selected skills, combined by `rule` (see the module docs).
///
/// # Errors
/// [`TransferError::BadK`] for an empty selection, [`TransferError::BadIndex`] for an index outside the
/// library, [`TransferError::BadInput`] for a blend above 100 %, [`TransferError::Overflow`] when
/// the mean or covariance is not finite.
pub fn combine<
    T: Real,
    const J: usize,
    const B: usize,
    const D: usize,
    const P: usize,
    const N: usize,
>(
    library: &Library<T, J, B, D, P, N>,
    selected: &[usize],
    rule: Combine,
) -> Result<(SVector<T, D>, SMatrix<T, D, D>), TransferError> {
    if selected.is_empty() {
        return Err(TransferError::BadK {
            k: 0,
            library: library.len(),
        });
    }
    // The share of the spread of the means: exactly 1 for the mixture, 0 for the average.
    let share = match rule {
        Combine::Mixture => T::one(),
        Combine::Average => T::zero(),
        Combine::Blend { percent } if percent <= 100 => T::of(f64::from(percent) / 100.0),
        Combine::Blend { .. } => return Err(TransferError::BadInput),
    };
    let skills = library.skills();
    let k = T::of(selected.len() as f64);
    let mut mean = SVector::<T, D>::zeros();
    for &i in selected {
        let s = skills.get(i).ok_or(TransferError::BadIndex { index: i })?;
        mean += s.promp.mean();
    }
    mean /= k;
    let mut cov = SMatrix::<T, D, D>::zeros();
    for &i in selected {
        let s = &skills[i];
        if share == T::zero() {
            cov += s.promp.cov();
        } else {
            let d = s.promp.mean() - mean;
            cov += s.promp.cov() + d * d.transpose() * share;
        }
    }
    cov /= k;
    symmetrise_with_floor(&mut cov, T::zero());
    if !all_finite(&mean) || !all_finite(&cov) {
        return Err(TransferError::Overflow);
    }
    Ok((mean, cov))
}

fn check_scale<T: Real>(s: T) -> Result<(), TransferError> {
    if s.finite() && s > T::zero() {
        Ok(())
    } else {
        Err(TransferError::BadInput)
    }
}

/// Partial transfer `I_p = (mu_k, s I)`.
///
/// # Errors
/// As [`combine`]; [`TransferError::BadInput`] for a non-positive scale.
pub fn partial<
    T: Real,
    const J: usize,
    const B: usize,
    const D: usize,
    const P: usize,
    const N: usize,
>(
    library: &Library<T, J, B, D, P, N>,
    selected: &[usize],
    s: T,
) -> Result<TransferInit<T, D>, TransferError> {
    check_scale(s)?;
    let (mean, _) = combine(library, selected, Combine::Average)?;
    Ok(TransferInit {
        mean,
        cov: SMatrix::<T, D, D>::identity() * s,
    })
}

/// Full transfer `I_f = (mu_k, s / max(Sigma_k) Sigma_k)`, `Sigma_k` combined by `rule`.
///
/// # Errors
/// As [`combine`]; [`TransferError::NotPositiveDefinite`] when the scaled `Sigma_k` is not SPD.
pub fn full<
    T: Real,
    const J: usize,
    const B: usize,
    const D: usize,
    const P: usize,
    const N: usize,
>(
    library: &Library<T, J, B, D, P, N>,
    selected: &[usize],
    s: T,
    rule: Combine,
) -> Result<TransferInit<T, D>, TransferError> {
    check_scale(s)?;
    let (mean, cov) = combine(library, selected, rule)?;
    let m = max_entry(&cov);
    if !(m.finite() && m > T::zero()) {
        return Err(TransferError::NotPositiveDefinite);
    }
    let cov = cov * (s / m);
    if !is_spd(&cov) {
        return Err(TransferError::NotPositiveDefinite);
    }
    Ok(TransferInit { mean, cov })
}

/// The baseline `I_b = (lambda mu_N + (1 - lambda) mu_r, s I)` with `lambda` from the basis at phase 0.
///
/// # Errors
/// [`TransferError::EmptyLibrary`]; [`TransferError::BadInput`] for a non-finite `mu_r` or bad scale;
/// [`TransferError::Overflow`] when the mean is not finite.
pub fn baseline<
    T: Real,
    const J: usize,
    const B: usize,
    const D: usize,
    const P: usize,
    const N: usize,
>(
    library: &Library<T, J, B, D, P, N>,
    basis: &Basis<T, B>,
    mu_r: &SVector<T, D>,
    s: T,
) -> Result<TransferInit<T, D>, TransferError> {
    const { assert!(D == J * B, "D must equal J * B") };
    check_scale(s)?;
    if library.is_empty() {
        return Err(TransferError::EmptyLibrary);
    }
    if !all_finite(mu_r) {
        return Err(TransferError::BadInput);
    }
    let lambda = baseline_lambda(basis);
    let mut mu_n = SVector::<T, D>::zeros();
    for skill in library.skills() {
        mu_n += skill.promp.mean();
    }
    mu_n /= T::of(library.len() as f64);
    let mut mean = SVector::<T, D>::zeros();
    for j in 0..J {
        for b in 0..B {
            let i = j * B + b;
            mean[i] = lambda[b] * mu_n[i] + (T::one() - lambda[b]) * mu_r[i];
        }
    }
    if !all_finite(&mean) {
        return Err(TransferError::Overflow);
    }
    Ok(TransferInit {
        mean,
        cov: SMatrix::<T, D, D>::identity() * s,
    })
}

/// `lambda^b = psi_0^b / max(psi_0)`, the same for every joint.
pub fn baseline_lambda<T: Real, const B: usize>(basis: &Basis<T, B>) -> [T; B] {
    let (psi0, _) = basis.eval(T::zero());
    let mut m = psi0[0];
    for v in psi0 {
        if v > m {
            m = v;
        }
    }
    let mut out = [T::zero(); B];
    for b in 0..B {
        out[b] = psi0[b] / m;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ProMp, Skill};
    use nalgebra::{Matrix2, Vector2};

    type Lib = Library<f64, 1, 2, 2, 1, 4>;

    fn lib() -> Lib {
        let b = Basis::<f64, 2>::with_default_width(1.0).unwrap();
        let mut lib = Lib::new();
        let s1 = ProMp::new(
            b,
            Vector2::new(0.0, 2.0),
            Matrix2::new(1.0, 0.5, 0.5, 1.0),
            0.0,
        )
        .unwrap();
        let s2 = ProMp::new(
            b,
            Vector2::new(2.0, 0.0),
            Matrix2::new(3.0, 0.0, 0.0, 1.0),
            0.0,
        )
        .unwrap();
        lib.push(Skill {
            promp: s1,
            descriptor: [[0.0, 0.0]],
        })
        .unwrap();
        lib.push(Skill {
            promp: s2,
            descriptor: [[1.0, 0.0]],
        })
        .unwrap();
        lib
    }

    /// Hand-computed mixture: mu_k = (1, 1); the spread term (mu_i - mu_k)(mu_i - mu_k)^T is
    /// [[1, -1], [-1, 1]] for both skills, so Sigma_k = ([[1, .5], [.5, 1]] + [[3, 0], [0, 1]]) / 2
    /// + [[1, -1], [-1, 1]] = [[3, -0.75], [-0.75, 2]].
    #[test]
    fn moment_matched_mixture_by_hand() {
        let (m, c) = combine(&lib(), &[0, 1], Combine::Mixture).unwrap();
        assert_eq!(m, Vector2::new(1.0, 1.0));
        assert_eq!(c, Matrix2::new(3.0, -0.75, -0.75, 2.0));
        // The average leaves out the spread: ([[1, .5], [.5, 1]] + [[3, 0], [0, 1]]) / 2.
        let (ma, ca) = combine(&lib(), &[0, 1], Combine::Average).unwrap();
        assert_eq!(ma, Vector2::new(1.0, 1.0));
        assert_eq!(ca, Matrix2::new(2.0, 0.25, 0.25, 1.0));
        let (m1, c1) = combine(&lib(), &[1], Combine::Mixture).unwrap();
        assert_eq!(m1, Vector2::new(2.0, 0.0));
        assert_eq!(c1, Matrix2::new(3.0, 0.0, 0.0, 1.0));
    }

    /// The blend by hand on the same two skills: the average [[2, .25], [.25, 1]] plus `p` / 100 of
    /// the spread [[1, -1], [-1, 1]]; 0 % is the average and 100 % the mixture bit for bit; above
    /// 100 % is refused.
    #[test]
    fn blend_is_the_average_plus_a_share_of_the_spread() {
        let (m, c) = combine(&lib(), &[0, 1], Combine::Blend { percent: 25 }).unwrap();
        assert_eq!(m, Vector2::new(1.0, 1.0));
        assert_eq!(c, Matrix2::new(2.25, 0.0, 0.0, 1.25));
        for (p, rule) in [(0, Combine::Average), (100, Combine::Mixture)] {
            let (mb, cb) = combine(&lib(), &[0, 1], Combine::Blend { percent: p }).unwrap();
            let (mr, cr) = combine(&lib(), &[0, 1], rule).unwrap();
            assert_eq!((mb, cb), (mr, cr), "{p} %");
        }
        assert_eq!(
            combine(&lib(), &[0, 1], Combine::Blend { percent: 101 }),
            Err(TransferError::BadInput)
        );
        assert_eq!(
            full(&lib(), &[0, 1], 0.1, Combine::Blend { percent: 255 }),
            Err(TransferError::BadInput)
        );
    }

    #[test]
    fn full_transfer_scales_the_largest_entry_to_s() {
        let f = full(&lib(), &[0, 1], 0.3, Combine::Mixture).unwrap();
        assert!((f.cov[(0, 0)] - 0.3).abs() < 1e-15);
        assert!((f.cov[(0, 1)] + 0.075).abs() < 1e-15);
        let p = partial(&lib(), &[0, 1], 0.3).unwrap();
        assert_eq!(p.cov, Matrix2::identity() * 0.3);
        assert_eq!(p.mean, f.mean);
    }

    /// The largest entry of `Sigma_k` need not be its first: one skill with `Sigma = [[1, .5], [.5, 4]]`
    /// and `s = 0.2` gives `0.2 / 4 Sigma = [[0.05, 0.025], [0.025, 0.2]]`.
    #[test]
    fn full_transfer_scales_by_the_largest_entry_wherever_it_is() {
        let b = Basis::<f64, 2>::with_default_width(1.0).unwrap();
        let mut l = Lib::new();
        let promp = ProMp::new(b, Vector2::zeros(), Matrix2::new(1.0, 0.5, 0.5, 4.0), 0.0).unwrap();
        l.push(Skill {
            promp,
            descriptor: [[0.0, 0.0]],
        })
        .unwrap();
        let f = full(&l, &[0], 0.2, Combine::Average).unwrap();
        let want = Matrix2::new(0.05, 0.025, 0.025, 0.2);
        assert!((f.cov - want).amax() < 1e-16, "{}", f.cov);
    }

    /// `distance` is the Euclidean distance over both coordinates: a 3-4-5 triangle in each point.
    #[test]
    fn distance_uses_both_coordinates() {
        assert_eq!(distance(&[[0.0, 0.0]], &[[3.0, 4.0]]), 5.0);
        assert_eq!(distance(&[[0.0, 1.0]], &[[0.0, -1.0]]), 2.0);
        assert_eq!(
            distance(&[[1.0, 0.0], [0.0, 0.0]], &[[1.0, 0.0], [0.0, 2.0]]),
            2.0
        );
    }

    #[test]
    fn baseline_keeps_the_start_posture() {
        let l = lib();
        let b = Basis::<f64, 2>::with_default_width(1.0).unwrap();
        let lambda = baseline_lambda(&b);
        assert_eq!(lambda[0], 1.0);
        // psi_0 = (1, e^-0.5) / (1 + e^-0.5): lambda_1 = e^-0.5
        assert!((lambda[1] - (-0.5f64).exp()).abs() < 1e-15);
        let mu_r = Vector2::new(10.0, 10.0);
        let init = baseline(&l, &b, &mu_r, 0.1).unwrap();
        // mu_N = (1, 1); weight 0 keeps mu_N exactly, weight 1 mixes in mu_r
        assert_eq!(init.mean[0], 1.0);
        let l1 = lambda[1];
        assert!((init.mean[1] - (l1 + (1.0 - l1) * 10.0)).abs() < 1e-12);
        assert_eq!(init.cov, Matrix2::identity() * 0.1);
        // Two joints: weight j B + b mixes with lambda_b (mutation testing).
        let mut l2 = Library::<f64, 2, 2, 4, 1, 4>::new();
        let promp = ProMp::new(
            b,
            nalgebra::Vector4::new(1.0, 2.0, 3.0, 4.0),
            nalgebra::Matrix4::identity(),
            0.0,
        )
        .unwrap();
        l2.push(Skill {
            promp,
            descriptor: [[0.0, 0.0]],
        })
        .unwrap();
        let init = baseline(&l2, &b, &nalgebra::Vector4::zeros(), 0.1).unwrap();
        let want = nalgebra::Vector4::new(1.0, 2.0 * l1, 3.0, 4.0 * l1);
        assert!((init.mean - want).amax() < 1e-15, "{}", init.mean);
    }

    /// Every refusal says what is wrong, with its values.
    #[test]
    fn errors_name_their_cause() {
        use std::string::ToString;
        let cases = [
            (TransferError::BadK { k: 3, library: 2 }, "k = 3"),
            (TransferError::EmptyLibrary, "empty"),
            (TransferError::BadIndex { index: 9 }, "index 9"),
            (TransferError::BadInput, "non-finite"),
            (TransferError::NotPositiveDefinite, "not positive definite"),
            (TransferError::Overflow, "overflow"),
        ];
        for (e, want) in cases {
            let text = e.to_string();
            assert!(text.contains(want), "{e:?}: {text:?}");
        }
    }

    #[test]
    fn bad_k_and_inputs_are_errors() {
        let l = lib();
        assert_eq!(
            knn(&l, &[[0.0, 0.0]], 3),
            Err(TransferError::BadK { k: 3, library: 2 })
        );
        assert_eq!(
            knn(&l, &[[0.0, 0.0]], 0),
            Err(TransferError::BadK { k: 0, library: 2 })
        );
        assert_eq!(knn(&l, &[[f64::NAN, 0.0]], 1), Err(TransferError::BadInput));
        assert_eq!(
            combine(&l, &[5], Combine::Mixture),
            Err(TransferError::BadIndex { index: 5 })
        );
        assert_eq!(partial(&l, &[0], -1.0), Err(TransferError::BadInput));
        assert_eq!(partial(&l, &[0], 0.0), Err(TransferError::BadInput));
        // ties: both at distance 0.5 from x = 0.5; the lower index wins
        assert_eq!(knn(&l, &[[0.5, 0.0]], 1).unwrap().as_slice(), &[0]);
    }

    fn lib_of(means: [[f64; 2]; 2], descriptors: [[f64; 2]; 2]) -> Lib {
        let b = Basis::<f64, 2>::with_default_width(1.0).unwrap();
        let mut lib = Lib::new();
        for (m, d) in means.iter().zip(descriptors) {
            let promp = ProMp::new(b, Vector2::new(m[0], m[1]), Matrix2::identity(), 0.0).unwrap();
            lib.push(Skill {
                promp,
                descriptor: [d],
            })
            .unwrap();
        }
        lib
    }

    /// Means of +-1e200 combined into `Ok` with an infinite covariance, and the
    /// baseline of two means of 1e308 had a non-finite mean.
    #[test]
    fn overflowing_combinations_are_errors() {
        let l = lib_of([[1e200, 0.0], [-1e200, 0.0]], [[0.0, 0.0], [1.0, 0.0]]);
        assert_eq!(
            combine(&l, &[0, 1], Combine::Mixture),
            Err(TransferError::Overflow)
        );
        assert_eq!(
            full(&l, &[0, 1], 0.1, Combine::Mixture),
            Err(TransferError::Overflow)
        );
        // Partial transfer needs only the mean, (1e200 - 1e200) / 2 = 0: finite, so it is made.
        assert_eq!(partial(&l, &[0, 1], 0.1).unwrap().mean, Vector2::zeros());
        assert_eq!(
            combine(&l, &[0, 1], Combine::Average).unwrap().0,
            Vector2::zeros()
        );
        let l = lib_of([[1e308, 1e308], [1e308, 1e308]], [[0.0, 0.0], [1.0, 0.0]]);
        let b = Basis::<f64, 2>::with_default_width(1.0).unwrap();
        assert_eq!(
            baseline(&l, &b, &Vector2::zeros(), 0.1),
            Err(TransferError::Overflow)
        );
    }

    /// Distances whose squares overflow were all infinite, so k-NN took the lower
    /// index although it was the farther skill.
    #[test]
    fn huge_descriptors_are_ranked_by_their_true_distance() {
        let l = lib_of([[0.0, 0.0], [1.0, 1.0]], [[3e200, 0.0], [1e200, 0.0]]);
        let query = [[0.0, 0.0]];
        assert_eq!(knn(&l, &query, 1).unwrap().as_slice(), &[1]);
        assert_eq!(knn(&l, &query, 2).unwrap().as_slice(), &[1, 0]);
        assert_eq!(distance(&query, &[[1e200, 0.0]]), 1e200);
        assert_eq!(distance(&[[-1e308, 0.0]], &[[1e308, 0.0]]), f64::INFINITY);
        let d: f64 = distance(&[[3e200, 4e200]], &[[0.0, 0.0]]);
        assert!((d / 5e200 - 1.0).abs() < 1e-15, "{d:e}");
        // Both coordinates of both descriptors are scaled alike (mutation testing).
        let d: f64 = distance(&[[3e200, 0.0]], &[[0.0, 4e200]]);
        assert!((d / 5e200 - 1.0).abs() < 1e-15, "{d:e}");
        // Eight squares of coordinates near 6e307: the scale must bring each below 1/4 (a scale of
        // only 2^-511 leaves squares of 1e307 whose sum overflows), the distance 1.7e308 is finite.
        let d: f64 = distance(&[[6e307, 6e307]; 4], &[[0.0, 0.0]; 4]);
        assert!((d / (libm::sqrt(8.0) * 6e307) - 1.0).abs() < 1e-15, "{d:e}");
        // f32: the squares overflow from about 1.8e19 on.
        let d = distance::<f32, 1>(&[[3e20, 4e20]], &[[0.0, 0.0]]);
        assert!((d / 5e20 - 1.0).abs() < 1e-6, "{d:e}");
    }

    /// On ordinary descriptors the distance is the plain formula, bit for bit.
    #[test]
    fn ordinary_distances_are_the_plain_formula() {
        let mut rng = crate::Rng::from_seed(18);
        for _ in 0..200 {
            let a: [[f64; 2]; 8] = core::array::from_fn(|_| [rng.gaussian(), rng.gaussian()]);
            let b: [[f64; 2]; 8] = core::array::from_fn(|_| [rng.gaussian(), rng.gaussian()]);
            let mut s = 0.0;
            for (p, q) in a.iter().zip(&b) {
                let dx = p[0] - q[0];
                let dy = p[1] - q[1];
                s += dx * dx + dy * dy;
            }
            assert_eq!(distance(&a, &b).to_bits(), libm::sqrt(s).to_bits());
        }
    }
}
