//! The skill file: a learned or library skill as validated JSON.
//!
//! ```json
//! {
//!   "format": "reprise-skill", "version": 2, "name": "A-3",
//!   "joints": 3, "basis_per_joint": 6, "basis_width": 0.2, "duration_s": 5.0,
//!   "obs_var": 0.0001,
//!   "estimator": {"kind": "inverse-wishart", "prior_weight": 8.0, "prior_variance": 0.01},
//!   "dataset": "A",
//!   "provenance": {"kind": "demonstrations", "demos": ["demo-1.csv", ...], "descriptor": "..."},
//!   "mean": [18 weights, joint-major: w[j * 6 + b], radians],
//!   "cov":  [18 rows of 18],
//!   "descriptor": [125 points [x, y] of the object trajectory, metres, every 40 ms],
//!   "checksum": "fnv1a64:0123456789abcdef"
//! }
//! ```
//!
//! `estimator` says where `cov` came from ([`Estimator`]): fitted to demonstrations by
//! `"maximum-likelihood"` (with its `floor`) or `"inverse-wishart"` (with `prior_weight` and
//! `prior_variance`; `reprise_core::promp` states the maths), or `{"kind": "reps"}`, the final search
//! distribution of a learning run. Version 1 files (before the field existed) still load; their
//! estimator is unknown ([`SkillFile::estimator`] is `None`).
//!
//! `dataset` (version 2) names the scene the skill was made in (`"A"` or `"B"`: where the
//! movement starts and where the cylinder is), so that a skill is not used in another dataset's
//! library; `provenance` ([`Provenance`]) says where the skill came from — demonstrations (which
//! files, how the descriptor was obtained), learning (target, initialisation, sources with their
//! checksums, iterations, samples, seed, final reward) or a re-projection onto the host's basis —
//! so that a library keeps its history. Both are optional in the file format; what a skill must
//! carry to be used by the pusher is checked by `sim::plausible`, which refuses a skill without
//! a `dataset` (all version-1 files) with a message saying how to refit it.
//!
//! Files are at most [`MAX_FILE_BYTES`] long (a skill with a long provenance is about 30 KiB);
//! a longer file is refused before it is read.
//!
//! The checksum is FNV-1a (64 bit) over the name's UTF-8 bytes, then the little-endian bytes of
//! `joints`, `basis_per_joint` (u32) and the IEEE-754 bit patterns of every number in the order above
//! (`basis_width`, `duration_s`, `obs_var`, in version 2 the estimator's kind (UTF-8) and its numbers,
//! the dataset's name and the provenance as compact JSON (UTF-8) when present,
//! then `mean`, `cov` row by row, `descriptor` point by point).
//! It is independent of JSON formatting, and `serde_json` writes `f64` so that it reads back
//! bit-exactly. Loading validates everything: format and version, shapes, finite values, a
//! symmetric positive-definite covariance, the basis parameters, and the checksum; every error names
//! the file and the field.

