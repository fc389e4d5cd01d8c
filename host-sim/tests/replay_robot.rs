//! `reprise replay --robot FILE` replays a blob of any shipped robot under that robot's profile,
//! with the digest the C firmware prints for it (`cargo xtask qemu-c`), refuses a blob of another
//! shape or tick naming both, and `--csv` writes every commanded setpoint and its pictures.
#![allow(clippy::unwrap_used)]

mod common;

use common::{fails_with, ok, s};
use reprise_robot::examples::{Example, examples};
use std::path::{Path, PathBuf};

fn robots() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("robots")
}

fn shipped() -> Vec<Example> {
    let blob = std::fs::read(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../firmware-example/skill.bin"),
    )
    .unwrap();
    examples(&robots(), &blob).unwrap()
}

fn robot_file(ex: &Example) -> PathBuf {
    robots().join(format!("{}.toml", ex.robot.name))
}

fn write_blob(dir: &Path, ex: &Example) -> PathBuf {
    let path = dir.join(format!("{}.bin", ex.robot.name));
    std::fs::write(&path, &ex.blob).unwrap();
    path
}

#[test]
fn every_shipped_robot_replays_with_the_c_firmwares_digest() {
    let tmp = tempfile::tempdir().unwrap();
    let ex = shipped();
    for e in &ex {
        let blob = write_blob(tmp.path(), e);
        let (out, _) = ok(&[
            "replay",
            "--robot",
            s(&robot_file(e)),
            "--blob",
            s(&blob),
            "--digest",
        ]);
        assert_eq!(
            out,
            format!("digest: {:016x}\n", e.digest),
            "{}",
            e.robot.name
        );
    }
    // the pusher's file and the compiled-in profile replay alike
    let pusher = write_blob(tmp.path(), &ex[0]);
    let (plain, _) = ok(&["replay", "--blob", s(&pusher), "--digest"]);
    assert_eq!(plain, format!("digest: {:016x}\n", ex[0].digest));
}

#[test]
fn a_blob_of_another_shape_or_tick_is_refused_naming_both() {
    let tmp = tempfile::tempdir().unwrap();
    let ex = shipped();
    let panda = write_blob(tmp.path(), &ex[1]);
    let err = fails_with(
        &[
            "replay",
            "--robot",
            s(&robot_file(&ex[0])),
            "--blob",
            s(&panda),
        ],
        "is 7 joints x 8 basis functions; robot file",
    );
    assert!(
        err.contains("(planar-pusher) is 3 x 6 (error code 3)"),
        "{err}"
    );
    // the same arm at another tick: the profile's tick check, both values named
    let text = std::fs::read_to_string(robot_file(&ex[1]))
        .unwrap()
        .replace("tick_us = 1000", "tick_us = 2000");
    let slow = tmp.path().join("panda-2ms.toml");
    std::fs::write(&slow, text).unwrap();
    let csv = tmp.path().join("never.csv");
    let err = fails_with(
        &[
            "replay",
            "--robot",
            s(&slow),
            "--blob",
            s(&panda),
            "--csv",
            s(&csv),
        ],
        "(error code 11)",
    );
    assert!(err.contains("1000") && err.contains("2000"), "{err}");
    assert!(!csv.exists(), "a refused replay wrote its CSV");
    // a shape the program does not replay
    let two = tmp.path().join("two-basis.toml");
    let text = std::fs::read_to_string(robot_file(&ex[2]))
        .unwrap()
        .replace("basis_per_joint = 10", "basis_per_joint = 2");
    std::fs::write(&two, text).unwrap();
    fails_with(
        &["replay", "--robot", s(&two), "--blob", s(&panda)],
        "1 joints x 2 basis functions is not a shape",
    );
}

#[test]
fn csv_holds_every_setpoint_within_the_profile_and_its_pictures() {
    let tmp = tempfile::tempdir().unwrap();
    let ex = shipped();
    let panda = &ex[1];
    let blob = write_blob(tmp.path(), panda);
    let csv = tmp.path().join("panda.csv");
    let (out, _) = ok(&[
        "replay",
        "--robot",
        s(&robot_file(panda)),
        "--blob",
        s(&blob),
        "--csv",
        s(&csv),
    ]);
    assert!(
        out.ends_with(&format!("digest: {:016x}\n", panda.digest)),
        "{out}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 1 + 2 * 7);
    assert_eq!((header[0], header[1], header[8]), ("t_s", "q1", "qd1"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 3001, "the start and 3000 ticks");
    assert_eq!(rows[0][0], 0.0);
    assert!(
        (rows[3000][0] - 3.0).abs() < 1e-9,
        "the last tick ends at 3 s"
    );
    for row in &rows {
        for (j, joint) in panda.robot.joints.iter().enumerate() {
            let (q, qd) = (row[1 + j], row[8 + j]);
            assert!(q >= joint.position[0] && q <= joint.position[1], "{row:?}");
            assert!(qd.abs() <= joint.max_speed, "{row:?}");
        }
    }
    for what in ["position", "velocity"] {
        let svg = std::fs::read_to_string(tmp.path().join(format!("panda-{what}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("joint 7"), "{what}");
    }
}
