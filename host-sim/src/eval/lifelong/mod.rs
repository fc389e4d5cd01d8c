//! Lifelong learning, measured (`reprise lifelong`): a robot delivered with a few demonstrated
//! skills learns the remaining tasks one after another; each task is learned from the `k` nearest
//! skills of the library as it stands (k-NN transfer, [`crate::eval::experiment`]), and each learned
//! skill joins the library. The comparison learns every task from the baseline instead, with the
//! delivered skills as its library (the paper's baseline: their mean and random parameters, no
//! transfer). Both runs of a task have the same budget (iterations x samples).
//!
//! **What is counted.** For each task the two runs are compared at one reward level: the lower of
//! their final rewards (the reward of the learned mean), a level both reach. The rollouts a run
//! needed until its search mean first reached it are [`level::rollouts_to_level`](crate::eval::level::rollouts_to_level) (`i (S + 1) + 1`
//! after `i` updates: 1 when the initial mean already does). Summed over the tasks in the order
//! they were learned this gives the cumulative rollouts of the lifelong loop and of the baseline;
//! their ratio (total lifelong / total baseline, per order, then the mean over orders) is the
//! headline number, with the final rewards beside it.
//!
//! **Orders.** An order is a start set (the delivered skills: built-in library skills fitted to the
//! tasks' scripted demonstrations) and the sequence of the other tasks. Orders are given, or drawn
//! from a seeded PCG32 stream ([`seeded_orders`]). The lifelong run of task `t` at order `n` has
//! seed `100 n + t`; a baseline run a seed hashed from its start set and task.
//!
//! **Folders.** `OUT/lifelong.json` (the plan; another plan in the same folder is refused),
//! per dataset and order `OUT/<ds>/order-<n>/library/` (the library as it grew: `NNN-NAME.json`
//! skill files with their provenance, `io::library`), `OUT/<ds>/order-<n>/<pos>-t<task>/` (the
//! lifelong run of each task), `OUT/<ds>/baseline/s<start>/t<task>/` (the baseline runs, shared by
//! orders with the same start set), `OUT/lifelong.csv` (one row per dataset, order and task) and
//! `OUT/lifelong-<ds>.svg` (cumulative rollouts over tasks learned, both curves, mean ± std over
//! orders). Every run folder is resumable, so a killed `reprise lifelong` continues where it stopped.
//!
//! Built on [`experiment::run_into`](crate::eval::experiment::run_into) (hence on `learn::episodic::run`): the loop does not depend
//! on how a run is driven.
//!
//! **Modules**, each re-exported here: `plan` ([`Plan`], [`Order`]s, `lifelong.json`), `run` (the
//! loop), `summary` ([`TaskResult`], [`OrderSummary`]), `outputs` (`lifelong.csv` and the
//! figure). Uses point one way: `run` → `outputs` → `summary`, and `run` → `plan`.

mod outputs;
mod plan;
mod run;
mod summary;
#[cfg(test)]
mod tests;

pub use plan::{Order, Plan, TASKS, describe, seeded_orders};
pub use run::{FIXED_LEVEL_FACTOR, Joined, fixed_level, run};
pub use summary::{OrderSummary, TaskResult, mean_ratio, summarise};
