//! `reprise sweep`: the paper's evaluation protocol, resumable and shardable; and
//! `reprise sweep merge`.
//!
//! ```text
//! reprise sweep --preset quick|paper [--dataset A|B|both] [--shard i/n] --out DIR
//! reprise sweep merge --out DIR SHARD_DIR...
//! ```

use crate::eval::sweep::{self, Plan, Preset, Shard};
use crate::sim::dataset::Dataset;
use anyhow::{Result, bail};
use std::path::PathBuf;

/// Arguments of `reprise sweep`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    /// `merge`: combine shard folders.
    #[command(subcommand)]
    pub command: Option<Sub>,
    /// Preset.
    #[arg(long, value_enum, default_value_t = Preset::Quick)]
    pub preset: Preset,
    /// Dataset: A, B or both.
    #[arg(long, default_value = "both")]
    pub dataset: String,
    /// Run only the i-th of n disjoint parts (1-based), e.g. `--shard 2/8`.
    #[arg(long)]
    pub shard: Option<Shard>,
    /// Override the preset's repeats.
    #[arg(long)]
    pub repeats: Option<usize>,
    /// Override the preset's iterations.
    #[arg(long)]
    pub iterations: Option<usize>,
    /// Override the samples per iteration (60).
    #[arg(long)]
    pub samples: Option<usize>,
    /// Restrict to these targets (task ids).
    #[arg(long, num_args = 1..)]
    pub targets: Option<Vec<usize>>,
    /// Output folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `reprise sweep merge`.
#[derive(Debug, clap::Subcommand)]
pub enum Sub {
    /// Merge shard folders into one result, bit-identical to an unsharded run.
    Merge {
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Shard folders.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
    },
}

fn datasets(s: &str) -> Result<Vec<Dataset>> {
    if s.eq_ignore_ascii_case("both") {
        Ok(vec![Dataset::A, Dataset::B])
    } else {
        Ok(vec![s.parse()?])
    }
}

/// Run `reprise sweep`.
///
/// # Errors
/// Bad arguments, an unwritable folder, or a failing cell.
pub fn run(args: Args) -> Result<()> {
    if let Some(Sub::Merge { out, shards }) = args.command {
        let _lock = crate::io::lock::OutputLock::create(&out, "reprise sweep merge")?;
        sweep::merge(&out, &shards)?;
        println!("merged {} shards into {}", shards.len(), out.display());
        return Ok(());
    }
    let Some(out) = args.out else {
        bail!("reprise sweep needs --out DIR");
    };
    if let Some(t) = &args.targets {
        for &x in t {
            anyhow::ensure!((1..=10).contains(&x), "--targets value {x} is outside 1-10");
        }
    }
    let plan = Plan::new(
        args.preset,
        &datasets(&args.dataset)?,
        args.repeats,
        args.iterations,
        args.targets,
    );
    let started = std::time::Instant::now();
    let _lock = crate::io::lock::OutputLock::create(&out, "reprise sweep")?;
    sweep::run(&plan, &out, args.shard, |line| eprintln!("{line}"))?;
    println!(
        "sweep {:?}{} finished in {:.1} s; outputs in {}",
        plan.preset,
        args.shard
            .map(|s| format!(" shard {}/{}", s.index, s.count))
            .unwrap_or_default(),
        started.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}
