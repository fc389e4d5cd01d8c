//! One writer per output folder: `learn`, `sweep`, `demo`, `lifelong` and `library add` take an
//! exclusive lock on their output folder, and a second process on it fails at once, naming the
//! holder, instead of both running with the last writer winning.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;
use common::{fails_with, s, snapshot};

#[test]
fn a_second_process_on_a_locked_folder_fails_at_once_naming_the_holder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let skill = dir.path().join("a1.json");
    common::builtin("1", &skill);
    let lock = common::HeldLock::acquire(&out, "the test's own run");
    let holder = format!("held by pid {}: the test's own run", std::process::id());
    let commands: Vec<Vec<&str>> = vec![
        common::learn_a3(s(&out), &["--iterations", "50"]),
        vec![
            "sweep",
            "--preset",
            "quick",
            "--dataset",
            "A",
            "--targets",
            "2",
            "--iterations",
            "2",
            "--out",
            s(&out),
        ],
        vec!["sweep", "merge", "--out", s(&out), s(dir.path())],
        vec!["demo", "--iterations", "50", "--out", s(&out)],
        vec![
            "lifelong",
            "--dataset",
            "A",
            "--start",
            "1,2",
            "--order",
            "3",
            "--iterations",
            "50",
            "--out",
            s(&out),
        ],
        vec!["library", "add", s(&out), s(&skill)],
    ];
    let before = snapshot(&out);
    for args in &commands {
        // The message comes from the lock's non-blocking attempt: a command that waited for the
        // lock would never get here (no timing bound).
        let err = fails_with(args, "is in use by another reprise process");
        assert!(err.contains(&holder), "{args:?}: {err}");
        assert_eq!(
            snapshot(&out),
            before,
            "{args:?} wrote into the locked folder"
        );
    }
    lock.release();
    // released: the holder file is gone and the folder can be used
    assert!(!out.join(reprise_sim::io::lock::HOLDER_FILE).exists());
    common::ok(&["library", "add", s(&out), s(&skill)]);
}
