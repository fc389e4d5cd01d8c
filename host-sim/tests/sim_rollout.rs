//! What a rollout records, checked by behaviour rather than by a golden digest: the descriptor
//! samples are the states after ticks `(i + 1) DESCRIPTOR_STRIDE - 1`; the arm's pose is the forward
//! kinematics of the commanded joint angles (written out here, not the scene's function); the commands
//! keep the robot profile's range, speed and acceleration even when the ProMP asks for more; and a
//! feasible skill is commanded at phase `(k + 1) / TICKS` in tick `k`.
//!
//! The links are kinematic, moved exactly to the controller's setpoints, so the arm has no tracking
//! error of its own to check (docs/simulation.md).
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use nalgebra::SVector;
use reprise_core::PLANAR_PUSHER;
use reprise_sim::sim::dataset::{self, Dataset};
use reprise_sim::sim::rollout::{Failure, Rollout, Scene};
use reprise_sim::{BASIS, DESCRIPTOR_POINTS, DESCRIPTOR_STRIDE, JOINTS, TICK_S, TICKS, WEIGHTS};

/// `f32` rounding of the controller's setpoints (about 4 ulp of angles up to 2.7 rad), as in the
/// core's limiter tests.
const SLACK: f64 = 4.0 * f32::EPSILON as f64 * 2.7;

/// The tool point of joint angles `q`: `theta1 = pi/2 + q1`, `theta2 = theta1 + q2`,
/// `theta3 = theta2 + q3`, `e = sum_i l_i (cos theta_i, sin theta_i)` with `l = (0.45, 0.45, 0.20)` m.
fn tool_point(q: [f64; JOINTS]) -> [f64; 2] {
    let l = [0.45, 0.45, 0.20];
    let mut theta = std::f64::consts::FRAC_PI_2;
    let mut e = [0.0, 0.0];
    for j in 0..JOINTS {
        theta += q[j];
        e[0] += l[j] * theta.cos();
        e[1] += l[j] * theta.sin();
    }
    e
}

fn skill_mean(d: Dataset, i: usize) -> SVector<f64, WEIGHTS> {
    *dataset::library_ref(d).unwrap()[i].promp.mean()
}

#[test]
fn descriptor_samples_are_the_states_after_every_stride() {
    let r = Scene::new(Dataset::A).rollout(&skill_mean(Dataset::A, 0));
    assert!(!r.failed);
    assert_eq!(r.ticks.len(), TICKS);
    assert_eq!(r.object.len(), DESCRIPTOR_POINTS);
    assert_eq!(r.effector.len(), DESCRIPTOR_POINTS);
    let mut distinguishable = 0;
    for i in 0..DESCRIPTOR_POINTS {
        let k = (i + 1) * DESCRIPTOR_STRIDE - 1;
        assert_eq!(r.object[i], r.ticks[k].object, "object sample {i}");
        assert_eq!(r.effector[i], r.ticks[k].effector, "effector sample {i}");
        // The test binds: the neighbouring ticks hold other states.
        if r.ticks[k - 1].object != r.object[i] && r.ticks[k - 1].effector != r.effector[i] {
            distinguishable += 1;
        }
    }
    assert!(
        distinguishable > DESCRIPTOR_POINTS / 2,
        "the cylinder and the tool moved at only {distinguishable} samples"
    );
    assert_eq!(
        r.descriptor()[DESCRIPTOR_POINTS - 1],
        r.ticks[TICKS - 1].object
    );
    // The per-tick series (for the figures) are the ticks' fields, tick by tick, so their samples
    // at the strides are the descriptor samples.
    let (joints, tool, object) = (
        r.joints_per_tick(),
        r.effector_per_tick(),
        r.object_per_tick(),
    );
    assert_eq!(
        (joints.len(), tool.len(), object.len()),
        (TICKS, TICKS, TICKS)
    );
    for (k, t) in r.ticks.iter().enumerate() {
        assert_eq!(
            (joints[k], tool[k], object[k]),
            (t.joints, t.effector, t.object),
            "tick {k}"
        );
    }
    for i in 0..DESCRIPTOR_POINTS {
        let k = (i + 1) * DESCRIPTOR_STRIDE - 1;
        assert_eq!(
            (tool[k], object[k]),
            (r.effector[i], r.object[i]),
            "sample {i}"
        );
    }
}

