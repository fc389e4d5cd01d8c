//! Where episodic REPS stops: the core's REPS update ([`reprise_core::reps::update`], the learner's)
//! on the toy via-point task of `clients/python/toy_via_point.py` (8 weights, optimum 0) and on
//! standard functions (sphere, ellipsoid of condition 1e4, Rosenbrock) of 8, 15 and 30 dimensions,
//! at the toy's settings (20 samples per iteration, KL bound 0.5, covariance floor 1e-8).
//! Each iteration records the objective at the search mean, the effective sample size of the
//! REPS weights (`1 / sum p_i^2`, `p_i ∝ exp((R_i - R_max) / eta)`) and the search covariance's
//! smallest and largest eigenvalues.
//!
//! ```text
//! cargo run --release -p reprise-sim --example reps_stall -- OUT_DIR [SEEDS]
//! ```
//!
//! Writes `OUT_DIR/reps-stall.csv` (every iteration of every run) and prints, per task, the median
//! over the seeds of the final objective at the mean and of the covariance's largest eigenvalue, and
//! the iteration after which the objective improved by less than 1e-3 of its start over 10 iterations
//! (where it stalls). Beside them, the core's CMA-ES ([`reprise_core::cmaes`]) from the same
//! start: `f(mean)` at the same budget and 20 samples per update, and, with its default population,
//! the evaluations until a sample reaches `f >= -1e-8` (`OUT_DIR/cmaes-evals.csv`, which
//! `host-sim/examples/cmaes_vs_pycma.py` compares with pycma's).

use nalgebra::{SMatrix, SVector};
use reprise_core::cmaes::{CmaEs, CmaParams, default_population};
use reprise_core::{MvNormal, Rng, reps};
use std::fmt::Write as _;

const SAMPLES: usize = 20;
const ITERATIONS: usize = 41; // 41 x 20 = 820 evaluations, the toy's budget
const EPSILON: f64 = 0.5;
const FLOOR: f64 = 1e-8;
/// The blending weight of the candidate remedy ([`run`]).
const BLEND: f64 = 0.2;

/// The toy's via-point task (8 weights: 2 joints x 4 basis functions): minus the squared
/// distances of the ProMP's positions at phases 0, 0.5, 1 to the start, via-point and end.
fn toy(w: &[f64]) -> f64 {
    const B: usize = 4;
    let psi = |z: f64| {
        let h = 1.0 / (B - 1) as f64;
        let g: Vec<f64> = (0..B)
            .map(|b| (-(z - b as f64 / (B - 1) as f64).powi(2) / (2.0 * h * h)).exp())
            .collect();
        let s: f64 = g.iter().sum();
        g.into_iter().map(|x| x / s).collect::<Vec<_>>()
    };
    let mut cost = 0.0;
    for (z, target) in [(0.0, [0.0, 0.0]), (0.5, [0.8, -0.5]), (1.0, [0.3, 0.4])] {
        let p = psi(z);
        for (j, t) in target.iter().enumerate() {
            let q: f64 = (0..B).map(|b| p[b] * w[j * B + b]).sum();
            cost += (q - t).powi(2);
        }
    }
    -cost
}

fn sphere(x: &[f64]) -> f64 {
    -x.iter().map(|v| v * v).sum::<f64>()
}

fn ellipsoid(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    -x.iter()
        .enumerate()
        .map(|(i, v)| 1e4f64.powf(i as f64 / (n - 1.0)) * v * v)
        .sum::<f64>()
}

fn rosenbrock(x: &[f64]) -> f64 {
    -x.windows(2)
        .map(|p| 100.0 * (p[1] - p[0] * p[0]).powi(2) + (1.0 - p[0]).powi(2))
        .sum::<f64>()
}

/// One run: `(iteration, f(mean), ess, eig_min, eig_max)` per iteration.
/// `beta` < 1 blends each update's covariance with the previous one, `(1 - beta) Sigma +
/// beta Sigma_REPS` (a candidate remedy, measured here only; 1 is the paper's REPS).
fn run<const D: usize>(
    f: fn(&[f64]) -> f64,
    start: f64,
    var: f64,
    seed: u64,
    beta: f64,
) -> Vec<[f64; 5]> {
    let mut mean = SVector::<f64, D>::repeat(start);
    let mut cov = SMatrix::<f64, D, D>::identity() * var;
    let mut rng = Rng::from_seed(seed);
    let mut out = Vec::new();
    for it in 0..ITERATIONS {
        let (lo, hi) = eigen_range(&cov);
        let at_mean = f(mean.as_slice());
        let Ok(dist) = MvNormal::new(mean, &cov) else {
            break;
        };
        let samples: Vec<SVector<f64, D>> = (0..SAMPLES).map(|_| dist.sample(&mut rng)).collect();
        let returns: Vec<f64> = samples.iter().map(|s| f(s.as_slice())).collect();
        let Ok(step) = reps::update(&samples, &returns, EPSILON, FLOOR) else {
            break;
        };
        let best = returns.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let w: Vec<f64> = returns
            .iter()
            .map(|r| ((r - best) / step.eta).exp())
            .collect();
        let sw: f64 = w.iter().sum();
        let ess = if step.eta.is_finite() {
            sw * sw / w.iter().map(|x| x * x).sum::<f64>()
        } else {
            SAMPLES as f64
        };
        out.push([it as f64, at_mean, ess, lo, hi]);
        mean = step.mean;
        cov = if beta < 1.0 {
            cov * (1.0 - beta) + step.cov * beta
        } else {
            step.cov
        };
    }
    out
}

