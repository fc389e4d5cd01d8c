//! The learning loop: episodic REPS over ProMP weights (section III.B of the paper), with
//! checkpoints after every iteration.
//!
//! Iteration `i` (0-based) draws `S` weight vectors from the current search distribution
//! `N(mu_i, Sigma_i)` with the PRNG stream `(seed, i)` ([`reprise_core::Rng::with_stream`]), evaluates
//! them and the mean `mu_i` in one batch, and updates the distribution with
//! [`reprise_core::reps::update`] on the returns `R = -cost`. Because each iteration's randomness
//! depends only on `(seed, i)` and the state it starts from, a run resumed from the checkpoint of
//! iteration `i` is bit-identical to an uninterrupted one, whatever the thread count.
//!
//! The checkpoint is JSON (f64 values round-trip exactly) written atomically after every iteration;
//! it records a fingerprint of the arguments, so a resume with different arguments is refused.

use crate::WEIGHTS;
use anyhow::{Context, Result, bail, ensure};
use nalgebra::{SMatrix, SVector};
use reprise_core::{MvNormal, Rng, TransferInit, reps};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A weight vector.
pub type Weights = SVector<f64, WEIGHTS>;
/// A weight covariance.
pub type Cov = SMatrix<f64, WEIGHTS, WEIGHTS>;

/// The evaluation of one weight vector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// Cost to minimise (finite; a failed rollout carries the documented worst cost).
    pub cost: f64,
    /// The rollout failed (physics blow-up, object left the table).
    pub failed: bool,
}

/// Something that evaluates a batch of weight vectors, in order.
pub trait Objective: Sync {
    /// One outcome per weight vector, in input order; must be deterministic.
    fn evaluate(&self, ws: &[Weights]) -> Vec<Outcome>;
}

/// REPS settings of one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// REPS iterations.
    pub iterations: usize,
    /// Samples per iteration `S`.
    pub samples: usize,
    /// KL bound `epsilon`.
    pub epsilon: f64,
    /// Covariance floor added after every update.
    pub floor: f64,
    /// Seed of the run.
    pub seed: u64,
}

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

fn to_rows(c: &Cov) -> Vec<Vec<f64>> {
    (0..WEIGHTS)
        .map(|r| (0..WEIGHTS).map(|k| c[(r, k)]).collect())
        .collect()
}

