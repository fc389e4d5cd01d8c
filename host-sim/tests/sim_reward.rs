//! The reward calibration: on the calibration batch, the mean of `a r_T` is 1.5 times the mean of
//! `b r_p`, with the recorded constants. If this fails after a change of the scene or the datasets,
//! run `reprise figures calibrate` and copy the printed a, b into `reward::CALIBRATED`.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use reprise_sim::sim::dataset::{self, Dataset};
use reprise_sim::sim::reward::{self, Reward};
use reprise_sim::sim::rollout::{Rollout, Scene};
use reprise_sim::sim::scene::TABLE_DIAGONAL;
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

/// A term that overflows to infinity (finite inputs whose squares do not fit an `f64`) makes the
/// rollout cost what a failed one does, whichever term it is: the learner never sees an infinite
/// or NaN cost.
#[test]
fn an_overflowing_term_costs_what_a_failure_costs() {
    let target: HostDescriptor = [[0.1, 0.6]; DESCRIPTOR_POINTS];
    let mut far_target = target;
    far_target[7] = [1e200, 0.6];
    let near = recorded([0.1, 0.6], [0.1, 0.65]);
    let far_tool = recorded([0.1, 0.6], [0.1, -1e200]);
    for d in Dataset::ALL {
        let reward = Reward::for_dataset(d);
        // task term infinite, pushing term finite
        assert_eq!(Reward::terms(&far_target, &near), None, "{d}: task term");
        assert_eq!(reward.cost(&far_target, &near), reward.worst(), "{d}");
        // pushing term infinite, task term zero
        assert_eq!(Reward::terms(&target, &far_tool), None, "{d}: pushing term");
        assert_eq!(reward.cost(&target, &far_tool), reward.worst(), "{d}");
        // and the same rollouts with ordinary values are scored
        assert!(Reward::terms(&target, &near).is_some(), "{d}");
        assert!(reward.worst().is_finite());
    }
}

/// A failed rollout costs what the farthest rollout on the table can cost: every object point a
/// table diagonal `D` from its target and the tool `D` from the object, `(a + b) sqrt(P) D`.
#[test]
fn a_failed_rollout_costs_the_farthest_rollout_on_the_table() {
    let target: HostDescriptor = [[0.0, 0.0]; DESCRIPTOR_POINTS];
    let far = recorded([TABLE_DIAGONAL, 0.0], [2.0 * TABLE_DIAGONAL, 0.0]);
    for d in Dataset::ALL {
        let reward = Reward::for_dataset(d);
        let farthest = reward.cost(&target, &far);
        assert!(
            (reward.worst() / farthest - 1.0).abs() < 1e-12,
            "{d}: worst {} against the farthest cost {farthest}",
            reward.worst()
        );
    }
}

/// The calibration's arithmetic on a hand-made batch: rollout 0 (skill 0) is scored against target
/// 1 only, rollout 1 (skill 1) against target 0 only, rollout 2 (skill 1) failed. Per point the
/// terms are (0.3, 0) and (0.5, 0.1), so the means are 0.4 sqrt(P) and 0.05 sqrt(P), and `a`, `b`
/// give the shares 0.6 and 0.4 of a mean cost of 1.
#[test]
fn the_calibration_averages_its_pairs_and_counts_failures() {
    let t0: HostDescriptor = [[0.0, 0.0]; DESCRIPTOR_POINTS];
    let t1: HostDescriptor = [[0.4, 0.0]; DESCRIPTOR_POINTS];
    let mut failed = recorded([9.0, 9.0], [9.0, 9.0]);
    failed.failed = true;
    let rollouts = [
        recorded([0.4, 0.3], [0.4, 0.3]),
        recorded([0.0, 0.5], [0.0, 0.6]),
        failed,
    ];
    let c = reward::calibration_of(Dataset::A, &[t0, t1], &[0, 1, 1], &rollouts).unwrap();
    let root = (DESCRIPTOR_POINTS as f64).sqrt();
    assert_eq!((c.pairs, c.rollouts, c.failed), (2, 3, 1));
    assert!((c.mean_task - 0.4 * root).abs() < 1e-12, "{}", c.mean_task);
    assert!((c.mean_push - 0.05 * root).abs() < 1e-12, "{}", c.mean_push);
    assert!((c.reward.a * c.mean_task - 0.6).abs() < 1e-12);
    assert!((c.reward.b * c.mean_push - 0.4).abs() < 1e-12);
    let none = reward::calibration_of(Dataset::B, &[t0], &[1], &rollouts[2..]).unwrap_err();
    assert!(none.to_string().contains("dataset B"), "{none}");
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
        // `reprise figures calibrate`'s own computation gives the recorded constants.
        let c = reward::calibration_means(d).unwrap();
        assert_eq!((c.pairs, c.rollouts, c.failed), (n, rollouts.len(), 0));
        assert!(
            (c.reward.a / reward.a - 1.0).abs() < RATIO_TOLERANCE
                && (c.reward.b / reward.b - 1.0).abs() < RATIO_TOLERANCE,
            "{d}: calibrated {:?}, recorded {reward:?}",
            c.reward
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
