//! The paper's evaluation protocol (section IV.B) as a list of independent cells, and what a sweep
//! writes: per-cell checkpoints and compact results, packs, the merge of shards, `runs.csv`,
//! `summary.csv` and the figures.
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
//! Summary labels: `large k=K INIT` (the k-NN choice from all nine), `large baseline`, `small N=K k=K
//! INIT` (every source set of size K) and `small N=K baseline`, in the `small` and `paper` presets
//! `all k=K INIT` and `all baseline` (every run with K sources, the paper's Figure 4), and in the
//! ablation `large k=2 full [ESTIMATOR, COMBINE]` (`[ml, average]`, …).
//!
//! ## Files
//!
//! A sweep folder holds `sweep.json` (the [`Plan`]), per cell `cells/<id>/checkpoint.json` (after
//! every iteration, to resume) and, once finished, `cells/<id>/result.json` (the compact result,
//! [`result`]), optionally the pack `results.jsonl.gz` of its results ([`pack`]; [`carry`] starts a
//! folder from the still-current results of another), and after the last cell `runs.csv`,
//! `summary.csv` ([`summary`]) and the figures. Every output is computed from the
//! compact results alone, so that an unsharded run, a merge of shard folders and a merge of packs
//! give byte-identical files. Every result is checked against the plan's cell of its id (its
//! fingerprint: setup, seed, program version, reward constants) wherever it is read.
//!
//! Every cell's seed is derived from its identity (FNV-1a of its id), so a cell gives the same result
//! whichever shard, process or thread count runs it; `--shard i/n` runs the cells whose position in
//! the (fixed) enumeration is `i - 1` modulo `n`.
//!
//! With a stop rule (`--stop-window W --stop-tol T`, the plan's `stop`; off by default, the paper's
//! fixed budget) every run ends once the reward of its mean goes flat ([`StopRule`]). The cells keep
//! their ids and so their seeds, and carry the rule in their fingerprints: a stopped cell is the
//! prefix of the same cell run without the rule, and the summary reads it as holding its final
//! mean for the rest of the budget ([`summary`]).

pub mod result;
pub mod summary;

use crate::eval::experiment::{self, CombineRule, Defaults, Init, Setup};
use crate::eval::figure::{self, Curve, CurvePanel, QualitativeGroup, Role};
use crate::eval::sweep::result::{CellResult, PACK_FILE, RESULT_FILE};
use crate::eval::sweep::summary::{Run, SummaryRow};
use crate::io::lock::OutputLock;
use crate::io::skill_file::Estimator;
use crate::learn::{Algorithm, StopRule};
use crate::sim::dataset::{self, Dataset};
use crate::sim::rollout::Scene;
use anyhow::{Context, Result, bail, ensure};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The most repeats a plan may ask for.
pub const MAX_REPEATS: usize = 100;
/// The most REPS iterations per cell.
pub const MAX_ITERATIONS: usize = 10_000;
/// The most samples per iteration (a batch of this many rollouts is held in memory at once).
pub const MAX_SAMPLES: usize = 1_000;
/// The fewest samples per iteration REPS can learn from.
pub const MIN_SAMPLES: usize = 2;
/// Samples per iteration of every preset (the paper's 60).
pub const DEFAULT_SAMPLES: usize = 60;
/// The largest `result.json` this program reads.
const MAX_RESULT_BYTES: u64 = 64 << 20;
/// The largest `sweep.json` read: a plan is a few hundred bytes.
const MAX_PLAN_BYTES: u64 = 1 << 20;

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
            Self::Large | Self::Paper => (5, 200, all),
            Self::Small => (1, 60, vec![2, 4, 9]),
            Self::Ablation => (2, 200, all),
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
    fn all_source_sets(self) -> bool {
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
    /// The baseline cells' `sigma_r` (rad, [`Setup::baseline_spread`]), for a sensitivity study.
    /// At the protocol's [`experiment::BASELINE_RANDOM_STD`] a plan has the `sweep.json` and the
    /// cell fingerprints it had before the option existed; at another value only the baseline
    /// cells differ from the protocol's plan ([`carry`] keeps the others).
    #[serde(
        default = "protocol_spread",
        skip_serializing_if = "experiment::is_protocol_spread"
    )]
    pub baseline_spread: f64,
    /// The learner of every cell ([`Setup::learner`]). REPS, the paper's, leaves `sweep.json` and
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
fn ranges(xs: &[usize]) -> String {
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

fn plural(n: usize, one: &str, many: &str) -> String {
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

/// One learning run of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Stable identity, also the folder name: `A-t03-full-s1.2-r0`.
    pub id: String,
    /// The run.
    pub setup: Setup,
    /// Summary labels this cell contributes to, e.g. `large k=2 full`, `small N=2 k=2 full`.
    pub labels: Vec<String>,
    /// The repeat, 0-based.
    pub repeat: usize,
}

fn fnv(s: &str) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325_u64;
    for b in s.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn join(ids: &[usize]) -> String {
    ids.iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join(".")
}

/// The short name of an estimator in cell ids and labels: `ml`, `iw`, `reps`.
pub fn estimator_tag(e: &Estimator) -> &'static str {
    match e {
        Estimator::MaximumLikelihood { .. } => "ml",
        Estimator::InverseWishart { .. } => "iw",
        Estimator::Reps => "reps",
    }
}

/// The ablation's variants: (estimator, combination rule), the defaults first.
pub fn ablation_variants() -> [(Estimator, CombineRule); 4] {
    let iw = experiment::library_estimator();
    let ml = Estimator::MaximumLikelihood {
        floor: reprise_core::promp::DEFAULT_FLOOR,
    };
    [
        (iw, CombineRule::Mixture),
        (iw, CombineRule::Average),
        (ml, CombineRule::Mixture),
        (ml, CombineRule::Average),
    ]
}

/// The id suffix naming a non-default estimator and combination rule (`""`, `-ml`, `-average`,
/// `-ml-average`).
fn variant_suffix(estimator: &Estimator, combine: CombineRule) -> String {
    let mut s = String::new();
    if *estimator != experiment::library_estimator() {
        s.push('-');
        s.push_str(estimator_tag(estimator));
    }
    if combine != CombineRule::default() {
        let _ = write!(s, "-{combine}");
    }
    s
}

