//! Lifelong learning, measured (`reprise lifelong`): a robot delivered with a few demonstrated
//! skills learns the remaining tasks one after another; each task is learned from the `k` nearest
//! skills of the library as it stands (k-NN transfer, [`crate::eval::experiment`]), and each learned
//! skill joins the library. The comparison learns every task from the baseline instead, with the
//! delivered skills as its library (the paper's baseline: their mean and random parameters, no
//! transfer). Both runs of a task have the same budget (iterations x samples).
//!
//! **What is counted.** For each task the two runs are compared at one reward level: the lower of
//! their final rewards (the reward of the learned mean), a level both reach. The rollouts a run
//! needed until its search mean first reached it are [`level::rollouts_to_level`] (`i (S + 1) + 1`
//! after `i` updates: 1 when the initial mean already does). Summed over the tasks in the order
//! they were learned this gives the cumulative rollouts of the lifelong loop and of the baseline;
//! their ratio (total lifelong / total baseline, per order, then the mean over orders) is the
//! headline number, with the final rewards beside it.
//!
//! **Orders.** An order is a start set (the delivered skills: built-in library skills fitted to the
//! tasks' scripted demonstrations) and the sequence of the other tasks. Orders are given, or drawn
//! from a seeded PCG32 stream ([`seeded_orders`]). The lifelong run of task `t` at order `n` has
//! seed `100 n + t`; a baseline run a seed hashed from its start set and task.
//!
//! **Folders.** `OUT/lifelong.json` (the plan; another plan in the same folder is refused),
//! per dataset and order `OUT/<ds>/order-<n>/library/` (the library as it grew: `NNN-NAME.json`
//! skill files with their provenance, `io::library`), `OUT/<ds>/order-<n>/<pos>-t<task>/` (the
//! lifelong run of each task), `OUT/<ds>/baseline/s<start>/t<task>/` (the baseline runs, shared by
//! orders with the same start set), `OUT/lifelong.csv` (one row per dataset, order and task) and
//! `OUT/lifelong-<ds>.svg` (cumulative rollouts over tasks learned, both curves, mean ± std over
//! orders). Every run folder is resumable, so a killed `reprise lifelong` continues where it stopped.
//!
//! Built on [`experiment::run_into`] (hence on `learn::episodic::run`): the loop does not depend
//! on how a run is driven.

use crate::eval::experiment::{self, Defaults, Init, LibraryFile, RunResult, Setup};
use crate::eval::level;
use crate::io::library;
use crate::learn::Algorithm;
use crate::plot::{self, PALETTE, Series};
use crate::sim::dataset::{self, Dataset};
use crate::sim::plausible;
use anyhow::{Context, Result, bail, ensure};
use reprise_core::Rng;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The tasks of a dataset.
pub const TASKS: usize = 10;

/// One order: the delivered skills and the tasks learned after them, in order.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Order {
    /// The tasks whose (demonstrated) skills the library starts with.
    pub start: Vec<usize>,
    /// The other tasks, in the order they are learned.
    pub tasks: Vec<usize>,
}

/// Everything that defines a lifelong measurement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// Datasets (`"A"`, `"B"`).
    pub datasets: Vec<String>,
    /// The orders, the same for every dataset.
    pub orders: Vec<Order>,
    /// How the lifelong runs transfer (`partial` or `full`).
    pub init: String,
    /// Source skills of each lifelong run.
    pub k: usize,
    /// REPS iterations of every run.
    pub iterations: usize,
    /// Samples per iteration.
    pub samples: usize,
    /// The learner of every run (REPS, the paper's, leaves `lifelong.json` as it was).
    #[serde(default, skip_serializing_if = "Algorithm::is_reps")]
    pub learner: Algorithm,
}

