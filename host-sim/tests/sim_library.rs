//! Every library skill of datasets A and B pushes the cylinder along its intended path, tracks its
//! joint targets within 0.01 rad; the library is rebuilt bit-identically. (That a descriptor is the
//! rollout's cylinder at the sample ticks is `sim_rollout.rs`.)
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use reprise_sim::DESCRIPTOR_POINTS;
use reprise_sim::sim::dataset::{self, Dataset};
use reprise_sim::sim::rollout::Scene;

/// Tolerances against the scripted (intended) cylinder path at the descriptor samples.
const MAX_DEVIATION_M: f64 = 0.05;
const MEAN_DEVIATION_M: f64 = 0.02;
const FINAL_DEVIATION_M: f64 = 0.03;
const TRACKING_RAD: f64 = 0.01;

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

#[test]
fn every_skill_pushes_along_its_path() {
    for d in Dataset::ALL {
        let lib = dataset::library_ref(d).unwrap();
        assert_eq!(lib.len(), 10);
        let scene = Scene::new(d);
        for (skill, task) in lib.iter().zip(dataset::tasks(d)) {
            let r = scene.rollout(skill.promp.mean());
            assert!(!r.failed, "{d}{}: {:?}", task.id, r.failure);
            assert!(
                r.max_tracking_error <= TRACKING_RAD,
                "{d}{}: tracking error {} rad",
                task.id,
                r.max_tracking_error
            );
            let want = task.intended_descriptor(d);
            let devs: Vec<f64> = want
                .iter()
                .zip(&skill.descriptor)
                .map(|(a, b)| dist(*a, *b))
                .collect();
            let max = devs.iter().copied().fold(0.0, f64::max);
            let mean = devs.iter().sum::<f64>() / DESCRIPTOR_POINTS as f64;
            let fin = devs[DESCRIPTOR_POINTS - 1];
            let moved = dist(skill.descriptor[0], skill.descriptor[DESCRIPTOR_POINTS - 1]);
            assert!(
                max <= MAX_DEVIATION_M && mean <= MEAN_DEVIATION_M && fin <= FINAL_DEVIATION_M,
                "{d}{} ({}): deviation max {max:.4} mean {mean:.4} final {fin:.4} m",
                task.id,
                task.name
            );
            assert!(
                moved >= 0.8 * task.length,
                "{d}{}: moved only {moved} m",
                task.id
            );
        }
    }
}

#[test]
fn intended_paths_lie_inside_the_workspace() {
    for d in Dataset::ALL {
        for task in dataset::tasks(d) {
            for p in task.intended_descriptor(d) {
                let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
                assert!(
                    p[1] > 0.0 && r < reprise_sim::sim::scene::REACH - 0.1,
                    "{d}{}: {p:?} outside the workspace",
                    task.id
                );
            }
        }
    }
}

#[test]
fn tasks_are_distinct_and_numbered() {
    for d in Dataset::ALL {
        let ts = dataset::tasks(d);
        for (i, t) in ts.iter().enumerate() {
            assert_eq!(t.id, i + 1);
        }
        let lib = dataset::library_ref(d).unwrap();
        for i in 0..lib.len() {
            for j in 0..i {
                let gap: f64 = lib[i]
                    .descriptor
                    .iter()
                    .zip(&lib[j].descriptor)
                    .map(|(a, b)| dist(*a, *b))
                    .sum::<f64>()
                    / DESCRIPTOR_POINTS as f64;
                assert!(
                    gap > 0.02,
                    "{d}: tasks {} and {} nearly coincide ({gap} m)",
                    i + 1,
                    j + 1
                );
            }
        }
    }
}

#[test]
fn library_is_deterministic_and_each_skill_has_spread() {
    // The cached library against ProMPs fitted afresh from freshly generated demonstrations (the
    // cache is built once per process, so comparing two reads of it would compare it with itself).
    let lib = dataset::library_ref(Dataset::A).unwrap();
    for (s, task) in lib.iter().zip(dataset::tasks(Dataset::A)) {
        let fresh = dataset::fit_promp(Dataset::A, task, &dataset::LIBRARY_ESTIMATOR).unwrap();
        assert_eq!(fresh, s.promp, "task {}", task.id);
    }
    for s in lib {
        // five varied demonstrations: the covariance is more than the floor
        let trace: f64 = (0..reprise_sim::WEIGHTS)
            .map(|i| s.promp.cov()[(i, i)])
            .sum();
        assert!(trace > 1e-4, "covariance trace {trace}");
    }
}