/// Every cell of a plan, in a fixed order, each setup validated.
///
/// # Errors
/// An invalid plan, or when a dataset's library cannot be built (k-NN needs the descriptors).
pub fn cells(plan: &Plan) -> Result<Vec<Cell>> {
    plan.validate()?;
    let mut out = Vec::new();
    for ds in &plan.datasets {
        let dataset: Dataset = ds.parse()?;
        let skills = dataset::library_ref(dataset)?;
        let d = Defaults::for_dataset(dataset);
        for &target in &plan.targets {
            let others: Vec<usize> = (1..=skills.len()).filter(|&t| t != target).collect();
            // k-NN choices from the large library (the descriptors do not depend on the estimator)
            let probe = Setup {
                dataset,
                target,
                target_path: None,
                init: Init::Partial,
                k: 1,
                library: others.clone(),
                library_files: Vec::new(),
                iterations: plan.iterations,
                samples: plan.samples,
                epsilon: d.epsilon,
                scale: d.scale(Init::Partial, 1),
                seed: 0,
                estimator: experiment::library_estimator(),
                combine: CombineRule::default(),
                stop: plan.stop,
                baseline_spread: experiment::BASELINE_RANDOM_STD,
                learner: plan.learner,
            };
            let nearest = |k: usize| -> Result<Vec<usize>> {
                let (_, mut sel) = experiment::initial(&Setup { k, ..probe.clone() }, skills)?;
                sel.sort_unstable();
                Ok(sel)
            };
            let knn1 = nearest(1)?;
            let knn2 = nearest(2)?;
            // source sets: (sorted task ids, labels of the transfer runs)
            let mut sets: Vec<(Vec<usize>, Vec<String>)> = Vec::new();
            match plan.preset {
                Preset::Quick | Preset::Large => {
                    sets.push((knn1.clone(), vec!["large k=1".into()]));
                    sets.push((knn2.clone(), vec!["large k=2".into()]));
                    sets.push((others.clone(), vec!["large k=9".into()]));
                }
                Preset::Small | Preset::Paper => {
                    for &a in &others {
                        let mut l = vec!["small N=1 k=1".to_string()];
                        if knn1 == [a] {
                            l.push("large k=1".into());
                        }
                        sets.push((vec![a], l));
                    }
                    for (i, &a) in others.iter().enumerate() {
                        for &b in &others[i + 1..] {
                            let mut l = vec!["small N=2 k=2".to_string()];
                            if knn2 == [a, b] {
                                l.push("large k=2".into());
                            }
                            sets.push((vec![a, b], l));
                        }
                    }
                    sets.push((others.clone(), vec!["large k=9".into()]));
                }
                Preset::Ablation => sets.push((knn2.clone(), vec!["large k=2".into()])),
            }
            // (estimator, rule): the ablation names its rules; the other presets use the
            // dataset's rule where a run has one (`None`: `Defaults::combine_for`)
            let (inits, variants): (&[Init], Vec<(Estimator, Option<CombineRule>)>) =
                match plan.preset {
                    Preset::Ablation => (
                        &[Init::Full],
                        ablation_variants()
                            .iter()
                            .map(|&(e, c)| (e, Some(c)))
                            .collect(),
                    ),
                    _ => (
                        &[Init::Partial, Init::Full],
                        vec![(experiment::library_estimator(), None)],
                    ),
                };
            for repeat in 0..plan.repeats {
                for (set, labels) in &sets {
                    for &init in inits {
                        for &(estimator, rule) in &variants {
                            let combine = rule.unwrap_or_else(|| d.combine_for(init, set.len()));
                            let id = format!(
                                "{dataset}-t{target:02}-{init}-s{}{}-r{repeat}",
                                join(set),
                                variant_suffix(&estimator, combine)
                            );
                            let setup = Setup {
                                init,
                                k: set.len(),
                                library: set.clone(),
                                scale: d.scale(init, set.len()),
                                seed: fnv(&id),
                                estimator,
                                combine,
                                ..probe.clone()
                            };
                            let mut labels: Vec<String> = labels
                                .iter()
                                .map(|l| match plan.preset {
                                    Preset::Ablation => format!(
                                        "{l} {init} [{}, {combine}]",
                                        estimator_tag(&estimator)
                                    ),
                                    _ => format!("{l} {init}"),
                                })
                                .collect();
                            if plan.preset.all_source_sets() {
                                // Figure 4: every source set of this size, whatever the library
                                labels.push(format!("all k={} {init}", set.len()));
                            }
                            out.push(Cell {
                                id,
                                setup,
                                labels,
                                repeat,
                            });
                        }
                    }
                    // The baseline of this source set (large library: only on all nine).
                    let is_large = set.len() == others.len();
                    if plan.preset.all_source_sets()
                        || (is_large && plan.preset != Preset::Ablation)
                    {
                        let id =
                            format!("{dataset}-t{target:02}-baseline-s{}-r{repeat}", join(set));
                        let setup = Setup {
                            init: Init::Baseline,
                            k: set.len(),
                            library: set.clone(),
                            scale: d.scale(Init::Baseline, set.len()),
                            seed: fnv(&id),
                            baseline_spread: plan.baseline_spread,
                            ..probe.clone()
                        };
                        let mut labels = if is_large {
                            vec![summary::BASELINE_LABEL.to_string()]
                        } else {
                            vec![format!("small N={} baseline", set.len())]
                        };
                        if plan.preset.all_source_sets() {
                            labels.push("all baseline".to_string());
                        }
                        out.push(Cell {
                            id,
                            setup,
                            labels,
                            repeat,
                        });
                    }
                }
            }
        }
    }
    for c in &out {
        c.setup
            .validate()
            .with_context(|| format!("sweep cell {}", c.id))?;
    }
    Ok(out)
}

