//! Running a plan's cells ([`run`]): the cells a shard owns, skipping finished ones, resuming
//! from checkpoints, and aggregating once every cell is finished.
//!
//! **May use:** [`super::plan`], [`super::cells`], [`super::folder`], [`super::outputs`],
//! [`crate::eval::experiment`].

use super::cells::{Shard, cells, owned};
use super::folder::{cell_dir, holds_plan, load_folder, lock_existing, write_plan};
use super::outputs::aggregate;
use super::plan::Plan;
use super::result;
use crate::eval::experiment;
use crate::eval::sweep::result::CellResult;
use crate::io::lock::OutputLock;
use anyhow::{Context, Result};
use std::collections::BTreeMap;
use std::path::Path;

/// What [`run`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunReport {
    /// Cells this shard owns.
    pub owned: usize,
    /// Of them, found finished in the folder and skipped.
    pub skipped: usize,
    /// Whether the outputs were written (unsharded runs).
    pub aggregated: bool,
}

/// Run the cells of `plan` that `shard` owns (all without a shard), skipping finished cells and
/// resuming half-finished ones, then aggregate when unsharded. Everything is validated (the plan,
/// every cell, a `sweep.json` and results already in `dir`) before anything is written.
///
/// # Errors
/// Unwritable folder, a folder holding another sweep or a result that is not this plan's, or a
/// failing run.
pub fn run(
    plan: &Plan,
    dir: &Path,
    shard: Option<Shard>,
    mut log: impl FnMut(&str),
) -> Result<RunReport> {
    let all = cells(plan)?;
    let early_lock = lock_existing(dir, "reprise sweep")?;
    holds_plan(dir, plan)?;
    let done = if dir.is_dir() {
        load_folder(dir, plan, &all).with_context(|| {
            format!(
                "{} holds a cell result that is not this plan's; remove the file named below (or \
                 the pack) to run its cell again",
                dir.display()
            )
        })?
    } else {
        BTreeMap::new()
    };
    // a sweep that fails before a cell is done removes the folder it made (and its plan)
    let mut created = Some(crate::io::Created::dir_all(dir)?);
    experiment::prepare_dir(dir)?;
    let _lock = match early_lock {
        Some(l) => l,
        None => OutputLock::acquire(dir, "reprise sweep")?,
    };
    if let Some(c) = created.as_mut() {
        c.file(&dir.join("sweep.json"));
    }
    write_plan(dir, plan)?;
    let mine = owned(&all, shard);
    let mut skipped = 0;
    for (n, cell) in mine.iter().enumerate() {
        let tag = format!("[{}/{}] {}", n + 1, mine.len(), cell.id);
        if let Some(f) = done.get(&cell.id) {
            skipped += 1;
            log(&format!(
                "{tag}: done before ({}), reward of mean {:.4} -> {:.4}",
                f.origin, f.result.reward_of_mean[0], f.result.final_reward
            ));
            continue;
        }
        let cdir = cell_dir(dir, &cell.id);
        match created.as_mut() {
            Some(c) => c.mkdirs(&cdir)?,
            None => std::fs::create_dir_all(&cdir)
                .with_context(|| format!("cannot create {}", cdir.display()))?,
        }
        let run = experiment::run(&cell.setup, Some(&cdir), |_| {})
            .with_context(|| format!("sweep cell {}", cell.id))?;
        let r = CellResult::from_state(&cell.id, &run.state)?;
        result::write(&cdir, &r).with_context(|| format!("sweep cell {}", cell.id))?;
        // a finished cell is kept, and with it the folder that holds it
        if let Some(c) = created.take() {
            c.keep();
        }
        log(&format!(
            "{tag}: reward of mean {:.4} -> {:.4}",
            r.reward_of_mean[0], r.final_reward
        ));
    }
    let aggregated = shard.is_none();
    if aggregated {
        aggregate(plan, dir)?;
    }
    Ok(RunReport {
        owned: mine.len(),
        skipped,
        aggregated,
    })
}
