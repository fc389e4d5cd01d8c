//! `reprise lifelong`: lifelong learning, measured ([`crate::eval::lifelong`]).
//!
//! ```text
//! reprise lifelong --dataset A|B|both [--start IDS] [--order IDS] [--orders N] [--start-size M]
//!                  [--seed X] [--init partial|full] [--k K] [--iterations I] [--samples S] --out DIR
//! ```
//!
//! With `--start` and `--order` one order is learned as given; otherwise `--orders` (default 3)
//! orders are drawn with `--seed`: the start set (`--start`, or `--start-size` random tasks) and a
//! random sequence of the other tasks. The folder is locked while the measurement runs and every
//! run in it resumes after a kill.

use crate::eval::experiment;
use crate::eval::lifelong::{self, Order, Plan};
use crate::io::lock::OutputLock;
use anyhow::{Context, Result, ensure};
use std::path::PathBuf;

/// Arguments of `reprise lifelong`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Dataset: A, B or both.
    #[arg(long, default_value = "both")]
    pub dataset: String,
    /// The tasks whose demonstrated skills the library starts with.
    #[arg(long, num_args = 1.., value_delimiter = ',')]
    pub start: Option<Vec<usize>>,
    /// The tasks to learn, in order (with --start; default: seeded random orders).
    #[arg(long, num_args = 1.., value_delimiter = ',', requires = "start",
          conflicts_with_all = ["orders", "seed"])]
    pub order: Option<Vec<usize>>,
    /// Seeded orders to draw when --order is not given (1-100).
    #[arg(long, default_value_t = 3)]
    pub orders: usize,
    /// Size of a drawn start set when --start is not given.
    #[arg(long, default_value_t = 2, conflicts_with = "start")]
    pub start_size: usize,
    /// Seed of the drawn orders.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Transfer of the lifelong runs: partial or full.
    #[arg(long, default_value = "partial")]
    pub init: String,
    /// Source skills chosen by k-NN from the library as it stands.
    #[arg(long, default_value_t = 2)]
    pub k: usize,
    /// REPS iterations of every run (1-20000).
    #[arg(long, default_value_t = 60)]
    pub iterations: usize,
    /// Samples per iteration (2-10000).
    #[arg(long, default_value_t = 60)]
    pub samples: usize,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// The learner: reps (the paper's) or cma-es.
    #[arg(long, default_value = "reps")]
    pub learner: crate::learn::Algorithm,
}

/// The most orders of one measurement.
pub const MAX_ORDERS: usize = 100;

impl Args {
    /// The plan these arguments describe.
    ///
    /// # Errors
    /// Invalid arguments, each named.
    pub fn plan(&self) -> Result<Plan> {
        experiment::check_run_size(self.iterations, self.samples)?;
        ensure!(
            (1..=MAX_ORDERS).contains(&self.orders),
            "--orders must be between 1 and {MAX_ORDERS}, got {}",
            self.orders
        );
        let datasets = if self.dataset.eq_ignore_ascii_case("both") {
            vec!["A".to_string(), "B".to_string()]
        } else {
            vec![
                self.dataset
                    .parse::<crate::sim::dataset::Dataset>()?
                    .to_string(),
            ]
        };
        let orders = match (&self.start, &self.order) {
            (Some(start), Some(order)) => vec![Order {
                start: start.clone(),
                tasks: order.clone(),
            }],
            (start, None) => {
                lifelong::seeded_orders(self.orders, self.start_size, start.as_deref(), self.seed)?
            }
            (None, Some(_)) => anyhow::bail!("--order needs --start"),
        };
        let plan = Plan {
            datasets,
            orders,
            init: self.init.clone(),
            k: self.k,
            iterations: self.iterations,
            samples: self.samples,
            learner: self.learner,
        };
        plan.validate()?;
        Ok(plan)
    }
}

/// Run `reprise lifelong`.
///
/// # Errors
/// Bad arguments, a locked or unwritable folder, or a failing run.
pub fn run(args: Args) -> Result<()> {
    let plan = args.plan()?;
    crate::eval::experiment::prepare_dir(&args.out)?;
    let shown = std::fs::canonicalize(&args.out)
        .with_context(|| format!("cannot resolve {}", args.out.display()))?;
    say!(
        "reprise lifelong: {}; outputs go to {}",
        lifelong::describe(&plan),
        shown.display()
    )?;
    let _lock = OutputLock::acquire(&args.out, "reprise lifelong")?;
    let started = std::time::Instant::now();
    let (_, summaries) = lifelong::run(&plan, &args.out, |line| eprintln!("{line}"), |_, _, _| {})?;
    say!(
        "{:<8} {:>6} {:>12} {:>12} {:>7} {:>12} {:>12} {:>7} {:>10} {:>10}",
        "dataset",
        "order",
        "lifelong",
        "baseline",
        "ratio",
        "lifelong@2x",
        "baseline@2x",
        "ratio",
        "final (L)",
        "final (B)"
    )?;
    for s in &summaries {
        say!(
            "{:<8} {:>6} {:>12} {:>12} {:>7.3} {:>12} {:>12} {:>7.3} {:>10.4} {:>10.4}",
            s.dataset,
            s.order,
            s.lifelong,
            s.baseline,
            s.ratio,
            format!(
                "{}{}",
                s.lifelong_fixed,
                if s.lifelong_unreached > 0 { "*" } else { "" }
            ),
            format!(
                "{}{}",
                s.baseline_fixed,
                if s.baseline_unreached > 0 { "*" } else { "" }
            ),
            s.fixed_ratio,
            s.lifelong_final,
            s.baseline_final
        )?;
    }
    say!(
        "rollouts until each task's mean reached the common level (the lower of the two final \
         rewards), summed over the order; @2x: until it reached a cost twice that of the task's \
         demonstrated skill (* some runs never did and count as their whole budget)"
    )?;
    for ds in &plan.datasets {
        if let (Some(r), Some(f)) = (
            lifelong::mean_ratio(&summaries, ds, |s| s.ratio),
            lifelong::mean_ratio(&summaries, ds, |s| s.fixed_ratio),
        ) {
            say!(
                "dataset {ds}: the lifelong loop needed {:.1} % of the baseline's rollouts to \
                 reach each task's common reward level, {:.1} % to reach twice the demonstrated \
                 cost (mean over {} orders; goal <= 40 %)",
                100.0 * r,
                100.0 * f,
                plan.orders.len()
            )?;
        }
    }
    say!(
        "lifelong.csv, summary.csv and lifelong-*.svg in {} ({:.1} s)",
        shown.display(),
        started.elapsed().as_secs_f64()
    )?;
    Ok(())
}
