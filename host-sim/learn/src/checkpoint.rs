//! The learner's state, which is also its checkpoint: the initial and current search distribution,
//! one [`IterationRecord`] per finished iteration, and the reward of the final mean.
//!
//! The state holds no shape: vectors and matrices are stored as `Vec`s and read back as
//! `SVector<f64, D>` / `SMatrix<f64, D, D>` of the caller's `D`, which checks their size. A
//! checkpoint is JSON (`serde_json` with `float_roundtrip`, so every f64 reloads bit-exactly),
//! written atomically ([`crate::io::atomic`]): the state's fields, then
//! `"checksum": "fnv1a64:<16 hex digits>"`, FNV-1a (64 bit) over the state's compact JSON without
//! the checksum (so it does not depend on how the file is formatted).
//!
//! **Integrity.** [`State::load`] trusts nothing: the checksum must be there and match, and the
//! contents must be consistent — one record per iteration numbered `0, 1, …`, matching shapes,
//! finite values (a temperature `eta` may be `+inf`, written `null`, when all returns of an
//! iteration were equal), exactly symmetric covariances, and without records the initial
//! distribution as the current one. [`crate::Learner::from_state`] adds what needs the
//! shape and the run's settings (positive-definite covariances, no more records than iterations, KL
//! within the bound). Every error names the defect; loading names the file.

use anyhow::{Context, Result, bail, ensure};
use nalgebra::{SMatrix, SVector};
use reprise_core::TransferInit;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The largest checkpoint [`State::load`] reads (bytes). A record is under 300 bytes of JSON, so
/// the longest run (20,000 iterations, `reprise learn`'s bound) writes under 6 MB of records, and
/// the two covariances of the widest `reprise serve` run (128 weights) about 1 MB: 64 MiB is ten
/// times that, and a file past it (or `/dev/zero`) is refused before it is read, not held in
/// memory.
pub const MAX_CHECKPOINT_BYTES: u64 = 64 << 20;

/// One row of `curve.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IterationRecord {
    /// Iteration, 0-based.
    pub iteration: usize,
    /// Mean reward (`-cost`) of the samples.
    pub mean_reward: f64,
    /// Reward of the search mean the samples were drawn from.
    pub reward_of_mean: f64,
    /// Best sample reward.
    pub best_sample: f64,
    /// REPS temperature of the update (`+inf` when all returns were equal; JSON `null`).
    #[serde(deserialize_with = "null_is_infinite")]
    pub eta: f64,
    /// Achieved KL of the update.
    pub kl: f64,
    /// Failed rollouts among the samples (and the mean).
    pub failed: usize,
}

/// The state of a run after `records.len()` iterations: the checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// Fingerprint of the arguments that made this run.
    pub fingerprint: String,
    /// Initial search mean.
    pub init_mean: Vec<f64>,
    /// Initial search covariance, row by row.
    pub init_cov: Vec<Vec<f64>>,
    /// Current search mean.
    pub mean: Vec<f64>,
    /// Current search covariance, row by row.
    pub cov: Vec<Vec<f64>>,
    /// One record per finished iteration.
    pub records: Vec<IterationRecord>,
    /// Reward of the final mean, once all iterations are done.
    pub final_reward: Option<f64>,
    /// The CMA-ES state beside the search distribution, in a CMA-ES run
    /// ([`crate::learner::Algorithm::CmaEs`]); absent in a REPS run, whose checkpoint it leaves as
    /// it is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cmaes: Option<CmaCheckpoint>,
}

/// What CMA-ES carries from one update to the next beyond the search distribution
/// ([`reprise_core::CmaEs`]): `mean` is the state's, the search covariance `sigma^2 C` the state's
/// `cov`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CmaCheckpoint {
    /// Step size `sigma`.
    pub sigma: f64,
    /// The matrix `C`, row by row.
    pub c: Vec<Vec<f64>>,
    /// The step-size path.
    pub p_s: Vec<f64>,
    /// The rank-one path.
    pub p_c: Vec<f64>,
    /// Updates done (equal to the number of records).
    pub generation: u64,
}