use crate::{BASIS, DESCRIPTOR_POINTS, HostSkill, JOINTS, WEIGHTS};
use anyhow::{Context, Result, bail, ensure};
use nalgebra::{SMatrix, SVector};
use reprise_core::{Basis, ProMp, Skill};
use reprise_learn::Algorithm;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` field of every skill file.
pub const FORMAT: &str = "reprise-skill";
/// The version this program writes.
pub const VERSION: u32 = 2;
/// The oldest version this program reads (no `estimator` field).
pub const OLDEST_VERSION: u32 = 1;
/// The longest skill file this program reads (bytes).
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// A skill that another skill was made from: its name and checksum (the `checksum` field of its
/// file, or of the built-in skill's file, `reprise skill builtin`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Source {
    /// The skill's name, e.g. `A-5` or `learned A-3 partial k=2 seed=1`.
    pub name: String,
    /// Its checksum, `fnv1a64:…`.
    pub checksum: String,
}

/// Where a skill came from (the `provenance` field, version 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Provenance {
    /// Fitted to demonstrations (`reprise skill fit`, or the built-in scripted demonstrations).
    Demonstrations {
        /// The demonstrations: file names, or `built-in A-3 (5 scripted)`.
        demos: Vec<String>,
        /// How the descriptor was obtained: `executed mean` or the path file it was read from.
        descriptor: String,
    },
    /// Learned (`reprise learn`, `reprise serve`, `reprise lifelong`).
    Learned {
        /// The target: `task 3`, or `path FILE (fnv1a64:…)`.
        target: String,
        /// The initialisation: `baseline`, `partial` or `full`.
        init: String,
        /// The `k` of k-NN.
        k: usize,
        /// The source skills the initial distribution was made from (nearest first; the whole
        /// library for the baseline).
        sources: Vec<Source>,
        /// Iterations.
        iterations: usize,
        /// Samples per iteration.
        samples: usize,
        /// The learner; absent for REPS, the paper's (whose files stay as they were).
        #[serde(default, skip_serializing_if = "Algorithm::is_reps")]
        learner: Algorithm,
        /// REPS's KL bound (recorded, not used, by CMA-ES).
        epsilon: f64,
        /// Initial covariance scale `s`.
        scale: f64,
        /// Seed.
        seed: u64,
        /// Reward (`-cost`) of the learned mean on its target.
        final_reward: f64,
    },
    /// Re-projected onto the host's basis from a skill of another basis width.
    Reprojected {
        /// The original skill.
        from: Source,
        /// The original's basis width.
        basis_width: f64,
        /// The largest change of the mean trajectory (rad) the re-projection made.
        max_change_rad: f64,
    },
}

impl Provenance {
    /// The same provenance with the outcome of a `learned` one: its `final_reward` and the
    /// `iterations` it ran (fewer than asked when a stop rule ended it: the run of that many
    /// iterations without the rule is the same run).
    #[must_use]
    pub fn with_outcome(mut self, reward: f64, ran: usize) -> Self {
        if let Provenance::Learned {
            final_reward,
            iterations,
            ..
        } = &mut self
        {
            *final_reward = reward;
            *iterations = ran;
        }
        self
    }
}

/// How a skill's covariance was obtained (the `estimator` field, see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Estimator {
    /// Fitted to demonstrations by maximum likelihood, `S / M + floor I`.
    MaximumLikelihood {
        /// The floor added to the diagonal.
        floor: f64,
    },
    /// Fitted to demonstrations by the Normal-inverse-Wishart posterior mean.
    InverseWishart {
        /// `nu`, the prior's strength in demonstrations.
        prior_weight: f64,
        /// `sigma_0^2`, the prior variance of every weight (rad²).
        prior_variance: f64,
    },
    /// The final search distribution of a REPS run.
    Reps,
}

impl Estimator {
    /// The core estimator, for the kinds that fit demonstrations (`None` for [`Estimator::Reps`]).
    pub fn fitting(&self) -> Option<reprise_core::CovarianceEstimator<f64>> {
        use reprise_core::CovarianceEstimator as C;
        match *self {
            Self::MaximumLikelihood { floor } => Some(C::MaximumLikelihood { floor }),
            Self::InverseWishart {
                prior_weight,
                prior_variance,
            } => Some(C::InverseWishart {
                prior_weight,
                prior_variance,
            }),
            Self::Reps => None,
        }
    }

    /// The kind's name as written in the file.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::MaximumLikelihood { .. } => "maximum-likelihood",
            Self::InverseWishart { .. } => "inverse-wishart",
            Self::Reps => "reps",
        }
    }

    /// The numbers of the kind, in the file's order.
    fn numbers(&self) -> Vec<f64> {
        match *self {
            Self::MaximumLikelihood { floor } => vec![floor],
            Self::InverseWishart {
                prior_weight,
                prior_variance,
            } => vec![prior_weight, prior_variance],
            Self::Reps => Vec::new(),
        }
    }

    /// Finite hyperparameters in range.
    ///
    /// # Errors
    /// Naming the field.
    pub fn validate(&self) -> Result<()> {
        if let Some(e) = self.fitting() {
            e.validate().map_err(|_| {
                anyhow::anyhow!(
                    "field `estimator` ({}) has hyperparameters out of range: {:?} (the floor must \
                     be finite and >= 0, prior_weight and prior_variance finite and > 0)",
                    self.kind(),
                    self.numbers()
                )
            })?;
        }
        Ok(())
    }
}

impl From<reprise_core::CovarianceEstimator<f64>> for Estimator {
    fn from(e: reprise_core::CovarianceEstimator<f64>) -> Self {
        use reprise_core::CovarianceEstimator as C;
        match e {
            C::MaximumLikelihood { floor } => Self::MaximumLikelihood { floor },
            C::InverseWishart {
                prior_weight,
                prior_variance,
            } => Self::InverseWishart {
                prior_weight,
                prior_variance,
            },
        }
    }
}

impl Provenance {
    /// Finite numbers (JSON cannot hold others, and the checksum covers them).
    ///
    /// # Errors
    /// Naming the field.
    pub fn validate(&self) -> Result<()> {
        let numbers: &[(&str, f64)] = match self {
            Self::Demonstrations { .. } => &[],
            Self::Learned {
                epsilon,
                scale,
                final_reward,
                ..
            } => &[
                ("epsilon", *epsilon),
                ("scale", *scale),
                ("final_reward", *final_reward),
            ],
            Self::Reprojected {
                basis_width,
                max_change_rad,
                ..
            } => &[
                ("basis_width", *basis_width),
                ("max_change_rad", *max_change_rad),
            ],
        };
        for (name, v) in numbers {
            ensure!(v.is_finite(), "field `provenance.{name}` is not finite");
        }
        Ok(())
    }
}

/// A skill file's contents (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkillFile {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`].
    pub version: u32,
    /// A human-readable name, e.g. `A-3` or `learned A-3 full k=2`.
    pub name: String,
    /// Joints (must be 3).
    pub joints: u32,
    /// Basis functions per joint (must be 6).
    pub basis_per_joint: u32,
    /// Basis width `h` (phase units).
    pub basis_width: f64,
    /// Movement duration in seconds.
    pub duration_s: f64,
    /// Observation variance `sigma_y^2`.
    pub obs_var: f64,
    /// Where `cov` came from (version 2; absent in version 1 files).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimator: Option<Estimator>,
    /// The dataset whose scene the skill was made in, `A` or `B` (version 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dataset: Option<String>,
    /// Where the skill came from (version 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<Provenance>,
    /// Weight mean `mu_w`.
    pub mean: Vec<f64>,
    /// Weight covariance `Sigma_w`, row by row.
    pub cov: Vec<Vec<f64>>,
    /// Task descriptor: object trajectory points.
    pub descriptor: Vec<[f64; 2]>,
    /// `fnv1a64:<16 hex digits>`.
    pub checksum: String,
}

