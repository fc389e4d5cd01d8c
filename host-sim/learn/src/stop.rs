//! A stopping rule for the learner: stop when the reward of the search mean has gone flat.
//!
//! After iteration `t`'s update, with `r_i` the reward of the mean of iteration `i`
//! ([`crate::IterationRecord::reward_of_mean`]), the rule `(w, tol)` stops the run when
//!
//! ```text
//! t + 1 >= w   and   max(r_{t-w+1}, …, r_t) - min(r_{t-w+1}, …, r_t) < tol
//! ```
//!
//! and the run ends with the mean that update gave, `mu_{t+1}`, evaluated once like the mean after
//! the last iteration of a full run. It is Hansen's `TolFun` ("The CMA Evolution Strategy: A
//! Tutorial", 2016, appendix B.3: the range of the best values of the last `10 + ceil(30 n /
//! lambda)` generations below a tolerance) applied to the reward of the mean, which the learner
//! evaluates every iteration anyway, rather than to the best sample of a generation.
//!
//! The rule reads only the records, and iteration `i` draws its samples from the PRNG stream
//! `(seed, i)`: a stopped run is the prefix of the run without the rule, up to its iteration `t`,
//! and its final reward is that run's `r_{t+1}`. So a rule can be measured on the curves of runs
//! made without it (`docs/results/stop-rule.py` does, and chose `w = 20`, `tol = 0.002` on the
//! validation tasks: docs/results.md, "A stopping rule"). The paper runs a fixed number of
//! iterations; the rule is off unless asked for.
//!
//! **May use:** `serde`, `anyhow`.

use anyhow::{Result, ensure};
use serde::{Deserialize, Serialize};

/// Stop when the reward of the mean of the last `window` iterations spans less than `tol`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StopRule {
    /// Iterations the span is taken over (at least 2).
    pub window: usize,
    /// The span below which the run stops (finite and positive), in reward.
    pub tol: f64,
}

impl StopRule {
    /// The rule chosen on the validation tasks (docs/results.md, "A stopping rule").
    pub const VALIDATED: Self = Self {
        window: 20,
        tol: 0.002,
    };

    /// Check the rule.
    ///
    /// # Errors
    /// A window below 2, a tolerance that is not finite and positive.
    pub fn validate(&self) -> Result<()> {
        ensure!(
            self.window >= 2,
            "--stop-window must be at least 2, got {}",
            self.window
        );
        ensure!(
            self.tol.is_finite() && self.tol > 0.0,
            "--stop-tol must be finite and positive, got {}",
            self.tol
        );
        Ok(())
    }

    /// Check the rule for runs of `iterations` iterations: [`StopRule::validate`], and a window
    /// below `iterations`, without which the rule could never stop a run.
    ///
    /// # Errors
    /// Those of [`StopRule::validate`], or a window of `iterations` or more.
    pub fn validate_for(&self, iterations: usize) -> Result<()> {
        self.validate()?;
        ensure!(
            self.window < iterations,
            "--stop-window {} must be below --iterations {iterations}: the rule could never stop \
             the run",
            self.window
        );
        Ok(())
    }

    /// Whether the run stops after the iterations whose rewards of the mean are `rewards` (in
    /// order, the latest last).
    pub fn stops(&self, rewards: &[f64]) -> bool {
        let Some(first) = rewards.len().checked_sub(self.window) else {
            return false;
        };
        let last = &rewards[first..];
        let hi = last.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let lo = last.iter().copied().fold(f64::INFINITY, f64::min);
        hi - lo < self.tol
    }

    /// The iteration after whose update a run with the rewards of the mean `curve` (one per
    /// iteration, without the rule) would stop, or `None` when it would not before the curve's last
    /// iteration.
    pub fn stop_at(&self, curve: &[f64]) -> Option<usize> {
        (0..curve.len().saturating_sub(1)).find(|&t| self.stops(&curve[..=t]))
    }
}

impl std::fmt::Display for StopRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the reward of the mean spans less than {} over {} iterations",
            self.tol, self.window
        )
    }
}

