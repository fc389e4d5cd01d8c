//! Tuning of the transfer settings on **validation tasks**: pushing tasks that are not among the ten
//! tasks of the reported evaluation, so that nothing is tuned on the targets it is reported on.
//!
//! Each validation task is made like a library task (five scripted demonstrations, fitted, its
//! mean executed: the cylinder path is its descriptor `T*`) and learned from the **whole** ten-skill
//! library of its dataset (k-NN over all ten), for every setting of a grid: the library's covariance
//! estimator (maximum likelihood or inverse-Wishart with `nu`, `sigma_0^2`), the combination rule, the
//! scale `s` and the KL bound `epsilon`, for partial and full transfer and the baseline. One CSV row
//! per run on stdout:
//!
//! ```text
//! cargo run --release -p reprise-sim --example tune -- [grid] [iterations] [seeds] [first seed]  > tune.csv
//! ```
//!
//! `grid` is `coarse` (default: k = 2 only), `fine` (k = 1, 2, 9), `combine` (the combination
//! rule at the shipped settings, k = 2 and 9, for runs of 200 iterations) or `blend` (full transfer
//! with `Sigma_k = Average + lambda (Mixture - Average)`, the within-skill covariance plus a share
//! `lambda` of the between-skill scatter, for `lambda` = 0.1 and 0.3, at the shipped settings; an
//! experiment of this example only: `lambda` = 0 is the average and 1 the mixture) or `lambda`
//! (the check of the per-dataset rule on eight validation tasks, ids 11-18, and new seeds:
//! partial transfer and `lambda` in {0, 0.1, 0.3, 1} on B, {0.1, 1} on A; `REPRISE_TUNE_DATASETS=B`
//! runs one dataset) or `scales` (on the eight validation tasks, partial transfer with k = 9 at `s`
//! in {0.005, 0.02, 0.05, 0.2, 0.5} and the baseline at `s` in {0.05, 0.2, 0.5}: the scales of the
//! two initialisations whose mean is far from the target; `REPRISE_TUNE_SCALES=0.2,0.5` runs only
//! those scales of a grid) or `wide` (on the eight validation tasks, partial and full transfer with
//! k = 9 at `s` in {0.5, 1, 2} and the baseline at its shipped `s`; `REPRISE_TUNE_CURVES=FILE`
//! writes every run's reward-of-the-mean curve there, for the iterations to the baseline's level)
//! or `k2` (on the eight validation tasks, full transfer with k = 2 at `s` in {0.2, 0.5, 1} and
//! `epsilon` in {0.5, 1}, and partial transfer with k = 2 at its shipped settings) or `k9eps`
//! (full transfer with k = 9 at its shipped `s` and `epsilon = 1`) or `mu-r` (the baseline with
//! its random parameters `mu_r` drawn 0.5 (shipped), 1 or 2 rad around `mu_N`, and partial
//! transfer with k = 9, for several seeds: an analysis of the baseline, nothing is tuned by it)
//! or `edges` (the scales shipped at the edge of the grid that chose them, revisited at 200
//! iterations: partial transfer from one or two skills, full transfer from one, B's baseline).
//! The last column of both outputs is the baseline's `sigma_r` (files written before the `mu-r`
//! grid lack it). `REPRISE_TUNE_INITS=baseline,partial` runs only those initialisations of a grid.
//!
//! Each run is the shipped one: a [`Setup`] as `reprise learn --target-path` makes it (the
//! validation task's object path as the target, the dataset's ten skills as the library) run by
//! `experiment::run`, so the transfer, the baseline's `mu_r` (drawn from the run's seed, `1000 task
//! + seed`) and the REPS settings are the program's own. The chosen values and the tables are in
//! `docs/results.md`.
#![allow(clippy::unwrap_used)] // an example: a failed unwrap is a failed run

use reprise_core::CovarianceEstimator;
use reprise_sim::HostDescriptor;
use reprise_sim::eval::experiment::{
    self, BASELINE_RANDOM_STD, CombineRule, Defaults, Init, Setup, Target, TargetPath,
};
use reprise_sim::learn::episodic::iterations_to_95;
use reprise_sim::sim::dataset::{self, Dataset, Shape, Task};
use reprise_sim::sim::rollout::Scene;

