//! `reprise sweep`: the paper's evaluation protocol, resumable and shardable; `reprise sweep merge`
//! and `reprise sweep pack`.
//!
//! ```text
//! reprise sweep --preset quick|large|small|ablation|paper [--dataset A|B|both] [--targets N...]
//!               [--repeats R] [--iterations I] [--samples S] [--stop-window W --stop-tol T]
//!               [--baseline-spread SIGMA_R] [--shard i/n] (--out DIR | --dry-run)
//! reprise sweep merge --out DIR SHARD_DIR...
//! reprise sweep pack DIR
//! reprise sweep carry OLD_DIR --out NEW_DIR [--baseline-spread SIGMA_R]
//! ```
//!
//! Every argument is checked (bounds, duplicate targets, the folder's earlier plan and results)
//! before anything is written; `--dry-run` prints the plan, its cell and rollout counts and an
//! estimated wall time from a short calibration, and writes nothing.

use crate::eval::sweep::{self, Cell, Cost, Overrides, Plan, Preset, Shard};
use crate::sim::dataset::Dataset;
use anyhow::{Result, bail};
use std::path::PathBuf;

/// Arguments of `reprise sweep`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    /// `merge`: combine shard folders; `pack`: compress a folder's results for committing.
    #[command(subcommand)]
    pub command: Option<Sub>,
    /// Preset (see docs/sweep.md).
    #[arg(long, value_enum, default_value_t = Preset::Quick)]
    pub preset: Preset,
    /// Dataset: A, B or both.
    #[arg(long, default_value = "both")]
    pub dataset: String,
    /// Run only the i-th of n disjoint parts (1-based), e.g. `--shard 2/8`.
    #[arg(long, allow_hyphen_values = true)]
    pub shard: Option<Shard>,
    /// Override the preset's repeats (1-100).
    #[arg(long, allow_negative_numbers = true)]
    pub repeats: Option<i64>,
    /// Override the preset's iterations (1-10000).
    #[arg(long, allow_negative_numbers = true)]
    pub iterations: Option<i64>,
    /// Override the samples per iteration (60; 2-1000).
    #[arg(long, allow_negative_numbers = true)]
    pub samples: Option<i64>,
    /// Override the preset's targets (task ids 1-10, each once).
    #[arg(long, num_args = 1.., allow_negative_numbers = true)]
    pub targets: Option<Vec<i64>>,
    /// Stop each run early once the reward of its mean goes flat (the paper runs every iteration).
    #[command(flatten)]
    pub stop: super::learn::StopArgs,
    /// The baseline's `sigma_r` (rad): the spread of its random parameters `mu_r` around the
    /// library mean (0.5, the protocol's; other values are a sensitivity study).
    #[arg(long, allow_negative_numbers = true)]
    pub baseline_spread: Option<f64>,
    /// The learner of every cell: reps (the paper's) or cma-es.
    #[arg(long)]
    pub learner: Option<crate::learn::Algorithm>,
    /// Output folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the plan, its cell and rollout counts and an estimated wall time (from a short
    /// calibration on this machine); write nothing.
    #[arg(long)]
    pub dry_run: bool,
}

/// `reprise sweep merge`, `reprise sweep pack` and `reprise sweep carry`.
#[derive(Debug, clap::Subcommand)]
pub enum Sub {
    /// Merge shard folders (cell results or packs) into one result, byte-identical to an
    /// unsharded run; every result is checked against the plan first, and a refused merge writes
    /// nothing.
    Merge {
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Shard folders.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
    },
    /// Pack a sweep folder's finished cell results into DIR/results.jsonl.gz: with DIR/sweep.json,
    /// all that `merge` needs of the folder (a few kB per cell).
    Pack {
        /// The sweep (or shard) folder.
        dir: PathBuf,
    },
    /// Start a new folder from an old one after a change of the program: its plan and a pack of
    /// the results the current program would compute bit for bit (same fingerprint); the cells
    /// left behind are named, and `reprise sweep --out NEW_DIR` then runs only them.
    Carry {
        /// The old sweep folder (cell results or a pack).
        from: PathBuf,
        /// The new folder (must not exist).
        #[arg(long)]
        out: PathBuf,
        /// The new plan's baseline `sigma_r` (rad): only the baseline cells are left behind.
        #[arg(long, allow_negative_numbers = true)]
        baseline_spread: Option<f64>,
    },
}

fn datasets(s: &str) -> Result<Vec<Dataset>> {
    if s.eq_ignore_ascii_case("both") {
        Ok(vec![Dataset::A, Dataset::B])
    } else {
        Ok(vec![s.parse()?])
    }
}

/// `8,540,700`.
pub fn thousands(n: usize) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, ch) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(ch);
    }
    out
}

/// `2 h 05 min`, `12 min 20 s`, `4.2 s`.
pub fn duration(seconds: f64) -> String {
    if !seconds.is_finite() {
        return "unknown".into();
    }
    let s = seconds.round() as u64;
    if seconds < 60.0 {
        format!("{seconds:.1} s")
    } else if s < 3600 {
        format!("{} min {:02} s", s / 60, s % 60)
    } else {
        format!("{} h {:02} min", s / 3600, (s % 3600) / 60)
    }
}