/// The smallest and largest eigenvalue of a symmetric matrix (the core's Jacobi decomposition).
fn eigen_range<const D: usize>(m: &SMatrix<f64, D, D>) -> (f64, f64) {
    let Some((d, _)) = reprise_core::linalg::symmetric_eigen(m) else {
        return (f64::NAN, f64::NAN);
    };
    (
        d.iter().copied().fold(f64::INFINITY, f64::min),
        d.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    )
}

/// CMA-ES ([`reprise_core::cmaes`]) from the same start, `lambda` samples per update: `f(mean)`
/// after `budget` evaluations (whole updates), and the evaluations, counted in whole updates, until
/// the best sample of an update reaches `target` (`None`: not within `max_evals`).
fn run_cmaes<const D: usize>(
    f: fn(&[f64]) -> f64,
    start: f64,
    var: f64,
    seed: u64,
    lambda: usize,
    budget: usize,
    (target, max_evals): (f64, usize),
) -> (f64, Option<usize>) {
    let Ok(params) = CmaParams::new(D, lambda) else {
        return (f64::NAN, None);
    };
    let cov = SMatrix::<f64, D, D>::identity() * var;
    let Ok(mut es) = CmaEs::from_gaussian(SVector::<f64, D>::repeat(start), &cov) else {
        return (f64::NAN, None);
    };
    let mut rng = Rng::from_seed(seed);
    let (mut at_budget, mut reached) = (f64::NAN, None);
    let mut evals = 0;
    while evals < max_evals.max(budget) {
        if evals >= budget && at_budget.is_nan() {
            at_budget = f(es.mean.as_slice());
        }
        let Ok(dist) = MvNormal::new(es.mean, &es.search_covariance()) else {
            break;
        };
        let samples: Vec<SVector<f64, D>> = (0..lambda).map(|_| dist.sample(&mut rng)).collect();
        let returns: Vec<f64> = samples.iter().map(|s| f(s.as_slice())).collect();
        evals += lambda;
        if reached.is_none() && returns.iter().any(|&r| r >= target) {
            reached = Some(evals);
            if evals >= budget {
                break;
            }
        }
        if es.update(&samples, &returns, &params).is_err() {
            break;
        }
    }
    if at_budget.is_nan() {
        at_budget = f(es.mean.as_slice());
    }
    (at_budget, reached)
}

