//! Where REPS stops on the pusher: the search distribution of the protocol's own runs, per
//! iteration, beside CMA-ES's from the same starts.
//!
//! The runs are the large-library sweep's cells (`reprise sweep --preset large`, dataset A): the
//! baseline and full transfer with k = 2, for the given targets and repeats, with the cells' own
//! set-ups and seeds (`eval::sweep::cells`), started by `eval::experiment::initial` and learned by
//! `learn::episodic::run` on `eval::experiment::SimObjective` — the code path of `reprise learn`
//! and of the sweep, with the shipped defaults (200 iterations of 60 samples, KL bound 0.5). The
//! objective is wrapped only to keep each iteration's returns. Every run's rewards of the mean and
//! its final reward are compared bit for bit with the committed packs (`docs/results/paper/large`
//! for REPS, `docs/results/cmaes/large` for CMA-ES); a mismatch is an error.
//!
//! Per iteration `i`, of the covariance `Sigma_i` that iteration sampled from (18 x 18): its
//! eigenvalues (smallest, quartiles, largest), trace and the differential entropy
//! `H = (D (1 + ln 2 pi) + ln det Sigma_i) / 2`; the effective sample size of the update's weights,
//! `ESS = 1 / sum p_j^2` with `p_j ∝ exp((R_j - R_max) / eta_i)` for REPS (the weights of
//! `reprise_core::reps`), and CMA-ES's `mu_eff` of its positive recombination weights; for CMA-ES
//! also the step size `sigma` and the extreme eigenvalues of its matrix `C` (`Sigma = sigma^2 C`).
//!
//! With `--blend BETA` it also runs REPS with the covariance shrunk towards the previous one,
//! `Sigma' = (1 - BETA) Sigma + BETA Sigma_REPS` (a remedy measured here only; the learner has no
//! such option), by the learner's own sampling (stream `(seed, i)`) and `reps::update`; `BETA = 1`
//! would reproduce the paper's REPS.
//!
//! ```text
//! cargo run --release -p reprise-sim --example pusher_stall -- OUT_DIR [--targets 1,3,7] [--repeats 2] [--blend 0.2]
//! cargo run --release -p reprise-sim --example pusher_stall -- OUT_DIR --report-only
//! ```
//!
//! Writes `OUT_DIR/pusher-stall.csv` (one row per iteration of every run), the figures
//! `pusher-stall-eig.svg` (log10 of the largest and smallest eigenvalue), `pusher-stall-ess.svg`
//! and `pusher-stall-reward.svg` (medians over the runs of a setting), and prints a table per
//! setting; `--report-only` makes the table and figures again from `OUT_DIR/pusher-stall.csv`
//! (also from the runs a measurement cut off had finished).

use anyhow::{Context, Result, bail, ensure};
use nalgebra::SMatrix;
use reprise_core::cmaes::CmaParams;
use reprise_core::{MvNormal, Rng, reps};
use reprise_sim::eval::experiment::{self, Init, SimObjective};
use reprise_sim::eval::sweep::result::{CellResult, unpack};
use reprise_sim::eval::sweep::{self, Overrides, Plan, Preset};
use reprise_sim::learn::Algorithm;
use reprise_sim::learn::episodic::{self, Objective, Outcome, State};
use reprise_sim::sim::dataset::Dataset;
use reprise_sim::{HostWeights, WEIGHTS};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

