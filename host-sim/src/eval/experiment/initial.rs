//! The initial search distribution (section III.C): the source library of a set-up, k-NN
//! transfer ([`initial`]) and the baseline's random parameters.
//!
//! **May use:** [`super::defaults`], [`super::setup`], [`crate::sim`], `reprise_core::transfer`.

use super::defaults::Init;
use super::setup::{Setup, SourceId};
use crate::{HostLibrary, HostSkill, HostWeights, WEIGHTS};
use anyhow::{Context, Result};
use reprise_core::{Rng, TransferError, TransferInit, transfer};

/// The source library of a setup (in the order of `setup.library`) as a core library.
///
/// # Errors
/// When the dataset's library cannot be built.
pub fn source_library(setup: &Setup, skills: &[HostSkill]) -> Result<HostLibrary> {
    let mut lib = HostLibrary::new();
    for &t in &setup.library {
        let skill = skills
            .get(t - 1)
            .with_context(|| format!("task {t} has no library skill"))?;
        lib.push(skill.clone())
            .map_err(|e| anyhow::anyhow!("source library: {e}"))?;
    }
    for f in &setup.library_files {
        lib.push(f.skill.clone())
            .map_err(|e| anyhow::anyhow!("source library ({}): {e}", f.path))?;
    }
    Ok(lib)
}

/// The initial search distribution and the selected sources (nearest first; the baseline's are
/// the whole library).
///
/// # Errors
/// Transfer errors (k too large, covariance not positive definite), naming the setup.
pub fn initial(
    setup: &Setup,
    skills: &[HostSkill],
) -> Result<(TransferInit<f64, WEIGHTS>, Vec<SourceId>)> {
    setup.validate()?;
    let lib = source_library(setup, skills)?;
    let target = &setup.target_descriptor(skills)?;
    let basis = crate::sim::rollout::basis();
    let ctx = || format!("initialising {} for {}", setup.init, setup.target_label());
    match setup.init {
        Init::Baseline => {
            let mu_r = random_parameters(&lib, setup.seed, setup.baseline_spread)
                .map_err(|e| anyhow::anyhow!("{e}"))
                .with_context(ctx)?;
            let init = transfer::baseline(&lib, &basis, &mu_r, setup.scale)
                .map_err(|e| anyhow::anyhow!("{e}"))
                .with_context(ctx)?;
            Ok((init, (0..lib.len()).map(|i| source_id(setup, i)).collect()))
        }
        Init::Partial | Init::Full => {
            let picked = transfer::knn(&lib, target, setup.k)
                .map_err(|e| anyhow::anyhow!("{e}"))
                .with_context(ctx)?;
            let init = if setup.init == Init::Partial {
                transfer::partial(&lib, &picked, setup.scale)
            } else {
                transfer::full(&lib, &picked, setup.scale, setup.combine.into())
            }
            .map_err(|e| anyhow::anyhow!("{e}"))
            .with_context(ctx)?;
            Ok((init, picked.iter().map(|&i| source_id(setup, i)).collect()))
        }
    }
}

/// The baseline's random parameters `mu_r ~ N(mu_N, spread^2 I)`, `mu_N` the mean of every
/// skill of `lib`, drawn from the run's own PRNG stream `(seed, u64::MAX)`; the runs use
/// `spread =` [`Setup::baseline_spread`].
///
/// # Errors
/// [`TransferError::BadK`] if the library is empty.
pub fn random_parameters(
    lib: &HostLibrary,
    seed: u64,
    spread: f64,
) -> std::result::Result<HostWeights, TransferError> {
    let all: Vec<usize> = (0..lib.len()).collect();
    let (mu_n, _) = transfer::combine(lib, &all, transfer::Combine::Average)?;
    let mut rng = Rng::with_stream(seed, u64::MAX);
    Ok(HostWeights::from_fn(|i, _| {
        mu_n[i] + spread * rng.gaussian()
    }))
}

/// The source of source-library slot `i` ([`source_library`]'s order: the tasks, then the files).
fn source_id(setup: &Setup, i: usize) -> SourceId {
    match setup.library.get(i) {
        Some(&t) => SourceId::Task(t),
        None => SourceId::File(i - setup.library.len() + 1),
    }
}