impl CmaCheckpoint {
    /// The checkpoint of `es`.
    pub fn of<const D: usize>(es: &reprise_core::CmaEs<D>) -> Self {
        Self {
            sigma: es.sigma,
            c: to_rows(&es.c),
            p_s: es.p_s.iter().copied().collect(),
            p_c: es.p_c.iter().copied().collect(),
            generation: es.generation,
        }
    }

    /// The state `es` of mean `mean`, checked ([`reprise_core::CmaEs::validate`]).
    ///
    /// # Errors
    /// Another shape than `D`, a non-finite value, or an invalid state.
    pub fn state<const D: usize>(&self, mean: SVector<f64, D>) -> Result<reprise_core::CmaEs<D>> {
        let es = reprise_core::CmaEs {
            mean,
            sigma: self.sigma,
            c: matrix(&self.c, "cmaes.c")?,
            p_s: vector(&self.p_s, "cmaes.p_s")?,
            p_c: vector(&self.p_c, "cmaes.p_c")?,
            generation: self.generation,
        };
        es.validate()
            .map_err(|e| anyhow::anyhow!("field `cmaes`: {e}"))?;
        Ok(es)
    }
}

/// `serde_json` writes a non-finite f64 as `null`; the only one a record holds is an infinite `eta`.
fn null_is_infinite<'de, De: serde::Deserializer<'de>>(d: De) -> Result<f64, De::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
}

/// The checksum field of a checkpoint file (the rest is the state).
#[derive(Deserialize)]
struct Seal {
    checksum: Option<String>,
}

/// The checkpoint's seal: `fnv1a64:` and the 16 hex digits of the core's FNV-1a 64
/// ([`reprise_core::Fnv1a64`], the one FNV of the project).
fn fnv1a64(bytes: &[u8]) -> String {
    let mut h = reprise_core::Fnv1a64::new();
    h.write(bytes);
    format!("fnv1a64:{:016x}", h.digest())
}

/// A matrix as rows.
pub(crate) fn to_rows<const D: usize>(c: &SMatrix<f64, D, D>) -> Vec<Vec<f64>> {
    (0..D)
        .map(|r| (0..D).map(|k| c[(r, k)]).collect())
        .collect()
}

impl State {
    /// The state before the first iteration: initial and current distribution are `init`.
    pub fn new<const D: usize>(fingerprint: &str, init: &TransferInit<f64, D>) -> Self {
        Self {
            fingerprint: fingerprint.into(),
            init_mean: init.mean.iter().copied().collect(),
            init_cov: to_rows(&init.cov),
            mean: init.mean.iter().copied().collect(),
            cov: to_rows(&init.cov),
            records: Vec::new(),
            final_reward: None,
            cmaes: None,
        }
    }

    /// The current search mean.
    ///
    /// # Errors
    /// When the checkpoint holds another number of weights than `D`, or a non-finite one.
    pub fn mean<const D: usize>(&self) -> Result<SVector<f64, D>> {
        vector(&self.mean, "mean")
    }

    /// The current search covariance.
    ///
    /// # Errors
    /// When the checkpoint holds a matrix of another shape than `D x D`, or a non-finite entry.
    pub fn cov<const D: usize>(&self) -> Result<SMatrix<f64, D, D>> {
        matrix(&self.cov, "cov")
    }

    /// The initial search mean.
    ///
    /// # Errors
    /// When the checkpoint holds another number of weights than `D`, or a non-finite one.
    pub fn init_mean<const D: usize>(&self) -> Result<SVector<f64, D>> {
        vector(&self.init_mean, "init_mean")
    }

    /// The initial search covariance.
    ///
    /// # Errors
    /// When the checkpoint holds a matrix of another shape than `D x D`, or a non-finite entry.
    pub fn init_cov<const D: usize>(&self) -> Result<SMatrix<f64, D, D>> {
        matrix(&self.init_cov, "init_cov")
    }

    /// The checksum of the state (see the module docs).
    ///
    /// # Errors
    /// When the state cannot be serialised.
    pub fn checksum(&self) -> Result<String> {
        let text = serde_json::to_string(self).context("cannot serialise checkpoint")?;
        Ok(fnv1a64(text.as_bytes()))
    }