/// The validation tasks: other headings, lengths and shapes than the ten tasks (ids 11-14 give them
/// their own demonstration streams).
const VALIDATION: [Task; 4] = [
    Task {
        id: 11,
        name: "S-curve up",
        heading_deg: 90.0,
        length: 0.28,
        shape: Shape::S {
            amplitude_deg: 25.0,
        },
    },
    Task {
        id: 12,
        name: "straight up-right, steep",
        heading_deg: 65.0,
        length: 0.26,
        shape: Shape::Straight,
    },
    Task {
        id: 13,
        name: "arc up-left, turning down",
        heading_deg: 150.0,
        length: 0.26,
        shape: Shape::Arc { turn_deg: 50.0 },
    },
    Task {
        id: 14,
        name: "arc right, turning down",
        heading_deg: 20.0,
        length: 0.26,
        shape: Shape::Arc { turn_deg: -40.0 },
    },
];

/// More validation tasks (ids 15-18), added for the `lambda` grid after the grids above had run:
/// again headings, lengths and shapes that none of the ten tasks has.
const VALIDATION_MORE: [Task; 4] = [
    Task {
        id: 15,
        name: "straight up-left, steep",
        heading_deg: 110.0,
        length: 0.22,
        shape: Shape::Straight,
    },
    Task {
        id: 16,
        name: "S-curve up-right",
        heading_deg: 45.0,
        length: 0.26,
        shape: Shape::S {
            amplitude_deg: -20.0,
        },
    },
    Task {
        id: 17,
        name: "arc up-left, turning right",
        heading_deg: 120.0,
        length: 0.28,
        shape: Shape::Arc { turn_deg: -60.0 },
    },
    Task {
        id: 18,
        name: "straight left, shallow",
        heading_deg: 160.0,
        length: 0.24,
        shape: Shape::Straight,
    },
];

#[derive(Debug, Clone, Copy)]
struct Setting {
    init: Init,
    k: usize,
    estimator: CovarianceEstimator<f64>,
    /// How full transfer combines the covariances; the `blend` and `lambda` grids'
    /// `Sigma_k = Average + lambda (Mixture - Average)` is [`CombineRule::Blend`] with `lambda` in
    /// percent.
    combine: CombineRule,
    scale: f64,
    epsilon: f64,
    /// The baseline's spread of `mu_r` around `mu_N` (rad); the shipped [`BASELINE_RANDOM_STD`]
    /// except in the `mu-r` grid.
    random_std: f64,
}

impl Setting {
    /// A setting at the shipped values of dataset `d` (its `Defaults`, the shipped library): the
    /// initialisation's scale and the KL bound, with `combine` as given.
    fn shipped(d: Dataset, init: Init, k: usize, combine: CombineRule) -> Self {
        let defaults = Defaults::for_dataset(d);
        Self {
            init,
            k,
            estimator: dataset::LIBRARY_ESTIMATOR,
            combine,
            scale: defaults.scale(init, k),
            epsilon: defaults.epsilon,
            random_std: BASELINE_RANDOM_STD,
        }
    }
}

fn ml() -> CovarianceEstimator<f64> {
    CovarianceEstimator::MaximumLikelihood {
        floor: reprise_core::promp::DEFAULT_FLOOR,
    }
}

fn niw(prior_weight: f64, prior_variance: f64) -> CovarianceEstimator<f64> {
    CovarianceEstimator::InverseWishart {
        prior_weight,
        prior_variance,
    }
}

/// The `combine` grid: the combination rule at the shipped settings (`Defaults`, the shipped
/// inverse-Wishart library), full and partial transfer with k = 2 and 9, for a run as long as the
/// reported ones (200 iterations).
fn combine_grid(d: Dataset) -> Vec<Setting> {
    let mut out = Vec::new();
    for k in [2, 9] {
        out.push(Setting::shipped(d, Init::Partial, k, CombineRule::Mixture));
        for combine in [CombineRule::Mixture, CombineRule::Average] {
            out.push(Setting::shipped(d, Init::Full, k, combine));
        }
    }
    out
}

