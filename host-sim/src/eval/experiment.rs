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
//! ([`dataset::LIBRARY_ESTIMATOR`]); its combination rule for `k >= 2` ([`Defaults::combine`]) on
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

use crate::eval::figure;
use crate::io::library;
use crate::io::lock::OutputLock;
use crate::io::skill_file::{Estimator, Provenance, SkillFile, Source};
use crate::learn::episodic::{self, Config, Objective, Outcome, State};
use crate::learn::{Algorithm, StopRule};
use crate::sim::dataset::{self, Dataset};
use crate::sim::plausible;
use crate::sim::reward::Reward;
use crate::sim::rollout::Scene;
use crate::{HostDescriptor, HostLibrary, HostSkill, HostWeights, LIBRARY_CAPACITY, WEIGHTS};
use anyhow::{Context, Result, bail, ensure};
use reprise_core::{Rng, TransferError, TransferInit, transfer};
use serde::Serialize;
use std::path::Path;

/// The most REPS iterations of one run: 100 times the paper's 200 (a checkpoint keeps one record
/// per iteration, about 150 bytes each).
pub const MAX_ITERATIONS: usize = 20_000;
/// The most samples per iteration: a batch holds every sample's rollout at once (about 30 KiB
/// each, so 10 000 samples take about 300 MiB), and REPS needs far fewer than the 18 x 18
/// covariance's 171 parameters times 10.
pub const MAX_SAMPLES: usize = 10_000;

/// Standard deviation `sigma_r` (rad) of the random parameters `mu_r` of the baseline around
/// `mu_N`: the protocol's value, fixed before any result was seen ([`Setup::baseline_spread`]).
pub const BASELINE_RANDOM_STD: f64 = 0.5;
/// The largest `sigma_r` a run accepts (rad): the widest joint range of the pusher.
pub const MAX_BASELINE_SPREAD: f64 = 5.4;

/// Whether `spread` is the protocol's `sigma_r`: a setup with it serialises as it did before the
/// setting existed, so the fingerprints of every run made at it are unchanged.
#[allow(clippy::trivially_copy_pass_by_ref)] // serde's `skip_serializing_if` passes a reference
pub fn is_protocol_spread(spread: &f64) -> bool {
    spread.to_bits() == BASELINE_RANDOM_STD.to_bits()
}

/// Check a baseline spread `sigma_r`: finite, in `[0, MAX_BASELINE_SPREAD]`.
///
/// # Errors
/// Naming the option and the bounds.
pub fn check_baseline_spread(spread: f64) -> Result<()> {
    ensure!(
        spread.is_finite() && (0.0..=MAX_BASELINE_SPREAD).contains(&spread),
        "--baseline-spread (sigma_r, rad) must be between 0 and {MAX_BASELINE_SPREAD} (the \
         widest joint range), got {}",
        crate::io::short(spread)
    );
    Ok(())
}
/// Covariance floor of every REPS update.
pub const REPS_FLOOR: f64 = 1e-8;

/// How the initial search distribution is made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Init {
    /// `(lambda mu_N + (1 - lambda) mu_r, s I)`.
    Baseline,
    /// `(mu_k, s I)`.
    Partial,
    /// `(mu_k, s / max(Sigma_k) Sigma_k)`.
    Full,
}

impl std::fmt::Display for Init {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Baseline => "baseline",
            Self::Partial => "partial",
            Self::Full => "full",
        })
    }
}

/// From this many source skills on, partial transfer uses [`Defaults::scale_partial_many`] and full
/// transfer [`Defaults::scale_full_many`]. Tuned
/// only at k = 2 and k = 9 (the paper's k = 1, 2, 9); 3 is where the mean stops being that of the
/// nearest pair.
pub const MANY_SKILLS: usize = 3;

/// Per-dataset defaults of the REPS settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Defaults {
    /// Scale `s` of partial transfer's `s I` from one or two skills (their mean is near the target).
    pub scale_partial: f64,
    /// Scale `s` of partial transfer's `s I` from [`MANY_SKILLS`] or more skills: their mean moves
    /// towards the library's average, far from the target (with all nine it is the same mean for
    /// every target), and the narrow search of one or two skills stalls there.
    pub scale_partial_many: f64,
    /// Scale `s` of the baseline's `s I`.
    pub scale_baseline: f64,
    /// Scale `s` of the full transfer's `s / max(Sigma_k) Sigma_k` from one skill (its own
    /// covariance).
    pub scale_full_one: f64,
    /// Scale `s` of the full transfer's `s / max(Sigma_k) Sigma_k` from two up to fewer than
    /// [`MANY_SKILLS`] skills.
    pub scale_full: f64,
    /// Scale `s` of full transfer from [`MANY_SKILLS`] or more skills: like partial transfer's, the
    /// mean is then far from the target and a wider search reaches the baseline's level sooner.
    pub scale_full_many: f64,
    /// KL bound `epsilon`.
    pub epsilon: f64,
    /// How full transfer combines `k >= 2` covariances.
    pub combine: CombineRule,
}

