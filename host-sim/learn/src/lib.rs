//! # reprise-learn
//!
//! The learner: episodic REPS over ProMP weights (section III.B of the paper), reusable for any
//! objective and any number of weights — the pusher of `reprise-sim` is one objective.
//!
//! - [`learner`]: the ask/tell [`Learner`]: [`Learner::ask`] hands out an iteration's samples and
//!   their mean ([`Ask::Iteration`]), [`Learner::tell`] takes their returns
//!   ([`Tell::Iteration`]) and performs the REPS update ([`reprise_core::reps::update`]); after the
//!   last iteration one [`Ask::Final`] asks for the learned mean's return ([`Tell::Final`]). The
//!   shape is a const generic `D`.
//! - [`stop`]: the optional [`StopRule`] (stop when the reward of the mean goes flat).
//! - [`checkpoint`]: the learner's [`State`], which is its checkpoint (bit-identical resume).
//! - [`episodic`]: the loop for an objective in the same process ([`episodic::Objective`],
//!   [`episodic::run`]: a thin loop over the learner that checkpoints after every tell); learning
//!   curves and the iterations to 95 % of the improvement.
//! - [`dispatch`]: [`dimensions!`], from a weight count known at run time to the const generic `D`.
//! - [`io`]: what the checkpoint needs of files: atomic writes, reading with a size cap.
//!
//! **May use:** `reprise_core`, `nalgebra`, `serde`, `serde_json`, `anyhow`, `tempfile`. It knows
//! nothing of the pusher, Rapier, datasets, plotting or a command line: its `Cargo.toml` has none of
//! them, so whoever depends on this crate (`reprise-sim`, the Python module) gets none of them.

pub mod checkpoint;
pub mod dispatch;
pub mod episodic;
pub mod io;
pub mod learner;
pub mod stop;

pub use checkpoint::{IterationRecord, State};
pub use learner::{Algorithm, Ask, Config, Learner, Tell};
pub use stop::StopRule;
