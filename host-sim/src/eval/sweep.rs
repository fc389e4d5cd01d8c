//! The paper's evaluation protocol (section IV.B) as a list of independent cells.
//!
//! For every target of a dataset, the other nine skills form the library. A *cell* is one learning
//! run: a target, a source set, an initialisation and a repeat. Transfer cells use the 46 distinct
//! source sets of the paper: the 9 single skills (small library N = k = 1), the 36 pairs (N = k = 2)
//! and all nine (k = 9); the large-library settings with k = 1 and k = 2 are the single/pair chosen by
//! k-NN from all nine, so they are the same runs, labelled twice in the summary. Each source set has
//! its own baseline run, whose `mu_N` is the mean of that source set. That is `46 x 3` cells per target
//! and repeat, `460` transfer source sets per dataset, as in the paper.
//!
//! Presets:
//! - `quick`: the large library only — per target the k-NN choices for k = 1, 2 and all nine, partial
//!   and full, plus one baseline on all nine; one repeat, 40 iterations of 60 samples. 70 cells per
//!   dataset; measured cost in `docs/results.md` (about 6 minutes per dataset on 2 cores).
//! - `paper`: everything above, R = 5 repeats, 200 iterations: 6900 cells per dataset, about
//!   `6900 x 200 x 61` rollouts, 8.4e7 rollouts x 3.5 ms = 82 core-hours per dataset.
//!
//! Summary labels: `large k=K INIT` (the k-NN choice from all nine), `small N=K k=K INIT` (every
//! source set of size K) and, in the paper preset, `all k=K INIT` (every run with K sources, the
//! paper's Figure 4), with `… baseline` rows alike.
//!
//! Every cell's seed is derived from its identity (FNV-1a of its id), so a cell gives the same result
//! whichever shard, process or thread count runs it; `--shard i/n` runs the cells whose position in
//! the (fixed) enumeration is `i - 1` modulo `n`, and merging shards gives bit-identical outputs.

use crate::eval::experiment::{self, Defaults, Init, Setup};
use crate::eval::figure;
use crate::learn::episodic::{self, State};
use crate::sim::dataset::{self, Dataset};
use crate::sim::rollout::Scene;
use anyhow::{Context, Result, bail, ensure};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A sweep preset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// Large library only, one repeat, 40 iterations.
    Quick,
    /// The whole protocol: R = 5, 200 iterations.
    Paper,
}

/// What a sweep runs: stored as `sweep.json` in its folder; shards must agree on it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
    /// Targets (task ids) per dataset.
    pub targets: Vec<usize>,
}

