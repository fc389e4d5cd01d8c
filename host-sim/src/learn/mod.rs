//! The learner: episodic REPS over ProMP weights (section III.B of the paper), reusable for any
//! objective — the pusher is one.
//!
//! - [`episodic`]: the learning loop. An [`episodic::Objective`] evaluates a batch of weight vectors
//!   (a simulation, a robot); [`episodic::run`] samples from the search distribution, asks the
//!   objective, updates with [`reprise_core::reps::update`] and checkpoints its
//!   [`episodic::State`] after every iteration (bit-identical resume); learning curves and the
//!   iterations to 95 % of the improvement.
//!
//! The learner's other parts belong here too: an ask/tell form of the loop, for evaluations that
//! happen elsewhere, and learning driven by another process.
//!
//! **May use:** `reprise_core`, `nalgebra`, `serde`, `anyhow`, the crate's shapes (`crate::WEIGHTS`) and
//! [`crate::io`] (atomic writes of the checkpoint). It knows nothing of Rapier, the pusher
//! ([`crate::sim`]), datasets, experiments ([`crate::eval`]) or the command line ([`crate::cmd`]);
//! `cargo xtask lint-imports` keeps it so.

pub mod episodic;
