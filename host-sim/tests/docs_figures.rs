//! The committed `docs/figures` are what `reprise figures` makes from the current code: the two
//! dataset pictures byte for byte, and the calibration file's `a`, `b` equal to the recorded
//! constants. They went stale once (pictures and constants of the motor-driven arm, two scene
//! changes old); if this fails after a change of the scene, the datasets or the reward, run
//! `reprise figures --out docs/figures` and commit what it writes.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use reprise_sim::cmd::figures;
use reprise_sim::sim::dataset::Dataset;
use reprise_sim::sim::reward::Reward;
use std::path::PathBuf;

fn committed(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../docs/figures")
        .join(name)
}

#[test]
fn the_committed_dataset_pictures_are_the_current_ones() {
    let dir = tempfile::tempdir().unwrap();
    for d in Dataset::ALL {
        let name = format!("dataset-{}.svg", d.slug());
        let fresh = dir.path().join(&name);
        figures::dataset_figure(d, &fresh).unwrap();
        let fresh = std::fs::read(&fresh).unwrap();
        let old = std::fs::read(committed(&name)).unwrap();
        assert!(
            fresh == old,
            "docs/figures/{name} is stale: run `reprise figures --out docs/figures`"
        );
    }
}

#[test]
fn the_committed_calibration_file_holds_the_recorded_constants() {
    let text = std::fs::read_to_string(committed("reward-calibration.json")).unwrap();
    let entries: Vec<serde_json::Value> = serde_json::from_str(&text).unwrap();
    assert_eq!(entries.len(), Dataset::ALL.len());
    for d in Dataset::ALL {
        let e = entries
            .iter()
            .find(|e| e["dataset"] == d.to_string())
            .unwrap_or_else(|| panic!("no entry for dataset {d}"));
        let recorded = Reward::for_dataset(d);
        assert_eq!(
            (e["a"].as_f64(), e["b"].as_f64()),
            (Some(recorded.a), Some(recorded.b)),
            "docs/figures/reward-calibration.json, dataset {d}: stale; run `reprise figures --out docs/figures`"
        );
    }
}
