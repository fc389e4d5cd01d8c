//! `cargo xtask mutants [core | host | all] [-- ARGS]`: mutation testing with cargo-mutants, a
//! benchmark of the test suite (not part of `cargo xtask ci`; results in docs/testing.md).
//!
//! - `core` (the default): every mutant of `reprise-core`, tested by the core's own tests.
//! - `host`: the mutants of the host's reward and rollout modules (`host-sim/src/sim/reward.rs`,
//!   `host-sim/src/sim/rollout.rs`), tested by the host crate's unit tests and its simulation
//!   tests ([`HOST_TESTS`]); each mutant rebuilds the host crate, so this takes hours on two cores.
//! - `all`: both.
//!
//! Builds with the `mutants` profile of the workspace's `Cargo.toml` (optimised, no LTO). Installs
//! cargo-mutants with `cargo install --locked cargo-mutants` when `cargo mutants` is
//! missing. ARGS go to cargo-mutants as they are (for example `--jobs 2`, `--list`, `--re PATTERN`).
//! The outcome of each run is in `target/mutants/<which>/mutants.out/` (`caught.txt`,
//! `missed.txt`, `unviable.txt`, `timeout.txt`, `outcomes.json`).

use crate::{cargo, root, run};
use anyhow::{Context, Result, bail};

/// The host test targets that check the reward and the rollouts (the CLI's end-to-end tests are
/// left out: they add minutes per mutant and check nothing of these modules that these do not).
pub const HOST_TESTS: [&str; 6] = [
    "sim_reward",
    "sim_rollout",
    "sim_scene",
    "sim_contact",
    "sim_library",
    "sim_determinism",
];

/// The host modules under mutation.
pub const HOST_FILES: [&str; 2] = [
    "host-sim/pusher/src/sim/reward.rs",
    "host-sim/pusher/src/sim/rollout.rs",
];

/// `cargo xtask mutants`.
pub fn mutants(args: &[String]) -> Result<()> {
    let (which, extra) = match args.first().map(String::as_str) {
        None | Some("--") => ("core", args),
        Some(w @ ("core" | "host" | "all")) => (w, &args[1..]),
        Some(other) => {
            bail!("usage: cargo xtask mutants [core | host | all] [-- ARGS]; not {other:?}")
        }
    };
    let extra: Vec<String> = extra.iter().filter(|a| *a != "--").cloned().collect();
    ensure_cargo_mutants()?;
    if which == "core" || which == "all" {
        run_mutants("core", &["--package", "reprise-core"], &[], &extra)?;
    }
    if which == "host" || which == "all" {
        // the pusher is the crate reprise-pusher; its integration tests are reprise-sim's
        let mut select = vec!["--package", "reprise-pusher", "--test-workspace=true"];
        for f in HOST_FILES {
            select.extend(["--file", f]);
        }
        // The crate's unit tests too (`sim::rollout::tests` reaches what the integration tests
        // cannot), then the simulation test targets.
        let mut tests = vec![String::from("--cargo-test-arg=--lib")];
        for t in HOST_TESTS {
            tests.extend(
                ["--cargo-test-arg=--test", &*format!("--cargo-test-arg={t}")].map(String::from),
            );
        }
        run_mutants("host", &select, &tests, &extra)?;
    }
    Ok(())
}

fn ensure_cargo_mutants() -> Result<()> {
    let have = cargo()
        .args(["mutants", "--version"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !have {
        run(cargo().args(["install", "--locked", "cargo-mutants"]))?;
    }
    Ok(())
}

/// One cargo-mutants run; its outcome is a benchmark, so missed mutants do not fail the task
/// (cargo-mutants exits 2 for them, 3 for timeouts), only a broken baseline or tool does.
fn run_mutants(which: &str, select: &[&str], tests: &[String], extra: &[String]) -> Result<()> {
    let out = root().join("target").join("mutants").join(which);
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let mut cmd = cargo();
    cmd.current_dir(root())
        .arg("mutants")
        .args(select)
        .args(["--profile", "mutants"])
        .arg("--output")
        .arg(&out)
        .args(tests)
        .args(extra);
    eprintln!("xtask: running {cmd:?}");
    let status = cmd.status()?;
    match status.code() {
        Some(0 | 2 | 3) => {
            eprintln!(
                "xtask: mutants of {which}: see {}",
                out.join("mutants.out").display()
            );
            Ok(())
        }
        _ => bail!("cargo mutants ({which}) failed with {status}"),
    }
}