impl SkillFile {
    /// The file for a skill whose covariance came from `estimator`.
    pub fn from_skill(name: &str, skill: &HostSkill, estimator: Estimator) -> Self {
        Self::from_typed(name, skill, estimator)
    }

    /// The file for a skill of any shape (`J` joints, `B` basis functions per joint, `D = J B`
    /// weights, `P` descriptor points) whose covariance came from `estimator`.
    pub fn from_typed<const J: usize, const B: usize, const D: usize, const P: usize>(
        name: &str,
        skill: &Skill<f64, J, B, D, P>,
        estimator: Estimator,
    ) -> Self {
        let p = &skill.promp;
        let mut file = Self {
            format: FORMAT.into(),
            version: VERSION,
            name: name.into(),
            joints: J as u32,
            basis_per_joint: B as u32,
            basis_width: p.basis().width(),
            duration_s: p.basis().duration(),
            obs_var: p.obs_var(),
            estimator: Some(estimator),
            dataset: None,
            provenance: None,
            mean: p.mean().iter().copied().collect(),
            cov: (0..D)
                .map(|r| (0..D).map(|c| p.cov()[(r, c)]).collect())
                .collect(),
            descriptor: skill.descriptor.to_vec(),
            checksum: String::new(),
        };
        file.checksum = file.compute_checksum();
        file
    }

    /// The same file, made in `dataset`'s scene (checksum updated).
    #[must_use]
    pub fn in_dataset(mut self, dataset: &str) -> Self {
        self.dataset = Some(dataset.to_string());
        self.checksum = self.compute_checksum();
        self
    }

    /// The same file with `provenance` (checksum updated).
    #[must_use]
    pub fn with_provenance(mut self, provenance: Provenance) -> Self {
        self.provenance = Some(provenance);
        self.checksum = self.compute_checksum();
        self
    }

