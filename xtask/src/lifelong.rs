//! `cargo xtask lifelong`: the committed lifelong results rebuilt whole.
//!
//! `docs/results/lifelong` holds the 96 learning runs of [`COMMAND`] (docs/lifelong.md). The
//! debug-build test `docs_results` reruns six of them; this task reruns all of them with the
//! binary of [`build_reprise`] (about 5 minutes on two cores) into a scratch folder and
//! compares every committed file with the one the command writes, byte for byte, so that no
//! committed row or figure can drift from the code.

use crate::{root, run, scratch_dir, slurm::build_reprise};
use anyhow::{Context, Result, ensure};
use std::process::Command;

/// The command that made `docs/results/lifelong`, without `--out`.
pub const COMMAND: &[&str] = &[
    "lifelong",
    "--dataset",
    "both",
    "--orders",
    "3",
    "--seed",
    "1",
    "--iterations",
    "30",
    "--samples",
    "40",
];

/// Rerun [`COMMAND`] and compare its outputs with `docs/results/lifelong`.
///
/// # Errors
/// When the build or the run fails, or a committed file is missing from the output or differs
/// from it (naming the files).
pub fn lifelong() -> Result<()> {
    let started = std::time::Instant::now();
    let reprise = build_reprise()?;
    let out = scratch_dir().join("lifelong");
    if out.exists() {
        std::fs::remove_dir_all(&out).with_context(|| format!("removing {}", out.display()))?;
    }
    run(Command::new(&reprise).args(COMMAND).arg("--out").arg(&out))?;
    let committed = root().join("docs/results/lifelong");
    let mut names: Vec<_> = std::fs::read_dir(&committed)
        .with_context(|| format!("reading {}", committed.display()))?
        .map(|e| e.map(|e| e.file_name()))
        .collect::<std::io::Result<_>>()?;
    names.sort();
    let mut differ = Vec::new();
    for name in &names {
        let fresh = std::fs::read(out.join(name));
        let old = std::fs::read(committed.join(name))?;
        if fresh.ok().as_ref() != Some(&old) {
            differ.push(name.to_string_lossy().into_owned());
        }
    }
    ensure!(
        differ.is_empty(),
        "docs/results/lifelong is not what `reprise {}` gives with the current code: {} differ \
         (or are missing from {}); rerun it and commit its output",
        COMMAND.join(" "),
        differ.join(", "),
        out.display()
    );
    ensure!(names.len() >= 5, "only {} committed files", names.len());
    eprintln!(
        "xtask: lifelong passed in {:.1} s: all {} committed files rebuilt byte for byte",
        started.elapsed().as_secs_f64(),
        names.len()
    );
    Ok(())
}
