//! Host vs firmware replay: the setpoints the firmware's per-tick replay (`reprise_core::tick`, f32,
//! from the exported blob) commands are the joint targets the host simulation tracked during
//! learning (`Scene::targets`, f64), within 2e-5 rad, for every library skill of both datasets and for
//! a freshly learned skill — so the movement replayed on the microcontroller, through the robot
//! profile's limiter, is the one that was evaluated in simulation (the limiter leaves them unaltered).
#![allow(clippy::unwrap_used)]

use reprise_core::{PLANAR_PUSHER_F32, Replay, blob};
use reprise_sim::cmd::export;
use reprise_sim::eval::experiment::{self, Init, Setup, Target};
use reprise_sim::sim::dataset::{Dataset, library};
use reprise_sim::sim::rollout::Scene;
use reprise_sim::{BASIS, HostProMp, JOINTS, TICKS};

/// Largest |position difference| (rad) over all ticks and joints.
fn max_position_gap(dataset: Dataset, promp: &HostProMp) -> f64 {
    let bytes = export::encode(&export::blob_of(promp, export::DEFAULT_VELOCITY_LIMIT).unwrap());
    let decoded = blob::decode::<JOINTS, BASIS>(&bytes).unwrap();
    let mut replay = Replay::new(&decoded, &PLANAR_PUSHER_F32).unwrap();
    let scene = Scene::new(dataset);
    let mut worst = 0.0f64;
    for k in 0..TICKS {
        let sp = replay.tick().unwrap();
        let (q, _) = scene.targets(promp.mean(), (k + 1) as f64 / TICKS as f64);
        for (p, q) in sp.position.iter().zip(q) {
            worst = worst.max((f64::from(*p) - q).abs());
        }
    }
    assert!(
        replay.tick().is_none(),
        "the replay must stop after {TICKS} ticks"
    );
    worst
}

#[test]
fn library_skills_replay_as_simulated() {
    for dataset in Dataset::ALL {
        for (i, skill) in library(dataset).unwrap().iter().enumerate() {
            let gap = max_position_gap(dataset, &skill.promp);
            assert!(
                gap < 2e-5,
                "{dataset}-{}: firmware and simulation differ by {gap} rad",
                i + 1
            );
        }
    }
}

#[test]
fn a_learned_skill_replays_as_simulated() {
    let setup = Setup {
        dataset: Dataset::B,
        target: Target::Task(6),
        init: Init::Partial,
        k: 2,
        library: (1..=10).filter(|&t| t != 6).collect(),
        library_files: Vec::new(),
        iterations: 3,
        samples: 8,
        epsilon: 0.5,
        scale: 0.05,
        seed: 3,
        estimator: experiment::library_estimator(),
        combine: experiment::CombineRule::default(),
        stop: None,
        baseline_spread: reprise_sim::eval::experiment::BASELINE_RANDOM_STD,
        learner: reprise_sim::learn::Algorithm::Reps,
    };
    let result = experiment::run(&setup, None, |_| {}).unwrap();
    let cov = result.state.cov().unwrap();
    let promp = HostProMp::new(
        reprise_sim::sim::rollout::basis(),
        result.state.mean().unwrap(),
        cov,
        0.0,
    )
    .unwrap();
    let gap = max_position_gap(Dataset::B, &promp);
    assert!(
        gap < 2e-5,
        "learned skill: firmware and simulation differ by {gap} rad"
    );
}
