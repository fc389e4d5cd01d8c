//! Reaching a reward level: how many iterations, and how many rollouts, a run needed until the
//! reward of its search mean first reached a level that several runs are compared at (`reprise
//! demo`'s table, `reprise lifelong`).
//!
//! Iteration `i` of a run evaluates its `S` samples and the mean they were drawn from, `S + 1`
//! rollouts; record `i` holds the reward of the mean after `i` updates, and the final reward is that
//! of the mean after the last update (one more rollout). The mean after `i` updates is known after
//! `i (S + 1) + 1` rollouts: the `i` iterations before, and its own evaluation.
//!
//! **May use:** [`crate::learn`] (the iteration records).

use crate::learn::episodic::IterationRecord;

/// The rewards of a run's search means, in order: one per record, then the final one.
pub fn mean_rewards(records: &[IterationRecord], final_reward: f64) -> Vec<f64> {
    records
        .iter()
        .map(|r| r.reward_of_mean)
        .chain(std::iter::once(final_reward))
        .collect()
}

/// The updates after which the search mean first reached `level` (0: the initial mean already
/// did), or `None` when no mean of the run did.
pub fn updates_to_level(
    records: &[IterationRecord],
    final_reward: f64,
    level: f64,
) -> Option<usize> {
    mean_rewards(records, final_reward)
        .iter()
        .position(|&r| r >= level)
}

/// The rollouts until the search mean first reached `level`, `i (S + 1) + 1` for `i`
/// [`updates_to_level`], or `None` when it never did.
pub fn rollouts_to_level(
    records: &[IterationRecord],
    final_reward: f64,
    level: f64,
    samples: usize,
) -> Option<usize> {
    updates_to_level(records, final_reward, level).map(|i| i * (samples + 1) + 1)
}

/// Every rollout of a finished run of `iterations` iterations: `iterations (S + 1) + 1`.
pub fn budget(iterations: usize, samples: usize) -> usize {
    iterations * (samples + 1) + 1
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(iteration: usize, r: f64) -> IterationRecord {
        IterationRecord {
            iteration,
            mean_reward: r,
            reward_of_mean: r,
            best_sample: r,
            eta: 1.0,
            kl: 0.1,
            failed: 0,
        }
    }

    #[test]
    fn levels_by_hand() {
        let rs = [rec(0, -3.0), rec(1, -2.0), rec(2, -1.5)];
        assert_eq!(updates_to_level(&rs, -1.0, -3.0), Some(0));
        assert_eq!(updates_to_level(&rs, -1.0, -1.8), Some(2));
        assert_eq!(updates_to_level(&rs, -1.0, -1.0), Some(3));
        assert_eq!(updates_to_level(&rs, -1.0, -0.5), None);
        assert_eq!(rollouts_to_level(&rs, -1.0, -1.8, 10), Some(23));
        assert_eq!(rollouts_to_level(&rs, -1.0, -3.0, 10), Some(1));
        assert_eq!(budget(3, 10), 34);
    }
}
