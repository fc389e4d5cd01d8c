//! Helpers shared by the CLI regression tests: run `reprise`, check success or a failure message,
//! snapshot a folder, hold a folder lock in the test process without racing its other threads'
//! children, the tiny sweep plan and the reading and forging of its cell results.
#![allow(clippy::unwrap_used, dead_code)] // test helpers; not every test file uses every helper

use reprise_sim::eval::sweep::result::CellResult;
use reprise_sim::io::lock::OutputLock;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::RwLock;

/// The `reprise` binary under test.
pub fn reprise() -> Command {
    Command::new(env!("CARGO_BIN_EXE_reprise"))
}

/// Spawning a child and releasing a folder lock this process holds ([`HeldLock`]) exclude each
/// other. A child gets a copy of every open file of the test process between its fork and its
/// exec, the directory handle that holds a lock among them, and the kernel keeps the lock while
/// any copy is open; a test thread that releases its lock while another test's child is in that
/// window (long on a loaded machine) would see the next `reprise` refused as "in use". `spawn`
/// returns once the child has exec'd (its copies of the close-on-exec handles are closed), so
/// holding the read side over `spawn` and the write side over the release makes the release exact.
static SPAWNING: RwLock<()> = RwLock::new(());

/// Spawn `cmd` with no other thread of the test process releasing a [`HeldLock`] meanwhile.
pub fn spawn(cmd: &mut Command) -> Child {
    let _guard = SPAWNING
        .read()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    cmd.spawn().unwrap()
}

/// A folder lock held by the test process itself (as a running `reprise` holds one), released
/// by [`HeldLock::release`] or on drop, never while another thread's child is being spawned
/// ([`SPAWNING`]).
pub struct HeldLock(Option<OutputLock>);

impl HeldLock {
    /// Lock `dir` for `what`.
    pub fn acquire(dir: &Path, what: &str) -> Self {
        Self(Some(OutputLock::acquire(dir, what).unwrap()))
    }

    /// Release the lock: once this returns no copy of its handle is left in any child.
    pub fn release(mut self) {
        self.release_now();
    }

    fn release_now(&mut self) {
        let _guard = SPAWNING
            .write()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        drop(self.0.take());
    }
}

impl Drop for HeldLock {
    fn drop(&mut self) {
        self.release_now();
    }
}

/// Run `reprise args` (stdin empty, stdout and stderr captured, as [`Command::output`]).
pub fn run(args: &[&str]) -> Output {
    let mut cmd = reprise();
    cmd.args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    spawn(&mut cmd).wait_with_output().unwrap()
}

/// Stdout of a run that must succeed.
pub fn ok(args: &[&str]) -> (String, String) {
    let out = run(args);
    let (o, e) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    assert!(out.status.success(), "{args:?} failed:\n{o}\n{e}");
    (o, e)
}

/// Stderr of a run that must fail mentioning `needle`.
pub fn fails_with(args: &[&str], needle: &str) -> String {
    let out = run(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "{args:?} should fail");
    assert!(
        err.contains(needle),
        "{args:?}: error {err:?} should mention {needle:?}"
    );
    err
}

/// Every file under `dir` (relative path -> bytes); an empty map for a missing folder.
pub fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        let Ok(rd) = std::fs::read_dir(dir) else {
            return;
        };
        for e in rd {
            let p = e.unwrap().path();
            if p.is_dir() {
                out.insert(
                    format!("{}/", p.strip_prefix(root).unwrap().display()),
                    Vec::new(),
                );
                walk(root, &p, out);
            } else {
                out.insert(
                    p.strip_prefix(root).unwrap().display().to_string(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    walk(dir, dir, &mut out);
    out
}

/// `path` as a `&str`.
pub fn s(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// Start `reprise args` with the test hook `REPRISE_TEST_PAUSE_AFTER=iteration` and return the
/// process once it says on stderr that it paused after that iteration's checkpoint: the caller
/// kills it at that fixed point (no polling, no clock).
pub fn paused_after(args: &[&str], iteration: u32) -> std::process::Child {
    use std::io::BufRead;
    let mut child = spawn(
        reprise()
            .args(args)
            .env(
                reprise_sim::cmd::learn::PAUSE_AFTER_VAR,
                iteration.to_string(),
            )
            .stdout(Stdio::null())
            .stderr(Stdio::piped()),
    );
    let stderr = std::io::BufReader::new(child.stderr.take().unwrap());
    let line = format!("paused after iteration {iteration}");
    let paused = stderr
        .lines()
        .map_while(Result::ok)
        .any(|l| l.contains(&line));
    assert!(
        paused,
        "the run ended without pausing after iteration {iteration}"
    );
    child
}

/// Write dataset A's built-in skill of `task` to `out` (`reprise skill builtin`).
pub fn builtin(task: &str, out: &Path) {
    ok(&[
        "skill",
        "builtin",
        "--dataset",
        "A",
        "--task",
        task,
        "--out",
        s(out),
    ]);
}

/// `reprise learn` of dataset A's target 3 by partial transfer into `out`, with `extra` arguments.
pub fn learn_a3<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![
        "learn",
        "--dataset",
        "A",
        "--target",
        "3",
        "--init",
        "partial",
        "--out",
        out,
    ];
    a.extend_from_slice(extra);
    a
}

/// The tiny sweep plan: target 2 of dataset A, the quick preset's 7 cells, 1 iteration of 4
/// samples (add `--out DIR`, `--shard i/n` or `--dry-run`).
pub const TINY_SWEEP: [&str; 11] = [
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

/// The cells of a sweep (or shard) folder (its `cells/` subfolders), sorted.
pub fn cells_of(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir.join("cells"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

/// The result file of `cell` in the sweep folder `dir`.
pub fn result_path(dir: &Path, cell: &str) -> PathBuf {
    dir.join("cells").join(cell).join("result.json")
}

/// The cell result at `path`.
pub fn load(path: &Path) -> CellResult {
    CellResult::parse(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Save `r` with a recomputed checksum (what a careful forger does).
pub fn save_forged(path: &Path, mut r: CellResult) {
    r.checksum = r.compute_checksum().unwrap();
    std::fs::write(path, format!("{}\n", r.to_line().unwrap())).unwrap();
}
