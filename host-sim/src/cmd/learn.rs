//! `reprise learn`: learn a new skill with REPS from a transferred initial distribution.
//!
//! ```text
//! reprise learn --dataset A|B (--target N | --target-path PATH.csv) --init baseline|partial|full
//!               --k K [--library all|TASKS|SKILL.json|LIBRARY_DIR ...]
//!               [--iterations I] [--samples S] [--epsilon E] [--scale s] [--seed X]
//!               [--stop-window W --stop-tol T] --out DIR
//! ```
//!
//! With `--stop-window W --stop-tol T` the run stops before `--iterations` once the reward of the
//! mean of the last `W` iterations spans less than `T` ([`crate::learn::StopRule`]; the validation
//! tasks chose `W = 20`, `T = 0.002`: docs/results.md, "A stopping rule"). Without them every
//! iteration runs, as in the paper.
//!
//! DIR receives `checkpoint.json` after every iteration (atomically; a killed run started again with
//! the same arguments resumes from it, saying so), then `curve.csv`, `skill.json`, `curve.svg` and
//! `workspace.svg` (the paper's Figure 5 for this run). The folder is locked while the run lasts:
//! a second process on the same `--out` fails at once, naming the first.
//!
//! `--target-path` takes an object path (`x,y` or `t,x,y` CSV, `docs/formats.md`) instead of a
//! task: it is resampled to the descriptor's 125 points and the reward compares the cylinder's path
//! with it exactly as with a task's descriptor; every task can then be a source (`--library all`).
//! Skill files and library folders given to `--library` are admitted by `sim::plausible` (the
//! robot profile, the dataset, the basis, the table).
//!
//! A test hook, not an option, and only in debug builds (the tests' binary; a release build ignores
//! it): with the environment variable [`PAUSE_AFTER_VAR`] set to `N`, the run stops after the
//! checkpoint of iteration `N`, says so on stderr and waits to be killed, so that the
//! kill-and-resume test kills it at a known point instead of racing a polling loop (docs/testing.md).

use crate::eval::experiment::{self, CombineRule, Init, LibraryFile, Setup, Target, TargetPath};
use crate::learn::StopRule;
use crate::learn::episodic::State;
use crate::sim::dataset::{self, Dataset};
use crate::sim::plausible;
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// Arguments of `reprise learn`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Dataset: A (gripper around the cylinder) or B (start at a distance).
    #[arg(long)]
    pub dataset: Dataset,
    /// Target task, 1-10.
    #[arg(
        long,
        required_unless_present = "target_path",
        conflicts_with = "target_path"
    )]
    pub target: Option<usize>,
    /// Target object path instead of a task: CSV `x,y` or `t,x,y` (see docs/formats.md).
    #[arg(long)]
    pub target_path: Option<PathBuf>,
    /// Initial search distribution.
    #[arg(long, value_enum)]
    pub init: Init,
    /// Number of source skills chosen by k-NN.
    #[arg(long, default_value_t = 2)]
    pub k: usize,
    /// Source library: `all` (every task but the target), task ids, skill JSON files and/or
    /// library folders, in any mix (`all skill.json`).
    #[arg(long, num_args = 1.., default_values_t = [LibrarySpec::All])]
    pub library: Vec<LibrarySpec>,
    /// REPS iterations (1-20000).
    #[arg(long, default_value_t = experiment::ITERATIONS)]
    pub iterations: usize,
    /// Samples per iteration (2-10000).
    #[arg(long, default_value_t = experiment::SAMPLES)]
    pub samples: usize,
    /// KL bound epsilon (default: per dataset).
    #[arg(long)]
    pub epsilon: Option<f64>,
    /// Initial covariance scale s (default: per dataset and initialisation, and for partial and
    /// full transfer per k: one value for k <= 2, another from 3 skills on).
    #[arg(long)]
    pub scale: Option<f64>,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// How full transfer combines the k selected covariances: mixture, average or blendP (the
    /// average plus P % of the spread of the means); default: per dataset.
    #[arg(long)]
    pub combine: Option<CombineRule>,
    /// The optional stop rule.
    #[command(flatten)]
    pub stop: StopArgs,
    /// The learner: reps (episodic REPS, the paper's) or cma-es (CMA-ES started from the same
    /// distribution; the KL bound does not apply).
    #[arg(long, default_value = "reps")]
    pub learner: crate::learn::Algorithm,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
}

