//! A command that fails removes what it created — the folder it made, the files it wrote that did
//! not exist before — and never what existed before. A full disk is played by a file size limit of
//! zero (`ulimit -f 0`, with `SIGXFSZ` ignored so that the write fails instead of killing).
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;
use common::{TINY_SWEEP, s, snapshot};
use std::process::Output;

/// Run `reprise args` where no file can grow past zero bytes.
fn on_a_full_disk(args: &[&str]) -> Output {
    let mut cmd = std::process::Command::new("sh");
    cmd.arg("-c")
        .arg("trap '' XFSZ; ulimit -f 0; exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_reprise"))
        .args(args);
    cmd.output().unwrap()
}

fn failed(out: &Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "should fail: {err}");
    err
}

#[test]
fn skill_demos_on_a_full_disk_leaves_no_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("new").join("demos");
    let err = failed(&on_a_full_disk(&[
        "skill",
        "demos",
        "--dataset",
        "A",
        "--task",
        "1",
        "--out",
        s(&out),
    ]));
    assert!(err.contains("demo-1.csv"), "{err}");
    assert!(!dir.path().join("new").exists(), "{err}");
}

#[test]
fn skill_demos_that_fails_midway_removes_the_files_it_wrote_only() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demos");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), b"mine").unwrap();
    std::fs::write(out.join("demo-1.csv"), b"old").unwrap();
    // the third file cannot be written: a folder holds its name
    std::fs::create_dir(out.join("demo-3.csv")).unwrap();
    let out_args = [
        "skill",
        "demos",
        "--dataset",
        "A",
        "--task",
        "1",
        "--out",
        s(&out),
    ];
    let err = failed(&common::run(&out_args));
    assert!(err.contains("demo-3.csv"), "{err}");
    let left = snapshot(&out);
    let names: Vec<&str> = left.keys().map(String::as_str).collect();
    // demo-2.csv, written by this run, is gone; demo-1.csv existed before and was replaced
    assert_eq!(names, ["demo-1.csv", "demo-3.csv/", "notes.txt"], "{err}");
    assert_eq!(left["notes.txt"], b"mine");
}

#[test]
fn sweep_on_a_full_disk_leaves_no_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let mut args = TINY_SWEEP.to_vec();
    args.extend(["--out", s(&out)]);
    let err = failed(&on_a_full_disk(&args));
    assert!(!out.exists(), "{err}");
}

#[test]
fn sweep_that_fails_keeps_a_folder_that_existed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    std::fs::create_dir(&out).unwrap();
    let mut args = TINY_SWEEP.to_vec();
    args.extend(["--out", s(&out)]);
    failed(&on_a_full_disk(&args));
    assert!(out.is_dir());
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0);
}
