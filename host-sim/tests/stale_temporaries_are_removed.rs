//! The temporary files that a kill during an atomic write leaves (`.reprise-*.tmp`) are removed by
//! the next command that takes the folder's lock: learn, library add, sweep (in its cells' folders
//! too). Only regular files of that naming go.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;
use common::{TINY_SWEEP, builtin, learn_a3, ok, s};
use std::path::{Path, PathBuf};

/// Plant a partial temporary file in `dir` and return it.
fn plant(dir: &Path, name: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, b"{\"partial").unwrap();
    p
}

#[test]
fn learn_removes_stale_temporaries_of_its_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let stale = plant(&out, ".reprise-Ab3dEf.tmp");
    ok(&learn_a3(
        s(&out),
        &[
            "--iterations",
            "1",
            "--samples",
            "2",
            "--k",
            "1",
            "--library",
            "1",
        ],
    ));
    assert!(!stale.exists(), "{} is left", stale.display());
    assert!(out.join("skill.json").is_file());
}

#[test]
fn library_add_removes_stale_temporaries_and_keeps_other_files() {
    let dir = tempfile::tempdir().unwrap();
    let lib = dir.path().join("lib");
    let stale = plant(&lib, ".reprise-x1Y2z3.tmp");
    let skill = dir.path().join("a1.json");
    builtin("1", &skill);
    ok(&["library", "add", s(&lib), s(&skill)]);
    assert!(!stale.exists(), "{} is left", stale.display());
    assert_eq!(std::fs::read_dir(&lib).unwrap().count(), 1);
}

#[test]
fn sweep_removes_stale_temporaries_in_its_cells() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let mut args = TINY_SWEEP.to_vec();
    args.extend(["--out", s(&out)]);
    ok(&args);
    let cell = common::cells_of(&out).into_iter().next().unwrap();
    let stale = [
        plant(&out, ".reprise-q1W2e3.tmp"),
        plant(&out.join("cells").join(&cell), ".reprise-r4T5y6.tmp"),
    ];
    ok(&args);
    for p in &stale {
        assert!(!p.exists(), "{} is left", p.display());
    }
}