    /// This file as the source of another skill.
    pub fn source(&self) -> Source {
        Source {
            name: self.name.clone(),
            checksum: self.checksum.clone(),
        }
    }

    /// The checksum of the contents (see the module docs).
    pub fn compute_checksum(&self) -> String {
        let mut h = reprise_core::Fnv1a64::new();
        h.write(self.name.as_bytes());
        h.write(&self.joints.to_le_bytes());
        h.write(&self.basis_per_joint.to_le_bytes());
        for v in [self.basis_width, self.duration_s, self.obs_var] {
            h.write(&v.to_bits().to_le_bytes());
        }
        if let Some(e) = &self.estimator {
            h.write(e.kind().as_bytes());
            for v in e.numbers() {
                h.write(&v.to_bits().to_le_bytes());
            }
        }
        if let Some(d) = &self.dataset {
            h.write(d.as_bytes());
        }
        if let Some(p) = &self.provenance {
            h.write(serde_json::to_string(p).unwrap_or_default().as_bytes());
        }
        let numbers = self
            .mean
            .iter()
            .copied()
            .chain(self.cov.iter().flatten().copied())
            .chain(self.descriptor.iter().flatten().copied());
        for v in numbers {
            h.write(&v.to_bits().to_le_bytes());
        }
        format!("fnv1a64:{:016x}", h.digest())
    }

    /// Validate and convert to a skill.
    ///
    /// # Errors
    /// Names the field that is wrong: format, version, shape, non-finite value (with its index),
    /// covariance not symmetric positive definite, bad basis parameters, checksum mismatch.
    pub fn to_skill(&self) -> Result<HostSkill> {
        self.check_fields()?;
        typed::<JOINTS, BASIS, WEIGHTS, DESCRIPTOR_POINTS>(self)
    }

    /// The fields besides the numbers, for a file of any shape (`crate::io::skill_shapes` too):
    /// format, version, the fields each version has, the dataset's name, the provenance, the
    /// estimator and its hyperparameters.
    ///
    /// # Errors
    /// Naming the field that is wrong.
    pub(crate) fn check_fields(&self) -> Result<()> {
        ensure!(
            self.format == FORMAT,
            "field `format` is {:?}, expected {FORMAT:?}",
            self.format
        );
        ensure!(
            (OLDEST_VERSION..=VERSION).contains(&self.version),
            "field `version` is {}, this program reads versions {OLDEST_VERSION}-{VERSION}",
            self.version
        );
        if self.version == 1 {
            ensure!(
                self.dataset.is_none(),
                "field `dataset` does not exist in version 1 files"
            );
            ensure!(
                self.provenance.is_none(),
                "field `provenance` does not exist in version 1 files"
            );
        }
        if let Some(d) = &self.dataset {
            ensure!(
                !d.is_empty() && d.len() <= 16,
                "field `dataset` is {d:?}: a dataset's name of 1-16 characters"
            );
        }
        if let Some(p) = &self.provenance {
            p.validate()?;
        }
        match (&self.estimator, self.version) {
            (Some(_), 1) => bail!("field `estimator` does not exist in version 1 files"),
            (None, v) if v >= 2 => {
                bail!("field `estimator` is missing (required from version 2 on)")
            }
            (Some(e), _) => e.validate()?,
            (None, _) => {}
        }
        Ok(())
    }

    /// Load and validate a skill file.
    ///
    /// # Errors
    /// Unreadable file, malformed JSON, or any validation error of [`SkillFile::to_skill`], each
    /// naming the file.
    pub fn load(path: &Path) -> Result<(Self, HostSkill)> {
        let text = crate::io::read_capped(path, MAX_FILE_BYTES, "skill file")?;
        let file: Self = serde_json::from_str(&text)
            .with_context(|| format!("skill file {} is not a valid skill JSON", path.display()))?;
        let skill = file
            .to_skill()
            .with_context(|| format!("skill file {} is invalid", path.display()))?;
        Ok((file, skill))
    }

    /// Write the file atomically (pretty JSON).
    ///
    /// # Errors
    /// When the destination cannot be written.
    pub fn save(&self, path: &Path) -> Result<()> {
        let mut text = serde_json::to_string_pretty(self).context("cannot serialise skill")?;
        text.push('\n');
        crate::io::atomic::write(path, text.as_bytes())
    }
}

