//! A plan's cells: one learning run each (target, source set, initialisation, repeat), their ids
//! and fingerprints, and the shards (`--shard i/n`) that own them.
//!
//! **May use:** [`super::plan`], [`crate::eval::experiment`] (a cell's setup),
//! [`crate::io::skill_file`] (the covariance estimator).

use super::label::{Label, Library};
use super::plan::{Plan, Preset};
use crate::HostSkill;
use crate::eval::experiment::{self, CombineRule, Defaults, Init, Setup, Target};
use crate::io::fnv1a64;
use crate::io::skill_file::Estimator;
use crate::sim::dataset::{self, Dataset};
use anyhow::{Context, Result, ensure};
use std::fmt::Write as _;

/// One learning run of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Stable identity, also the folder name: `A-t03-full-s1.2-r0`.
    pub id: String,
    /// The target task (the setup's target).
    pub target: usize,
    /// The run.
    pub setup: Setup,
    /// Summary labels this cell contributes to, e.g. `large k=2 full`, `small N=2 k=2 full`.
    pub labels: Vec<Label>,
    /// The repeat, 0-based.
    pub repeat: usize,
}

pub(super) fn join(ids: &[usize]) -> String {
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
            target_cells(plan, &d, skills, dataset, target, &mut out)?;
        }
    }
    for c in &out {
        c.setup
            .validate()
            .with_context(|| format!("sweep cell {}", c.id))?;
    }
    Ok(out)
}

/// What the cells of one target share: the plan, the dataset's defaults, the setup every cell
/// starts from (for the target task), and the size of the large library (the other nine skills).
struct TargetCells<'a> {
    plan: &'a Plan,
    d: &'a Defaults,
    target: usize,
    probe: Setup,
    others: usize,
}

/// The cells of one target of a dataset, appended to `out` in the plan's order: per repeat and
/// source set, its transfer runs and its baseline.
fn target_cells(
    plan: &Plan,
    d: &Defaults,
    skills: &[HostSkill],
    dataset: Dataset,
    target: usize,
    out: &mut Vec<Cell>,
) -> Result<()> {
    let others: Vec<usize> = (1..=skills.len()).filter(|&t| t != target).collect();
    // k-NN choices from the large library (the descriptors do not depend on the estimator)
    let probe = Setup {
        library: others.clone(),
        iterations: plan.iterations,
        samples: plan.samples,
        seed: 0,
        stop: plan.stop,
        learner: plan.learner,
        ..Setup::defaults(dataset, Target::Task(target), Init::Partial, 1)
    };
    let nearest = |k: usize| -> Result<Vec<usize>> {
        let (_, sel) = experiment::initial(&Setup { k, ..probe.clone() }, skills)?;
        // a cell's sources are tasks
        let mut tasks: Vec<usize> = sel
            .iter()
            .filter_map(|id| match id {
                experiment::SourceId::Task(t) => Some(*t),
                experiment::SourceId::File(_) => None,
            })
            .collect();
        tasks.sort_unstable();
        Ok(tasks)
    };
    let sets = source_sets(plan.preset, &nearest(1)?, &nearest(2)?, &others);
    let (inits, variants) = transfer_variants(plan.preset);
    let t = TargetCells {
        plan,
        d,
        target,
        probe,
        others: others.len(),
    };
    for repeat in 0..plan.repeats {
        for (set, libraries) in &sets {
            for &init in inits {
                for &variant in &variants {
                    out.push(t.transfer(set, libraries, init, variant, repeat));
                }
            }
            out.extend(t.baseline(set, repeat));
        }
    }
    Ok(())
}