type Task = (&'static str, fn(&[f64]) -> f64, usize, f64, f64);

fn runs(task: &Task, seed: u64, beta: f64) -> Vec<[f64; 5]> {
    let (_, f, d, start, var) = *task;
    match d {
        8 => run::<8>(f, start, var, seed, beta),
        15 => run::<15>(f, start, var, seed, beta),
        30 => run::<30>(f, start, var, seed, beta),
        _ => unreachable!("dimensions 8, 15, 30"),
    }
}

/// [`run_cmaes`] for a task: at the toy's budget with its 20 samples, and to `1e-8` with the
/// default population.
fn cmaes_runs(task: &Task, seed: u64) -> ((f64, Option<usize>), (f64, Option<usize>)) {
    let (_, f, d, start, var) = *task;
    let budget = ITERATIONS * SAMPLES;
    let to_target = (-1e-8, 200_000);
    let none = (f64::NAN, 0);
    match d {
        8 => (
            run_cmaes::<8>(f, start, var, seed, SAMPLES, budget, none),
            run_cmaes::<8>(f, start, var, seed, default_population(8), 0, to_target),
        ),
        15 => (
            run_cmaes::<15>(f, start, var, seed, SAMPLES, budget, none),
            run_cmaes::<15>(f, start, var, seed, default_population(15), 0, to_target),
        ),
        30 => (
            run_cmaes::<30>(f, start, var, seed, SAMPLES, budget, none),
            run_cmaes::<30>(f, start, var, seed, default_population(30), 0, to_target),
        ),
        _ => unreachable!("dimensions 8, 15, 30"),
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = std::path::PathBuf::from(args.next().ok_or("usage: reps_stall OUT_DIR [SEEDS]")?);
    let seeds: u64 = args.next().map_or(Ok(20), |s| s.parse())?;
    // the toy's start (mean 0, variance 0.25); the functions from mean 1 (Rosenbrock from 0),
    // standard deviation 0.5
    let mut tasks: Vec<Task> = vec![("toy", toy, 8, 0.0, 0.25)];
    for d in [8, 15, 30] {
        tasks.push(("sphere", sphere, d, 1.0, 0.25));
        tasks.push(("ellipsoid", ellipsoid, d, 1.0, 0.25));
        tasks.push(("rosenbrock", rosenbrock, d, 0.0, 0.25));
    }
    let mut csv = String::from("task,dim,beta,seed,iteration,f_mean,ess,eig_min,eig_max\n");
    println!(
        "| task | dim | f(mean) at 0 | f(mean) after {} evaluations | ESS at the end | largest eigenvalue at the end | stalls after iteration | f(mean), covariance blended (beta 0.2) | f(mean), CMA-ES, same budget | CMA-ES evaluations to 1e-8 (default population) |",
        ITERATIONS * SAMPLES
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let mut evals_csv = String::from("task,dim,seed,lambda,evaluations_to_1e-8\n");
    for task in &tasks {
        let (name, _, d, ..) = *task;
        let mut finals = Vec::new();
        let mut starts = Vec::new();
        let mut ess = Vec::new();
        let mut eig = Vec::new();
        let mut stalls = Vec::new();
        let mut blend_finals = Vec::new();
        let mut cma_finals = Vec::new();
        let mut cma_evals = Vec::new();
        for seed in 1..=seeds {
            let ((at_budget, _), (_, reached)) = cmaes_runs(task, seed);
            cma_finals.push(at_budget);
            // a run that never reaches 1e-8 counts as infinitely long (the median stays defined
            // while fewer than half fail)
            cma_evals.push(reached.map_or(f64::INFINITY, |e| e as f64));
            let _ = writeln!(
                evals_csv,
                "{name},{d},{seed},{},{}",
                default_population(d),
                reached.map_or(String::from("none"), |e| e.to_string())
            );
            let r = runs(task, seed, 1.0);
            let blended = runs(task, seed, BLEND);
            for (beta, rows) in [(1.0, &r), (BLEND, &blended)] {
                for row in rows {
                    let _ = writeln!(
                        csv,
                        "{name},{d},{beta},{seed},{},{:e},{:.3},{:e},{:e}",
                        row[0], row[1], row[2], row[3], row[4]
                    );
                }
            }
            blend_finals.push(blended[blended.len() - 1][1]);
            let (first, last) = (r[0], r[r.len() - 1]);
            starts.push(first[1]);
            finals.push(last[1]);
            ess.push(last[2]);
            eig.push(last[4]);
            // the first iteration after which 10 more improve f(mean) by < 1e-3 of the start's gap
            let gap = first[1].abs().max(1e-300);
            let stall = (0..r.len().saturating_sub(10))
                .find(|&i| (r[i + 10][1] - r[i][1]).abs() < 1e-3 * gap)
                .map_or(r.len() as f64, |i| i as f64);
            stalls.push(stall);
        }
        println!(
            "| {name} | {d} | {:.3e} | {:.3e} | {:.1} | {:.2e} | {:.0} | {:.3e} | {:.3e} | {:.0} |",
            median(starts),
            median(finals),
            median(ess),
            median(eig),
            median(stalls),
            median(blend_finals),
            median(cma_finals),
            median(cma_evals)
        );
    }
    std::fs::create_dir_all(&out)?;
    std::fs::write(out.join("reps-stall.csv"), csv)?;
    std::fs::write(out.join("cmaes-evals.csv"), evals_csv)?;
    // the figure: median over the seeds of log10 of the largest eigenvalue, per iteration
    let mut series = Vec::new();
    for (i, task) in tasks.iter().filter(|t| t.0 != "rosenbrock").enumerate() {
        for (beta, dashed) in [(1.0, false), (BLEND, true)] {
            let per_seed: Vec<Vec<[f64; 5]>> = (1..=seeds).map(|s| runs(task, s, beta)).collect();
            let n = per_seed.iter().map(Vec::len).min().unwrap_or(0);
            let y: Vec<f64> = (0..n)
                .map(|it| median(per_seed.iter().map(|r| r[it][4].log10()).collect()))
                .collect();
            series.push(reprise_sim::plot::Series {
                label: format!(
                    "{} {}{}",
                    task.0,
                    task.2,
                    if dashed { ", blended 0.2" } else { "" }
                ),
                color: reprise_sim::plot::PALETTE[i % reprise_sim::plot::PALETTE.len()],
                x: (0..n).map(|v| v as f64).collect(),
                mean: y,
                std: None,
                dashed,
            });
        }
    }
    let svg = reprise_sim::plot::line_chart_svg(
        "REPS (20 samples, KL 0.5): the search covariance collapses",
        "iteration",
        "log10 largest eigenvalue (median of 20 seeds)",
        &series,
        (900, 560),
    )?;
    reprise_sim::io::atomic::write(&out.join("reps-stall.svg"), svg.as_bytes())?;
    Ok(())
}