/// `i/n`, 1-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, 1..=n.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = anyhow::Error;
    fn from_str(s: &str) -> Result<Self> {
        let (i, n) = s
            .split_once('/')
            .with_context(|| format!("--shard {s:?} is not of the form i/n"))?;
        let index: usize = i
            .trim()
            .parse()
            .with_context(|| format!("--shard {s:?}: bad i (need 1 <= i <= n)"))?;
        let count: usize = n
            .trim()
            .parse()
            .with_context(|| format!("--shard {s:?}: bad n (need 1 <= i <= n)"))?;
        ensure!(
            count >= 1 && (1..=count).contains(&index),
            "--shard {s:?}: need 1 <= i <= n"
        );
        Ok(Self { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// Whether this shard runs the cell at `position` of the enumeration.
    pub fn owns(&self, position: usize) -> bool {
        position % self.count == self.index - 1
    }
}

/// The cells of `all` that `shard` runs (all of them without a shard).
pub fn owned(all: &[Cell], shard: Option<Shard>) -> Vec<&Cell> {
    all.iter()
        .enumerate()
        .filter(|(i, _)| shard.is_none_or(|s| s.owns(*i)))
        .map(|(_, c)| c)
        .collect()
}

fn cell_dir(root: &Path, id: &str) -> PathBuf {
    root.join("cells").join(id)
}

/// Whether `dir` holds `plan` already (`false`: no `sweep.json`, and then nothing but the
/// program's own hidden files, `.reprise-*`, and a `cells/` folder, whose results are checked
/// against the plan like any: a sweep writes into a new or empty folder, or its own); reads only.
///
/// # Errors
/// A `sweep.json` of another plan (both described in words) or a malformed one, or a folder
/// without one that holds other files (naming the first).
fn holds_plan(dir: &Path, plan: &Plan) -> Result<bool> {
    let path = dir.join("sweep.json");
    if !path.exists() {
        let ours = |name: &str, kind: Option<std::fs::FileType>| {
            name.starts_with(".reprise-") || (name == "cells" && kind.is_some_and(|t| t.is_dir()))
        };
        if let Some(name) = crate::io::foreign_entry(dir, ours)? {
            bail!(
                "{} holds {name} but no sweep.json: it is not a sweep folder; use a new or empty \
                 folder",
                dir.display()
            );
        }
        return Ok(false);
    }
    let old = read_plan(dir)?;
    ensure!(
        old == *plan,
        "{} holds another sweep ({old}), not this one ({plan}); use another output folder",
        path.display()
    );
    Ok(true)
}

fn write_plan(dir: &Path, plan: &Plan) -> Result<()> {
    if holds_plan(dir, plan)? {
        return Ok(());
    }
    let text = serde_json::to_string_pretty(plan).context("cannot serialise plan")?;
    crate::io::atomic::write(&dir.join("sweep.json"), text.as_bytes())
}

/// The plan of a sweep folder, validated.
///
/// # Errors
/// No `sweep.json`, or a malformed or invalid one.
pub fn read_plan(dir: &Path) -> Result<Plan> {
    let path = dir.join("sweep.json");
    ensure!(
        path.exists(),
        "{} is not a sweep folder (no sweep.json)",
        dir.display()
    );
    let text = crate::io::read_capped(&path, MAX_PLAN_BYTES, "sweep plan")?;
    let plan: Plan =
        serde_json::from_str(&text).with_context(|| format!("{} is malformed", path.display()))?;
    plan.validate()
        .with_context(|| format!("{} holds an invalid plan", path.display()))?;
    Ok(plan)
}

/// A checked result found in a folder: its line, the result, and where it was found (relative to
/// the folder).
#[derive(Debug, Clone)]
struct Found {
    line: String,
    result: CellResult,
    origin: String,
}

/// A stored result must be the bytes this program writes for it (its line, and in a
/// `result.json` a newline): the checksum covers the result's values, not the file's bytes, and a
/// pack copies the bytes, so a re-encoded copy (line breaks added, `\r\n` endings) would pack into
/// a line that no longer reads, or differ from the same result held elsewhere.
fn canonical(result: &CellResult, line: &str, newline: bool) -> Result<()> {
    ensure!(
        newline && result.to_line()? == line,
        "not written as this program writes a result (one line of compact JSON and a newline: \
         edited or re-encoded); remove it to run its cell again"
    );
    Ok(())
}

/// One stored result of a sweep folder, parsed (so its format, checksum and shapes hold) but not
/// yet checked against the plan: the cell it is filed under (its folder name, or a pack line's own
/// `cell`), its line (without the newline), the result and where it was read.
struct Stored {
    key: String,
    line: String,
    result: CellResult,
    origin: String,
}

/// Every stored result of `dir`, each parsed once: each `cells/<id>/result.json` and each line of
/// its pack, in that order; a cell in the pack twice is refused. Reads only; checks nothing
/// against a plan.
///
/// # Errors
/// An unreadable or oversized file, a pack that does not unpack, or a result that does not parse
/// (naming the folder, file and line).
fn stored_results(dir: &Path) -> Result<Vec<Stored>> {
    let mut out = Vec::new();
    let cells_dir = dir.join("cells");
    if cells_dir.is_dir() {
        let mut names: Vec<String> = std::fs::read_dir(&cells_dir)
            .with_context(|| format!("cannot read {}", cells_dir.display()))?
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        for name in names {
            let path = cells_dir.join(&name).join(RESULT_FILE);
            if !path.is_file() {
                continue; // unfinished, or only a checkpoint
            }
            let origin = format!("cells/{name}/{RESULT_FILE}");
            let bytes = crate::io::read_capped_bytes(&path, MAX_RESULT_BYTES, "cell result")?;
            let text = String::from_utf8(bytes)
                .with_context(|| format!("{}: {origin} is not UTF-8", dir.display()))?;
            let result =
                CellResult::parse(&text).with_context(|| format!("{}: {origin}", dir.display()))?;
            let line = text.strip_suffix('\n').unwrap_or(&text).to_string();
            canonical(&result, &line, text.ends_with('\n'))
                .with_context(|| format!("{}: {origin}", dir.display()))?;
            out.push(Stored {
                key: name,
                line,
                result,
                origin,
            });
        }
    }
    let pack = dir.join(PACK_FILE);
    if pack.exists() {
        let bytes = crate::io::read_capped_bytes(&pack, result::MAX_UNPACKED, "pack")?;
        let lines = result::unpack(&bytes).with_context(|| format!("{}", pack.display()))?;
        let mut seen = BTreeSet::new();
        for (i, line) in lines.into_iter().enumerate() {
            let origin = format!("{PACK_FILE} line {}", i + 1);
            let result =
                CellResult::parse(&line).with_context(|| format!("{}: {origin}", dir.display()))?;
            canonical(&result, &line, true)
                .with_context(|| format!("{}: {origin}", dir.display()))?;
            // the key of a pack line is its own `cell`
            let key = result.cell.clone();
            ensure!(
                seen.insert(key.clone()),
                "{}: {origin}: cell {key} is in the pack twice",
                dir.display()
            );
            out.push(Stored {
                key,
                line,
                result,
                origin,
            });
        }
    }
    Ok(out)
}

/// The results `dir` holds, by cell id — every `cells/<id>/result.json` and every line of its pack
/// — each checked against the plan's cell of that id; one cell found twice must be the same bytes.
///
/// # Errors
/// Naming the folder and the file (and line): an unreadable, edited or foreign result, one of a
/// cell the plan does not have, or one copied into another cell's folder.
fn load_folder(dir: &Path, plan: &Plan, all: &[Cell]) -> Result<BTreeMap<String, Found>> {
    let by_id: HashMap<&str, &Cell> = all.iter().map(|c| (c.id.as_str(), c)).collect();
    let mut found: BTreeMap<String, Found> = BTreeMap::new();
    for Stored {
        key,
        line,
        result,
        origin,
    } in stored_results(dir)?
    {
        let here = || format!("{}: {origin}", dir.display());
        let cell = by_id.get(key.as_str()).with_context(|| {
            format!(
                "{}: holds a result of cell {key}, which is not in the plan ({plan})",
                here()
            )
        })?;
        result
            .check_identity(
                &cell.id,
                &cell.setup.fingerprint(),
                plan.iterations,
                plan.samples,
                plan.stop,
            )
            .with_context(here)?;
        let f = Found {
            line,
            result,
            origin,
        };
        if let Some(prev) = found.get(&key) {
            ensure!(
                prev.line == f.line,
                "{}: cell {key} is held twice with different results ({} and {})",
                dir.display(),
                prev.origin,
                f.origin
            );
        } else {
            found.insert(key, f);
        }
    }
    Ok(found)
}

/// What [`carry`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CarryReport {
    /// The new folder's pack.
    pub path: PathBuf,
    /// Results carried over: the current program computes them bit for bit.
    pub kept: usize,
    /// Cells of the plan.
    pub of: usize,
    /// Results left behind, by cell id: their fingerprint is not the cell's (its settings, seed,
    /// stop rule, program version or reward constants changed since they were computed, or the
    /// result is another plan's), or the plan no longer has the cell.
    pub stale: Vec<String>,
}

/// Start the new sweep folder `out` from the old folder `from`: `from`'s plan, and a pack of every
/// result of `from` that is still the current program's result of its cell (same cell, same
/// fingerprint: setup, seed, program version, reward constants). The others, cells whose
/// fingerprint changed since `from` ran (or that the plan no longer has), are left behind and
/// named, so that `reprise sweep --out OUT` runs only those. Integrity is not relaxed: a damaged or
/// edited result, one filed under another cell, one with counts that do not fit the plan, or a cell
/// held twice with different bytes refuses the carry. Nothing is written on refusal (a folder made
/// before a failed write is removed again), and `out` must not exist.
///
/// # Errors
/// `out` exists, `from` is not a sweep folder, a result of `from` is invalid, nothing is left to
/// carry, or `out` cannot be written.
pub fn carry(from: &Path, out: &Path, baseline_spread: Option<f64>) -> Result<CarryReport> {
    ensure!(
        !out.exists(),
        "{} exists: sweep carry writes a new folder",
        out.display()
    );
    let mut plan = read_plan(from)?;
    if let Some(spread) = baseline_spread {
        plan.baseline_spread = spread;
        plan.validate()
            .with_context(|| format!("carrying {} with --baseline-spread", from.display()))?;
    }
    let all = cells(&plan)?;
    let by_id: HashMap<&str, &Cell> = all.iter().map(|c| (c.id.as_str(), c)).collect();
    // Every stored result once, by cell: a cell held twice must be the same bytes.
    let mut stored: BTreeMap<String, (String, CellResult, String)> = BTreeMap::new();
    for Stored {
        key,
        line,
        result,
        origin,
    } in stored_results(from)?
    {
        let here = || format!("{}: {origin}", from.display());
        ensure!(
            result.cell == key,
            "{}: holds the result of cell {}, not of cell {key} (copied from another cell's \
             folder?)",
            here(),
            result.cell
        );
        if let Some((prev, _, prev_origin)) = stored.get(&key) {
            ensure!(
                *prev == line,
                "{}: cell {key} is held twice with different results ({prev_origin} and {origin})",
                from.display()
            );
        } else {
            stored.insert(key, (line, result, origin));
        }
    }
    let mut kept: BTreeMap<&str, &str> = BTreeMap::new();
    let mut stale = Vec::new();
    for (key, (line, result, origin)) in &stored {
        let Some(cell) = by_id.get(key.as_str()) else {
            stale.push(key.clone());
            continue;
        };
        let fingerprint = cell.setup.fingerprint();
        if result.fingerprint != fingerprint {
            stale.push(key.clone());
            continue;
        }
        // a current result: it must also fit the plan, or it is damaged
        result
            .check_identity(
                &cell.id,
                &fingerprint,
                plan.iterations,
                plan.samples,
                plan.stop,
            )
            .with_context(|| format!("{}: {origin}", from.display()))?;
        kept.insert(key, line);
    }
    ensure!(
        !kept.is_empty(),
        "{} holds no result that the current program would compute again: nothing to carry",
        from.display()
    );
    let lines: Vec<String> = all
        .iter()
        .filter_map(|c| kept.get(c.id.as_str()).map(|l| (*l).to_string()))
        .collect();
    let bytes = result::pack(&lines)?;
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
    }
    // `create_dir` fails if another process made `out` since the check above
    std::fs::create_dir(out).with_context(|| format!("cannot create {}", out.display()))?;
    let path = out.join(PACK_FILE);
    let written = OutputLock::acquire(out, "reprise sweep carry").and_then(|_lock| {
        write_plan(out, &plan)?;
        crate::io::atomic::write(&path, &bytes)
    });
    if let Err(e) = written {
        // nothing half-written: the folder was made here, so remove it again
        let _ = std::fs::remove_dir_all(out);
        return Err(e);
    }
    Ok(CarryReport {
        path,
        kept: lines.len(),
        of: all.len(),
        stale,
    })
}