/// A preset's source sets of one target: (sorted task ids, the libraries whose labels its transfer
/// runs carry), given the k-NN choices of one and two skills and the large library `others`.
fn source_sets(
    preset: Preset,
    knn1: &[usize],
    knn2: &[usize],
    others: &[usize],
) -> Vec<(Vec<usize>, Vec<Library>)> {
    let mut sets: Vec<(Vec<usize>, Vec<Library>)> = Vec::new();
    match preset {
        Preset::Quick | Preset::Large => {
            sets.push((knn1.to_vec(), vec![Library::Large]));
            sets.push((knn2.to_vec(), vec![Library::Large]));
            sets.push((others.to_vec(), vec![Library::Large]));
        }
        Preset::Small | Preset::Paper => {
            for &a in others {
                let mut l = vec![Library::Small(1)];
                if knn1 == [a] {
                    l.push(Library::Large);
                }
                sets.push((vec![a], l));
            }
            for (i, &a) in others.iter().enumerate() {
                for &b in &others[i + 1..] {
                    let mut l = vec![Library::Small(2)];
                    if knn2 == [a, b] {
                        l.push(Library::Large);
                    }
                    sets.push((vec![a, b], l));
                }
            }
            sets.push((others.to_vec(), vec![Library::Large]));
        }
        Preset::Ablation => sets.push((knn2.to_vec(), vec![Library::Large])),
    }
    sets
}

/// A preset's initialisations and (estimator, rule) variants of a transfer run: the ablation names
/// its rules; the other presets use the dataset's rule where a run has one (`None`:
/// `Defaults::combine_for`).
fn transfer_variants(preset: Preset) -> (&'static [Init], Vec<(Estimator, Option<CombineRule>)>) {
    match preset {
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
    }
}

impl TargetCells<'_> {
    /// The transfer run of a source set with one initialisation and variant.
    fn transfer(
        &self,
        set: &[usize],
        libraries: &[Library],
        init: Init,
        (estimator, rule): (Estimator, Option<CombineRule>),
        repeat: usize,
    ) -> Cell {
        let (plan, d, probe) = (self.plan, self.d, &self.probe);
        let (dataset, target) = (probe.dataset, self.target);
        let combine = rule.unwrap_or_else(|| d.combine_for(init, set.len()));
        let id = format!(
            "{dataset}-t{target:02}-{init}-s{}{}-r{repeat}",
            join(set),
            variant_suffix(&estimator, combine)
        );
        let setup = Setup {
            init,
            k: set.len(),
            library: set.to_vec(),
            scale: d.scale(init, set.len()),
            seed: fnv1a64(id.as_bytes()),
            estimator,
            combine,
            ..probe.clone()
        };
        let mut labels: Vec<Label> = libraries
            .iter()
            .map(|&l| {
                let label = Label::transfer(l, set.len(), init);
                match plan.preset {
                    Preset::Ablation => label.with_variant(estimator_tag(&estimator), combine),
                    _ => label,
                }
            })
            .collect();
        if plan.preset.all_source_sets() {
            // Figure 4: every source set of this size, whatever the library
            labels.push(Label::transfer(Library::All, set.len(), init));
        }
        Cell {
            id,
            target,
            setup,
            labels,
            repeat,
        }
    }

    /// The baseline of a source set, where the preset has one (large library: only on all nine).
    fn baseline(&self, set: &[usize], repeat: usize) -> Option<Cell> {
        let (plan, d, probe) = (self.plan, self.d, &self.probe);
        let (dataset, target) = (probe.dataset, self.target);
        let is_large = set.len() == self.others;
        if !(plan.preset.all_source_sets() || (is_large && plan.preset != Preset::Ablation)) {
            return None;
        }
        let id = format!("{dataset}-t{target:02}-baseline-s{}-r{repeat}", join(set));
        let setup = Setup {
            init: Init::Baseline,
            k: set.len(),
            library: set.to_vec(),
            scale: d.scale(Init::Baseline, set.len()),
            seed: fnv1a64(id.as_bytes()),
            baseline_spread: plan.baseline_spread,
            ..probe.clone()
        };
        let mut labels = if is_large {
            vec![Label::LARGE_BASELINE]
        } else {
            vec![Label::baseline(Library::Small(set.len()))]
        };
        if plan.preset.all_source_sets() {
            labels.push(Label::baseline(Library::All));
        }
        Some(Cell {
            id,
            target,
            setup,
            labels,
            repeat,
        })
    }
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
