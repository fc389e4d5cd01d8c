//! Demonstrations in, skill out (`reprise skill fit`): a ProMP fitted to recorded demonstrations
//! exactly as the built-in library skills are fitted to their scripted ones
//! ([`crate::sim::dataset`]), its descriptor from executing the mean in the dataset's scene or from
//! a given object path, and the result checked by [`crate::sim::plausible`].
//!
//! It sits above both: `plausible` uses `dataset` (for [`Dataset`]), so `dataset` itself cannot
//! check what it fits without an import circle.

use crate::io::csv;
use crate::io::skill_file::{Estimator, Provenance, SkillFile};
use crate::sim::dataset::{DEMO_SAMPLES, Dataset, LIBRARY_ESTIMATOR, OBS_VAR};
use crate::sim::plausible;
use crate::sim::rollout::{self, Scene};
use crate::{HostProMp, HostSkill, JOINTS};
use anyhow::{Context, Result, anyhow, bail};
use nalgebra::SVector;
use reprise_core::promp::DEFAULT_RIDGE;
use reprise_core::{ProMp, Skill};

/// How a fitted skill's descriptor is obtained.
#[derive(Debug, Clone, PartialEq)]
pub enum DescriptorSource {
    /// Execute the fitted mean in the dataset's scene and record the cylinder's path.
    ExecuteMean,
    /// An object path read from a file (`reprise skill fit --descriptor FILE`).
    Path(csv::ObjectPath),
}

/// A skill of `dataset` named `name`, fitted to recorded demonstrations (`reprise skill fit`)
/// exactly as the library skills are to their scripted ones: each demonstration resampled to
/// [`DEMO_SAMPLES`] phases, ridge weights on the host's basis ([`DEFAULT_RIDGE`]), the covariance by
/// [`LIBRARY_ESTIMATOR`], observation variance [`OBS_VAR`]; the descriptor from `descriptor`. The
/// result is checked against the robot profile and the table (`sim::plausible`).
///
/// # Errors
/// No demonstrations, one given twice (the same movement after resampling, naming both), a failed
/// fit, a mean that fails in the simulation, or a skill the pusher refuses (naming the field).
pub fn fit_demonstrations(
    dataset: Dataset,
    name: &str,
    demos: &[csv::Demonstration],
    descriptor: DescriptorSource,
) -> Result<(SkillFile, HostSkill)> {
    if demos.is_empty() {
        bail!("no demonstrations given");
    }
    let resampled: Vec<Vec<SVector<f64, JOINTS>>> =
        demos.iter().map(|d| d.resampled(DEMO_SAMPLES)).collect();
    csv::refuse_duplicates(demos, &resampled)?;
    let refs: Vec<&[SVector<f64, JOINTS>]> = resampled.iter().map(Vec::as_slice).collect();
    let promp: HostProMp = ProMp::fit(
        rollout::basis(),
        &refs,
        DEFAULT_RIDGE,
        &LIBRARY_ESTIMATOR,
        OBS_VAR,
    )
    .map_err(|e| anyhow!("fitting the ProMP to {} demonstrations: {e}", demos.len()))?;
    let (descriptor, how) = match descriptor {
        DescriptorSource::ExecuteMean => {
            let r = Scene::new(dataset).rollout(promp.mean());
            if r.failed {
                bail!(
                    "the fitted mean fails in dataset {dataset}'s scene: {}; give the object path \
                     with --descriptor FILE",
                    r.failure.map(|f| f.to_string()).unwrap_or_default()
                );
            }
            (r.descriptor(), "executed mean".to_string())
        }
        DescriptorSource::Path(p) => (p.descriptor(), p.path.clone()),
    };
    let skill = Skill { promp, descriptor };
    let file = SkillFile::from_skill(name, &skill, Estimator::from(LIBRARY_ESTIMATOR))
        .in_dataset(&dataset.to_string())
        .with_provenance(Provenance::Demonstrations {
            demos: demos.iter().map(|d| d.path.clone()).collect(),
            descriptor: how,
        });
    let admitted = plausible::admit(file, &skill, Some(dataset)).context("the fitted skill")?;
    Ok((admitted.file, admitted.skill))
}
