//! The evidence behind the robot profile's speed and acceleration limits
//! (`reprise_core::profile::PLANAR_PUSHER`): peak joint positions, speeds and accelerations of the
//! mean movements of every library skill of both datasets and of learned skills.
//!
//! `cargo test --release -p reprise-sim --test profile_evidence -- --ignored --nocapture` prints the
//! table (the learned skills take a few minutes).
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use reprise_core::promp;
use reprise_sim::eval::experiment::{self, Defaults, Init, Setup, Target};
use reprise_sim::sim::dataset::{Dataset, library};
use reprise_sim::{BASIS, HostProMp, JOINTS, TICK_S, TICKS, WEIGHTS};

/// Peaks of one mean movement sampled at the tick phases `z = k / N`, `k = 0 … N`.
#[derive(Debug, Clone, Copy, Default)]
struct Peaks {
    /// Lowest and highest position per joint (rad).
    range: [[f64; 2]; JOINTS],
    /// Largest |velocity| per joint (rad/s), analytic.
    speed: [f64; JOINTS],
    /// Largest |second difference| / dt² per joint (rad/s²), the quantity the limiter bounds; the
    /// first step is measured against the start velocity (the simulation's start state).
    accel: [f64; JOINTS],
    /// |velocity| at z = 0 and at z = 1.
    start_speed: [f64; JOINTS],
    end_speed: [f64; JOINTS],
}

fn peaks(promp: &HostProMp) -> Peaks {
    let mean: &nalgebra::SVector<f64, WEIGHTS> = promp.mean();
    let at = |k: usize| {
        promp::evaluate::<f64, JOINTS, BASIS, WEIGHTS>(promp.basis(), mean, k as f64 / TICKS as f64)
    };
    let mut p = Peaks::default();
    let s0 = at(0);
    for j in 0..JOINTS {
        p.range[j] = [s0.position[j]; 2];
        p.start_speed[j] = s0.velocity[j].abs();
    }
    let mut prev = s0.position;
    let mut step: [f64; JOINTS] = core::array::from_fn(|j| s0.velocity[j] * TICK_S);
    for k in 0..=TICKS {
        let s = at(k);
        for j in 0..JOINTS {
            let x = s.position[j];
            p.range[j][0] = p.range[j][0].min(x);
            p.range[j][1] = p.range[j][1].max(x);
            p.speed[j] = p.speed[j].max(s.velocity[j].abs());
            if k > 0 {
                let d = x - prev[j];
                p.accel[j] = p.accel[j].max((d - step[j]).abs() / (TICK_S * TICK_S));
                step[j] = d;
            }
            prev[j] = x;
            if k == TICKS {
                p.end_speed[j] = s.velocity[j].abs();
            }
        }
    }
    p
}

fn print(name: &str, p: &Peaks) {
    let f = |a: &[f64; JOINTS]| format!("{:6.3} {:6.3} {:6.3}", a[0], a[1], a[2]);
    let r = p
        .range
        .iter()
        .map(|[lo, hi]| format!("[{lo:6.3},{hi:6.3}]"))
        .collect::<Vec<_>>()
        .join(" ");
    println!(
        "{name:<22} range {r} | speed {} | accel {} | v0 {} | v1 {}",
        f(&p.speed),
        f(&p.accel),
        f(&p.start_speed),
        f(&p.end_speed)
    );
}

fn fold(all: &mut Peaks, p: &Peaks) {
    for j in 0..JOINTS {
        all.range[j][0] = all.range[j][0].min(p.range[j][0]);
        all.range[j][1] = all.range[j][1].max(p.range[j][1]);
        all.speed[j] = all.speed[j].max(p.speed[j]);
        all.accel[j] = all.accel[j].max(p.accel[j]);
        all.start_speed[j] = all.start_speed[j].max(p.start_speed[j]);
        all.end_speed[j] = all.end_speed[j].max(p.end_speed[j]);
    }
}

/// The fold's neutral element: an empty range.
fn empty() -> Peaks {
    Peaks {
        range: [[f64::INFINITY, f64::NEG_INFINITY]; JOINTS],
        ..Peaks::default()
    }
}

#[test]
#[ignore = "measurement: prints the evidence table (minutes in release)"]
fn print_the_evidence() {
    let mut lib_all = empty();
    for dataset in Dataset::ALL {
        for (i, skill) in library(dataset).unwrap().iter().enumerate() {
            let p = peaks(&skill.promp);
            print(&format!("library {dataset}-{}", i + 1), &p);
            fold(&mut lib_all, &p);
        }
    }
    print("library (all)", &lib_all);

    let mut learned_all = empty();
    for dataset in Dataset::ALL {
        let d = Defaults::for_dataset(dataset);
        for target in [1, 3, 4, 7, 9] {
            for init in [Init::Full, Init::Partial, Init::Baseline] {
                let setup = Setup {
                    dataset,
                    target: Target::Task(target),
                    init,
                    k: 2,
                    library: (1..=10).filter(|&t| t != target).collect(),
                    library_files: Vec::new(),
                    iterations: 40,
                    samples: 60,
                    epsilon: d.epsilon,
                    scale: d.scale(init, 2),
                    seed: 1,
                    estimator: experiment::library_estimator(),
                    combine: experiment::CombineRule::default(),
                    stop: None,
                    baseline_spread: reprise_sim::eval::experiment::BASELINE_RANDOM_STD,
                    learner: reprise_sim::learn::Algorithm::Reps,
                };
                let result = experiment::run(&setup, None, |_| {}).unwrap();
                let promp = HostProMp::new(
                    reprise_sim::sim::rollout::basis(),
                    result.state.mean().unwrap(),
                    result.state.cov().unwrap(),
                    0.0,
                )
                .unwrap();
                let p = peaks(&promp);
                print(&format!("learned {dataset}-{target} {init}"), &p);
                fold(&mut learned_all, &p);
            }
        }
    }
    print("learned (all)", &learned_all);
}
