//! The learner: episodic REPS over ProMP weights (section III.B of the paper), reusable for any
//! objective and any number of weights — the pusher is one objective.
//!
//! The learner is the crate `reprise-learn` (no Rapier, no plotting, no command line) and its
//! protocol the crate `reprise-protocol`; this module re-exports both:
//!
//! - [`learner`]: the ask/tell [`Learner`]: [`Learner::ask`] hands out an iteration's samples and
//!   their mean, [`Learner::tell`] takes their returns and performs the REPS update
//!   ([`reprise_core::reps::update`]); the shape is a const generic `D`.
//! - [`stop`]: the optional [`StopRule`] (stop when the reward of the mean goes flat).
//! - [`checkpoint`]: the learner's [`State`], which is its checkpoint (bit-identical resume).
//! - [`episodic`]: the loop for an objective in the same process ([`episodic::Objective`],
//!   [`episodic::run`]: a thin loop over the learner that checkpoints after every tell); learning
//!   curves and the iterations to 95 % of the improvement.
//! - [`protocol`]: learning driven by another process — the JSON-lines ask/tell protocol of
//!   `reprise serve`, resumable after either side restarts, every message validated: the crate
//!   `reprise-protocol`.
//!
//! Both are crates of their own, so what they may use is their `Cargo.toml`'s: neither knows the
//! pusher's shapes (`crate::WEIGHTS`), Rapier, the pusher (`sim`), datasets, experiments (`eval`)
//! or the command line (`cmd`).

pub use reprise_protocol as protocol;

pub use reprise_learn::{Algorithm, Ask, Config, IterationRecord, Learner, State, StopRule, Tell};
pub use reprise_learn::{checkpoint, episodic, learner, stop};
