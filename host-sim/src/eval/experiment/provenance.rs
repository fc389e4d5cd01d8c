//! A learned skill's file and provenance: where its initial distribution came from and how it was
//! learned.
//!
//! **May use:** [`super::setup`], [`crate::io::skill_file`].

use super::result::RunResult;
use super::setup::{Setup, SourceId, Target};
use crate::HostSkill;
use crate::io::skill_file::{Estimator, Provenance, SkillFile, Source};
use crate::sim::dataset;
use anyhow::{Context, Result};
use std::path::Path;

/// The skill file of a skill learned by `setup`: named after it, in its dataset, with its
/// provenance (target, initialisation, sources, iterations, samples, seed, final reward).
///
/// # Errors
/// When a source's file cannot be made (a built-in task that does not exist).
pub fn learned_file(setup: &Setup, result: &RunResult, skill: &HostSkill) -> Result<SkillFile> {
    let (target, short) = match &setup.target {
        Target::Path(p) => {
            let stem = Path::new(&p.path)
                .file_stem()
                .map_or_else(|| p.path.clone(), |s| s.to_string_lossy().into_owned());
            (
                format!("path {} ({})", p.path, p.checksum),
                format!("{}-{stem}", setup.dataset),
            )
        }
        Target::Task(t) => (format!("task {t}"), setup.target_label()),
    };
    let name = format!(
        "learned {short} {} k={} seed={}",
        setup.init, setup.k, setup.seed
    );
    let provenance = Provenance::Learned {
        target,
        init: setup.init.to_string(),
        k: setup.k,
        sources: sources(setup, &result.selected)?,
        // the iterations run: with a stop rule perhaps fewer than asked, and a run of that many
        // without the rule is the same run
        iterations: result.state.records.len(),
        samples: setup.samples,
        learner: setup.learner,
        epsilon: setup.epsilon,
        scale: setup.scale,
        seed: setup.seed,
        final_reward: result.final_reward(),
    };
    Ok(SkillFile::from_skill(&name, skill, Estimator::Reps)
        .in_dataset(&setup.dataset.to_string())
        .with_provenance(provenance))
}

/// The source skills `selected` as names and checksums.
///
/// # Errors
/// When a built-in task's skill file cannot be made, or an id names no source.
pub fn sources(setup: &Setup, selected: &[SourceId]) -> Result<Vec<Source>> {
    selected
        .iter()
        .map(|&id| match id {
            SourceId::Task(t) => Ok(dataset::skill_file(setup.dataset, t)?.source()),
            SourceId::File(n) => {
                let f = n
                    .checked_sub(1)
                    .and_then(|i| setup.library_files.get(i))
                    .with_context(|| format!("skill file {n} is not in the library"))?;
                Ok(Source {
                    name: f.name.clone(),
                    checksum: f.checksum.clone(),
                })
            }
        })
        .collect()
}
