//! Packing a sweep folder's compact results into `results.jsonl.gz` ([`pack`]).
//!
//! **May use:** [`super::plan`], [`super::cells`], [`super::folder`], [`super::result`].

use super::cells::cells;
use super::folder::{load_folder, read_plan};
use super::result;
use crate::eval::sweep::result::PACK_FILE;
use crate::io::lock::OutputLock;
use anyhow::{Result, ensure};
use std::path::{Path, PathBuf};

/// What [`pack`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PackReport {
    /// The pack's path.
    pub path: PathBuf,
    /// Cells packed.
    pub cells: usize,
    /// Cells of the plan.
    pub of: usize,
    /// Size of the pack (bytes).
    pub bytes: usize,
    /// Size of its results unpacked (bytes).
    pub unpacked: usize,
}

/// Pack the finished results of the sweep folder `dir` (its `cells/*/result.json` and an earlier
/// pack) into `dir/results.jsonl.gz`, in the plan's order. The cells' folders are left as they
/// are; `sweep.json` and the pack are what `merge` needs of the folder.
///
/// # Errors
/// Not a sweep folder, an invalid result, no finished cell, or an unwritable folder.
pub fn pack(dir: &Path) -> Result<PackReport> {
    let plan = read_plan(dir)?;
    let _lock = OutputLock::acquire(dir, "reprise sweep pack")?;
    let all = cells(&plan)?;
    let found = load_folder(dir, &plan, &all)?;
    ensure!(
        !found.is_empty(),
        "{} holds no finished cell to pack",
        dir.display()
    );
    let lines: Vec<String> = all
        .iter()
        .filter_map(|c| found.get(&c.id))
        .map(|f| f.line.clone())
        .collect();
    let unpacked: usize = lines.iter().map(|l| l.len() + 1).sum();
    ensure!(
        unpacked as u64 <= result::MAX_UNPACKED,
        "{}: its {} results unpack to {unpacked} bytes, more than the {} a pack may hold (and \
         this program reads); pack the shards of the plan separately",
        dir.display(),
        lines.len(),
        result::MAX_UNPACKED
    );
    let bytes = result::pack(&lines)?;
    let path = dir.join(PACK_FILE);
    crate::io::atomic::write(&path, &bytes)?;
    Ok(PackReport {
        path,
        cells: lines.len(),
        of: all.len(),
        bytes: bytes.len(),
        unpacked: lines.iter().map(|l| l.len() + 1).sum(),
    })
}
