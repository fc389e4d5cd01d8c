//! `reprise bench rollout`: the speed of the simulation; `reprise bench learner`: the learner's own
//! cost per sample.
//!
//! For each dataset (both, or `--dataset`), runs a fixed batch of [`BATCH`] rollouts of a library
//! skill (task 1 of the dataset: its mean and perturbations `mu + 0.02 xi`, seeded) in `--rounds`
//! rounds ([`ROUNDS`] by default), each one pass one at a time on the calling thread
//! (`ms_per_rollout` is the median over the batch of each rollout's best time) and one pass as a
//! parallel batch on a rayon pool of `--threads` threads (`rollouts_per_s`, the best pass). The passes alternate so that both see
//! the same spells of a shared machine. `speedup` is that throughput over the single-thread
//! throughput of the same batch measured the same way, `batch / best sequential pass`
//! (`sequential_rollouts_per_s`): whole passes against whole passes. Not the median (B's rollouts
//! that skip their approach are shorter than the rest, so the median understates the batch's
//! sequential time), and not the sum of each rollout's best time, which drops every preemption from
//! the sequential side only and so understates the speedup on a shared machine. It checks that the
//! parallel results are bit-identical to the sequential ones and prints, with `--json`, one JSON
//! object as its last line: the fields of the first dataset at the top level and every dataset's
//! under `datasets`.

use crate::HostWeights;
use crate::learn::{Config, Learner};
use crate::sim::dataset::{self, Dataset};
use crate::sim::rollout::{Fnv, Scene};
use anyhow::{Context, Result, bail};
use reprise_core::Rng;
use std::time::Instant;

/// Rollouts in the benchmark batch (default of `--batch`).
pub const BATCH: usize = 64;
/// Timed rounds of the sequential and the parallel batch (default of `--rounds`): on this 2-core VM
/// the same binary's best-of-5 two-thread speedup ranged 1.44-2.02 between runs a minute apart;
/// the best of 15 passes of each kind is the least disturbed estimate of what the code does
/// (docs/simulation.md, "Benchmarks").
pub const ROUNDS: usize = 15;
/// Rounds of `reprise bench learner` (best of each; one machine spell affects both loops alike).
pub const LEARNER_ROUNDS: usize = 5;

/// Arguments of `reprise bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    what: What,
}

#[derive(Debug, clap::Subcommand)]
enum What {
    /// Time 1250-tick rollouts: single-thread median and parallel throughput.
    Rollout(RolloutArgs),
    /// Time the learner alone (ask, tell, checkpoint) on the pusher's 18 weights, with an objective
    /// that returns at once: the in-process baseline of the protocol's overhead.
    Learner(LearnerArgs),
}