impl Plan {
    /// The plan of a preset, with optional overrides.
    pub fn new(
        preset: Preset,
        datasets: &[Dataset],
        repeats: Option<usize>,
        iterations: Option<usize>,
        targets: Option<Vec<usize>>,
    ) -> Self {
        let (r, it) = match preset {
            Preset::Quick => (1, 40),
            Preset::Paper => (5, 200),
        };
        Self {
            preset,
            datasets: datasets.iter().map(ToString::to_string).collect(),
            repeats: repeats.unwrap_or(r),
            iterations: iterations.unwrap_or(it),
            samples: 60,
            targets: targets.unwrap_or_else(|| (1..=10).collect()),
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
    /// Summary labels this cell contributes to, e.g. `large k=2 full`, `small N=2 full`.
    pub labels: Vec<String>,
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

/// Every cell of a plan, in a fixed order.
///
/// # Errors
/// When a dataset's library cannot be built (k-NN needs the descriptors).
pub fn cells(plan: &Plan) -> Result<Vec<Cell>> {
    let mut out = Vec::new();
    for ds in &plan.datasets {
        let dataset: Dataset = ds.parse()?;
        let skills = dataset::library(dataset)?;
        let d = Defaults::for_dataset(dataset);
        for &target in &plan.targets {
            let others: Vec<usize> = (1..=skills.len()).filter(|&t| t != target).collect();
            // k-NN choices from the large library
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
                scale: d.scale(Init::Partial),
                seed: 0,
                estimator: experiment::library_estimator(),
                combine: experiment::CombineRule::default(),
            };
            let nearest = |k: usize| -> Result<Vec<usize>> {
                let (_, mut sel) = experiment::initial(&Setup { k, ..probe.clone() }, &skills)?;
                sel.sort_unstable();
                Ok(sel)
            };
            let knn1 = nearest(1)?;
            let knn2 = nearest(2)?;
            // source sets: (sorted task ids, labels for transfer, is the large library)
            let mut sets: Vec<(Vec<usize>, Vec<String>)> = Vec::new();
            match plan.preset {
                Preset::Quick => {
                    sets.push((knn1.clone(), vec!["large k=1".into()]));
                    sets.push((knn2.clone(), vec!["large k=2".into()]));
                }
                Preset::Paper => {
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
                }
            }
            sets.push((others.clone(), vec!["large k=9".into()]));
            for repeat in 0..plan.repeats {
                for (set, labels) in &sets {
                    for init in [Init::Partial, Init::Full] {
                        let id = format!("{dataset}-t{target:02}-{init}-s{}-r{repeat}", join(set));
                        let setup = Setup {
                            init,
                            k: set.len(),
                            library: set.clone(),
                            scale: d.scale(init),
                            seed: fnv(&id),
                            ..probe.clone()
                        };
                        let mut labels: Vec<String> =
                            labels.iter().map(|l| format!("{l} {init}")).collect();
                        if plan.preset == Preset::Paper {
                            // Figure 4: every source set of this size, whatever the library
                            labels.push(format!("all k={} {init}", set.len()));
                        }
                        out.push(Cell { id, setup, labels });
                    }
                    // The baseline of this source set (quick: only for the large library).
                    let is_large = set.len() == others.len();
                    if plan.preset == Preset::Paper || is_large {
                        let id =
                            format!("{dataset}-t{target:02}-baseline-s{}-r{repeat}", join(set));
                        let setup = Setup {
                            init: Init::Baseline,
                            k: set.len(),
                            library: set.clone(),
                            scale: d.scale(Init::Baseline),
                            seed: fnv(&id),
                            ..probe.clone()
                        };
                        let mut labels = if is_large {
                            vec!["large baseline".to_string()]
                        } else {
                            vec![format!("small N={} baseline", set.len())]
                        };
                        if plan.preset == Preset::Paper {
                            labels.push("all baseline".to_string());
                        }
                        out.push(Cell { id, setup, labels });
                    }
                }
            }
        }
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
            .with_context(|| format!("--shard {s:?}: bad i"))?;
        let count: usize = n
            .trim()
            .parse()
            .with_context(|| format!("--shard {s:?}: bad n"))?;
        ensure!(
            count >= 1 && (1..=count).contains(&index),
            "--shard {s:?}: need 1 <= i <= n"
        );
        Ok(Self { index, count })
    }
}

impl Shard {
    /// Whether this shard runs the cell at `position` of the enumeration.
    pub fn owns(&self, position: usize) -> bool {
        position % self.count == self.index - 1
    }
}

fn cell_dir(root: &Path, id: &str) -> PathBuf {
    root.join("cells").join(id)
}

fn write_plan(dir: &Path, plan: &Plan) -> Result<()> {
    let path = dir.join("sweep.json");
    let text = serde_json::to_string_pretty(plan).context("cannot serialise plan")?;
    if path.exists() {
        let old: Plan = serde_json::from_str(
            &std::fs::read_to_string(&path)
                .with_context(|| format!("cannot read {}", path.display()))?,
        )
        .with_context(|| format!("{} is malformed", path.display()))?;
        ensure!(
            old == *plan,
            "{} holds another sweep ({old:?}); use another output folder",
            path.display()
        );
        return Ok(());
    }
    crate::io::atomic::write(&path, text.as_bytes())
}

fn read_plan(dir: &Path) -> Result<Plan> {
    let path = dir.join("sweep.json");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("{} is not a sweep folder (no sweep.json)", dir.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{} is malformed", path.display()))
}

/// Run the cells of `plan` that `shard` owns (all without a shard), resuming finished and
/// half-finished cells, then aggregate when the folder holds every cell.
///
/// # Errors
/// Unwritable folder, a folder holding another sweep, or a failing run.
pub fn run(plan: &Plan, dir: &Path, shard: Option<Shard>, mut log: impl FnMut(&str)) -> Result<()> {
    experiment::prepare_dir(dir)?;
    write_plan(dir, plan)?;
    let all = cells(plan)?;
    let mine: Vec<&Cell> = all
        .iter()
        .enumerate()
        .filter(|(i, _)| shard.is_none_or(|s| s.owns(*i)))
        .map(|(_, c)| c)
        .collect();
    for (n, cell) in mine.iter().enumerate() {
        let cdir = cell_dir(dir, &cell.id);
        std::fs::create_dir_all(&cdir)
            .with_context(|| format!("cannot create {}", cdir.display()))?;
        let result = experiment::run(&cell.setup, Some(&cdir), |_| {})
            .with_context(|| format!("sweep cell {}", cell.id))?;
        log(&format!(
            "[{}/{}] {}: reward of mean {:.4} -> {:.4}",
            n + 1,
            mine.len(),
            cell.id,
            result
                .state
                .records
                .first()
                .map_or(f64::NAN, |r| r.reward_of_mean),
            result.state.final_reward.unwrap_or(f64::NAN)
        ));
    }
    if shard.is_none() {
        aggregate(plan, dir)?;
    }
    Ok(())
}

/// Merge shard folders into `out` (copying their cell checkpoints) and aggregate.
///
/// # Errors
/// Shards of different plans, a missing or conflicting cell, or an unwritable folder.
pub fn merge(out: &Path, shards: &[PathBuf]) -> Result<()> {
    ensure!(
        !shards.is_empty(),
        "sweep merge needs at least one shard folder"
    );
    let plan = read_plan(&shards[0])?;
    for s in &shards[1..] {
        let p = read_plan(s)?;
        ensure!(
            p == plan,
            "shard {} was made with another plan than {}",
            s.display(),
            shards[0].display()
        );
    }
    experiment::prepare_dir(out)?;
    write_plan(out, &plan)?;
    for cell in cells(&plan)? {
        let mut found: Option<Vec<u8>> = None;
        for s in shards {
            let p = cell_dir(s, &cell.id).join("checkpoint.json");
            if p.exists() {
                let bytes =
                    std::fs::read(&p).with_context(|| format!("cannot read {}", p.display()))?;
                if let Some(prev) = &found {
                    ensure!(*prev == bytes, "cell {} differs between shards", cell.id);
                }
                found = Some(bytes);
            }
        }
        let Some(bytes) = found else {
            bail!("cell {} is in none of the shard folders", cell.id);
        };
        let cdir = cell_dir(out, &cell.id);
        std::fs::create_dir_all(&cdir)
            .with_context(|| format!("cannot create {}", cdir.display()))?;
        crate::io::atomic::write(&cdir.join("checkpoint.json"), &bytes)?;
    }
    aggregate(&plan, out)
}

/// A finished cell's result.
pub struct CellResult<'a> {
    /// The cell.
    pub cell: &'a Cell,
    /// Its final state.
    pub state: State,
}

/// Load every finished cell of the plan.
///
/// # Errors
/// A missing or unfinished cell.
pub fn load_results<'a>(cells: &'a [Cell], dir: &Path, plan: &Plan) -> Result<Vec<CellResult<'a>>> {
    cells
        .iter()
        .map(|cell| {
            let p = cell_dir(dir, &cell.id).join("checkpoint.json");
            let state = State::load(&p).with_context(|| format!("cell {} has not run", cell.id))?;
            ensure!(
                state.records.len() == plan.iterations && state.final_reward.is_some(),
                "cell {} is unfinished ({} of {} iterations)",
                cell.id,
                state.records.len(),
                plan.iterations
            );
            Ok(CellResult { cell, state })
        })
        .collect()
}

