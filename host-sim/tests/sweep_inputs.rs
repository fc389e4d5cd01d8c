//! What `reprise sweep`, `merge` and `pack` refuse (a review of their inputs): a pack that unpacks
//! into short lines (a decompression bomb's newlines), two packs joined, a result re-encoded
//! with other bytes than the program writes, files that are not regular (`/dev/zero`, a named
//! pipe), a plan written in another spelling, an `--out` that is not a sweep folder, one of the
//! shards, or one holding other results, and a pack written while a sweep holds the folder. Each
//! refusal names what is wrong, exits non-zero and changes nothing.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;
use common::{TINY_SWEEP, cells_of, fails_with, ok, result_path, s, snapshot};
use std::io::Write as _;
use std::path::Path;

fn sweep(out: &Path, extra: &[&str]) {
    let mut a: Vec<&str> = TINY_SWEEP.to_vec();
    a.extend_from_slice(&["--out", s(out)]);
    a.extend_from_slice(extra);
    ok(&a);
}

fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    gz.write_all(bytes).unwrap();
    gz.finish().unwrap()
}

#[test]
fn a_damaged_or_joined_pack_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (one, two) = (dir.path().join("s1"), dir.path().join("s2"));
    sweep(&one, &["--shard", "1/2"]);
    sweep(&two, &["--shard", "2/2"]);
    ok(&["sweep", "pack", s(&one)]);
    ok(&["sweep", "pack", s(&two)]);
    let bad = dir.path().join("bad");
    std::fs::create_dir(&bad).unwrap();
    std::fs::copy(one.join("sweep.json"), bad.join("sweep.json")).unwrap();
    let pack = bad.join("results.jsonl.gz");
    // a million newlines: refused at the first line, not turned into a million strings
    std::fs::write(&pack, gzip(&vec![b'\n'; 1 << 20])).unwrap();
    fails_with(
        &["sweep", "pack", s(&bad)],
        "line 1 is 0 bytes, shorter than any cell result",
    );
    // two packs joined: the second's results were silently dropped
    let mut joined = std::fs::read(one.join("results.jsonl.gz")).unwrap();
    joined.extend(std::fs::read(two.join("results.jsonl.gz")).unwrap());
    std::fs::write(&pack, &joined).unwrap();
    let before = std::fs::read(&pack).unwrap();
    fails_with(
        &["sweep", "pack", s(&bad)],
        "holds data after its gzip stream",
    );
    fails_with(
        &["sweep", "merge", "--out", s(&dir.path().join("m")), s(&bad)],
        "holds data after its gzip stream",
    );
    assert_eq!(std::fs::read(&pack).unwrap(), before);
    assert!(!dir.path().join("m").exists());
}

#[test]
fn a_result_in_other_bytes_than_the_programs_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    sweep(&run, &["--shard", "1/2"]);
    let cell = cells_of(&run)[0].clone();
    let path = result_path(&run, &cell);
    let text = std::fs::read_to_string(&path).unwrap();
    // the same values, as \r\n, or pretty-printed: the checksum holds, the bytes are not the line
    let pretty =
        serde_json::to_string_pretty(&serde_json::from_str::<serde_json::Value>(&text).unwrap())
            .unwrap();
    for other in [text.replace('\n', "\r\n"), pretty + "\n"] {
        std::fs::write(&path, &other).unwrap();
        fails_with(
            &["sweep", "pack", s(&run)],
            "not written as this program writes a result",
        );
        assert!(!run.join("results.jsonl.gz").exists());
    }
    std::fs::write(&path, &text).unwrap();
    ok(&["sweep", "pack", s(&run)]);
}

