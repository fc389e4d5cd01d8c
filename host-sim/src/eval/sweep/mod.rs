//! The paper's evaluation protocol (section IV.B) as a list of independent cells, and what a sweep
//! writes: per-cell checkpoints and compact results, packs, the merge of shards, `runs.csv`,
//! `summary.csv`, `settings.csv` and the figures.
//!
//! For every target of a dataset, the other nine skills form the library. A *cell* is one learning
//! run: a target, a source set, an initialisation (and, in the ablation, the library's covariance
//! estimator and the rule combining k covariances) and a repeat. The paper's 46 source sets per
//! target are the 9 single skills (small library N = k = 1), the 36 pairs (N = k = 2) and all nine
//! (k = 9); the large-library settings with k = 1 and k = 2 are the single/pair chosen by k-NN from
//! all nine, so they are the same runs, labelled twice in the summary. Each source set has its own
//! baseline run, whose `mu_N` is the mean of that source set.
//!
//! ## Presets
//!
//! | preset | cells per target and repeat | repeats × iterations (× 60 samples) | default targets | cells, both datasets | rollouts |
//! |---|---|---|---|---|---|
//! | `quick` | large library: k-NN k = 1, 2, 9 × {partial, full} + the baseline on all nine: 7 | 1 × 40 | 1-10 | 140 | 3.4e5 |
//! | `large` | as `quick` (the paper's Figure 2) | 5 × 200 | 1-10 | 700 | 8.5e6 |
//! | `small` | 46 source sets × {partial, full, its baseline}: 138 (Figures 3 and 4) | 1 × 60 | 2, 4, 9 | 828 | 3.0e6 |
//! | `ablation` | large library, k = 2, full transfer, {ML, inverse-Wishart} × {mixture, average}: 4 | 2 × 200 | 1-10 | 160 | 2.0e6 |
//! | `paper` | as `small` | 5 × 200 | 1-10 | 13800 | 1.7e8 |
//!
//! A cell costs `iterations × (samples + 1) + 1` rollouts (the samples and the mean per iteration,
//! the final mean); `aggregate` adds the rollouts of Figure 5. `reprise sweep --dry-run` prints a
//! plan's counts and its wall time on the machine it runs on, from a short calibration
//! ([`calibrate`]); `docs/sweep.md` lists the measured figures. The small preset's targets (2, a
//! straight push; 4, a diagonal; 9, an arc) were fixed by the lead before any result was seen. The
//! ablation's inverse-Wishart, mixture cell is the same run (same id, seed and result) as the large
//! preset's k = 2 full cell; the other variants' ids end in `-ml`, `-average` or `-ml-average`.
//!
//! Summary labels ([`label::Label`], printed and parsed in [`label`]): `large k=K INIT` (the k-NN
//! choice from all nine), `large baseline`, `small N=K k=K INIT` (every source set of size K) and
//! `small N=K baseline`, in the `small` and `paper` presets `all k=K INIT` and `all baseline` (every
//! run with K sources, the paper's Figure 4), and in the ablation `large k=2 full [ESTIMATOR,
//! COMBINE]` (`[ml, average]`, …). `settings.csv` holds each label of the summary with its parts as
//! typed columns ([`label::COLUMNS`]: library, library_size, k, init, estimator, combine), by which
//! the analysis scripts of `docs/results` select rows instead of printing or parsing labels.
//!
//! ## Files
//!
//! A sweep folder holds `sweep.json` (the [`Plan`]), per cell `cells/<id>/checkpoint.json` (after
//! every iteration, to resume) and, once finished, `cells/<id>/result.json` (the compact result,
//! [`result`]), optionally the pack `results.jsonl.gz` of its results ([`pack`]; [`carry`] starts a
//! folder from the still-current results of another), and after the last cell `runs.csv`,
//! `summary.csv` and `settings.csv` ([`summary`]) and the figures. Every output is computed from the
//! compact results alone, so that an unsharded run, a merge of shard folders and a merge of packs
//! give byte-identical files. Every result is checked against the plan's cell of its id (its
//! fingerprint: setup, seed, program version, reward constants) wherever it is read.
//!
//! Every cell's seed is derived from its identity (FNV-1a of its id), so a cell gives the same result
//! whichever shard, process or thread count runs it; `--shard i/n` runs the cells whose position in
//! the (fixed) enumeration is `i - 1` modulo `n`.
//!
//! With a stop rule (`--stop-window W --stop-tol T`, the plan's `stop`; off by default, the paper's
//! fixed budget) every run ends once the reward of its mean goes flat ([`StopRule`](crate::learn::StopRule)). The cells keep
//! their ids and so their seeds, and carry the rule in their fingerprints: a stopped cell is the
//! prefix of the same cell run without the rule, and the summary reads it as holding its final
//! mean for the rest of the budget ([`summary`]).
//!
//! ## Modules
//!
//! One file per concept, each re-exported here: `plan` (presets, bounds, [`Plan`]), `cells`
//! ([`Cell`]s, their ids and seeds, [`Shard`]s), `folder` (a sweep folder's plan, results and lock,
//! audited against a plan), `carry`, `run`, `merge`, `pack`, `outputs` (`runs.csv`, `summary.csv`,
//! `settings.csv`, the figures' files), `figures` (what Figures 2-6 show), `cost` (`--dry-run`'s
//! counts and calibration); [`label`], [`result`] and [`summary`] are public modules. Uses point one way: `run`, `merge`
//! → `outputs` → `figures` → `cells` → `plan`, and every file → `folder` where it reads a folder.

pub mod label;
pub mod result;
pub mod summary;

mod carry;
mod cells;
mod cost;
mod figures;
mod folder;
mod merge;
mod outputs;
mod pack;
mod plan;
mod run;
#[cfg(test)]
mod tests;

pub use carry::{CarryReport, carry};
pub use cells::{Cell, Shard, ablation_variants, cells, estimator_tag, owned};
pub use cost::{CALIBRATION_ITERATIONS, Calibration, Cost, calibrate, cost, estimate};
pub use figures::aggregate_rollouts;
pub use folder::{finished_cells, read_plan};
pub use merge::merge;
pub use outputs::{RUNS_HEADER, aggregate};
pub use pack::{PackReport, pack};
pub use plan::{
    DEFAULT_SAMPLES, MAX_ITERATIONS, MAX_REPEATS, MAX_SAMPLES, MIN_SAMPLES, Overrides, Plan, Preset,
};
pub use run::{RunReport, run};
