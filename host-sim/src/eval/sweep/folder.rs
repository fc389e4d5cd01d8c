//! A sweep folder on disk: the plan it holds (`sweep.json`), its cells' folders and compact
//! results, the pack, and the audit of what it holds against a plan; its lock.
//!
//! **May use:** [`super::plan`], [`super::cells`], [`super::result`], [`crate::io`].

use super::cells::Cell;
use super::plan::Plan;
use super::result;
use crate::eval::sweep::result::{CellResult, PACK_FILE, RESULT_FILE};
use crate::io::lock::OutputLock;
use anyhow::{Context, Result, bail, ensure};
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The largest `result.json` this program reads.
const MAX_RESULT_BYTES: u64 = 64 << 20;
/// The largest `sweep.json` read: a plan is a few hundred bytes.
const MAX_PLAN_BYTES: u64 = 1 << 20;

pub(super) fn cell_dir(root: &Path, id: &str) -> PathBuf {
    root.join("cells").join(id)
}

/// Whether `dir` holds `plan` already (`false`: no `sweep.json`, and then nothing but the
/// program's own hidden files, `.reprise-*`, and a `cells/` folder, whose results are checked
/// against the plan like any: a sweep writes into a new or empty folder, or its own); reads only.
///
/// # Errors
/// A `sweep.json` of another plan (both described in words) or a malformed one, or a folder
/// without one that holds other files (naming the first).
pub(super) fn holds_plan(dir: &Path, plan: &Plan) -> Result<bool> {
    let path = dir.join("sweep.json");
    if !path.exists() {
        let ours = |name: &str, kind: Option<std::fs::FileType>| {
            name.starts_with(".reprise-") || (name == "cells" && kind.is_some_and(|t| t.is_dir()))
        };
        if let Some(name) = crate::io::foreign_entry(dir, ours)? {
            bail!(
                "{} holds {name} but no sweep.json: it is not a sweep folder; use a new or empty \
                 folder",
                dir.display()
            );
        }
        return Ok(false);
    }
    let old = read_plan(dir)?;
    ensure!(
        old == *plan,
        "{} holds another sweep ({old}), not this one ({plan}); use another output folder",
        path.display()
    );
    Ok(true)
}

pub(super) fn write_plan(dir: &Path, plan: &Plan) -> Result<()> {
    if holds_plan(dir, plan)? {
        return Ok(());
    }
    let text = serde_json::to_string_pretty(plan).context("cannot serialise plan")?;
    crate::io::atomic::write(&dir.join("sweep.json"), text.as_bytes())
}

/// The plan of a sweep folder, validated.
///
/// # Errors
/// No `sweep.json`, or a malformed or invalid one.
pub fn read_plan(dir: &Path) -> Result<Plan> {
    let path = dir.join("sweep.json");
    ensure!(
        path.exists(),
        "{} is not a sweep folder (no sweep.json)",
        dir.display()
    );
    let text = crate::io::read_capped(&path, MAX_PLAN_BYTES, "sweep plan")?;
    let plan: Plan =
        serde_json::from_str(&text).with_context(|| format!("{} is malformed", path.display()))?;
    plan.validate()
        .with_context(|| format!("{} holds an invalid plan", path.display()))?;
    Ok(plan)
}

/// A checked result found in a folder: its line, the result, and where it was found (relative to
/// the folder).
#[derive(Debug, Clone)]
pub(super) struct Found {
    pub(super) line: String,
    pub(super) result: CellResult,
    pub(super) origin: String,
}

/// A stored result must be the bytes this program writes for it (its line, and in a
/// `result.json` a newline): the checksum covers the result's values, not the file's bytes, and a
/// pack copies the bytes, so a re-encoded copy (line breaks added, `\r\n` endings) would pack into
/// a line that no longer reads, or differ from the same result held elsewhere.
fn canonical(result: &CellResult, line: &str, newline: bool) -> Result<()> {
    ensure!(
        newline && result.to_line()? == line,
        "not written as this program writes a result (one line of compact JSON and a newline: \
         edited or re-encoded); remove it to run its cell again"
    );
    Ok(())
}

/// One stored result of a sweep folder, parsed (so its format, checksum and shapes hold) but not
/// yet checked against the plan: the cell it is filed under (its folder name, or a pack line's own
/// `cell`), its line (without the newline), the result and where it was read.
pub(super) struct Stored {
    pub(super) key: String,
    pub(super) line: String,
    pub(super) result: CellResult,
    pub(super) origin: String,
}

