//! Refusals name what is actually wrong: a run file that is not a regular file says what it is; a
//! CSV file with another separator, a byte that is not UTF-8 or CR-only line endings says so, at
//! its row and column; huge numbers print in short form; refused arguments exit with status 1,
//! as every refused input does.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;
use common::{fails_with, learn_a3, ok, run, s};
use std::path::Path;

fn demos(dir: &Path) -> std::path::PathBuf {
    let d = dir.join("demos");
    ok(&[
        "skill",
        "demos",
        "--dataset",
        "A",
        "--task",
        "1",
        "--out",
        s(&d),
    ]);
    d
}

fn fit_fails(dir: &Path, demo: &Path, needle: &str) -> String {
    let d = demos(dir);
    let out = dir.join("skill.json");
    let e = fails_with(
        &[
            "skill",
            "fit",
            "--dataset",
            "A",
            "--demos",
            s(demo),
            s(&d.join("demo-2.csv")),
            "--out",
            s(&out),
        ],
        needle,
    );
    assert!(!out.exists());
    e
}

#[test]
fn learn_says_what_a_run_file_is_when_it_is_not_a_regular_file() {
    let dir = tempfile::tempdir().unwrap();
    type Make = fn(&Path);
    let cases: [(&str, Make); 3] = [
        ("a named pipe (FIFO)", |p| {
            assert!(
                std::process::Command::new("mkfifo")
                    .arg(p)
                    .status()
                    .unwrap()
                    .success()
            );
        }),
        ("a folder", |p| std::fs::create_dir(p).unwrap()),
        ("a symbolic link", |p| {
            std::os::unix::fs::symlink("/nonexistent-reprise-target", p).unwrap();
        }),
    ];
    for (i, (kind, make)) in cases.into_iter().enumerate() {
        let out = dir.path().join(format!("run-{i}"));
        std::fs::create_dir(&out).unwrap();
        make(&out.join("checkpoint.json"));
        let e = fails_with(
            &learn_a3(s(&out), &["--iterations", "1", "--samples", "2"]),
            &format!("holds checkpoint.json, which is {kind}, not a regular file"),
        );
        assert!(!e.contains("which a learning run does not write"), "{e}");
    }
}

#[test]
fn a_tab_separated_csv_is_named_as_such() {
    let dir = tempfile::tempdir().unwrap();
    let d = demos(dir.path());
    let tabbed = dir.path().join("tabbed.csv");
    let text = std::fs::read_to_string(d.join("demo-1.csv")).unwrap();
    std::fs::write(&tabbed, text.replace(',', "\t")).unwrap();
    fit_fails(
        dir.path(),
        &tabbed,
        "row 1: the fields are separated by tabs; this format separates them by commas",
    );
}

#[test]
fn a_byte_that_is_not_utf8_is_named_by_row_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let d = demos(dir.path());
    let bad = dir.path().join("bad.csv");
    let text = std::fs::read_to_string(d.join("demo-1.csv")).unwrap();
    let mut lines: Vec<Vec<u8>> = text.lines().map(|l| l.as_bytes().to_vec()).collect();
    // row 3, after `x,` : column 3 (the third character of the line)
    lines[2].splice(2..2, [0xff]);
    std::fs::write(&bad, lines.join(&b'\n')).unwrap();
    fit_fails(
        dir.path(),
        &bad,
        "row 3 column 3 (character 3 of line 3) holds the byte 0xff, which is not UTF-8",
    );
}

#[test]
fn cr_only_line_endings_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = demos(dir.path());
    let mac = dir.path().join("mac.csv");
    let text = std::fs::read_to_string(d.join("demo-1.csv")).unwrap();
    std::fs::write(&mac, text.replace('\n', "\r")).unwrap();
    let e = fit_fails(dir.path(), &mac, "its line endings are CR only");
    assert!(!e.contains("the header is"), "{e}");
}

#[test]
fn huge_numbers_are_printed_short() {
    let dir = tempfile::tempdir().unwrap();
    let d = demos(dir.path());
    let huge = dir.path().join("huge.csv");
    let text = std::fs::read_to_string(d.join("demo-1.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let fields: Vec<&str> = lines[3].split(',').collect();
    lines[3] = format!("{},1e308,{},{}", fields[0], fields[2], fields[3]);
    std::fs::write(&huge, lines.join("\n")).unwrap();
    let e = fit_fails(
        dir.path(),
        &huge,
        "(`q1`): 1e308 rad is outside joint 1's range",
    );
    assert!(!e.contains("0000000000000000"), "{e}");
    // an option's value too
    let e = fails_with(
        &learn_a3(s(&dir.path().join("o")), &["--scale", "1e308"]),
        "got 1e308",
    );
    assert!(!e.contains("0000000000000000"), "{e}");
}

#[test]
fn refused_arguments_exit_with_status_one() {
    for args in [
        &[
            "learn",
            "--dataset",
            "C",
            "--target",
            "1",
            "--init",
            "full",
            "--out",
            "x",
        ][..],
        &["export", "--out"][..],
        &["no-such-command"][..],
    ] {
        let out = run(args);
        assert_eq!(
            out.status.code(),
            Some(1),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(!out.stderr.is_empty());
    }
    for args in [
        &["--help"][..],
        &["--version"][..],
        &["learn", "--help"][..],
    ] {
        let out = run(args);
        assert_eq!(out.status.code(), Some(0), "{args:?}");
        assert!(!out.stdout.is_empty());
    }
}
