//! One learning experiment: a target task of a dataset, a source library, an initialisation
//! (baseline, partial or full transfer, section III.C) and the REPS settings; the simulated objective;
//! and the files a run writes.
//!
//! **Defaults** (per dataset, [`Defaults::for_dataset`]): the paper hand-tuned the scale `s` and does
//! not give the KL bound `epsilon`. Reprise's values were tuned with `examples/tune.rs` (60 iterations,
//! k = 2, seed 1, `epsilon = 0.5`) on four *validation* tasks per dataset (ids 11-14, built like the
//! ten tasks but none of them), never on the reported targets: per dataset and initialisation the
//! `s` of `{0.005, 0.01, 0.02, 0.05}` (partial, baseline) and `{0.05, 0.2, 0.5}` (full) with the best
//! mean final reward. Full transfer's library estimator was chosen in the same grid
//! ([`dataset::LIBRARY_ESTIMATOR`](crate::sim::dataset::LIBRARY_ESTIMATOR)); its combination rule for `k >= 2` ([`Defaults::combine`]) on
//! the same tasks at 200 iterations (`combine` and `blend` grids, seed 1: the best mean over k = 2
//! and 9 per dataset, the mixture on A and the average plus 10 % of the spread of the means on B),
//! then checked on four more validation tasks and two new seeds (`lambda` grid). The two starts far
//! from the target, partial transfer from [`MANY_SKILLS`] or more skills and the baseline, got their
//! `s` on all eight validation tasks at 200 iterations (`scales` grid, seed 1: partial k = 9 in
//! `{0.005, 0.02, 0.05, 0.2, 0.5}`, the baseline in `{0.05, 0.2, 0.5}`), and so did full transfer
//! from [`MANY_SKILLS`] or more (`wide` grid, seed 1: full and partial k = 9 in `{0.5, 1, 2}`; full
//! transfer took 1, partial kept 0.5). The scales shipped at the edge of the grid that chose them
//! were revisited on the eight validation tasks at 200 iterations, seeds 1-2 (`edges` grid: partial
//! transfer from one or two skills, full transfer from one skill, B's baseline; the rule, written
//! down before the grid ran, replaces a shipped scale beaten by 0.01 in mean final reward): only
//! A's full transfer from one skill changed, 0.5 to 1 ([`Defaults::scale_full_one`]). The grids
//! and their results are in `docs/results.md`.
//!
//! **Baseline.** `mu_r`, the paper's "randomly drawn parameters", is drawn as
//! `mu_r ~ N(mu_N, BASELINE_RANDOM_STD^2 I)` from the run's own PRNG stream `(seed, u64::MAX)`.
//! The paper does not say how `mu_r` is drawn; the spread was set when the baseline was built and
//! never tuned. It decides how much the baseline trails partial transfer from the whole library
//! (the same `mu_N` without the random part): `docs/results.md`, "The baseline's random parameters"
//! (`examples/tune.rs mu-r`).
//!
//! **Seeds.** A run's seed defaults to 1; the sweep derives one from the cell's identity.
//!
//! **Modules**, each re-exported here: `defaults` (a run's bounds, [`Defaults`], [`Init`],
//! [`CombineRule`]), `setup` ([`Setup`], [`LibraryFile`], their checks), `objective`
//! ([`SimObjective`]), `initial` (the source library and k-NN transfer), `run`, `result`
//! ([`RunResult`]), `folder` (a run's folder and outputs), `provenance` (a learned skill's file).
//! Uses point one way: `run` → (`folder` → `provenance`, `initial`, `objective`) → `setup` →
//! `defaults`.

mod defaults;
mod folder;
mod initial;
mod objective;
mod provenance;
mod result;
mod run;
mod setup;
#[cfg(test)]
mod tests;

pub use defaults::{
    BASELINE_RANDOM_STD, CombineRule, Defaults, ITERATIONS, Init, MANY_SKILLS, MAX_BASELINE_SPREAD,
    MAX_ITERATIONS, MAX_SAMPLES, MIN_SAMPLES, REPS_FLOOR, SAMPLES, check_baseline_spread,
    check_run_size, check_scale, check_scale_of, is_protocol_spread, max_scale,
};
pub use folder::{RUN_FILES, check_run_dir, prepare_dir, write_outputs};
pub use initial::{initial, random_parameters, source_library};
pub use objective::SimObjective;
pub use provenance::{learned_file, sources};
pub use result::RunResult;
pub use run::{resume_point, run, run_into};
pub use setup::{LibraryFile, Setup, SourceId, Target, TargetPath, library_estimator};
