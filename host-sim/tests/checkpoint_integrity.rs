//! A checkpoint edited by hand (a mean moved by 1 rad, a reward of 5, 25 records for a 20-iteration
//! run, renumbered or emptied records, an asymmetric or indefinite covariance) is refused with an
//! error naming the file and the defect, instead of being resumed into `curve.csv` and
//! `skill.json`.
//!
//! "Edited by hand" changes the JSON text and leaves the checksum as it was; "edited and sealed"
//! goes through `State::save`, which writes a matching checksum, so only the consistency checks
//! stand between the edit and the run.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use nalgebra::{SMatrix, SVector};
use reprise_core::TransferInit;
use reprise_sim::learn::State;
use reprise_sim::learn::episodic::{self, Config, Objective, Outcome};
use serde_json::Value;
use std::path::{Path, PathBuf};

const D: usize = 4;

struct Quadratic;
impl Objective<D> for Quadratic {
    fn evaluate(&self, ws: &[SVector<f64, D>]) -> Vec<Outcome> {
        ws.iter()
            .map(|w| Outcome {
                cost: (w - SVector::<f64, D>::from_element(0.3)).norm_squared(),
                failed: false,
            })
            .collect()
    }
}

fn init() -> TransferInit<f64, D> {
    TransferInit {
        mean: SVector::zeros(),
        cov: SMatrix::identity() * 0.2,
    }
}

fn config(iterations: usize) -> Config {
    Config {
        iterations,
        samples: 10,
        epsilon: 0.5,
        floor: 1e-8,
        seed: 4,
        stop: None,
        learner: Default::default(),
    }
}

/// A checkpoint of a 20-iteration run stopped (as by a kill) after `done` iterations.
fn checkpoint(done: usize) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let ck = dir.path().join("checkpoint.json");
    let mut n = 0;
    // run `done` iterations of a `done`-iteration run and forget its final reward, as a kill
    // before the final evaluation would
    episodic::run(&Quadratic, &init(), &config(done), "t", Some(&ck), |_| {
        n += 1
    })
    .unwrap();
    assert_eq!(n, done);
    let mut state = State::load(&ck).unwrap();
    state.final_reward = None;
    state.save(&ck).unwrap();
    (dir, ck)
}

fn resume(ck: &Path) -> anyhow::Result<State> {
    episodic::run(&Quadratic, &init(), &config(20), "t", Some(ck), |_| {})
}

fn refused(ck: &Path, defect: &str) {
    let e = format!("{:#}", resume(ck).unwrap_err());
    assert!(
        e.contains(&ck.display().to_string()),
        "error {e:?} does not name the file"
    );
    assert!(e.contains(defect), "error {e:?} does not name {defect:?}");
}

fn edit_text(ck: &Path, f: impl FnOnce(&mut Value)) {
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(ck).unwrap()).unwrap();
    f(&mut v);
    std::fs::write(ck, serde_json::to_string(&v).unwrap()).unwrap();
}

fn edit_and_seal(ck: &Path, f: impl FnOnce(&mut State)) {
    let mut s = State::load(ck).unwrap();
    f(&mut s);
    s.save(ck).unwrap();
}

#[test]
fn an_untouched_checkpoint_resumes() {
    let (_d, ck) = checkpoint(5);
    let resumed = resume(&ck).unwrap();
    let full = episodic::run(&Quadratic, &init(), &config(20), "t", None, |_| {}).unwrap();
    assert_eq!(resumed, full);
}

#[test]
fn a_mean_moved_by_hand_is_refused() {
    let (_d, ck) = checkpoint(5);
    edit_text(&ck, |v| {
        let x = v["mean"][0].as_f64().unwrap();
        v["mean"][0] = (x + 1.0).into();
    });
    refused(&ck, "checksum");
}

#[test]
fn a_reward_edited_by_hand_is_refused() {
    let (_d, ck) = checkpoint(5);
    edit_text(&ck, |v| v["records"][2]["reward_of_mean"] = 5.0.into());
    refused(&ck, "checksum");
}

#[test]
fn more_records_than_the_run_has_iterations_are_refused() {
    let (_d, ck) = checkpoint(5);
    edit_and_seal(&ck, |s| {
        let r = s.records[0];
        s.records = (0..25)
            .map(|i| reprise_sim::learn::IterationRecord { iteration: i, ..r })
            .collect();
    });
    refused(&ck, "25 iterations, more than the run's 20");
}

#[test]
fn renumbered_records_are_refused() {
    let (_d, ck) = checkpoint(5);
    edit_and_seal(&ck, |s| s.records[3].iteration = 7);
    refused(&ck, "record 3 is of iteration 7");
}

#[test]
fn emptied_records_are_refused() {
    let (_d, ck) = checkpoint(5);
    edit_and_seal(&ck, |s| s.records.clear());
    refused(
        &ck,
        "no records but a search distribution other than the initial one",
    );
}

#[test]
fn an_asymmetric_covariance_is_refused() {
    let (_d, ck) = checkpoint(5);
    edit_and_seal(&ck, |s| s.cov[0][1] += 0.01);
    refused(&ck, "`cov` is not symmetric: cov[0][1]");
}

#[test]
fn an_indefinite_covariance_is_refused() {
    let (_d, ck) = checkpoint(5);
    edit_and_seal(&ck, |s| {
        s.cov[0][1] = 10.0;
        s.cov[1][0] = 10.0;
    });
    refused(&ck, "`cov` is not positive definite");
}

#[test]
fn a_kl_beyond_the_bound_is_refused() {
    let (_d, ck) = checkpoint(5);
    edit_and_seal(&ck, |s| s.records[1].kl = 0.9);
    refused(&ck, "record 1: KL 0.9 exceeds the bound 0.5");
}

#[test]
fn a_checkpoint_without_checksum_is_refused() {
    let (_d, ck) = checkpoint(5);
    edit_text(&ck, |v| {
        v.as_object_mut().unwrap().remove("checksum");
    });
    refused(&ck, "checksum");
}

#[test]
fn the_edit_never_reaches_the_outputs() {
    // the folder keeps the edited checkpoint untouched: nothing is written over it
    let (_d, ck) = checkpoint(5);
    edit_text(&ck, |v| v["records"][0]["best_sample"] = 5.0.into());
    let before = std::fs::read(&ck).unwrap();
    assert!(resume(&ck).is_err());
    assert_eq!(std::fs::read(&ck).unwrap(), before);
}

#[test]
fn reprise_learn_refuses_an_edited_checkpoint_and_keeps_its_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let args = [
        "learn",
        "--dataset",
        "A",
        "--target",
        "3",
        "--init",
        "full",
        "--iterations",
        "2",
        "--samples",
        "6",
        "--out",
        out,
    ];
    let run = || {
        std::process::Command::new(env!("CARGO_BIN_EXE_reprise"))
            .args(args)
            .output()
            .unwrap()
    };
    assert!(run().status.success());
    let ck = dir.path().join("checkpoint.json");
    edit_text(&ck, |v| v["records"][0]["reward_of_mean"] = 5.0.into());
    let outputs = |d: &Path| {
        ["curve.csv", "skill.json", "checkpoint.json"].map(|f| std::fs::read(d.join(f)).unwrap())
    };
    let before = outputs(dir.path());
    let o = run();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains(&ck.display().to_string()), "{err}");
    assert!(err.contains("checksum"), "{err}");
    assert_eq!(outputs(dir.path()), before);
}
