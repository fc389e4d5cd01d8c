//! `reprise demo`: the main job on built-in defaults. On dataset A, learn one target with full
//! transfer (k = 2), partial transfer (k = 2) and the baseline, print a short table and write the
//! figures.

use crate::eval::experiment::{self, Defaults, Init, Setup};
use crate::sim::dataset::Dataset;
use anyhow::Result;
use std::path::PathBuf;

/// Arguments of `reprise demo`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Target task of dataset A.
    #[arg(long, default_value_t = 7)]
    pub target: usize,
    /// REPS iterations per run.
    #[arg(long, default_value_t = 60)]
    pub iterations: usize,
    /// Output folder.
    #[arg(long, default_value = "reprise-demo")]
    pub out: PathBuf,
}

/// Run `reprise demo`.
///
/// # Errors
/// An unwritable folder or a learning failure.
pub fn run(args: Args) -> Result<()> {
    let dataset = Dataset::A;
    let d = Defaults::for_dataset(dataset);
    experiment::prepare_dir(&args.out)?;
    let library: Vec<usize> = (1..=10).filter(|&t| t != args.target).collect();
    let mut table = Vec::new();
    let mut curves = Vec::new();
    let started = std::time::Instant::now();
    for init in [Init::Full, Init::Partial, Init::Baseline] {
        let setup = Setup {
            dataset,
            target: args.target,
            init,
            k: 2,
            library: library.clone(),
            library_files: Vec::new(),
            iterations: args.iterations,
            samples: 60,
            epsilon: d.epsilon,
            scale: d.scale(init),
            seed: 1,
            estimator: experiment::library_estimator(),
            combine: experiment::CombineRule::default(),
        };
        setup.validate()?;
        let progress =
            super::learn::Progress::new(setup.iterations, &format!("A-{} {init}", args.target));
        let result = experiment::run_into(&setup, &args.out.join(init.to_string()), |s| {
            progress.update(s)
        })?;
        progress.finish();
        let (start, fin, it95) = (
            result.start_reward(),
            result.final_reward(),
            result.iterations_to_95(),
        );
        table.push((init, result.selected.clone(), start, fin, it95));
        curves.push((init, result.state.records.clone()));
    }
    crate::eval::figure::demo_figure(&args.out, &curves)?;
    println!(
        "Reprise demo: dataset A, target {}, {} iterations x 60 samples",
        args.target, args.iterations
    );
    println!(
        "{:<10} {:<10} {:>12} {:>12} {:>14}",
        "init", "sources", "start", "final", "iters to 95%"
    );
    for (init, sel, start, fin, it) in &table {
        let sel = sel
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join(",");
        let sel = if *init == Init::Baseline {
            "-".to_string()
        } else {
            sel
        };
        let it = it.map_or("-".to_string(), |i| i.to_string());
        println!(
            "{:<10} {:<10} {start:>12.4} {fin:>12.4} {it:>14}",
            init.to_string(),
            sel
        );
    }
    println!(
        "rewards are -cost (higher is better); figures and learned skills in {} ({:.1} s)",
        args.out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