#[test]
fn a_file_that_is_not_regular_is_refused_unread() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    sweep(&run, &["--shard", "1/2"]);
    let plan = std::fs::read(run.join("sweep.json")).unwrap();
    // the pack as /dev/zero: an endless file, refused instead of read until the memory runs out
    std::os::unix::fs::symlink("/dev/zero", run.join("results.jsonl.gz")).unwrap();
    fails_with(&["sweep", "pack", s(&run)], "is not a regular file");
    std::fs::remove_file(run.join("results.jsonl.gz")).unwrap();
    // the plan as /dev/zero
    let z = dir.path().join("z");
    std::fs::create_dir(&z).unwrap();
    std::os::unix::fs::symlink("/dev/zero", z.join("sweep.json")).unwrap();
    fails_with(&["sweep", "pack", s(&z)], "is not a regular file");
    assert_eq!(std::fs::read(run.join("sweep.json")).unwrap(), plan);
}

#[test]
fn a_plan_in_another_spelling_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    sweep(&run, &[]);
    let path = run.join("sweep.json");
    let plan = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, plan.replace("\"A\"", "\"a\"")).unwrap();
    fails_with(
        &["sweep", "pack", s(&run)],
        "is not written as the program writes it (A)",
    );
    let v: serde_json::Value = serde_json::from_str(&plan).unwrap();
    let mut v2 = v.clone();
    v2["targets"] = serde_json::json!([3, 2]);
    std::fs::write(&path, serde_json::to_string_pretty(&v2).unwrap()).unwrap();
    fails_with(&["sweep", "pack", s(&run)], "not in increasing order");
    std::fs::write(&path, plan).unwrap();
    ok(&["sweep", "pack", s(&run)]);
}

#[test]
fn merge_and_sweep_write_only_into_their_own_folders() {
    let dir = tempfile::tempdir().unwrap();
    let (one, two) = (dir.path().join("s1"), dir.path().join("s2"));
    sweep(&one, &["--shard", "1/2"]);
    sweep(&two, &["--shard", "2/2"]);
    // a folder of other files: before, its runs.csv was replaced
    let other = dir.path().join("other");
    std::fs::create_dir(&other).unwrap();
    std::fs::write(other.join("runs.csv"), "precious\n").unwrap();
    let before = snapshot(&other);
    fails_with(
        &["sweep", "merge", "--out", s(&other), s(&one), s(&two)],
        "holds runs.csv but no sweep.json",
    );
    let mut a: Vec<&str> = TINY_SWEEP.to_vec();
    a.extend_from_slice(&["--out", s(&other)]);
    fails_with(&a, "holds runs.csv but no sweep.json");
    assert_eq!(snapshot(&other), before);
    // one of its own shards: before, the other shard's cells were added to it
    let shard = snapshot(&one);
    fails_with(
        &["sweep", "merge", "--out", s(&one), s(&one), s(&two)],
        "is one of the shard folders it merges",
    );
    assert_eq!(snapshot(&one), shard);
    // a merge's folder takes the same merge again (the same bytes) ...
    let merged = dir.path().join("merged");
    ok(&["sweep", "merge", "--out", s(&merged), s(&one), s(&two)]);
    let first = snapshot(&merged);
    ok(&["sweep", "merge", "--out", s(&merged), s(&one), s(&two)]);
    assert_eq!(snapshot(&merged), first);
    // ... but not a folder whose result of a cell differs from the merge's (a valid result of the
    // same plan, checksum and all): before, it was overwritten unread
    let cell = cells_of(&merged)[0].clone();
    let mut r = common::load(&result_path(&merged, &cell));
    r.final_reward -= 1e-9;
    common::save_forged(&result_path(&merged, &cell), r);
    let held = snapshot(&merged);
    fails_with(
        &["sweep", "merge", "--out", s(&merged), s(&one), s(&two)],
        "differs from the merged result of cell",
    );
    assert_eq!(snapshot(&merged), held);
}

#[test]
fn pack_waits_for_no_one_and_writes_nothing_into_a_held_folder() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    sweep(&run, &[]);
    // another process (here the test) holds the folder, as a running sweep does
    let lock = common::HeldLock::acquire(&run, "the test's own sweep");
    let before = snapshot(&run);
    fails_with(
        &["sweep", "pack", s(&run)],
        "is in use by another reprise process",
    );
    assert_eq!(snapshot(&run), before);
    lock.release();
    ok(&["sweep", "pack", s(&run)]);
    assert!(run.join("results.jsonl.gz").exists());
}
