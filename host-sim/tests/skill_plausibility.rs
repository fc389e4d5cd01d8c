//! Skill files that pass the checksum but are not plausible for the pusher (the checksum recomputed
//! after an edit): a mean weight of 100 rad, object paths at 1e6 m, a duration of 4 ms, another
//! `basis_width` or `duration_s` than the default basis's, a skill of dataset A in a dataset-B
//! library. Each is refused naming the field (another basis width is re-projected and said so),
//! and files are capped in size.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;
use common::{fails_with, ok, s};
use reprise_sim::io::skill_file::SkillFile;
use reprise_sim::sim::dataset::{self, Dataset};
use std::path::{Path, PathBuf};

fn edited(f: &SkillFile, edit: impl FnOnce(&mut SkillFile)) -> SkillFile {
    let mut f = f.clone();
    edit(&mut f);
    f.checksum = f.compute_checksum();
    f
}

fn learn_from(dataset: &str, file: &Path, out: &Path) -> Vec<String> {
    [
        "learn",
        "--dataset",
        dataset,
        "--target",
        "2",
        "--init",
        "partial",
        "--k",
        "1",
        "--library",
        s(file),
        "--iterations",
        "1",
        "--samples",
        "2",
        "--out",
        s(out),
    ]
    .map(String::from)
    .to_vec()
}

fn refused(dataset: &str, f: &SkillFile, dir: &Path, needle: &str) {
    let p = dir.join("skill.json");
    f.save(&p).unwrap();
    let out = dir.join("out");
    let a = learn_from(dataset, &p, &out);
    fails_with(&a.iter().map(String::as_str).collect::<Vec<_>>(), needle);
    assert!(!out.exists(), "a refused library file must not start a run");
}

#[test]
fn implausible_skill_files_are_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let a5 = dataset::skill_file(Dataset::A, 5).unwrap();
    // mean weights of 100 rad: the mean trajectory leaves the robot's range
    refused(
        "A",
        &edited(&a5, |f| f.mean[..6].iter_mut().for_each(|w| *w = 100.0)),
        d,
        "field `mean`: the skill exceeds the robot profile (error code 15)",
    );
    // one weight of 100 rad: the mean trajectory moves too fast
    refused(
        "A",
        &edited(&a5, |f| f.mean[3] = 100.0),
        d,
        "field `mean`: the skill exceeds the robot profile (error code 16)",
    );
    // an object path at 1e6 m
    refused(
        "A",
        &edited(&a5, |f| f.descriptor[40] = [1e6, 1e6]),
        d,
        "field `descriptor[40]` is (1000000, 1000000) m, off the table",
    );
    // a movement of 4 ms
    refused(
        "A",
        &edited(&a5, |f| f.duration_s = 0.004),
        d,
        "field `duration_s` is 0.004 s, but the pusher's movements last 5 s",
    );
    // a basis far narrower than the host's cannot be re-projected
    refused(
        "A",
        &edited(&a5, |f| f.basis_width = 0.01),
        d,
        "field `basis_width` is 0.01",
    );
    // a dataset-A skill in a dataset-B library
    refused(
        "B",
        &a5,
        d,
        "field `dataset` is A, but this library is dataset B",
    );
    // a dataset named otherwise than the program writes it: a library compares names as written
    refused(
        "A",
        &edited(&a5, |f| f.dataset = Some(" a".into())),
        d,
        "field `dataset` is \" a\": write it as A",
    );
    // a file without a dataset (version 1): refused with how to refit
    let v1 = edited(&a5, |f| {
        f.version = 1;
        f.estimator = None;
        f.dataset = None;
        f.provenance = None;
    });
    refused("A", &v1, d, "reprise skill fit --dataset A|B");
}

#[test]
fn another_basis_width_is_reprojected_and_said_so() {
    let dir = tempfile::tempdir().unwrap();
    let a5 = dataset::skill_file(Dataset::A, 5).unwrap();
    let wide = edited(&a5, |f| f.basis_width = 0.21);
    let p = dir.path().join("wide.json");
    wide.save(&p).unwrap();
    let out = dir.path().join("out");
    let a = learn_from("A", &p, &out);
    let (_, stderr) = ok(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(
        stderr.contains("re-projected from basis width 0.21 onto the host's 0.2"),
        "{stderr}"
    );
    // and `skill show` says it too
    let (stdout, _) = ok(&["skill", "show", s(&p), "--out", s(dir.path())]);
    assert!(stdout.contains("re-projected"), "{stdout}");
}

#[test]
fn skill_files_are_capped_in_size() {
    let dir = tempfile::tempdir().unwrap();
    let a5 = dataset::skill_file(Dataset::A, 5).unwrap();
    let mut text = serde_json::to_string_pretty(&a5).unwrap();
    text.push_str(&" ".repeat(2 << 20));
    let p: PathBuf = dir.path().join("huge.json");
    std::fs::write(&p, text).unwrap();
    let out = dir.path().join("out");
    let a = learn_from("A", &p, &out);
    fails_with(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        "more than the 1048576 bytes this program reads",
    );
}
