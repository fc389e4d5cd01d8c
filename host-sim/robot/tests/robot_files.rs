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