/// `n` orders from the PCG32 stream `(seed, 0)`: each draws a start set of `start_size` tasks
/// (unless `start` is given) and a random sequence of the remaining tasks.
///
/// # Errors
/// A start set outside 1-10, with repeats, or leaving no task to learn.
pub fn seeded_orders(
    n: usize,
    start_size: usize,
    start: Option<&[usize]>,
    seed: u64,
) -> Result<Vec<Order>> {
    let mut rng = Rng::with_stream(seed, 0);
    let shuffled = |mut v: Vec<usize>, rng: &mut Rng| {
        for i in (1..v.len()).rev() {
            let j = (rng.uniform() * (i + 1) as f64) as usize;
            v.swap(i, j.min(i));
        }
        v
    };
    (0..n)
        .map(|_| {
            let all: Vec<usize> = (1..=TASKS).collect();
            let start = match start {
                Some(s) => s.to_vec(),
                None => {
                    ensure!(
                        (1..TASKS).contains(&start_size),
                        "--start-size {start_size} must be between 1 and {}",
                        TASKS - 1
                    );
                    let mut s = shuffled(all.clone(), &mut rng);
                    s.truncate(start_size);
                    s.sort_unstable();
                    s
                }
            };
            let rest: Vec<usize> = all.into_iter().filter(|t| !start.contains(t)).collect();
            let order = Order {
                start,
                tasks: shuffled(rest, &mut rng),
            };
            order.validate()?;
            Ok(order)
        })
        .collect()
}

impl Order {
    /// Start and tasks are disjoint task ids of 1-10, together at most all ten, at least one of
    /// each.
    ///
    /// # Errors
    /// Naming the argument.
    pub fn validate(&self) -> Result<()> {
        ensure!(!self.start.is_empty(), "--start names no task");
        ensure!(!self.tasks.is_empty(), "--order names no task to learn");
        let mut seen = [false; TASKS + 1];
        for (&t, what) in self
            .start
            .iter()
            .map(|t| (t, "--start"))
            .chain(self.tasks.iter().map(|t| (t, "--order")))
        {
            ensure!(
                (1..=TASKS).contains(&t),
                "{what} names task {t}, outside 1-{TASKS}"
            );
            ensure!(
                !seen[t],
                "task {t} appears twice in --start and --order: each task is delivered or learned once"
            );
            seen[t] = true;
        }
        Ok(())
    }

    fn start_label(&self) -> String {
        let mut s = self.start.clone();
        s.sort_unstable();
        s.iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join("-")
    }
}

impl Plan {
    /// Check the plan; every error names the argument.
    ///
    /// # Errors
    /// Unknown datasets or initialisation, bad orders, bounds of k, iterations and samples.
    pub fn validate(&self) -> Result<()> {
        ensure!(!self.datasets.is_empty(), "--dataset names no dataset");
        for d in &self.datasets {
            d.parse::<Dataset>()?;
        }
        self.init()?;
        ensure!(!self.orders.is_empty(), "no order to learn");
        for (i, o) in self.orders.iter().enumerate() {
            o.validate()?;
            // an order drawn twice would count twice in the mean over the orders
            if let Some(j) = self.orders[..i].iter().position(|p| p == o) {
                bail!(
                    "orders {} and {} are the same (start {:?}, tasks {:?}): it would count \
                     twice in the mean over the orders; draw fewer (--orders) or with another \
                     --seed",
                    j + 1,
                    i + 1,
                    o.start,
                    o.tasks
                );
            }
        }
        ensure!(
            (1..=crate::LIBRARY_CAPACITY).contains(&self.k),
            "--k {} must be between 1 and {}",
            self.k,
            crate::LIBRARY_CAPACITY
        );
        let smallest = self.orders.iter().map(|o| o.start.len()).min().unwrap_or(0);
        ensure!(
            self.k <= smallest,
            "--k {} is larger than the smallest start library ({smallest} skills)",
            self.k
        );
        ensure!(
            (1..=experiment::MAX_ITERATIONS).contains(&self.iterations),
            "--iterations must be between 1 and {}, got {}",
            experiment::MAX_ITERATIONS,
            self.iterations
        );
        ensure!(
            (2..=experiment::MAX_SAMPLES).contains(&self.samples),
            "--samples must be between 2 and {}, got {}",
            experiment::MAX_SAMPLES,
            self.samples
        );
        Ok(())
    }

    fn init(&self) -> Result<Init> {
        match self.init.as_str() {
            "partial" => Ok(Init::Partial),
            "full" => Ok(Init::Full),
            other => bail!("--init {other:?}: lifelong learning transfers with partial or full"),
        }
    }
}

