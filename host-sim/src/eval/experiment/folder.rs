//! A run's folder: the files it holds ([`RUN_FILES`]), the check before a run writes into it, and
//! what a finished run writes (`skill.json`, `curve.csv`, its figures).
//!
//! **May use:** [`super::setup`], [`super::provenance`], [`crate::eval::figure`], [`crate::io`].

use super::provenance::learned_file;
use super::result::RunResult;
use super::setup::Setup;
use crate::HostSkill;
use crate::learn::episodic;
use anyhow::{Context, Result, bail};
use std::path::Path;

/// What a run writes into its folder ([`run_into`](super::run_into)). With the program's own hidden files
/// (`.reprise-*`: the lock's holder, the temporary files of atomic writes that a kill can leave),
/// they are all that a run's folder may hold.
pub const RUN_FILES: [&str; 5] = [
    "checkpoint.json",
    "curve.csv",
    "skill.json",
    "curve.svg",
    "workspace.svg",
];

/// `dir`, when it exists, holds only a run's own files ([`RUN_FILES`]): a run would overwrite
/// another's outputs, or turn a library folder into one that no longer lists.
///
/// # Errors
/// Naming the folder and the first entry that is not a run's.
pub fn check_run_dir(dir: &Path) -> Result<()> {
    let foreign = crate::io::foreign_entry(dir, |name, kind| {
        kind.is_some_and(|t| t.is_file())
            && (RUN_FILES.contains(&name) || name.starts_with(".reprise-"))
    })?;
    if let Some(name) = foreign {
        let kind = std::fs::symlink_metadata(dir.join(&name))
            .map(|m| m.file_type())
            .ok()
            .filter(|t| !t.is_file());
        if let Some(kind) = kind
            && (RUN_FILES.contains(&name.as_str()) || name.starts_with(".reprise-"))
        {
            bail!(
                "output folder {} holds {name}, which is {}, not a regular file: a learning run \
                 writes its {name} as a regular file; remove it or give another folder",
                dir.display(),
                crate::io::atomic::kind_of(kind)
            );
        }
        bail!(
            "output folder {} holds {name}, which a learning run does not write (it writes {}): \
             give a new or empty folder, or the folder of the same run to resume it",
            dir.display(),
            RUN_FILES.join(", ")
        );
    }
    Ok(())
}

/// Make sure `dir` exists and is writable before any work starts.
///
/// # Errors
/// Naming the folder when it cannot be created or written.
pub fn prepare_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output folder {}", dir.display()))?;
    let probe = dir.join(".reprise-write-test");
    std::fs::write(&probe, b"")
        .with_context(|| format!("output folder {} is not writable", dir.display()))?;
    std::fs::remove_file(&probe)
        .with_context(|| format!("output folder {} is not writable", dir.display()))?;
    if !dir.is_dir() {
        bail!("{} is not a folder", dir.display());
    }
    Ok(())
}

/// Write `curve.csv` and the learned skill `skill.json` (mean and covariance of the final search
/// distribution; descriptor: the object trajectory of the final mean, from its rollout `last`).
///
/// # Errors
/// When a file cannot be written or the learned distribution is not a valid ProMP.
pub fn write_outputs(
    dir: &Path,
    setup: &Setup,
    result: &RunResult,
    last: &crate::sim::rollout::Rollout,
) -> Result<HostSkill> {
    crate::io::atomic::write(
        &dir.join("curve.csv"),
        episodic::curve_csv(&result.state.records).as_bytes(),
    )?;
    let mean = result.state.mean()?;
    let cov = result.state.cov()?;
    let promp = reprise_core::ProMp::new(crate::sim::rollout::basis(), mean, cov, 0.0)
        .map_err(|e| anyhow::anyhow!("learned distribution: {e}"))?;
    let skill = HostSkill {
        promp,
        descriptor: last.descriptor(),
    };
    learned_file(setup, result, &skill)?.save(&dir.join("skill.json"))?;
    Ok(skill)
}
