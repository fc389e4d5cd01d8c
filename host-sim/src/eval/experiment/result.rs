//! A finished run's result ([`RunResult`]): the learner's final state and what it reached.
//!
//! **May use:** [`crate::learn`], the crate's shapes.

use crate::learn::episodic::{self, State};

/// A finished (or resumed and finished) run.
pub struct RunResult {
    /// The REPS state after the last iteration.
    pub state: State,
    /// The sources used (nearest first; the whole library for the baseline).
    pub selected: Vec<super::SourceId>,
}

impl RunResult {
    /// Reward of the initial search mean (the paper's "start").
    pub fn start_reward(&self) -> f64 {
        self.state
            .records
            .first()
            .map_or(f64::NAN, |r| r.reward_of_mean)
    }

    /// Reward of the final search mean.
    pub fn final_reward(&self) -> f64 {
        self.state.final_reward.unwrap_or(f64::NAN)
    }

    /// Iterations until the reward of the mean closed 95 % of its improvement.
    pub fn iterations_to_95(&self) -> Option<usize> {
        episodic::iterations_to_95(&self.state.records, self.final_reward())
    }
}