/// The ids of the finished cells `dir` holds for `plan` (none when `dir` does not exist); reads
/// only.
///
/// # Errors
/// A folder of another plan, or an invalid result in it.
pub fn finished_cells(dir: &Path, plan: &Plan, all: &[Cell]) -> Result<BTreeSet<String>> {
    if !dir.is_dir() {
        return Ok(BTreeSet::new());
    }
    holds_plan(dir, plan)?;
    Ok(load_folder(dir, plan, all)?.into_keys().collect())
}

/// What [`run`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunReport {
    /// Cells this shard owns.
    pub owned: usize,
    /// Of them, found finished in the folder and skipped.
    pub skipped: usize,
    /// Whether the outputs were written (unsharded runs).
    pub aggregated: bool,
}

/// The output folder's lock ([`OutputLock`]), taken at once when `dir` exists, so that a second
/// process fails before reading or writing anything; `None` for a folder that does not exist yet,
/// which its writer creates, then locks, only after everything was checked (a refused sweep or merge
/// leaves no folder behind).
///
/// # Errors
/// Another process holds the folder, naming it.
fn lock_existing(dir: &Path, what: &str) -> Result<Option<OutputLock>> {
    if dir.is_dir() {
        OutputLock::acquire(dir, what).map(Some)
    } else {
        Ok(None)
    }
}

/// Run the cells of `plan` that `shard` owns (all without a shard), skipping finished cells and
/// resuming half-finished ones, then aggregate when unsharded. Everything is validated (the plan,
/// every cell, a `sweep.json` and results already in `dir`) before anything is written.
///
/// # Errors
/// Unwritable folder, a folder holding another sweep or a result that is not this plan's, or a
/// failing run.
pub fn run(
    plan: &Plan,
    dir: &Path,
    shard: Option<Shard>,
    mut log: impl FnMut(&str),
) -> Result<RunReport> {
    let all = cells(plan)?;
    let early_lock = lock_existing(dir, "reprise sweep")?;
    holds_plan(dir, plan)?;
    let done = if dir.is_dir() {
        load_folder(dir, plan, &all).with_context(|| {
            format!(
                "{} holds a cell result that is not this plan's; remove the file named below (or \
                 the pack) to run its cell again",
                dir.display()
            )
        })?
    } else {
        BTreeMap::new()
    };
    // a sweep that fails before a cell is done removes the folder it made (and its plan)
    let mut created = Some(crate::io::Created::dir_all(dir)?);
    experiment::prepare_dir(dir)?;
    let _lock = match early_lock {
        Some(l) => l,
        None => OutputLock::acquire(dir, "reprise sweep")?,
    };
    if let Some(c) = created.as_mut() {
        c.file(&dir.join("sweep.json"));
    }
    write_plan(dir, plan)?;
    let mine = owned(&all, shard);
    let mut skipped = 0;
    for (n, cell) in mine.iter().enumerate() {
        let tag = format!("[{}/{}] {}", n + 1, mine.len(), cell.id);
        if let Some(f) = done.get(&cell.id) {
            skipped += 1;
            log(&format!(
                "{tag}: done before ({}), reward of mean {:.4} -> {:.4}",
                f.origin, f.result.reward_of_mean[0], f.result.final_reward
            ));
            continue;
        }
        let cdir = cell_dir(dir, &cell.id);
        match created.as_mut() {
            Some(c) => c.mkdirs(&cdir)?,
            None => std::fs::create_dir_all(&cdir)
                .with_context(|| format!("cannot create {}", cdir.display()))?,
        }
        let run = experiment::run(&cell.setup, Some(&cdir), |_| {})
            .with_context(|| format!("sweep cell {}", cell.id))?;
        let r = CellResult::from_state(&cell.id, &run.state)?;
        result::write(&cdir, &r).with_context(|| format!("sweep cell {}", cell.id))?;
        // a finished cell is kept, and with it the folder that holds it
        if let Some(c) = created.take() {
            c.keep();
        }
        log(&format!(
            "{tag}: reward of mean {:.4} -> {:.4}",
            r.reward_of_mean[0], r.final_reward
        ));
    }
    let aggregated = shard.is_none();
    if aggregated {
        aggregate(plan, dir)?;
    }
    Ok(RunReport {
        owned: mine.len(),
        skipped,
        aggregated,
    })
}

/// Every cell's result of `found`, in the plan's order.
///
/// # Errors
/// Naming every cell that none of `sources` holds.
fn complete<'a>(
    all: &[Cell],
    found: &'a BTreeMap<String, Found>,
    sources: &str,
) -> Result<Vec<&'a Found>> {
    let missing: Vec<&str> = all
        .iter()
        .filter(|c| !found.contains_key(&c.id))
        .map(|c| c.id.as_str())
        .collect();
    if !missing.is_empty() {
        let mut msg = format!(
            "{} of the plan's {} cells are in none of {sources} (unfinished, or a task failed):",
            missing.len(),
            all.len()
        );
        for id in &missing {
            let _ = write!(msg, "\n  cell {id} is in none of the shard folders");
        }
        bail!(msg);
    }
    Ok(all.iter().filter_map(|c| found.get(&c.id)).collect())
}

