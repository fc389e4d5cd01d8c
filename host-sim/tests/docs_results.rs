//! The committed results of `docs/results/paper` are what `reprise sweep merge` rebuilds from their
//! committed packs with the current code: every `summary.csv`, the `settings.csv` beside it (the
//! typed columns of its labels, by which the scripts of `docs/results` select rows) and every
//! figure beside a pack, byte for byte. The tables and figures of `docs/results.md` are read from
//! these files, so a change of the summary, its labels, the figures or the Figure 5 rollouts that
//! would alter them fails here rather than leaving the page stale. If it fails on purpose, rerun the merge the message names and commit its output.
//! The lifelong results are rebuilt in part (one order of dataset B up to its sixth task).
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;

use common::{ok, s, snapshot};
use reprise_sim::eval::lifelong::Plan;
use std::path::{Path, PathBuf};

/// `docs/results`.
fn results_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/results")
}

/// The subfolders of `dir`, sorted.
fn subfolders(dir: &Path) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    out.sort();
    out
}

/// The shard folders of a committed result: the folder itself when it holds a pack, else its
/// subfolders that do.
fn shards(dir: &Path) -> Vec<PathBuf> {
    if dir.join("results.jsonl.gz").exists() {
        return vec![dir.to_path_buf()];
    }
    subfolders(dir)
        .into_iter()
        .filter(|p| p.join("results.jsonl.gz").exists())
        .collect()
}

#[test]
fn every_committed_summary_and_figure_is_rebuilt_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let paper = results_dir().join("paper");
    let mut checked = 0;
    for dir in subfolders(&paper) {
        // what a merge writes: the folder's own files but its pack and plan (subfolders end in '/')
        let expected: Vec<(String, Vec<u8>)> = snapshot(&dir)
            .into_iter()
            .filter(|(n, _)| !n.contains('/') && n != "results.jsonl.gz" && n != "sweep.json")
            .collect();
        if expected.is_empty() {
            continue; // packs kept only for `same-prefix.py` (large-60, ablation-60)
        }
        let name = dir.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            expected.iter().any(|(n, _)| n == "summary.csv")
                == expected.iter().any(|(n, _)| n == "settings.csv"),
            "docs/results/paper/{name} holds one of summary.csv and settings.csv without the other \
             (`reprise sweep merge` writes both)"
        );
        let out = tmp.path().join(&name);
        let inputs = shards(&dir);
        let mut args = vec!["sweep", "merge", "--out", s(&out)];
        args.extend(inputs.iter().map(|p| s(p)));
        ok(&args);
        let fresh = snapshot(&out);
        for (file, committed) in &expected {
            assert!(
                fresh.get(file) == Some(committed),
                "docs/results/paper/{name}/{file} is not what `reprise sweep merge --out DIR` \
                 rebuilds from its packs"
            );
            checked += 1;
        }
    }
    // large (summary, settings, 6 figures), ablation (summary, settings, 6), small, small-200 and
    // small-200-r2 (summary, settings, 8 each), the four *-stop folders (summary, settings)
    assert!(
        checked >= 50,
        "only {checked} committed files were compared"
    );
}

/// The sensitivity study of the baseline's `sigma_r` (`docs/results/sensitivity/sigma-S`): each
/// folder holds only its 100 baseline cells; its `summary.csv` and `settings.csv` must be what the
/// large library's committed pack, carried to the folder's plan (`reprise sweep carry …
/// --baseline-spread S`, which keeps the 600 transfer results), merged with those cells rebuilds,
/// byte for byte.
#[test]
fn every_committed_sensitivity_summary_is_rebuilt_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let large = results_dir().join("paper").join("large");
    let mut checked = 0;
    for dir in subfolders(&results_dir().join("sensitivity")) {
        let plan: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("sweep.json")).unwrap()).unwrap();
        let spread = plan["baseline_spread"].as_f64().unwrap().to_string();
        let name = dir.file_name().unwrap().to_string_lossy().into_owned();
        let carried = tmp.path().join(format!("{name}-carried"));
        ok(&[
            "sweep",
            "carry",
            s(&large),
            "--out",
            s(&carried),
            "--baseline-spread",
            &spread,
        ]);
        let out = tmp.path().join(&name);
        ok(&["sweep", "merge", "--out", s(&out), s(&carried), s(&dir)]);
        for file in ["summary.csv", "settings.csv"] {
            assert!(
                std::fs::read(out.join(file)).unwrap() == std::fs::read(dir.join(file)).unwrap(),
                "docs/results/sensitivity/{name}/{file} is not what the carry of the large pack \
                 merged with its baseline cells rebuilds"
            );
            checked += 1;
        }
    }
    assert!(checked >= 2, "no sensitivity folder was checked");
}

/// The lifelong results (`docs/results/lifelong`, `reprise lifelong --dataset both --orders 3`)
/// are 96 runs, too many to rebuild here; their first order of dataset B is rebuilt up to its sixth
/// task, and its rows must equal the committed rows byte for byte. Those six tasks hold the run
/// most sensitive to the order of contact pairs (B, order 1, task 10: its baseline run; the
/// changelog), and each row depends on the library the order had built by then, so a change of
/// the rollout, the learner or the lifelong loop that reaches any of them fails here.
#[test]
fn the_committed_lifelong_rows_of_dataset_b_order_1_are_rebuilt_byte_for_byte() {
    const TASKS: usize = 6;
    let dir = results_dir().join("lifelong");
    let plan: Plan =
        serde_json::from_str(&std::fs::read_to_string(dir.join("lifelong.json")).unwrap()).unwrap();
    let order = &plan.orders[0];
    let ids = |ids: &[usize]| -> String {
        let ids: Vec<String> = ids.iter().map(usize::to_string).collect();
        ids.join(",")
    };
    let (start, tasks) = (ids(&order.start), ids(&order.tasks[..TASKS]));
    let (k, iterations, samples) = (
        plan.k.to_string(),
        plan.iterations.to_string(),
        plan.samples.to_string(),
    );
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("lifelong");
    ok(&[
        "lifelong",
        "--dataset",
        "B",
        "--start",
        &start,
        "--order",
        &tasks,
        "--init",
        &plan.init,
        "--k",
        &k,
        "--iterations",
        &iterations,
        "--samples",
        &samples,
        "--out",
        s(&out),
    ]);
    let rows = |text: String| -> Vec<String> {
        text.lines()
            .filter(|l| l.starts_with("B,1,"))
            .map(str::to_owned)
            .collect()
    };
    let fresh = rows(std::fs::read_to_string(out.join("lifelong.csv")).unwrap());
    let committed = rows(std::fs::read_to_string(dir.join("lifelong.csv")).unwrap());
    assert_eq!(fresh.len(), TASKS, "the rerun wrote {} rows", fresh.len());
    assert!(
        committed[..TASKS]
            .iter()
            .any(|r| r.split(',').nth(3) == Some("10")),
        "the first {TASKS} tasks of the committed order no longer hold task 10"
    );
    assert_eq!(
        fresh[..],
        committed[..TASKS],
        "docs/results/lifelong/lifelong.csv (dataset B, order 1) is not what `reprise lifelong` \
         gives with the current code: rerun `reprise lifelong --dataset both --orders 3 --seed 1 \
         --iterations 30 --samples 40` and commit its output"
    );
}
