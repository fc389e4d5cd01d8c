//! The lifelong loop: `reprise lifelong` starts from a few
//! demonstrated skills, learns the other tasks one after another from the library as it stands,
//! adds each learned skill to it, and compares with the baseline; a killed or repeated measurement
//! resumes, and a folder holding another plan is refused.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;
use common::{fails_with, ok, s};
use reprise_sim::io::library;
use reprise_sim::io::skill_file::Provenance;

#[test]
fn a_small_lifelong_measurement_grows_its_library_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("lf");
    let args = [
        "lifelong",
        "--dataset",
        "A",
        "--start",
        "3,7",
        "--order",
        "5,1,9",
        "--iterations",
        "2",
        "--samples",
        "4",
        "--out",
        s(&out),
    ];
    let (stdout, stderr) = ok(&args);
    assert!(
        stdout.lines().next().unwrap().contains("outputs go to"),
        "{stdout}"
    );
    assert!(stdout.contains("of the baseline's rollouts"), "{stdout}");
    assert!(stderr.contains("A order 1 [3/3] task 9"), "{stderr}");
    let csv = std::fs::read_to_string(out.join("lifelong.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 3, "{csv}");
    // the library grew by one skill per task, each learned from the library as it stood
    let entries = library::list(&out.join("A/order-1/library")).unwrap();
    assert_eq!(entries.len(), 5);
    for (e, (task, size)) in entries[2..].iter().zip([(5, 2), (1, 3), (9, 4)]) {
        match &e.file.provenance {
            Some(Provenance::Learned {
                target, sources, ..
            }) => {
                assert_eq!(target, &format!("task {task}"));
                assert_eq!(sources.len(), 2);
                // every source was in the library when the task was learned
                for src in sources {
                    assert!(
                        entries[..size]
                            .iter()
                            .any(|x| x.file.checksum == src.checksum),
                        "task {task}: source {} was not in the library",
                        src.name
                    );
                }
            }
            other => panic!("provenance {other:?}"),
        }
    }
    assert!(out.join("lifelong-a.svg").exists());
    // again: everything resumes from the checkpoints, the results are the same
    ok(&args);
    assert_eq!(
        std::fs::read_to_string(out.join("lifelong.csv")).unwrap(),
        csv
    );
    assert_eq!(
        library::list(&out.join("A/order-1/library")).unwrap().len(),
        5
    );
    // another plan in the same folder is refused
    let mut other = args.to_vec();
    other[6] = "5,1";
    fails_with(&other, "another plan");
}

#[test]
fn seeded_orders_on_both_datasets() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("lf");
    let (stdout, _) = ok(&[
        "lifelong",
        "--dataset",
        "both",
        "--orders",
        "3",
        "--start-size",
        "7",
        "--seed",
        "5",
        "--iterations",
        "1",
        "--samples",
        "2",
        "--out",
        s(&out),
    ]);
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 1 + 2 * 3, "{summary}");
    assert_eq!(
        std::fs::read_to_string(out.join("lifelong.csv"))
            .unwrap()
            .lines()
            .count(),
        1 + 2 * 3 * 3
    );
    assert!(
        stdout.contains("dataset A: the lifelong loop needed"),
        "{stdout}"
    );
    assert!(
        stdout.contains("dataset B: the lifelong loop needed"),
        "{stdout}"
    );
}

#[test]
fn an_order_drawn_twice_or_an_option_that_would_be_ignored_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("lf");
    // nine of ten tasks delivered: only ten orders exist, and seed 1 draws one of them twice
    fails_with(
        &[
            "lifelong",
            "--dataset",
            "A",
            "--start-size",
            "9",
            "--out",
            s(&out),
        ],
        "orders 2 and 3 are the same",
    );
    // a given order takes no drawing options, a given start set no drawn size
    for (option, value) in [("--orders", "5"), ("--seed", "9")] {
        fails_with(
            &[
                "lifelong",
                "--start",
                "3,7",
                "--order",
                "1,2",
                option,
                value,
                "--out",
                s(&out),
            ],
            "cannot be used with",
        );
    }
    fails_with(
        &[
            "lifelong",
            "--start",
            "3,7",
            "--start-size",
            "4",
            "--out",
            s(&out),
        ],
        "cannot be used with",
    );
    assert!(!out.exists());
}
