//! The paper's accumulated reward (section IV.A), as a cost to minimise.
//!
//! ```text
//! R(tau) = a r_T + b r_p,     r_T = ||T* - o||_2,     r_p = ||e - o||_2
//! ```
//!
//! with `T*` the desired object trajectory (a task descriptor), `o` the executed object trajectory and
//! `e` the end-effector (tool point) trajectory, each stacked over the [`DESCRIPTOR_POINTS`] descriptor
//! samples of the rollout (every [`crate::DESCRIPTOR_STRIDE`] ticks, covering the whole 5 s). REPS
//! maximises `-R`.
//!
//! **Calibration.** `a` and `b` are set per dataset so that, on the calibration batch, the mean of
//! `a r_T` is 1.5 times the mean of `b r_p` (as in the paper) and the mean cost is 1:
//! `a = 0.6 / mean(r_T)`, `b = 0.4 / mean(r_p)`. The batch ([`calibration_batch`]): for every library
//! skill `j`, its mean and [`CALIBRATION_SAMPLES`] perturbations `mu_j + sigma xi` (`sigma` =
//! [`CALIBRATION_SIGMA`] rad, `xi` standard normal from a seeded [`Rng`]); each rollout is scored
//! against every other task's descriptor `T*_i`, `i != j` (the learner's situation: an initialisation
//! from other skills). Failed rollouts are left out. `reprise figures calibrate` recomputes the
//! constants; they are recorded in [`CALIBRATED`].
//!
//! **Failed rollouts** (blow-up, cylinder off the table, non-finite weights) cost [`Reward::worst`]:
//! `(a + b) sqrt(P) D` with `D` the table diagonal, an upper bound of the cost of any rollout that
//! stays on the table; finite, never NaN.

use crate::sim::dataset::{self, Dataset};
use crate::sim::rollout::{Rollout, Scene};
use crate::sim::scene::TABLE_DIAGONAL;
use crate::{DESCRIPTOR_POINTS, HostDescriptor, WEIGHTS};
use anyhow::Result;
use nalgebra::SVector;
use reprise_core::Rng;

/// Perturbed samples per skill in the calibration batch.
pub const CALIBRATION_SAMPLES: usize = 4;
/// Standard deviation (rad, per weight) of the calibration perturbations.
pub const CALIBRATION_SIGMA: f64 = 0.05;
/// Seed of the calibration perturbations.
pub const CALIBRATION_SEED: u64 = 0xCA11_B8A7;
/// Target ratio `mean(a r_T) / mean(b r_p)` (the paper's 1.5).
pub const TERM_RATIO: f64 = 1.5;

/// The recorded calibration `(a, b)` of datasets A and B (regenerate with `reprise figures calibrate`).
pub const CALIBRATED: [(f64, f64); 2] = [
    (0.27346243186272856, 0.674734508510825),
    (0.32804494748076024, 0.4274854565705164),
];

/// The weighted reward of one dataset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reward {
    /// Weight of the task term `r_T = ||T* - o||`.
    pub a: f64,
    /// Weight of the pushing term `r_p = ||e - o||`.
    pub b: f64,
}

impl Reward {
    /// The recorded calibration of a dataset.
    pub fn for_dataset(dataset: Dataset) -> Self {
        let (a, b) = match dataset {
            Dataset::A => CALIBRATED[0],
            Dataset::B => CALIBRATED[1],
        };
        Self { a, b }
    }

    /// The unweighted terms `(r_T, r_p)` of a rollout, or `None` if it failed.
    pub fn terms(target: &HostDescriptor, rollout: &Rollout) -> Option<(f64, f64)> {
        if rollout.failed {
            return None;
        }
        let mut task = 0.0;
        let mut push = 0.0;
        for ((t, o), e) in target.iter().zip(&rollout.object).zip(&rollout.effector) {
            task += sq(t[0] - o[0]) + sq(t[1] - o[1]);
            push += sq(e[0] - o[0]) + sq(e[1] - o[1]);
        }
        let (task, push) = (task.sqrt(), push.sqrt());
        (task.is_finite() && push.is_finite()).then_some((task, push))
    }

    /// The cost `a r_T + b r_p` (to minimise), or [`Reward::worst`] for a failed rollout.
    pub fn cost(&self, target: &HostDescriptor, rollout: &Rollout) -> f64 {
        match Self::terms(target, rollout) {
            Some((t, p)) => self.a * t + self.b * p,
            None => self.worst(),
        }
    }