type Cov = SMatrix<f64, WEIGHTS, WEIGHTS>;
/// The runs of each (learner, setting), in the order they were made.
type Runs = Vec<((String, &'static str), Vec<Row>)>;

/// The simulated objective, keeping the costs of its last batch.
struct Traced {
    inner: SimObjective,
    last: Mutex<Vec<f64>>,
}

impl Objective<WEIGHTS> for Traced {
    fn evaluate(&self, ws: &[HostWeights]) -> Vec<Outcome> {
        let out = self.inner.evaluate(ws);
        if let Ok(mut last) = self.last.lock() {
            *last = out.iter().map(|o| o.cost).collect();
        }
        out
    }
}

/// One iteration's trace.
#[derive(Clone, Copy)]
struct Row {
    iteration: usize,
    reward_of_mean: f64,
    best_sample: f64,
    eta: f64,
    kl: f64,
    ess: f64,
    eig: [f64; 5],
    trace: f64,
    entropy: f64,
    /// CMA-ES: step size and the extreme eigenvalues of `C` (NaN for REPS).
    sigma: f64,
    c_min: f64,
    c_max: f64,
}

/// Smallest, quartiles and largest eigenvalue, the trace and the entropy of a covariance.
fn spectrum(cov: &Cov) -> Result<([f64; 5], f64, f64)> {
    let (d, _) =
        reprise_core::linalg::symmetric_eigen(cov).context("eigenvalues of the covariance")?;
    let mut e: Vec<f64> = d.iter().copied().collect();
    e.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let x = p * (e.len() - 1) as f64;
        let (lo, hi) = (x.floor() as usize, x.ceil() as usize);
        e[lo] + (x - lo as f64) * (e[hi] - e[lo])
    };
    let log_det: f64 = e.iter().map(|v| v.ln()).sum();
    let n = e.len() as f64;
    let entropy = 0.5 * (n * (1.0 + (2.0 * std::f64::consts::PI).ln()) + log_det);
    Ok((
        [q(0.0), q(0.25), q(0.5), q(0.75), q(1.0)],
        cov.trace(),
        entropy,
    ))
}

/// ESS of REPS's weights for returns `r` at temperature `eta`.
fn ess(r: &[f64], eta: f64) -> f64 {
    if !eta.is_finite() {
        return r.len() as f64;
    }
    let best = r.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let w: Vec<f64> = r.iter().map(|x| ((x - best) / eta).exp()).collect();
    let s: f64 = w.iter().sum();
    s * s / w.iter().map(|x| x * x).sum::<f64>()
}

fn cov_of(state: &State) -> Result<Cov> {
    state.cov::<WEIGHTS>()
}

/// One cell through the shipped loop, traced.
fn trace_cell(setup: &experiment::Setup) -> Result<(Vec<Row>, State)> {
    let skills = setup.skills()?;
    let (init, _) = experiment::initial(setup, skills)?;
    let objective = Traced {
        inner: SimObjective::new(setup.dataset, setup.target_descriptor(skills)?),
        last: Mutex::new(Vec::new()),
    };
    let mu_eff = CmaParams::new(WEIGHTS, setup.samples)
        .map_err(|e| anyhow::anyhow!("CMA-ES parameters: {e:?}"))?
        .mu_eff;
    let mut sampled = init.cov;
    let mut sampled_cma: Option<(f64, Cov)> = None;
    if setup.learner == Algorithm::CmaEs {
        let es = reprise_core::CmaEs::from_gaussian(init.mean, &init.cov)
            .map_err(|e| anyhow::anyhow!("CMA-ES start: {e:?}"))?;
        sampled_cma = Some((es.sigma, es.c));
    }
    let mut rows = Vec::new();
    let mut error = None;
    let state = episodic::run(
        &objective,
        &init,
        &setup.config(),
        &setup.fingerprint(),
        None,
        |state| {
            let mut step = || -> Result<()> {
                let rec = state.records.last().context("no record")?;
                let costs = objective
                    .last
                    .lock()
                    .map_err(|_| anyhow::anyhow!("poisoned"))?
                    .clone();
                let returns: Vec<f64> = costs[..setup.samples].iter().map(|c| -c).collect();
                let (eig, trace, entropy) = spectrum(&sampled)?;
                let (sigma, c_min, c_max, w_ess) = match sampled_cma {
                    Some((s, c)) => {
                        let (ce, ..) = spectrum(&c)?;
                        (s, ce[0], ce[4], mu_eff)
                    }
                    None => (f64::NAN, f64::NAN, f64::NAN, ess(&returns, rec.eta)),
                };
                rows.push(Row {
                    iteration: rec.iteration,
                    reward_of_mean: rec.reward_of_mean,
                    best_sample: rec.best_sample,
                    eta: rec.eta,
                    kl: rec.kl,
                    ess: w_ess,
                    eig,
                    trace,
                    entropy,
                    sigma,
                    c_min,
                    c_max,
                });
                sampled = cov_of(state)?;
                if let Some(ck) = &state.cmaes {
                    let c = Cov::from_fn(|i, j| ck.c[i][j]);
                    sampled_cma = Some((ck.sigma, c));
                }
                Ok(())
            };
            if let Err(e) = step()
                && error.is_none()
            {
                error = Some(e);
            }
        },
    )?;
    if let Some(e) = error {
        return Err(e);
    }
    Ok((rows, state))
}

/// REPS with the covariance blended towards the previous one (`beta` in (0, 1]), sampled as the
/// learner samples; the reward of the mean per iteration is the objective's at the mean.
fn trace_blended(setup: &experiment::Setup, beta: f64) -> Result<Vec<Row>> {
    let skills = setup.skills()?;
    let (init, _) = experiment::initial(setup, skills)?;
    let objective = SimObjective::new(setup.dataset, setup.target_descriptor(skills)?);
    let config = setup.config();
    let (mut mean, mut cov) = (init.mean, init.cov);
    let mut rows = Vec::new();
    for it in 0..config.iterations {
        let dist = MvNormal::new(mean, &cov).map_err(|e| anyhow::anyhow!("iteration {it}: {e}"))?;
        let mut rng = Rng::with_stream(config.seed, it as u64);
        let mut batch: Vec<HostWeights> =
            (0..config.samples).map(|_| dist.sample(&mut rng)).collect();
        batch.push(mean);
        let out = objective.evaluate(&batch);
        let returns: Vec<f64> = out[..config.samples].iter().map(|o| -o.cost).collect();
        let step = reps::update(
            &batch[..config.samples],
            &returns,
            config.epsilon,
            config.floor,
        )
        .map_err(|e| anyhow::anyhow!("iteration {it}: {e}"))?;
        let (eig, trace, entropy) = spectrum(&cov)?;
        rows.push(Row {
            iteration: it,
            reward_of_mean: -out[config.samples].cost,
            best_sample: returns.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            eta: step.eta,
            kl: step.kl,
            ess: ess(&returns, step.eta),
            eig,
            trace,
            entropy,
            sigma: f64::NAN,
            c_min: f64::NAN,
            c_max: f64::NAN,
        });
        mean = step.mean;
        cov = cov * (1.0 - beta) + step.cov * beta;
    }
    Ok(rows)
}

/// The committed pack's results by cell id.
fn pack(path: &Path) -> Result<HashMap<String, CellResult>> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let mut out = HashMap::new();
    for line in unpack(&bytes).with_context(|| path.display().to_string())? {
        let r = CellResult::parse(&line)?;
        out.insert(r.cell.clone(), r);
    }
    Ok(out)
}

