//! The `reprise` program rejects bad input with a clear message and a non-zero exit, never a panic.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use std::process::Command;

fn reprise(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_reprise"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn unknown_dataset_is_a_clear_error() {
    let out = reprise(&["bench", "rollout", "--dataset", "C"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("expected A or B"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn zero_threads_is_a_clear_error() {
    let out = reprise(&["bench", "rollout", "--threads", "0"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--threads must be at least 1"), "{err}");
}

#[test]
fn zero_rounds_is_a_clear_error() {
    let out = reprise(&["bench", "rollout", "--rounds", "0"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--rounds must be at least 1"), "{err}");
}

#[test]
fn calibrate_matches_the_recorded_constants() {
    let out = reprise(&["figures", "calibrate", "--json"]);
    let text = String::from_utf8_lossy(&out.stdout);
    let err = String::from_utf8_lossy(&out.stderr);
    // First the rule itself, from the recomputed values (printed before the comparison with the
    // recorded constants): each of a and b is tied to its own term, mean a r_T = 1.5 mean b r_p,
    // and the mean cost is 1.
    let last = text.lines().last().unwrap_or_default();
    let v: serde_json::Value =
        serde_json::from_str(last).unwrap_or_else(|e| panic!("{e}: {text}\n{err}"));
    let cals = v.as_array().unwrap();
    assert_eq!(cals.len(), 2);
    for c in cals {
        let f = |k: &str| c[k].as_f64().unwrap();
        let (task, push) = (f("a") * f("mean_task_term"), f("b") * f("mean_push_term"));
        assert!((task / push / 1.5 - 1.0).abs() < 1e-9, "{c}");
        assert!((task + push - 1.0).abs() < 1e-9, "{c}");
    }
    // Then the recorded constants: `calibrate` fails when they differ from the recomputed ones.
    assert!(out.status.success(), "{text}\n{err}");
}

#[test]
fn figures_writes_both_pictures() {
    let dir = tempfile::tempdir().unwrap();
    let out = reprise(&["figures", "--out", dir.path().to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in ["dataset-a.svg", "dataset-b.svg"] {
        let text = std::fs::read_to_string(dir.path().join(f)).unwrap();
        assert!(
            text.starts_with("<svg") && text.len() > 10_000,
            "{f} is not a picture"
        );
    }
    let cal = std::fs::read_to_string(dir.path().join("reward-calibration.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&cal).unwrap();
    assert!(v[0]["a"].as_f64().unwrap() > 0.0);
}

#[test]
fn bench_rollout_prints_json_last() {
    let out = reprise(&[
        "bench",
        "rollout",
        "--threads",
        "2",
        "--batch",
        "8",
        "--rounds",
        "2",
        "--json",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    assert_eq!(v["threads"], 2);
    assert_eq!(v["rounds"], 2);
    assert_eq!(v["failed"], 0);
    // Timings are reported, not judged: only their presence is a property of the program.
    for k in [
        "ms_per_rollout",
        "rollouts_per_s",
        "sequential_rollouts_per_s",
        "speedup",
    ] {
        assert!(v[k].as_f64().is_some_and(f64::is_finite), "{k}: {}", v[k]);
    }
    // ... but the speedup is the ratio of the two throughputs the bench reports.
    let ratio =
        v["rollouts_per_s"].as_f64().unwrap() / v["sequential_rollouts_per_s"].as_f64().unwrap();
    assert!(
        (v["speedup"].as_f64().unwrap() - ratio).abs() <= 1e-9 * ratio,
        "{v}"
    );
    assert!(v["max_tracking_error_rad"].as_f64().unwrap() <= 0.01);
}
