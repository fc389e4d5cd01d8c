//! What `reprise learn` refuses before it runs (a review of its inputs): one skill given twice in
//! `--library` (the same file, or a file of a task also named by id), the target task's own skill
//! given as a file, a KL bound below what REPS computes, a scale outside the robot's range, and an
//! output folder holding another program's files. Each refusal names what is wrong, exits non-zero
//! and leaves no folder behind (or the folder given as it was).
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;
use common::{builtin, fails_with, learn_a3, ok, s, snapshot};

/// One iteration of two samples of `learn_a3`.
fn learn<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = learn_a3(out, &["--iterations", "1", "--samples", "2"]);
    a.extend_from_slice(extra);
    a
}

#[test]
fn one_skill_twice_or_the_targets_own_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let four = dir.path().join("four.json");
    let copy = dir.path().join("copy.json");
    builtin("4", &four);
    std::fs::copy(&four, &copy).unwrap();
    let three = dir.path().join("three.json");
    builtin("3", &three);
    let out = dir.path().join("out");
    // the same file twice, and a copy of it: the same checksum
    fails_with(
        &learn(s(&out), &["--k", "2", "--library", s(&four), s(&four)]),
        "--library gives one skill twice",
    );
    fails_with(
        &learn(s(&out), &["--k", "2", "--library", s(&four), s(&copy)]),
        "have the same checksum",
    );
    // task 4 by id and its skill as a file: the same descriptor
    let e = fails_with(
        &learn(s(&out), &["--k", "2", "--library", "4", s(&four)]),
        "--library gives one skill twice",
    );
    assert!(e.contains("task 4") && e.contains("0.0000 m apart"), "{e}");
    // the target's own skill as a file (as an id it is refused too)
    fails_with(
        &learn(s(&out), &["--k", "1", "--library", s(&three)]),
        "is the target task 3's own skill",
    );
    fails_with(
        &learn(s(&out), &["--k", "1", "--library", "3"]),
        "a target is never in its own source library",
    );
    fails_with(
        &learn(s(&out), &["--library", "1", "4", "1"]),
        "--library names task 1 twice",
    );
    assert!(!out.exists());
    // distinct skills, by id and as a file, still learn
    ok(&learn(s(&out), &["--k", "2", "--library", "1", s(&four)]));
}

#[test]
fn a_kl_bound_or_a_scale_the_run_cannot_use_is_refused_up_front() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("nested").join("out");
    // below reps::MIN_EPSILON: refused before any rollout, naming the option
    fails_with(
        &learn(s(&out), &["--epsilon", "1e-7"]),
        "--epsilon must be finite and at least 1e-6",
    );
    // a search far wider than the robot's range, or narrower than REPS's floor
    for (scale, init) in [("1e300", "partial"), ("30", "full"), ("5e-324", "full")] {
        let mut a = learn(s(&out), &["--scale", scale]);
        a[6] = init; // --init's value
        fails_with(&a, "--scale must be between 1e-8");
    }
    assert!(!dir.path().join("nested").exists());
    // the bounds themselves are taken
    ok(&learn(s(&out), &["--scale", "29.16", "--epsilon", "1e-6"]));
}

#[test]
fn an_output_folder_of_another_program_is_refused_and_left_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let lib = dir.path().join("lib");
    let skill = dir.path().join("four.json");
    builtin("4", &skill);
    ok(&["library", "add", s(&lib), s(&skill)]);
    let before = snapshot(&lib);
    let e = fails_with(&learn(s(&lib), &[]), "which a learning run does not write");
    assert!(e.contains("001-"), "{e}");
    assert_eq!(snapshot(&lib), before);
    ok(&["library", "list", s(&lib)]);
    // a run's own folder resumes (here: is found finished) as before
    let run = dir.path().join("run");
    ok(&learn(s(&run), &[]));
    let done = snapshot(&run);
    ok(&learn(s(&run), &[]));
    assert_eq!(snapshot(&run), done);
}