impl Defaults {
    /// The tuned defaults of a dataset (see the module docs).
    pub fn for_dataset(dataset: Dataset) -> Self {
        match dataset {
            Dataset::A => Self {
                scale_partial: 0.005,
                scale_partial_many: 0.5,
                scale_baseline: 0.2,
                scale_full_one: 1.0,
                scale_full: 0.5,
                scale_full_many: 1.0,
                epsilon: 0.5,
                combine: CombineRule::Mixture,
            },
            Dataset::B => Self {
                scale_partial: 0.05,
                scale_partial_many: 0.5,
                scale_baseline: 0.5,
                scale_full_one: 0.5,
                scale_full: 0.5,
                scale_full_many: 1.0,
                epsilon: 0.5,
                combine: CombineRule::Blend(10),
            },
        }
    }

    /// The default combination rule of a run: the dataset's rule for full transfer from `k >= 2`
    /// skills, and the mixture elsewhere, where every rule gives the same bits (partial transfer
    /// and the baseline use no covariance; one skill's covariance is its own under every rule).
    pub fn combine_for(&self, init: Init, k: usize) -> CombineRule {
        if init == Init::Full && k >= 2 {
            self.combine
        } else {
            CombineRule::Mixture
        }
    }

    /// The default scale of an initialisation from `k` source skills.
    pub fn scale(&self, init: Init, k: usize) -> f64 {
        match init {
            Init::Full if k >= MANY_SKILLS => self.scale_full_many,
            Init::Full if k <= 1 => self.scale_full_one,
            Init::Full => self.scale_full,
            Init::Partial if k >= MANY_SKILLS => self.scale_partial_many,
            Init::Partial => self.scale_partial,
            Init::Baseline => self.scale_baseline,
        }
    }
}

/// `--iterations` in `1..=MAX_ITERATIONS` and `--samples` in `2..=MAX_SAMPLES`.
///
/// # Errors
/// The argument out of range, named.
pub fn check_run_size(iterations: usize, samples: usize) -> Result<()> {
    ensure!(
        (1..=MAX_ITERATIONS).contains(&iterations),
        "--iterations must be between 1 and {MAX_ITERATIONS}, got {iterations}"
    );
    ensure!(
        (2..=MAX_SAMPLES).contains(&samples),
        "--samples must be between 2 and {MAX_SAMPLES}, got {samples}"
    );
    Ok(())
}

/// The widest initial search of a run, as the scale `s`: a variance of `s` rad^2 per weight (the
/// full transfer's largest), so a standard deviation as wide as the robot's widest joint range
/// (the pusher's 5.4 rad: 29.16). The narrowest is [`REPS_FLOOR`], the variance REPS adds after
/// every update anyway.
pub fn max_scale() -> f64 {
    let widest = reprise_core::PLANAR_PUSHER
        .position_limits
        .iter()
        .map(|[lo, hi]| hi - lo)
        .fold(0.0, f64::max);
    widest * widest
}

/// `--scale s` between [`REPS_FLOOR`] and [`max_scale`].
///
/// # Errors
/// Naming `--scale` and both bounds.
pub fn check_scale(s: f64) -> Result<()> {
    check_scale_of("--scale", s)
}

/// The scale `s` (a variance, rad^2) of an initial search distribution, named `what` in the
/// message, between [`REPS_FLOOR`] and [`max_scale`]: [`check_scale`]'s rule.
///
/// # Errors
/// Naming `what` and both bounds.
pub fn check_scale_of(what: &str, s: f64) -> Result<()> {
    ensure!(
        s.is_finite() && (REPS_FLOOR..=max_scale()).contains(&s),
        "{what} must be between {REPS_FLOOR:e} (the covariance floor REPS adds at every update) \
         and {} (rad^2: a standard deviation as wide as the robot's widest joint range), got {}",
        max_scale(),
        crate::io::short(s)
    );
    Ok(())
}

/// A source skill loaded from a skill file and admitted for the pusher ([`plausible::admit`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LibraryFile {
    /// Where it was loaded from.
    pub path: String,
    /// Its checksum (part of the run's fingerprint, so an edited file is not resumed).
    pub checksum: String,
    /// Its name (for the provenance of what is learned from it).
    #[serde(skip)]
    pub name: String,
    /// The skill.
    #[serde(skip)]
    pub skill: HostSkill,
}

impl LibraryFile {
    /// Load a skill file and admit it as a source for `dataset` (robot profile, scene, basis;
    /// [`plausible::admit`]); a re-projection onto the host's basis is reported on stderr.
    ///
    /// # Errors
    /// Any validation error, naming the file and field.
    pub fn load(path: &Path, dataset: Dataset) -> Result<Self> {
        let admitted = plausible::load(path, Some(dataset)).context("--library")?;
        if let Some(note) = &admitted.note {
            eprintln!("note: skill file {}: {note}", path.display());
        }
        Ok(Self::admitted(&path.display().to_string(), admitted))
    }

