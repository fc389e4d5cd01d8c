//! The robot profile on the host: the simulation's arm is the profile's robot,
//! every library skill is admitted and replayed unaltered, and `reprise export` refuses a skill
//! whose mean trajectory leaves the profile, naming the joint, the time and the value.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use reprise_core::{PLANAR_PUSHER, PLANAR_PUSHER_F32, Replay, blob};
use reprise_sim::cmd::export::{self, DEFAULT_VELOCITY_LIMIT};
use reprise_sim::io::skill_file::SkillFile;
use reprise_sim::sim::dataset::{Dataset, library_ref};
use reprise_sim::sim::scene;
use reprise_sim::{BASIS, HostProMp, HostSkill, JOINTS, TICK_S, TICKS};
use std::process::Command;

/// The scene's limits are the profile's.
#[test]
fn the_simulated_arm_is_the_profiles_robot() {
    assert_eq!(scene::JOINT_LIMITS, PLANAR_PUSHER.position_limits);
    assert_eq!(f64::from(PLANAR_PUSHER.tick_us) * 1e-6, TICK_S);
    assert!(TICKS <= usize::from(PLANAR_PUSHER.max_ticks));
    assert_eq!(PLANAR_PUSHER.max_speed, [DEFAULT_VELOCITY_LIMIT; JOINTS]);
    assert_eq!(PLANAR_PUSHER.to_f32(), PLANAR_PUSHER_F32);
}

/// Every library skill of both datasets is exported, admitted, and replayed exactly as its mean (the
/// limiter never engages on them).
#[test]
fn library_skills_are_admitted_and_unaltered() {
    for dataset in Dataset::ALL {
        for (i, skill) in library_ref(dataset).unwrap().iter().enumerate() {
            let b = export::blob_of(&skill.promp, DEFAULT_VELOCITY_LIMIT)
                .unwrap_or_else(|e| panic!("{dataset}-{}: {e:#}", i + 1));
            let bytes = export::encode(&b);
            let decoded = blob::decode::<JOINTS, BASIS>(&bytes).unwrap();
            let mut limited = Replay::new(&decoded, &PLANAR_PUSHER_F32).unwrap();
            let mut mean = Replay::new_unchecked(&decoded, &PLANAR_PUSHER_F32);
            while let Some(sp) = limited.tick() {
                assert_eq!(Some(sp), mean.tick_unclamped(), "{dataset}-{}", i + 1);
            }
        }
    }
}

/// Library skill A-1 with every weight of joint `joint` shifted by `by` rad.
fn shifted_a1(joint: usize, by: f64) -> HostSkill {
    let skill = &library_ref(Dataset::A).unwrap()[0];
    let mut mean = *skill.promp.mean();
    for b in 0..BASIS {
        mean[joint * BASIS + b] += by;
    }
    HostSkill {
        promp: HostProMp::new(
            *skill.promp.basis(),
            mean,
            *skill.promp.cov(),
            skill.promp.obs_var(),
        )
        .unwrap(),
        descriptor: skill.descriptor,
    }
}

fn export_cli(skill: &HostSkill, extra: &[&str]) -> (bool, String) {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("skill.json");
    SkillFile::from_skill(
        "shifted",
        skill,
        reprise_sim::eval::experiment::library_estimator(),
    )
    .save(&json)
    .unwrap();
    let out = dir.path().join("skill.bin");
    let run = Command::new(env!("CARGO_BIN_EXE_reprise"))
        .args(["export", "--skill"])
        .arg(&json)
        .arg("--out")
        .arg(&out)
        .args(extra)
        .output()
        .unwrap();
    if !run.status.success() {
        assert!(!out.exists(), "a refused export must write nothing");
    }
    (run.status.success(), String::from_utf8(run.stderr).unwrap())
}

/// `reprise export` refuses a skill whose shapes fit but whose mean leaves the joint range, naming
/// the joint, the time and the value.
#[test]
fn export_refuses_a_skill_that_leaves_the_profile() {
    // A-1's joint 2 ranges over [-1.106, -0.758] rad, starting at -1.106; 1.7 rad lower it starts
    // at -2.805 rad, past -2.7 - 0.05.
    let (ok, err) = export_cli(&shifted_a1(2, -1.7), &[]);
    assert!(!ok);
    assert!(
        err.contains("exceeds the robot profile (error code 15)")
            && err.contains("joint 2 at t = 0.000 s: the mean trajectory is at -2.805"),
        "{err}"
    );
    // 1.6 rad lower it stays within the tolerance (the replay clamps it to the range): exported.
    let (ok, err) = export_cli(&shifted_a1(2, -1.6), &[]);
    assert!(ok, "{err}");
    // A velocity limit above the robot's max speed is refused too.
    let (ok, err) = export_cli(&shifted_a1(2, 0.0), &["--velocity-limit", "20"]);
    assert!(!ok);
    assert!(
        err.contains("velocity limit 20 rad/s exceeds the robot's max speed 3 rad/s"),
        "{err}"
    );
    // Below the skill's peak speed the controller would reshape the movement: refused, naming the
    // joint and the time; a limit that is not finite and positive is refused by name.
    let (ok, err) = export_cli(&shifted_a1(2, 0.0), &["--velocity-limit", "0.05"]);
    assert!(!ok);
    assert!(
        err.contains("the velocity limit 0.05 rad/s is below the skill's peak joint speed")
            && err.contains("(joint "),
        "{err}"
    );
    for bad in ["-1", "0", "NaN", "inf", "1e-40"] {
        let (ok, err) = export_cli(&shifted_a1(2, 0.0), &["--velocity-limit", bad]);
        assert!(!ok, "--velocity-limit {bad} was exported");
        assert!(err.contains("the velocity limit"), "{bad}: {err}");
    }
}
