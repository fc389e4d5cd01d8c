//! The scene: a push moves the cylinder, no push leaves it still, the gripper encloses the cylinder
//! at the start of dataset A and starts at a distance in dataset B, blow-ups are counted as failed.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use nalgebra::SVector;
use reprise_sim::sim::dataset::{self, Dataset};
use reprise_sim::sim::reward::Reward;
use reprise_sim::sim::rollout::{Failure, RolloutError, Scene, SceneConfig};
use reprise_sim::sim::scene::{self, FINGER_LENGTH, GRIPPER_GAP, OBJECT_RADIUS};
use reprise_sim::{BASIS, JOINTS, TICKS, WEIGHTS};

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// Weights holding the constant pose `q` (the basis sums to one).
fn hold(q: [f64; JOINTS]) -> SVector<f64, WEIGHTS> {
    SVector::from_fn(|i, _| q[i / BASIS])
}

fn start_pose(d: Dataset, skill: usize) -> [f64; JOINTS] {
    let lib = dataset::library_ref(d).unwrap();
    Scene::new(d).targets(lib[skill].promp.mean(), 0.0).0
}

#[test]
fn a_push_moves_the_cylinder() {
    let lib = dataset::library_ref(Dataset::A).unwrap();
    let r = Scene::new(Dataset::A).rollout(lib[0].promp.mean());
    assert!(!r.failed);
    let moved = dist(r.object[0], *r.object.last().unwrap());
    assert!(moved > 0.2, "the cylinder moved only {moved} m");
}

#[test]
fn holding_still_leaves_the_cylinder_still() {
    // Dataset A: the gripper encloses the cylinder without touching it; dataset B: it is 15 cm away.
    for d in Dataset::ALL {
        let r = Scene::new(d).rollout(&hold(start_pose(d, 0)));
        assert!(!r.failed, "{d}");
        let start = d.object_start();
        let moved = r
            .ticks
            .iter()
            .map(|t| dist(t.object, start))
            .fold(0.0, f64::max);
        assert!(
            moved < 1e-6,
            "dataset {d}: the cylinder moved {moved} m without a push"
        );
        assert!(r.max_tracking_error < 1e-3, "{d}: {}", r.max_tracking_error);
    }
}

#[test]
fn a_movement_that_avoids_the_cylinder_leaves_it_still() {
    // Dataset B, start pose of task 1 (tool point below the cylinder): fold the elbow and swing the
    // base joint away, so the tool point retreats towards the base.
    let q0 = start_pose(Dataset::B, 0);
    let mut w = hold(q0);
    for b in 2..BASIS {
        w[BASIS + b] += 0.4; // q2: fold the elbow further
        w[b] += 0.3; // q1: swing left
    }
    let scene = Scene::new(Dataset::B);
    let r = scene.rollout(&w);
    assert!(!r.failed);
    let e0 = r.ticks[0].effector;
    let e1 = r.ticks.last().unwrap().effector;
    assert!(dist(e0, e1) > 0.1, "the arm should move: {e0:?} -> {e1:?}");
    let start = Dataset::B.object_start();
    let moved = r
        .ticks
        .iter()
        .map(|t| dist(t.object, start))
        .fold(0.0, f64::max);
    assert!(moved < 1e-6, "the cylinder moved {moved} m");
}

#[test]
fn gripper_encloses_the_cylinder_in_a_and_starts_away_in_b() {
    for d in Dataset::ALL {
        let o = d.object_start();
        for skill in 0..10 {
            let q = start_pose(d, skill);
            let e = scene::tool_point(&q);
            let phi = scene::link_angles(&q)[2];
            // cylinder centre in the gripper frame: forward along link 3, lateral across
            let rel = [o[0] - e[0], o[1] - e[1]];
            let fwd = rel[0] * phi.cos() + rel[1] * phi.sin();
            let lat = -rel[0] * phi.sin() + rel[1] * phi.cos();
            match d {
                Dataset::A => {
                    assert!(
                        fwd > OBJECT_RADIUS
                            && fwd < FINGER_LENGTH
                            && lat.abs() < GRIPPER_GAP / 2.0 - OBJECT_RADIUS,
                        "A task {}: cylinder not between the fingers (fwd {fwd}, lat {lat})",
                        skill + 1
                    );
                }
                Dataset::B => {
                    assert!(
                        fwd - OBJECT_RADIUS > 0.1,
                        "B task {}: only {} m from the cylinder",
                        skill + 1,
                        fwd - OBJECT_RADIUS
                    );
                }
            }
        }
    }
}

#[test]
fn a_blow_up_is_counted_as_failed_with_the_worst_cost() {
    // The cylinder launched at 80 m/s leaves the table within a few ticks.
    let config = SceneConfig {
        object_velocity: [80.0, 0.0],
        ..SceneConfig::for_dataset(Dataset::A)
    };
    let lib = dataset::library_ref(Dataset::A).unwrap();
    let r = Scene::with_config(config).rollout(lib[0].promp.mean());
    assert!(r.failed);
    assert!(
        matches!(r.failure, Some(Failure::OffTable { .. })),
        "{:?}",
        r.failure
    );
    assert_eq!(r.object.len(), reprise_sim::DESCRIPTOR_POINTS);
    assert!(r.ticks.iter().all(|t| {
        t.object
            .iter()
            .chain(&t.effector)
            .chain(&t.joints)
            .all(|x| x.is_finite())
    }));
    let reward = Reward::for_dataset(Dataset::A);
    let cost = reward.cost(&lib[0].descriptor, &r);
    assert_eq!(cost, reward.worst());
    assert!(cost.is_finite());
    // A batch counts it.
    let rs =
        Scene::with_config(config).rollout_batch(&[*lib[0].promp.mean(), *lib[1].promp.mean()]);
    assert_eq!(rs.iter().filter(|r| r.failed).count(), 2);
}