    /// Load a checkpoint, verifying its checksum and consistency ([`State::check`]).
    ///
    /// # Errors
    /// An unreadable or malformed file, a missing or wrong checksum, or an inconsistent state; each
    /// names the file and the defect.
    pub fn load(path: &Path) -> Result<Self> {
        let text = crate::io::read_capped(path, MAX_CHECKPOINT_BYTES, "checkpoint")?;
        let state: Self = serde_json::from_str(&text)
            .with_context(|| format!("checkpoint {} is malformed", path.display()))?;
        let seal: Seal = serde_json::from_str(&text)
            .with_context(|| format!("checkpoint {} is malformed", path.display()))?;
        let Some(stored) = seal.checksum else {
            bail!(
                "checkpoint {} has no field `checksum` (edited, or written by an older Reprise); it is not resumed",
                path.display()
            );
        };
        let computed = state.checksum()?;
        ensure!(
            stored == computed,
            "checkpoint {}: field `checksum` is {stored:?} but the contents hash to {computed:?} (file corrupted or edited); it is not resumed",
            path.display()
        );
        state
            .check()
            .with_context(|| format!("checkpoint {} is inconsistent", path.display()))?;
        Ok(state)
    }

    /// Write the checkpoint atomically, with its checksum.
    ///
    /// # Errors
    /// When the file cannot be written.
    pub fn save(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string(self).context("cannot serialise checkpoint")?;
        let checksum = fnv1a64(text.as_bytes());
        // the state serialises as an object: put the checksum in as its last field
        let body = text
            .strip_suffix('}')
            .context("the checkpoint did not serialise as a JSON object")?;
        let sealed = format!("{body},\"checksum\":\"{checksum}\"}}");
        crate::io::atomic::write(path, sealed.as_bytes())
    }

    /// The consistency checks that need neither the shape nor the settings (see the module docs).
    ///
    /// # Errors
    /// The first defect found, named.
    pub fn check(&self) -> Result<()> {
        let n = self.init_mean.len();
        ensure!(n > 0, "field `init_mean` is empty");
        for (what, v) in [("init_mean", &self.init_mean), ("mean", &self.mean)] {
            ensure!(
                v.len() == n,
                "field `{what}` has {} entries, `init_mean` {n}",
                v.len()
            );
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                bail!("field `{what}[{i}]` is not finite");
            }
        }
        for (what, m) in [("init_cov", &self.init_cov), ("cov", &self.cov)] {
            ensure!(
                m.len() == n && m.iter().all(|r| r.len() == n),
                "field `{what}` is not {n} x {n}"
            );
            for (r, row) in m.iter().enumerate() {
                if let Some(c) = row.iter().position(|x| !x.is_finite()) {
                    bail!("field `{what}[{r}][{c}]` is not finite");
                }
                for (c, other) in m.iter().enumerate().take(r) {
                    ensure!(
                        row[c] == other[r],
                        "field `{what}` is not symmetric: {what}[{c}][{r}] = {} but {what}[{r}][{c}] = {}",
                        other[r],
                        row[c]
                    );
                }
            }
        }
        for (i, rec) in self.records.iter().enumerate() {
            ensure!(
                rec.iteration == i,
                "record {i} is of iteration {} (records must be 0, 1, 2, ...)",
                rec.iteration
            );
            for (what, x) in [
                ("mean_reward", rec.mean_reward),
                ("reward_of_mean", rec.reward_of_mean),
                ("best_sample", rec.best_sample),
                ("kl", rec.kl),
            ] {
                ensure!(x.is_finite(), "record {i}: `{what}` is not finite");
            }
            ensure!(rec.kl >= 0.0, "record {i}: KL {} is negative", rec.kl);
            ensure!(
                rec.eta > 0.0,
                "record {i}: temperature `eta` {} is not positive",
                rec.eta
            );
        }
        if self.records.is_empty() {
            ensure!(
                self.mean == self.init_mean && self.cov == self.init_cov,
                "no records but a search distribution other than the initial one"
            );
        }
        if let Some(r) = self.final_reward {
            ensure!(r.is_finite(), "field `final_reward` is not finite");
        }
        Ok(())
    }
}

