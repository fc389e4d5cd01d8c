//! No reader waits forever: a named pipe where a file is read (`replay --blob`, a served run's
//! `serve.json`) is refused at once, naming it, instead of blocking on opening.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

mod common;
use common::s;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn mkfifo(path: &Path) {
    let status = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(status.success(), "mkfifo {}", path.display());
}

/// How long a refusal may take before the test calls the command blocked. The pass condition is
/// exact (the command exits, refusing); the bound only ends a test that would otherwise hang, so it
/// is far above anything a loaded machine needs to start a debug binary and refuse (seconds).
const BLOCKED_AFTER: Duration = Duration::from_secs(600);

/// Run `cmd`, killing it (and failing) if it is still running after [`BLOCKED_AFTER`]: a blocked
/// reader.
fn finishes(mut cmd: Command) -> Output {
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > BLOCKED_AFTER {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("{cmd:?} still waits after {BLOCKED_AFTER:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().unwrap()
}

fn refused(out: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(err.contains(needle), "{err:?} should mention {needle:?}");
}

#[test]
fn replay_refuses_a_named_pipe() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("skill.bin");
    mkfifo(&fifo);
    let mut cmd = common::reprise();
    cmd.args(["replay", "--blob", s(&fifo)]);
    refused(
        &finishes(cmd),
        &format!("blob {} is not a regular file", fifo.display()),
    );
}

#[test]
fn serve_refuses_a_named_pipe_as_its_run_description() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    std::fs::create_dir(&out).unwrap();
    let spec = out.join("serve.json");
    mkfifo(&spec);
    let mut cmd = common::reprise();
    cmd.args(["serve", "--client-init", "--out", s(&out)]);
    refused(
        &finishes(cmd),
        &format!("run description {} is not a regular file", spec.display()),
    );
}
