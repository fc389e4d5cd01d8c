//! `reprise learn`: learn a new skill with REPS from a transferred initial distribution.
//!
//! ```text
//! reprise learn --dataset A|B --target N --init baseline|partial|full --k K [--library all|SKILLS...]
//!               [--iterations I] [--samples S] [--epsilon E] [--scale s] [--seed X] --out DIR
//! ```
//!
//! DIR receives `checkpoint.json` after every iteration (atomically; a killed run started again with
//! the same arguments resumes from it), then `curve.csv`, `skill.json`, `curve.svg` and
//! `workspace.svg` (the paper's Figure 5 for this run).
//!
//! A test hook, not an option: with the environment variable [`PAUSE_AFTER_VAR`] set to `N`, the run
//! stops after the checkpoint of iteration `N`, says so on stderr and waits to be killed, so that the
//! kill-and-resume test kills it at a known point instead of racing a polling loop (docs/testing.md).

use crate::eval::experiment::{self, CombineRule, Defaults, Init, LibraryFile, Setup};
use crate::learn::episodic::State;
use crate::sim::dataset::{self, Dataset};
use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// Arguments of `reprise learn`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Dataset: A (gripper around the cylinder) or B (start at a distance).
    #[arg(long)]
    pub dataset: Dataset,
    /// Target task, 1-10.
    #[arg(long)]
    pub target: usize,
    /// Initial search distribution.
    #[arg(long, value_enum)]
    pub init: Init,
    /// Number of source skills chosen by k-NN.
    #[arg(long, default_value_t = 2)]
    pub k: usize,
    /// Source library: `all` (every task but the target), task ids, and/or skill JSON files.
    #[arg(long, num_args = 1.., default_values_t = ["all".to_string()])]
    pub library: Vec<String>,
    /// REPS iterations.
    #[arg(long, default_value_t = 200)]
    pub iterations: usize,
    /// Samples per iteration.
    #[arg(long, default_value_t = 60)]
    pub samples: usize,
    /// KL bound epsilon (default: per dataset).
    #[arg(long)]
    pub epsilon: Option<f64>,
    /// Initial covariance scale s (default: per dataset and initialisation).
    #[arg(long)]
    pub scale: Option<f64>,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// How full transfer combines the k selected covariances.
    #[arg(long, value_enum, default_value_t = CombineRule::Mixture)]
    pub combine: CombineRule,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
}

/// Parse `--library`: `all`, task ids, and paths of skill files (validated on load).
///
/// # Errors
/// An invalid skill file (naming file and field).
pub fn parse_library(
    values: &[String],
    dataset: Dataset,
    target: usize,
) -> Result<(Vec<usize>, Vec<LibraryFile>)> {
    if values.len() == 1 && values[0].eq_ignore_ascii_case("all") {
        let n = dataset::tasks(dataset).len();
        return Ok(((1..=n).filter(|&t| t != target).collect(), Vec::new()));
    }
    let mut tasks = Vec::new();
    let mut files = Vec::new();
    for v in values {
        match v.parse::<usize>() {
            Ok(t) => tasks.push(t),
            Err(_) => files.push(LibraryFile::load(Path::new(v))?),
        }
    }
    Ok((tasks, files))
}

impl Args {
    /// The setup these arguments describe.
    ///
    /// # Errors
    /// Invalid arguments, each named.
    pub fn setup(&self) -> Result<Setup> {
        let d = Defaults::for_dataset(self.dataset);
        let (library, library_files) = parse_library(&self.library, self.dataset, self.target)?;
        let setup = Setup {
            dataset: self.dataset,
            target: self.target,
            init: self.init,
            k: self.k,
            library,
            library_files,
            iterations: self.iterations,
            samples: self.samples,
            epsilon: self.epsilon.unwrap_or(d.epsilon),
            scale: self.scale.unwrap_or(d.scale(self.init)),
            seed: self.seed,
            estimator: experiment::library_estimator(),
            combine: self.combine,
        };
        setup.validate()?;
        Ok(setup)
    }
}

/// A progress display: a bar with the current reward and ETA on a terminal, plain lines otherwise.
pub struct Progress {
    bar: Option<ProgressBar>,
    every: usize,
}

impl Progress {
    /// For `total` iterations.
    pub fn new(total: usize, label: &str) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::new(total as u64);
            let style = ProgressStyle::with_template(
                "{prefix} [{bar:30}] {pos}/{len} iterations, {msg}, ETA {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar());
            bar.set_style(style.progress_chars("=> "));
            bar.set_prefix(label.to_string());
            bar
        });
        Self {
            bar,
            every: (total / 10).max(1),
        }
    }

    /// Report the state after an iteration.
    pub fn update(&self, state: &State) {
        let Some(r) = state.records.last() else {
            return;
        };
        let msg = format!("reward of mean {:.3}", r.reward_of_mean);
        match &self.bar {
            Some(bar) => {
                bar.set_position(state.records.len() as u64);
                bar.set_message(msg);
            }
            None if state.records.len().is_multiple_of(self.every) => {
                eprintln!("iteration {}: {msg}, failed {}", r.iteration, r.failed);
            }
            None => {}
        }
    }

    /// Remove the bar.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// The test hook's environment variable (see the module docs): stop after this many iterations are
/// checkpointed and wait to be killed.
pub const PAUSE_AFTER_VAR: &str = "REPRISE_TEST_PAUSE_AFTER";

/// The test hook: the checkpoint of iteration `n` is on disk; announce it and wait forever.
fn pause(n: usize) -> ! {
    eprintln!("{PAUSE_AFTER_VAR}: paused after iteration {n}, waiting to be killed");
    loop {
        std::thread::park();
    }
}

/// Run `reprise learn`.
///
/// # Errors
/// Bad arguments, an unwritable folder, or a learning failure.
pub fn run(args: Args) -> Result<()> {
    let setup = args.setup()?;
    let progress = Progress::new(
        setup.iterations,
        &format!("{}-{} {}", setup.dataset, setup.target, setup.init),
    );
    let pause_after = std::env::var(PAUSE_AFTER_VAR)
        .ok()
        .and_then(|v| v.parse::<usize>().ok());
    let result = experiment::run_into(&setup, &args.out, |s| {
        progress.update(s);
        if pause_after == Some(s.records.len()) {
            pause(s.records.len());
        }
    })?;
    progress.finish();
    let (first, last) = (result.start_reward(), result.final_reward());
    println!(
        "learned {}-{} with {} (sources {:?}): reward of mean {first:.4} -> {last:.4}; outputs in {}",
        setup.dataset,
        setup.target,
        setup.init,
        result.selected,
        args.out.display()
    );
    Ok(())
}