/// Where the reward of the mean flattens: the first iteration whose reward of the mean closes 95 %
/// of the gap between the start and the last iteration (the paper's "slope" criterion, as
/// `episodic::iterations_to_95`); the last iteration when the run got worse.
fn flattens(rows: &[Row]) -> usize {
    let (Some(first), Some(last)) = (rows.first(), rows.last()) else {
        return 0;
    };
    let goal = first.reward_of_mean + 0.95 * (last.reward_of_mean - first.reward_of_mean);
    if last.reward_of_mean <= first.reward_of_mean {
        return rows.len() - 1;
    }
    rows.iter()
        .position(|r| r.reward_of_mean >= goal)
        .unwrap_or(rows.len() - 1)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

struct Args {
    out: PathBuf,
    targets: Vec<i64>,
    repeats: usize,
    blend: Option<f64>,
    /// Only the table and figures, from `OUT_DIR/pusher-stall.csv`.
    report_only: bool,
}

fn args() -> Result<Args> {
    let mut it = std::env::args().skip(1);
    let usage = "usage: pusher_stall OUT_DIR [--targets 1,3,7] [--repeats 2] [--blend BETA] [--report-only]";
    let out = PathBuf::from(it.next().context(usage)?);
    let mut a = Args {
        out,
        targets: vec![1, 3, 7],
        repeats: 2,
        blend: None,
        report_only: false,
    };
    while let Some(flag) = it.next() {
        if flag == "--report-only" {
            a.report_only = true;
            continue;
        }
        let v = it
            .next()
            .with_context(|| format!("{flag} needs a value; {usage}"))?;
        match flag.as_str() {
            "--targets" => {
                a.targets = v
                    .split(',')
                    .map(|t| t.parse().with_context(|| format!("--targets {v}")))
                    .collect::<Result<_>>()?;
            }
            "--repeats" => a.repeats = v.parse().with_context(|| format!("--repeats {v}"))?,
            "--blend" => {
                let b: f64 = v.parse().with_context(|| format!("--blend {v}"))?;
                ensure!(b > 0.0 && b <= 1.0, "--blend must be in (0, 1], got {v}");
                a.blend = Some(b);
            }
            _ => bail!("unknown argument {flag}; {usage}"),
        }
    }
    Ok(a)
}

const HEADER: &str = "learner,setting,target,repeat,cell,iteration,reward_of_mean,best_sample,eta,kl,ess,eig_min,eig_q25,eig_median,eig_q75,eig_max,trace,entropy,sigma,c_eig_min,c_eig_max\n";

/// The runs of a CSV this example wrote, grouped by (learner, setting) in the order they appear.
fn read_csv(path: &Path) -> Result<Runs> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut runs: Runs = Vec::new();
    for (n, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        ensure!(
            f.len() == 21,
            "{}: row {} has {} fields, not 21",
            path.display(),
            n + 1,
            f.len()
        );
        let num = |i: usize| -> Result<f64> {
            f[i].parse()
                .with_context(|| format!("{}: row {}, column {}", path.display(), n + 1, i + 1))
        };
        let setting = match f[1] {
            "baseline" => "baseline",
            "full k=2" => "full k=2",
            other => bail!(
                "{}: row {}: unknown setting {other:?}",
                path.display(),
                n + 1
            ),
        };
        let row = Row {
            iteration: f[5]
                .parse()
                .with_context(|| format!("{}: row {}, column 6", path.display(), n + 1))?,
            reward_of_mean: num(6)?,
            best_sample: num(7)?,
            eta: num(8)?,
            kl: num(9)?,
            ess: num(10)?,
            eig: [num(11)?, num(12)?, num(13)?, num(14)?, num(15)?],
            trace: num(16)?,
            entropy: num(17)?,
            sigma: num(18)?,
            c_min: num(19)?,
            c_max: num(20)?,
        };
        let key = (f[0].to_string(), setting);
        match runs.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(row),
            None => runs.push((key, vec![row])),
        }
    }
    Ok(runs)
}

