//! The learner: episodic REPS over ProMP weights (section III.B of the paper), reusable for any
//! objective and any number of weights — the pusher is one objective.
//!
//! The learner itself is the crate `reprise-learn` (no Rapier, no plotting, no command line), which
//! this module re-exports under its old paths:
//!
//! - [`learner`]: the ask/tell [`Learner`]: [`Learner::ask`] hands out an iteration's samples and
//!   their mean, [`Learner::tell`] takes their returns and performs the REPS update
//!   ([`reprise_core::reps::update`]); the shape is a const generic `D`.
//! - [`stop`]: the optional [`StopRule`] (stop when the reward of the mean goes flat).
//! - [`checkpoint`]: the learner's [`State`], which is its checkpoint (bit-identical resume).
//! - [`episodic`]: the loop for an objective in the same process ([`episodic::Objective`],
//!   [`episodic::run`]: a thin loop over the learner that checkpoints after every tell); learning
//!   curves and the iterations to 95 % of the improvement.
//!
//! Defined here:
//!
//! - [`protocol`]: learning driven by another process — the JSON-lines ask/tell protocol of
//!   `reprise serve`, resumable after either side restarts, every message validated.
//!
//! **May use:** `reprise_core`, `reprise_learn`, `nalgebra`, `serde`, `serde_json`, `anyhow` and
//! [`crate::io`] (atomic writes of the checkpoint, skill files of any shape). It knows nothing of the
//! pusher's shapes (`crate::WEIGHTS`), Rapier, the pusher (`sim`), datasets, experiments (`eval`) or
//! the command line (`cmd`); `cargo xtask lint-imports` keeps it so.

pub mod protocol;

pub use reprise_learn::{Algorithm, Ask, Config, IterationRecord, Learner, State, StopRule, Tell};
pub use reprise_learn::{checkpoint, episodic, learner, stop};