/// Merge shard folders (holding cell results, a pack, or both) into `out` and aggregate. Every
/// result is checked against the plan's cell first; a refused merge writes nothing.
///
/// # Errors
/// Shards of different plans, an invalid result (naming its shard and file), a cell that two shards
/// hold differently, missing cells (all of them named), `out` holding another sweep, or an
/// unwritable folder.
pub fn merge(out: &Path, shards: &[PathBuf]) -> Result<()> {
    let early_lock = lock_existing(out, "reprise sweep merge")?;
    ensure!(
        !shards.is_empty(),
        "sweep merge needs at least one shard folder"
    );
    let plan = read_plan(&shards[0])?;
    for s in &shards[1..] {
        let p = read_plan(s)?;
        ensure!(
            p == plan,
            "shard {} was made with another plan ({p}) than {} ({plan})",
            s.display(),
            shards[0].display()
        );
    }
    let all = cells(&plan)?;
    let out_holds_plan = holds_plan(out, &plan)?;
    let mut merged: BTreeMap<String, Found> = BTreeMap::new();
    for s in shards {
        for (id, mut f) in load_folder(s, &plan, &all)? {
            f.origin = format!("{}/{}", s.display(), f.origin);
            if let Some(prev) = merged.get(&id) {
                ensure!(
                    prev.line == f.line,
                    "cell {id} differs between shards: {} and {}",
                    prev.origin,
                    f.origin
                );
            } else {
                merged.insert(id, f);
            }
        }
    }
    let results = complete(&all, &merged, "the shard folders")?;
    if out_holds_plan {
        check_merge_out(out, &plan, &all, shards, &merged)?;
    }
    let files = outputs(
        &plan,
        &all,
        &results.iter().map(|f| &f.result).collect::<Vec<_>>(),
    )?;
    // everything checked and computed: now write
    experiment::prepare_dir(out)?;
    let _lock = match early_lock {
        Some(l) => l,
        None => OutputLock::acquire(out, "reprise sweep merge")?,
    };
    write_plan(out, &plan)?;
    for (cell, f) in all.iter().zip(&results) {
        let cdir = cell_dir(out, &cell.id);
        std::fs::create_dir_all(&cdir)
            .with_context(|| format!("cannot create {}", cdir.display()))?;
        crate::io::atomic::write(&cdir.join(RESULT_FILE), format!("{}\n", f.line).as_bytes())?;
    }
    write_outputs(out, &files)
}

/// An `out` that holds `plan` already must be one that a merge of the same results wrote: not one
/// of the shards (the merge would add the other shards' cells to it), and holding no result that
/// differs from the merge's (it would be overwritten unread, beside a pack that still holds it).
fn check_merge_out(
    out: &Path,
    plan: &Plan,
    all: &[Cell],
    shards: &[PathBuf],
    merged: &BTreeMap<String, Found>,
) -> Result<()> {
    let here =
        std::fs::canonicalize(out).with_context(|| format!("cannot resolve {}", out.display()))?;
    for s in shards {
        ensure!(
            std::fs::canonicalize(s).ok().as_ref() != Some(&here),
            "sweep merge --out {} is one of the shard folders it merges; merge into another folder",
            out.display()
        );
    }
    for (id, f) in load_folder(out, plan, all)
        .with_context(|| format!("sweep merge --out {}", out.display()))?
    {
        ensure!(
            merged.get(&id).is_some_and(|m| m.line == f.line),
            "sweep merge --out {}: its {} differs from the merged result of cell {id}; merge into \
             another folder",
            out.display(),
            f.origin
        );
    }
    Ok(())
}

/// What [`pack`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PackReport {
    /// The pack's path.
    pub path: PathBuf,
    /// Cells packed.
    pub cells: usize,
    /// Cells of the plan.
    pub of: usize,
    /// Size of the pack (bytes).
    pub bytes: usize,
    /// Size of its results unpacked (bytes).
    pub unpacked: usize,
}

/// Pack the finished results of the sweep folder `dir` (its `cells/*/result.json` and an earlier
/// pack) into `dir/results.jsonl.gz`, in the plan's order. The cells' folders are left as they
/// are; `sweep.json` and the pack are what `merge` needs of the folder.
///
/// # Errors
/// Not a sweep folder, an invalid result, no finished cell, or an unwritable folder.
pub fn pack(dir: &Path) -> Result<PackReport> {
    let plan = read_plan(dir)?;
    let _lock = OutputLock::acquire(dir, "reprise sweep pack")?;
    let all = cells(&plan)?;
    let found = load_folder(dir, &plan, &all)?;
    ensure!(
        !found.is_empty(),
        "{} holds no finished cell to pack",
        dir.display()
    );
    let lines: Vec<String> = all
        .iter()
        .filter_map(|c| found.get(&c.id))
        .map(|f| f.line.clone())
        .collect();
    let unpacked: usize = lines.iter().map(|l| l.len() + 1).sum();
    ensure!(
        unpacked as u64 <= result::MAX_UNPACKED,
        "{}: its {} results unpack to {unpacked} bytes, more than the {} a pack may hold (and \
         this program reads); pack the shards of the plan separately",
        dir.display(),
        lines.len(),
        result::MAX_UNPACKED
    );
    let bytes = result::pack(&lines)?;
    let path = dir.join(PACK_FILE);
    crate::io::atomic::write(&path, &bytes)?;
    Ok(PackReport {
        path,
        cells: lines.len(),
        of: all.len(),
        bytes: bytes.len(),
        unpacked: lines.iter().map(|l| l.len() + 1).sum(),
    })
}

/// Aggregate a finished sweep folder from its compact results: `runs.csv`, `summary.csv`, and the
/// figures.
///
/// # Errors
/// A missing or invalid cell result, or a file that cannot be written.
pub fn aggregate(plan: &Plan, dir: &Path) -> Result<()> {
    let all = cells(plan)?;
    let found = load_folder(dir, plan, &all)?;
    let results = complete(&all, &found, &format!("{}", dir.display()))?;
    let files = outputs(
        plan,
        &all,
        &results.iter().map(|f| &f.result).collect::<Vec<_>>(),
    )?;
    write_outputs(dir, &files)
}

fn write_outputs(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<()> {
    for (name, bytes) in files {
        crate::io::atomic::write(&dir.join(name), bytes)?;
    }
    Ok(())
}

/// The header of `runs.csv`.
pub const RUNS_HEADER: &str = "dataset,target,cell,init,k,sources,repeat,iteration,mean_reward,\
reward_of_mean,failed,estimator,combine";

/// `runs.csv`: one row per cell and iteration.
fn runs_csv(all: &[Cell], results: &[&CellResult]) -> String {
    let mut runs = format!("{RUNS_HEADER}\n");
    for (cell, r) in all.iter().zip(results) {
        let s = &cell.setup;
        for i in 0..r.iterations() {
            let _ = writeln!(
                runs,
                "{},{},{},{},{},{},{},{},{},{},{},{},{}",
                s.dataset,
                s.target,
                cell.id,
                s.init,
                s.k,
                join(&s.library),
                cell.repeat,
                i,
                r.mean_reward[i],
                r.reward_of_mean[i],
                r.failed[i],
                estimator_tag(&s.estimator),
                s.combine
            );
        }
    }
    runs
}

/// The output files of a sweep (name, bytes), all computed from `results` (one per cell of `all`,
/// in order) before anything is written.
fn outputs(plan: &Plan, all: &[Cell], results: &[&CellResult]) -> Result<Vec<(String, Vec<u8>)>> {
    ensure!(
        all.len() == results.len(),
        "{} results for {} cells",
        results.len(),
        all.len()
    );
    let runs: Vec<Run<'_>> = all
        .iter()
        .zip(results)
        .map(|(c, r)| Run {
            dataset: dataset_name(c.setup.dataset),
            target: c.setup.target,
            repeat: c.repeat,
            labels: &c.labels,
            result: r,
        })
        .collect();
    let rows = summary::summarise(&plan.datasets, plan.iterations, plan.samples, &runs);
    let mut files = vec![
        ("runs.csv".to_string(), runs_csv(all, results).into_bytes()),
        (
            "summary.csv".to_string(),
            summary::summary_csv(&rows).into_bytes(),
        ),
    ];
    files.extend(figures(plan, all, results, &rows)?);
    Ok(files)
}

fn dataset_name(d: Dataset) -> &'static str {
    match d {
        Dataset::A => "A",
        Dataset::B => "B",
    }
}

