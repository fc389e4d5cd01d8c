//! A sweep's plan: the presets (table in the [parent module](super)), the per-run bounds, the
//! overrides of the command line, and [`Plan`], the plan a sweep folder holds as `sweep.json`.
//!
//! **May use:** [`crate::eval::experiment`] (defaults, initialisations), [`crate::learn`] (the stop
//! rule, the learner), [`crate::sim::dataset`].

use crate::eval::experiment;
use crate::learn::{Algorithm, StopRule};
use crate::sim::dataset::{self, Dataset};
use anyhow::{Context, Result, ensure};
use serde::{Deserialize, Serialize};

/// The most repeats a plan may ask for.
pub const MAX_REPEATS: usize = 100;
/// The bounds of one run, as `learn`, `serve` and `lifelong` have them.
pub use crate::eval::experiment::{MAX_ITERATIONS, MAX_SAMPLES, MIN_SAMPLES};
/// Samples per iteration of every preset (the paper's 60).
pub const DEFAULT_SAMPLES: usize = experiment::SAMPLES;

/// A sweep preset (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// Large library only, one repeat, 40 iterations.
    Quick,
    /// The whole protocol: R = 5, 200 iterations.
    Paper,
    /// The large library at the paper's scale (Figure 2): R = 5, 200 iterations.
    Large,
    /// The small libraries (Figures 3 and 4): all 46 source sets, 1 repeat, 60 iterations, targets
    /// 2, 4 and 9.
    Small,
    /// Full transfer with k = 2 on the large library for each covariance estimator and combination
    /// rule: R = 2, 200 iterations.
    Ablation,
}

impl Preset {
    /// The preset's name, as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Quick => "quick",
            Self::Paper => "paper",
            Self::Large => "large",
            Self::Small => "small",
            Self::Ablation => "ablation",
        }
    }

    /// Default repeats, iterations and targets.
    pub fn defaults(self) -> (usize, usize, Vec<usize>) {
        let all = (1..=10).collect();
        match self {
            Self::Quick => (1, 40, all),
            Self::Large | Self::Paper => (5, experiment::ITERATIONS, all),
            Self::Small => (1, 60, vec![2, 4, 9]),
            Self::Ablation => (2, experiment::ITERATIONS, all),
        }
    }

    /// What the preset's cells are, in words.
    pub fn settings(self) -> &'static str {
        match self {
            Self::Quick | Self::Large => {
                "large library: k-NN k = 1, 2, 9 x {partial, full} + the baseline on all nine"
            }
            Self::Small | Self::Paper => {
                "46 source sets (9 single skills, 36 pairs, all nine) x {partial, full, the source set's baseline}"
            }
            Self::Ablation => {
                "large library, k = 2, full transfer, {maximum likelihood, inverse-Wishart} x {mixture, average}"
            }
        }
    }

    /// Whether the preset runs every source set (the small libraries).
    pub(super) fn all_source_sets(self) -> bool {
        matches!(self, Self::Small | Self::Paper)
    }
}

impl std::fmt::Display for Preset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Command-line overrides of a preset's defaults, as given (negative values are refused by
/// [`Plan::new`] with a message, not by the argument parser).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    /// `--repeats`.
    pub repeats: Option<i64>,
    /// `--iterations`.
    pub iterations: Option<i64>,
    /// `--samples`.
    pub samples: Option<i64>,
    /// `--targets`.
    pub targets: Option<Vec<i64>>,
    /// `--stop-window W --stop-tol T`.
    pub stop: Option<StopRule>,
    /// `--baseline-spread`: the baseline's `sigma_r` (rad).
    pub baseline_spread: Option<f64>,
    /// `--learner`.
    pub learner: Option<Algorithm>,
}

/// What a sweep runs: stored as `sweep.json` in its folder; shards must agree on it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// Preset name.
    pub preset: Preset,
    /// Datasets, in order.
    pub datasets: Vec<String>,
    /// Repeats per setting.
    pub repeats: usize,
    /// REPS iterations per run.
    pub iterations: usize,
    /// Samples per iteration.
    pub samples: usize,
    /// Targets (task ids) per dataset, ascending.
    pub targets: Vec<usize>,
    /// Stop each run once the reward of its mean goes flat ([`StopRule`], `--stop-window
    /// --stop-tol`). Absent, the paper's fixed budget: a plan without it has the `sweep.json` and
    /// the cell fingerprints it had before the option existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop: Option<StopRule>,
    /// The baseline cells' `sigma_r` (rad, [`Setup::baseline_spread`](crate::eval::experiment::Setup::baseline_spread)), for a sensitivity study.
    /// At the protocol's [`experiment::BASELINE_RANDOM_STD`] a plan has the `sweep.json` and the
    /// cell fingerprints it had before the option existed; at another value only the baseline
    /// cells differ from the protocol's plan ([`carry`](fn@super::carry) keeps the others).
    #[serde(
        default = "protocol_spread",
        skip_serializing_if = "experiment::is_protocol_spread"
    )]
    pub baseline_spread: f64,
    /// The learner of every cell ([`Setup::learner`](crate::eval::experiment::Setup::learner)). REPS, the paper's, leaves `sweep.json` and
    /// the cell fingerprints as they were.
    #[serde(default, skip_serializing_if = "Algorithm::is_reps")]
    pub learner: Algorithm,
}

fn protocol_spread() -> f64 {
    experiment::BASELINE_RANDOM_STD
}

fn bounded(flag: &str, value: i64, lo: usize, hi: usize) -> Result<usize> {
    usize::try_from(value)
        .ok()
        .filter(|v| (lo..=hi).contains(v))
        .with_context(|| format!("{flag} must be between {lo} and {hi}, got {value}"))
}