    /// A source made of an admitted skill, known as `path`.
    pub fn admitted(path: &str, admitted: plausible::Admitted) -> Self {
        Self {
            path: path.to_string(),
            checksum: admitted.file.checksum,
            name: admitted.file.name,
            skill: admitted.skill,
        }
    }
}

/// A target given as an object path read from a file (`reprise learn --target-path FILE.csv`),
/// resampled to the descriptor's points ([`crate::io::csv::read_path`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TargetPath {
    /// Where it was read from.
    pub path: String,
    /// FNV-1a of the resampled points (part of the run's fingerprint).
    pub checksum: String,
    /// The resampled path: the target descriptor `T*`.
    #[serde(skip)]
    pub descriptor: HostDescriptor,
}

/// Id of the first skill loaded from a file in `selected` lists.
pub const FIRST_FILE_ID: usize = 11;

fn display<S: serde::Serializer>(d: &Dataset, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(d)
}

/// Everything that defines one learning run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Setup {
    /// Dataset.
    #[serde(serialize_with = "display")]
    pub dataset: Dataset,
    /// Target task, 1..=10; 0 when the target is [`Setup::target_path`].
    pub target: usize,
    /// A target given as an object path instead of a task (`reprise learn --target-path`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_path: Option<TargetPath>,
    /// Initialisation.
    pub init: Init,
    /// Source skills chosen by k-NN (ignored by the baseline).
    pub k: usize,
    /// The source library: task ids, never containing the target.
    pub library: Vec<usize>,
    /// Further source skills from skill files (numbered 11, 12, … after the ten tasks).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub library_files: Vec<LibraryFile>,
    /// REPS iterations.
    pub iterations: usize,
    /// Samples per iteration.
    pub samples: usize,
    /// KL bound.
    pub epsilon: f64,
    /// Initial covariance scale `s`.
    pub scale: f64,
    /// Seed.
    pub seed: u64,
    /// How the library skills' covariances were fitted to their demonstrations (a fitting kind:
    /// maximum likelihood or inverse-Wishart).
    pub estimator: Estimator,
    /// How full transfer combines the `k` selected covariances.
    pub combine: CombineRule,
    /// Stop before `iterations` when the reward of the mean goes flat (`reprise learn --stop-window
    /// --stop-tol`); `None` (the paper's fixed budget) leaves the fingerprint as it was.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stop: Option<StopRule>,
    /// The baseline's `sigma_r` (rad): `mu_r ~ N(mu_N, sigma_r^2 I)`. The paper gives no value;
    /// the protocol's is [`BASELINE_RANDOM_STD`], which leaves the fingerprint as it was; others
    /// are for the sensitivity study, and only for the baseline.
    #[serde(skip_serializing_if = "is_protocol_spread")]
    pub baseline_spread: f64,
    /// The update after each iteration: REPS (the paper's; leaves the fingerprint as it was) or
    /// CMA-ES ([`Algorithm`]).
    #[serde(skip_serializing_if = "Algorithm::is_reps")]
    pub learner: Algorithm,
}

/// How full transfer combines the selected skills' covariances ([`transfer::Combine`]); on the
/// command line and in cell ids `mixture`, `average` or `blendP` (the average plus `P` percent of
/// the spread of the means, `P` in 0-100).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CombineRule {
    /// The moment-matched mixture: the covariances plus the spread of the means.
    #[default]
    Mixture,
    /// The average of the covariances.
    Average,
    /// The average of the covariances plus this many percent (0-100) of the spread of the means.
    Blend(u8),
}

impl From<CombineRule> for transfer::Combine {
    fn from(c: CombineRule) -> Self {
        match c {
            CombineRule::Mixture => Self::Mixture,
            CombineRule::Average => Self::Average,
            CombineRule::Blend(percent) => Self::Blend { percent },
        }
    }
}

impl std::fmt::Display for CombineRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Mixture => f.write_str("mixture"),
            Self::Average => f.write_str("average"),
            Self::Blend(p) => write!(f, "blend{p}"),
        }
    }
}

impl std::str::FromStr for CombineRule {
    type Err = anyhow::Error;

    fn from_str(s: &str) -> Result<Self> {
        match s {
            "mixture" => Ok(Self::Mixture),
            "average" => Ok(Self::Average),
            _ => {
                let p = s
                    .strip_prefix("blend")
                    .and_then(|p| p.parse::<u8>().ok())
                    .filter(|&p| p <= 100);
                p.map(Self::Blend).with_context(|| {
                    format!(
                        "combination rule {s:?}: expected mixture, average or blendP with P a \
                         percentage 0-100 (blend10: the average plus 10 % of the spread of the means)"
                    )
                })
            }
        }
    }
}

/// The estimator of the library skills of the experiments ([`dataset::LIBRARY_ESTIMATOR`]).
pub fn library_estimator() -> Estimator {
    Estimator::from(dataset::LIBRARY_ESTIMATOR)
}

