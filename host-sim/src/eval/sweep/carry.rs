//! Starting a sweep folder from another's still-current results ([`carry`]): the results whose
//! cells the new plan holds with the same fingerprint are kept, the others dropped.
//!
//! **May use:** [`super::plan`], [`super::cells`], [`super::folder`], [`super::result`].

use super::cells::{Cell, cells};
use super::folder::{Stored, read_plan, stored_results, write_plan};
use super::result;
use crate::eval::sweep::result::{CellResult, PACK_FILE};
use crate::io::lock::OutputLock;
use anyhow::{Context, Result, ensure};
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

/// What [`carry`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CarryReport {
    /// The new folder's pack.
    pub path: PathBuf,
    /// Results carried over: the current program computes them bit for bit.
    pub kept: usize,
    /// Cells of the plan.
    pub of: usize,
    /// Results left behind, by cell id: their fingerprint is not the cell's (its settings, seed,
    /// stop rule, program version or reward constants changed since they were computed, or the
    /// result is another plan's), or the plan no longer has the cell.
    pub stale: Vec<String>,
}

/// Start the new sweep folder `out` from the old folder `from`: `from`'s plan, and a pack of every
/// result of `from` that is still the current program's result of its cell (same cell, same
/// fingerprint: setup, seed, program version, reward constants). The others, cells whose
/// fingerprint changed since `from` ran (or that the plan no longer has), are left behind and
/// named, so that `reprise sweep --out OUT` runs only those. Integrity is not relaxed: a damaged or
/// edited result, one filed under another cell, one with counts that do not fit the plan, or a cell
/// held twice with different bytes refuses the carry. Nothing is written on refusal (a folder made
/// before a failed write is removed again), and `out` must not exist.
///
/// # Errors
/// `out` exists, `from` is not a sweep folder, a result of `from` is invalid, nothing is left to
/// carry, or `out` cannot be written.
pub fn carry(from: &Path, out: &Path, baseline_spread: Option<f64>) -> Result<CarryReport> {
    ensure!(
        !out.exists(),
        "{} exists: sweep carry writes a new folder",
        out.display()
    );
    let mut plan = read_plan(from)?;
    if let Some(spread) = baseline_spread {
        plan.baseline_spread = spread;
        plan.validate()
            .with_context(|| format!("carrying {} with --baseline-spread", from.display()))?;
    }
    let all = cells(&plan)?;
    let by_id: HashMap<&str, &Cell> = all.iter().map(|c| (c.id.as_str(), c)).collect();
    let stored = stored_once(from)?;
    let mut kept: BTreeMap<&str, &str> = BTreeMap::new();
    let mut stale = Vec::new();
    for (key, (line, result, origin)) in &stored {
        let Some(cell) = by_id.get(key.as_str()) else {
            stale.push(key.clone());
            continue;
        };
        let fingerprint = cell.setup.fingerprint();
        if result.fingerprint != fingerprint {
            stale.push(key.clone());
            continue;
        }
        // a current result: it must also fit the plan, or it is damaged
        result
            .check_identity(
                &cell.id,
                &fingerprint,
                plan.iterations,
                plan.samples,
                plan.stop,
            )
            .with_context(|| format!("{}: {origin}", from.display()))?;
        kept.insert(key, line);
    }
    ensure!(
        !kept.is_empty(),
        "{} holds no result that the current program would compute again: nothing to carry",
        from.display()
    );
    let lines: Vec<String> = all
        .iter()
        .filter_map(|c| kept.get(c.id.as_str()).map(|l| (*l).to_string()))
        .collect();
    let bytes = result::pack(&lines)?;
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
    }
    // `create_dir` fails if another process made `out` since the check above
    std::fs::create_dir(out).with_context(|| format!("cannot create {}", out.display()))?;
    let path = out.join(PACK_FILE);
    let written = OutputLock::acquire(out, "reprise sweep carry").and_then(|_lock| {
        write_plan(out, &plan)?;
        crate::io::atomic::write(&path, &bytes)
    });
    if let Err(e) = written {
        // nothing half-written: the folder was made here, so remove it again
        let _ = std::fs::remove_dir_all(out);
        return Err(e);
    }
    Ok(CarryReport {
        path,
        kept: lines.len(),
        of: all.len(),
        stale,
    })
}

/// Every stored result of `from` once, by cell: (its line, the result, where it was read); a cell
/// held twice must be the same bytes, and every result must be filed under its own cell.
fn stored_once(from: &Path) -> Result<BTreeMap<String, (String, CellResult, String)>> {
    let mut stored: BTreeMap<String, (String, CellResult, String)> = BTreeMap::new();
    for Stored {
        key,
        line,
        result,
        origin,
    } in stored_results(from)?
    {
        let here = || format!("{}: {origin}", from.display());
        ensure!(
            result.cell == key,
            "{}: holds the result of cell {}, not of cell {key} (copied from another cell's \
             folder?)",
            here(),
            result.cell
        );
        if let Some((prev, _, prev_origin)) = stored.get(&key) {
            ensure!(
                *prev == line,
                "{}: cell {key} is held twice with different results ({prev_origin} and {origin})",
                from.display()
            );
        } else {
            stored.insert(key, (line, result, origin));
        }
    }
    Ok(stored)
}