fn main() -> Result<()> {
    let a = args()?;
    if a.report_only {
        return report(&a.out, &read_csv(&a.out.join("pusher-stall.csv"))?);
    }
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let packs = [
        (
            Algorithm::Reps,
            pack(&repo.join("docs/results/paper/large/results.jsonl.gz"))?,
        ),
        (
            Algorithm::CmaEs,
            pack(&repo.join("docs/results/cmaes/large/results.jsonl.gz"))?,
        ),
    ];
    std::fs::create_dir_all(&a.out)?;
    let mut csv = String::from(HEADER);
    // (learner label, setting) -> runs
    let mut runs: Runs = Vec::new();
    // each learner's cells of the plan: the same ids and seeds, in the same order
    let mut plans = Vec::new();
    for (learner, _) in &packs {
        let o = Overrides {
            repeats: Some(a.repeats as i64),
            targets: Some(a.targets.clone()),
            learner: Some(*learner),
            ..Overrides::default()
        };
        plans.push(sweep::cells(&Plan::new(Preset::Large, &[Dataset::A], &o)?)?);
    }
    // cell by cell, every learner on it, so that a measurement cut off holds both
    for i in 0..plans[0].len() {
        for ((learner, committed), cells) in packs.iter().zip(&plans) {
            let cell = &cells[i];
            ensure!(cell.id == plans[0][i].id, "the learners' plans differ");
            let setting = match (cell.setup.init, cell.setup.k) {
                (Init::Baseline, _) => "baseline",
                (Init::Full, 2) => "full k=2",
                _ => continue,
            };
            let start = std::time::Instant::now();
            let (rows, state) = trace_cell(&cell.setup)?;
            let want = committed
                .get(&cell.id)
                .with_context(|| format!("cell {} is not in the committed pack", cell.id))?;
            let got: Vec<f64> = state.records.iter().map(|r| r.reward_of_mean).collect();
            ensure!(
                got.iter()
                    .map(|x| x.to_bits())
                    .eq(want.reward_of_mean.iter().map(|x| x.to_bits()))
                    && state.final_reward.map(f64::to_bits) == Some(want.final_reward.to_bits()),
                "cell {} ({learner}): the traced run differs from the committed pack",
                cell.id
            );
            eprintln!(
                "{} {learner}: final {:.4} (= the pack), {:.0} s",
                cell.id,
                want.final_reward,
                start.elapsed().as_secs_f64()
            );
            let mut labelled = vec![(learner.name().to_string(), rows)];
            if let (Some(beta), Algorithm::Reps) = (a.blend, learner) {
                let b = trace_blended(&cell.setup, beta)?;
                eprintln!(
                    "{} reps blended {beta}: last reward of the mean {:.4}",
                    cell.id,
                    b.last().map_or(f64::NAN, |r| r.reward_of_mean)
                );
                labelled.push((format!("reps-blend-{beta}"), b));
            }
            for (label, rows) in labelled {
                for r in &rows {
                    let _ = writeln!(
                        csv,
                        "{label},{setting},{},{},{},{},{:e},{:e},{:e},{:e},{:.3},{:e},{:e},{:e},{:e},{:e},{:e},{:.4},{:e},{:e},{:e}",
                        cell.setup
                            .target
                            .task()
                            .map_or_else(|| "path".to_string(), |t| t.to_string()),
                        cell.repeat,
                        cell.id,
                        r.iteration,
                        r.reward_of_mean,
                        r.best_sample,
                        r.eta,
                        r.kl,
                        r.ess,
                        r.eig[0],
                        r.eig[1],
                        r.eig[2],
                        r.eig[3],
                        r.eig[4],
                        r.trace,
                        r.entropy,
                        r.sigma,
                        r.c_min,
                        r.c_max
                    );
                }
                // written after every run, so that a long measurement cut off keeps what it has
                std::fs::write(a.out.join("pusher-stall.csv"), &csv)?;
                match runs
                    .iter_mut()
                    .find(|(k, _)| *k == (label.clone(), setting))
                {
                    Some((_, v)) => v.extend(rows),
                    None => runs.push(((label, setting), rows)),
                }
            }
        }
    }
    report(&a.out, &runs)
}