/// The skill of `J` joints, `B` basis functions, `D = J B` weights and `P` descriptor points that
/// `f` holds, after the checks of its numbers: the shape, [`check_values`], the checksum, the basis
/// and a positive-definite covariance (the fields besides the numbers are
/// [`SkillFile::check_fields`]'s). The one conversion of the pusher's files and of any shape's
/// (`crate::io::skill_shapes`).
///
/// # Errors
/// Naming the field that is wrong.
pub(crate) fn typed<const J: usize, const B: usize, const D: usize, const P: usize>(
    f: &SkillFile,
) -> Result<Skill<f64, J, B, D, P>> {
    check_shape::<J, B>(f)?;
    check_values(f, D, P)?;
    let promp = typed_promp::<J, B, D>(f)?;
    let mut descriptor = [[0.0; 2]; P];
    descriptor.copy_from_slice(&f.descriptor);
    Ok(Skill { promp, descriptor })
}

/// The ProMP of a file of `J` joints and `B` basis functions, whatever its descriptor's length:
/// the shape, the values ([`check_values`]) and the checksum checked.
pub(crate) fn typed_promp<const J: usize, const B: usize, const D: usize>(
    f: &SkillFile,
) -> Result<ProMp<f64, J, B, D>> {
    check_shape::<J, B>(f)?;
    check_values(f, D, f.descriptor.len())?;
    let checksum = f.compute_checksum();
    ensure!(
        f.checksum == checksum,
        "field `checksum` is {:?} but the contents hash to {checksum:?} (file corrupted or edited)",
        f.checksum
    );
    let basis = Basis::<f64, B>::new(f.basis_width, f.duration_s)
        .map_err(|e| anyhow::anyhow!("fields `basis_width`/`duration_s`: {e}"))?;
    let mean = SVector::<f64, D>::from_iterator(f.mean.iter().copied());
    let cov = SMatrix::<f64, D, D>::from_fn(|r, c| f.cov[r][c]);
    ProMp::<f64, J, B, D>::new(basis, mean, cov, f.obs_var)
        .map_err(|e| anyhow::anyhow!("fields `mean`/`cov`/`obs_var`: {e}"))
}

fn check_shape<const J: usize, const B: usize>(f: &SkillFile) -> Result<()> {
    ensure!(
        f.joints as usize == J,
        "field `joints` is {}, expected {J}",
        f.joints
    );
    ensure!(
        f.basis_per_joint as usize == B,
        "field `basis_per_joint` is {}, expected {B}",
        f.basis_per_joint
    );
    Ok(())
}

