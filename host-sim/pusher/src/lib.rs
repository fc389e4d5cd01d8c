//! # reprise-pusher
//!
//! The environment Reprise learns on ([`sim`]): the Rapier planar pusher (scene and kinematics,
//! rollouts and parallel batches), datasets A/B (tasks, scripted demonstrations, library skills),
//! the reward, what the pusher admits from a file, and fitting demonstrations into a skill.
//!
//! **May use:** `reprise_core`, `reprise_files` (the shapes and [`io`], re-exported here so that
//! `crate::io` and `crate::JOINTS` read as in the crates above), `rapier2d`, `rayon`; nothing of
//! the learner, the experiment, plotting or the command line.

pub use reprise_files::io;
pub use reprise_files::{
    BASIS, DESCRIPTOR_POINTS, DESCRIPTOR_STRIDE, DURATION_S, HostDescriptor, HostLibrary,
    HostProMp, HostSkill, HostWeights, JOINTS, LIBRARY_CAPACITY, TICK_S, TICKS, WEIGHTS,
};

pub mod sim;
