//! `reprise sweep carry`: after a change of the program, a new sweep folder starts from the old
//! one's results that are still the current program's, and the sweep then runs only the others.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use reprise_sim::eval::sweep::result::{self, CellResult};
use std::path::Path;
use std::process::{Command, Output};

fn reprise(args: &[&str], dirs: &[&Path]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_reprise"));
    c.args(args);
    for d in dirs {
        c.arg(d);
    }
    c.output().unwrap()
}

/// The tiny plan: target 2 of dataset A, the quick preset's 7 cells, 1 iteration of 4 samples.
const PLAN: [&str; 11] = [
    "sweep",
    "--preset",
    "quick",
    "--dataset",
    "A",
    "--targets",
    "2",
    "--iterations",
    "1",
    "--samples",
    "4",
];

fn run_plan(out: &Path) -> Output {
    let mut args = PLAN.to_vec();
    args.push("--out");
    reprise(&args, &[out])
}

fn ok(o: &Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn cells(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir.join("cells"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

#[test]
fn carry_keeps_the_current_results_and_the_sweep_reruns_only_the_others() {
    let base = tempfile::tempdir().unwrap();
    let old = base.path().join("old");
    ok(&run_plan(&old));
    let all = cells(&old);
    assert_eq!(all.len(), 7);
    // One cell "ran with other settings": its result has another fingerprint and a valid checksum,
    // as a result of an earlier program version would.
    let changed = &all[3];
    let path = old.join("cells").join(changed).join("result.json");
    let mut r = CellResult::parse(&std::fs::read_to_string(&path).unwrap()).unwrap();
    r.fingerprint = r.fingerprint.replace("\"epsilon\":0.5", "\"epsilon\":0.25");
    r.checksum = r.compute_checksum().unwrap();
    std::fs::write(&path, format!("{}\n", r.to_line().unwrap())).unwrap();
    // The old folder as it stands is refused by the sweep itself...
    let refused = run_plan(&old);
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("other settings"));

    // ... and carried: six results kept, the changed one named and left behind.
    let new = base.path().join("new");
    let said = ok(&reprise(
        &["sweep", "carry"],
        &[&old, Path::new("--out"), &new],
    ));
    assert!(said.contains("carried 6 of the plan's 7 cells"), "{said}");
    assert!(
        said.contains(&format!(
            "1 left behind (changed since they ran): {changed}"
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
    let mut dry = PLAN.to_vec();
    dry.extend(["--dry-run", "--out"]);
    let plan = ok(&reprise(&dry, &[&new]));
    assert!(
        plan.contains("holds 6 finished cells of the plan: 1 of 7 still to run"),
        "{plan}"
    );
    ok(&run_plan(&new));
    assert_eq!(cells(&new), vec![changed.clone()]);
    for f in ["summary.csv", "runs.csv"] {
        assert_eq!(
            std::fs::read(new.join(f)).unwrap(),
            std::fs::read(old.join(f)).unwrap(),
            "{f}"
        );
    }

    // A second carry into an existing folder is refused.
    let again = reprise(&["sweep", "carry"], &[&old, Path::new("--out"), &new]);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("exists"));
}

#[test]
fn carry_refuses_a_damaged_result_and_writes_nothing() {
    let base = tempfile::tempdir().unwrap();
    let old = base.path().join("old");
    ok(&run_plan(&old));
    let cell = cells(&old)[1].clone();
    let path = old.join("cells").join(&cell).join("result.json");
    // an edit without a new checksum: integrity, not a change of settings
    let text = std::fs::read_to_string(&path).unwrap();
    let edited = text.replacen("\"reward_of_mean\":[-", "\"reward_of_mean\":[-1", 1);
    assert_ne!(edited, text);
    std::fs::write(&path, edited).unwrap();
    let new = base.path().join("new");
    let o = reprise(&["sweep", "carry"], &[&old, Path::new("--out"), &new]);
    assert!(!o.status.success(), "a damaged result was carried");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(&format!("cells/{cell}/result.json")), "{err}");
    assert!(
        !new.exists(),
        "a refused carry left {} behind",
        new.display()
    );
}

/// Damage that a recomputed checksum hides is still damage: a current result whose counts do not
/// fit the plan is refused, not left behind as "changed".
#[test]
fn carry_refuses_a_current_result_that_does_not_fit_the_plan() {
    let base = tempfile::tempdir().unwrap();
    let old = base.path().join("old");
    ok(&run_plan(&old));
    let cell = cells(&old)[2].clone();
    let path = old.join("cells").join(&cell).join("result.json");
    let mut r = CellResult::parse(&std::fs::read_to_string(&path).unwrap()).unwrap();
    r.failed[0] = 99; // more failed rollouts than the iteration's 4 samples and its mean
    r.checksum = r.compute_checksum().unwrap();
    std::fs::write(&path, format!("{}\n", r.to_line().unwrap())).unwrap();
    let new = base.path().join("new");
    let o = reprise(&["sweep", "carry"], &[&old, Path::new("--out"), &new]);
    assert!(
        !o.status.success(),
        "a result that does not fit the plan was carried"
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("failed rollouts"), "{err}");
    assert!(!new.exists());
}

/// A cell held twice with different bytes, in its folder and in the pack, is refused even when
/// one copy is current and the other changed.
#[test]
fn carry_refuses_a_cell_held_twice_differently() {
    let base = tempfile::tempdir().unwrap();
    let old = base.path().join("old");
    ok(&run_plan(&old));
    ok(&reprise(&["sweep", "pack"], &[&old]));
    let cell = cells(&old)[4].clone();
    let path = old.join("cells").join(&cell).join("result.json");
    let mut r = CellResult::parse(&std::fs::read_to_string(&path).unwrap()).unwrap();
    r.fingerprint = r.fingerprint.replace("\"epsilon\":0.5", "\"epsilon\":0.25");
    r.checksum = r.compute_checksum().unwrap();
    std::fs::write(&path, format!("{}\n", r.to_line().unwrap())).unwrap();
    let new = base.path().join("new");
    let o = reprise(&["sweep", "carry"], &[&old, Path::new("--out"), &new]);
    assert!(
        !o.status.success(),
        "a cell held twice differently was carried"
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("held twice with different results"), "{err}");
    assert!(!new.exists());
}