/// The `blend` grid: full transfer with k = 2 and 9 and `Sigma_k = Average + lambda (Mixture -
/// Average)` for `lambda` = 0.1 and 0.3 (0 and 1 are the `combine` grid's rules), shipped settings.
fn blend_grid(d: Dataset) -> Vec<Setting> {
    let mut out = Vec::new();
    for k in [2, 9] {
        for lambda in [0.1, 0.3] {
            out.push(Setting::shipped(d, Init::Full, k, blend(lambda)));
        }
    }
    out
}

/// The `lambda` grid: partial transfer and full transfer with the share `lambda` of the between-skill
/// scatter in {0 (average), 0.1, 0.3, 1 (mixture)} on B, {0.1, 1} on A, k = 2 and 9, shipped
/// settings, on all eight validation tasks: the check, on new tasks and seeds, of the `blend`
/// grid's per-dataset pattern (A the mixture, B `lambda` = 0.1).
fn lambda_grid(d: Dataset) -> Vec<Setting> {
    let shares: &[f64] = match d {
        Dataset::A => &[0.1, 1.0],
        Dataset::B => &[0.0, 0.1, 0.3, 1.0],
    };
    let mut out = Vec::new();
    for k in [2, 9] {
        if d == Dataset::B {
            out.push(Setting::shipped(d, Init::Partial, k, CombineRule::Mixture));
        }
        for &lambda in shares {
            out.push(Setting::shipped(d, Init::Full, k, blend(lambda)));
        }
    }
    out
}

/// The `scales` grid: partial transfer from k = 9 skills at `s` in {0.005, 0.02, 0.05, 0.2, 0.5}
/// (the shipped `s` was chosen at k = 2, where the start is near the target; from nine skills the
/// start is the library's average) and the baseline at `s` in {0.05, 0.2, 0.5} (0.05, the largest
/// of the coarse grid, was its best), for runs as long as the reported ones.
fn scales_grid(d: Dataset) -> Vec<Setting> {
    let at = |init, k, scale| Setting {
        scale,
        ..Setting::shipped(d, init, k, CombineRule::Mixture)
    };
    let mut out: Vec<Setting> = [0.005, 0.02, 0.05, 0.2, 0.5]
        .into_iter()
        .map(|s| at(Init::Partial, 9, s))
        .collect();
    out.extend(
        [0.05, 0.2, 0.5]
            .into_iter()
            .map(|s| at(Init::Baseline, 10, s)),
    );
    out
}

/// The `wide` grid: the two starts from nine skills, partial and full transfer with k = 9, at `s`
/// in {0.5 (shipped when the grid ran, the largest of the `scales` grid), 1, 2}, with full transfer's shipped rule,
/// and the baseline at its shipped `s` (the level the others must reach), for runs as long as the
/// reported ones: does a wider search from the library's average reach the baseline's level sooner?
fn wide_grid(d: Dataset) -> Vec<Setting> {
    let combine = Defaults::for_dataset(d).combine;
    let mut out = Vec::new();
    for scale in [0.5, 1.0, 2.0] {
        for init in [Init::Partial, Init::Full] {
            out.push(Setting {
                scale,
                ..Setting::shipped(d, init, 9, combine)
            });
        }
    }
    out.push(Setting::shipped(
        d,
        Init::Baseline,
        10,
        CombineRule::Mixture,
    ));
    out
}

/// The `k2` grid: full transfer from the two nearest skills, the one setting whose per-run it95
/// misses the goal of 25 iterations, at `s` in {0.2, 0.5 (shipped), 1} and KL bound `epsilon` in
/// {0.5 (shipped), 1}, with partial transfer from the same two at its shipped settings (the final
/// reward full transfer must keep up with), for runs as long as the reported ones.
fn k2_grid(d: Dataset) -> Vec<Setting> {
    let combine = Defaults::for_dataset(d).combine;
    let mut out = vec![Setting::shipped(d, Init::Partial, 2, CombineRule::Mixture)];
    for epsilon in [0.5, 1.0] {
        for scale in [0.2, 0.5, 1.0] {
            out.push(Setting {
                scale,
                epsilon,
                ..Setting::shipped(d, Init::Full, 2, combine)
            });
        }
    }
    out
}