/// Every stored result of `dir`, each parsed once: each `cells/<id>/result.json` and each line of
/// its pack, in that order; a cell in the pack twice is refused. Reads only; checks nothing
/// against a plan.
///
/// # Errors
/// An unreadable or oversized file, a pack that does not unpack, or a result that does not parse
/// (naming the folder, file and line).
pub(super) fn stored_results(dir: &Path) -> Result<Vec<Stored>> {
    let mut out = Vec::new();
    let cells_dir = dir.join("cells");
    if cells_dir.is_dir() {
        let mut names: Vec<String> = std::fs::read_dir(&cells_dir)
            .with_context(|| format!("cannot read {}", cells_dir.display()))?
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        for name in names {
            let path = cells_dir.join(&name).join(RESULT_FILE);
            if !path.is_file() {
                continue; // unfinished, or only a checkpoint
            }
            let origin = format!("cells/{name}/{RESULT_FILE}");
            let bytes = crate::io::read_capped_bytes(&path, MAX_RESULT_BYTES, "cell result")?;
            let text = String::from_utf8(bytes)
                .with_context(|| format!("{}: {origin} is not UTF-8", dir.display()))?;
            let result =
                CellResult::parse(&text).with_context(|| format!("{}: {origin}", dir.display()))?;
            let line = text.strip_suffix('\n').unwrap_or(&text).to_string();
            canonical(&result, &line, text.ends_with('\n'))
                .with_context(|| format!("{}: {origin}", dir.display()))?;
            out.push(Stored {
                key: name,
                line,
                result,
                origin,
            });
        }
    }
    let pack = dir.join(PACK_FILE);
    if pack.exists() {
        let bytes = crate::io::read_capped_bytes(&pack, result::MAX_UNPACKED, "pack")?;
        let lines = result::unpack(&bytes).with_context(|| format!("{}", pack.display()))?;
        let mut seen = BTreeSet::new();
        for (i, line) in lines.into_iter().enumerate() {
            let origin = format!("{PACK_FILE} line {}", i + 1);
            let result =
                CellResult::parse(&line).with_context(|| format!("{}: {origin}", dir.display()))?;
            canonical(&result, &line, true)
                .with_context(|| format!("{}: {origin}", dir.display()))?;
            // the key of a pack line is its own `cell`
            let key = result.cell.clone();
            ensure!(
                seen.insert(key.clone()),
                "{}: {origin}: cell {key} is in the pack twice",
                dir.display()
            );
            out.push(Stored {
                key,
                line,
                result,
                origin,
            });
        }
    }
    Ok(out)
}

/// The results `dir` holds, by cell id — every `cells/<id>/result.json` and every line of its pack
/// — each checked against the plan's cell of that id; one cell found twice must be the same bytes.
///
/// # Errors
/// Naming the folder and the file (and line): an unreadable, edited or foreign result, one of a
/// cell the plan does not have, or one copied into another cell's folder.
pub(super) fn load_folder(
    dir: &Path,
    plan: &Plan,
    all: &[Cell],
) -> Result<BTreeMap<String, Found>> {
    let by_id: HashMap<&str, &Cell> = all.iter().map(|c| (c.id.as_str(), c)).collect();
    let mut found: BTreeMap<String, Found> = BTreeMap::new();
    for Stored {
        key,
        line,
        result,
        origin,
    } in stored_results(dir)?
    {
        let here = || format!("{}: {origin}", dir.display());
        let cell = by_id.get(key.as_str()).with_context(|| {
            format!(
                "{}: holds a result of cell {key}, which is not in the plan ({plan})",
                here()
            )
        })?;
        result
            .check_identity(
                &cell.id,
                &cell.setup.fingerprint(),
                plan.iterations,
                plan.samples,
                plan.stop,
            )
            .with_context(here)?;
        let f = Found {
            line,
            result,
            origin,
        };
        if let Some(prev) = found.get(&key) {
            ensure!(
                prev.line == f.line,
                "{}: cell {key} is held twice with different results ({} and {})",
                dir.display(),
                prev.origin,
                f.origin
            );
        } else {
            found.insert(key, f);
        }
    }
    Ok(found)
}

/// The ids of the finished cells `dir` holds for `plan` (none when `dir` does not exist); reads
/// only.
///
/// # Errors
/// A folder of another plan, or an invalid result in it.
pub fn finished_cells(dir: &Path, plan: &Plan, all: &[Cell]) -> Result<BTreeSet<String>> {
    if !dir.is_dir() {
        return Ok(BTreeSet::new());
    }
    holds_plan(dir, plan)?;
    Ok(load_folder(dir, plan, all)?.into_keys().collect())
}

/// The output folder's lock ([`OutputLock`]), taken at once when `dir` exists, so that a second
/// process fails before reading or writing anything; `None` for a folder that does not exist yet,
/// which its writer creates, then locks, only after everything was checked (a refused sweep or merge
/// leaves no folder behind).
///
/// # Errors
/// Another process holds the folder, naming it.
pub(super) fn lock_existing(dir: &Path, what: &str) -> Result<Option<OutputLock>> {
    if dir.is_dir() {
        OutputLock::acquire(dir, what).map(Some)
    } else {
        Ok(None)
    }
}

/// Every cell's result of `found`, in the plan's order.
///
/// # Errors
/// Naming every cell that none of `sources` holds.
pub(super) fn complete<'a>(
    all: &[Cell],
    found: &'a BTreeMap<String, Found>,
    sources: &str,
) -> Result<Vec<&'a Found>> {
    let missing: Vec<&str> = all
        .iter()
        .filter(|c| !found.contains_key(&c.id))
        .map(|c| c.id.as_str())
        .collect();
    if !missing.is_empty() {
        let mut msg = format!(
            "{} of the plan's {} cells are in none of {sources} (unfinished, or a task failed):",
            missing.len(),
            all.len()
        );
        for id in &missing {
            let _ = write!(msg, "\n  cell {id} is in none of the shard folders");
        }
        bail!(msg);
    }
    Ok(all.iter().filter_map(|c| found.get(&c.id)).collect())
}