impl Setup {
    /// Check the setup against the dataset; every error names the argument.
    ///
    /// # Errors
    /// Target outside 1-10, a library containing the target or unknown tasks, k out of range.
    pub fn validate(&self) -> Result<()> {
        self.library_estimator()?;
        let n = dataset::tasks(self.dataset).len();
        match &self.target_path {
            None => ensure!(
                (1..=n).contains(&self.target),
                "--target {} is outside 1-{n}",
                self.target
            ),
            Some(p) => ensure!(
                self.target == 0,
                "--target {} and --target-path {} name two targets: give one",
                self.target,
                p.path
            ),
        }
        let size = self.library.len() + self.library_files.len();
        ensure!(size > 0, "--library is empty");
        ensure!(
            size <= LIBRARY_CAPACITY,
            "--library has {size} skills, more than the {LIBRARY_CAPACITY} a run can use"
        );
        for &t in &self.library {
            ensure!(
                (1..=n).contains(&t),
                "--library names task {t}, outside 1-{n}"
            );
            ensure!(
                t != self.target,
                "--library contains the target task {t}: a target is never in its own source library"
            );
        }
        for (i, t) in self.library.iter().enumerate() {
            ensure!(
                !self.library[..i].contains(t),
                "--library names task {t} twice"
            );
        }
        self.check_sources_distinct()?;
        if self.init != Init::Baseline {
            ensure!(
                self.k >= 1 && self.k <= size,
                "--k {} must be between 1 and the library size {size}",
                self.k
            );
        }
        check_baseline_spread(self.baseline_spread)?;
        ensure!(
            self.init == Init::Baseline || is_protocol_spread(&self.baseline_spread),
            "--baseline-spread is the baseline's sigma_r: it does not apply to {} transfer",
            self.init
        );
        check_run_size(self.iterations, self.samples)?;
        // the REPS settings as the learner checks them: epsilon, the stop rule
        self.config().validate()?;
        check_scale(self.scale)?;
        Ok(())
    }

    /// No skill twice among the sources, and never the target's own: a skill file with the
    /// checksum of another source, or a descriptor within [`library::DUPLICATE_RMS_M`] of one (as
    /// `reprise library add` refuses it), counts twice in k-NN and in the "many skills" scale; one
    /// within it of the target task's own skill is that task's skill, which a target's library
    /// never holds.
    fn check_sources_distinct(&self) -> Result<()> {
        if self.library_files.is_empty() {
            return Ok(()); // the tasks are distinct (checked above) and metres apart
        }
        let skills = self.skills()?;
        let task = |t: usize| skills.get(t - 1).map(|s| &s.descriptor);
        let mut sources: Vec<(String, Option<&str>, &HostDescriptor)> = Vec::new();
        for &t in &self.library {
            if let Some(d) = task(t) {
                sources.push((format!("task {t}"), None, d));
            }
        }
        for f in &self.library_files {
            let label = format!("skill file {}", f.path);
            if self.target_path.is_none()
                && let Some(own) = task(self.target)
            {
                let d = library::rms_distance(own, &f.skill.descriptor);
                ensure!(
                    d >= library::DUPLICATE_RMS_M,
                    "--library: {label} is the target task {}'s own skill (its descriptor is \
                     {d:.4} m from the task's, root mean square per point): a target is never in \
                     its own source library",
                    self.target
                );
            }
            for (other, checksum, descriptor) in &sources {
                ensure!(
                    *checksum != Some(f.checksum.as_str()),
                    "--library gives one skill twice: {label} and {other} have the same checksum"
                );
                let d = library::rms_distance(descriptor, &f.skill.descriptor);
                ensure!(
                    d >= library::DUPLICATE_RMS_M,
                    "--library gives one skill twice: {label} and {other} have descriptors \
                     {d:.4} m apart (root mean square per point), less than {} m",
                    library::DUPLICATE_RMS_M
                );
            }
            sources.push((label, Some(f.checksum.as_str()), &f.skill.descriptor));
        }
        Ok(())
    }

    /// The target descriptor `T*`: the path of [`Setup::target_path`], or the descriptor of the
    /// target task's library skill.
    ///
    /// # Errors
    /// When the target task has no library skill.
    pub fn target_descriptor(&self, skills: &[HostSkill]) -> Result<HostDescriptor> {
        match &self.target_path {
            Some(p) => Ok(p.descriptor),
            None => self
                .target
                .checked_sub(1)
                .and_then(|i| skills.get(i))
                .map(|s| s.descriptor)
                .with_context(|| format!("task {} has no library skill", self.target)),
        }
    }

    /// The target in words: `A-3`, or `A path FILE`.
    pub fn target_label(&self) -> String {
        match &self.target_path {
            Some(p) => format!("{} path {}", self.dataset, p.path),
            None => format!("{}-{}", self.dataset, self.target),
        }
    }

    /// The core estimator of the library skills.
    ///
    /// # Errors
    /// When the estimator is not a fitting kind or its hyperparameters are out of range.
    pub fn library_estimator(&self) -> Result<reprise_core::CovarianceEstimator<f64>> {
        self.estimator
            .validate()
            .context("the library's estimator")?;
        self.estimator.fitting().with_context(|| {
            format!(
                "the library's estimator must fit demonstrations, not {}",
                self.estimator.kind()
            )
        })
    }

