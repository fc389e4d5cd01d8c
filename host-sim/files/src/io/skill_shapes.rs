//! Skill files of any shape: the format of [`crate::io::skill_file`] (same fields, checksum and
//! validation) for `J` joints, `B` basis functions per joint and `P` descriptor points of the
//! caller's choosing, where [`SkillFile::load`] reads the pusher's 3, 6 and 125 only.
//!
//! - [`from_skill`] / [`load`]: a typed skill `Skill<f64, J, B, D, P>` to a file and back;
//! - [`Shape`] and [`file()`]: a file from a shape known only at run time (what `reprise serve` writes
//!   for a client's own robot), validated as far as the values go.
//!
//! # Example
//! ```
//! use nalgebra::{SMatrix, SVector};
//! use reprise_core::{Basis, ProMp, Skill};
//! use reprise_files::io::skill_shapes;
//!
//! let basis = Basis::<f64, 4>::with_default_width(1.0)?;
//! let promp = ProMp::<f64, 2, 4, 8>::new(basis, SVector::zeros(), SMatrix::identity(), 0.0)?;
//! let skill = Skill { promp, descriptor: [[0.0, 0.0], [0.1, 0.2]] };
//! let dir = tempfile::tempdir()?;
//! let path = dir.path().join("skill.json");
//! skill_shapes::from_skill(
//!     "two joints",
//!     &skill,
//!     reprise_files::io::skill_file::Estimator::Reps,
//! )
//! .save(&path)?;
//! let (_file, back) = skill_shapes::load::<2, 4, 8, 2>(&path)?;
//! assert_eq!(back, skill);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::io::skill_file::{self, Estimator, FORMAT, SkillFile, VERSION};
use anyhow::{Context, Result, ensure};
use reprise_core::Skill;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The ProMP shape and basis of a skill file, known at run time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Shape {
    /// Joints `J`.
    pub joints: usize,
    /// Basis functions per joint `B` (at least 2).
    pub basis_per_joint: usize,
    /// Basis width `h` in phase units.
    pub basis_width: f64,
    /// Movement duration in seconds.
    pub duration_s: f64,
    /// Observation variance `sigma_y^2`.
    pub obs_var: f64,
}

impl Shape {
    /// A shape with the default basis width `1 / (B - 1)` (as
    /// [`reprise_core::Basis::with_default_width`]).
    pub fn with_default_width(
        joints: usize,
        basis_per_joint: usize,
        duration_s: f64,
        obs_var: f64,
    ) -> Self {
        Self {
            joints,
            basis_per_joint,
            basis_width: 1.0 / (basis_per_joint.max(2) - 1) as f64,
            duration_s,
            obs_var,
        }
    }

    /// The number of weights, `J B` (saturating: a product past `usize::MAX` is no real count).
    pub fn weights(&self) -> usize {
        self.joints.saturating_mul(self.basis_per_joint)
    }

    /// Check the shape against `weights` parameters.
    ///
    /// # Errors
    /// Naming the field: no joints, fewer than two basis functions, a count past a skill file's
    /// (`u32`), `J B != weights`, a width or duration that is not finite and positive, a negative
    /// or non-finite observation variance.
    pub fn validate(&self, weights: usize) -> Result<()> {
        ensure!(self.joints >= 1, "field `joints` must be at least 1");
        ensure!(
            self.basis_per_joint >= 2,
            "field `basis_per_joint` must be at least 2, got {}",
            self.basis_per_joint
        );
        for (field, n) in [
            ("joints", self.joints),
            ("basis_per_joint", self.basis_per_joint),
        ] {
            ensure!(
                u32::try_from(n).is_ok(),
                "field `{field}` is too large for a skill file, got {n}"
            );
        }
        ensure!(
            self.weights() == weights,
            "`joints` x `basis_per_joint` = {} x {} = {} but there are {weights} weights",
            self.joints,
            self.basis_per_joint,
            self.weights()
        );
        ensure!(
            self.basis_width.is_finite() && self.basis_width > 0.0,
            "field `basis_width` must be finite and positive, got {}",
            self.basis_width
        );
        ensure!(
            self.duration_s.is_finite() && self.duration_s > 0.0,
            "field `duration_s` must be finite and positive, got {}",
            self.duration_s
        );
        ensure!(
            self.obs_var.is_finite() && self.obs_var >= 0.0,
            "field `obs_var` must be finite and non-negative, got {}",
            self.obs_var
        );
        Ok(())
    }
}

/// The skill file of a typed skill whose covariance came from `estimator`.
pub fn from_skill<const J: usize, const B: usize, const D: usize, const P: usize>(
    name: &str,
    skill: &Skill<f64, J, B, D, P>,
    estimator: Estimator,
) -> SkillFile {
    SkillFile::from_typed(name, skill, estimator)
}