    /// The cost of a failed rollout: `(a + b) sqrt(P) D`, `D` the table diagonal.
    pub fn worst(&self) -> f64 {
        (self.a + self.b) * (DESCRIPTOR_POINTS as f64).sqrt() * TABLE_DIAGONAL
    }
}

fn sq(x: f64) -> f64 {
    x * x
}

/// The weight vectors of the calibration batch of a dataset: skill by skill, the mean then its
/// [`CALIBRATION_SAMPLES`] perturbations. Returns `(skill index, weights)`.
///
/// # Errors
/// When the library cannot be built.
pub fn calibration_batch(dataset: Dataset) -> Result<Vec<(usize, SVector<f64, WEIGHTS>)>> {
    let lib = dataset::library_ref(dataset)?;
    let mut rng = Rng::with_stream(CALIBRATION_SEED, dataset.slug().as_bytes()[0] as u64);
    let mut out = Vec::with_capacity(lib.len() * (CALIBRATION_SAMPLES + 1));
    for (j, skill) in lib.iter().enumerate() {
        let mean = *skill.promp.mean();
        out.push((j, mean));
        for _ in 0..CALIBRATION_SAMPLES {
            let mut w = mean;
            for x in w.iter_mut() {
                *x += CALIBRATION_SIGMA * rng.gaussian();
            }
            out.push((j, w));
        }
    }
    Ok(out)
}

/// The result of a calibration run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// The dataset.
    pub dataset: Dataset,
    /// Mean unweighted task term `r_T` over the scored pairs.
    pub mean_task: f64,
    /// Mean unweighted pushing term `r_p` over the scored pairs.
    pub mean_push: f64,
    /// Scored (rollout, target) pairs.
    pub pairs: usize,
    /// Rollouts of the batch.
    pub rollouts: usize,
    /// Failed rollouts (left out).
    pub failed: usize,
    /// The calibrated weights.
    pub reward: Reward,
}

/// The mean terms of the calibration batch of `dataset` (see the module docs).
///
/// # Errors
/// When the library cannot be built or no rollout of the batch succeeds.
pub fn calibration_means(dataset: Dataset) -> Result<Calibration> {
    let lib = dataset::library_ref(dataset)?;
    let batch = calibration_batch(dataset)?;
    let ws: Vec<_> = batch.iter().map(|(_, w)| *w).collect();
    let rollouts = Scene::new(dataset).rollout_batch(&ws);
    let targets: Vec<HostDescriptor> = lib.iter().map(|s| s.descriptor).collect();
    let owners: Vec<usize> = batch.iter().map(|(j, _)| *j).collect();
    calibration_of(dataset, &targets, &owners, &rollouts)
}

/// The calibration from the rollouts of a batch: rollout `n` belongs to the skill `owners[n]` and
/// is scored against every target but its owner's; failed rollouts are counted and left out.
/// `a` and `b` make the mean of `a r_T` [`TERM_RATIO`] times the mean of `b r_p` and the mean cost 1.
///
/// # Errors
/// When no rollout gives a scored pair.
pub fn calibration_of(
    dataset: Dataset,
    targets: &[HostDescriptor],
    owners: &[usize],
    rollouts: &[Rollout],
) -> Result<Calibration> {
    let (mut st, mut sp, mut pairs, mut failed) = (0.0, 0.0, 0usize, 0usize);
    for (j, r) in owners.iter().zip(rollouts) {
        if r.failed {
            failed += 1;
            continue;
        }
        for (i, target) in targets.iter().enumerate() {
            if i == *j {
                continue;
            }
            if let Some((t, p)) = Reward::terms(target, r) {
                st += t;
                sp += p;
                pairs += 1;
            }
        }
    }
    if pairs == 0 {
        anyhow::bail!("no rollout of the calibration batch of dataset {dataset} succeeded");
    }
    let (mean_task, mean_push) = (st / pairs as f64, sp / pairs as f64);
    let share_task = TERM_RATIO / (1.0 + TERM_RATIO);
    Ok(Calibration {
        dataset,
        mean_task,
        mean_push,
        pairs,
        rollouts: rollouts.len(),
        failed,
        reward: Reward {
            a: share_task / mean_task,
            b: (1.0 - share_task) / mean_push,
        },
    })
}
