//! The reward calibration: on the calibration batch, the mean of `a r_T` is 1.5 times the mean of
//! `b r_p`, with the recorded constants. If this fails after a change of the scene or the datasets,
//! run `reprise figures calibrate` and copy the printed a, b into `reward::CALIBRATED`.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use reprise_sim::sim::dataset::{self, Dataset};
use reprise_sim::sim::reward::{self, Reward};
use reprise_sim::sim::rollout::{Rollout, Scene};
use reprise_sim::{DESCRIPTOR_POINTS, HostDescriptor};

/// Relative tolerance on the ratio: the batch is deterministic, so only rounding separates them.
const RATIO_TOLERANCE: f64 = 1e-6;

/// A rollout that recorded only its descriptor samples.
fn recorded(object: [f64; 2], effector: [f64; 2]) -> Rollout {
    Rollout {
        object: vec![object; DESCRIPTOR_POINTS],
        effector: vec![effector; DESCRIPTOR_POINTS],
        ticks: Vec::new(),
        failed: false,
        failure: None,
        max_tracking_error: 0.0,
        physics_steps: 0,
    }
}

/// `a` weighs the task term and `b` the pushing term: with the tool on the cylinder (`r_p = 0`) the
/// cost is `a r_T`, with the cylinder on its path (`r_T = 0`) it is `b r_p`. Each point is 0.5 m off
/// (a 0.3-0.4-0.5 triangle), so the stacked distance is `0.5 sqrt(P)`.
#[test]
fn a_and_b_weigh_their_own_terms() {
    let target: HostDescriptor = [[0.1, 0.6]; DESCRIPTOR_POINTS];
    let off = [0.4, 1.0];
    let stacked = 0.5 * (DESCRIPTOR_POINTS as f64).sqrt();
    for d in Dataset::ALL {
        let reward = Reward::for_dataset(d);
        assert!(
            (reward.a - reward.b).abs() > 0.05,
            "{d}: a and b too close to tell apart"
        );
        let task_only = reward.cost(&target, &recorded(off, off));
        assert!(
            (task_only - reward.a * stacked).abs() < 1e-12,
            "{d}: cost {task_only} with r_p = 0, expected a r_T = {}",
            reward.a * stacked
        );
        let push_only = reward.cost(&target, &recorded(target[0], off));
        assert!(
            (push_only - reward.b * stacked).abs() < 1e-12,
            "{d}: cost {push_only} with r_T = 0, expected b r_p = {}",
            reward.b * stacked
        );
        let mut failed = recorded(off, off);
        failed.failed = true;
        assert_eq!(reward.cost(&target, &failed), reward.worst());
    }
}

#[test]
fn calibration_ratio_holds_on_the_calibration_batch() {
    for d in Dataset::ALL {
        let reward = Reward::for_dataset(d);
        let lib = dataset::library_ref(d).unwrap();
        let batch = reward::calibration_batch(d).unwrap();
        let ws: Vec<_> = batch.iter().map(|(_, w)| *w).collect();
        let rollouts = Scene::new(d).rollout_batch(&ws);
        let (mut t, mut p, mut n, mut total) = (0.0, 0.0, 0usize, 0.0);
        for ((j, _), r) in batch.iter().zip(&rollouts) {
            for (i, target) in lib.iter().enumerate() {
                if i == *j {
                    continue;
                }
                if let Some((rt, rp)) = Reward::terms(&target.descriptor, r) {
                    t += reward.a * rt;
                    p += reward.b * rp;
                    total += reward.cost(&target.descriptor, r);
                    n += 1;
                }
            }
        }
        assert!(n >= 400, "{d}: only {n} pairs");
        let ratio = t / p;
        assert!(
            (ratio / reward::TERM_RATIO - 1.0).abs() < RATIO_TOLERANCE,
            "{d}: mean a*r_T / mean b*r_p = {ratio}, expected 1.5; run `reprise figures calibrate` and update reward::CALIBRATED"
        );
        let mean_cost = total / n as f64;
        assert!(
            (mean_cost - 1.0).abs() < RATIO_TOLERANCE,
            "{d}: mean cost {mean_cost}"
        );
    }
}

#[test]
fn a_skill_scores_best_on_its_own_task() {
    for d in Dataset::ALL {
        let reward = Reward::for_dataset(d);
        let lib = dataset::library_ref(d).unwrap();
        let scene = Scene::new(d);
        let rollouts =
            scene.rollout_batch(&lib.iter().map(|s| *s.promp.mean()).collect::<Vec<_>>());
        for (i, target) in lib.iter().enumerate() {
            let own = reward.cost(&target.descriptor, &rollouts[i]);
            assert!(own.is_finite() && own > 0.0);
            for (j, r) in rollouts.iter().enumerate() {
                if j != i {
                    assert!(
                        own < reward.cost(&target.descriptor, r),
                        "{d}: skill {} beats {} on its task",
                        j + 1,
                        i + 1
                    );
                }
            }
            assert!(own < reward.worst());
        }
    }
}