    /// The library skills of the setup's dataset, fitted with its estimator.
    ///
    /// # Errors
    /// As [`Setup::library_estimator`] and [`dataset::library_ref_with`].
    pub fn skills(&self) -> Result<&'static [HostSkill]> {
        dataset::library_ref_with(self.dataset, &self.library_estimator()?)
    }

    /// The fingerprint stored in checkpoints: the setup as JSON, the program version and the
    /// reward constants, so that a checkpoint of other arguments, another release or calibration
    /// is not resumed. The version is the crate's, not the build's: a program changed under the
    /// same version whose start differs is caught by [`crate::learn::Learner::open`] (the
    /// checkpoint's initial distribution must be this run's, bit for bit); one that changed only
    /// the bits of some rollouts (a change of the contact solver's pair order can do that) is not.
    pub fn fingerprint(&self) -> String {
        let r = Reward::for_dataset(self.dataset);
        format!(
            "{} v{} a={} b={}",
            serde_json::to_string(self).unwrap_or_default(),
            env!("CARGO_PKG_VERSION"),
            r.a,
            r.b
        )
    }

    /// The learner's configuration.
    pub fn config(&self) -> Config {
        Config {
            iterations: self.iterations,
            samples: self.samples,
            epsilon: self.epsilon,
            floor: REPS_FLOOR,
            seed: self.seed,
            stop: self.stop,
            learner: self.learner,
        }
    }
}

/// The simulated objective: cost of the rollout of each weight vector against the target descriptor.
pub struct SimObjective {
    scene: Scene,
    reward: Reward,
    target: HostDescriptor,
}

impl SimObjective {
    /// The objective of learning `target` on `dataset`.
    pub fn new(dataset: Dataset, target: HostDescriptor) -> Self {
        Self {
            scene: Scene::new(dataset),
            reward: Reward::for_dataset(dataset),
            target,
        }
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }
}

impl Objective<WEIGHTS> for SimObjective {
    fn evaluate(&self, ws: &[HostWeights]) -> Vec<Outcome> {
        self.scene
            .rollout_batch(ws)
            .iter()
            .map(|r| Outcome {
                cost: self.reward.cost(&self.target, r),
                failed: r.failed,
            })
            .collect()
    }
}

/// The source library of a setup (in the order of `setup.library`) as a core library.
///
/// # Errors
/// When the dataset's library cannot be built.
pub fn source_library(setup: &Setup, skills: &[HostSkill]) -> Result<HostLibrary> {
    let mut lib = HostLibrary::new();
    for &t in &setup.library {
        let skill = skills
            .get(t - 1)
            .with_context(|| format!("task {t} has no library skill"))?;
        lib.push(skill.clone())
            .map_err(|e| anyhow::anyhow!("source library: {e}"))?;
    }
    for f in &setup.library_files {
        lib.push(f.skill.clone())
            .map_err(|e| anyhow::anyhow!("source library ({}): {e}", f.path))?;
    }
    Ok(lib)
}

/// The initial search distribution and the selected source tasks (task ids, nearest first).
///
/// # Errors
/// Transfer errors (k too large, covariance not positive definite), naming the setup.
pub fn initial(
    setup: &Setup,
    skills: &[HostSkill],
) -> Result<(TransferInit<f64, WEIGHTS>, Vec<usize>)> {
    setup.validate()?;
    let lib = source_library(setup, skills)?;
    let target = &setup.target_descriptor(skills)?;
    let basis = crate::sim::rollout::basis();
    let ctx = || format!("initialising {} for {}", setup.init, setup.target_label());
    match setup.init {
        Init::Baseline => {
            let mu_r = random_parameters(&lib, setup.seed, setup.baseline_spread)
                .map_err(|e| anyhow::anyhow!("{e}"))
                .with_context(ctx)?;
            let init = transfer::baseline(&lib, &basis, &mu_r, setup.scale)
                .map_err(|e| anyhow::anyhow!("{e}"))
                .with_context(ctx)?;
            Ok((init, (0..lib.len()).map(|i| source_id(setup, i)).collect()))
        }
        Init::Partial | Init::Full => {
            let picked = transfer::knn(&lib, target, setup.k)
                .map_err(|e| anyhow::anyhow!("{e}"))
                .with_context(ctx)?;
            let init = if setup.init == Init::Partial {
                transfer::partial(&lib, &picked, setup.scale)
            } else {
                transfer::full(&lib, &picked, setup.scale, setup.combine.into())
            }
            .map_err(|e| anyhow::anyhow!("{e}"))
            .with_context(ctx)?;
            Ok((init, picked.iter().map(|&i| source_id(setup, i)).collect()))
        }
    }
}

