//! Skills and the skill library (section III of the paper).
//!
//! A skill `S_i = (p(tau_i), T_i)` pairs a movement distribution — a [`ProMp`] — with a task descriptor
//! `T_i`: the 2-D object trajectory the movement causes, stored at `P` points. The library
//! `{S_1, …, S_n}` holds at most `N` skills in fixed storage (`heapless::Vec`), so it can live on a
//! microcontroller as well as on the host.

use crate::{ProMp, Real};

/// A 2-D object trajectory of `P` points `(x, y)`: the task descriptor `T`.
pub type Descriptor<T, const P: usize> = [[T; 2]; P];

/// A skill: a ProMP and the task descriptor of its effect.
#[derive(Debug, Clone, PartialEq)]
pub struct Skill<T, const J: usize, const B: usize, const D: usize, const P: usize> {
    /// The movement distribution `p(tau)`.
    pub promp: ProMp<T, J, B, D>,
    /// The task descriptor `T` (the object trajectory).
    pub descriptor: Descriptor<T, P>,
}

/// Why a library operation failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LibraryError {
    /// The library already holds `N` skills.
    Full,
    /// The descriptor holds a NaN or infinite coordinate.
    NonFiniteDescriptor,
}

impl core::fmt::Display for LibraryError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Full => write!(f, "skill library is full"),
            Self::NonFiniteDescriptor => write!(f, "task descriptor holds a non-finite coordinate"),
        }
    }
}

impl core::error::Error for LibraryError {}

/// A fixed-capacity skill library of at most `N` skills.
#[derive(Debug, Clone)]
pub struct Library<
    T,
    const J: usize,
    const B: usize,
    const D: usize,
    const P: usize,
    const N: usize,
> {
    skills: heapless::Vec<Skill<T, J, B, D, P>, N>,
}

impl<T: Real, const J: usize, const B: usize, const D: usize, const P: usize, const N: usize>
    Default for Library<T, J, B, D, P, N>
{
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real, const J: usize, const B: usize, const D: usize, const P: usize, const N: usize>
    Library<T, J, B, D, P, N>
{
    /// An empty library.
    pub const fn new() -> Self {
        Self {
            skills: heapless::Vec::new(),
        }
    }

    /// Add a skill, returning its index.
    ///
    /// # Errors
    /// [`LibraryError::Full`] at capacity, [`LibraryError::NonFiniteDescriptor`] for a bad descriptor.
    pub fn push(&mut self, skill: Skill<T, J, B, D, P>) -> Result<usize, LibraryError> {
        if skill.descriptor.iter().flatten().any(|v| !v.finite()) {
            return Err(LibraryError::NonFiniteDescriptor);
        }
        self.skills.push(skill).map_err(|_| LibraryError::Full)?;
        Ok(self.skills.len() - 1)
    }

    /// The skills, in insertion order (their index is their identity for tie-breaking).
    pub fn skills(&self) -> &[Skill<T, J, B, D, P>] {
        &self.skills
    }

    /// Number of skills.
    pub fn len(&self) -> usize {
        self.skills.len()
    }

    /// `true` when empty.
    pub fn is_empty(&self) -> bool {
        self.skills.is_empty()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // fixed, valid inputs
mod tests {
    use super::*;
    use crate::Basis;
    use nalgebra::{SMatrix, SVector};

    type S = Skill<f64, 1, 2, 2, 2>;

    fn skill(x: f64) -> S {
        let basis = Basis::with_default_width(1.0).unwrap();
        let promp = ProMp::new(basis, SVector::repeat(x), SMatrix::identity(), 0.0).unwrap();
        Skill {
            promp,
            descriptor: [[x, 0.0], [x, 1.0]],
        }
    }

    #[test]
    fn push_returns_each_skills_index_until_full() {
        let mut lib = Library::<f64, 1, 2, 2, 2, 3>::new();
        assert!(lib.is_empty());
        assert_eq!(lib.len(), 0);
        for i in 0..3 {
            assert_eq!(lib.push(skill(i as f64)), Ok(i));
            assert!(!lib.is_empty());
            assert_eq!(lib.len(), i + 1);
            assert_eq!(lib.skills()[i], skill(i as f64));
        }
        assert_eq!(lib.push(skill(9.0)), Err(LibraryError::Full));
        assert_eq!(lib.len(), 3);
    }

    #[test]
    fn a_non_finite_descriptor_is_refused_and_not_stored() {
        let mut lib = Library::<f64, 1, 2, 2, 2, 3>::default();
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut s = skill(1.0);
            s.descriptor[1][1] = bad;
            assert_eq!(lib.push(s), Err(LibraryError::NonFiniteDescriptor));
        }
        assert!(lib.is_empty());
    }

    #[test]
    fn errors_name_their_cause() {
        use std::string::ToString;
        assert!(LibraryError::Full.to_string().contains("full"));
        assert!(
            LibraryError::NonFiniteDescriptor
                .to_string()
                .contains("non-finite")
        );
    }
}
