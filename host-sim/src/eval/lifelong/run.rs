//! The lifelong loop ([`run`]): per order, each task learned from the growing library and from
//! the baseline, the learned skill joined to the library folder, and the two runs compared at one
//! reward level.
//!
//! **May use:** [`super::plan`], [`super::summary`], [`super::outputs`], [`crate::eval::experiment`],
//! [`crate::eval::level`], [`crate::io::library`], [`crate::sim`].

use super::outputs::write_outputs;
use super::plan::{Order, Plan, write_plan};
use super::summary::{OrderSummary, TaskResult, summarise};
use crate::eval::experiment::{self, Init, LibraryFile, RunResult, Setup, Target};
use crate::eval::level;
use crate::io::fnv1a64;
use crate::io::library;
use crate::sim::dataset::{self, Dataset};
use crate::sim::plausible;
use anyhow::{Context, Result, bail, ensure};
use std::path::Path;

fn base_setup(plan: &Plan, dataset: Dataset, target: usize, init: Init) -> Setup {
    Setup {
        iterations: plan.iterations,
        samples: plan.samples,
        learner: plan.learner,
        ..Setup::defaults(dataset, Target::Task(target), init, plan.k)
    }
}

/// The first `size` skills of the library folder `dir` (the library as it stood when a task was
/// learned) as sources for `dataset`, with their library ids.
fn sources_of(dir: &Path, dataset: Dataset, size: usize) -> Result<(Vec<usize>, Vec<LibraryFile>)> {
    let mut ids = Vec::new();
    let mut files = Vec::new();
    for e in library::list(dir)?.into_iter().take(size) {
        let admitted = plausible::admit(e.file, &e.skill, Some(dataset))
            .with_context(|| format!("skill file {}", e.path.display()))?;
        let rel = e
            .path
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        ids.push(e.id);
        files.push(LibraryFile::admitted(&format!("library/{rel}"), admitted).in_library(e.id));
    }
    ensure!(
        ids.len() == size,
        "library {} holds {} skills, expected {size} at this point of the order",
        dir.display(),
        ids.len()
    );
    Ok((ids, files))
}

/// What became of a learned skill.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Joined {
    /// It joined the library (or was there already: a resumed measurement).
    Added,
    /// It was not added: the reason (it exceeds the robot profile, or duplicates a skill there).
    Refused(String),
}

/// Add a learned skill to the library `dir` of `dataset` if the pusher admits it
/// ([`plausible::admit`]: a skill beyond the robot profile is never a source) and the library
/// takes it; a skill with its checksum already there (a resumed measurement) counts as added.
fn join_library(
    dir: &Path,
    dataset: Dataset,
    file: crate::io::skill_file::SkillFile,
    skill: &crate::HostSkill,
) -> Result<Joined> {
    let entries = library::list(dir)?;
    if entries.iter().any(|e| e.file.checksum == file.checksum) {
        return Ok(Joined::Added);
    }
    let admitted = match plausible::admit(file, skill, Some(dataset)) {
        Ok(a) => a,
        Err(e) => return Ok(Joined::Refused(format!("{e:#}"))),
    };
    if let Err(e) = library::check_addition(&entries, &admitted.file, &admitted.skill) {
        return Ok(Joined::Refused(format!("{e:#}")));
    }
    library::add(dir, &admitted.file, &admitted.skill)?;
    Ok(Joined::Added)
}