/// The `k9eps` grid: full transfer from nine skills at its shipped `s` (1) with the KL bound the
/// `k2` grid chose for two skills, `epsilon = 1` (the `wide` grid ran it at 0.5): could one KL
/// bound serve full transfer from any number of skills?
fn k9eps_grid(d: Dataset) -> Vec<Setting> {
    let combine = Defaults::for_dataset(d).combine;
    vec![Setting {
        epsilon: 1.0,
        ..Setting::shipped(d, Init::Full, 9, combine)
    }]
}

/// The `mu-r` grid: how much the paper's "randomly drawn parameters" `mu_r` of the baseline matter,
/// the one quantity of the baseline the paper does not give. The baseline at its shipped `s` with
/// `mu_r ~ N(mu_N, sigma_r^2 I)` for `sigma_r` in {0.5 (shipped), 1, 2}, and partial transfer
/// from nine skills at its shipped settings (the mean of the nine nearest of the ten skills, near
/// the baseline's `mu_N` of all ten, without a random part), for runs as long as the reported ones; run with several seeds, so that each baseline has a level
/// (the mean final reward over the seeds) and iterations of its own to it. An analysis only: the
/// shipped `sigma_r` stays.
fn mu_r_grid(d: Dataset) -> Vec<Setting> {
    let mut out: Vec<Setting> = [BASELINE_RANDOM_STD, 1.0, 2.0]
        .into_iter()
        .map(|random_std| Setting {
            random_std,
            ..Setting::shipped(d, Init::Baseline, 10, CombineRule::Mixture)
        })
        .collect();
    out.push(Setting::shipped(d, Init::Partial, 9, CombineRule::Mixture));
    out
}

/// The `edges` grid: the scales whose shipped value was the edge of the grid that chose it
/// and that no run of 200 iterations revisited: partial transfer from one or two skills (A's 0.005
/// the smallest of the coarse grid, B's 0.05 the largest; chosen at 60 iterations), full transfer
/// from one skill (0.5, the largest of the coarse grid, 60 iterations; the `k2` grid revisited it
/// for two skills only) and B's baseline (0.5, the largest of the `scales` grid). Each grid holds
/// the shipped value and runs on the eight validation tasks; run with seeds 1-2 at 200 iterations.
///
/// The rule, written down before any run of this grid: in each group (a dataset's partial transfer
/// from one or two skills, its mean over k = 1 and 2; a dataset's full transfer from one skill;
/// B's baseline) the scale with the highest mean final reward over tasks x seeds replaces the
/// shipped one if it beats it by at least 0.01; otherwise the shipped scale stays. A winner at the
/// edge of this grid is reported as such.
fn edges_grid(d: Dataset) -> Vec<Setting> {
    let at = |init, k, scale| Setting {
        scale,
        ..Setting::shipped(d, init, k, CombineRule::Mixture)
    };
    let partial: &[f64] = match d {
        Dataset::A => &[0.001, 0.002, 0.005, 0.01, 0.02],
        Dataset::B => &[0.02, 0.05, 0.1, 0.2, 0.5],
    };
    let mut out = Vec::new();
    for k in [1, 2] {
        out.extend(partial.iter().map(|&s| at(Init::Partial, k, s)));
    }
    out.extend([0.5, 1.0, 2.0].into_iter().map(|s| at(Init::Full, 1, s)));
    if d == Dataset::B {
        out.extend(
            [0.5, 1.0, 2.0]
                .into_iter()
                .map(|s| at(Init::Baseline, 10, s)),
        );
    }
    out
}

/// A grid's settings for one dataset.
type SettingsOf = fn(Dataset) -> Vec<Setting>;

/// Every grid by name: its settings per dataset, and whether it runs on all eight validation
/// tasks (ids 11-18) rather than the first four.
const GRIDS: &[(&str, SettingsOf, bool)] = &[
    ("coarse", |_| grid("coarse"), false),
    ("fine", |_| grid("fine"), false),
    ("combine", combine_grid, false),
    ("blend", blend_grid, false),
    ("lambda", lambda_grid, true),
    ("scales", scales_grid, true),
    ("wide", wide_grid, true),
    ("k2", k2_grid, true),
    ("k9eps", k9eps_grid, true),
    ("mu-r", mu_r_grid, true),
    ("edges", edges_grid, true),
];

