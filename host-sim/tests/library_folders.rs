//! Library folders: `reprise library add` validates and adds
//! atomically, `reprise library list` shows ids, names, sources and distances, `reprise learn
//! --library DIR` learns from a folder, a learned skill records its provenance, and every refusal
//! leaves the library folder exactly as it was.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;
use common::{fails_with, ok, s, snapshot};
use reprise_sim::io::library;
use reprise_sim::io::skill_file::{Provenance, SkillFile};
use reprise_sim::sim::dataset::{self, Dataset};
use std::path::{Path, PathBuf};

fn write(dir: &Path, name: &str, f: &SkillFile) -> PathBuf {
    let p = dir.join(name);
    f.save(&p).unwrap();
    p
}

/// A file with `edit` applied and the checksum recomputed (what an attacker or a careless edit does).
fn edited(f: &SkillFile, edit: impl FnOnce(&mut SkillFile)) -> SkillFile {
    let mut f = f.clone();
    edit(&mut f);
    f.checksum = f.compute_checksum();
    f
}

#[test]
fn a_library_grows_and_keeps_its_history() {
    let dir = tempfile::tempdir().unwrap();
    let lib = dir.path().join("lib");
    for t in ["3", "7"] {
        let p = dir.path().join(format!("A-{t}.json"));
        common::builtin(t, &p);
        ok(&["library", "add", s(&lib), s(&p)]);
    }
    let run = dir.path().join("run");
    let (said, _) = ok(&[
        "learn",
        "--dataset",
        "A",
        "--target",
        "5",
        "--init",
        "partial",
        "--k",
        "2",
        "--library",
        s(&lib),
        "--iterations",
        "2",
        "--samples",
        "4",
        "--out",
        s(&run),
    ]);
    // the sources are named by their ids in the library, as `library list` numbers them
    for id in [1, 2] {
        let named = format!("skill {id} of {}", lib.display());
        assert!(said.contains(&named), "{named:?} missing from {said}");
    }
    let learned = run.join("skill.json");
    let (file, _) = SkillFile::load(&learned).unwrap();
    let entries = library::list(&lib).unwrap();
    match &file.provenance {
        Some(Provenance::Learned {
            target,
            init,
            k,
            sources,
            iterations,
            samples,
            ..
        }) => {
            assert_eq!(
                (target.as_str(), init.as_str(), *k, *iterations, *samples),
                ("task 5", "partial", 2, 2, 4)
            );
            let mut got: Vec<&str> = sources.iter().map(|s| s.checksum.as_str()).collect();
            let mut want: Vec<&str> = entries.iter().map(|e| e.file.checksum.as_str()).collect();
            got.sort_unstable();
            want.sort_unstable();
            assert_eq!(got, want, "the sources are the library's two skills");
        }
        other => panic!("provenance {other:?}"),
    }
    assert_eq!(file.dataset.as_deref(), Some("A"));
    let (stdout, _) = ok(&["library", "add", s(&lib), s(&learned)]);
    assert!(stdout.contains("as skill 3"), "{stdout}");
    let (list, _) = ok(&["library", "list", s(&lib)]);
    for needle in [
        "3 skills",
        "A-3",
        "built-in A-7 (5 scripted demonstrations)",
        "learned task 5, partial from [",
        "2x4",
        "descriptor distances",
    ] {
        assert!(list.contains(needle), "{needle:?} missing from {list}");
    }
    assert!(lib.join("003-learned-A-5-partial-k-2-seed-1.json").exists());
}

