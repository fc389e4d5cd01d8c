//! The pusher: one environment, simulated with Rapier — a 3-DOF planar arm with an open gripper
//! pushing a cylinder across a table, its datasets and its reward.
//!
//! - [`scene`]: geometry, masses, limits and gains of the arm and the cylinder; forward and inverse
//!   kinematics. Plain numbers, no Rapier.
//! - [`rollout`]: the Rapier world ([`rollout::Scene`]) and the execution of a ProMP's mean weights,
//!   4 ms per tick, 1250 ticks ([`rollout::Rollout`]); parallel batches.
//! - [`dataset`]: datasets A and B — ten tasks, scripted demonstrations, the fitted library skills — and
//!   the scene of a dataset.
//! - [`reward`]: the paper's reward `R = a r_T + b r_p` as a cost, with its calibration.
//! - [`fit`]: demonstrations in, skill out — a ProMP fitted to recorded demonstrations as the
//!   library is fitted, checked by `plausible`.
//! - [`plausible`]: what the pusher accepts from a file — a skill's dataset, duration, basis,
//!   mean trajectory (the robot profile) and descriptor (the table); a target path on the table.
//!
//! Inside the folder, uses point one way: `reward` → `dataset` → `rollout` → `scene`, and
//! `plausible` → (`dataset`, `rollout`, `scene`), `fit` → (`plausible`, `dataset`, `rollout`).
//!
//! **May use:** `reprise_core`, the crate's shapes (`crate::JOINTS`, `crate::HostSkill`, …) and
//! [`crate::io`]. Nothing here knows of learning (`learn`), experiments (`eval`) or
//! the command line (`cmd`).

pub mod dataset;
pub mod fit;
pub mod plausible;
pub mod reward;
pub mod rollout;
pub mod scene;
