//! Merging shard folders and packs into one sweep folder ([`merge`]), then aggregating it.
//!
//! **May use:** [`super::plan`], [`super::cells`], [`super::folder`], [`super::outputs`].

use super::cells::{Cell, cells};
use super::folder::{
    Found, cell_dir, complete, holds_plan, load_folder, lock_existing, read_plan, write_plan,
};
use super::outputs::{outputs, write_outputs};
use super::plan::Plan;
use crate::eval::experiment;
use crate::eval::sweep::result::RESULT_FILE;
use crate::io::lock::OutputLock;
use anyhow::{Context, Result, ensure};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Merge shard folders (holding cell results, a pack, or both) into `out` and aggregate. Every
/// result is checked against the plan's cell first; a refused merge writes nothing.
///
/// # Errors
/// Shards of different plans, an invalid result (naming its shard and file), a cell that two shards
/// hold differently, missing cells (all of them named), `out` holding another sweep, or an
/// unwritable folder.
pub fn merge(out: &Path, shards: &[PathBuf]) -> Result<()> {
    let early_lock = lock_existing(out, "reprise sweep merge")?;
    ensure!(
        !shards.is_empty(),
        "sweep merge needs at least one shard folder"
    );
    let plan = read_plan(&shards[0])?;
    for s in &shards[1..] {
        let p = read_plan(s)?;
        ensure!(
            p == plan,
            "shard {} was made with another plan ({p}) than {} ({plan})",
            s.display(),
            shards[0].display()
        );
    }
    let all = cells(&plan)?;
    let out_holds_plan = holds_plan(out, &plan)?;
    let mut merged: BTreeMap<String, Found> = BTreeMap::new();
    for s in shards {
        for (id, mut f) in load_folder(s, &plan, &all)? {
            f.origin = format!("{}/{}", s.display(), f.origin);
            if let Some(prev) = merged.get(&id) {
                ensure!(
                    prev.line == f.line,
                    "cell {id} differs between shards: {} and {}",
                    prev.origin,
                    f.origin
                );
            } else {
                merged.insert(id, f);
            }
        }
    }
    let results = complete(&all, &merged, "the shard folders")?;
    if out_holds_plan {
        check_merge_out(out, &plan, &all, shards, &merged)?;
    }
    let files = outputs(
        &plan,
        &all,
        &results.iter().map(|f| &f.result).collect::<Vec<_>>(),
    )?;
    // everything checked and computed: now write
    experiment::prepare_dir(out)?;
    let _lock = match early_lock {
        Some(l) => l,
        None => OutputLock::acquire(out, "reprise sweep merge")?,
    };
    write_plan(out, &plan)?;
    for (cell, f) in all.iter().zip(&results) {
        let cdir = cell_dir(out, &cell.id);
        std::fs::create_dir_all(&cdir)
            .with_context(|| format!("cannot create {}", cdir.display()))?;
        crate::io::atomic::write(&cdir.join(RESULT_FILE), format!("{}\n", f.line).as_bytes())?;
    }
    write_outputs(out, &files)
}

/// An `out` that holds `plan` already must be one that a merge of the same results wrote: not one
/// of the shards (the merge would add the other shards' cells to it), and holding no result that
/// differs from the merge's (it would be overwritten unread, beside a pack that still holds it).
fn check_merge_out(
    out: &Path,
    plan: &Plan,
    all: &[Cell],
    shards: &[PathBuf],
    merged: &BTreeMap<String, Found>,
) -> Result<()> {
    let here =
        std::fs::canonicalize(out).with_context(|| format!("cannot resolve {}", out.display()))?;
    for s in shards {
        ensure!(
            std::fs::canonicalize(s).ok().as_ref() != Some(&here),
            "sweep merge --out {} is one of the shard folders it merges; merge into another folder",
            out.display()
        );
    }
    for (id, f) in load_folder(out, plan, all)
        .with_context(|| format!("sweep merge --out {}", out.display()))?
    {
        ensure!(
            merged.get(&id).is_some_and(|m| m.line == f.line),
            "sweep merge --out {}: its {} differs from the merged result of cell {id}; merge into \
             another folder",
            out.display(),
            f.origin
        );
    }
    Ok(())
}