/// "10 targets × 5 repeats", "target 3 (straight right), 5 repeats".
fn over_runs(plan: &Plan, row: &SummaryRow) -> String {
    let repeats = plural(row.repeats, "repeat", "repeats");
    match plan.targets.as_slice() {
        [t] => format!(
            "target {t} ({}), {repeats}",
            dataset::TASK_TABLE.get(t - 1).map_or("?", |task| task.name)
        ),
        _ => format!("{} × {repeats}", plural(row.targets, "target", "targets")),
    }
}

/// The source sets per target and repeat of a row: "9 source sets", "the set of all nine".
fn sets_of(row: &SummaryRow) -> String {
    match row.runs / (row.targets * row.repeats).max(1) {
        1 => "1 source set".to_string(),
        n => format!("{n} source sets"),
    }
}

/// The figures of every dataset of the plan, as (file name, SVG).
fn figures(
    plan: &Plan,
    all: &[Cell],
    results: &[&CellResult],
    rows: &[SummaryRow],
) -> Result<Vec<(String, Vec<u8>)>> {
    let mut files = Vec::new();
    for ds in &plan.datasets {
        let row = |label: &str| rows.iter().find(|r| r.dataset == *ds && r.label == label);
        let curve = |label: &str, key: &str, role: Role| {
            row(label).map(|r| Curve {
                label: key.to_string(),
                role,
                points: &r.curve,
            })
        };
        let mean_of = "mean reward of the search mean over";
        // Figure 2: the large library, one panel per k.
        let panels: Vec<CurvePanel<'_>> = [1, 2, 9]
            .iter()
            .map(|k| CurvePanel {
                title: format!("k = {k}"),
                curves: [
                    curve(
                        &format!("large k={k} partial"),
                        "partial transfer",
                        Role::Partial,
                    ),
                    curve(&format!("large k={k} full"), "full transfer", Role::Full),
                    curve(
                        summary::BASELINE_LABEL,
                        "baseline (no transfer)",
                        Role::Baseline,
                    ),
                ]
                .into_iter()
                .flatten()
                .collect(),
            })
            .filter(|p| p.curves.iter().any(|c| c.role != Role::Baseline))
            .collect();
        if let (false, Some(r)) = (panels.is_empty(), row("large k=1 partial")) {
            curve_figures(
                &mut files,
                &format!("fig2-large-library-{ds}"),
                &format!(
                    "Dataset {ds}, large library (N = 9): k-NN picks k of the nine other skills"
                ),
                &format!("{mean_of} {}", over_runs(plan, r)),
                &panels,
                3,
            )?;
        }
        // Figure 3: the small libraries N = k = 1 and N = k = 2.
        let panels: Vec<CurvePanel<'_>> = [1, 2]
            .iter()
            .filter_map(|k| {
                let r = row(&format!("small N={k} k={k} partial"))?;
                Some(CurvePanel {
                    title: format!("N = k = {k}: {} per target", sets_of(r)),
                    curves: [
                        curve(
                            &format!("small N={k} k={k} partial"),
                            "partial transfer",
                            Role::Partial,
                        ),
                        curve(
                            &format!("small N={k} k={k} full"),
                            "full transfer",
                            Role::Full,
                        ),
                        curve(
                            &format!("small N={k} baseline"),
                            "the source set's baseline",
                            Role::Baseline,
                        ),
                    ]
                    .into_iter()
                    .flatten()
                    .collect(),
                })
            })
            .collect();
        if let (false, Some(r)) = (panels.is_empty(), row("small N=1 k=1 partial")) {
            curve_figures(
                &mut files,
                &format!("fig3-small-library-{ds}"),
                &format!("Dataset {ds}, small libraries (N = k): no choice of source skills"),
                &format!(
                    "{mean_of} {} and every source set of the size",
                    over_runs(plan, r)
                ),
                &panels,
                2,
            )?;
        }
        // Figure 4: every source set, by k.
        let panels: Vec<CurvePanel<'_>> = [1, 2, 9]
            .iter()
            .filter_map(|k| {
                let r = row(&format!("all k={k} partial"))?;
                Some(CurvePanel {
                    title: format!("k = {k}: {} per target", sets_of(r)),
                    curves: [
                        curve(
                            &format!("all k={k} partial"),
                            "partial transfer",
                            Role::Partial,
                        ),
                        curve(&format!("all k={k} full"), "full transfer", Role::Full),
                        curve(
                            "all baseline",
                            "baseline (every source set's)",
                            Role::Baseline,
                        ),
                    ]
                    .into_iter()
                    .flatten()
                    .collect(),
                })
            })
            .collect();
        if let (false, Some(r)) = (panels.is_empty(), row("all k=1 partial")) {
            curve_figures(
                &mut files,
                &format!("fig4-all-source-sets-{ds}"),
                &format!("Dataset {ds}, all source sets (N in {{1, 2, 9}}) by k"),
                &format!(
                    "{mean_of} {} and every source set of k skills",
                    over_runs(plan, r)
                ),
                &panels,
                3,
            )?;
        }
        // The ablation: estimator x combination rule.
        let variants: Vec<(String, String, Role)> = ablation_variants()
            .iter()
            .map(|(e, c)| {
                let tag = estimator_tag(e);
                let name = match e {
                    Estimator::MaximumLikelihood { .. } => "maximum likelihood",
                    _ => "inverse-Wishart",
                };
                (
                    format!("large k=2 full [{tag}, {c}]"),
                    format!("{name}, {c}"),
                    Role::Variant {
                        color: if tag == "ml" { 3 } else { 0 },
                        dashed: *c == CombineRule::Average,
                    },
                )
            })
            .collect();
        let curves: Vec<Curve<'_>> = variants
            .iter()
            .filter_map(|(label, key, role)| curve(label, key, *role))
            .collect();
        if let Some(first) = variants.iter().find_map(|(l, _, _)| row(l)) {
            curve_figures(
                &mut files,
                &format!("fig6-ablation-{ds}"),
                &format!("Dataset {ds}, ablation: full transfer with k = 2, large library"),
                &format!(
                    "the library's covariance estimator x how the two covariances combine; \
                         {mean_of} {}",
                    over_runs(plan, first)
                ),
                &[CurvePanel {
                    title: String::new(),
                    curves,
                }],
                1,
            )?;
        }
        if let Some(f) = figure5(plan, all, results, ds)? {
            files.push(f);
        }
    }
    Ok(files)
}

fn svg(name: String, text: String) -> (String, Vec<u8>) {
    (name, text.into_bytes())
}

