//! The learner's state, which is also its checkpoint: the initial and current search distribution,
//! one [`IterationRecord`] per finished iteration, and the reward of the final mean.
//!
//! The state holds no shape: vectors and matrices are stored as `Vec`s and read back as
//! `SVector<f64, D>` / `SMatrix<f64, D, D>` of the caller's `D`, which checks their size. A
//! checkpoint is JSON (`serde_json` with `float_roundtrip`, so every f64 reloads bit-exactly),
//! written atomically ([`crate::io::atomic`]).

use anyhow::{Context, Result, ensure};
use nalgebra::{SMatrix, SVector};
use reprise_core::TransferInit;
use serde::{Deserialize, Serialize};
use std::path::Path;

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
    /// REPS temperature of the update.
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

    /// Load a checkpoint.
    ///
    /// # Errors
    /// Unreadable or malformed file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read checkpoint {}", path.display()))?;
        serde_json::from_str(&text)
            .with_context(|| format!("checkpoint {} is malformed", path.display()))
    }

    /// Write the checkpoint atomically.
    ///
    /// # Errors
    /// When the file cannot be written.
    pub fn save(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string(self).context("cannot serialise checkpoint")?;
        crate::io::atomic::write(path, text.as_bytes())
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