/// The largest per-tick step and step change of the commanded joints, from the start pose on, as
/// multiples of the profile's bounds; every command inside the position limits.
fn worst_against_profile(r: &Rollout, start: [f64; JOINTS]) -> (f64, f64) {
    let (mut speed, mut accel) = (0.0f64, 0.0f64);
    let mut prev = start;
    let mut prev_step = [0.0; JOINTS];
    for (k, t) in r.ticks.iter().enumerate() {
        for j in 0..JOINTS {
            let [lo, hi] = PLANAR_PUSHER.position_limits[j];
            assert!(
                (lo..=hi).contains(&t.joints[j]),
                "joint {j} at {} outside [{lo}, {hi}]",
                t.joints[j]
            );
            let step = t.joints[j] - prev[j];
            speed = speed.max((step.abs() - SLACK) / (PLANAR_PUSHER.max_speed[j] * TICK_S));
            // The replay starts with the ProMP's own start velocity (the first step), so step
            // changes are counted from the second tick on.
            if k > 0 {
                accel = accel.max(
                    ((step - prev_step[j]).abs() - SLACK)
                        / (PLANAR_PUSHER.max_acceleration[j] * TICK_S * TICK_S),
                );
            }
            prev_step[j] = step;
        }
        prev = t.joints;
    }
    (speed, accel)
}

#[test]
fn the_arm_is_where_the_limited_commands_put_it() {
    // Dataset B: the cylinder starts 15 cm from the arm.
    let scene = Scene::new(Dataset::B);
    // A library skill, and weights swinging +-20 rad between neighbouring basis functions: a ProMP
    // far outside the range and faster than the profile allows (checked below), which the controller
    // must keep in range and slow down.
    let feasible = skill_mean(Dataset::B, 2);
    let wild = SVector::<f64, WEIGHTS>::from_fn(|i, _| if i % 2 == 0 { 20.0 } else { -20.0 });
    let raw_speed = (0..TICKS)
        .map(|k| {
            let (_, qd) = scene.targets(&wild, (k + 1) as f64 / TICKS as f64);
            (0..JOINTS)
                .map(|j| qd[j].abs() / PLANAR_PUSHER.max_speed[j])
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    assert!(
        raw_speed > 1.5,
        "the wild ProMP is not too fast: {raw_speed}"
    );
    for (name, w) in [("feasible", feasible), ("wild", wild)] {
        let mut r = scene.rollout(&w);
        // A wild movement may throw the cylinder off the table: check the ticks before that (the
        // rest repeat the last state).
        match r.failure {
            None => {}
            Some(Failure::OffTable { tick }) if name == "wild" => r.ticks.truncate(tick),
            Some(f) => panic!("{name}: {f}"),
        }
        let start = scene.controller(&w).unwrap().hold().position.map(f64::from);
        let (speed, accel) = worst_against_profile(&r, start);
        assert!(speed <= 1.0, "{name}: speed {speed} x the profile's");
        assert!(accel <= 1.0, "{name}: acceleration {accel} x the profile's");
        for (k, t) in r.ticks.iter().enumerate() {
            let e = tool_point(t.joints);
            assert!(
                (e[0] - t.effector[0]).abs() < 1e-12 && (e[1] - t.effector[1]).abs() < 1e-12,
                "{name}, tick {k}: tool point {:?} is not the kinematics of {:?} ({e:?})",
                t.effector,
                t.joints
            );
        }
        // Rapier's links sit at the commanded pose (f32 rounding only).
        assert!(
            r.max_tracking_error < 1e-5,
            "{name}: {}",
            r.max_tracking_error
        );
    }
    // The feasible skill is not altered by the limiter: tick k commands the ProMP's mean at phase
    // (k + 1) / TICKS (f32 arithmetic: 1e-5 rad; one tick off would be up to 0.01 rad).
    let r = scene.rollout(&feasible);
    let mut off_by_one = 0.0f64;
    for (k, t) in r.ticks.iter().enumerate() {
        let (q, _) = scene.targets(&feasible, (k + 1) as f64 / TICKS as f64);
        let (q_early, _) = scene.targets(&feasible, k as f64 / TICKS as f64);
        for j in 0..JOINTS {
            assert!(
                (t.joints[j] - q[j]).abs() < 1e-5,
                "tick {k} joint {j}: commanded {} but the ProMP's mean is {}",
                t.joints[j],
                q[j]
            );
            off_by_one = off_by_one.max((q_early[j] - q[j]).abs());
        }
    }
    assert!(
        off_by_one > 1e-4,
        "the test cannot tell a tick: {off_by_one}"
    );
}

/// `BASIS` weights per joint, joint-major (the layout `targets` and the blob share).
#[test]
fn weights_are_joint_major() {
    let scene = Scene::new(Dataset::A);
    let mut w = SVector::<f64, WEIGHTS>::zeros();
    for b in 0..BASIS {
        w[BASIS + b] = 0.5; // joint 2 only
    }
    let (q, _) = scene.targets(&w, 0.5);
    assert!(
        q[0].abs() < 1e-12 && (q[1] - 0.5).abs() < 1e-12 && q[2].abs() < 1e-12,
        "{q:?}"
    );
}
