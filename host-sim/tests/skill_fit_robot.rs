//! `reprise skill fit --robot FILE` fits a skill of any robot file's shape from demonstrations of
//! its joints, and the skill goes on through `skill show --robot`, `export --robot` and `replay
//! --robot`: for the shipped 1- and 7-joint robots and for robot files of 3 x 4 and 6 x 16. The
//! fitted mean follows the demonstrations' mean; the movement lasts their mean duration in whole
//! ticks. Demonstrations the robot refuses (another number of joints, an angle outside a range,
//! too few samples, too long, one given twice, a mean too fast to replay) are refused naming what
//! is wrong, with nothing written.
#![allow(clippy::unwrap_used)]

mod common;

use common::{fails_with, ok, run, s};
use reprise_sim::io::skill_shapes;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn robots() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("robots")
}

/// A robot file of `joints` joints (each `[-2, 2]` rad, 3 rad/s, 30 rad/s²) and `basis` basis
/// functions of width `1 / (basis - 1)` at least the blob's smallest width, ticking at 2 ms.
fn robot_file(dir: &Path, joints: usize, basis: usize) -> PathBuf {
    let mut t = format!(
        "name = \"test-{joints}x{basis}\"\ntick_us = 2000\nmax_ticks = 5000\nrange_tolerance = 0.0\n\n\
         [skill]\nbasis_per_joint = {basis}\nwidth = {}\n",
        (1.0 / (basis - 1) as f64).max(0.125)
    );
    for j in 0..joints {
        let _ = write!(
            t,
            "\n[[joint]]\nname = \"j{j}\"\nposition = [-2.0, 2.0]\nmax_speed = 3.0\n\
             max_acceleration = 30.0\n"
        );
    }
    let p = dir.join(format!("robot-{joints}x{basis}.toml"));
    std::fs::write(&p, t).unwrap();
    p
}

/// The middle of each joint's range of a robot file.
fn middles(robot: &Path) -> Vec<f64> {
    reprise_robot::Robot::read(robot)
        .unwrap()
        .joints
        .iter()
        .map(|j| 0.5 * (j.position[0] + j.position[1]))
        .collect()
}

/// Joint `j` of demonstration `k` at phase `z`: a swing of `amp (1 + k / 20)` rad about
/// `mid + 0.02 j`, out and back.
fn angle(mid: f64, j: usize, k: usize, z: f64, amp: f64) -> f64 {
    mid + 0.02 * j as f64 + amp * (1.0 + k as f64 / 20.0) * (std::f64::consts::PI * z).sin()
}

/// Write demonstration `k` of joints about `mids`: `n` samples over `duration` s (from time `t0`).
fn demo(dir: &Path, k: usize, mids: &[f64], n: usize, duration: f64, t0: f64, amp: f64) -> PathBuf {
    let joints = mids.len();
    let mut t = String::from("t");
    for j in 1..=joints {
        let _ = write!(t, ",q{j}");
    }
    t.push('\n');
    for i in 0..n {
        let z = i as f64 / (n - 1) as f64;
        let _ = write!(t, "{}", t0 + z * duration);
        for (j, &mid) in mids.iter().enumerate() {
            let _ = write!(t, ",{}", angle(mid, j, k, z, amp));
        }
        t.push('\n');
    }
    let p = dir.join(format!("demo-{joints}-{k}.csv"));
    std::fs::write(&p, t).unwrap();
    p
}

#[test]
fn skills_of_any_robot_shape_fit_show_export_and_replay() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let robots = [
        (robots().join("single-axis.toml"), 1, 1e-3),
        (robots().join("panda-7dof.toml"), 7, 1e-3),
        (robot_file(dir, 3, 4), 3, 2e-3),
        (robot_file(dir, 6, 16), 6, 2e-3),
    ];
    for (robot, joints, tick) in &robots {
        // three demonstrations of 1.9, 2.0 and 2.1 s: the mean, 2 s, in whole ticks
        let mids = middles(robot);
        assert_eq!(mids.len(), *joints);
        let demos: Vec<PathBuf> = (0..3)
            .map(|k| demo(dir, k, &mids, 60, 1.9 + 0.1 * k as f64, 0.5, 0.3))
            .collect();
        let skill = dir.join(format!("skill-{joints}.json"));
        let mut args = vec!["skill", "fit", "--robot", s(robot), "--out", s(&skill)];
        args.push("--demos");
        args.extend(demos.iter().map(|p| s(p)));
        let (out, _) = ok(&args);
        assert!(out.contains("fitted"), "{out}");
        let file = skill_shapes::read(&skill).unwrap();
        assert_eq!(file.joints as usize, *joints);
        assert!((file.duration_s - 2.0).abs() < 1e-12, "{}", file.duration_s);
        assert!((file.duration_s / tick - (2.0 / tick).round()).abs() < 1e-9);
        // the mean at mid-movement is the demonstrations' mean there (amplitude 0.3 x 1.05)
        let b = file.basis_per_joint as usize;
        let mid = reprise_robot::by_shape!(weights: *joints, b, mean_at(&file, 0.5)).unwrap();
        for (j, m) in mid.iter().enumerate() {
            let want = angle(mids[j], j, 1, 0.5, 0.3);
            assert!((m - want).abs() < 0.02, "joint {j}: {m} vs {want}");
        }
        let (shown, _) = ok(&["skill", "show", "--robot", s(robot), s(&skill)]);
        assert!(shown.contains("accepted"), "{shown}");
        let blob = dir.join(format!("skill-{joints}.bin"));
        ok(&[
            "export",
            "--robot",
            s(robot),
            "--skill",
            s(&skill),
            "--out",
            s(&blob),
        ]);
        let (digest, _) = ok(&[
            "replay",
            "--robot",
            s(robot),
            "--blob",
            s(&blob),
            "--digest",
        ]);
        assert!(digest.contains("digest"), "{digest}");
    }
}

