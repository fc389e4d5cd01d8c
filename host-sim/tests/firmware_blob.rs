//! The firmware example's committed blob, the host replay and its accuracy.
//!
//! - `firmware-example/skill.bin` is what `reprise export --dataset A --task 1` writes with the
//!   current code;
//! - its replay's digest is the golden value that the firmware prints under QEMU (`cargo xtask qemu`
//!   checks the firmware against the host, this test pins the host);
//! - every setpoint of the `f32` tick replay is within 1e-5 (rad, rad/s) of the `f64` direct evaluation
//!   of the skill's mean;
//! - `reprise export` and `reprise replay --digest` work end to end, and a corrupted blob is rejected.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use reprise_core::blob::{SkillBlob, decode};
use reprise_core::{PLANAR_PUSHER_F32, Replay, promp};
use reprise_sim::cmd::export::{DEFAULT_VELOCITY_LIMIT, library_blob};
use reprise_sim::io::skill_file::SkillFile;
use reprise_sim::sim::dataset::{self, Dataset};
use reprise_sim::{BASIS, JOINTS, TICKS, WEIGHTS};
use std::path::PathBuf;
use std::process::Command;

/// The digest of the committed blob's replay (host and firmware). The robot profile's limiter does
/// not touch it: library skill A-1 keeps every bound, so its commands are the mean's, bit for bit.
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
    let digest = format!(
        "{:016x}",
        reprise_core::tick::digest(&skill, &PLANAR_PUSHER_F32)
    );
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
    let mut replay = Replay::new(&skill, &PLANAR_PUSHER_F32).unwrap();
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
    SkillFile::from_skill(
        "A-1",
        &library[0],
        reprise_sim::eval::experiment::library_estimator(),
    )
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

/// The digest of the limited variant of the committed blob (below): the limiter reshapes it, and
/// `cargo xtask qemu` checks that the firmware computes the same digest.
const LIMITED_DIGEST: &str = "2f35203ee85a560b";

/// The committed blob with velocity limits of 0.2 rad/s and 0.5 rad added to every weight of joint
/// 1 (up to 2.709 rad, past the 2.7 rad limit, inside the tolerance): `xtask::qemu::limited_variant`.
fn limited_blob() -> SkillBlob<JOINTS, BASIS> {
    let b = decode::<JOINTS, BASIS>(&committed_blob()).unwrap();
    let mut weights = *b.weights();
    for w in &mut weights[1] {
        *w += 0.5;
    }
    SkillBlob::new(
        b.width(),
        b.tick_us(),
        b.ticks(),
        *b.position_limits(),
        [0.2; JOINTS],
        weights,
    )
    .unwrap()
}

/// The limiter's golden digest. Position steps stay within 0.2 rad/s x 4 ms, and
/// joint 1 is braked into its limit and pinned there with zero velocity.
#[test]
fn limited_blob_replays_to_its_golden_digest() {
    let skill = limited_blob();
    let mut replay = Replay::new(&skill, &PLANAR_PUSHER_F32).unwrap();
    let mut prev = replay.hold().position;
    let mut pinned = 0;
    while let Some(sp) = replay.tick() {
        for (p, q) in sp.position.iter().zip(&prev) {
            assert!((p - q).abs() <= 0.2 * 0.004 + 1e-6);
            assert!(*p <= 2.7f32);
        }
        if sp.position[1] == 2.7f32 {
            assert!(sp.velocity[1] <= 0.0);
            pinned += 1;
        }
        prev = sp.position;
    }
    assert!(pinned > 0, "joint 1 never reached its limit");
    let digest = format!(
        "{:016x}",
        reprise_core::tick::digest(&skill, &PLANAR_PUSHER_F32)
    );
    assert_eq!(
        digest, LIMITED_DIGEST,
        "the limited setpoint stream changed: if intended, set LIMITED_DIGEST to {digest} \
         (after checking that `cargo xtask qemu` still matches)"
    );
}

/// Every single-bit flip (1024) and every truncation (0-127 bytes) of the committed blob is refused
/// before a replay could start: by the decoder or, for none of them, the profile.
#[test]
fn every_flip_and_truncation_of_the_committed_blob_is_refused() {
    let good = committed_blob();
    for bit in 0..good.len() * 8 {
        let mut b = good.clone();
        b[bit / 8] ^= 1 << (bit % 8);
        assert!(decode::<JOINTS, BASIS>(&b).is_err(), "flip of bit {bit}");
    }
    for len in 0..good.len() {
        assert!(
            decode::<JOINTS, BASIS>(&good[..len]).is_err(),
            "{len} bytes"
        );
    }
}

fn replay_cli(bytes: &[u8]) -> (bool, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("skill.bin");
    std::fs::write(&path, bytes).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_reprise"))
        .args(["replay", "--blob"])
        .arg(&path)
        .output()
        .unwrap();
    (out.status.success(), String::from_utf8(out.stderr).unwrap())
}

/// `reprise replay` on a short blob names the blob's size, 128 bytes (not the 4 or 8 bytes of the
/// field it could not read).
#[test]
fn replay_of_a_short_blob_says_it_expects_128_bytes() {
    let good = committed_blob();
    for len in [0, 3, 5, 100] {
        let (ok, err) = replay_cli(&good[..len]);
        assert!(!ok);
        assert!(
            err.contains(&format!("truncated blob: {len} bytes, expected 128")),
            "{len} bytes: {err}"
        );
    }
}

/// A file longer than a blob is refused as oversized with its size, without being read whole; a
/// stream without end (`/dev/zero`) is refused unread, as every file that is not a regular one.
#[test]
fn replay_refuses_a_longer_file_without_reading_it_whole() {
    let mut long = committed_blob();
    long.resize(1 << 20, 0);
    let (ok, err) = replay_cli(&long);
    assert!(!ok);
    assert!(
        err.contains("oversized blob: 1048576 bytes, expected 128 (error code 7)"),
        "{err}"
    );
    let out = Command::new(env!("CARGO_BIN_EXE_reprise"))
        .args(["replay", "--blob", "/dev/zero"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("blob /dev/zero is not a regular file"),
        "{err}"
    );
}

/// CRC-valid blobs beyond the robot profile (limits of +-3.4e38 would command tens of thousands of
/// radians) are refused by `reprise replay` with the profile error's code, as the firmware does
/// (`cargo xtask qemu`), not replayed as given.
#[test]
fn replay_refuses_blobs_beyond_the_profile() {
    let b = decode::<JOINTS, BASIS>(&committed_blob()).unwrap();
    let lim = *b.position_limits();
    let (vel, w) = (*b.velocity_limits(), *b.weights());
    let cases = [
        (
            [[-3.4e38, 3.4e38]; 3],
            b.tick_us(),
            vel,
            w,
            13,
            "limits [-3.4e38, 3.4e38]",
        ),
        (lim, 1, vel, w, 11, "tick is 1 us"),
        (lim, b.tick_us(), vel, [[100.0; 6]; 3], 15, "at 100 rad"),
        (
            lim,
            b.tick_us(),
            [3.4e38; 3],
            w,
            14,
            "velocity limit 3.4e38",
        ),
    ];
    for (limits, tick, velocity, weights, code, says) in cases {
        let blob =
            SkillBlob::<JOINTS, BASIS>::new(b.width(), tick, b.ticks(), limits, velocity, weights)
                .unwrap();
        let (ok, err) = replay_cli(&reprise_sim::cmd::export::encode(&blob));
        assert!(!ok);
        assert!(
            err.contains("refused by the robot profile")
                && err.contains(says)
                && err.contains(&format!("(error code {code})")),
            "{err}"
        );
    }
}
