//! Reprise's task runner.
//!
//! - `cargo xtask ci`: everything CI checks, installing what it needs first (the thumb target).
//!   Steps: `cargo fmt --check`, `cargo clippy --workspace --all-targets -- -D warnings`,
//!   `cargo test --workspace`, and the `thumbv7em-none-eabihf` release build of `reprise-core`.

use anyhow::{Context, Result, bail};
use std::process::Command;

const THUMB: &str = "thumbv7em-none-eabihf";

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("ci") => ci(),
        _ => {
            eprintln!("usage: cargo xtask ci");
            bail!("unknown or missing task {:?}", args.first());
        }
    }
}

/// Run a command, echoing it, and fail with its exit status.
pub fn run(cmd: &mut Command) -> Result<()> {
    eprintln!("xtask: running {cmd:?}");
    let status = cmd
        .status()
        .with_context(|| format!("could not start {cmd:?}"))?;
    if !status.success() {
        bail!("{cmd:?} failed with {status}");
    }
    Ok(())
}

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

/// Install the thumb target when rustup does not list it as installed.
pub fn ensure_thumb_target() -> Result<()> {
    let out = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .context("rustup is needed to install the thumbv7em-none-eabihf target")?;
    if !String::from_utf8_lossy(&out.stdout)
        .lines()
        .any(|l| l.trim() == THUMB)
    {
        run(Command::new("rustup").args(["target", "add", THUMB]))?;
    }
    Ok(())
}

fn ci() -> Result<()> {
    ensure_thumb_target()?;
    run(cargo().args(["fmt", "--all", "--check"]))?;
    run(cargo().args([
        "clippy",
        "--workspace",
        "--all-targets",
        "--",
        "-D",
        "warnings",
    ]))?;
    run(cargo().args(["test", "--workspace"]))?;
    run(cargo().args([
        "build",
        "-p",
        "reprise-core",
        "--target",
        THUMB,
        "--release",
    ]))?;
    eprintln!("xtask: ci passed");
    Ok(())
}