fn grid(name: &str) -> Vec<Setting> {
    let mut out = Vec::new();
    let push = |out: &mut Vec<Setting>, init, k, estimator, combine, scale, epsilon| {
        out.push(Setting {
            init,
            k,
            estimator,
            combine,
            scale,
            epsilon,
            random_std: BASELINE_RANDOM_STD,
        })
    };
    let estimators: Vec<CovarianceEstimator<f64>> = match name {
        "fine" => vec![
            ml(),
            niw(1.0, 0.01),
            niw(2.0, 0.01),
            niw(5.0, 0.01),
            niw(2.0, 0.003),
            niw(2.0, 0.03),
        ],
        _ => vec![
            ml(),
            niw(0.5, 0.01),
            niw(2.0, 0.001),
            niw(2.0, 0.01),
            niw(2.0, 0.1),
            niw(8.0, 0.01),
        ],
    };
    let scales_full: &[f64] = match name {
        "fine" => &[0.05, 0.1, 0.2, 0.4],
        _ => &[0.05, 0.2, 0.5],
    };
    let ks: &[usize] = match name {
        "coarse" => &[2],
        _ => &[1, 2, 9],
    };
    let epsilons: &[f64] = match name {
        "fine" => &[0.5, 1.0],
        _ => &[0.5],
    };
    for &epsilon in epsilons {
        for &k in ks {
            for &s in &[0.005, 0.01, 0.02, 0.05] {
                push(
                    &mut out,
                    Init::Partial,
                    k,
                    ml(),
                    CombineRule::Mixture,
                    s,
                    epsilon,
                );
            }
            for &e in &estimators {
                for combine in [CombineRule::Mixture, CombineRule::Average] {
                    if k == 1 && combine == CombineRule::Average {
                        continue; // the same as the mixture for one skill
                    }
                    for &s in scales_full {
                        push(&mut out, Init::Full, k, e, combine, s, epsilon);
                    }
                }
            }
        }
        for &s in &[0.005, 0.01, 0.02, 0.05] {
            push(
                &mut out,
                Init::Baseline,
                10,
                ml(),
                CombineRule::Mixture,
                s,
                epsilon,
            );
        }
    }
    out
}

/// The descriptor of a validation task: its fitted mean executed in the scene.
fn validation_target(d: Dataset, task: &Task) -> HostDescriptor {
    let promp = dataset::fit_promp(d, task, &ml()).unwrap();
    let r = Scene::new(d).rollout(promp.mean());
    assert!(
        !r.failed,
        "{d} {}: the validation task's mean fails",
        task.name
    );
    r.descriptor()
}

/// The combination rule of the `blend` and `lambda` grids: the average plus a share `lambda` (in
/// `[0, 1]`, a whole percent) of the spread of the means, as the shipped [`CombineRule::Blend`].
fn blend(lambda: f64) -> CombineRule {
    CombineRule::Blend((lambda * 100.0).round() as u8)
}

/// The combination rule as the CSV names it: `Mixture`, `Average`, or `Blend{lambda}`.
fn combine_label(c: CombineRule) -> String {
    match c {
        CombineRule::Mixture => "Mixture".into(),
        CombineRule::Average => "Average".into(),
        CombineRule::Blend(p) => format!("Blend{}", f64::from(p) / 100.0),
    }
}

