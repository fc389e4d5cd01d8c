//! The learning loop for an objective in the same process: a thin loop over the ask/tell
//! [`Learner`], checkpointing after every tell.
//!
//! Each iteration evaluates the learner's `S` samples and their mean in one batch
//! ([`Objective::evaluate`], which may run them in parallel), tells the returns `R = -cost`, saves
//! the checkpoint, and reports progress; after the last iteration the learned mean is evaluated once
//! for the final reward. Iteration `i` draws from the PRNG stream `(seed, i)`, so a run resumed from
//! the checkpoint of iteration `i` is bit-identical to an uninterrupted one, whatever the thread
//! count. The checkpoint records a fingerprint of the arguments, so a resume with different
//! arguments is refused.
//!
//! Also here: `curve.csv` and the iterations to 95 % of the improvement.

pub use crate::checkpoint::{IterationRecord, State};
pub use crate::learner::Config;
use crate::learner::{Ask, Learner, Tell};
use anyhow::{Result, bail, ensure};
use nalgebra::SVector;
use reprise_core::TransferInit;
use std::path::Path;

/// The evaluation of one weight vector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// Cost to minimise (finite; a failed rollout carries the documented worst cost).
    pub cost: f64,
    /// The rollout failed (physics blow-up, object left the table).
    pub failed: bool,
}

/// Something that evaluates a batch of `D`-dimensional weight vectors, in order.
pub trait Objective<const D: usize>: Sync {
    /// One outcome per weight vector, in input order; must be deterministic.
    fn evaluate(&self, ws: &[SVector<f64, D>]) -> Vec<Outcome>;
}

/// Run (or resume) REPS from `init` for `config.iterations` iterations.
///
/// With a `checkpoint` path, an existing checkpoint of the same `fingerprint` is resumed and the state
/// is saved atomically after every tell. `progress` is called after each iteration.
///
/// # Errors
/// A checkpoint of other arguments, an invalid configuration, or a REPS/sampling failure (naming the
/// iteration).
pub fn run<const D: usize>(
    objective: &dyn Objective<D>,
    init: &TransferInit<f64, D>,
    config: &Config,
    fingerprint: &str,
    checkpoint: Option<&Path>,
    mut progress: impl FnMut(&State),
) -> Result<State> {
    let mut learner = match checkpoint {
        Some(path) => Learner::open(path, init, *config, fingerprint)?,
        None => Learner::new(init, *config, fingerprint)?,
    };
    while let Some(ask) = learner.ask()? {
        // the samples (the final evaluation has none), then the mean
        let batch: Vec<SVector<f64, D>> = match &ask {
            Ask::Iteration { samples, mean, .. } => samples.iter().chain([mean]).copied().collect(),
            Ask::Final { mean } => vec![*mean],
        };
        let outcomes = objective.evaluate(&batch);
        ensure!(
            outcomes.len() == batch.len(),
            "objective returned {} outcomes for {}",
            outcomes.len(),
            batch.len()
        );
        let Some((mean, samples)) = outcomes.split_last() else {
            bail!("objective returned no outcomes");
        };
        let tell = match ask {
            Ask::Iteration { iteration, .. } => Tell::Iteration {
                iteration,
                returns: samples.iter().map(|o| -o.cost).collect(),
                mean_return: -mean.cost,
                failed: outcomes.iter().filter(|o| o.failed).count(),
            },
            Ask::Final { .. } => Tell::Final {
                mean_return: -mean.cost,
            },
        };
        learner.tell(&tell)?;
        if let Some(path) = checkpoint {
            learner.save(path)?;
        }
        if let Tell::Iteration { .. } = tell {
            progress(learner.state());
        }
    }
    Ok(learner.into_state())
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
    use nalgebra::SMatrix;

    const D: usize = 18;
    type Weights = SVector<f64, D>;
    type Cov = SMatrix<f64, D, D>;

    /// cost = ||w - target||^2, with one "failed" marker for far-off samples.
    struct Quadratic(Weights);
    impl Objective<D> for Quadratic {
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

    fn init() -> TransferInit<f64, D> {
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
            stop: None,
            learner: Default::default(),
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
