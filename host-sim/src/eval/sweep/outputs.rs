//! What a finished sweep writes from its compact results alone: `runs.csv`, `summary.csv`,
//! `settings.csv` and the figures ([`aggregate`]).
//!
//! **May use:** [`super::plan`], [`super::cells`], [`super::folder`], [`super::figures`],
//! [`super::summary`], [`super::result`].

use super::cells::{Cell, cells, estimator_tag, join};
use super::figures::{dataset_name, figures};
use super::folder::{complete, load_folder};
use super::plan::Plan;
use super::summary;
use crate::eval::sweep::result::CellResult;
use crate::eval::sweep::summary::Run;
use anyhow::{Result, ensure};
use std::fmt::Write as _;
use std::path::Path;

/// Aggregate a finished sweep folder from its compact results: `runs.csv`, `summary.csv`,
/// `settings.csv` and the figures.
///
/// # Errors
/// A missing or invalid cell result, or a file that cannot be written.
pub fn aggregate(plan: &Plan, dir: &Path) -> Result<()> {
    let all = cells(plan)?;
    let found = load_folder(dir, plan, &all)?;
    let results = complete(&all, &found, &format!("{}", dir.display()))?;
    let files = outputs(
        plan,
        &all,
        &results.iter().map(|f| &f.result).collect::<Vec<_>>(),
    )?;
    write_outputs(dir, &files)
}

pub(super) fn write_outputs(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<()> {
    for (name, bytes) in files {
        crate::io::atomic::write(&dir.join(name), bytes)?;
    }
    Ok(())
}

/// The header of `runs.csv`.
pub const RUNS_HEADER: &str = "dataset,target,cell,init,k,sources,repeat,iteration,mean_reward,\
reward_of_mean,failed,estimator,combine";

/// `runs.csv`: one row per cell and iteration.
fn runs_csv(all: &[Cell], results: &[&CellResult]) -> String {
    let mut runs = format!("{RUNS_HEADER}\n");
    for (cell, r) in all.iter().zip(results) {
        let s = &cell.setup;
        for i in 0..r.iterations() {
            let _ = writeln!(
                runs,
                "{},{},{},{},{},{},{},{},{},{},{},{},{}",
                s.dataset,
                cell.target,
                cell.id,
                s.init,
                s.k,
                join(&s.library),
                cell.repeat,
                i,
                r.mean_reward[i],
                r.reward_of_mean[i],
                r.failed[i],
                estimator_tag(&s.estimator),
                s.combine
            );
        }
    }
    runs
}

/// The output files of a sweep (name, bytes), all computed from `results` (one per cell of `all`,
/// in order) before anything is written.
pub(super) fn outputs(
    plan: &Plan,
    all: &[Cell],
    results: &[&CellResult],
) -> Result<Vec<(String, Vec<u8>)>> {
    ensure!(
        all.len() == results.len(),
        "{} results for {} cells",
        results.len(),
        all.len()
    );
    let runs: Vec<Run<'_>> = all
        .iter()
        .zip(results)
        .map(|(c, r)| Run {
            dataset: dataset_name(c.setup.dataset),
            target: c.target,
            repeat: c.repeat,
            labels: &c.labels,
            result: r,
        })
        .collect();
    let rows = summary::summarise(&plan.datasets, plan.iterations, plan.samples, &runs);
    let mut files = vec![
        ("runs.csv".to_string(), runs_csv(all, results).into_bytes()),
        (
            "summary.csv".to_string(),
            summary::summary_csv(&rows).into_bytes(),
        ),
        (
            "settings.csv".to_string(),
            summary::settings_csv(&rows).into_bytes(),
        ),
    ];
    files.extend(figures(plan, all, results, &rows)?);
    Ok(files)
}