/// One task of one order: both runs and where they met.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaskResult {
    /// Dataset.
    pub dataset: String,
    /// Order number (1-based).
    pub order: usize,
    /// Position in the order (1-based).
    pub position: usize,
    /// The task.
    pub task: usize,
    /// The library's size when the task was learned.
    pub library: usize,
    /// The sources k-NN chose (library ids).
    pub sources: Vec<usize>,
    /// The common reward level: the lower final reward.
    pub level: f64,
    /// Rollouts of the lifelong run until its mean reached the level.
    pub lifelong_rollouts: usize,
    /// Rollouts of the baseline run until its mean reached the level.
    pub baseline_rollouts: usize,
    /// Reward of the lifelong run's initial mean.
    pub lifelong_start: f64,
    /// Reward of its learned mean.
    pub lifelong_final: f64,
    /// Reward of the baseline run's initial mean.
    pub baseline_start: f64,
    /// Reward of its learned mean.
    pub baseline_final: f64,
    /// Reward of the task's demonstrated skill on the task.
    pub demo_reward: f64,
    /// The fixed level ([`fixed_level`]).
    pub fixed_level: f64,
    /// Rollouts of the lifelong run until its mean reached the fixed level (`None`: never).
    pub lifelong_fixed: Option<usize>,
    /// The same for the baseline run.
    pub baseline_fixed: Option<usize>,
    /// Rollouts of a whole run (what a run that never reached a level is counted as).
    pub budget: usize,
    /// Whether the learned skill joined the library (not when the pusher refuses it or it
    /// duplicates a skill there).
    pub added: bool,
}

/// Per dataset and order: the cumulative rollouts and their ratio.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OrderSummary {
    /// Dataset.
    pub dataset: String,
    /// Order number (1-based).
    pub order: usize,
    /// Total rollouts of the lifelong runs until each reached its level.
    pub lifelong: usize,
    /// The same for the baseline runs.
    pub baseline: usize,
    /// `lifelong / baseline`.
    pub ratio: f64,
    /// Mean final reward of the lifelong runs.
    pub lifelong_final: f64,
    /// Mean final reward of the baseline runs.
    pub baseline_final: f64,
    /// Total rollouts of the lifelong runs until each reached its task's fixed level, a run that
    /// never did counted as its whole budget.
    pub lifelong_fixed: usize,
    /// The same for the baseline runs.
    pub baseline_fixed: usize,
    /// `lifelong_fixed / baseline_fixed`. Runs that never reached the level count as their whole
    /// budget, so with such runs on both sides this is neither an upper nor a lower bound.
    pub fixed_ratio: f64,
    /// Lifelong runs that never reached the fixed level.
    pub lifelong_unreached: usize,
    /// Baseline runs that never reached the fixed level.
    pub baseline_unreached: usize,
}

fn fnv(s: &str) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325_u64;
    for b in s.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn base_setup(plan: &Plan, dataset: Dataset, target: usize, init: Init) -> Setup {
    let d = Defaults::for_dataset(dataset);
    Setup {
        dataset,
        target,
        target_path: None,
        init,
        k: plan.k,
        library: Vec::new(),
        library_files: Vec::new(),
        iterations: plan.iterations,
        samples: plan.samples,
        epsilon: d.epsilon,
        scale: d.scale(init, plan.k),
        seed: 1,
        estimator: experiment::library_estimator(),
        combine: d.combine_for(init, plan.k),
        stop: None,
        baseline_spread: crate::eval::experiment::BASELINE_RANDOM_STD,
        learner: plan.learner,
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
        files.push(LibraryFile::admitted(&format!("library/{rel}"), admitted));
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
                // the baseline run, from the delivered skills
                let (_, start_files) = sources_of_start(dataset, &order.start)?;
                let mut base = base_setup(plan, dataset, task, Init::Baseline);
                base.k = order.start.len();
                base.library_files = start_files;
                base.seed = fnv(&format!(
                    "baseline {ds} start {} task {task}",
                    order.start_label()
                )) % 1_000_000;
                let base_dir = out
                    .join(ds)
                    .join("baseline")
                    .join(format!("s{}", order.start_label()))
                    .join(format!("t{task:02}"));
                let blabel = format!("{ds} baseline start {} task {task}", order.start_label());
                let baseline = run_one(&base, &base_dir, &blabel, &mut progress)?;
                let r = compare(
                    ds,
                    (o + 1, p + 1, task),
                    &ids,
                    (&life, &baseline),
                    demo_rewards[task - 1],
                    plan.samples,
                    &joined,
                );
                log(&format!(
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
                    match &joined {
                        Joined::Added => String::new(),
                        Joined::Refused(why) => format!("; not added to the library: {why}"),
                    }
                ));
                results.push(r);
            }
        }
    }
    let summaries = summarise(&results);
    write_outputs(out, plan, &results, &summaries)?;
    Ok((results, summaries))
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
            .map(|&s| ids.get(s - experiment::FIRST_FILE_ID).copied().unwrap_or(s))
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