/// Mean and (population) standard deviation.
pub fn mean_std(xs: &[f64]) -> (f64, f64) {
    if xs.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    let v = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n;
    (m, v.sqrt())
}

/// First iteration at which the reward of the mean reaches `level` (`None`: never).
pub fn iterations_to_reach(state: &State, level: f64) -> Option<usize> {
    state
        .records
        .iter()
        .find(|r| r.reward_of_mean >= level)
        .map(|r| r.iteration)
}

/// One summary row.
#[derive(Debug, Clone)]
pub struct SummaryRow {
    /// Dataset.
    pub dataset: String,
    /// Setting label.
    pub label: String,
    /// Runs aggregated.
    pub runs: usize,
    /// Start reward (reward of the initial mean): mean, std.
    pub start: (f64, f64),
    /// Final reward: mean, std.
    pub final_reward: (f64, f64),
    /// Iterations to 95 % of the run's own improvement: mean, std.
    pub it95: (f64, f64),
    /// Mean over targets of the iterations to reach the baseline's final reward (runs that never
    /// reach it count as the full length).
    pub it_to_baseline: f64,
    /// Samples saved against the baseline: `1 - it_to_baseline / baseline's it_to_baseline`.
    pub saved: f64,
    /// Mean reward of the mean per iteration (curve), and its std.
    pub curve: Vec<(f64, f64)>,
}