#[test]
fn every_refusal_leaves_the_library_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let lib = dir.path().join("lib");
    std::fs::create_dir(&lib).unwrap();
    let a3 = dataset::skill_file(Dataset::A, 3).unwrap();
    let a7 = dataset::skill_file(Dataset::A, 7).unwrap();
    for f in [&a3, &a7] {
        library::add(&lib, f, &f.to_skill().unwrap()).unwrap();
    }
    let before = snapshot(&lib);
    let b3 = dataset::skill_file(Dataset::B, 3).unwrap();
    let renamed = edited(&a3, |f| f.name = "A-3 again".into());
    let far = edited(&a7, |f| {
        for w in &mut f.mean[6..12] {
            *w += 100.0;
        }
    });
    let off = edited(&a7, |f| f.descriptor[9] = [1e6, 0.65]);
    let v1 = edited(&a7, |f| {
        f.version = 1;
        f.estimator = None;
        f.dataset = None;
        f.provenance = None;
    });
    let mut forged = a7.clone();
    forged.mean[0] += 0.01;
    let cases: Vec<(PathBuf, &str)> = vec![
        (
            write(dir.path(), "b3.json", &b3),
            "the skill is of dataset B, but the library's skill 1 (A-3) is of dataset A",
        ),
        (
            write(dir.path(), "a3.json", &a3),
            "already in the library as 1",
        ),
        (
            write(dir.path(), "renamed.json", &renamed),
            "duplicates that of skill 1 (A-3)",
        ),
        (write(dir.path(), "far.json", &far), "field `mean`"),
        (
            write(dir.path(), "off.json", &off),
            "field `descriptor[9]` is (1000000, 0.65) m, off the table",
        ),
        (
            write(dir.path(), "v1.json", &v1),
            "field `dataset` is missing",
        ),
        (write(dir.path(), "forged.json", &forged), "checksum"),
        (dir.path().join("missing.json"), "missing.json"),
    ];
    for (path, needle) in &cases {
        fails_with(&["library", "add", s(&lib), s(path)], needle);
        assert_eq!(
            snapshot(&lib),
            before,
            "refusing {} changed the library",
            path.display()
        );
    }
    // a locked library
    let lock = common::HeldLock::acquire(&lib, "a test holding the library");
    let a1 = write(
        dir.path(),
        "a1.json",
        &dataset::skill_file(Dataset::A, 1).unwrap(),
    );
    fails_with(&["library", "add", s(&lib), s(&a1)], "held by pid");
    lock.release();
    assert_eq!(
        snapshot(&lib),
        before,
        "refusing a locked library changed it"
    );
    // a library that did not exist is not left behind by a refusal
    let new = dir.path().join("new");
    fails_with(&["library", "add", s(&new), s(&cases[3].0)], "field `mean`");
    assert!(!new.exists(), "a refused add created the library folder");
}

#[test]
fn a_full_library_refuses_one_more() {
    let dir = tempfile::tempdir().unwrap();
    let lib = dir.path().join("lib");
    std::fs::create_dir(&lib).unwrap();
    for t in 1..=10 {
        let f = dataset::skill_file(Dataset::A, t).unwrap();
        library::add(&lib, &f, &f.to_skill().unwrap()).unwrap();
    }
    // six more, each task's path moved 5 cm (distinct descriptors, still on the table)
    for t in 1..=6 {
        let f = edited(&dataset::skill_file(Dataset::A, t).unwrap(), |f| {
            f.name = format!("A-{t} moved");
            for p in &mut f.descriptor {
                p[1] += 0.05;
            }
        });
        library::add(&lib, &f, &f.to_skill().unwrap()).unwrap();
    }
    assert_eq!(library::list(&lib).unwrap().len(), library::MAX_SKILLS);
    let before = snapshot(&lib);
    let extra = edited(&dataset::skill_file(Dataset::A, 7).unwrap(), |f| {
        f.name = "A-7 moved".into();
        for p in &mut f.descriptor {
            p[1] += 0.05;
        }
    });
    let p = write(dir.path(), "extra.json", &extra);
    fails_with(&["library", "add", s(&lib), s(&p)], "holds 16 skills");
    assert_eq!(snapshot(&lib), before);
    // and the full library is usable by learn
    let run = dir.path().join("run");
    ok(&[
        "learn",
        "--dataset",
        "A",
        "--target-path",
        s(&write_path(dir.path())),
        "--init",
        "partial",
        "--library",
        s(&lib),
        "--iterations",
        "1",
        "--samples",
        "2",
        "--out",
        s(&run),
    ]);
}

fn write_path(dir: &Path) -> PathBuf {
    let p = dir.join("target.csv");
    std::fs::write(&p, "x,y\n0,0.65\n-0.1,0.8\n").unwrap();
    p
}