fn vector<const D: usize>(v: &[f64], what: &str) -> Result<SVector<f64, D>> {
    ensure!(
        v.len() == D,
        "checkpoint `{what}` has {} entries, expected {D}",
        v.len()
    );
    ensure!(
        v.iter().all(|x| x.is_finite()),
        "checkpoint `{what}` is not finite"
    );
    Ok(SVector::from_iterator(v.iter().copied()))
}

fn matrix<const D: usize>(rows: &[Vec<f64>], what: &str) -> Result<SMatrix<f64, D, D>> {
    ensure!(
        rows.len() == D && rows.iter().all(|r| r.len() == D),
        "checkpoint `{what}` is not {D} x {D}"
    );
    ensure!(
        rows.iter().flatten().all(|x| x.is_finite()),
        "checkpoint `{what}` is not finite"
    );
    Ok(SMatrix::from_fn(|r, c| rows[r][c]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The seal is FNV-1a 64 as published (the empty input is the offset basis; "a" and
    /// "foobar" are the reference vectors of Fowler, Noll and Vo).
    #[test]
    fn the_seal_is_fnv1a64() {
        assert_eq!(fnv1a64(b""), "fnv1a64:cbf29ce484222325");
        assert_eq!(fnv1a64(b"a"), "fnv1a64:af63dc4c8601ec8c");
        assert_eq!(fnv1a64(b"foobar"), "fnv1a64:85944171f73967e8");
    }

    fn state() -> State {
        let init = TransferInit {
            mean: SVector::<f64, 2>::new(0.1, -0.2),
            cov: SMatrix::<f64, 2, 2>::new(0.5, 0.1, 0.1, 0.3),
        };
        let mut s = State::new("f", &init);
        s.records.push(IterationRecord {
            iteration: 0,
            mean_reward: -1.0,
            reward_of_mean: -0.9,
            best_sample: -0.5,
            eta: f64::INFINITY,
            kl: 0.0,
            failed: 0,
        });
        s.mean[0] = 0.15;
        s
    }

    #[test]
    fn an_infinite_temperature_round_trips() {
        // all returns of an iteration equal: eta = +inf, which JSON writes as null
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.json");
        state().save(&p).unwrap();
        assert!(
            std::fs::read_to_string(&p)
                .unwrap()
                .contains("\"eta\":null")
        );
        assert_eq!(State::load(&p).unwrap(), state());
    }

    #[test]
    fn the_checksum_does_not_depend_on_formatting() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.json");
        state().save(&p).unwrap();
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
        std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
        assert_eq!(State::load(&p).unwrap(), state());
    }

    #[test]
    fn a_checkpoint_past_the_cap_is_refused_unread() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("checkpoint.json");
        // sparse: its length is past the cap, but nothing is written or read
        let f = std::fs::File::create(&p).unwrap();
        f.set_len(MAX_CHECKPOINT_BYTES + 1).unwrap();
        let err = format!("{:#}", State::load(&p).unwrap_err());
        assert!(err.contains("checkpoint"), "{err}");
        assert!(err.contains("more than the 67108864 bytes"), "{err}");
    }

    #[test]
    fn check_names_each_defect() {
        let err = |f: fn(&mut State)| {
            let mut s = state();
            f(&mut s);
            format!("{:#}", s.check().unwrap_err())
        };
        assert!(err(|s| s.mean.push(0.0)).contains("`mean` has 3 entries"));
        assert!(err(|s| s.cov[1].pop().map_or((), drop)).contains("`cov` is not 2 x 2"));
        assert!(err(|s| s.init_mean[1] = f64::NAN).contains("`init_mean[1]` is not finite"));
        assert!(err(|s| s.init_cov[1][0] = 0.2).contains("`init_cov` is not symmetric"));
        assert!(err(|s| s.records[0].kl = -1.0).contains("KL -1 is negative"));
        assert!(err(|s| s.records[0].eta = 0.0).contains("`eta` 0 is not positive"));
        assert!(err(|s| s.records[0].best_sample = f64::NAN).contains("`best_sample`"));
        assert!(err(|s| s.final_reward = Some(f64::INFINITY)).contains("`final_reward`"));
        assert!(err(|s| s.init_mean.clear()).contains("`init_mean` is empty"));
    }
}
