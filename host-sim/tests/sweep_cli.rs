//! `reprise sweep`'s command line: `--samples N` is used, `--targets 1 1` runs each cell once,
//! `--repeats 0` and `--iterations 0` are refused before `sweep.json` is written (so the folder
//! still accepts a valid sweep), negative numbers are values, not flags, every size has an upper
//! bound, and `--dry-run` states the cost. Each check guards against a defect once found.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use std::path::Path;
use std::process::{Command, Output};

fn reprise() -> Command {
    Command::new(env!("CARGO_BIN_EXE_reprise"))
}

/// The tiny plan (target 2 of dataset A, the quick preset's 7 cells, 1 iteration of 5 samples), its
/// flags replaced by those of `extra` (`["--repeats", "0"]`), into `out`.
fn tiny(out: &Path, extra: &[&str]) -> Output {
    let mut flags: Vec<(String, Vec<String>)> = [
        ("--preset", "quick"),
        ("--dataset", "A"),
        ("--targets", "2"),
        ("--iterations", "1"),
        ("--samples", "5"),
    ]
    .iter()
    .map(|(f, v)| (f.to_string(), vec![v.to_string()]))
    .collect();
    let mut given: Vec<(String, Vec<String>)> = Vec::new();
    for a in extra {
        if a.starts_with("--") {
            given.push((a.to_string(), Vec::new()));
        } else if let Some(last) = given.last_mut() {
            last.1.push(a.to_string());
        }
    }
    for (f, v) in given {
        match flags.iter_mut().find(|(g, _)| *g == f) {
            Some(slot) => slot.1 = v,
            None => flags.push((f, v)),
        }
    }
    let mut cmd = reprise();
    cmd.arg("sweep");
    for (f, v) in &flags {
        cmd.arg(f).args(v);
    }
    cmd.arg("--out").arg(out).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn samples_are_honoured() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let o = tiny(&out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(plan["samples"], 5);
    let cell = std::fs::read_dir(out.join("cells"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let ck = std::fs::read_to_string(cell.join("checkpoint.json")).unwrap();
    assert!(
        ck.contains("\\\"samples\\\":5"),
        "the run did not use 5 samples"
    );
}

#[test]
fn bad_arguments_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let cases: &[(&[&str], &str)] = &[
        (&["--targets", "1", "1"], "--targets names task 1 twice"),
        (
            &["--repeats", "0"],
            "--repeats must be between 1 and 100, got 0",
        ),
        (
            &["--repeats", "-1"],
            "--repeats must be between 1 and 100, got -1",
        ),
        (
            &["--repeats", "101"],
            "--repeats must be between 1 and 100, got 101",
        ),
        (
            &["--iterations", "0"],
            "--iterations must be between 1 and 20000, got 0",
        ),
        (
            &["--iterations", "-5"],
            "--iterations must be between 1 and 20000, got -5",
        ),
        (
            &["--samples", "100000000"],
            "--samples must be between 2 and 10000, got 100000000",
        ),
        (
            &["--samples", "1"],
            "--samples must be between 2 and 10000, got 1",
        ),
        (
            &["--targets", "-1", "3"],
            "--targets value -1 is outside 1-10",
        ),
        (&["--targets", "11"], "--targets value 11 is outside 1-10"),
        (&["--shard", "-1/3"], "need 1 <= i <= n"),
        (&["--shard", "4/3"], "need 1 <= i <= n"),
        (&["--dataset", "C"], "C"),
    ];
    for (extra, needle) in cases {
        let o = tiny(&out, extra);
        assert!(!o.status.success(), "{extra:?} was accepted");
        let err = stderr(&o);
        assert!(
            err.contains(needle),
            "{extra:?}: {err:?} should say {needle:?}"
        );
        assert!(!out.exists(), "{extra:?}: something was written");
    }
    // the same folder then takes a valid sweep
    let o = tiny(&out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    // and refuses another plan, describing both in words, writing nothing new
    let before = std::fs::read(out.join("sweep.json")).unwrap();
    let o = tiny(&out, &["--repeats", "2"]);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(
        err.contains(
            "holds another sweep (preset quick, dataset A, target 2, 1 repeat x 1 iteration x 5 \
             samples), not this one (preset quick, dataset A, target 2, 2 repeats x 1 iteration x \
             5 samples)"
        ),
        "{err}"
    );
    assert!(!err.contains("Plan {"), "a Debug dump: {err}");
    assert_eq!(std::fs::read(out.join("sweep.json")).unwrap(), before);
}

#[test]
fn a_dry_run_prints_the_plan_and_its_cost_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("dry");
    let o = tiny(&out, &["--dry-run"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains(
            "plan: preset quick, dataset A, target 2, 1 repeat x 1 iteration x 5 samples"
        ),
        "{text}"
    );
    assert!(text.contains("cells: 7 (A: 7)"), "{text}");
    // 7 cells x (1 x (5 + 1) + 1) and Figure 5: the baseline, partial and full k = 2 runs and their
    // initial means
    assert!(text.contains("rollouts: 55 = 7 cells x (1 iterations x (5 samples + 1 mean) + 1 final mean) + 6 for Figure 5"), "{text}");
    assert!(text.contains("estimated wall time:"), "{text}");
    assert!(!out.exists(), "a dry run wrote {}", out.display());
    // a shard's share, and what a folder holds already
    let o = tiny(&out, &["--shard", "2/3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = tiny(&out, &["--dry-run", "--shard", "2/3"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("cells: 2 of the plan's 7 (A: 7) in shard 2/3"),
        "{text}"
    );
    assert!(
        text.contains("holds 2 finished cells of the plan: 0 of 2 still to run"),
        "{text}"
    );
}

#[test]
fn a_run_refuses_a_folder_with_an_edited_result_and_rebuilds_a_removed_one() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let o = tiny(&out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let cell = std::fs::read_dir(out.join("cells"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let result = cell.join("result.json");
    let original = std::fs::read_to_string(&result).unwrap();
    std::fs::write(
        &result,
        original.replacen("\"final_reward\":-", "\"final_reward\":-9", 1),
    )
    .unwrap();
    let summary = std::fs::read(out.join("summary.csv")).unwrap();
    let o = tiny(&out, &[]);
    assert!(!o.status.success(), "an edited result was accepted");
    let err = stderr(&o);
    assert!(
        err.contains("remove the file named below") && err.contains("checksum mismatch"),
        "{err}"
    );
    assert_eq!(std::fs::read(out.join("summary.csv")).unwrap(), summary);
    // removed, it is made again from the finished checkpoint, byte for byte
    std::fs::remove_file(&result).unwrap();
    let o = tiny(&out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&result).unwrap(), original);
    assert_eq!(std::fs::read(out.join("summary.csv")).unwrap(), summary);
}