/// Per dataset and order: totals, ratio and mean final rewards.
pub fn summarise(results: &[TaskResult]) -> Vec<OrderSummary> {
    let mut keys: Vec<(String, usize)> = results
        .iter()
        .map(|r| (r.dataset.clone(), r.order))
        .collect();
    keys.dedup();
    keys.into_iter()
        .map(|(dataset, order)| {
            let rs: Vec<&TaskResult> = results
                .iter()
                .filter(|r| r.dataset == dataset && r.order == order)
                .collect();
            let n = rs.len().max(1) as f64;
            let lifelong = rs.iter().map(|r| r.lifelong_rollouts).sum::<usize>();
            let baseline = rs.iter().map(|r| r.baseline_rollouts).sum::<usize>();
            let fixed = |f: &dyn Fn(&TaskResult) -> Option<usize>| -> (usize, usize) {
                rs.iter().fold((0, 0), |(sum, missed), r| match f(r) {
                    Some(n) => (sum + n, missed),
                    None => (sum + r.budget, missed + 1),
                })
            };
            let (lifelong_fixed, lifelong_unreached) = fixed(&|r| r.lifelong_fixed);
            let (baseline_fixed, baseline_unreached) = fixed(&|r| r.baseline_fixed);
            OrderSummary {
                dataset,
                order,
                lifelong,
                baseline,
                ratio: lifelong as f64 / baseline.max(1) as f64,
                lifelong_final: rs.iter().map(|r| r.lifelong_final).sum::<f64>() / n,
                baseline_final: rs.iter().map(|r| r.baseline_final).sum::<f64>() / n,
                lifelong_fixed,
                baseline_fixed,
                fixed_ratio: lifelong_fixed as f64 / baseline_fixed.max(1) as f64,
                lifelong_unreached,
                baseline_unreached,
            }
        })
        .collect()
}

/// Mean over a dataset's orders of `ratio` (e.g. [`OrderSummary::ratio`]).
pub fn mean_ratio(
    summaries: &[OrderSummary],
    dataset: &str,
    ratio: impl Fn(&OrderSummary) -> f64,
) -> Option<f64> {
    let rs: Vec<f64> = summaries
        .iter()
        .filter(|s| s.dataset == dataset)
        .map(ratio)
        .collect();
    (!rs.is_empty()).then(|| rs.iter().sum::<f64>() / rs.len() as f64)
}

fn write_plan(out: &Path, plan: &Plan) -> Result<()> {
    let path = out.join("lifelong.json");
    if path.exists() {
        let text = crate::io::read_capped(&path, 1 << 20, "lifelong plan")?;
        let old: Plan = serde_json::from_str(&text)
            .with_context(|| format!("{} is malformed", path.display()))?;
        ensure!(
            &old == plan,
            "{} holds a lifelong measurement of another plan ({}); use another --out",
            out.display(),
            describe(&old)
        );
        return Ok(());
    }
    let mut text = serde_json::to_string_pretty(plan).context("cannot serialise the plan")?;
    text.push('\n');
    crate::io::atomic::write(&path, text.as_bytes())
}

/// A plan in words.
pub fn describe(plan: &Plan) -> String {
    let orders: Vec<String> = plan
        .orders
        .iter()
        .map(|o| format!("start {:?} then {:?}", o.start, o.tasks))
        .collect();
    format!(
        "datasets {}, {} transfer k = {}, {} iterations x {} samples, orders: {}",
        plan.datasets.join(" "),
        plan.init,
        plan.k,
        plan.iterations,
        plan.samples,
        orders.join("; ")
    )
}