/// A skill file from run-time values: the shape, the weight mean and covariance (row by row), a
/// descriptor of any number of points (possibly none) and where the covariance came from.
///
/// # Errors
/// An invalid shape, sizes that disagree with it, non-finite values (with their index), or a
/// covariance that is not exactly symmetric.
pub fn file(
    name: &str,
    shape: &Shape,
    mean: &[f64],
    cov: &[Vec<f64>],
    descriptor: &[[f64; 2]],
    estimator: Estimator,
) -> Result<SkillFile> {
    shape.validate(mean.len())?;
    let file = SkillFile {
        format: FORMAT.into(),
        version: VERSION,
        name: name.into(),
        joints: u32::try_from(shape.joints).context("field `joints` is too large")?,
        basis_per_joint: u32::try_from(shape.basis_per_joint)
            .context("field `basis_per_joint` is too large")?,
        basis_width: shape.basis_width,
        duration_s: shape.duration_s,
        obs_var: shape.obs_var,
        estimator: Some(estimator),
        dataset: None,
        provenance: None,
        mean: mean.to_vec(),
        cov: cov.to_vec(),
        descriptor: descriptor.to_vec(),
        checksum: String::new(),
    };
    skill_file::check_values(&file, mean.len(), descriptor.len())?;
    Ok(SkillFile {
        checksum: file.compute_checksum(),
        ..file
    })
}

/// Validate a file as a skill of `J` joints, `B` basis functions, `D = J B` weights and `P`
/// descriptor points.
///
/// # Errors
/// As [`SkillFile::to_skill`]: the field that is wrong (format, version, dataset, provenance,
/// estimator, shape, a non-finite value, an asymmetric or indefinite covariance, bad basis
/// parameters, a wrong checksum). Only the current version is read.
pub fn to_skill<const J: usize, const B: usize, const D: usize, const P: usize>(
    f: &SkillFile,
) -> Result<Skill<f64, J, B, D, P>> {
    f.check_fields()?;
    ensure!(
        f.version == VERSION,
        "field `version` is {}, this program reads version {VERSION}",
        f.version
    );
    skill_file::typed(f)
}

/// Load and validate a skill file of the given shape.
///
/// # Errors
/// Unreadable file, one larger than a skill file of this shape can be (the pusher's cap,
/// [`skill_file::MAX_FILE_BYTES`], or 64 bytes per number of the shape when that is more),
/// malformed JSON, or any error of [`to_skill`], naming the file.
pub fn load<const J: usize, const B: usize, const D: usize, const P: usize>(
    path: &Path,
) -> Result<(SkillFile, Skill<f64, J, B, D, P>)> {
    let numbers = (D * D + D + 2 * P) as u64;
    let cap = skill_file::MAX_FILE_BYTES.max(64 * numbers);
    let text = crate::io::read_capped(path, cap, "skill file")?;
    let file: SkillFile = serde_json::from_str(&text)
        .with_context(|| format!("skill file {} is not a valid skill JSON", path.display()))?;
    let skill =
        to_skill(&file).with_context(|| format!("skill file {} is invalid", path.display()))?;
    Ok((file, skill))
}

/// The largest skill file [`read`] takes: every number of the widest ProMP the robot files allow
/// (8 joints x 16 basis functions) and a descriptor of 4,096 points, at 64 bytes a number.
pub const MAX_ANY_SHAPE_BYTES: u64 = 64 * (128 * 128 + 128 + 2 * 4096);

/// Read a skill file of any shape, untyped: parsed, not yet checked against a shape (see
/// [`to_promp`]).
///
/// # Errors
/// An unreadable file, one over [`MAX_ANY_SHAPE_BYTES`], or one that is not skill JSON.
pub fn read(path: &Path) -> Result<SkillFile> {
    let text = crate::io::read_capped(path, MAX_ANY_SHAPE_BYTES, "skill file")?;
    serde_json::from_str(&text)
        .with_context(|| format!("skill file {} is not a valid skill JSON", path.display()))
}