/// Run a plan into `out` (which the caller has locked), reporting one line per finished run.
///
/// # Errors
/// A folder holding another plan, a failing run, or an unwritable file.
pub fn run(
    plan: &Plan,
    out: &Path,
    mut log: impl FnMut(&str),
    mut progress: impl FnMut(&str, usize, usize),
) -> Result<(Vec<TaskResult>, Vec<OrderSummary>)> {
    plan.validate()?;
    write_plan(out, plan)?;
    let init = plan.init()?;
    let mut results = Vec::new();
    for ds in &plan.datasets {
        let dataset: Dataset = ds.parse()?;
        let demo_rewards = demonstrated_rewards(dataset)?;
        for (o, order) in plan.orders.iter().enumerate() {
            let odir = out.join(ds).join(format!("order-{}", o + 1));
            let lib = odir.join("library");
            std::fs::create_dir_all(&lib)
                .with_context(|| format!("cannot create {}", lib.display()))?;
            for &t in &order.start {
                let f = dataset::skill_file(dataset, t)?;
                let skill = f.to_skill()?;
                if let Joined::Refused(why) = join_library(&lib, dataset, f, &skill)? {
                    bail!("the delivered skill of task {t} cannot start the library: {why}");
                }
            }
            let mut size = order.start.len();
            for (p, &task) in order.tasks.iter().enumerate() {
                // the lifelong run, from the library as it stands
                let (ids, files) = sources_of(&lib, dataset, size)?;
                let mut setup = base_setup(plan, dataset, task, init);
                setup.library_files = files;
                setup.seed = (100 * (o + 1) + task) as u64;
                let label = format!(
                    "{ds} order {} [{}/{}] task {task}",
                    o + 1,
                    p + 1,
                    order.tasks.len()
                );
                let run_dir = odir.join(format!("{:02}-t{task:02}", p + 1));
                let life = run_one(&setup, &run_dir, &label, &mut progress)?;
                let (file, skill) =
                    crate::io::skill_file::SkillFile::load(&run_dir.join("skill.json"))?;
                let joined = join_library(&lib, dataset, file, &skill)?;
                if joined == Joined::Added {
                    size += 1;
                }
                let baseline = baseline_run(plan, out, (ds, dataset), order, task, &mut progress)?;
                let r = compare(
                    ds,
                    (o + 1, p + 1, task),
                    &ids,
                    (&life, &baseline),
                    demo_rewards[task - 1],
                    plan.samples,
                    &joined,
                );
                log(&describe_task(&label, &r, &joined));
                results.push(r);
            }
        }
    }
    let summaries = summarise(&results);
    write_outputs(out, plan, &results, &summaries)?;
    Ok((results, summaries))
}

/// The baseline run of `task` in an order: from the order's delivered skills, its seed from the
/// start set and the task, in `out/DATASET/baseline/` (shared by the orders of one start set).
fn baseline_run(
    plan: &Plan,
    out: &Path,
    (ds, dataset): (&str, Dataset),
    order: &Order,
    task: usize,
    progress: &mut impl FnMut(&str, usize, usize),
) -> Result<RunResult> {
    let (_, start_files) = sources_of_start(dataset, &order.start)?;
    let mut base = base_setup(plan, dataset, task, Init::Baseline);
    base.k = order.start.len();
    base.library_files = start_files;
    base.seed =
        fnv1a64(format!("baseline {ds} start {} task {task}", order.start_label()).as_bytes())
            % 1_000_000;
    let base_dir = out
        .join(ds)
        .join("baseline")
        .join(format!("s{}", order.start_label()))
        .join(format!("t{task:02}"));
    let blabel = format!("{ds} baseline start {} task {task}", order.start_label());
    run_one(&base, &base_dir, &blabel, progress)
}

/// The log line of one task: its sources, the level, both runs, and whether the learned skill
/// joined the library.
fn describe_task(label: &str, r: &TaskResult, joined: &Joined) -> String {
    format!(
        "{label}: sources {:?} of {}; level {:.4}: lifelong {} rollouts (start {:.4}, \
         final {:.4}), baseline {} (start {:.4}, final {:.4}){}",
        r.sources,
        r.library,
        r.level,
        r.lifelong_rollouts,
        r.lifelong_start,
        r.lifelong_final,
        r.baseline_rollouts,
        r.baseline_start,
        r.baseline_final,
        match joined {
            Joined::Added => String::new(),
            Joined::Refused(why) => format!("; not added to the library: {why}"),
        }
    )
}