/// The baseline's random parameters `mu_r ~ N(mu_N, spread^2 I)`, `mu_N` the mean of every
/// skill of `lib`, drawn from the run's own PRNG stream `(seed, u64::MAX)`; the runs use
/// `spread =` [`Setup::baseline_spread`].
///
/// # Errors
/// [`TransferError::BadK`] if the library is empty.
pub fn random_parameters(
    lib: &HostLibrary,
    seed: u64,
    spread: f64,
) -> std::result::Result<HostWeights, TransferError> {
    let all: Vec<usize> = (0..lib.len()).collect();
    let (mu_n, _) = transfer::combine(lib, &all, transfer::Combine::Average)?;
    let mut rng = Rng::with_stream(seed, u64::MAX);
    Ok(HostWeights::from_fn(|i, _| {
        mu_n[i] + spread * rng.gaussian()
    }))
}

/// The id of source-library slot `i`: a task id, or [`FIRST_FILE_ID`] + n for the n-th file.
fn source_id(setup: &Setup, i: usize) -> usize {
    setup
        .library
        .get(i)
        .copied()
        .unwrap_or(FIRST_FILE_ID + i - setup.library.len())
}

/// A finished (or resumed and finished) run.
pub struct RunResult {
    /// The REPS state after the last iteration.
    pub state: State,
    /// Source tasks used (nearest first; the whole library for the baseline).
    pub selected: Vec<usize>,
}

impl RunResult {
    /// Reward of the initial search mean (the paper's "start").
    pub fn start_reward(&self) -> f64 {
        self.state
            .records
            .first()
            .map_or(f64::NAN, |r| r.reward_of_mean)
    }

    /// Reward of the final search mean.
    pub fn final_reward(&self) -> f64 {
        self.state.final_reward.unwrap_or(f64::NAN)
    }

    /// Iterations until the reward of the mean closed 95 % of its improvement.
    pub fn iterations_to_95(&self) -> Option<usize> {
        episodic::iterations_to_95(&self.state.records, self.final_reward())
    }
}

/// Run a setup into `dir` — checkpoints, then `curve.csv`, `skill.json`, `curve.svg` and
/// `workspace.svg` — reporting progress, holding the folder's lock ([`OutputLock`]) throughout.
/// `resuming(n)` is called first when `dir` holds a checkpoint of this setup after `n` iterations.
/// What `reprise learn`, `reprise demo` and `reprise lifelong` do per run.
///
/// # Errors
/// As [`run`], [`write_outputs`] and the figures; a folder another process holds.
pub fn run_into(
    setup: &Setup,
    dir: &Path,
    resuming: impl FnOnce(usize),
    progress: impl FnMut(&State),
) -> Result<RunResult> {
    // what can refuse without a rollout (the setup, the transfer) refuses before the folder exists
    let skills = setup.skills()?;
    let start = initial(setup, skills)?;
    check_run_dir(dir)?;
    prepare_dir(dir)?;
    let _lock = OutputLock::acquire(dir, &format!("reprise learn {}", setup.target_label()))?;
    if let Some(n) = resume_point(setup, dir) {
        resuming(n);
    }
    let result = run_from(setup, skills, start, Some(dir), progress)?;
    // the final mean's rollout serves the skill's descriptor and the figures
    let scene = Scene::new(setup.dataset);
    let last = scene.rollout(&result.state.mean()?);
    write_outputs(dir, setup, &result, &last)?;
    let title = format!(
        "{} {} (sources {:?})",
        setup.target_label(),
        setup.init,
        result.selected
    );
    let target = setup.target_descriptor(dataset::library_ref(setup.dataset)?)?;
    figure::run_figures(dir, &title, &target, &result.state, &scene, &last)?;
    Ok(result)
}

/// The iterations a run of `setup` in `dir` would resume after: `Some(n)` when `dir` holds a
/// checkpoint of this setup with `n >= 1` finished iterations.
pub fn resume_point(setup: &Setup, dir: &Path) -> Option<usize> {
    let path = dir.join("checkpoint.json");
    if !path.exists() {
        return None;
    }
    let state = State::load(&path).ok()?;
    (state.fingerprint == setup.fingerprint() && !state.records.is_empty())
        .then_some(state.records.len())
}

/// Run a setup, checkpointing into `dir/checkpoint.json` when `dir` is given.
///
/// # Errors
/// Invalid setup, transfer, REPS or checkpoint errors.
pub fn run(setup: &Setup, dir: Option<&Path>, progress: impl FnMut(&State)) -> Result<RunResult> {
    let skills = setup.skills()?;
    run_from(setup, skills, initial(setup, skills)?, dir, progress)
}

/// [`run`] from the start [`initial`] gave for `setup` and its library `skills`.
fn run_from(
    setup: &Setup,
    skills: &[HostSkill],
    (init, selected): (TransferInit<f64, WEIGHTS>, Vec<usize>),
    dir: Option<&Path>,
    progress: impl FnMut(&State),
) -> Result<RunResult> {
    let objective = SimObjective::new(setup.dataset, setup.target_descriptor(skills)?);
    let ck = dir.map(|d| d.join("checkpoint.json"));
    let state = episodic::run(
        &objective,
        &init,
        &setup.config(),
        &setup.fingerprint(),
        ck.as_deref(),
        progress,
    )?;
    Ok(RunResult { state, selected })
}