/// The ProMP of a skill file of `J` joints and `B` basis functions (its descriptor of any length),
/// checked as [`load`] checks a skill: fields, version, values and checksum.
///
/// # Errors
/// A file of another shape (naming the field and both values), or one that fails a check.
pub fn to_promp<const J: usize, const B: usize, const D: usize>(
    f: &SkillFile,
) -> Result<reprise_core::ProMp<f64, J, B, D>> {
    f.check_fields()?;
    ensure!(
        f.version == VERSION,
        "field `version` is {}, this program reads version {VERSION}",
        f.version
    );
    skill_file::typed_promp(f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{SMatrix, SVector};
    use reprise_core::{Basis, ProMp};

    fn example() -> Skill<f64, 2, 3, 6, 4> {
        let basis = Basis::<f64, 3>::with_default_width(1.5).unwrap();
        let mean = SVector::<f64, 6>::from_fn(|i, _| 0.1 * i as f64);
        let mut cov = SMatrix::<f64, 6, 6>::identity() * 0.02;
        cov[(0, 3)] = 0.005;
        cov[(3, 0)] = 0.005;
        let promp = ProMp::new(basis, mean, cov, 1e-4).unwrap();
        Skill {
            promp,
            descriptor: [[0.0, 0.1], [0.2, 0.3], [0.4, 0.5], [0.6, 0.7]],
        }
    }

    #[test]
    fn a_typed_skill_round_trips_bit_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.json");
        from_skill("t", &example(), Estimator::Reps)
            .save(&p)
            .unwrap();
        let (_, back) = load::<2, 3, 6, 4>(&p).unwrap();
        assert_eq!(back, example());
    }

    #[test]
    fn a_run_time_file_equals_the_typed_one() {
        let s = example();
        let typed = from_skill("t", &s, Estimator::Reps);
        let shape = Shape {
            joints: 2,
            basis_per_joint: 3,
            basis_width: s.promp.basis().width(),
            duration_s: 1.5,
            obs_var: 1e-4,
        };
        let made = file(
            "t",
            &shape,
            &typed.mean,
            &typed.cov,
            &typed.descriptor,
            Estimator::Reps,
        )
        .unwrap();
        assert_eq!(made, typed);
        assert_eq!(
            Shape::with_default_width(2, 3, 1.5, 1e-4).basis_width,
            s.promp.basis().width()
        );
    }

    #[test]
    fn each_defect_is_named() {
        let typed = from_skill("t", &example(), Estimator::Reps);
        let shape = Shape::with_default_width(2, 3, 1.5, 0.0);
        let err = |shape: Shape, f: fn(&mut SkillFile)| {
            let mut g = typed.clone();
            f(&mut g);
            format!(
                "{:#}",
                file("t", &shape, &g.mean, &g.cov, &g.descriptor, Estimator::Reps).unwrap_err()
            )
        };
        assert!(err(Shape { joints: 3, ..shape }, |_| {}).contains("3 x 3 = 9 but there are 6"));
        assert!(
            err(
                Shape {
                    basis_per_joint: 1,
                    ..shape
                },
                |_| {}
            )
            .contains("`basis_per_joint` must be at least 2")
        );
        // a count whose product wraps around ((2^63 + 1) x 2 = 2 in release) is refused by name
        for (joints, basis_per_joint, field) in [
            ((1 << 63) + 1, 2, "`joints` is too large"),
            (2, usize::MAX, "`basis_per_joint` is too large"),
            (1 << 32, 2, "`joints` is too large"),
        ] {
            let big = Shape {
                joints,
                basis_per_joint,
                ..shape
            };
            let e = format!("{:#}", big.validate(2).unwrap_err());
            assert!(e.contains(field), "{e}");
        }
        assert!(err(shape, |g| g.cov[2][1] = 0.5).contains("not symmetric"));
        assert!(err(shape, |g| g.mean[4] = f64::NAN).contains("`mean[4]`"));
        assert!(err(shape, |g| g.cov[1].push(0.0)).contains("row 1 has 7"));
        // the typed reader: shape and checksum
        let e = format!("{:#}", to_skill::<3, 2, 6, 4>(&typed).unwrap_err());
        assert!(e.contains("`joints` is 2, expected 3"), "{e}");
        let mut g = typed.clone();
        g.mean[0] = 5.0;
        let e = format!("{:#}", to_skill::<2, 3, 6, 4>(&g).unwrap_err());
        assert!(e.contains("checksum"), "{e}");
        // the fields besides the numbers are checked as for the pusher's files (checksum
        // recomputed, so that only the field is wrong)
        let refused = |edit: &dyn Fn(&mut SkillFile), needle: &str| {
            let mut g = typed.clone();
            edit(&mut g);
            g.checksum = g.compute_checksum();
            let e = format!("{:#}", to_skill::<2, 3, 6, 4>(&g).unwrap_err());
            assert!(e.contains(needle), "{e}");
        };
        refused(
            &|g| g.dataset = Some(String::new()),
            "field `dataset` is \"\"",
        );
        refused(
            &|g| g.estimator = Some(Estimator::MaximumLikelihood { floor: -1.0 }),
            "floor",
        );
    }
}
