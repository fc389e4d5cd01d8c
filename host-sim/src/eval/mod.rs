//! The paper's experiment: learning the pusher's tasks with the learner, from transferred skills,
//! and what a run or a sweep of runs writes.
//!
//! - [`experiment`]: one run — the setup (dataset, target, source library, initialisation, REPS
//!   settings and their tuned defaults), the initial search distribution by k-NN transfer (section
//!   III.C), the simulated objective ([`experiment::SimObjective`], a [`crate::learn`] objective on
//!   [`crate::sim`] rollouts and rewards), and a run's folder: `checkpoint.json`, `curve.csv`,
//!   `skill.json` and its figures.
//! - [`sweep`]: the evaluation protocol (section IV.B) — presets, plan, cells, shards, merge, packs,
//!   a plan's cost, `runs.csv` — and the choice of what the sweep's figures show;
//!   [`sweep::result`], a finished cell's compact result, and [`sweep::summary`], the summary
//!   statistics and `summary.csv`.
//! - [`figure`]: the figures of runs and sweeps, drawn from plain data (records, states, rollouts).
//! - [`level`]: iterations and rollouts until a run's mean reaches a reward level.
//! - [`lifelong`]: lifelong learning, measured — a library that grows with every learned task,
//!   against learning each task from the baseline.
//!
//! Inside the folder, uses point one way: `sweep` → `experiment` → `figure`, `sweep` →
//! `sweep::summary` → `sweep::result`, and `lifelong` → (`experiment`, `level`).
//!
//! **May use:** [`crate::learn`], [`crate::sim`], [`crate::io`], [`crate::plot`], the crate's shapes
//! and `reprise_core`; not `cmd`.

pub mod experiment;
pub mod figure;
pub mod level;
pub mod lifelong;
pub mod sweep;
