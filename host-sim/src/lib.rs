//! # reprise-sim
//!
//! The host side of Reprise: the learner, the Rapier planar pusher it learns on, the paper's
//! experiment and the `reprise` program. Learning runs in `f64` on the shapes below; the firmware
//! replays in `f32`.
//!
//! ## The pipeline, folder by folder
//!
//! ```text
//! demos --fit--> library --k-NN, transfer--> N(mu, Sigma) --REPS--> learned skill --> blob
//! sim::dataset   sim::dataset  eval::experiment    learn::Learner    io::skill_file   cmd::export
//!                                                    |       ^
//!                                            samples v       | costs
//!        learn::episodic::run asks, eval::experiment::SimObjective (sim::rollout, sim::reward) tells
//! ```
//!
//! | folder | holds | may use |
//! |---|---|---|
//! | [`learn`] | the reusable learner: ask/tell REPS over any number of weights, its checkpoint, the in-process loop, the protocol of `reprise serve`, curve statistics | core, [`io`] |
//! | [`sim`] | the pusher: scene, kinematics, Rapier rollouts, datasets A/B, reward | core, [`io`] |
//! | [`eval`] | the paper's experiment: run setup and transfer, the sweep, figures | [`learn`], [`sim`], [`io`], [`plot`] |
//! | [`io`] | files: atomic writes, skill files | core |
//! | [`plot`] | generic SVG drawing: workspace panels, line charts, bars | [`io`] |
//! | [`cmd`] | the subcommands of `reprise`, one module each | everything |
//!
//! ("core" is `reprise_core`; every folder but `plot` and `learn` may use the shapes below: the
//! learner takes its shape as a const generic.)
//!
//! Uses point one way — `cmd → eval → (learn, sim) → reprise_core`, with `io` and `plot` beneath the
//! folders that use them — and there is no import circle between modules; `cargo xtask lint-imports`
//! fails on a circle or on an edge the table does not allow. [`io`] is the crate `reprise-files`
//! and [`sim`] the crate `reprise-pusher`, re-exported here, so what they may use is their
//! `Cargo.toml`'s; the pusher's shapes are defined in `reprise-files` and re-exported at the crate
//! root. `docs/architecture.md` draws the same map;
//! `docs/api.md` is the learner's API and protocol for users.

// docs/api.md's `rust` blocks are doc tests of this crate
#[cfg(doctest)]
#[doc = include_str!("../../docs/api.md")]
pub struct ApiDoc;

pub mod cmd;
pub mod eval;
pub mod learn;
pub mod plot;

/// Files: the crate `reprise-files`.
pub use reprise_files::io;
/// The pusher's shapes, defined in `reprise-files`.
pub use reprise_files::{
    BASIS, DESCRIPTOR_POINTS, DESCRIPTOR_STRIDE, DURATION_S, HostDescriptor, HostLibrary,
    HostProMp, HostSkill, HostWeights, JOINTS, LIBRARY_CAPACITY, TICK_S, TICKS, WEIGHTS,
};
/// The pusher: the crate `reprise-pusher`.
pub use reprise_pusher::sim;