/// Sizes, finiteness and symmetry of a file of `d` weights and `p` descriptor points (this file
/// format for any shape, `crate::io::skill_shapes` included).
pub(crate) fn check_values(f: &SkillFile, d: usize, p: usize) -> Result<()> {
    ensure!(
        f.mean.len() == d,
        "field `mean` has {} entries, expected {d}",
        f.mean.len()
    );
    ensure!(
        f.cov.len() == d,
        "field `cov` has {} rows, expected {d}",
        f.cov.len()
    );
    for (r, row) in f.cov.iter().enumerate() {
        ensure!(
            row.len() == d,
            "field `cov` row {r} has {} entries, expected {d}",
            row.len()
        );
    }
    ensure!(
        f.descriptor.len() == p,
        "field `descriptor` has {} points, expected {p}",
        f.descriptor.len()
    );
    if let Some(i) = f.mean.iter().position(|v| !v.is_finite()) {
        bail!("field `mean[{i}]` is not finite");
    }
    for (r, row) in f.cov.iter().enumerate() {
        if let Some(c) = row.iter().position(|v| !v.is_finite()) {
            bail!("field `cov[{r}][{c}]` is not finite");
        }
    }
    if let Some(i) = f
        .descriptor
        .iter()
        .position(|p| !p.iter().all(|v| v.is_finite()))
    {
        bail!("field `descriptor[{i}]` is not finite");
    }
    for r in 0..d {
        for c in 0..r {
            ensure!(
                f.cov[r][c] == f.cov[c][r],
                "field `cov` is not symmetric: cov[{r}][{c}] = {} but cov[{c}][{r}] = {}",
                f.cov[r][c],
                f.cov[c][r]
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example() -> HostSkill {
        let basis = Basis::<f64, BASIS>::with_default_width(crate::DURATION_S).unwrap();
        let mean = SVector::<f64, WEIGHTS>::from_fn(|i, _| 0.1 * i as f64 - 0.7);
        let mut cov = SMatrix::<f64, WEIGHTS, WEIGHTS>::identity() * 0.01;
        cov[(0, 1)] = 0.002;
        cov[(1, 0)] = 0.002;
        let promp = ProMp::new(basis, mean, cov, 1e-4).unwrap();
        let descriptor = core::array::from_fn(|i| [0.5 + 0.001 * i as f64, 0.3]);
        HostSkill { promp, descriptor }
    }

    #[test]
    fn round_trips_bit_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.json");
        let skill = example();
        let est = Estimator::InverseWishart {
            prior_weight: 2.0,
            prior_variance: 0.01,
        };
        SkillFile::from_skill("t", &skill, est).save(&path).unwrap();
        let (file, back) = SkillFile::load(&path).unwrap();
        assert_eq!(back, skill);
        assert_eq!(file.estimator, Some(est));
    }

    /// A version-1 file (no `estimator`, checksum without it) still loads, with an unknown estimator.
    #[test]
    fn version_1_files_still_load() {
        let mut f = SkillFile::from_skill("t", &example(), Estimator::Reps);
        f.version = 1;
        f.estimator = None;
        f.checksum = f.compute_checksum();
        let text = serde_json::to_string(&f).unwrap();
        assert!(!text.contains("estimator"));
        let back: SkillFile = serde_json::from_str(&text).unwrap();
        assert_eq!(back.to_skill().unwrap(), example());
        assert_eq!(back.estimator, None);
    }

    #[test]
    fn estimator_fields_are_validated() {
        assert!(
            err_of(|f| f.estimator = None, true).contains("`estimator` is missing"),
            "v2 without estimator"
        );
        let bad = Estimator::InverseWishart {
            prior_weight: 0.0,
            prior_variance: 0.01,
        };
        assert!(err_of(|f| f.estimator = Some(bad), true).contains("out of range"));
        let nan = Estimator::MaximumLikelihood { floor: f64::NAN };
        assert!(err_of(|f| f.estimator = Some(nan), true).contains("out of range"));
        // the estimator is covered by the checksum
        let other = Estimator::MaximumLikelihood { floor: 1e-6 };
        assert!(err_of(|f| f.estimator = Some(other), false).contains("checksum"));
        // an unknown kind is refused by the parser, naming the variant
        let mut f = SkillFile::from_skill("t", &example(), Estimator::Reps);
        f.checksum = f.compute_checksum();
        let text = serde_json::to_string(&f)
            .unwrap()
            .replace("\"reps\"", "\"magic\"");
        let e = serde_json::from_str::<SkillFile>(&text)
            .unwrap_err()
            .to_string();
        assert!(e.contains("magic"), "{e}");
    }

    fn err_of(mutate: impl FnOnce(&mut SkillFile), fix_checksum: bool) -> String {
        let mut f = SkillFile::from_skill("t", &example(), Estimator::Reps);
        mutate(&mut f);
        if fix_checksum {
            f.checksum = f.compute_checksum();
        }
        format!("{:#}", f.to_skill().unwrap_err())
    }

    #[test]
    fn each_defect_is_named() {
        assert!(err_of(|f| f.mean.push(0.0), true).contains("`mean` has 19"));
        assert!(err_of(|f| f.joints = 2, true).contains("`joints`"));
        assert!(err_of(|f| f.mean[4] = f64::NAN, true).contains("`mean[4]`"));
        assert!(err_of(|f| f.cov[2][3] = 0.5, true).contains("not symmetric"));
        assert!(err_of(|f| f.mean[0] = 1.0, false).contains("checksum"));
        assert!(err_of(|f| f.version = 7, true).contains("`version`"));
        // symmetric but indefinite
        let e = err_of(
            |f| {
                f.cov[0][1] = 1.0;
                f.cov[1][0] = 1.0;
            },
            true,
        );
        assert!(e.contains("positive definite"), "{e}");
    }
}
