//! An output is never its own input: an output file that is the same file as an input, and an
//! output folder holding an input under a name the run writes, are refused naming both, and
//! nothing is written.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;
use common::{fails_with, ok, s, snapshot};
use reprise_sim::io::csv;
use reprise_sim::sim::dataset::{self, Dataset};
use std::path::Path;

fn builtin(out: &Path) {
    ok(&[
        "skill",
        "builtin",
        "--dataset",
        "A",
        "--task",
        "1",
        "--out",
        s(out),
    ]);
}

#[test]
fn export_refuses_to_write_the_blob_over_its_skill() {
    let dir = tempfile::tempdir().unwrap();
    let skill = dir.path().join("a.json");
    builtin(&skill);
    let link = dir.path().join("hard.json");
    std::fs::hard_link(&skill, &link).unwrap();
    let before = snapshot(dir.path());
    for out in [&skill, &link] {
        let e = fails_with(
            &["export", "--skill", s(&skill), "--out", s(out)],
            "refusing to write an output over its own input",
        );
        assert!(e.contains(s(&skill)) && e.contains(s(out)), "{e}");
        assert_eq!(snapshot(dir.path()), before);
    }
}

#[test]
fn skill_fit_refuses_to_write_over_a_demonstration_or_the_descriptor() {
    let dir = tempfile::tempdir().unwrap();
    let demos = dir.path().join("demos");
    ok(&[
        "skill",
        "demos",
        "--dataset",
        "A",
        "--task",
        "1",
        "--out",
        s(&demos),
    ]);
    let path = dir.path().join("path.csv");
    csv::write_path(
        &path,
        &dataset::library_ref(Dataset::A).unwrap()[0].descriptor,
    )
    .unwrap();
    let before = snapshot(dir.path());
    let (one, two) = (demos.join("demo-1.csv"), demos.join("demo-2.csv"));
    for out in [&one, &two, &path] {
        let e = fails_with(
            &[
                "skill",
                "fit",
                "--dataset",
                "A",
                "--demos",
                s(&one),
                s(&two),
                "--descriptor",
                s(&path),
                "--out",
                s(out),
            ],
            "refusing to write an output over its own input",
        );
        assert!(e.contains(s(out)), "{e}");
        assert_eq!(snapshot(dir.path()), before);
    }
}

#[test]
fn learn_refuses_a_folder_holding_its_library_skill_or_target_path() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    std::fs::create_dir(&run).unwrap();
    let skill = run.join("skill.json");
    builtin(&skill);
    let before = snapshot(dir.path());
    let e = fails_with(
        &[
            "learn",
            "--dataset",
            "A",
            "--target",
            "3",
            "--init",
            "partial",
            "--k",
            "1",
            "--iterations",
            "1",
            "--samples",
            "2",
            "--library",
            s(&skill),
            "--out",
            s(&run),
        ],
        "would overwrite its own input",
    );
    assert!(e.contains(s(&skill)) && e.contains("as skill.json"), "{e}");
    assert_eq!(snapshot(dir.path()), before);

    let run = dir.path().join("path-run");
    std::fs::create_dir(&run).unwrap();
    let curve = run.join("curve.csv");
    csv::write_path(
        &curve,
        &dataset::library_ref(Dataset::A).unwrap()[2].descriptor,
    )
    .unwrap();
    let before = snapshot(dir.path());
    let e = fails_with(
        &[
            "learn",
            "--dataset",
            "A",
            "--target-path",
            s(&curve),
            "--init",
            "partial",
            "--k",
            "1",
            "--iterations",
            "1",
            "--samples",
            "2",
            "--library",
            "1",
            "--out",
            s(&run),
        ],
        "would overwrite its own input",
    );
    assert!(e.contains(s(&curve)) && e.contains("as curve.csv"), "{e}");
    assert_eq!(snapshot(dir.path()), before);
}

#[test]
fn serve_refuses_a_folder_holding_its_skill() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    std::fs::create_dir(&run).unwrap();
    let skill = run.join("skill.json");
    builtin(&skill);
    let before = snapshot(dir.path());
    let out = common::reprise()
        .args([
            "serve",
            "--skill",
            s(&skill),
            "--out",
            s(&run),
            "--iterations",
            "1",
        ])
        .args(["--samples", "2"])
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{e}");
    assert!(e.contains("would overwrite its own input"), "{e}");
    assert!(e.contains(s(&skill)), "{e}");
    assert_eq!(snapshot(dir.path()), before);
}