/// `--stop-window W --stop-tol T`, the optional [`StopRule`] of `reprise learn` and `reprise
/// serve` (both or neither; the values are checked with the run's settings).
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct StopArgs {
    /// Stop early: the window W of the stop rule (with --stop-tol).
    #[arg(long, requires = "stop_tol", allow_negative_numbers = true)]
    pub stop_window: Option<usize>,
    /// Stop early: when the reward of the mean of the last W iterations spans less than this.
    #[arg(long, requires = "stop_window", allow_negative_numbers = true)]
    pub stop_tol: Option<f64>,
}

impl StopArgs {
    /// The rule, when both options are given.
    pub fn rule(&self) -> Option<StopRule> {
        self.stop_window
            .zip(self.stop_tol)
            .map(|(window, tol)| StopRule { window, tol })
    }
}

/// One value of `--library` (`reprise learn` and `reprise serve`), parsed here and nowhere else:
/// `all` (any case), a task id (digits), or else a path. A path names a library folder when it is
/// a folder (every skill file in it) and a skill file otherwise.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LibrarySpec {
    /// Every task of the dataset but the target task.
    All,
    /// A task's library skill.
    Task(usize),
    /// A skill file or a library folder.
    Path(PathBuf),
}

impl std::str::FromStr for LibrarySpec {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s.eq_ignore_ascii_case("all") {
            Ok(Self::All)
        } else if !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()) {
            s.parse()
                .map(Self::Task)
                .map_err(|_| format!("task {s} is not a task id"))
        } else if s.is_empty() {
            Err("an empty value is neither `all`, a task id nor a path".into())
        } else {
            Ok(Self::Path(PathBuf::from(s)))
        }
    }
}

impl std::fmt::Display for LibrarySpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::All => f.write_str("all"),
            Self::Task(t) => write!(f, "{t}"),
            Self::Path(p) => write!(f, "{}", p.display()),
        }
    }
}

/// Read `--library` for `dataset` and the target task (`None`: a path target): the task ids, and
/// the skill files of the files and folders given, each admitted for `dataset`.
///
/// # Errors
/// An invalid skill file or library folder (naming file and field).
pub fn parse_library(
    values: &[LibrarySpec],
    dataset: Dataset,
    target: Option<usize>,
) -> Result<(Vec<usize>, Vec<LibraryFile>)> {
    let mut tasks = Vec::new();
    let mut files = Vec::new();
    for v in values {
        match v {
            LibrarySpec::All => {
                let n = dataset::tasks(dataset).len();
                for t in (1..=n).filter(|&t| Some(t) != target) {
                    if !tasks.contains(&t) {
                        tasks.push(t);
                    }
                }
            }
            LibrarySpec::Task(t) => tasks.push(*t),
            LibrarySpec::Path(p) if p.is_dir() => files.extend(load_library_dir(p, dataset)?),
            LibrarySpec::Path(p) => files.push(LibraryFile::load(p, dataset)?),
        }
    }
    Ok((tasks, files))
}

/// The files a `--library` list reads: its skill files, and every entry of its library folders.
pub fn library_inputs(values: &[LibrarySpec]) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for v in values {
        match v {
            LibrarySpec::All | LibrarySpec::Task(_) => {}
            LibrarySpec::Path(p) if p.is_dir() => {
                if let Ok(entries) = std::fs::read_dir(p) {
                    out.extend(entries.flatten().map(|e| e.path()));
                }
            }
            LibrarySpec::Path(p) => out.push(p.clone()),
        }
    }
    out
}