/// A curve figure twice: `STEM.svg`, the paper's view of the first [`figure::PAPER_VIEW`]
/// iterations, and `STEM-all.svg`, every iteration of the plan.
fn curve_figures(
    files: &mut Vec<(String, Vec<u8>)>,
    stem: &str,
    title: &str,
    subtitle: &str,
    panels: &[CurvePanel<'_>],
    columns: usize,
) -> Result<()> {
    let view = figure::PAPER_VIEW;
    files.push(svg(
        format!("{stem}.svg"),
        figure::curve_panels(
            title,
            &format!("{subtitle}; iterations 0-{view}, as in the paper (all: {stem}-all.svg)"),
            panels,
            columns,
            Some(view),
        )?,
    ));
    files.push(svg(
        format!("{stem}-all.svg"),
        figure::curve_panels(
            title,
            &format!("{subtitle}; every iteration"),
            panels,
            columns,
            None,
        )?,
    ));
    Ok(())
}

/// Figure 5's columns: (column name, summary label) per initialisation.
fn figure5_groups(plan: &Plan) -> Vec<(String, String)> {
    match plan.preset {
        Preset::Ablation => ablation_variants()
            .iter()
            .map(|(e, c)| {
                (
                    format!("full k=2, {}, {c}", estimator_tag(e)),
                    format!("large k=2 full [{}, {c}]", estimator_tag(e)),
                )
            })
            .collect(),
        _ => [
            ("baseline", summary::BASELINE_LABEL),
            ("partial k=2", "large k=2 partial"),
            ("full k=2", "large k=2 full"),
        ]
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect(),
    }
}

/// The cells Figure 5 of dataset `ds` shows, per column: the plan's first target, every repeat.
fn figure5_cells(plan: &Plan, all: &[Cell], ds: &str) -> Vec<(String, Vec<usize>)> {
    let Some(&target) = plan.targets.first() else {
        return Vec::new();
    };
    figure5_groups(plan)
        .into_iter()
        .map(|(name, label)| {
            let idx = all
                .iter()
                .enumerate()
                .filter(|(_, c)| {
                    dataset_name(c.setup.dataset) == ds
                        && c.setup.target == target
                        && c.labels.contains(&label)
                })
                .map(|(i, _)| i)
                .collect::<Vec<usize>>();
            (name, idx)
        })
        .filter(|(_, idx)| !idx.is_empty())
        .collect()
}

/// The rollouts `aggregate` makes for Figure 5 of every dataset (the distinct initial means and
/// every final mean of its columns; a baseline's initial mean differs per repeat, a transfer's
/// does not).
pub fn aggregate_rollouts(plan: &Plan, all: &[Cell]) -> usize {
    plan.datasets
        .iter()
        .map(|ds| {
            figure5_cells(plan, all, ds)
                .iter()
                .map(|(_, idx)| {
                    let baselines = idx
                        .iter()
                        .filter(|&&i| all[i].setup.init == Init::Baseline)
                        .count();
                    idx.len() + if baselines > 0 { baselines } else { 1 }
                })
                .sum::<usize>()
        })
        .sum()
}

fn figure5(
    plan: &Plan,
    all: &[Cell],
    results: &[&CellResult],
    ds: &str,
) -> Result<Option<(String, Vec<u8>)>> {
    let columns = figure5_cells(plan, all, ds);
    let Some(&target) = plan.targets.first() else {
        return Ok(None);
    };
    if columns.is_empty() {
        return Ok(None);
    }
    let dataset: Dataset = ds.parse()?;
    let groups: Vec<QualitativeGroup> = columns
        .iter()
        .map(|(name, idx)| QualitativeGroup {
            name: name.clone(),
            init_means: idx.iter().map(|&i| results[i].init_mean.clone()).collect(),
            final_means: idx.iter().map(|&i| results[i].final_mean.clone()).collect(),
            init_std: results[idx[0]].init_std.clone(),
        })
        .collect();
    let skills = dataset::library_ref(dataset)?;
    let skill = skills
        .get(target - 1)
        .with_context(|| format!("task {target} has no library skill"))?;
    let solution: Vec<f64> = skill.promp.mean().iter().copied().collect();
    let name = dataset::TASK_TABLE.get(target - 1).map_or("?", |t| t.name);
    let repeats = columns.iter().map(|(_, i)| i.len()).max().unwrap_or(0);
    let text = figure::qualitative(
        &format!("Dataset {ds}, target {target} ({name}): what each initialisation learns"),
        &format!(
            "the final mean of every run ({}) on the large library; below, the initial search space",
            plural(repeats, "repeat", "repeats")
        ),
        &Scene::new(dataset),
        &skill.descriptor,
        &solution,
        &groups,
    )?;
    Ok(Some(svg(format!("fig5-qualitative-{ds}.svg"), text)))
}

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

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// `--baseline-spread` changes the baseline cells only: at the protocol's `sigma_r` the plan
    /// and every fingerprint are those of a plan without the option, at another value the transfer
    /// cells keep theirs (so `carry` keeps their results) and every baseline cell's differs.
    #[test]
    fn baseline_spread_changes_only_the_baseline_cells() {
        let plan = |spread: Option<f64>| {
            Plan::new(
                Preset::Quick,
                &[Dataset::A],
                &Overrides {
                    targets: Some(vec![3]),
                    baseline_spread: spread,
                    ..Overrides::default()
                },
            )
            .unwrap()
        };
        let (none, half, one) = (plan(None), plan(Some(0.5)), plan(Some(1.0)));
        let json = |p: &Plan| serde_json::to_string(p).unwrap();
        assert_eq!(json(&none), json(&half));
        assert!(!json(&none).contains("baseline_spread"));
        assert!(json(&one).contains("\"baseline_spread\":1.0"));
        let read: Plan = serde_json::from_str(&json(&none)).unwrap();
        assert_eq!(read.baseline_spread, experiment::BASELINE_RANDOM_STD);
        let (a, b) = (super::cells(&none).unwrap(), super::cells(&one).unwrap());
        assert_eq!(a.len(), b.len());
        let mut baselines = 0;
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.id, y.id);
            if x.setup.init == Init::Baseline {
                baselines += 1;
                assert_ne!(x.setup.fingerprint(), y.setup.fingerprint(), "{}", x.id);
                assert!(y.setup.fingerprint().contains("\"baseline_spread\":1.0"));
            } else {
                assert_eq!(x.setup.fingerprint(), y.setup.fingerprint(), "{}", x.id);
            }
        }
        assert_eq!(baselines, 1);
        // a transfer run has no sigma_r, and a spread outside [0, 5.4] rad is refused
        let full = a.iter().find(|c| c.setup.init == Init::Full).unwrap();
        let err = Setup {
            baseline_spread: 1.0,
            ..full.setup.clone()
        }
        .validate()
        .unwrap_err();
        assert!(err.to_string().contains("does not apply to full"), "{err}");
        for bad in [-0.1, 5.5, f64::NAN, f64::INFINITY] {
            let o = Overrides {
                baseline_spread: Some(bad),
                ..Overrides::default()
            };
            let err = Plan::new(Preset::Quick, &[Dataset::A], &o).unwrap_err();
            assert!(err.to_string().contains("--baseline-spread"), "{err}");
        }
    }

    fn plan(preset: Preset, datasets: &[Dataset]) -> Plan {
        Plan::new(preset, datasets, &Overrides::default()).unwrap()
    }

    #[test]
    fn presets_have_the_documented_cells() {
        let both = [Dataset::A, Dataset::B];
        for (preset, cells, per_cell) in [
            (Preset::Quick, 140, 40 * 61 + 1),
            (Preset::Large, 700, 200 * 61 + 1),
            (Preset::Small, 828, 60 * 61 + 1),
            (Preset::Ablation, 160, 200 * 61 + 1),
        ] {
            let p = plan(preset, &both);
            let all = super::cells(&p).unwrap();
            assert_eq!(all.len(), cells, "{preset}");
            let c = cost(&p, &all, all.len(), true);
            assert_eq!(c.rollouts_per_cell, per_cell);
            // ids are unique, and every seed is the hash of its id
            let ids: BTreeSet<&str> = all.iter().map(|c| c.id.as_str()).collect();
            assert_eq!(ids.len(), all.len());
            assert!(all.iter().all(|c| c.setup.seed == fnv(&c.id)));
        }
        let p = plan(Preset::Paper, &[Dataset::A]);
        assert_eq!(super::cells(&p).unwrap().len(), 6900);
    }

    #[test]
    fn the_ablation_names_its_variants() {
        let p = Plan::new(
            Preset::Ablation,
            &[Dataset::A],
            &Overrides {
                targets: Some(vec![3]),
                repeats: Some(1),
                ..Overrides::default()
            },
        )
        .unwrap();
        let all = super::cells(&p).unwrap();
        let ids: Vec<&str> = all.iter().map(|c| c.id.as_str()).collect();
        let large = Plan::new(
            Preset::Large,
            &[Dataset::A],
            &Overrides {
                targets: Some(vec![3]),
                repeats: Some(1),
                ..Overrides::default()
            },
        )
        .unwrap();
        let large = super::cells(&large).unwrap();
        let base = &large
            .iter()
            .find(|c| c.labels.contains(&"large k=2 full".to_string()))
            .unwrap();
        assert_eq!(ids.len(), 4);
        assert_eq!(
            ids[0], base.id,
            "the default variant is the large preset's cell"
        );
        assert_eq!(all[0].setup, base.setup);
        assert_eq!(
            ids[1],
            format!("{}-average-r0", base.id.trim_end_matches("-r0"))
        );
        assert_eq!(ids[2], format!("{}-ml-r0", base.id.trim_end_matches("-r0")));
        assert_eq!(
            ids[3],
            format!("{}-ml-average-r0", base.id.trim_end_matches("-r0"))
        );
        assert_eq!(all[3].labels, ["large k=2 full [ml, average]".to_string()]);
        assert_eq!(
            all[3].setup.estimator,
            Estimator::MaximumLikelihood {
                floor: reprise_core::promp::DEFAULT_FLOOR
            }
        );
        assert_eq!(all[3].setup.combine, CombineRule::Average);
        assert!(all.iter().all(|c| c.setup.init == Init::Full));
    }

    #[test]
    fn overrides_are_validated_and_honoured() {
        let o = |repeats, iterations, samples, targets: Option<Vec<i64>>| Overrides {
            repeats,
            iterations,
            samples,
            targets,
            stop: None,
            baseline_spread: None,
            learner: None,
        };
        let err = |o: Overrides| {
            Plan::new(Preset::Quick, &[Dataset::A], &o)
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            err(o(Some(0), None, None, None)),
            "--repeats must be between 1 and 100, got 0"
        );
        assert_eq!(
            err(o(Some(-1), None, None, None)),
            "--repeats must be between 1 and 100, got -1"
        );
        assert_eq!(
            err(o(None, Some(0), None, None)),
            "--iterations must be between 1 and 10000, got 0"
        );
        assert_eq!(
            err(o(None, None, Some(100_000_000), None)),
            "--samples must be between 2 and 1000, got 100000000"
        );
        assert_eq!(
            err(o(None, None, None, Some(vec![1, 1]))),
            "--targets names task 1 twice"
        );
        assert_eq!(
            err(o(None, None, None, Some(vec![-3]))),
            "--targets value -3 is outside 1-10"
        );
        let p = Plan::new(
            Preset::Small,
            &[Dataset::B],
            &o(Some(2), Some(7), Some(12), Some(vec![9, 2])),
        )
        .unwrap();
        assert_eq!((p.repeats, p.iterations, p.samples), (2, 7, 12));
        assert_eq!(p.targets, [2, 9]);
        assert!(
            super::cells(&p)
                .unwrap()
                .iter()
                .all(|c| c.setup.samples == 12)
        );
        assert_eq!(
            p.to_string(),
            "preset small, dataset B, targets 2, 9, 2 repeats x 7 iterations x 12 samples"
        );
        assert_eq!(
            plan(Preset::Large, &[Dataset::A, Dataset::B]).to_string(),
            "preset large, datasets A and B, targets 1-10, 5 repeats x 200 iterations x 60 samples"
        );
        assert_eq!(ranges(&[1, 2, 3, 7, 9, 10]), "1-3, 7, 9, 10");
    }

    /// `--stop-window --stop-tol`: every cell carries the rule under the same id (so the same seed:
    /// a stopped run is the prefix of the run without it) and another fingerprint; a plan without
    /// it serialises as before the option existed; bad rules are refused naming the option.
    #[test]
    fn a_stop_rule_reaches_every_cell_and_only_when_asked() {
        let rule = StopRule::VALIDATED;
        let with = |stop| {
            Plan::new(
                Preset::Quick,
                &[Dataset::B],
                &Overrides {
                    stop,
                    ..Overrides::default()
                },
            )
        };
        let (plain, stopped) = (with(None).unwrap(), with(Some(rule)).unwrap());
        let json = serde_json::to_string(&plain).unwrap();
        assert!(!json.contains("stop"), "{json}");
        let back: Plan = serde_json::from_str(&serde_json::to_string(&stopped).unwrap()).unwrap();
        assert_eq!(back, stopped);
        assert_eq!(
            stopped.to_string(),
            "preset quick, dataset B, targets 1-10, 1 repeat x 40 iterations x 60 samples, each \
             run stopping when the reward of the mean spans less than 0.002 over 20 iterations"
        );
        let (a, b) = (
            super::cells(&plain).unwrap(),
            super::cells(&stopped).unwrap(),
        );
        assert_eq!(a.len(), b.len());
        for (a, b) in a.iter().zip(&b) {
            assert_eq!((&a.id, a.setup.seed), (&b.id, b.setup.seed));
            assert_eq!((a.setup.stop, b.setup.stop), (None, Some(rule)));
            assert_ne!(a.setup.fingerprint(), b.setup.fingerprint());
        }
        let err = |stop| format!("{:#}", with(Some(stop)).unwrap_err());
        assert_eq!(
            err(StopRule {
                window: 40,
                tol: 0.1
            }),
            "--stop-window 40 must be below --iterations 40: the rule could never stop the run"
        );
        assert!(
            err(StopRule {
                window: 1,
                tol: 0.1
            })
            .contains("--stop-window must be at least 2")
        );
        assert!(
            err(StopRule {
                window: 5,
                tol: 0.0
            })
            .contains("--stop-tol")
        );
        // a sweep.json whose rule was edited is refused when read
        let mut edited = stopped.clone();
        edited.stop = Some(StopRule {
            window: 5,
            tol: f64::NAN,
        });
        assert!(edited.validate().is_err());
    }

    #[test]
    fn shards_partition_the_enumeration() {
        let all = super::cells(&plan(Preset::Quick, &[Dataset::A])).unwrap();
        let mut seen = Vec::new();
        for i in 1..=3 {
            let s: Shard = format!("{i}/3").parse().unwrap();
            seen.extend(owned(&all, Some(s)).iter().map(|c| c.id.clone()));
        }
        seen.sort();
        let mut ids: Vec<String> = all.iter().map(|c| c.id.clone()).collect();
        ids.sort();
        assert_eq!(seen, ids);
        for bad in ["0/3", "4/3", "3", "-1/3", "a/b"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}