#[test]
fn non_finite_weights_are_rejected() {
    let scene = Scene::new(Dataset::A);
    let mut w = SVector::<f64, WEIGHTS>::zeros();
    w[7] = f64::NAN;
    assert_eq!(
        scene.try_rollout(&w),
        Err(RolloutError::NonFiniteWeights { index: 7 })
    );
    let r = scene.rollout(&w);
    assert!(r.failed);
    assert_eq!(r.failure, Some(Failure::NonFiniteWeights { index: 7 }));
    let lib = dataset::library_ref(Dataset::A).unwrap();
    let cost = Reward::for_dataset(Dataset::A).cost(&lib[0].descriptor, &r);
    assert!(cost.is_finite());
    w[7] = f64::INFINITY;
    assert!(
        scene
            .try_rollout(&w)
            .unwrap_err()
            .to_string()
            .contains("weight 7")
    );
}

#[test]
fn huge_weights_do_not_panic() {
    // Weights of 1e6 rad are within what the controller represents: its limiter keeps the arm in
    // range at the profile's speed and acceleration. Beyond (1e30, f64::MAX) the controller refuses
    // the blob: a failed rollout. Nothing panics, nothing is NaN.
    let scene = Scene::new(Dataset::A);
    let lib = dataset::library_ref(Dataset::A).unwrap();
    for big in [1e6, 1e30, f64::MAX] {
        let w = SVector::<f64, WEIGHTS>::from_fn(|i, _| if i % 2 == 0 { big } else { -big });
        let r = scene.rollout(&w);
        let finite = r.ticks.iter().all(|t| {
            t.object
                .iter()
                .chain(&t.effector)
                .chain(&t.joints)
                .all(|x| x.is_finite())
        });
        assert!(finite && r.max_tracking_error.is_finite(), "{big:e}");
        if big <= 1e6 {
            assert!(
                r.failure
                    .is_none_or(|f| !matches!(f, Failure::Refused { .. }))
            );
            for t in &r.ticks {
                assert!(scene::within_limits(&t.joints), "{big:e}: {:?}", t.joints);
            }
        } else {
            assert!(
                matches!(r.failure, Some(Failure::Refused { .. })),
                "{big:e}: {:?}",
                r.failure
            );
        }
        let cost = Reward::for_dataset(Dataset::A).cost(&lib[0].descriptor, &r);
        assert!(cost.is_finite(), "{big:e}");
    }
}

#[test]
fn bad_dataset_and_task_names_are_clear_errors() {
    let err = "C".parse::<Dataset>().unwrap_err();
    assert!(err.to_string().contains("expected A or B"), "{err}");
    assert_eq!("b".parse::<Dataset>().unwrap(), Dataset::B);
    assert_eq!(Dataset::A.to_string(), "A");
    let err = dataset::task_by_id(Dataset::A, 11).unwrap_err();
    assert!(format!("{err:#}").contains("unknown task 11"));
}

#[test]
fn the_table_damps_a_free_slide() {
    // Launched at 0.3 m/s and left alone (dataset B's arm holds still 15 cm away), the cylinder slides
    // v0 / c = 0.1 m (c = OBJECT_LINEAR_DAMPING = 3 /s) and stops.
    let config = SceneConfig {
        object_velocity: [0.3, 0.0],
        ..SceneConfig::for_dataset(Dataset::B)
    };
    let r = Scene::with_config(config).rollout(&hold(start_pose(Dataset::B, 0)));
    assert!(!r.failed);
    let start = Dataset::B.object_start();
    let end = r.ticks.last().unwrap().object;
    let slide = dist(start, end);
    let expected = 0.3 / scene::OBJECT_LINEAR_DAMPING;
    assert!(
        (slide / expected - 1.0).abs() < 0.05,
        "slid {slide} m, expected {expected} m"
    );
    assert!(
        (end[1] - start[1]).abs() < 1e-4,
        "drifted sideways: {end:?}"
    );
    let late = dist(r.ticks[TICKS - 250].object, end);
    assert!(
        late < 1e-4,
        "still moving after 4 s: {late} m in the last second"
    );
}

/// Each failure's message says what failed and where: the weight's index, the tick, or the blob
/// error's code.
#[test]
fn failures_say_what_failed_and_where() {
    let cases = [
        (
            Failure::NonFiniteWeights { index: 7 },
            ["weight 7", "not finite"],
        ),
        (
            Failure::NonFiniteState { tick: 412 },
            ["non-finite", "tick 412"],
        ),
        (
            Failure::OffTable { tick: 903 },
            ["left the table", "tick 903"],
        ),
        (Failure::Refused { code: 9 }, ["refuses", "code 9"]),
    ];
    for (failure, words) in cases {
        let text = failure.to_string();
        for w in words {
            assert!(text.contains(w), "{failure:?}: {text:?} lacks {w:?}");
        }
    }
}