impl Plan {
    /// The plan of a preset with the given overrides, validated.
    ///
    /// # Errors
    /// A count out of its bounds, a target outside 1-10 or named twice, no dataset or one twice.
    pub fn new(preset: Preset, datasets: &[Dataset], o: &Overrides) -> Result<Self> {
        let (r, it, t) = preset.defaults();
        let targets = match &o.targets {
            None => t,
            Some(ts) => {
                let mut out = Vec::new();
                for &x in ts {
                    let n = dataset::TASK_TABLE.len();
                    let t = usize::try_from(x)
                        .ok()
                        .filter(|t| (1..=n).contains(t))
                        .with_context(|| format!("--targets value {x} is outside 1-{n}"))?;
                    ensure!(!out.contains(&t), "--targets names task {t} twice");
                    out.push(t);
                }
                out
            }
        };
        let plan = Self {
            preset,
            datasets: datasets.iter().map(ToString::to_string).collect(),
            repeats: o
                .repeats
                .map_or(Ok(r), |v| bounded("--repeats", v, 1, MAX_REPEATS))?,
            iterations: o
                .iterations
                .map_or(Ok(it), |v| bounded("--iterations", v, 1, MAX_ITERATIONS))?,
            samples: o.samples.map_or(Ok(DEFAULT_SAMPLES), |v| {
                bounded("--samples", v, MIN_SAMPLES, MAX_SAMPLES)
            })?,
            targets: {
                let mut t = targets;
                t.sort_unstable();
                t
            },
            stop: o.stop,
            baseline_spread: o.baseline_spread.unwrap_or(experiment::BASELINE_RANDOM_STD),
            learner: o.learner.unwrap_or_default(),
        };
        plan.validate()?;
        Ok(plan)
    }

    /// Check a plan (also one read from a `sweep.json`): the bounds of [`Plan::new`] and the stop
    /// rule's ([`StopRule::validate`], a window below the iterations).
    ///
    /// # Errors
    /// Naming the field.
    pub fn validate(&self) -> Result<()> {
        ensure!(!self.datasets.is_empty(), "the plan has no dataset");
        for (i, d) in self.datasets.iter().enumerate() {
            let parsed: Dataset = d.parse()?;
            ensure!(
                parsed.to_string() == *d,
                "the plan's dataset {d:?} is not written as the program writes it ({parsed})"
            );
            ensure!(
                !self.datasets[..i].contains(d),
                "the plan names dataset {d} twice"
            );
        }
        let check = |what: &str, v: usize, lo: usize, hi: usize| {
            ensure!(
                (lo..=hi).contains(&v),
                "{what} must be between {lo} and {hi}, got {v}"
            );
            Ok(())
        };
        check("--repeats", self.repeats, 1, MAX_REPEATS)?;
        check("--iterations", self.iterations, 1, MAX_ITERATIONS)?;
        check("--samples", self.samples, MIN_SAMPLES, MAX_SAMPLES)?;
        ensure!(!self.targets.is_empty(), "the plan has no target");
        let n = dataset::TASK_TABLE.len();
        for (i, &t) in self.targets.iter().enumerate() {
            ensure!((1..=n).contains(&t), "--targets value {t} is outside 1-{n}");
            ensure!(
                !self.targets[..i].contains(&t),
                "--targets names task {t} twice"
            );
            ensure!(
                i == 0 || self.targets[i - 1] < t,
                "the plan's targets {:?} are not in increasing order, as the program writes them",
                self.targets
            );
        }
        if let Some(rule) = &self.stop {
            rule.validate_for(self.iterations)?;
        }
        experiment::check_baseline_spread(self.baseline_spread)?;
        ensure!(
            self.preset != Preset::Ablation
                || experiment::is_protocol_spread(&self.baseline_spread),
            "--baseline-spread sets the baseline's sigma_r, and the ablation has no baseline"
        );
        Ok(())
    }
}

/// `1-10`, `2, 4, 9`, `1-3, 7`.
pub(super) fn ranges(xs: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < xs.len() {
        let mut j = i;
        while j + 1 < xs.len() && xs[j + 1] == xs[j] + 1 {
            j += 1;
        }
        parts.push(if j >= i + 2 {
            format!("{}-{}", xs[i], xs[j])
        } else if j == i + 1 {
            format!("{}, {}", xs[i], xs[j])
        } else {
            xs[i].to_string()
        });
        i = j + 1;
    }
    parts.join(", ")
}

pub(super) fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

impl std::fmt::Display for Plan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "preset {}, {} {}, {} {}, {} x {} x {}",
            self.preset,
            if self.datasets.len() == 1 {
                "dataset"
            } else {
                "datasets"
            },
            self.datasets.join(" and "),
            if self.targets.len() == 1 {
                "target"
            } else {
                "targets"
            },
            ranges(&self.targets),
            plural(self.repeats, "repeat", "repeats"),
            plural(self.iterations, "iteration", "iterations"),
            plural(self.samples, "sample", "samples"),
        )?;
        if !experiment::is_protocol_spread(&self.baseline_spread) {
            write!(
                f,
                ", the baseline's sigma_r = {} rad (a sensitivity study)",
                self.baseline_spread
            )?;
        }
        if !self.learner.is_reps() {
            write!(f, ", learning with {}", self.learner)?;
        }
        match &self.stop {
            Some(rule) => write!(f, ", each run stopping when {rule}"),
            None => Ok(()),
        }
    }
}
