//! A plan's cost: its cells and rollouts ([`cost`]), and its wall time on this machine from a short
//! calibration ([`calibrate`], [`estimate`]), for `reprise sweep --dry-run`.
//!
//! **May use:** [`super::plan`], [`super::cells`], [`super::figures`] (the rollouts of Figure 5),
//! [`crate::eval::experiment`].

use super::cells::Cell;
use super::figures::{aggregate_rollouts, dataset_name};
use super::plan::Plan;
use crate::eval::experiment::{self, Defaults, Init, Setup};
use anyhow::{Context, Result};

/// A plan's size: cells and rollouts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cost {
    /// Cells.
    pub cells: usize,
    /// Rollouts of one cell: `iterations × (samples + 1) + 1`.
    pub rollouts_per_cell: usize,
    /// Rollouts `aggregate` makes (Figure 5); 0 for a shard, which does not aggregate.
    pub aggregate_rollouts: usize,
    /// All rollouts.
    pub rollouts: usize,
}

/// The size of running `cells` of `plan` (all of them, or a shard's), aggregating or not.
pub fn cost(plan: &Plan, all: &[Cell], cells: usize, aggregate: bool) -> Cost {
    let per = plan.iterations * (plan.samples + 1) + 1;
    let agg = if aggregate {
        aggregate_rollouts(plan, all)
    } else {
        0
    };
    Cost {
        cells,
        rollouts_per_cell: per,
        aggregate_rollouts: agg,
        rollouts: cells * per + agg,
    }
}

/// One dataset's calibration: a short learning run of the plan's first cell of that dataset.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The dataset.
    pub dataset: String,
    /// The cell it was drawn from.
    pub cell: String,
    /// Rollouts made.
    pub rollouts: usize,
    /// Wall time (s).
    pub seconds: f64,
    /// Threads of the rayon pool.
    pub threads: usize,
}

impl Calibration {
    /// Wall seconds per rollout on this pool.
    pub fn per_rollout(&self) -> f64 {
        self.seconds / self.rollouts.max(1) as f64
    }
}

/// Iterations of each calibration run.
pub const CALIBRATION_ITERATIONS: usize = 3;

/// Time [`CALIBRATION_ITERATIONS`] REPS iterations (the plan's samples, on the current rayon pool,
/// without checkpoints) from the partial-transfer initial distribution of the plan's first cell of
/// each dataset. Writes nothing.
///
/// # Errors
/// When a run fails.
pub fn calibrate(plan: &Plan, all: &[Cell]) -> Result<Vec<Calibration>> {
    let mut out = Vec::new();
    for ds in &plan.datasets {
        let Some(first) = all.iter().find(|c| dataset_name(c.setup.dataset) == ds) else {
            continue;
        };
        let d = Defaults::for_dataset(first.setup.dataset);
        let setup = Setup {
            init: Init::Partial,
            scale: d.scale(Init::Partial, first.setup.k.max(1)),
            k: first.setup.k.max(1),
            iterations: CALIBRATION_ITERATIONS,
            // the time of a rollout, not of a run: every calibration iteration runs
            stop: None,
            baseline_spread: experiment::BASELINE_RANDOM_STD,
            ..first.setup.clone()
        };
        let started = std::time::Instant::now();
        experiment::run(&setup, None, |_| {})
            .with_context(|| format!("calibrating on cell {}", first.id))?;
        out.push(Calibration {
            dataset: ds.clone(),
            cell: first.id.clone(),
            rollouts: CALIBRATION_ITERATIONS * (plan.samples + 1) + 1,
            seconds: started.elapsed().as_secs_f64(),
            threads: rayon::current_num_threads(),
        });
    }
    Ok(out)
}

/// The estimated wall time (s) of running `cells` (and aggregating, when `aggregate`) from the
/// calibrations of their datasets.
pub fn estimate(
    plan: &Plan,
    all: &[Cell],
    cells: &[&Cell],
    aggregate: bool,
    calibrations: &[Calibration],
) -> f64 {
    let per = |ds: &str| {
        calibrations
            .iter()
            .find(|c| c.dataset == ds)
            .map_or(f64::NAN, Calibration::per_rollout)
    };
    let c = cost(plan, all, 1, false);
    let mut s: f64 = cells
        .iter()
        .map(|cell| c.rollouts_per_cell as f64 * per(dataset_name(cell.setup.dataset)))
        .sum();
    if aggregate {
        for ds in &plan.datasets {
            let one = Plan {
                datasets: vec![ds.clone()],
                ..plan.clone()
            };
            s += aggregate_rollouts(&one, all) as f64 * per(ds);
        }
    }
    s
}
