//! The edges a new user meets with `reprise learn`, `demo` and `lifelong`: `--library all
//! skill.json` works, `--epsilon -1` is a value, not a flag, `--samples 100000000` is refused
//! before allocating, a resumed run says so, the printed "final" reward is `curve.csv`'s last row,
//! the demo counts iterations to one common level, names the run of each progress line and says
//! first where its outputs go. Each check guards against a defect once found.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;
use common::{fails_with, learn_a3 as learn, ok, s};

/// `--library all skill.json` is every task but the target plus the file.
#[test]
fn library_all_and_a_skill_file() {
    let dir = tempfile::tempdir().unwrap();
    let skill = dir.path().join("b.json");
    let learned = dir.path().join("first");
    ok(&learn(
        s(&learned),
        &["--iterations", "1", "--samples", "2", "--library", "1", "2"],
    ));
    std::fs::copy(learned.join("skill.json"), &skill).unwrap();
    let out = dir.path().join("out");
    ok(&learn(
        s(&out),
        &[
            "--iterations",
            "1",
            "--samples",
            "2",
            "--k",
            "10",
            "--library",
            "all",
            s(&skill),
        ],
    ));
    // k = 10 of a library of 9 tasks and the file: both were taken
    let ck = std::fs::read_to_string(out.join("checkpoint.json")).unwrap();
    assert!(ck.contains("1,2,4,5,6,7,8,9,10"), "{ck}");
    assert!(ck.contains("b.json"), "{ck}");
}

/// Negative numbers reach validation.
#[test]
fn negative_numbers_reach_validation() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    fails_with(
        &learn(s(&out), &["--epsilon", "-1"]),
        "--epsilon must be finite and at least 1e-6",
    );
    fails_with(
        &learn(s(&out), &["--scale", "-0.5"]),
        "--scale must be between 1e-8",
    );
    // a combination rule outside mixture | average | blend0-blend100, named with the forms taken
    fails_with(
        &learn(s(&out), &["--combine", "blend101"]),
        "combination rule \"blend101\": expected mixture, average or blendP with P a percentage 0-100",
    );
    assert!(!out.exists());
}

/// Samples, iterations and k are bounded, with messages that state the bound, before
/// anything is allocated.
#[test]
fn upper_bounds_are_refused_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = s(&out);
    fails_with(
        &learn(o, &["--samples", "100000000"]),
        "--samples must be between 2 and 10000, got 100000000",
    );
    fails_with(
        &learn(o, &["--iterations", "1000000000"]),
        "--iterations must be between 1 and 20000, got 1000000000",
    );
    fails_with(
        &learn(o, &["--k", "1000"]),
        "--k 1000 must be between 1 and the library size 9",
    );
    fails_with(
        &["demo", "--iterations", "1000000000", "--out", o],
        "--iterations must be between 1 and 20000",
    );
    let life = [
        "lifelong",
        "--dataset",
        "A",
        "--start",
        "1,2",
        "--order",
        "3",
        "--out",
        o,
    ];
    let with = |extra: &[&'static str]| {
        let mut v: Vec<&str> = life.to_vec();
        v.extend_from_slice(extra);
        v
    };
    fails_with(
        &with(&["--samples", "100000000"]),
        "--samples must be between 2 and 10000",
    );
    fails_with(
        &with(&["--iterations", "100000"]),
        "--iterations must be between 1 and 20000",
    );
    fails_with(
        &with(&["--k", "3"]),
        "--k 3 is larger than the smallest start library (2 skills)",
    );
    fails_with(&with(&["--k", "1000"]), "--k 1000 must be between 1 and 16");
    fails_with(
        &["lifelong", "--orders", "1000", "--out", o],
        "--orders must be between 1 and 100",
    );
    // Refused before anything ran: the messages come from the argument checks, and nothing was
    // written (no timing bound: a slow machine is not a failure).
    assert!(!out.exists());
}

/// A resumed run says so; the printed rewards are named for what they are and the last
/// row of `curve.csv` is among them; progress lines name their run when not on a terminal.
#[test]
fn resume_final_reward_and_progress() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = s(&out);
    let (_, stderr) = ok(&learn(o, &["--iterations", "2", "--samples", "4"]));
    assert!(!stderr.contains("resuming"), "{stderr}");
    assert!(stderr.contains("A-3 partial: iteration 2 of 2"), "{stderr}");
    // a run killed (SIGKILL) after a checkpointed iteration says that it resumes, and from where.
    // It pauses after iteration 2 through the test hook: no polling, no clock.
    let out2 = dir.path().join("out2");
    let o2 = s(&out2);
    let args = learn(o2, &["--iterations", "100", "--samples", "4"]);
    let ck = out2.join("checkpoint.json");
    let mut child = common::paused_after(&args, 2);
    child.kill().unwrap();
    assert!(!child.wait().unwrap().success(), "the run finished first");
    assert!(!out2.join("curve.csv").exists(), "the killed run finished");
    let done = reprise_sim::learn::episodic::State::load(&ck)
        .unwrap()
        .records
        .len();
    assert_eq!(done, 2, "the checkpoint is not that of iteration 2");
    let (stdout, stderr) = ok(&args);
    assert!(
        stderr.contains(&format!(
            "A-3 partial: resuming from iteration {done} of 100"
        )),
        "{stderr}"
    );
    let curve = std::fs::read_to_string(out2.join("curve.csv")).unwrap();
    let last: f64 = curve
        .lines()
        .last()
        .unwrap()
        .split(',')
        .nth(2)
        .unwrap()
        .parse()
        .unwrap();
    assert!(stdout.contains("of the learned mean"), "{stdout}");
    assert!(
        stdout.contains(&format!(
            "curve.csv's last row, iteration 99, is the mean before it: {last:.4}"
        )),
        "{stdout}"
    );
}

/// The demo says where its outputs go first, compares the runs at a common reward
/// level, and names the run on every progress line.
#[test]
fn demo_outputs_level_and_progress() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let (stdout, stderr) = ok(&["demo", "--iterations", "2", "--out", s(&out)]);
    let first = stdout.lines().next().unwrap();
    let abs = std::fs::canonicalize(&out).unwrap();
    assert!(
        first.contains(&format!("outputs go to {}", abs.display())),
        "{stdout}"
    );
    assert!(stdout.contains("iters to R >= "), "{stdout}");
    assert!(!stdout.contains("95%"), "{stdout}");
    for run in ["A-7 full", "A-7 partial", "A-7 baseline"] {
        assert!(
            stderr.contains(&format!("{run}: iteration 2 of 2")),
            "{run} missing from {stderr}"
        );
    }
}