fn write_outputs(
    out: &Path,
    plan: &Plan,
    results: &[TaskResult],
    summaries: &[OrderSummary],
) -> Result<()> {
    let opt = |v: Option<usize>| v.map_or_else(|| "never".to_string(), |n| n.to_string());
    let mut csv = String::from(
        "dataset,order,position,task,library,sources,level,lifelong_rollouts,baseline_rollouts,\
         lifelong_start,lifelong_final,baseline_start,baseline_final,demo_reward,fixed_level,\
         lifelong_fixed_rollouts,baseline_fixed_rollouts,budget,added\n",
    );
    for r in results {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.dataset,
            r.order,
            r.position,
            r.task,
            r.library,
            r.sources
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join(" "),
            r.level,
            r.lifelong_rollouts,
            r.baseline_rollouts,
            r.lifelong_start,
            r.lifelong_final,
            r.baseline_start,
            r.baseline_final,
            r.demo_reward,
            r.fixed_level,
            opt(r.lifelong_fixed),
            opt(r.baseline_fixed),
            r.budget,
            r.added
        );
    }
    crate::io::atomic::write(&out.join("lifelong.csv"), csv.as_bytes())?;
    let mut summary = String::from(
        "dataset,order,lifelong_rollouts,baseline_rollouts,ratio,lifelong_final,baseline_final,\
         lifelong_fixed_rollouts,baseline_fixed_rollouts,fixed_ratio,lifelong_unreached,\
         baseline_unreached\n",
    );
    for s in summaries {
        let _ = writeln!(
            summary,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            s.dataset,
            s.order,
            s.lifelong,
            s.baseline,
            s.ratio,
            s.lifelong_final,
            s.baseline_final,
            s.lifelong_fixed,
            s.baseline_fixed,
            s.fixed_ratio,
            s.lifelong_unreached,
            s.baseline_unreached
        );
    }
    crate::io::atomic::write(&out.join("summary.csv"), summary.as_bytes())?;
    for ds in &plan.datasets {
        figure(out, ds, plan, results)?;
    }
    Ok(())
}

/// `lifelong-<ds>.svg`: cumulative rollouts over tasks learned, lifelong and baseline, mean ± std
/// over the orders.
fn figure(out: &Path, ds: &str, plan: &Plan, results: &[TaskResult]) -> Result<PathBuf> {
    let n = plan.orders.iter().map(|o| o.tasks.len()).min().unwrap_or(0);
    let curve = |f: &dyn Fn(&TaskResult) -> usize| -> (Vec<f64>, Vec<f64>) {
        let per_order: Vec<Vec<f64>> = (1..=plan.orders.len())
            .map(|o| {
                let mut acc = 0.0;
                results
                    .iter()
                    .filter(|r| r.dataset == ds && r.order == o)
                    .take(n)
                    .map(|r| {
                        acc += f(r) as f64;
                        acc
                    })
                    .collect()
            })
            .collect();
        let m = per_order.len().max(1) as f64;
        (0..n)
            .map(|i| {
                let xs: Vec<f64> = per_order.iter().filter_map(|c| c.get(i).copied()).collect();
                let mean = xs.iter().sum::<f64>() / m;
                let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / m;
                (mean, var.sqrt())
            })
            .unzip()
    };
    let x: Vec<f64> = (1..=n).map(|i| i as f64).collect();
    let (lm, ls) = curve(&|r| r.lifelong_rollouts);
    let (bm, bs) = curve(&|r| r.baseline_rollouts);
    let path = out.join(format!("lifelong-{}.svg", ds.to_ascii_lowercase()));
    plot::line_chart_svg(
        &path,
        &format!(
            "dataset {ds}: cumulative rollouts to each task's common reward level ({} orders)",
            plan.orders.len()
        ),
        "tasks learned",
        "cumulative rollouts",
        &[
            Series {
                label: format!(
                    "lifelong ({} transfer, k = {}, growing library)",
                    plan.init, plan.k
                ),
                color: PALETTE[0],
                x: x.clone(),
                mean: lm,
                std: Some(ls),
                dashed: false,
            },
            Series {
                label: "baseline (no transfer)".into(),
                color: PALETTE[1],
                x,
                mean: bm,
                std: Some(bs),
                dashed: true,
            },
        ],
        (900, 520),
    )?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeded_orders_are_permutations_and_reproducible() {
        let a = seeded_orders(3, 2, None, 7).unwrap();
        assert_eq!(a, seeded_orders(3, 2, None, 7).unwrap());
        assert_ne!(a, seeded_orders(3, 2, None, 8).unwrap());
        for o in &a {
            assert_eq!(o.start.len(), 2);
            let mut all: Vec<usize> = o.start.iter().chain(&o.tasks).copied().collect();
            all.sort_unstable();
            assert_eq!(all, (1..=10).collect::<Vec<_>>());
        }
        let fixed = seeded_orders(2, 2, Some(&[3, 7]), 1).unwrap();
        assert!(
            fixed
                .iter()
                .all(|o| o.start == [3, 7] && o.tasks.len() == 8)
        );
        assert!(seeded_orders(1, 2, Some(&[3, 3]), 1).is_err());
        assert!(seeded_orders(1, 2, Some(&[11]), 1).is_err());
    }
}