/// The counts of a dry run: cells (per dataset, and of the shard) and rollouts.
fn say_counts(
    plan: &Plan,
    all: &[Cell],
    mine: usize,
    shard: Option<Shard>,
    c: &Cost,
) -> Result<()> {
    let aggregate = shard.is_none();
    let per_ds: Vec<String> = plan
        .datasets
        .iter()
        .map(|d| {
            let n = all
                .iter()
                .filter(|c| c.setup.dataset.to_string() == *d)
                .count();
            format!("{d}: {}", thousands(n))
        })
        .collect();
    match shard {
        None => say!("cells: {} ({})", thousands(all.len()), per_ds.join(", "))?,
        Some(s) => say!(
            "cells: {} of the plan's {} ({}) in shard {s}",
            thousands(mine),
            thousands(all.len()),
            per_ds.join(", ")
        )?,
    }
    say!(
        "rollouts: {} = {} cells x ({} iterations x ({} samples + 1 mean) + 1 final mean){}",
        thousands(c.rollouts),
        thousands(c.cells),
        plan.iterations,
        plan.samples,
        if aggregate {
            format!(" + {} for Figure 5", c.aggregate_rollouts)
        } else {
            " (a shard does not aggregate)".into()
        }
    )?;
    if plan.stop.is_some() {
        say!(
            "  (at most: the stop rule ends runs early, by how much depends on the runs; the \
             estimates below count every iteration)"
        )?;
    }
    Ok(())
}

fn dry_run(plan: &Plan, shard: Option<Shard>, out: Option<&PathBuf>) -> Result<()> {
    let all = sweep::cells(plan)?;
    let mine = sweep::owned(&all, shard);
    let aggregate = shard.is_none();
    let c = sweep::cost(plan, &all, mine.len(), aggregate);
    say!("plan: {plan}")?;
    say!("  {}", plan.preset.settings())?;
    say_counts(plan, &all, mine.len(), shard, &c)?;
    let mut todo = mine.clone();
    if let Some(dir) = out {
        let done = sweep::finished_cells(dir, plan, &all)?;
        if !done.is_empty() {
            todo.retain(|c| !done.contains(&c.id));
            say!(
                "{} holds {} finished cells of the plan: {} of {} still to run",
                dir.display(),
                thousands(done.len()),
                thousands(todo.len()),
                thousands(mine.len())
            )?;
        }
    }
    let cal = sweep::calibrate(plan, &all)?;
    for k in &cal {
        say!(
            "calibration, dataset {}: {} learner iterations of cell {} from its partial-transfer \
             initialisation, {} rollouts in {:.2} s on {} threads: {:.2} ms per rollout",
            k.dataset,
            sweep::CALIBRATION_ITERATIONS,
            k.cell,
            k.rollouts,
            k.seconds,
            k.threads,
            k.per_rollout() * 1e3
        )?;
    }
    let wall = sweep::estimate(plan, &all, &todo, aggregate, &cal);
    let threads = cal.first().map_or(1, |k| k.threads);
    say!(
        "estimated wall time: {} on this machine ({} threads; {:.1} core-hours); a task of \
         --shard i/n on one core takes about {:.1} / n hours",
        duration(wall),
        threads,
        wall * threads as f64 / 3600.0,
        wall * threads as f64 / 3600.0
    )?;
    say!("(dry run: nothing was written)")?;
    Ok(())
}

/// Run `reprise sweep`.
///
/// # Errors
/// Bad arguments, an unwritable folder, or a failing cell.
pub fn run(args: Args) -> Result<()> {
    match args.command {
        Some(Sub::Merge { out, shards }) => {
            sweep::merge(&out, &shards)?;
            say!("merged {} shards into {}", shards.len(), out.display())?;
            return Ok(());
        }
        Some(Sub::Pack { dir }) => {
            let r = sweep::pack(&dir)?;
            say!(
                "packed {} of the plan's {} cells into {} ({} bytes, {} bytes per cell; {} \
                 unpacked); commit it with {}",
                r.cells,
                r.of,
                r.path.display(),
                thousands(r.bytes),
                thousands(r.bytes / r.cells.max(1)),
                thousands(r.unpacked),
                dir.join("sweep.json").display()
            )?;
            return Ok(());
        }
        Some(Sub::Carry {
            from,
            out,
            baseline_spread,
        }) => {
            let r = sweep::carry(&from, &out, baseline_spread)?;
            say!(
                "carried {} of the plan's {} cells from {} into {}; {} left behind (computed \
                 with other settings or by another program version){}",
                r.kept,
                r.of,
                from.display(),
                r.path.display(),
                r.stale.len(),
                if r.stale.is_empty() {
                    String::new()
                } else {
                    format!(": {}", r.stale.join(" "))
                }
            )?;
            return Ok(());
        }
        None => {}
    }
    let plan = Plan::new(
        args.preset,
        &datasets(&args.dataset)?,
        &Overrides {
            repeats: args.repeats,
            iterations: args.iterations,
            samples: args.samples,
            targets: args.targets,
            stop: args.stop.rule(),
            baseline_spread: args.baseline_spread,
            learner: args.learner,
        },
    )?;
    if args.dry_run {
        return dry_run(&plan, args.shard, args.out.as_ref());
    }
    let Some(out) = args.out else {
        bail!("reprise sweep needs --out DIR (or --dry-run)");
    };
    let started = std::time::Instant::now();
    let report = sweep::run(&plan, &out, args.shard, |line| eprintln!("{line}"))?;
    say!(
        "sweep ({plan}){} finished in {:.1} s: {} cells, {} of them done before; {} in {}",
        args.shard
            .map(|s| format!(", shard {s}"))
            .unwrap_or_default(),
        started.elapsed().as_secs_f64(),
        report.owned,
        report.skipped,
        if report.aggregated {
            "outputs"
        } else {
            "cell results"
        },
        out.display()
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_words() {
        assert_eq!(thousands(8_540_700), "8,540,700");
        assert_eq!(thousands(700), "700");
        assert_eq!(thousands(1000), "1,000");
        assert_eq!(duration(4.24), "4.2 s");
        assert_eq!(duration(740.0), "12 min 20 s");
        assert_eq!(duration(7500.0), "2 h 05 min");
    }
}