/// Aggregate a finished sweep: `runs.csv`, `summary.csv`, and the figures.
///
/// # Errors
/// An unfinished cell, or a file that cannot be written.
pub fn aggregate(plan: &Plan, dir: &Path) -> Result<()> {
    let cells = cells(plan)?;
    let results = load_results(&cells, dir, plan)?;
    let mut runs = String::from(
        "dataset,target,cell,init,k,sources,repeat,iteration,mean_reward,reward_of_mean,best_sample,eta,kl,failed\n",
    );
    for r in &results {
        let s = &r.cell.setup;
        let repeat = r.cell.id.rsplit("-r").next().unwrap_or("0");
        for rec in &r.state.records {
            let _ = writeln!(
                runs,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                s.dataset,
                s.target,
                r.cell.id,
                s.init,
                s.k,
                join(&s.library),
                repeat,
                rec.iteration,
                rec.mean_reward,
                rec.reward_of_mean,
                rec.best_sample,
                rec.eta,
                rec.kl,
                rec.failed
            );
        }
    }
    crate::io::atomic::write(&dir.join("runs.csv"), runs.as_bytes())?;
    let rows = summarise(plan, &results);
    let mut csv = String::from(
        "dataset,setting,runs,start_mean,start_std,final_mean,final_std,it95_mean,it95_std,it_to_baseline_final,samples_saved_vs_baseline\n",
    );
    for row in &rows {
        let _ = writeln!(
            csv,
            "{},{},{},{:.6},{:.6},{:.6},{:.6},{:.3},{:.3},{:.3},{:.4}",
            row.dataset,
            row.label,
            row.runs,
            row.start.0,
            row.start.1,
            row.final_reward.0,
            row.final_reward.1,
            row.it95.0,
            row.it95.1,
            row.it_to_baseline,
            row.saved
        );
    }
    crate::io::atomic::write(&dir.join("summary.csv"), csv.as_bytes())?;
    figures(dir, plan, &results, &rows)?;
    Ok(())
}

