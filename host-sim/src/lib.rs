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
//! | path | holds | is |
//! |---|---|---|
//! | [`learn`] | the reusable learner: ask/tell REPS over any number of weights, its checkpoint, the in-process loop, curve statistics; [`learn::protocol`], the protocol of `reprise serve` | the crates `reprise-learn` and `reprise-protocol` |
//! | [`sim`] | the pusher: scene, kinematics, Rapier rollouts, datasets A/B, reward | the crate `reprise-pusher` |
//! | [`io`] | files: atomic writes, skill files, CSV, library folders, locks, blobs | the crate `reprise-files` |
//! | [`plot`] | SVG pictures from plain data: workspace panels, line charts, bars, paper figures | the crate `reprise-plot` |
//! | [`eval`] | the paper's experiment: run setup and transfer, the sweep, figures, lifelong | a folder: may use all of the above |
//! | [`cmd`] | the subcommands of `reprise`, one module each | a folder: may use everything |
//!
//! What a crate may use is its `Cargo.toml`'s, and Cargo refuses anything else; the pusher's shapes
//! are defined in `reprise-files` and re-exported at the crate root (the learner takes its shape as
//! a const generic). Of the two folders, `cmd` uses `eval` and never the other way;
//! `cargo xtask lint-layers` checks that one rule. `docs/architecture.md` draws the same map;
//! `docs/api.md` is the learner's API and protocol for users.

// docs/api.md's `rust` blocks are doc tests of this crate
#[cfg(doctest)]
#[doc = include_str!("../../docs/api.md")]
pub struct ApiDoc;

pub mod cmd;
pub mod eval;
pub mod learn;

/// SVG pictures rendered to text: the crate `reprise-plot`.
pub use reprise_plot as plot;

/// Files: the crate `reprise-files`.
pub use reprise_files::io;
/// The pusher's shapes, defined in `reprise-files`.
pub use reprise_files::{
    BASIS, DESCRIPTOR_POINTS, DESCRIPTOR_STRIDE, DURATION_S, HostDescriptor, HostLibrary,
    HostProMp, HostSkill, HostWeights, JOINTS, LIBRARY_CAPACITY, TICK_S, TICKS, WEIGHTS,
};
/// The pusher: the crate `reprise-pusher`.
pub use reprise_pusher::sim;
