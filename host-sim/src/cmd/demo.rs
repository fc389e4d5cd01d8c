//! `reprise demo`: the main job on built-in defaults. On dataset A, learn one target with full
//! transfer (k = 2), partial transfer (k = 2) and the baseline, print a short table and write the
//! figures.
//!
//! The table compares the three runs at one reward level: the lowest of their final rewards, which
//! each run reaches; "iters to R >= L" is the number of updates after which its search mean first
//! reached it (0: the initial mean already did; [`crate::eval::level`]). Where the outputs go is
//! printed first; the folder is locked while the demo runs.

use crate::eval::experiment::{self, Init, Setup};
use crate::eval::level;
use crate::io::lock::OutputLock;
use crate::sim::dataset::Dataset;
use anyhow::{Context, Result};
use std::path::PathBuf;

/// Arguments of `reprise demo`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Target task of dataset A.
    #[arg(long, default_value_t = 7)]
    pub target: usize,
    /// REPS iterations per run (1-20000).
    #[arg(long, default_value_t = 60)]
    pub iterations: usize,
    /// Output folder.
    #[arg(long, default_value = "reprise-demo")]
    pub out: PathBuf,
}

/// Samples per iteration of the demo's runs.
pub const SAMPLES: usize = experiment::SAMPLES;

/// Run `reprise demo`.
///
/// # Errors
/// Bad arguments, an unwritable or locked folder, or a learning failure.
pub fn run(args: Args) -> Result<()> {
    let dataset = Dataset::A;
    let library: Vec<usize> = (1..=10).filter(|&t| t != args.target).collect();
    let setups = [Init::Full, Init::Partial, Init::Baseline].map(|init| Setup {
        library: library.clone(),
        iterations: args.iterations,
        samples: SAMPLES,
        ..Setup::defaults(dataset, experiment::Target::Task(args.target), init, 2)
    });
    for s in &setups {
        s.validate()?;
    }
    experiment::prepare_dir(&args.out)?;
    let shown = std::fs::canonicalize(&args.out)
        .with_context(|| format!("cannot resolve {}", args.out.display()))?;
    say!(
        "Reprise demo: dataset A, target {}, {} iterations x {SAMPLES} samples; outputs go to {}",
        args.target,
        args.iterations,
        shown.display()
    )?;
    let _lock = OutputLock::acquire(&args.out, "reprise demo")?;
    let mut results = Vec::new();
    let mut curves = Vec::new();
    let started = std::time::Instant::now();
    for setup in &setups {
        let init = setup.init;
        let progress =
            super::learn::Progress::new(setup.iterations, &format!("A-{} {init}", args.target));
        let result = experiment::run_into(
            setup,
            &args.out.join(init.to_string()),
            |n| progress.resuming(n),
            |s| progress.update(s),
        )?;
        progress.finish();
        curves.push((init, result.state.records.clone()));
        results.push((init, result));
    }
    crate::eval::figure::demo_figure(&args.out, &curves)?;
    print_table(&results, started.elapsed())
}

/// The demo's table: per initialisation its sources, start and final rewards, and the updates
/// to the lowest final reward (which every run reaches).
fn print_table(results: &[(Init, experiment::RunResult)], took: std::time::Duration) -> Result<()> {
    let common = results
        .iter()
        .map(|(_, r)| r.final_reward())
        .fold(f64::INFINITY, f64::min);
    let column = format!("iters to R >= {common:.4}");
    say!(
        "{:<10} {:<10} {:>12} {:>12} {:>w$}",
        "init",
        "sources",
        "start",
        "final",
        column,
        w = column.len()
    )?;
    for (init, result) in results {
        let sel = if *init == Init::Baseline {
            "-".to_string()
        } else {
            // the demo's sources are tasks
            result
                .selected
                .iter()
                .map(|id| match id {
                    experiment::SourceId::Task(t) => t.to_string(),
                    experiment::SourceId::File(n) => format!("file {n}"),
                })
                .collect::<Vec<_>>()
                .join(",")
        };
        let it = level::updates_to_level(&result.state.records, result.final_reward(), common)
            .map_or("-".to_string(), |i| i.to_string());
        say!(
            "{:<10} {:<10} {:>12.4} {:>12.4} {it:>w$}",
            init.to_string(),
            sel,
            result.start_reward(),
            result.final_reward(),
            w = column.len()
        )?;
    }
    say!(
        "rewards are -cost (higher is better); start: the initial mean, final: the learned mean; \
         R >= {common:.4}: the lowest final reward, reached by every run, after that many updates \
         ({:.1} s)",
        took.as_secs_f64()
    )?;
    Ok(())
}