/// Every skill of the library folder `dir`, admitted for `dataset`.
///
/// # Errors
/// As [`crate::io::library::list`] and [`plausible::admit`], naming the file.
pub fn load_library_dir(dir: &Path, dataset: Dataset) -> Result<Vec<LibraryFile>> {
    anyhow::ensure!(dir.is_dir(), "--library {} is not a folder", dir.display());
    crate::io::library::list(dir)
        .with_context(|| format!("--library {}", dir.display()))?
        .into_iter()
        .map(|e| {
            let admitted = plausible::admit(e.file, &e.skill, Some(dataset))
                .with_context(|| format!("--library: skill file {}", e.path.display()))?;
            Ok(LibraryFile::admitted(&e.path.display().to_string(), admitted).in_library(e.id))
        })
        .collect()
}

/// Read `--target-path`: validated, on the table, resampled to the descriptor, and a path the
/// cylinder can take ([`plausible::check_motion`], as a skill's descriptor is checked).
///
/// # Errors
/// Naming the file, row and column, the point off the table, or the resampled point too far from
/// the one before.
pub fn read_target_path(path: &Path) -> Result<TargetPath> {
    let p = crate::io::csv::read_path(path).context("--target-path")?;
    plausible::check_path(&p).context("--target-path")?;
    let descriptor = p.descriptor();
    plausible::check_motion(&descriptor, "descriptor").with_context(|| {
        format!(
            "--target-path: object path {}, resampled to the descriptor's points (one per 40 ms)",
            p.path
        )
    })?;
    Ok(TargetPath {
        path: p.path.clone(),
        checksum: p.checksum(),
        descriptor,
    })
}

impl Args {
    /// The setup these arguments describe.
    ///
    /// # Errors
    /// Invalid arguments, each named.
    pub fn setup(&self) -> Result<Setup> {
        // bounds first: nothing is read or allocated for arguments that cannot run
        experiment::check_run_size(self.iterations, self.samples)?;
        let target = match (&self.target_path, self.target) {
            (Some(path), _) => Target::Path(Box::new(read_target_path(path)?)),
            (None, Some(t)) => Target::Task(t),
            (None, None) => anyhow::bail!("give --target or --target-path"),
        };
        let (library, library_files) = parse_library(&self.library, self.dataset, target.task())?;
        let base = Setup::defaults(self.dataset, target, self.init, self.k);
        let setup = Setup {
            library,
            library_files,
            iterations: self.iterations,
            samples: self.samples,
            epsilon: self.epsilon.unwrap_or(base.epsilon),
            scale: self.scale.unwrap_or(base.scale),
            seed: self.seed,
            combine: self.combine.unwrap_or(base.combine),
            stop: self.stop.rule(),
            learner: self.learner,
            ..base
        };
        setup.validate()?;
        Ok(setup)
    }
}