/// Every joint's mean position at phase `z` of a skill file.
fn mean_at<const J: usize, const B: usize, const D: usize>(
    file: &reprise_sim::io::skill_file::SkillFile,
    z: f64,
) -> Vec<f64> {
    let promp = skill_shapes::to_promp::<J, B, D>(file).unwrap();
    promp.mean_at(z).position.iter().copied().collect()
}

#[test]
fn demonstrations_the_robot_refuses_are_refused_and_nothing_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let axis = robots().join("single-axis.toml");
    let panda = robots().join("panda-7dof.toml");
    let out = dir.join("skill.json");
    let fit = |robot: &Path, demos: &[PathBuf], needle: &str| {
        let mut args = vec!["skill", "fit", "--robot", s(robot), "--out", s(&out)];
        args.push("--demos");
        args.extend(demos.iter().map(|p| s(p)));
        let err = fails_with(&args, needle);
        assert!(!out.exists(), "{err}: {} was written", out.display());
        err
    };
    let three: Vec<PathBuf> = (0..3)
        .map(|k| demo(dir, k, &[0.0; 3], 60, 2.0, 0.0, 0.3))
        .collect();
    let one: Vec<PathBuf> = (0..3)
        .map(|k| demo(dir, k, &[0.0], 60, 2.0, 0.0, 0.3))
        .collect();
    // another number of joints: the header names both
    fit(&panda, &three, "expected `t,q1,q2,q3,q4,q5,q6,q7`");
    // an angle outside the axis's range: file, row, column
    let wide = demo(dir, 9, &[0.0], 60, 2.0, 0.0, 3.2);
    fit(&axis, &[wide], "column 2 (`q1`)");
    // 12 samples for 10 basis functions
    let short = demo(dir, 5, &[0.0], 12, 2.0, 0.0, 0.3);
    fit(
        &axis,
        &[short],
        "12 samples, at least 20 are needed (two per basis function)",
    );
    // 40 s: longer than the axis's 30,000 ticks of 1 ms
    let long = demo(dir, 6, &[0.0], 60, 40.0, 0.0, 0.3);
    fit(&axis, &[long], "moves for at most 30000 ticks");
    // a copy with its time column shifted
    let shifted = demo(dir, 7, &[0.0], 60, 2.0, 3.0, 0.3);
    std::fs::write(
        &shifted,
        std::fs::read_to_string(&one[0])
            .unwrap()
            .lines()
            .enumerate()
            .map(|(i, l)| {
                if i == 0 {
                    l.to_string()
                } else {
                    let (t, q) = l.split_once(',').unwrap();
                    format!("{},{q}", t.parse::<f64>().unwrap() + 3.0)
                }
            })
            .collect::<Vec<_>>()
            .join("\n"),
    )
    .unwrap();
    fit(&axis, &[one[0].clone(), shifted], "are the same movement");
    // up to 2.9 rad out and back in 0.5 s: about 11 rad/s, above the axis's 4 rad/s
    let fast: Vec<PathBuf> = (0..3)
        .map(|k| demo(dir, 10 + k, &[0.0], 60, 0.5, 0.0, 1.8))
        .collect();
    let err = fit(&axis, &fast, "is refused for robot file");
    assert!(err.contains("rad/s"), "{err}");
    // --dataset is the pusher's scene: not with --robot
    let r = run(&[
        "skill",
        "fit",
        "--robot",
        s(&axis),
        "--dataset",
        "A",
        "--demos",
        s(&one[0]),
        "--out",
        s(&out),
    ]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("--dataset"));
    assert!(!out.exists());
}

#[test]
fn two_samples_per_basis_function_are_enough_whatever_the_robots_basis() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // 4 basis functions: 8 samples suffice (fewer than the pusher's 12)
    let robot = robot_file(dir, 3, 4);
    let mids = middles(&robot);
    let demos: Vec<PathBuf> = (0..3)
        .map(|k| demo(dir, k, &mids, 8, 2.0, 0.0, 0.3))
        .collect();
    let out = dir.join("skill.json");
    let mut args = vec![
        "skill",
        "fit",
        "--robot",
        s(&robot),
        "--out",
        s(&out),
        "--demos",
    ];
    args.extend(demos.iter().map(|p| s(p)));
    ok(&args);
    assert_eq!(skill_shapes::read(&out).unwrap().basis_per_joint, 4);
    // 7 samples are one short
    let short = demo(dir, 5, &mids, 7, 2.0, 0.0, 0.3);
    std::fs::remove_file(&out).unwrap();
    let mut args = vec![
        "skill",
        "fit",
        "--robot",
        s(&robot),
        "--out",
        s(&out),
        "--demos",
    ];
    args.push(s(&short));
    fails_with(&args, "7 samples, at least 8 are needed");
    assert!(!out.exists());
}
