//! `reprise export --robot FILE` writes the blob of a skill of any shipped robot's shape, with that
//! robot's tick and limits: a skill made of a robot's bring-up movement exports to exactly the
//! robot's bring-up blob, the pusher's file exports what the compiled-in pusher does, and a skill
//! whose shape, basis width or duration disagrees with the robot is refused naming both values,
//! with nothing written.
#![allow(clippy::unwrap_used)]

mod common;

use common::{builtin, fails_with, ok, s};
use nalgebra::{SMatrix, SVector};
use reprise_core::{Basis, ProMp, Skill, blob};
use reprise_robot::Robot;
use reprise_robot::examples::examples;
use reprise_sim::io::skill_file::Estimator;
use reprise_sim::io::skill_shapes;
use std::path::{Path, PathBuf};

fn robots() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("robots")
}

/// A skill file whose mean is the blob's weights, of the robot's basis width and the blob's
/// duration (`width` and `duration_s` override them).
fn skill_of<const J: usize, const B: usize, const D: usize>(
    bytes: &[u8],
    robot: &Robot,
    width: f64,
    duration_s: f64,
    out: &Path,
) {
    let b = blob::decode::<J, B>(bytes).unwrap();
    assert_eq!(b.width(), robot.skill.width as f32);
    let mean = SVector::<f64, D>::from_fn(|i, _| f64::from(b.weights()[i / B][i % B]));
    let basis = Basis::<f64, B>::new(width, duration_s).unwrap();
    let promp = ProMp::<f64, J, B, D>::new(basis, mean, SMatrix::identity() * 1e-4, 1e-6).unwrap();
    let skill = Skill {
        promp,
        descriptor: [[0.0, 0.1], [0.2, 0.3]],
    };
    skill_shapes::from_skill(&robot.name, &skill, Estimator::Reps)
        .save(out)
        .unwrap();
}

#[test]
fn a_robots_movement_exports_to_its_blob_and_the_pusher_file_to_the_pushers() {
    let tmp = tempfile::tempdir().unwrap();
    let blob = std::fs::read(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../firmware-example/skill.bin"),
    )
    .unwrap();
    let ex = examples(&robots(), &blob).unwrap();
    for e in &ex[1..] {
        let skill = tmp.path().join(format!("{}.json", e.robot.name));
        // both robots tick at 1 ms
        let width = e.robot.skill.width;
        match e.shape.as_str() {
            "7x8" => {
                let ticks = blob::decode::<7, 8>(&e.blob).unwrap().ticks();
                skill_of::<7, 8, 56>(&e.blob, &e.robot, width, f64::from(ticks) * 1e-3, &skill)
            }
            "1x10" => {
                let ticks = blob::decode::<1, 10>(&e.blob).unwrap().ticks();
                skill_of::<1, 10, 10>(&e.blob, &e.robot, width, f64::from(ticks) * 1e-3, &skill)
            }
            other => panic!("no shape {other} in this test"),
        }
        let out = tmp.path().join(format!("{}.bin", e.robot.name));
        let robot = robots().join(format!("{}.toml", e.robot.name));
        ok(&[
            "export",
            "--robot",
            s(&robot),
            "--skill",
            s(&skill),
            "--out",
            s(&out),
        ]);
        assert_eq!(std::fs::read(&out).unwrap(), e.blob, "{}", e.robot.name);
    }
    // the pusher: the robot file and the compiled-in profile give the same bytes
    let a1 = tmp.path().join("a1.json");
    builtin("1", &a1);
    let (plain, with) = (tmp.path().join("plain.bin"), tmp.path().join("with.bin"));
    ok(&["export", "--skill", s(&a1), "--out", s(&plain)]);
    let pusher = robots().join("planar-pusher.toml");
    ok(&[
        "export",
        "--robot",
        s(&pusher),
        "--skill",
        s(&a1),
        "--out",
        s(&with),
    ]);
    assert_eq!(
        std::fs::read(&plain).unwrap(),
        std::fs::read(&with).unwrap()
    );
}