// The one rule of every property test: a fixed seed (docs/testing.md).
#[cfg(test)]
#[path = "../../../core/src/testing.rs"]
mod testing;

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn rule(window: usize, tol: f64) -> StopRule {
        StopRule { window, tol }
    }

    #[test]
    fn a_rule_with_an_unknown_field_is_refused() {
        let r: StopRule = serde_json::from_str(r#"{"window": 20, "tol": 0.002}"#).unwrap();
        assert_eq!(r, StopRule::VALIDATED);
        let e = serde_json::from_str::<StopRule>(r#"{"window": 20, "tol": 0.002, "tl": 1}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field `tl`"), "{e}");
    }

    #[test]
    fn stops_on_a_flat_window_and_not_before_it_is_full() {
        let r = rule(3, 0.01);
        assert!(!r.stops(&[]));
        assert!(!r.stops(&[-1.0, -1.0]));
        assert!(r.stops(&[-1.0, -1.0, -1.0]));
        // the span is taken over the last three only
        assert!(r.stops(&[-5.0, -1.0, -1.005, -1.0]));
        assert!(
            !rule(3, 0.5).stops(&[-5.0, -1.0, -1.5, -1.0]),
            "a span equal to tol goes on"
        );
        // a fall counts like a rise
        assert!(!r.stops(&[-1.0, -1.0, -1.5]));
    }

    #[test]
    fn stop_at_is_the_first_flat_window_before_the_last_iteration() {
        let r = rule(2, 0.1);
        assert_eq!(r.stop_at(&[-3.0, -2.0, -1.95, -1.9, -1.0]), Some(2));
        assert_eq!(r.stop_at(&[-3.0, -2.0, -1.0]), None);
        // flat only at the last iteration: that run has ended anyway
        assert_eq!(r.stop_at(&[-3.0, -2.0, -2.0]), None);
        assert_eq!(r.stop_at(&[]), None);
    }

    #[test]
    fn a_bad_rule_is_refused_naming_the_option() {
        let e = |r: StopRule| format!("{:#}", r.validate().unwrap_err());
        assert!(e(rule(1, 0.1)).contains("--stop-window must be at least 2, got 1"));
        assert!(e(rule(5, 0.0)).contains("--stop-tol"));
        assert!(e(rule(5, -1.0)).contains("--stop-tol"));
        assert!(e(rule(5, f64::NAN)).contains("--stop-tol"));
        assert!(e(rule(5, f64::INFINITY)).contains("--stop-tol"));
        StopRule::VALIDATED.validate().unwrap();
        // a window as long as the runs could never stop one
        assert!(
            format!("{:#}", rule(5, 0.1).validate_for(5).unwrap_err())
                .contains("--stop-window 5 must be below --iterations 5")
        );
        assert!(format!("{:#}", rule(5, 0.0).validate_for(50).unwrap_err()).contains("--stop-tol"));
        rule(5, 0.1).validate_for(6).unwrap();
    }

    proptest! {
        #![proptest_config(super::testing::seeded(256, 0x5709))]

        /// The rule reads the last `window` rewards only, and stops exactly when their span is
        /// below `tol`.
        #[test]
        fn stops_iff_the_last_window_spans_less_than_tol(
            head in prop::collection::vec(-10.0f64..0.0, 0..30),
            tail in prop::collection::vec(-10.0f64..0.0, 2..12),
            tol in 1e-4f64..5.0,
        ) {
            let r = rule(tail.len(), tol);
            let mut curve = head.clone();
            curve.extend(&tail);
            let span = tail.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                - tail.iter().copied().fold(f64::INFINITY, f64::min);
            prop_assert_eq!(r.stops(&curve), span < tol);
            prop_assert_eq!(r.stops(&curve), r.stops(&tail));
            // fewer values than the window never stop
            prop_assert!(!r.stops(&tail[1..]));
        }

        /// `stop_at` is the first iteration at which `stops` holds, never the last one.
        #[test]
        fn stop_at_is_the_first_iteration_that_stops(
            curve in prop::collection::vec(-3.0f64..0.0, 0..60),
            window in 2usize..10,
            tol in 1e-3f64..1.0,
        ) {
            let r = rule(window, tol);
            match r.stop_at(&curve) {
                Some(t) => {
                    prop_assert!(t + 1 < curve.len());
                    prop_assert!(r.stops(&curve[..=t]));
                    prop_assert!((0..t).all(|u| !r.stops(&curve[..=u])));
                }
                None => prop_assert!((0..curve.len().saturating_sub(1))
                    .all(|u| !r.stops(&curve[..=u]))),
            }
        }
    }
}
