//! The committed results of `docs/results/paper` are what `reprise sweep merge` rebuilds from their
//! committed packs with the current code: every `summary.csv` and figure beside a pack, byte for
//! byte. The tables and figures of `docs/results.md` are read from these files, so a change of the
//! summary, the figures or the Figure 5 rollouts that would alter them fails here rather than leaving
//! the page stale. If it fails on purpose, rerun the merge the message names and commit its output.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;

use common::reprise;
use std::path::{Path, PathBuf};

fn paper() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/results/paper")
}

/// The shard folders of a committed result: the folder itself when it holds a pack, else its
/// `shard-*` subfolders.
fn shards(dir: &Path) -> Vec<PathBuf> {
    if dir.join("results.jsonl.gz").exists() {
        return vec![dir.to_path_buf()];
    }
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir() && p.join("results.jsonl.gz").exists())
        .collect();
    out.sort();
    out
}

/// The files of `dir` that a merge writes (everything but the packs and plans).
fn merged_outputs(dir: &Path) -> Vec<String> {
    let mut out: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .filter(|n| n != "results.jsonl.gz" && n != "sweep.json")
        .collect();
    out.sort();
    out
}

#[test]
fn every_committed_summary_and_figure_is_rebuilt_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let mut checked = 0;
    let mut folders: Vec<PathBuf> = std::fs::read_dir(paper())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    folders.sort();
    for dir in folders {
        let expected = merged_outputs(&dir);
        if expected.is_empty() {
            continue; // packs kept only for `same-prefix.py` (large-60, ablation-60)
        }
        let name = dir.file_name().unwrap().to_string_lossy().into_owned();
        let out = tmp.path().join(&name);
        let res = reprise()
            .args(["sweep", "merge", "--out"])
            .arg(&out)
            .args(shards(&dir))
            .output()
            .unwrap();
        assert!(
            res.status.success(),
            "merge of docs/results/paper/{name} refused: {}",
            String::from_utf8_lossy(&res.stderr)
        );
        for file in &expected {
            let fresh = std::fs::read(out.join(file)).unwrap_or_default();
            let committed = std::fs::read(dir.join(file)).unwrap();
            assert!(
                fresh == committed,
                "docs/results/paper/{name}/{file} is not what `reprise sweep merge --out DIR` \
                 rebuilds from its packs"
            );
            checked += 1;
        }
    }
    // large (summary, 4 figures), ablation (summary, 4), small and small-200 (summary, 4 each)
    assert!(
        checked >= 20,
        "only {checked} committed files were compared"
    );
}
