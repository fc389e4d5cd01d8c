//! The firmware example's committed blob, the host replay and its accuracy (issue 5).
//!
//! - `firmware-example/skill.bin` is what `reprise export --dataset A --task 1` writes with the
//!   current code;
//! - its replay's digest is the golden value that the firmware prints under QEMU (`cargo xtask qemu`
//!   checks the firmware against the host, this test pins the host);
//! - every setpoint of the `f32` tick replay is within 1e-5 (rad, rad/s) of the `f64` direct evaluation
//!   of the skill's mean;
//! - `reprise export` and `reprise replay --digest` work end to end, and a corrupted blob is rejected.

use reprise_core::blob::decode;
use reprise_core::{Replay, promp};
use reprise_sim::cmd::export::{DEFAULT_VELOCITY_LIMIT, library_blob};
use reprise_sim::io::skill_file::SkillFile;
use reprise_sim::sim::dataset::{self, Dataset};
use reprise_sim::{BASIS, JOINTS, TICKS, WEIGHTS};
use std::path::PathBuf;
use std::process::Command;

/// The digest of the committed blob's replay (host and firmware).
const GOLDEN_DIGEST: &str = "281900f54d02d97b";

fn committed_blob_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../firmware-example/skill.bin")
}

fn committed_blob() -> Vec<u8> {
    std::fs::read(committed_blob_path()).expect("firmware-example/skill.bin is committed")
}

#[test]
fn committed_blob_is_what_export_writes() {
    let exported = library_blob(Dataset::A, 1, DEFAULT_VELOCITY_LIMIT).unwrap();
    assert_eq!(exported.len(), 128);
    assert!(
        exported == committed_blob(),
        "firmware-example/skill.bin is stale; regenerate it with\n  \
         cargo run -p reprise-sim --bin reprise -- export --dataset A --task 1 --out firmware-example/skill.bin\n\
         then update GOLDEN_DIGEST in this test (and check `cargo xtask qemu`)"
    );
}

#[test]
fn committed_blob_replays_to_the_golden_digest() {
    let skill = decode::<JOINTS, BASIS>(&committed_blob()).unwrap();
    let digest = format!("{:016x}", reprise_core::tick::digest(&skill));
    assert_eq!(
        digest, GOLDEN_DIGEST,
        "the setpoint stream changed: if intended, set GOLDEN_DIGEST to {digest} \
         (after checking that `cargo xtask qemu` still matches)"
    );
}

#[test]
fn f32_replay_is_within_1e5_of_the_f64_evaluation() {
    let skill = decode::<JOINTS, BASIS>(&committed_blob()).unwrap();
    let library = dataset::library_ref(Dataset::A).unwrap();
    let promp = &library[0].promp;
    let mean: &nalgebra::SVector<f64, WEIGHTS> = promp.mean();
    let mut replay = Replay::new(&skill);
    let (mut ep, mut ev) = (0.0f64, 0.0f64);
    for k in 0..TICKS {
        let sp = replay.tick_unclamped().unwrap();
        let z = (k + 1) as f64 / TICKS as f64;
        let exact = promp::evaluate::<f64, JOINTS, BASIS, WEIGHTS>(promp.basis(), mean, z);
        for j in 0..JOINTS {
            ep = ep.max((f64::from(sp.position[j]) - exact.position[j]).abs());
            ev = ev.max((f64::from(sp.velocity[j]) - exact.velocity[j]).abs());
        }
    }
    assert!(replay.tick_unclamped().is_none());
    println!("max |error| over {TICKS} ticks: position {ep:.3e} rad, velocity {ev:.3e} rad/s");
    assert!(ep < 1e-5, "position error {ep:e} rad");
    assert!(ev < 1e-5, "velocity error {ev:e} rad/s");
}

#[test]
fn export_and_replay_cli() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("skill.bin");
    let status = Command::new(env!("CARGO_BIN_EXE_reprise"))
        .args(["export", "--dataset", "A", "--task", "1", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    assert_eq!(std::fs::read(&out).unwrap(), committed_blob());
    // No temporary file is left beside the blob.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);

    let replay = Command::new(env!("CARGO_BIN_EXE_reprise"))
        .args(["replay", "--digest", "--blob"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(replay.status.success());
    let stdout = String::from_utf8(replay.stdout).unwrap();
    assert_eq!(stdout.trim(), format!("digest: {GOLDEN_DIGEST}"));

    let mut bytes = std::fs::read(&out).unwrap();
    bytes[60] ^= 1;
    std::fs::write(&out, &bytes).unwrap();
    let replay = Command::new(env!("CARGO_BIN_EXE_reprise"))
        .args(["replay", "--blob"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!replay.status.success());
    let stderr = String::from_utf8(replay.stderr).unwrap();
    assert!(stderr.contains("bad CRC"), "{stderr}");
}

#[test]
fn export_from_a_skill_file_equals_the_library_export() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("A-1.json");
    let library = dataset::library_ref(Dataset::A).unwrap();
    SkillFile::from_skill("A-1", &library[0])
        .save(&json)
        .unwrap();
    let out = dir.path().join("skill.bin");
    let status = Command::new(env!("CARGO_BIN_EXE_reprise"))
        .args(["export", "--skill"])
        .arg(&json)
        .arg("--out")
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    assert_eq!(std::fs::read(&out).unwrap(), committed_blob());
}
