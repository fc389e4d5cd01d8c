//! A run's set-up ([`Setup`]): dataset, target (a task or a path), the source library (built-in
//! skills and files, [`LibraryFile`]), the initialisation and the learner's settings, checked.
//!
//! **May use:** [`super::defaults`], [`crate::sim`], [`crate::io`], [`crate::learn`].

use super::defaults::{
    BASELINE_RANDOM_STD, CombineRule, Defaults, ITERATIONS, Init, REPS_FLOOR, SAMPLES,
    check_baseline_spread, check_run_size, check_scale, is_protocol_spread,
};
use crate::io::library::{self, Duplicate};
use crate::io::skill_file::Estimator;
use crate::learn::episodic::Config;
use crate::learn::{Algorithm, StopRule};
use crate::sim::dataset::{self, Dataset};
use crate::sim::plausible;
use crate::sim::reward::Reward;
use crate::{HostDescriptor, HostSkill, LIBRARY_CAPACITY};
use anyhow::{Context, Result, bail, ensure};
use serde::Serialize;
use std::path::Path;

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
    /// Its id in the library folder it was read from (`reprise library list`'s id), if any.
    #[serde(skip)]
    pub library_id: Option<usize>,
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
            library_id: None,
            skill: admitted.skill,
        }
    }

    /// The same source, as skill `id` of a library folder.
    #[must_use]
    pub fn in_library(self, id: usize) -> Self {
        Self {
            library_id: Some(id),
            ..self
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

/// One skill of a run's source library: a task's library skill or one of the skill files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum SourceId {
    /// The library skill of this task of the run's dataset, 1..=10 ([`Setup::library`]).
    Task(usize),
    /// The n-th skill file of [`Setup::library_files`], 1-based, in the order `--library` gave
    /// them (a library folder's in the order of its ids).
    File(usize),
}

/// What a run learns: a task of its dataset, or an object path given instead.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// Task 1..=10 of the dataset; `T*` is the descriptor of its library skill, which is never a
    /// source of the run.
    Task(usize),
    /// An object path read from a file (`reprise learn --target-path`); every task may be a source.
    Path(Box<TargetPath>),
}

impl Target {
    /// The task, when the target is one.
    pub fn task(&self) -> Option<usize> {
        match self {
            Self::Task(t) => Some(*t),
            Self::Path(_) => None,
        }
    }
}

fn display<S: serde::Serializer>(d: &Dataset, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(d)
}

/// Everything that defines one learning run. Its JSON (part of [`Setup::fingerprint`]) keeps the
/// form it has always had: a task target is `"target": N`, a path target `"target": 0` and
/// `"target_path"`.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    /// Dataset.
    pub dataset: Dataset,
    /// The target: a task or an object path.
    pub target: Target,
    /// Initialisation.
    pub init: Init,
    /// Source skills chosen by k-NN (ignored by the baseline).
    pub k: usize,
    /// The source library: task ids, never containing the target.
    pub library: Vec<usize>,
    /// Further source skills from skill files ([`SourceId::File`] 1, 2, …).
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
    pub stop: Option<StopRule>,
    /// The baseline's `sigma_r` (rad): `mu_r ~ N(mu_N, sigma_r^2 I)`. The paper gives no value;
    /// the protocol's is [`BASELINE_RANDOM_STD`](super::BASELINE_RANDOM_STD), which leaves the fingerprint as it was; others
    /// are for the sensitivity study, and only for the baseline.
    pub baseline_spread: f64,
    /// The update after each iteration: REPS (the paper's; leaves the fingerprint as it was) or
    /// CMA-ES ([`Algorithm`]).
    pub learner: Algorithm,
}

/// A setup as its JSON has it, in checkpoints' fingerprints and in the sweep's packs: the fields
/// in this order, a task target as `"target": N`, a path target as `"target": 0` and
/// `"target_path"`, and the optional parts left out at their defaults. Earlier runs resume and
/// committed packs rebuild because this form does not change.
#[derive(Serialize)]
struct SetupJson<'a> {
    #[serde(serialize_with = "display")]
    dataset: Dataset,
    target: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    target_path: Option<&'a TargetPath>,
    init: Init,
    k: usize,
    library: &'a [usize],
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    library_files: &'a [LibraryFile],
    iterations: usize,
    samples: usize,
    epsilon: f64,
    scale: f64,
    seed: u64,
    estimator: Estimator,
    combine: CombineRule,
    #[serde(skip_serializing_if = "Option::is_none")]
    stop: Option<StopRule>,
    #[serde(skip_serializing_if = "is_protocol_spread")]
    baseline_spread: f64,
    #[serde(skip_serializing_if = "Algorithm::is_reps")]
    learner: Algorithm,
}

impl Serialize for Setup {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let (target, target_path) = match &self.target {
            Target::Task(t) => (*t, None),
            Target::Path(p) => (0, Some(&**p)),
        };
        SetupJson {
            dataset: self.dataset,
            target,
            target_path,
            init: self.init,
            k: self.k,
            library: &self.library,
            library_files: &self.library_files,
            iterations: self.iterations,
            samples: self.samples,
            epsilon: self.epsilon,
            scale: self.scale,
            seed: self.seed,
            estimator: self.estimator,
            combine: self.combine,
            stop: self.stop,
            baseline_spread: self.baseline_spread,
            learner: self.learner,
        }
        .serialize(s)
    }
}