#[test]
fn a_skill_that_disagrees_with_the_robot_is_refused_naming_both() {
    let tmp = tempfile::tempdir().unwrap();
    let panda_file = robots().join("panda-7dof.toml");
    let axis_file = robots().join("single-axis.toml");
    let panda = Robot::read(&panda_file).unwrap();
    let bring_up = reprise_core::blob::SkillBlob::<7, 8>::encode;
    let b = panda.exercise_blob::<7, 8>(3000, 1.0, "panda").unwrap();
    let mut bytes = vec![0u8; blob::encoded_len(7, 8)];
    bring_up(&b, &mut bytes).unwrap();
    let out = tmp.path().join("out.bin");
    let refused = |skill: &Path, robot: &Path, needle: &str| {
        fails_with(
            &[
                "export",
                "--robot",
                s(robot),
                "--skill",
                s(skill),
                "--out",
                s(&out),
            ],
            needle,
        );
        assert!(!out.exists(), "{needle}: nothing may be written");
    };
    // another shape
    let good = tmp.path().join("panda.json");
    skill_of::<7, 8, 56>(&bytes, &panda, panda.skill.width, 3.0, &good);
    refused(&good, &axis_file, "has 7 joints; robot file");
    refused(&good, &axis_file, "(single-axis) has 1");
    // another basis width
    let wide = tmp.path().join("wide.json");
    skill_of::<7, 8, 56>(&bytes, &panda, 0.2, 3.0, &wide);
    refused(&wide, &panda_file, "has the basis width 0.2; robot file");
    // not a whole number of 1 ms ticks, and longer than the robot's longest movement (20 s)
    let odd = tmp.path().join("odd.json");
    skill_of::<7, 8, 56>(&bytes, &panda, panda.skill.width, 3.0005, &odd);
    refused(
        &odd,
        &panda_file,
        "not a whole number (1-65535) of 0.001 s ticks",
    );
    let long = tmp.path().join("long.json");
    skill_of::<7, 8, 56>(&bytes, &panda, panda.skill.width, 25.0, &long);
    refused(&long, &panda_file, "exceeds the robot profile");
    // a velocity limit above a joint's max speed (2.61 rad/s for the Panda's A5-A7)
    fails_with(
        &[
            "export",
            "--robot",
            s(&panda_file),
            "--skill",
            s(&good),
            "--out",
            s(&out),
            "--velocity-limit",
            "5",
        ],
        "exceeds the robot profile",
    );
    assert!(!out.exists());
    // the good one passes
    ok(&[
        "export",
        "--robot",
        s(&panda_file),
        "--skill",
        s(&good),
        "--out",
        s(&out),
    ]);
    assert_eq!(std::fs::read(&out).unwrap(), bytes);
}

#[test]
fn skill_show_reads_any_robots_skill_and_says_whether_the_robot_takes_it() {
    let tmp = tempfile::tempdir().unwrap();
    let panda_file = robots().join("panda-7dof.toml");
    let panda = Robot::read(&panda_file).unwrap();
    let b = panda.exercise_blob::<7, 8>(3000, 1.0, "panda").unwrap();
    let mut bytes = vec![0u8; blob::encoded_len(7, 8)];
    b.encode(&mut bytes).unwrap();
    let good = tmp.path().join("panda.json");
    skill_of::<7, 8, 56>(&bytes, &panda, panda.skill.width, 3.0, &good);
    let (out, _) = ok(&["skill", "show", s(&good), "--robot", s(&panda_file)]);
    assert!(out.contains("7 joints x 8 basis functions"), "{out}");
    assert!(out.contains("joint 7: mean from"), "{out}");
    assert!(
        out.contains("(robot A7: range [-2.8973, 2.8973], max speed 2.61)"),
        "{out}"
    );
    assert!(out.contains("for robot panda-7dof"), "{out}");
    assert!(
        out.contains(&format!("accepted: its blob is {} bytes", bytes.len())),
        "{out}"
    );
    let wide = tmp.path().join("wide.json");
    skill_of::<7, 8, 56>(&bytes, &panda, 0.2, 3.0, &wide);
    let (out, _) = ok(&["skill", "show", s(&wide), "--robot", s(&panda_file)]);
    assert!(
        out.contains("refused: ") && out.contains("basis width 0.2"),
        "{out}"
    );
    let axis = robots().join("single-axis.toml");
    let (out, _) = ok(&["skill", "show", s(&good), "--robot", s(&axis)]);
    assert!(
        out.contains("refused: the robot is 1 joints x 10 basis functions"),
        "{out}"
    );
}

/// The inner rates docs/firmware.md gives for the shipped robots ("Setpoints between ticks").
#[test]
fn the_shipped_robots_largest_inner_rates() {
    for (name, rate) in [
        ("planar-pusher", 37),
        ("panda-7dof", 7),
        ("single-axis", 13),
    ] {
        let r = Robot::read(&robots().join(format!("{name}.toml"))).unwrap();
        let got = match r.joints.len() {
            3 => reprise_core::SubTicks::<3, 6>::max_rate(&r.profile::<3>(name).unwrap().to_f32()),
            7 => reprise_core::SubTicks::<7, 8>::max_rate(&r.profile::<7>(name).unwrap().to_f32()),
            1 => reprise_core::SubTicks::<1, 10>::max_rate(&r.profile::<1>(name).unwrap().to_f32()),
            n => panic!("no robot of {n} joints here"),
        };
        assert_eq!(got, rate, "{name}");
    }
}
