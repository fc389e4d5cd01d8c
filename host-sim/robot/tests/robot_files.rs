//! The shipped robot files: each reads, the pusher's equals the core's compiled-in profile, and each
//! example blob passes its robot's profile.
#![allow(clippy::unwrap_used)]

use reprise_robot::{Robot, examples};
use std::path::PathBuf;

fn robots() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("robots")
}

#[test]
fn the_pusher_file_is_the_core_profile() {
    let path = robots().join("planar-pusher.toml");
    let r = Robot::read(&path).unwrap();
    assert_eq!(r.profile::<3>("").unwrap(), reprise_core::PLANAR_PUSHER);
    assert_eq!(r.skill.basis_per_joint, 6);
    assert_eq!(r.skill.width, 0.2);
}

#[test]
fn every_shipped_robot_reads_and_its_example_passes_its_profile() {
    let blob = std::fs::read(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../firmware-example/skill.bin"),
    )
    .unwrap();
    let ex = examples::examples(&robots(), &blob).unwrap();
    let names: Vec<&str> = ex.iter().map(|e| e.robot.name.as_str()).collect();
    assert_eq!(names, ["planar-pusher", "panda-7dof", "single-axis"]);
    let shapes: Vec<&str> = ex.iter().map(|e| e.shape.as_str()).collect();
    assert_eq!(shapes, ["3x6", "7x8", "1x10"]);
    // three robots, three different movements
    assert!(ex[0].digest != ex[1].digest && ex[1].digest != ex[2].digest);
    for e in &ex {
        let c = e.c_source();
        assert!(c.contains(&format!("robot_blob_len = {}", e.blob.len())));
        assert!(c.contains(&format!("robot_subtick_rate = {}", examples::SUBTICK_RATE)));
        assert_eq!(c.matches("0x").count(), e.blob.len());
    }
}

#[test]
fn a_robot_file_that_is_not_a_regular_file_is_refused() {
    let err = Robot::read(&robots()).unwrap_err().to_string();
    assert!(err.contains("not a regular file"), "{err}");
    let err = Robot::read(&robots().join("missing.toml"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("cannot read robot file"), "{err}");
}

/// The Rust constant the firmware example compiles in for the pusher's file is the core's
/// `PLANAR_PUSHER_F32`, number for number (so a firmware built from the file replays as one built
/// on the compiled-in profile).
#[test]
fn the_pusher_rust_profile_is_the_core_f32_profile() {
    let r = Robot::read(&robots().join("planar-pusher.toml")).unwrap();
    let p = reprise_core::PLANAR_PUSHER_F32;
    let f = |x: f32| {
        let s = format!("{x:?}");
        if s.contains(['.', 'e']) { s } else { s + ".0" }
    };
    let list = |xs: &[f32]| xs.iter().map(|&x| f(x)).collect::<Vec<_>>().join(", ");
    let limits: Vec<String> = p
        .position_limits
        .iter()
        .map(|[a, b]| format!("[{}, {}]", f(*a), f(*b)))
        .collect();
    let expected = format!(
        "RobotProfile {{\n    position_limits: [{}],\n    max_speed: [{}],\n    \
         max_acceleration: [{}],\n    range_tolerance: {},\n    tick_us: {},\n    max_ticks: {},\n}}",
        limits.join(", "),
        list(&p.max_speed),
        list(&p.max_acceleration),
        f(p.range_tolerance),
        p.tick_us,
        p.max_ticks
    );
    assert_eq!(r.rust_profile(), expected);
    let panda = Robot::read(&robots().join("panda-7dof.toml")).unwrap();
    assert_eq!(
        panda.rust_profile().matches("], [").count(),
        6,
        "seven joints' ranges"
    );
}

/// The digests of the shipped examples, which the host replay, the Rust firmware (`cargo xtask
/// qemu`) and the C firmware (`cargo xtask qemu-c`) must all print, and of their sub-ticks at
/// `SUBTICK_RATE`, which the host's `SubTicks` and the C firmware's inner loop must print. A change of the core's
/// arithmetic, of a robot file or of the bring-up movement changes them: if that is intended,
/// set the new values here and in docs/firmware.md.
#[test]
fn the_example_digests_are_pinned() {
    let blob = std::fs::read(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../firmware-example/skill.bin"),
    )
    .unwrap();
    let ex = examples::examples(&robots(), &blob).unwrap();
    let got: Vec<String> = ex.iter().map(|e| format!("{:016x}", e.digest)).collect();
    assert_eq!(got, examples::PINNED_DIGESTS);
    let got: Vec<String> = ex
        .iter()
        .map(|e| format!("{:016x}", e.subtick_digest))
        .collect();
    assert_eq!(got, examples::PINNED_SUBTICK_DIGESTS);
}
