//! The committed results of `docs/results/paper` are what `reprise sweep merge` rebuilds from their
//! committed packs with the current code: every `summary.csv` and figure beside a pack, byte for
//! byte. The tables and figures of `docs/results.md` are read from these files, so a change of the
//! summary, the figures or the Figure 5 rollouts that would alter them fails here rather than leaving
//! the page stale. If it fails on purpose, rerun the merge the message names and commit its output.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;

use common::{ok, s, snapshot};
use std::path::{Path, PathBuf};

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
    let paper = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/results/paper");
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
    // large (summary, 4 figures), ablation (summary, 4), small, small-200 and small-200-r2 (summary,
    // 4 each)
    assert!(
        checked >= 20,
        "only {checked} committed files were compared"
    );
}
