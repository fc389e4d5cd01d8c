//! `reprise sweep carry`: after a change of the program, a new sweep folder starts from the old
//! one's results that are still the current program's, and the sweep then runs only the others.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;

use common::{TINY_SWEEP, cells_of, fails_with, load, ok, result_path, s, save_forged};
use reprise_sim::eval::sweep::result::{self, CellResult};
use std::path::{Path, PathBuf};

/// The tiny plan run into `old` in a fresh temporary folder: (the folder, `old`).
fn old_run() -> (tempfile::TempDir, PathBuf) {
    let base = tempfile::tempdir().unwrap();
    let old = base.path().join("old");
    ok(&[&TINY_SWEEP[..], &["--out", s(&old)]].concat());
    (base, old)
}

/// `reprise sweep carry FROM --out TO`.
fn carry_args<'a>(from: &'a Path, to: &'a Path) -> [&'a str; 5] {
    ["sweep", "carry", s(from), "--out", s(to)]
}

/// Give `cell`'s result in `dir` another fingerprint with a valid checksum, as a result of an
/// earlier program version (other settings) would have.
fn with_other_settings(dir: &Path, cell: &str) {
    let path = result_path(dir, cell);
    let mut r = load(&path);
    let before = r.fingerprint.clone();
    r.fingerprint = r.fingerprint.replace("\"epsilon\":0.5", "\"epsilon\":0.25");
    assert_ne!(r.fingerprint, before, "the fingerprint names epsilon");
    save_forged(&path, r);
}

#[test]
fn carry_keeps_the_current_results_and_the_sweep_reruns_only_the_others() {
    let (base, old) = old_run();
    let all = cells_of(&old);
    assert_eq!(all.len(), 7);
    // One cell "ran with other settings".
    let changed = &all[3];
    with_other_settings(&old, changed);
    // The old folder as it stands is refused by the sweep itself...
    fails_with(
        &[&TINY_SWEEP[..], &["--out", s(&old)]].concat(),
        "other settings",
    );

    // ... and carried: six results kept, the changed one named and left behind.
    let new = base.path().join("new");
    let (said, _) = ok(&carry_args(&old, &new));
    assert!(said.contains("carried 6 of the plan's 7 cells"), "{said}");
    assert!(
        said.contains(&format!(
            "1 left behind (computed with other settings or by another program version): {changed}"
        )),
        "{said}"
    );
    assert!(!new.join("cells").exists());
    assert_eq!(
        std::fs::read(new.join("sweep.json")).unwrap(),
        std::fs::read(old.join("sweep.json")).unwrap()
    );
    let lines = result::unpack(&std::fs::read(new.join("results.jsonl.gz")).unwrap()).unwrap();
    let kept: Vec<String> = lines
        .iter()
        .map(|l| CellResult::parse(l).unwrap().cell)
        .collect();
    assert_eq!(kept.len(), 6);
    assert!(!kept.contains(changed));

    // The sweep on the new folder runs the one cell, and its outputs are the old run's, byte for
    // byte (the old summary was written before the result was replaced).
    let (plan, _) = ok(&[&TINY_SWEEP[..], &["--dry-run", "--out", s(&new)]].concat());
    assert!(
        plan.contains("holds 6 finished cells of the plan: 1 of 7 still to run"),
        "{plan}"
    );
    ok(&[&TINY_SWEEP[..], &["--out", s(&new)]].concat());
    assert_eq!(cells_of(&new), vec![changed.clone()]);
    for f in ["summary.csv", "runs.csv"] {
        assert_eq!(
            std::fs::read(new.join(f)).unwrap(),
            std::fs::read(old.join(f)).unwrap(),
            "{f}"
        );
    }

    // A second carry into an existing folder is refused.
    fails_with(&carry_args(&old, &new), "exists");
}

/// A refused carry names the cause and writes nothing.
fn refused(old: &Path, needle: &str) {
    let new = old.with_file_name("new");
    fails_with(&carry_args(old, &new), needle);
    assert!(
        !new.exists(),
        "a refused carry left {} behind",
        new.display()
    );
}

#[test]
fn carry_refuses_a_damaged_result_and_writes_nothing() {
    let (_base, old) = old_run();
    let cell = cells_of(&old)[1].clone();
    let path = result_path(&old, &cell);
    // an edit without a new checksum: integrity, not a change of settings
    let text = std::fs::read_to_string(&path).unwrap();
    let edited = text.replacen("\"reward_of_mean\":[-", "\"reward_of_mean\":[-1", 1);
    assert_ne!(edited, text);
    std::fs::write(&path, edited).unwrap();
    refused(&old, &format!("cells/{cell}/result.json"));
}

/// Damage that a recomputed checksum hides is still damage: a current result whose counts do not
/// fit the plan is refused, not left behind as "changed".
#[test]
fn carry_refuses_a_current_result_that_does_not_fit_the_plan() {
    let (_base, old) = old_run();
    let path = result_path(&old, &cells_of(&old)[2]);
    let mut r = load(&path);
    r.failed[0] = 99; // more failed rollouts than the iteration's 4 samples and its mean
    save_forged(&path, r);
    refused(&old, "failed rollouts");
}

/// A cell held twice with different bytes, in its folder and in the pack, is refused even when
/// one copy is current and the other changed.
#[test]
fn carry_refuses_a_cell_held_twice_differently() {
    let (_base, old) = old_run();
    ok(&["sweep", "pack", s(&old)]);
    with_other_settings(&old, &cells_of(&old)[4]);
    refused(&old, "held twice with different results");
}
