//! The skill file: a learned or library skill as validated JSON.
//!
//! ```json
//! {
//!   "format": "reprise-skill", "version": 1, "name": "A-3",
//!   "joints": 3, "basis_per_joint": 6, "basis_width": 0.2, "duration_s": 5.0,
//!   "obs_var": 0.0001,
//!   "mean": [18 weights, joint-major: w[j * 6 + b], radians],
//!   "cov":  [18 rows of 18],
//!   "descriptor": [125 points [x, y] of the object trajectory, metres, every 40 ms],
//!   "checksum": "fnv1a64:0123456789abcdef"
//! }
//! ```
//!
//! The checksum is FNV-1a (64 bit) over the name's UTF-8 bytes, then the little-endian bytes of
//! `joints`, `basis_per_joint` (u32) and the IEEE-754 bit patterns of every number in the order above
//! (`basis_width`, `duration_s`, `obs_var`, `mean`, `cov` row by row, `descriptor` point by point).
//! It is independent of JSON formatting, and `serde_json` writes `f64` so that it reads back
//! bit-exactly. Loading validates everything: format and version, shapes, finite values, a
//! symmetric positive-definite covariance, the basis parameters, and the checksum; every error names
//! the file and the field.

use crate::{BASIS, DESCRIPTOR_POINTS, HostDescriptor, HostProMp, HostSkill, JOINTS, WEIGHTS};
use anyhow::{Context, Result, bail, ensure};
use nalgebra::{SMatrix, SVector};
use reprise_core::{Basis, ProMp};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` field of every skill file.
pub const FORMAT: &str = "reprise-skill";
/// The current (and only) version.
pub const VERSION: u32 = 1;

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
    /// Weight mean `mu_w`.
    pub mean: Vec<f64>,
    /// Weight covariance `Sigma_w`, row by row.
    pub cov: Vec<Vec<f64>>,
    /// Task descriptor: object trajectory points.
    pub descriptor: Vec<[f64; 2]>,
    /// `fnv1a64:<16 hex digits>`.
    pub checksum: String,
}

fn fnv1a(hash: &mut u64, bytes: &[u8]) {
    for &b in bytes {
        *hash ^= u64::from(b);
        *hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
}

impl SkillFile {
    /// The file for a skill.
    pub fn from_skill(name: &str, skill: &HostSkill) -> Self {
        let p = &skill.promp;
        let mut file = Self {
            format: FORMAT.into(),
            version: VERSION,
            name: name.into(),
            joints: JOINTS as u32,
            basis_per_joint: BASIS as u32,
            basis_width: p.basis().width(),
            duration_s: p.basis().duration(),
            obs_var: p.obs_var(),
            mean: p.mean().iter().copied().collect(),
            cov: (0..WEIGHTS)
                .map(|r| (0..WEIGHTS).map(|c| p.cov()[(r, c)]).collect())
                .collect(),
            descriptor: skill.descriptor.to_vec(),
            checksum: String::new(),
        };
        file.checksum = file.compute_checksum();
        file
    }

    /// The checksum of the contents (see the module docs).
    pub fn compute_checksum(&self) -> String {
        let mut h = 0xcbf2_9ce4_8422_2325_u64;
        fnv1a(&mut h, self.name.as_bytes());
        fnv1a(&mut h, &self.joints.to_le_bytes());
        fnv1a(&mut h, &self.basis_per_joint.to_le_bytes());
        let numbers = [self.basis_width, self.duration_s, self.obs_var]
            .into_iter()
            .chain(self.mean.iter().copied())
            .chain(self.cov.iter().flatten().copied())
            .chain(self.descriptor.iter().flatten().copied());
        for v in numbers {
            fnv1a(&mut h, &v.to_bits().to_le_bytes());
        }
        format!("fnv1a64:{h:016x}")
    }

    /// Validate and convert to a skill.
    ///
    /// # Errors
    /// Names the field that is wrong: format, version, shape, non-finite value (with its index),
    /// covariance not symmetric positive definite, bad basis parameters, checksum mismatch.
    pub fn to_skill(&self) -> Result<HostSkill> {
        ensure!(
            self.format == FORMAT,
            "field `format` is {:?}, expected {FORMAT:?}",
            self.format
        );
        ensure!(
            self.version == VERSION,
            "field `version` is {}, this program reads version {VERSION}",
            self.version
        );
        ensure!(
            self.joints as usize == JOINTS,
            "field `joints` is {}, expected {JOINTS}",
            self.joints
        );
        ensure!(
            self.basis_per_joint as usize == BASIS,
            "field `basis_per_joint` is {}, expected {BASIS}",
            self.basis_per_joint
        );
        ensure!(
            self.mean.len() == WEIGHTS,
            "field `mean` has {} entries, expected {WEIGHTS}",
            self.mean.len()
        );
        ensure!(
            self.cov.len() == WEIGHTS,
            "field `cov` has {} rows, expected {WEIGHTS}",
            self.cov.len()
        );
        for (r, row) in self.cov.iter().enumerate() {
            ensure!(
                row.len() == WEIGHTS,
                "field `cov` row {r} has {} entries, expected {WEIGHTS}",
                row.len()
            );
        }
        ensure!(
            self.descriptor.len() == DESCRIPTOR_POINTS,
            "field `descriptor` has {} points, expected {DESCRIPTOR_POINTS}",
            self.descriptor.len()
        );
        if let Some(i) = self.mean.iter().position(|v| !v.is_finite()) {
            bail!("field `mean[{i}]` is not finite");
        }
        for (r, row) in self.cov.iter().enumerate() {
            if let Some(c) = row.iter().position(|v| !v.is_finite()) {
                bail!("field `cov[{r}][{c}]` is not finite");
            }
        }
        if let Some(i) = self
            .descriptor
            .iter()
            .position(|p| !p.iter().all(|v| v.is_finite()))
        {
            bail!("field `descriptor[{i}]` is not finite");
        }
        for r in 0..WEIGHTS {
            for c in 0..r {
                ensure!(
                    self.cov[r][c] == self.cov[c][r],
                    "field `cov` is not symmetric: cov[{r}][{c}] = {} but cov[{c}][{r}] = {}",
                    self.cov[r][c],
                    self.cov[c][r]
                );
            }
        }
        let checksum = self.compute_checksum();
        ensure!(
            self.checksum == checksum,
            "field `checksum` is {:?} but the contents hash to {checksum:?} (file corrupted or edited)",
            self.checksum
        );
        let basis = Basis::<f64, BASIS>::new(self.basis_width, self.duration_s)
            .map_err(|e| anyhow::anyhow!("fields `basis_width`/`duration_s`: {e}"))?;
        let mean = SVector::<f64, WEIGHTS>::from_iterator(self.mean.iter().copied());
        let cov = SMatrix::<f64, WEIGHTS, WEIGHTS>::from_fn(|r, c| self.cov[r][c]);
        let promp: HostProMp = ProMp::new(basis, mean, cov, self.obs_var)
            .map_err(|e| anyhow::anyhow!("fields `mean`/`cov`/`obs_var`: {e}"))?;
        let mut descriptor: HostDescriptor = [[0.0; 2]; DESCRIPTOR_POINTS];
        descriptor.copy_from_slice(&self.descriptor);
        Ok(HostSkill { promp, descriptor })
    }

    /// Load and validate a skill file.
    ///
    /// # Errors
    /// Unreadable file, malformed JSON, or any validation error of [`SkillFile::to_skill`], each
    /// naming the file.
    pub fn load(path: &Path) -> Result<(Self, HostSkill)> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read skill file {}", path.display()))?;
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
        SkillFile::from_skill("t", &skill).save(&path).unwrap();
        let (_, back) = SkillFile::load(&path).unwrap();
        assert_eq!(back, skill);
    }

    fn err_of(mutate: impl FnOnce(&mut SkillFile), fix_checksum: bool) -> String {
        let mut f = SkillFile::from_skill("t", &example());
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