/// What a run writes into its folder ([`run_into`]). With the program's own hidden files
/// (`.reprise-*`: the lock's holder, the temporary files of atomic writes that a kill can leave),
/// they are all that a run's folder may hold.
pub const RUN_FILES: [&str; 5] = [
    "checkpoint.json",
    "curve.csv",
    "skill.json",
    "curve.svg",
    "workspace.svg",
];

/// `dir`, when it exists, holds only a run's own files ([`RUN_FILES`]): a run would overwrite
/// another's outputs, or turn a library folder into one that no longer lists.
///
/// # Errors
/// Naming the folder and the first entry that is not a run's.
pub fn check_run_dir(dir: &Path) -> Result<()> {
    let foreign = crate::io::foreign_entry(dir, |name, kind| {
        kind.is_some_and(|t| t.is_file())
            && (RUN_FILES.contains(&name) || name.starts_with(".reprise-"))
    })?;
    if let Some(name) = foreign {
        let kind = std::fs::symlink_metadata(dir.join(&name))
            .map(|m| m.file_type())
            .ok()
            .filter(|t| !t.is_file());
        if let Some(kind) = kind
            && (RUN_FILES.contains(&name.as_str()) || name.starts_with(".reprise-"))
        {
            bail!(
                "output folder {} holds {name}, which is {}, not a regular file: a learning run \
                 writes its {name} as a regular file; remove it or give another folder",
                dir.display(),
                crate::io::atomic::kind_of(kind)
            );
        }
        bail!(
            "output folder {} holds {name}, which a learning run does not write (it writes {}): \
             give a new or empty folder, or the folder of the same run to resume it",
            dir.display(),
            RUN_FILES.join(", ")
        );
    }
    Ok(())
}

/// Make sure `dir` exists and is writable before any work starts.
///
/// # Errors
/// Naming the folder when it cannot be created or written.
pub fn prepare_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output folder {}", dir.display()))?;
    let probe = dir.join(".reprise-write-test");
    std::fs::write(&probe, b"")
        .with_context(|| format!("output folder {} is not writable", dir.display()))?;
    std::fs::remove_file(&probe)
        .with_context(|| format!("output folder {} is not writable", dir.display()))?;
    if !dir.is_dir() {
        bail!("{} is not a folder", dir.display());
    }
    Ok(())
}

/// Write `curve.csv` and the learned skill `skill.json` (mean and covariance of the final search
/// distribution; descriptor: the object trajectory of the final mean, from its rollout `last`).
///
/// # Errors
/// When a file cannot be written or the learned distribution is not a valid ProMP.
pub fn write_outputs(
    dir: &Path,
    setup: &Setup,
    result: &RunResult,
    last: &crate::sim::rollout::Rollout,
) -> Result<HostSkill> {
    crate::io::atomic::write(
        &dir.join("curve.csv"),
        episodic::curve_csv(&result.state.records).as_bytes(),
    )?;
    let mean = result.state.mean()?;
    let cov = result.state.cov()?;
    let promp = reprise_core::ProMp::new(crate::sim::rollout::basis(), mean, cov, 0.0)
        .map_err(|e| anyhow::anyhow!("learned distribution: {e}"))?;
    let skill = HostSkill {
        promp,
        descriptor: last.descriptor(),
    };
    learned_file(setup, result, &skill)?.save(&dir.join("skill.json"))?;
    Ok(skill)
}

/// The skill file of a skill learned by `setup`: named after it, in its dataset, with its
/// provenance (target, initialisation, sources, iterations, samples, seed, final reward).
///
/// # Errors
/// When a source's file cannot be made (a built-in task that does not exist).
pub fn learned_file(setup: &Setup, result: &RunResult, skill: &HostSkill) -> Result<SkillFile> {
    let (target, short) = match &setup.target_path {
        Some(p) => {
            let stem = Path::new(&p.path)
                .file_stem()
                .map_or_else(|| p.path.clone(), |s| s.to_string_lossy().into_owned());
            (
                format!("path {} ({})", p.path, p.checksum),
                format!("{}-{stem}", setup.dataset),
            )
        }
        None => (format!("task {}", setup.target), setup.target_label()),
    };
    let name = format!(
        "learned {short} {} k={} seed={}",
        setup.init, setup.k, setup.seed
    );
    let provenance = Provenance::Learned {
        target,
        init: setup.init.to_string(),
        k: setup.k,
        sources: sources(setup, &result.selected)?,
        // the iterations run: with a stop rule perhaps fewer than asked, and a run of that many
        // without the rule is the same run
        iterations: result.state.records.len(),
        samples: setup.samples,
        learner: setup.learner,
        epsilon: setup.epsilon,
        scale: setup.scale,
        seed: setup.seed,
        final_reward: result.final_reward(),
    };
    Ok(SkillFile::from_skill(&name, skill, Estimator::Reps)
        .in_dataset(&setup.dataset.to_string())
        .with_provenance(provenance))
}

