//! An output is only ever written over a regular file: an existing `--out` that is a symbolic link,
//! a named pipe or a folder is refused, naming it, and left exactly as it was.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;
use common::{fails_with, s};
use std::path::Path;

fn mkfifo(path: &Path) {
    let status = std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .unwrap();
    assert!(status.success(), "mkfifo {}", path.display());
}

/// The writers to try: `export` and `skill builtin`, each with `--out` at `out`.
fn writers(out: &str) -> Vec<Vec<String>> {
    [
        vec!["export", "--dataset", "A", "--task", "1", "--out", out],
        vec![
            "skill",
            "builtin",
            "--dataset",
            "A",
            "--task",
            "1",
            "--out",
            out,
        ],
    ]
    .into_iter()
    .map(|a| a.into_iter().map(String::from).collect())
    .collect()
}

fn refused(args: &[String], needle: &str) {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    fails_with(&args, needle);
}

#[test]
fn a_symbolic_link_at_out_is_refused_and_stays_a_link() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("precious.txt");
    std::fs::write(&target, b"keep me").unwrap();
    let link = dir.path().join("out.bin");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    for args in writers(s(&link)) {
        refused(&args, "is a symbolic link, not a regular file");
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read(&target).unwrap(), b"keep me");
    }
    // nothing else was written: the link, its target, no temporary file
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
}

#[test]
fn a_named_pipe_at_out_is_refused_and_stays_a_pipe() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("out.bin");
    mkfifo(&fifo);
    for args in writers(s(&fifo)) {
        refused(&args, "is a named pipe (FIFO), not a regular file");
        assert!(
            std::fs::symlink_metadata(&fifo)
                .unwrap()
                .file_type()
                .is_fifo()
        );
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn a_folder_at_out_is_refused_and_stays_a_folder() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("out.bin");
    std::fs::create_dir(&sub).unwrap();
    for args in writers(s(&sub)) {
        refused(&args, "is a folder, not a regular file");
        assert!(sub.is_dir());
        assert_eq!(std::fs::read_dir(&sub).unwrap().count(), 0);
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn a_regular_file_at_out_is_replaced() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.bin");
    std::fs::write(&out, b"old").unwrap();
    for args in writers(s(&out)) {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        common::ok(&args);
        assert_ne!(std::fs::read(&out).unwrap(), b"old");
    }
}