/// Medians over the runs of a setting per iteration, the table and the figures.
fn report(out: &Path, runs: &[((String, &'static str), Vec<Row>)]) -> Result<()> {
    println!(
        "| learner | setting | iteration | reward of the mean | ESS (of 60) | log10 largest eigenvalue | log10 smallest | entropy |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let per_it = |rows: &[Row], it: usize, f: fn(&Row) -> f64| {
        median(rows.iter().filter(|r| r.iteration == it).map(f).collect())
    };
    let mut eig = Vec::new();
    let mut ess_series = Vec::new();
    let mut reward = Vec::new();
    for (i, ((label, setting), rows)) in runs.iter().enumerate() {
        let n = rows.iter().map(|r| r.iteration + 1).max().unwrap_or(0);
        for it in [0, 5, 10, 15, 20, 30, 50, 100, 199]
            .into_iter()
            .filter(|&x| x < n)
        {
            println!(
                "| {label} | {setting} | {it} | {:.4} | {:.1} | {:.2} | {:.2} | {:.1} |",
                per_it(rows, it, |r| r.reward_of_mean),
                per_it(rows, it, |r| r.ess),
                per_it(rows, it, |r| r.eig[4].log10()),
                per_it(rows, it, |r| r.eig[0].log10()),
                per_it(rows, it, |r| r.entropy),
            );
        }
        let x: Vec<f64> = (0..n).map(|v| v as f64).collect();
        let color = reprise_sim::plot::PALETTE[i % reprise_sim::plot::PALETTE.len()];
        let series = |name: &str, f: fn(&Row) -> f64, dashed: bool| reprise_sim::plot::Series {
            label: format!("{label} {setting}{name}"),
            color,
            x: x.clone(),
            mean: (0..n).map(|it| per_it(rows, it, f)).collect(),
            std: None,
            dashed,
        };
        eig.push(series(", largest", |r| r.eig[4].log10(), false));
        eig.push(series(", smallest", |r| r.eig[0].log10(), true));
        ess_series.push(series("", |r| r.ess, false));
        reward.push(series("", |r| r.reward_of_mean, false));
    }
    println!();
    println!(
        "| learner | setting | runs | 95 % of the reward's gain at iteration | log10 largest eigenvalue: start, there, end | log10 smallest: start, there, end | ESS there | reward of the mean, last iteration |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for ((label, setting), rows) in runs {
        // one run per block of rows starting at iteration 0
        let mut split: Vec<&[Row]> = Vec::new();
        let mut from = 0;
        for i in 1..=rows.len() {
            if i == rows.len() || rows[i].iteration == 0 {
                split.push(&rows[from..i]);
                from = i;
            }
        }
        let at = |f: &dyn Fn(&[Row]) -> f64| median(split.iter().map(|r| f(r)).collect());
        let flat = flattens;
        println!(
            "| {label} | {setting} | {} | {:.0} | {:.2}, {:.2}, {:.2} | {:.2}, {:.2}, {:.2} | {:.1} | {:.4} |",
            split.len(),
            at(&|r| flat(r) as f64),
            at(&|r| r[0].eig[4].log10()),
            at(&|r| r[flat(r)].eig[4].log10()),
            at(&|r| r[r.len() - 1].eig[4].log10()),
            at(&|r| r[0].eig[0].log10()),
            at(&|r| r[flat(r)].eig[0].log10()),
            at(&|r| r[r.len() - 1].eig[0].log10()),
            at(&|r| r[flat(r)].ess),
            at(&|r| r[r.len() - 1].reward_of_mean),
        );
    }
    let size = (900, 560);
    reprise_sim::io::atomic::write(
        &out.join("pusher-stall-eig.svg"),
        reprise_sim::plot::line_chart_svg(
            "Pusher, dataset A: eigenvalues of the search covariance (median over runs)",
            "iteration",
            "log10 eigenvalue (largest solid, smallest dashed)",
            &eig,
            size,
        )?
        .as_bytes(),
    )?;
    reprise_sim::io::atomic::write(
        &out.join("pusher-stall-ess.svg"),
        reprise_sim::plot::line_chart_svg(
            "Pusher, dataset A: effective sample size of the update's weights (of 60)",
            "iteration",
            "ESS (median over runs; CMA-ES: mu_eff)",
            &ess_series,
            size,
        )?
        .as_bytes(),
    )?;
    reprise_sim::io::atomic::write(
        &out.join("pusher-stall-reward.svg"),
        reprise_sim::plot::line_chart_svg(
            "Pusher, dataset A: reward of the search mean (median over runs)",
            "iteration",
            "reward of the mean",
            &reward,
            size,
        )?
        .as_bytes(),
    )?;
    Ok(())
}
