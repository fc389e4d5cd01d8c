//! # reprise-files
//!
//! What Reprise reads and writes ([`io`]): skill files (validated, checksummed JSON, for the pusher
//! and for any shape), demonstrations and object paths as CSV, library folders, the firmware blob
//! of a skill, the output folder's lock, atomic writes and bounded reads; and the pusher's shapes
//! below, in which the skill files are typed and which every later crate shares.
//!
//! **May use:** `reprise_core` (skills, blobs, the robot profile), `reprise_learn` (its atomic
//! writes and bounded reads, and the learner a skill's provenance names), `serde`, `serde_json`;
//! nothing of Rapier, plotting or the command line.

pub mod io;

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