#[derive(Debug, clap::Args)]
struct LearnerArgs {
    /// Iterations.
    #[arg(long, default_value_t = 100)]
    iterations: usize,
    /// Samples per iteration.
    #[arg(long, default_value_t = 60)]
    samples: usize,
    /// Print a JSON object as the last line.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, clap::Args)]
struct RolloutArgs {
    /// Threads of the parallel batch (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Print a JSON object as the last line.
    #[arg(long)]
    json: bool,
    /// Rollouts in the batch.
    #[arg(long, default_value_t = BATCH)]
    batch: usize,
    /// Only this dataset (default: A, then B).
    #[arg(long)]
    dataset: Option<Dataset>,
    /// Timed rounds, each one sequential and one parallel pass over the batch (the best of each
    /// is kept).
    #[arg(long, default_value_t = ROUNDS)]
    rounds: usize,
}

/// Run `reprise bench`.
///
/// # Errors
/// When the library cannot be built, the thread pool cannot be made, or parallel results differ from
/// sequential ones.
pub fn run(args: Args) -> Result<()> {
    match args.what {
        What::Rollout(a) => rollout(a),
        What::Learner(a) => learner(&a),
    }
}

/// Microseconds per evaluated weight vector (the `S` samples and the mean of each iteration) of the
/// ask/tell loop with the return `-w_0^2`, with a checkpoint after every tell when `checkpoint` is
/// given (as `reprise learn` and `reprise serve` do).
fn learner_loop(args: &LearnerArgs, checkpoint: Option<&std::path::Path>) -> Result<f64> {
    let init = reprise_core::TransferInit {
        mean: HostWeights::zeros(),
        cov: nalgebra::SMatrix::identity() * 0.25,
    };
    let config = Config {
        iterations: args.iterations,
        samples: args.samples,
        epsilon: 0.5,
        floor: 1e-8,
        seed: 1,
        stop: None,
        learner: Default::default(),
    };
    let f = |w: &HostWeights| -w[0] * w[0];
    let t0 = Instant::now();
    let mut learner = Learner::new(&init, config, "bench")?;
    while let Some(ask) = learner.ask()? {
        learner.tell(&ask.evaluate(f))?;
        if let Some(p) = checkpoint {
            learner.save(p)?;
        }
    }
    let evaluations = args.iterations * (args.samples + 1) + 1;
    Ok(t0.elapsed().as_secs_f64() * 1e6 / evaluations as f64)
}

fn learner(args: &LearnerArgs) -> Result<()> {
    if args.iterations == 0 || args.samples < 2 {
        bail!("bench learner needs --iterations >= 1 and --samples >= 2");
    }
    let dir = tempfile::tempdir().context("cannot make a temporary folder")?;
    let ck = dir.path().join("checkpoint.json");
    // best of LEARNER_ROUNDS: the machine is shared
    let mut with = f64::INFINITY;
    let mut without = f64::INFINITY;
    for _ in 0..LEARNER_ROUNDS {
        without = without.min(learner_loop(args, None)?);
        with = with.min(learner_loop(args, Some(&ck))?);
    }
    say!(
        "learner on {} weights, {} iterations of {} samples: {without:.2} us per sample, \
         {with:.2} us with a checkpoint after every tell",
        crate::WEIGHTS,
        args.iterations,
        args.samples
    )?;
    if args.json {
        say!(
            "{}",
            serde_json::json!({
                "weights": crate::WEIGHTS,
                "iterations": args.iterations,
                "samples": args.samples,
                "us_per_sample": without,
                "us_per_sample_checkpointed": with,
                "load_average_1m": load_average(),
            })
        )?;
    }
    Ok(())
}

fn rollout(args: RolloutArgs) -> Result<()> {
    let threads = match args.threads {
        Some(0) => bail!("--threads must be at least 1"),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    if args.batch < 2 {
        bail!("--batch must be at least 2");
    }
    if args.rounds == 0 {
        bail!("--rounds must be at least 1");
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("cannot build the rayon thread pool")?;
    let datasets = match args.dataset {
        Some(d) => vec![d],
        None => Dataset::ALL.to_vec(),
    };
    let mut results = Vec::new();
    for d in datasets {
        let r = bench_dataset(d, args.batch, args.rounds, threads, &pool)?;
        say!(
            "dataset {d} skill 1, {} rollouts of {} ticks: single-thread median {:.3} ms (mean {:.3} ms); \
             {threads} thread(s): {:.1} rollouts/s ({:.2}x single-thread); max tracking error {:.2e} rad; \
             {:.0} of {} ticks stepped the physics; {} failed",
            args.batch,
            crate::TICKS,
            r["ms_per_rollout"].as_f64().unwrap_or(f64::NAN),
            r["ms_per_rollout_mean"].as_f64().unwrap_or(f64::NAN),
            r["rollouts_per_s"].as_f64().unwrap_or(f64::NAN),
            r["speedup"].as_f64().unwrap_or(f64::NAN),
            r["max_tracking_error_rad"].as_f64().unwrap_or(f64::NAN),
            r["physics_steps_per_rollout"].as_f64().unwrap_or(f64::NAN),
            crate::TICKS,
            r["failed"],
        )?;
        results.push(r);
    }
    if args.json {
        let mut j = results[0].clone();
        j["datasets"] = serde_json::Value::Array(results);
        j["load_average_1m"] = serde_json::json!(load_average());
        say!("{j}")?;
    }
    Ok(())
}

/// The parallel throughput `per_s` (rollouts/s) over the sequential throughput of the same `len`
/// rollouts, measured the same way: `len / pass_s`, `pass_s` the best sequential pass in seconds.
fn speedup(per_s: f64, len: usize, pass_s: f64) -> f64 {
    per_s * pass_s / len as f64
}

/// Time the batch of one dataset; returns the JSON fields of its result.
fn bench_dataset(
    dataset: Dataset,
    batch: usize,
    rounds: usize,
    threads: usize,
    pool: &rayon::ThreadPool,
) -> Result<serde_json::Value> {
    let lib = dataset::library_ref(dataset)?;
    let mean = *lib[0].promp.mean();
    let mut rng = Rng::from_seed(0xBE9C);
    let ws: Vec<_> = (0..batch)
        .map(|i| {
            let mut w = mean;
            if i > 0 {
                for x in w.iter_mut() {
                    *x += 0.02 * rng.gaussian();
                }
            }
            w
        })
        .collect();
    let scene = Scene::new(dataset);
    // Warm-up, then `rounds` rounds, each one pass one at a time on this thread and one parallel
    // pass. Each rollout keeps its best sequential time and the batch its best parallel time (the
    // machine is shared: the best of a few runs filters out preemption). Interleaving the two
    // passes makes both sample the same spells of a noisy machine, so their ratio (`speedup`)
    // compares like with like.
    let _ = scene.rollout(&ws[0]);
    let mut times = vec![f64::INFINITY; batch];
    let mut sequential = Vec::with_capacity(batch);
    let mut best = f64::INFINITY;
    let mut best_pass = f64::INFINITY;
    let mut parallel = Vec::new();
    for round in 0..rounds {
        let pass = Instant::now();
        for (i, w) in ws.iter().enumerate() {
            let t0 = Instant::now();
            let r = scene.rollout(w);
            times[i] = times[i].min(t0.elapsed().as_secs_f64() * 1e3);
            if round == 0 {
                sequential.push(r);
            }
        }
        best_pass = best_pass.min(pass.elapsed().as_secs_f64());
        let t0 = Instant::now();
        parallel = pool.install(|| scene.rollout_batch(&ws));
        best = best.min(t0.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let median = times[batch / 2];
    let mean_ms = times.iter().sum::<f64>() / batch as f64;

    if parallel != sequential {
        bail!(
            "dataset {dataset}: parallel rollouts differ from sequential ones: determinism is broken"
        );
    }
    let mut digest = Fnv::new();
    for r in &sequential {
        digest.add(r.digest());
    }
    let failed = sequential.iter().filter(|r| r.failed).count();
    let tracking = sequential
        .iter()
        .filter(|r| !r.failed)
        .map(|r| r.max_tracking_error)
        .fold(0.0, f64::max);
    let steps = sequential.iter().map(|r| r.physics_steps).sum::<usize>() as f64 / batch as f64;
    let per_s = batch as f64 / best;
    Ok(serde_json::json!({
        "dataset": dataset.to_string(),
        "rollouts": batch,
        "ticks": crate::TICKS,
        "threads": threads,
        "rounds": rounds,
        "ms_per_rollout": median,
        "ms_per_rollout_mean": mean_ms,
        "rollouts_per_s": per_s,
        "sequential_rollouts_per_s": batch as f64 / best_pass,
        "speedup": speedup(per_s, batch, best_pass),
        "max_tracking_error_rad": tracking,
        "physics_steps_per_rollout": steps,
        "failed": failed,
        "digest": format!("{:016x}", digest.finish()),
    }))
}

/// The 1-minute load average (Linux), to judge timings on a shared machine; `None` elsewhere.
fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

#[cfg(test)]
mod tests {
    use super::speedup;

    #[test]
    fn speedup_is_against_the_sequential_pass_not_the_median() {
        // three rollouts of 1, 1 and 4 ms take 6 ms in sequence: 500 rollouts/s on one thread
        // (the median, 1 ms, would claim 1000/s)
        assert!((speedup(1000.0, 3, 6e-3) - 2.0).abs() < 1e-12);
        assert!((speedup(500.0, 2, 4e-3) - 1.0).abs() < 1e-12);
    }
}