/// The delivered skills of `start` as sources (files, as the lifelong runs see them).
fn sources_of_start(dataset: Dataset, start: &[usize]) -> Result<(Vec<usize>, Vec<LibraryFile>)> {
    let mut files = Vec::new();
    for (i, &t) in start.iter().enumerate() {
        let f = dataset::skill_file(dataset, t)?;
        let skill = f.to_skill()?;
        let admitted = plausible::admit(f, &skill, Some(dataset))?;
        files.push(LibraryFile::admitted(
            &format!("library/{}", library::file_name(i + 1, &admitted.file.name)),
            admitted,
        ));
    }
    Ok(((1..=start.len()).collect(), files))
}

fn run_one(
    setup: &Setup,
    dir: &Path,
    label: &str,
    progress: &mut impl FnMut(&str, usize, usize),
) -> Result<RunResult> {
    setup.validate().with_context(|| label.to_string())?;
    experiment::run_into(
        setup,
        dir,
        |_| {},
        |s| progress(label, s.records.len(), setup.iterations),
    )
    .with_context(|| label.to_string())
}

/// The reward of each task's delivered (demonstrated) skill on the task itself: what the
/// demonstrations achieve, by task.
fn demonstrated_rewards(dataset: Dataset) -> Result<Vec<f64>> {
    let skills = dataset::library_ref(dataset)?;
    let scene = crate::sim::rollout::Scene::new(dataset);
    let reward = crate::sim::reward::Reward::for_dataset(dataset);
    let means: Vec<_> = skills.iter().map(|s| *s.promp.mean()).collect();
    Ok(scene
        .rollout_batch(&means)
        .iter()
        .zip(skills)
        .map(|(r, s)| -reward.cost(&s.descriptor, r))
        .collect())
}

/// The fixed level of a task: a cost [`FIXED_LEVEL_FACTOR`] times that of its demonstrated skill.
pub fn fixed_level(demo_reward: f64) -> f64 {
    FIXED_LEVEL_FACTOR * demo_reward
}

/// The fixed reward level of a task is this many times the demonstrated skill's reward (rewards
/// are negative costs: a cost twice the demonstration's).
pub const FIXED_LEVEL_FACTOR: f64 = 2.0;

fn compare(
    ds: &str,
    (order, position, task): (usize, usize, usize),
    ids: &[usize],
    (life, baseline): (&RunResult, &RunResult),
    demo_reward: f64,
    samples: usize,
    joined: &Joined,
) -> TaskResult {
    let level = life.final_reward().min(baseline.final_reward());
    let count = |r: &RunResult| {
        level::rollouts_to_level(&r.state.records, r.final_reward(), level, samples)
            .unwrap_or_else(|| level::budget(r.state.records.len(), samples))
    };
    let fixed = fixed_level(demo_reward);
    let to_fixed = |r: &RunResult| {
        level::rollouts_to_level(&r.state.records, r.final_reward(), fixed, samples)
    };
    TaskResult {
        dataset: ds.to_string(),
        order,
        position,
        task,
        library: ids.len(),
        sources: life
            .selected
            .iter()
            .map(|id| match *id {
                experiment::SourceId::Task(t) => t,
                // the n-th skill file of the run is the library's n-th skill
                experiment::SourceId::File(n) => ids.get(n - 1).copied().unwrap_or(0),
            })
            .collect(),
        level,
        lifelong_rollouts: count(life),
        baseline_rollouts: count(baseline),
        lifelong_start: life.start_reward(),
        lifelong_final: life.final_reward(),
        baseline_start: baseline.start_reward(),
        baseline_final: baseline.final_reward(),
        demo_reward,
        fixed_level: fixed,
        lifelong_fixed: to_fixed(life),
        baseline_fixed: to_fixed(baseline),
        budget: level::budget(life.state.records.len(), samples),
        added: *joined == Joined::Added,
    }
}