/// The source skills of `selected` ids (task ids, or [`FIRST_FILE_ID`] + n for the n-th file) as
/// names and checksums.
///
/// # Errors
/// When a built-in task's skill file cannot be made, or an id names no source.
pub fn sources(setup: &Setup, selected: &[usize]) -> Result<Vec<Source>> {
    selected
        .iter()
        .map(|&id| {
            if id < FIRST_FILE_ID {
                Ok(dataset::skill_file(setup.dataset, id)?.source())
            } else {
                let f = setup
                    .library_files
                    .get(id - FIRST_FILE_ID)
                    .with_context(|| format!("source {id} is not in the library"))?;
                Ok(Source {
                    name: f.name.clone(),
                    checksum: f.checksum.clone(),
                })
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every rule prints as it parses; a blend above 100 %, without its number or in another
    /// spelling is refused with the expected forms named.
    #[test]
    fn combination_rules_parse_what_they_print() {
        let mut rules = vec![CombineRule::Mixture, CombineRule::Average];
        rules.extend((0..=100).map(CombineRule::Blend));
        for r in rules {
            assert_eq!(r.to_string().parse::<CombineRule>().unwrap(), r);
        }
        assert_eq!(
            "blend10".parse::<CombineRule>().unwrap(),
            CombineRule::Blend(10)
        );
        for bad in [
            "blend101", "blend256", "blend", "blend-1", "Mixture", "blend 10", "",
        ] {
            let e = bad.parse::<CombineRule>().unwrap_err().to_string();
            assert!(
                e.contains(&format!("{bad:?}")) && e.contains("0-100"),
                "{bad}: {e}"
            );
        }
    }

    /// Partial and full transfer's scales switch at `MANY_SKILLS`, and full transfer's from one
    /// skill is its own; the baseline's does not depend on `k`.
    #[test]
    fn transfer_from_many_skills_has_its_own_scale() {
        for d in Dataset::ALL {
            let x = Defaults::for_dataset(d);
            assert_ne!(x.scale_partial, x.scale_partial_many, "{d}");
            assert_ne!(x.scale_full, x.scale_full_many, "{d}");
            for k in 1..MANY_SKILLS {
                assert_eq!(x.scale(Init::Partial, k), x.scale_partial);
            }
            assert_eq!(x.scale(Init::Full, 1), x.scale_full_one);
            for k in 2..MANY_SKILLS {
                assert_eq!(x.scale(Init::Full, k), x.scale_full);
            }
            for k in [MANY_SKILLS, 9, LIBRARY_CAPACITY] {
                assert_eq!(x.scale(Init::Partial, k), x.scale_partial_many);
                assert_eq!(x.scale(Init::Full, k), x.scale_full_many);
            }
            for k in [1, 2, 9] {
                assert_eq!(x.scale(Init::Baseline, k), x.scale_baseline);
            }
        }
    }

    /// The dataset's rule applies only where rules differ: full transfer from two or more skills.
    #[test]
    fn the_dataset_rule_applies_to_full_transfer_from_several_skills() {
        let b = Defaults::for_dataset(Dataset::B);
        assert_ne!(b.combine, CombineRule::Mixture);
        assert_eq!(b.combine_for(Init::Full, 2), b.combine);
        assert_eq!(b.combine_for(Init::Full, 9), b.combine);
        assert_eq!(b.combine_for(Init::Full, 1), CombineRule::Mixture);
        assert_eq!(b.combine_for(Init::Partial, 2), CombineRule::Mixture);
        assert_eq!(b.combine_for(Init::Baseline, 9), CombineRule::Mixture);
        let a = Defaults::for_dataset(Dataset::A);
        assert_eq!(a.combine_for(Init::Full, 2), a.combine);
    }

    /// The baseline's `mu_r`: exactly `mu_N` at spread 0, the same draw for the same seed, the
    /// noise scaled by the spread, another draw for another seed; an empty library is refused.
    #[test]
    fn random_parameters_scale_one_draw_around_the_library_mean() {
        let mut lib = HostLibrary::new();
        for sk in dataset::library_ref(Dataset::B).unwrap() {
            lib.push(sk.clone()).unwrap();
        }
        let all: Vec<usize> = (0..lib.len()).collect();
        let (mu_n, _) = transfer::combine(&lib, &all, transfer::Combine::Average).unwrap();
        assert_eq!(random_parameters(&lib, 3, 0.0).unwrap(), mu_n);
        let one = random_parameters(&lib, 3, 1.0).unwrap() - mu_n;
        let two = random_parameters(&lib, 3, 2.0).unwrap() - mu_n;
        assert!(
            one.norm() > 0.1,
            "a unit draw in 18 dimensions is far from zero"
        );
        assert!((two - one * 2.0).norm() < 1e-12 * two.norm());
        assert_ne!(random_parameters(&lib, 4, 1.0).unwrap() - mu_n, one);
        assert!(random_parameters(&HostLibrary::new(), 3, 1.0).is_err());
    }
}