/// The estimator of the library skills of the experiments ([`dataset::LIBRARY_ESTIMATOR`]).
pub fn library_estimator() -> Estimator {
    Estimator::from(dataset::LIBRARY_ESTIMATOR)
}

impl Setup {
    /// The protocol's run of `init` from `k` sources for `target` on `dataset`, with every default
    /// resolved here, once, for every command: the dataset's [`Defaults`] (the KL bound, the scale
    /// `s` of `init` from `k` skills, the combination rule), [`ITERATIONS`] x [`SAMPLES`], seed 1,
    /// the library's estimator, no stop rule, the protocol's `sigma_r` and REPS. The library is
    /// empty: a command sets it, and what it overrides, with `Setup { library, ..defaults }`.
    pub fn defaults(dataset: Dataset, target: Target, init: Init, k: usize) -> Self {
        let d = Defaults::for_dataset(dataset);
        Self {
            dataset,
            target,
            init,
            k,
            library: Vec::new(),
            library_files: Vec::new(),
            iterations: ITERATIONS,
            samples: SAMPLES,
            epsilon: d.epsilon,
            scale: d.scale(init, k),
            seed: 1,
            estimator: library_estimator(),
            combine: d.combine_for(init, k),
            stop: None,
            baseline_spread: BASELINE_RANDOM_STD,
            learner: Algorithm::Reps,
        }
    }

    /// Check the setup against the dataset; every error names the argument.
    ///
    /// # Errors
    /// Target outside 1-10, a library containing the target or unknown tasks, k out of range.
    pub fn validate(&self) -> Result<()> {
        self.library_estimator()?;
        let n = dataset::tasks(self.dataset).len();
        if let Target::Task(t) = &self.target {
            let t = *t;
            ensure!((1..=n).contains(&t), "--target {t} is outside 1-{n}");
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
                self.target != Target::Task(t),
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
            if let Target::Task(target) = &self.target
                && let Some(own) = task(*target)
                && let Some(Duplicate::CloseDescriptors(d)) =
                    library::duplicate((None, own), (None, &f.skill.descriptor))
            {
                bail!(
                    "--library: {label} is the target task {target}'s own skill (its descriptor is \
                     {d:.4} m from the task's, root mean square per point): a target is never in \
                     its own source library"
                );
            }
            for (other, checksum, descriptor) in &sources {
                match library::duplicate(
                    (*checksum, descriptor),
                    (Some(&f.checksum), &f.skill.descriptor),
                ) {
                    Some(Duplicate::SameChecksum) => bail!(
                        "--library gives one skill twice: {label} and {other} have the same \
                         checksum"
                    ),
                    Some(Duplicate::CloseDescriptors(d)) => bail!(
                        "--library gives one skill twice: {label} and {other} have descriptors \
                         {d:.4} m apart (root mean square per point), less than {} m",
                        library::DUPLICATE_RMS_M
                    ),
                    None => {}
                }
            }
            sources.push((label, Some(f.checksum.as_str()), &f.skill.descriptor));
        }
        Ok(())
    }

    /// The target descriptor `T*`: the target's path, or the descriptor of the target task's
    /// library skill.
    ///
    /// # Errors
    /// When the target task has no library skill.
    pub fn target_descriptor(&self, skills: &[HostSkill]) -> Result<HostDescriptor> {
        match &self.target {
            Target::Path(p) => Ok(p.descriptor),
            Target::Task(t) => t
                .checked_sub(1)
                .and_then(|i| skills.get(i))
                .map(|s| s.descriptor)
                .with_context(|| format!("task {t} has no library skill")),
        }
    }

    /// The source `id` in words: `task 3`, `skill 2 of LIBRARY` (its id in `reprise library
    /// list`), or `PATH` for a skill file given alone.
    pub fn source_label(&self, id: SourceId) -> String {
        match id {
            SourceId::Task(t) => format!("task {t}"),
            SourceId::File(n) => match n.checked_sub(1).and_then(|i| self.library_files.get(i)) {
                Some(LibraryFile {
                    path,
                    library_id: Some(lib_id),
                    ..
                }) => {
                    let folder = Path::new(path)
                        .parent()
                        .map_or_else(String::new, |p| p.display().to_string());
                    format!("skill {lib_id} of {folder}")
                }
                Some(f) => f.path.clone(),
                None => format!("file {n} (not in the library)"),
            },
        }
    }

    /// The sources `ids` in words, as [`Setup::source_label`] gives each: `[task 3, task 7]`.
    pub fn sources_label(&self, ids: &[SourceId]) -> String {
        let words: Vec<String> = ids.iter().map(|&id| self.source_label(id)).collect();
        format!("[{}]", words.join(", "))
    }

    /// The target in words: `A-3`, or `A path FILE`.
    pub fn target_label(&self) -> String {
        match &self.target {
            Target::Path(p) => format!("{} path {}", self.dataset, p.path),
            Target::Task(t) => format!("{}-{t}", self.dataset),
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