/// A progress display: a bar with the current reward and ETA on a terminal, plain lines otherwise.
pub struct Progress {
    bar: Option<ProgressBar>,
    every: usize,
    label: String,
    total: usize,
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
            label: label.to_string(),
            total,
        }
    }

    /// Report the state after an iteration: on a terminal the bar, otherwise a line naming the
    /// run every tenth of the way (`A-7 full: iteration 5 of 60: …`).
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
                eprintln!(
                    "{}: iteration {} of {}: {msg}, failed {}",
                    self.label,
                    r.iteration + 1,
                    self.total,
                    r.failed
                );
            }
            None => {}
        }
    }

    /// Say that the run resumes after `done` iterations (on the bar's line or as a line).
    pub fn resuming(&self, done: usize) {
        let msg = format!(
            "{}: resuming from iteration {done} of {} (checkpoint.json)",
            self.label, self.total
        );
        match &self.bar {
            Some(bar) => bar.println(msg),
            None => eprintln!("{msg}"),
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
/// checkpointed and wait to be killed. Read only by debug builds.
pub const PAUSE_AFTER_VAR: &str = "REPRISE_TEST_PAUSE_AFTER";

/// The test hook's iteration: [`PAUSE_AFTER_VAR`]'s value in a debug build, `None` in a release
/// build whatever the environment says.
fn pause_after() -> Option<usize> {
    if cfg!(debug_assertions) {
        std::env::var(PAUSE_AFTER_VAR)
            .ok()
            .and_then(|v| v.parse::<usize>().ok())
    } else {
        None
    }
}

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
/// Bad arguments, an unwritable or locked folder, or a learning failure.
pub fn run(args: Args) -> Result<()> {
    let setup = args.setup()?;
    let mut inputs = library_inputs(&args.library);
    inputs.extend(args.target_path.clone());
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    crate::io::refuse_input_in_output_folder("--out", &args.out, &experiment::RUN_FILES, &inputs)?;
    let progress = Progress::new(
        setup.iterations,
        &format!("{} {}", setup.target_label(), setup.init),
    );
    let pause_after = pause_after();
    let result = experiment::run_into(
        &setup,
        &args.out,
        |n| progress.resuming(n),
        |s| {
            progress.update(s);
            if pause_after == Some(s.records.len()) {
                pause(s.records.len());
            }
        },
    )?;
    progress.finish();
    let last_row = result
        .state
        .records
        .last()
        .map_or(f64::NAN, |r| r.reward_of_mean);
    if let Some(rule) = setup
        .stop
        .filter(|_| result.state.records.len() < setup.iterations)
    {
        say!(
            "stopped after {} of {} iterations: {rule}",
            result.state.records.len(),
            setup.iterations
        )?;
    }
    say!(
        "learned {} with {} (sources {}): reward of the initial mean {:.4}, of the learned mean \
         {:.4} (after the last update; curve.csv's last row, iteration {}, is the mean before it: \
         {last_row:.4}); outputs in {}",
        setup.target_label(),
        setup.init,
        setup.sources_label(&result.selected),
        result.start_reward(),
        result.final_reward(),
        result.state.records.len().saturating_sub(1),
        args.out.display()
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::LibrarySpec;
    use std::path::PathBuf;

    /// `--library` values parse into one kind each and print as they parse.
    #[test]
    fn library_values_parse_into_one_kind_each() {
        let cases = [
            ("all", LibrarySpec::All),
            ("ALL", LibrarySpec::All),
            ("7", LibrarySpec::Task(7)),
            ("007", LibrarySpec::Task(7)),
            ("lib", LibrarySpec::Path(PathBuf::from("lib"))),
            ("3.json", LibrarySpec::Path(PathBuf::from("3.json"))),
            ("-1", LibrarySpec::Path(PathBuf::from("-1"))),
        ];
        for (text, want) in cases {
            let got: LibrarySpec = text.parse().unwrap();
            assert_eq!(got, want, "{text}");
            assert_eq!(got.to_string().parse::<LibrarySpec>().unwrap(), want);
        }
        for bad in ["", "99999999999999999999999"] {
            assert!(bad.parse::<LibrarySpec>().is_err(), "{bad:?}");
        }
    }

    /// The test hook answers its variable only in a debug build (`cargo test --release` checks the
    /// release side). The variable is set in a child process, not in this one.
    #[test]
    fn the_pause_hook_is_a_debug_build_only() {
        if std::env::var_os("REPRISE_HOOK_PROBE").is_some() {
            let expected = cfg!(debug_assertions).then_some(7);
            assert_eq!(super::pause_after(), expected);
            return;
        }
        let exe = std::env::current_exe().unwrap();
        let status = std::process::Command::new(exe)
            .args([
                "--exact",
                "cmd::learn::tests::the_pause_hook_is_a_debug_build_only",
            ])
            .env("REPRISE_HOOK_PROBE", "1")
            .env(super::PAUSE_AFTER_VAR, "7")
            .status()
            .unwrap();
        assert!(status.success());
    }
}
