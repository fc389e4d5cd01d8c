//! `reprise sweep merge` takes only what the plan says a shard folder should hold: an edited cell, a
//! cell of another program version or seed, or one cell's result copied into another cell's folder
//! is refused, not merged into `runs.csv`; a refused merge leaves no file in its output folder; an
//! incomplete array is reported with every missing cell, not only the first.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;

use common::{TINY_SWEEP as PLAN, cells_of, load, reprise, result_path, save_forged};
use reprise_sim::eval::sweep::result::CellResult;
use std::path::{Path, PathBuf};

/// Two shard folders of the tiny plan under `root`.
fn shards(root: &Path) -> Vec<PathBuf> {
    (1..=2)
        .map(|i| {
            let dir = root.join(format!("shard-{i}"));
            let out = reprise()
                .args(PLAN)
                .args(["--shard", &format!("{i}/2"), "--out"])
                .arg(&dir)
                .output()
                .unwrap();
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            dir
        })
        .collect()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.path().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

/// Merge `shards` into a fresh output folder; it must refuse with every `needle` in the message and
/// leave no output folder behind.
fn refused(root: &Path, shards: &[PathBuf], needles: &[&str]) -> String {
    let out = root.join("merged");
    let res = reprise()
        .args(["sweep", "merge", "--out"])
        .arg(&out)
        .args(shards)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&res.stderr).into_owned();
    assert!(!res.status.success(), "the merge was accepted");
    for n in needles {
        assert!(err.contains(n), "error {err:?} should mention {n:?}");
    }
    assert!(
        !out.exists(),
        "a refused merge left {} behind",
        out.display()
    );
    err
}

#[test]
fn merge_checks_every_result_against_the_plan() {
    let base = tempfile::tempdir().unwrap();
    let good = shards(base.path());
    // the good shards merge
    let ok = reprise()
        .args(["sweep", "merge", "--out"])
        .arg(base.path().join("ok"))
        .args(&good)
        .output()
        .unwrap();
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );

    let case = |name: &str, edit: &dyn Fn(&[PathBuf]), needles: &[&str]| {
        let root = base.path().join(name);
        let copies: Vec<PathBuf> = good
            .iter()
            .map(|s| {
                let c = root.join(s.file_name().unwrap());
                copy_dir(s, &c);
                c
            })
            .collect();
        edit(&copies);
        refused(&root, &copies, needles);
    };
    let first = cells_of(&good[1])[0].clone();
    // the error names the source shard and its file, e.g. `…/edited/shard-2: cells/…/result.json`
    let at = |case: &str| format!("{case}/shard-2: cells/{first}/result.json");

    // an edited value, the checksum left as it was
    case(
        "edited",
        &|c| {
            let p = result_path(&c[1], &first);
            let text = std::fs::read_to_string(&p).unwrap();
            let edited = text.replacen("\"final_reward\":-", "\"final_reward\":-1", 1);
            assert_ne!(edited, text);
            std::fs::write(&p, edited).unwrap();
        },
        &["checksum mismatch", &at("edited")],
    );
    // an edited value with a recomputed checksum: the reward is not checkable, but the whole
    // result is, when its fingerprint is edited too (another version or seed)
    case(
        "version",
        &|c| {
            let p = result_path(&c[1], &first);
            let mut r = load(&p);
            assert!(r.fingerprint.contains(" v"), "{}", r.fingerprint);
            r.fingerprint = r.fingerprint.replace(" v", " v9");
            save_forged(&p, r);
        },
        &[
            "other settings or by another program version",
            &at("version"),
        ],
    );
    case(
        "seed",
        &|c| {
            let p = result_path(&c[1], &first);
            let mut r = load(&p);
            r.fingerprint = r.fingerprint.replacen("\"seed\":", "\"seed\":1", 1);
            save_forged(&p, r);
        },
        &["other settings", &at("seed")],
    );
    // one cell's result copied into another cell's folder (of another shard)
    let other = cells_of(&good[0])[0].clone();
    case(
        "copied",
        &|c| {
            std::fs::copy(result_path(&c[0], &other), result_path(&c[1], &first)).unwrap();
        },
        &[
            &format!("holds the result of cell {other}, not of cell {first}"),
            &at("copied"),
        ],
    );
    // the same copy with its `cell` renamed and the checksum recomputed: caught by the fingerprint
    case(
        "renamed",
        &|c| {
            let mut r = load(&result_path(&c[0], &other));
            r.cell = first.clone();
            save_forged(&result_path(&c[1], &first), r);
        },
        &["other settings", &at("renamed")],
    );
    // a pack with a forged line is refused the same way, naming the pack's line
    case(
        "pack",
        &|c| {
            assert!(
                reprise()
                    .args(["sweep", "pack"])
                    .arg(&c[1])
                    .status()
                    .unwrap()
                    .success()
            );
            std::fs::remove_dir_all(c[1].join("cells")).unwrap();
            let pack = c[1].join("results.jsonl.gz");
            let lines =
                reprise_sim::eval::sweep::result::unpack(&std::fs::read(&pack).unwrap()).unwrap();
            let mut forged = lines.clone();
            let mut r = CellResult::parse(&lines[0]).unwrap();
            r.reward_of_mean[0] += 1.0;
            r.fingerprint.push(' ');
            r.checksum = r.compute_checksum().unwrap();
            forged[0] = r.to_line().unwrap();
            std::fs::write(
                &pack,
                reprise_sim::eval::sweep::result::pack(&forged).unwrap(),
            )
            .unwrap();
        },
        &["pack/shard-2: results.jsonl.gz line 1", "other settings"],
    );
    // a result of a cell that is not in the plan
    case(
        "foreign",
        &|c| {
            let dir = c[1].join("cells").join("A-t02-full-s1-r7");
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::copy(result_path(&c[1], &first), dir.join("result.json")).unwrap();
        },
        &["A-t02-full-s1-r7, which is not in the plan"],
    );
    // two shards holding one cell differently
    case(
        "conflict",
        &|c| {
            let dir = c[0].join("cells").join(&first);
            std::fs::create_dir_all(&dir).unwrap();
            let mut r = load(&result_path(&c[1], &first));
            r.mean_reward[0] += 0.5; // not covered by the fingerprint, so only a conflict shows it
            save_forged(&dir.join("result.json"), r);
        },
        &[&format!("cell {first} differs between shards")],
    );
}

#[test]
fn a_refused_merge_names_every_missing_cell_and_writes_nothing() {
    let root = tempfile::tempdir().unwrap();
    let s = shards(root.path());
    let missing = cells_of(&s[1]);
    assert!(missing.len() >= 3);
    let mut needles = vec!["of the plan's 7 cells are in none of the shard folders".to_string()];
    needles.extend(
        missing
            .iter()
            .map(|c| format!("cell {c} is in none of the shard folders")),
    );
    let needles: Vec<&str> = needles.iter().map(String::as_str).collect();
    let err = refused(root.path(), &s[..1], &needles);
    assert!(
        err.contains(&format!("{} of the plan's 7", missing.len())),
        "{err}"
    );
    // an output folder that exists already (empty) is left empty
    let out = root.path().join("existing");
    std::fs::create_dir_all(&out).unwrap();
    let res = reprise()
        .args(["sweep", "merge", "--out"])
        .arg(&out)
        .arg(&s[0])
        .output()
        .unwrap();
    assert!(!res.status.success());
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0);
}
