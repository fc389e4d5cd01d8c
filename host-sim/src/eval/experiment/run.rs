//! One run ([`run`], [`run_into`]): the learner on the simulated objective from the initial
//! distribution, resumed from a folder's checkpoint, and its result.
//!
//! **May use:** [`super::setup`], [`super::objective`], [`super::initial`], [`super::folder`],
//! [`crate::learn`].

use super::folder::{check_run_dir, prepare_dir, write_outputs};
use super::initial::initial;
use super::objective::SimObjective;
use super::result::RunResult;
use super::setup::{Setup, SourceId};
use crate::eval::figure;
use crate::io::lock::OutputLock;
use crate::learn::episodic::{self, State};
use crate::sim::dataset;
use crate::sim::rollout::Scene;
use crate::{HostSkill, WEIGHTS};
use anyhow::Result;
use reprise_core::TransferInit;
use std::path::Path;

/// Run a setup into `dir` — checkpoints, then `curve.csv`, `skill.json`, `curve.svg` and
/// `workspace.svg` — reporting progress, holding the folder's lock ([`OutputLock`]) throughout.
/// `resuming(n)` is called first when `dir` holds a checkpoint of this setup after `n` iterations.
/// What `reprise learn`, `reprise demo` and `reprise lifelong` do per run.
///
/// # Errors
/// As [`run`], [`write_outputs`] and the figures; a folder another process holds.
pub fn run_into(
    setup: &Setup,
    dir: &Path,
    resuming: impl FnOnce(usize),
    progress: impl FnMut(&State),
) -> Result<RunResult> {
    // what can refuse without a rollout (the setup, the transfer) refuses before the folder exists
    let skills = setup.skills()?;
    let start = initial(setup, skills)?;
    check_run_dir(dir)?;
    prepare_dir(dir)?;
    let _lock = OutputLock::acquire(dir, &format!("reprise learn {}", setup.target_label()))?;
    if let Some(n) = resume_point(setup, dir) {
        resuming(n);
    }
    let result = run_from(setup, skills, start, Some(dir), progress)?;
    // the final mean's rollout serves the skill's descriptor and the figures
    let scene = Scene::new(setup.dataset);
    let last = scene.rollout(&result.state.mean()?);
    write_outputs(dir, setup, &result, &last)?;
    let title = format!(
        "{} {} (sources {})",
        setup.target_label(),
        setup.init,
        setup.sources_label(&result.selected)
    );
    let target = setup.target_descriptor(dataset::library_ref(setup.dataset)?)?;
    figure::run_figures(dir, &title, &target, &result.state, &scene, &last)?;
    Ok(result)
}

/// The iterations a run of `setup` in `dir` would resume after: `Some(n)` when `dir` holds a
/// checkpoint of this setup with `n >= 1` finished iterations.
pub fn resume_point(setup: &Setup, dir: &Path) -> Option<usize> {
    let path = dir.join("checkpoint.json");
    if !path.exists() {
        return None;
    }
    let state = State::load(&path).ok()?;
    (state.fingerprint == setup.fingerprint() && !state.records.is_empty())
        .then_some(state.records.len())
}

/// Run a setup, checkpointing into `dir/checkpoint.json` when `dir` is given.
///
/// # Errors
/// Invalid setup, transfer, REPS or checkpoint errors.
pub fn run(setup: &Setup, dir: Option<&Path>, progress: impl FnMut(&State)) -> Result<RunResult> {
    let skills = setup.skills()?;
    run_from(setup, skills, initial(setup, skills)?, dir, progress)
}

/// [`run`] from the start [`initial`] gave for `setup` and its library `skills`.
fn run_from(
    setup: &Setup,
    skills: &[HostSkill],
    (init, selected): (TransferInit<f64, WEIGHTS>, Vec<SourceId>),
    dir: Option<&Path>,
    progress: impl FnMut(&State),
) -> Result<RunResult> {
    let objective = SimObjective::new(setup.dataset, setup.target_descriptor(skills)?);
    let ck = dir.map(|d| d.join("checkpoint.json"));
    let state = episodic::run(
        &objective,
        &init,
        &setup.config(),
        &setup.fingerprint(),
        ck.as_deref(),
        progress,
    )?;
    Ok(RunResult { state, selected })
}