/// The run of `setting` towards a validation task, as `reprise learn --target-path` sets it up:
/// the target is the task's object path, the source library the dataset's ten skills fitted
/// with the setting's estimator, the run's seed `1000 task + seed` (REPS and the baseline's
/// `mu_r` alike).
fn setup(
    d: Dataset,
    task: &Task,
    target: HostDescriptor,
    setting: &Setting,
    iterations: usize,
    seed: u64,
) -> Setup {
    let target = Target::Path(Box::new(TargetPath {
        path: format!("validation task {}", task.id),
        checksum: String::new(),
        descriptor: target,
    }));
    Setup {
        library: (1..=dataset::tasks(d).len()).collect(),
        iterations,
        epsilon: setting.epsilon,
        scale: setting.scale,
        seed: 1000 * task.id as u64 + seed,
        estimator: setting.estimator.into(),
        combine: setting.combine,
        baseline_spread: setting.random_std,
        ..Setup::defaults(d, target, setting.init, setting.k)
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args.first().map_or("coarse", String::as_str);
    let Some(&(_, settings_of, eight)) = GRIDS.iter().find(|g| g.0 == name) else {
        let names: Vec<&str> = GRIDS.iter().map(|g| g.0).collect();
        panic!("unknown grid `{name}`: one of {}", names.join(", "));
    };
    let iterations: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(60);
    let seeds: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    // The first seed (default 1): `seeds` runs from `first` on.
    let first: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    // The `lambda` grid: only the datasets named by REPRISE_TUNE_DATASETS (default both).
    let only = std::env::var("REPRISE_TUNE_DATASETS").unwrap_or_else(|_| "AB".into());
    // Only these scales of the grid (REPRISE_TUNE_SCALES=0.2,0.5), default all.
    let scales: Option<Vec<f64>> = std::env::var("REPRISE_TUNE_SCALES")
        .ok()
        .map(|v| v.split(',').map(|x| x.trim().parse().unwrap()).collect());
    // Only these initialisations (REPRISE_TUNE_INITS=baseline,partial), default all.
    let inits =
        std::env::var("REPRISE_TUNE_INITS").unwrap_or_else(|_| "baseline,partial,full".into());
    println!(
        "dataset,task,init,k,estimator,nu,prior_var,combine,scale,epsilon,seed,start,final,mean_curve,it95,random_std"
    );
    // Every run's reward-of-the-mean curve as well, one CSV row per run, to this file.
    let mut curves = std::env::var("REPRISE_TUNE_CURVES")
        .ok()
        .map(|p| std::io::BufWriter::new(std::fs::File::create(p).unwrap()));
    let tasks: Vec<&Task> = if eight {
        VALIDATION.iter().chain(VALIDATION_MORE.iter()).collect()
    } else {
        VALIDATION.iter().collect()
    };
    for d in Dataset::ALL {
        if !only.contains(&d.to_string()) {
            continue;
        }
        for &task in &tasks {
            let target = validation_target(d, task);
            for setting in settings_of(d) {
                if !scales.as_ref().is_none_or(|v| v.contains(&setting.scale))
                    || !inits.contains(&setting.init.to_string())
                {
                    continue;
                }
                for seed in first..first + seeds {
                    let setup = setup(d, task, target, &setting, iterations, seed);
                    let state = experiment::run(&setup, None, |_| {}).unwrap().state;
                    let fin = state.final_reward.unwrap();
                    let curve: f64 = state.records.iter().map(|r| r.reward_of_mean).sum::<f64>()
                        / state.records.len() as f64;
                    let it95 = iterations_to_95(&state.records, fin).unwrap_or(iterations);
                    if let Some(out) = curves.as_mut() {
                        use std::io::Write;
                        let r: Vec<String> = state
                            .records
                            .iter()
                            .map(|r| format!("{:.5}", r.reward_of_mean))
                            .collect();
                        writeln!(
                            out,
                            "{d},{},{:?},{},{},{},{seed},{fin:.5},{},{}",
                            task.id,
                            setting.init,
                            setting.k,
                            setting.scale,
                            setting.epsilon,
                            r.join(";"),
                            setting.random_std
                        )
                        .unwrap();
                        out.flush().unwrap();
                    }
                    let (kind, nu, var) = match setting.estimator {
                        CovarianceEstimator::MaximumLikelihood { .. } => ("ml", 0.0, 0.0),
                        CovarianceEstimator::InverseWishart {
                            prior_weight,
                            prior_variance,
                        } => ("niw", prior_weight, prior_variance),
                    };
                    println!(
                        "{d},{},{:?},{},{kind},{nu},{var},{},{},{},{seed},{:.5},{fin:.5},{curve:.5},{it95},{}",
                        task.id,
                        setting.init,
                        setting.k,
                        combine_label(setting.combine),
                        setting.scale,
                        setting.epsilon,
                        state.records[0].reward_of_mean,
                        setting.random_std,
                    );
                }
            }
        }
    }
}