/// The sweep's figures per dataset: the large-library curves (Figure 2), the small-library curves
/// (Figure 3, paper preset), all source sets by k (Figure 4, paper preset) and Figure 5.
fn figures(dir: &Path, plan: &Plan, results: &[CellResult<'_>], rows: &[SummaryRow]) -> Result<()> {
    for ds in &plan.datasets {
        // (file, prefix of the summary labels, what the figure shows); empty groups are skipped
        let curves = [
            ("fig2-large-library", "large", "large library (N = 9)"),
            ("fig3-small-library", "small", "small libraries (N = k)"),
            (
                "fig4-all-source-sets",
                "all",
                "all source sets (N in {1, 2, 9})",
            ),
        ];
        for (file, prefix, what) in curves {
            let picked: Vec<(&str, &[(f64, f64)])> = rows
                .iter()
                .filter(|r| r.dataset == *ds && r.label.starts_with(prefix))
                .map(|r| (r.label.as_str(), r.curve.as_slice()))
                .collect();
            if !picked.is_empty() {
                figure::curves_figure(
                    &dir.join(format!("{file}-{ds}.svg")),
                    &format!("dataset {ds}: {what}, mean reward of the mean ± std over runs"),
                    &picked,
                )?;
            }
        }
        figure5(dir, ds, results)?;
    }
    Ok(())
}

/// Figure 5 of a dataset: for the first target of the sweep, every repeat's final mean per
/// initialisation (large library, k = 2 for the transfers).
fn figure5(dir: &Path, ds: &str, results: &[CellResult<'_>]) -> Result<()> {
    let dataset: Dataset = ds.parse()?;
    let Some(first) = results.iter().find(|r| r.cell.setup.dataset == dataset) else {
        return Ok(());
    };
    let target = first.cell.setup.target;
    let scene = Scene::new(dataset);
    let desired = &dataset::library_ref(dataset)?[target - 1].descriptor;
    let groups: Vec<(&str, Vec<&State>)> = [
        ("large baseline", "baseline"),
        ("large k=2 partial", "partial k=2"),
        ("large k=2 full", "full k=2"),
    ]
    .into_iter()
    .map(|(label, name)| {
        let runs = results
            .iter()
            .filter(|r| {
                r.cell.setup.dataset == dataset
                    && r.cell.setup.target == target
                    && r.cell.labels.iter().any(|l| l == label)
            })
            .map(|r| &r.state)
            .collect();
        (name, runs)
    })
    .collect();
    figure::figure5(
        &dir.join(format!("fig5-qualitative-{ds}.svg")),
        &format!("{ds}-{target}"),
        &scene,
        desired,
        &groups,
    )
}

/// The summary rows, per dataset and setting label, in a fixed order.
pub fn summarise(plan: &Plan, results: &[CellResult<'_>]) -> Vec<SummaryRow> {
    let mut rows = Vec::new();
    for ds in &plan.datasets {
        let mut labels: Vec<&str> = results
            .iter()
            .filter(|r| r.cell.setup.dataset.to_string() == *ds)
            .flat_map(|r| r.cell.labels.iter().map(String::as_str))
            .collect();
        labels.sort_unstable();
        labels.dedup();
        // Baseline final reward per target (mean over its repeats, large-library baseline).
        let baseline_final = |target: usize| -> Option<f64> {
            let xs: Vec<f64> = results
                .iter()
                .filter(|r| {
                    r.cell.setup.dataset.to_string() == *ds
                        && r.cell.setup.target == target
                        && r.cell.labels.iter().any(|l| l == "large baseline")
                })
                .filter_map(|r| r.state.final_reward)
                .collect();
            (!xs.is_empty()).then(|| mean_std(&xs).0)
        };
        let it_to = |r: &CellResult<'_>| -> f64 {
            baseline_final(r.cell.setup.target).map_or(f64::NAN, |level| {
                iterations_to_reach(&r.state, level).unwrap_or(plan.iterations) as f64
            })
        };
        let mut base_it = f64::NAN;
        let mut tmp = Vec::new();
        for label in labels {
            let rs: Vec<&CellResult<'_>> = results
                .iter()
                .filter(|r| {
                    r.cell.setup.dataset.to_string() == *ds
                        && r.cell.labels.iter().any(|l| l == label)
                })
                .collect();
            let start: Vec<f64> = rs
                .iter()
                .map(|r| r.state.records[0].reward_of_mean)
                .collect();
            let fin: Vec<f64> = rs.iter().filter_map(|r| r.state.final_reward).collect();
            let it95: Vec<f64> = rs
                .iter()
                .map(|r| {
                    episodic::iterations_to_95(
                        &r.state.records,
                        r.state.final_reward.unwrap_or(f64::NAN),
                    )
                    .unwrap_or(plan.iterations) as f64
                })
                .collect();
            let to_base: Vec<f64> = rs.iter().map(|r| it_to(r)).collect();
            let it_to_baseline = mean_std(&to_base).0;
            if label == "large baseline" {
                base_it = it_to_baseline;
            }
            let curve = (0..plan.iterations)
                .map(|i| {
                    let xs: Vec<f64> = rs
                        .iter()
                        .map(|r| r.state.records[i].reward_of_mean)
                        .collect();
                    mean_std(&xs)
                })
                .collect();
            tmp.push(SummaryRow {
                dataset: ds.clone(),
                label: label.to_string(),
                runs: rs.len(),
                start: mean_std(&start),
                final_reward: mean_std(&fin),
                it95: mean_std(&it95),
                it_to_baseline,
                saved: f64::NAN,
                curve,
            });
        }
        for mut row in tmp {
            row.saved = if base_it > 0.0 {
                1.0 - row.it_to_baseline / base_it
            } else {
                f64::NAN
            };
            rows.push(row);
        }
    }
    rows
}