impl State {
    fn new(fingerprint: &str, init: &TransferInit<f64, WEIGHTS>) -> Self {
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
    /// When the checkpoint holds the wrong number of weights.
    pub fn mean(&self) -> Result<Weights> {
        vector(&self.mean, "mean")
    }

    /// The current search covariance.
    ///
    /// # Errors
    /// When the checkpoint holds a matrix of the wrong shape.
    pub fn cov(&self) -> Result<Cov> {
        matrix(&self.cov, "cov")
    }

    /// The initial search mean.
    ///
    /// # Errors
    /// When the checkpoint holds the wrong number of weights.
    pub fn init_mean(&self) -> Result<Weights> {
        vector(&self.init_mean, "init_mean")
    }

    /// The initial search covariance.
    ///
    /// # Errors
    /// When the checkpoint holds a matrix of the wrong shape.
    pub fn init_cov(&self) -> Result<Cov> {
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

fn vector(v: &[f64], what: &str) -> Result<Weights> {
    ensure!(
        v.len() == WEIGHTS,
        "checkpoint `{what}` has {} entries, expected {WEIGHTS}",
        v.len()
    );
    ensure!(
        v.iter().all(|x| x.is_finite()),
        "checkpoint `{what}` is not finite"
    );
    Ok(Weights::from_iterator(v.iter().copied()))
}

fn matrix(rows: &[Vec<f64>], what: &str) -> Result<Cov> {
    ensure!(
        rows.len() == WEIGHTS && rows.iter().all(|r| r.len() == WEIGHTS),
        "checkpoint `{what}` is not {WEIGHTS} x {WEIGHTS}"
    );
    ensure!(
        rows.iter().flatten().all(|x| x.is_finite()),
        "checkpoint `{what}` is not finite"
    );
    Ok(Cov::from_fn(|r, c| rows[r][c]))
}

/// Run (or resume) REPS from `init` for `config.iterations` iterations.
///
/// With a `checkpoint` path, an existing checkpoint of the same `fingerprint` is resumed and the state
/// is saved atomically after every iteration. `progress` is called after each iteration.
///
/// # Errors
/// A checkpoint of other arguments, an invalid configuration, or a REPS/sampling failure (naming the
/// iteration).
pub fn run(
    objective: &dyn Objective,
    init: &TransferInit<f64, WEIGHTS>,
    config: &Config,
    fingerprint: &str,
    checkpoint: Option<&Path>,
    mut progress: impl FnMut(&State),
) -> Result<State> {
    ensure!(
        config.samples >= 2,
        "--samples must be at least 2, got {}",
        config.samples
    );
    ensure!(
        config.epsilon.is_finite() && config.epsilon > 0.0,
        "--epsilon must be finite and positive, got {}",
        config.epsilon
    );
    let mut state = match checkpoint {
        Some(path) if path.exists() => {
            let state = State::load(path)?;
            if state.fingerprint != fingerprint {
                bail!(
                    "checkpoint {} belongs to a run with other arguments ({}); use another output folder",
                    path.display(),
                    state.fingerprint
                );
            }
            state
        }
        _ => State::new(fingerprint, init),
    };
    while state.records.len() < config.iterations {
        let it = state.records.len();
        let mean = state.mean()?;
        let cov = state.cov()?;
        let dist = MvNormal::new(mean, &cov)
            .map_err(|e| anyhow::anyhow!("iteration {it}: search distribution: {e}"))?;
        let mut rng = Rng::with_stream(config.seed, it as u64);
        let mut batch: Vec<Weights> = (0..config.samples).map(|_| dist.sample(&mut rng)).collect();
        batch.push(mean);
        let outcomes = objective.evaluate(&batch);
        ensure!(
            outcomes.len() == batch.len(),
            "objective returned {} outcomes for {}",
            outcomes.len(),
            batch.len()
        );
        let returns: Vec<f64> = outcomes[..config.samples].iter().map(|o| -o.cost).collect();
        let step = reps::update(
            &batch[..config.samples],
            &returns,
            config.epsilon,
            config.floor,
        )
        .map_err(|e| anyhow::anyhow!("iteration {it}: REPS update: {e}"))?;
        let best = returns.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        state.records.push(IterationRecord {
            iteration: it,
            mean_reward: returns.iter().sum::<f64>() / returns.len() as f64,
            reward_of_mean: -outcomes[config.samples].cost,
            best_sample: best,
            eta: step.eta,
            kl: step.kl,
            failed: outcomes.iter().filter(|o| o.failed).count(),
        });
        state.mean = step.mean.iter().copied().collect();
        state.cov = to_rows(&step.cov);
        if state.records.len() == config.iterations {
            let last = objective.evaluate(&[step.mean]);
            state.final_reward = last.first().map(|o| -o.cost);
        }
        if let Some(path) = checkpoint {
            state.save(path)?;
        }
        progress(&state);
    }
    if state.final_reward.is_none() {
        // zero iterations: the final mean is the initial one
        let last = objective.evaluate(&[state.mean()?]);
        state.final_reward = last.first().map(|o| -o.cost);
        if let Some(path) = checkpoint {
            state.save(path)?;
        }
    }
    Ok(state)
}

/// `curve.csv`: header and one row per iteration.
pub fn curve_csv(records: &[IterationRecord]) -> String {
    let mut s = String::from("iteration,mean_reward,reward_of_mean,best_sample,eta,kl,failed\n");
    for r in records {
        s.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            r.iteration, r.mean_reward, r.reward_of_mean, r.best_sample, r.eta, r.kl, r.failed
        ));
    }
    s
}

/// The first iteration whose reward of the mean closes 95 % of the gap between the start and the
/// final reward (the paper's "slope" criterion); `None` when the run got worse or never got there.
pub fn iterations_to_95(records: &[IterationRecord], final_reward: f64) -> Option<usize> {
    let start = records.first()?.reward_of_mean;
    if final_reward <= start {
        return Some(0);
    }
    let goal = start + 0.95 * (final_reward - start);
    records
        .iter()
        .find(|r| r.reward_of_mean >= goal)
        .map(|r| r.iteration)
        .or(Some(records.len()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// cost = ||w - target||^2, with one "failed" marker for far-off samples.
    struct Quadratic(Weights);
    impl Objective for Quadratic {
        fn evaluate(&self, ws: &[Weights]) -> Vec<Outcome> {
            ws.iter()
                .map(|w| {
                    let cost = (w - self.0).norm_squared();
                    Outcome {
                        cost,
                        failed: cost > 1e3,
                    }
                })
                .collect()
        }
    }

    fn init() -> TransferInit<f64, WEIGHTS> {
        TransferInit {
            mean: Weights::zeros(),
            cov: Cov::identity() * 0.25,
        }
    }

    fn config(iterations: usize) -> Config {
        Config {
            iterations,
            samples: 30,
            epsilon: 0.5,
            floor: 1e-8,
            seed: 11,
        }
    }

    #[test]
    fn improves_a_quadratic() {
        let obj = Quadratic(Weights::from_element(0.5));
        let s = run(&obj, &init(), &config(40), "t", None, |_| {}).unwrap();
        let start = s.records[0].reward_of_mean;
        let end = s.final_reward.unwrap();
        assert!(end > 0.5 * start, "start {start} end {end}"); // rewards are negative
        assert!(s.records.iter().all(|r| r.kl <= 0.5 + 1e-9));
    }

    #[test]
    fn resume_is_bit_identical() {
        let obj = Quadratic(Weights::from_element(0.3));
        let dir = tempfile::tempdir().unwrap();
        let ck = dir.path().join("checkpoint.json");
        let full = run(&obj, &init(), &config(12), "t", None, |_| {}).unwrap();
        let part = run(&obj, &init(), &config(5), "t", Some(&ck), |_| {}).unwrap();
        assert_eq!(part.records.len(), 5);
        // the 5-iteration run finished, so forget its final reward as a kill would have
        let mut st = State::load(&ck).unwrap();
        st.final_reward = None;
        st.save(&ck).unwrap();
        let resumed = run(&obj, &init(), &config(12), "t", Some(&ck), |_| {}).unwrap();
        assert_eq!(
            serde_json::to_string(&resumed).unwrap(),
            serde_json::to_string(&full).unwrap()
        );
    }

    #[test]
    fn refuses_a_foreign_checkpoint() {
        let obj = Quadratic(Weights::zeros());
        let dir = tempfile::tempdir().unwrap();
        let ck = dir.path().join("checkpoint.json");
        run(&obj, &init(), &config(2), "a", Some(&ck), |_| {}).unwrap();
        let e = run(&obj, &init(), &config(2), "b", Some(&ck), |_| {}).unwrap_err();
        assert!(format!("{e:#}").contains("other arguments"));
    }

    #[test]
    fn iterations_to_95_by_hand() {
        let rec = |i, r| IterationRecord {
            iteration: i,
            mean_reward: r,
            reward_of_mean: r,
            best_sample: r,
            eta: 1.0,
            kl: 0.1,
            failed: 0,
        };
        let rs = [rec(0, -10.0), rec(1, -5.0), rec(2, -1.4), rec(3, -1.0)];
        // goal = -10 + 0.95 * 9 = -1.45 -> iteration 2
        assert_eq!(iterations_to_95(&rs, -1.0), Some(2));
    }
}
