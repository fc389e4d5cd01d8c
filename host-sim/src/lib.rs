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
//! fails on a circle or on an edge the table does not allow. The pusher's shapes below stay at the
//! crate root, which uses nothing of the crate. `docs/architecture.md` draws the same map;
//! `docs/api.md` is the learner's API and protocol for users.

// docs/api.md's `rust` blocks are doc tests of this crate
#[cfg(doctest)]
#[doc = include_str!("../../docs/api.md")]
pub struct ApiDoc;

pub mod cmd;
pub mod eval;
pub mod io;
pub mod learn;
pub mod plot;
pub mod sim;

/// Joints of the planar arm.
pub const JOINTS: usize = 3;
/// Basis functions per joint (the paper's 6).
pub const BASIS: usize = 6;
/// Weights of a ProMP: `JOINTS * BASIS` (the paper's 18 parameters).
pub const WEIGHTS: usize = JOINTS * BASIS;
/// Control period: 4 ms.
pub const TICK_S: f64 = 0.004;
/// Ticks per rollout: 1250 (5 s).
pub const TICKS: usize = 1250;
/// Movement duration `T = TICKS * TICK_S`.
pub const DURATION_S: f64 = TICK_S * TICKS as f64;
/// Points of a stored task descriptor: the object position every 10 ticks (40 ms), 125 points.
pub const DESCRIPTOR_POINTS: usize = 125;
/// Ticks between two descriptor points.
pub const DESCRIPTOR_STRIDE: usize = TICKS / DESCRIPTOR_POINTS;
/// Skill slots of a host library (ten tasks per dataset, with room to spare).
pub const LIBRARY_CAPACITY: usize = 16;

/// A weight vector of the host ProMP (`WEIGHTS` entries, joint-major).
pub type HostWeights = nalgebra::SVector<f64, WEIGHTS>;
/// The host ProMP type.
pub type HostProMp = reprise_core::ProMp<f64, JOINTS, BASIS, WEIGHTS>;
/// The host skill type.
pub type HostSkill = reprise_core::Skill<f64, JOINTS, BASIS, WEIGHTS, DESCRIPTOR_POINTS>;
/// The host library type.
pub type HostLibrary =
    reprise_core::Library<f64, JOINTS, BASIS, WEIGHTS, DESCRIPTOR_POINTS, LIBRARY_CAPACITY>;
/// A task descriptor: `DESCRIPTOR_POINTS` object positions `(x, y)` in metres.
pub type HostDescriptor = reprise_core::skill::Descriptor<f64, DESCRIPTOR_POINTS>;
