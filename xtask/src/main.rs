//! Reprise's task runner.
//!
//! - `cargo xtask ci`: everything CI checks, installing what it needs first (rustfmt and clippy when
//!   missing, the thumb target, qemu-system-arm, the GNU Arm toolchain, slurm-wlm and munge), the
//!   C interface's format, lints and header (`core/capi`), a scan of `core/src` for
//!   `mul_add`, `alloc` and std maths ([`check_core_sources`]), and the two layer rules of the
//!   host side that are not crate boundaries ([`layers`]).
//!   Steps: `cargo fmt --check`, `cargo clippy --workspace --all-targets -- -D warnings`,
//!   `cargo test --workspace`, and the `thumbv7em-none-eabihf` release build of `reprise-core`,
//!   then `cargo fmt --check` and `cargo clippy` of the firmware crate, `qemu`, `size`, `lifelong`
//!   and `slurm`.
//! - `cargo xtask python`: the Python modules `reprise` (`clients/python`) and `reprise_pusher`
//!   (`clients/python/pusher`): format, clippy, `pip install` of each and their pytest tests,
//!   installing pip, maturin, pytest and movement-primitives when missing ([`python`]).
//! - `cargo xtask qemu`: the firmware under QEMU: digests against the host replay (committed and
//!   limited blob), a corrupted blob, CRC-valid implausible blobs and the tick watchdog ([`qemu`]).
//! - `cargo xtask size`: the firmware's flash and static RAM ([`size`]).
//! - `cargo xtask capi`: the C interface's header (cbindgen) and static libraries ([`capi`]).
//! - `cargo xtask qemu-c`: the C firmware under QEMU for every shipped robot, digests against the
//!   host's replay, flash and static RAM ([`cfirmware`]).
//! - `cargo xtask slurm`: the Slurm job array of `docs/sweep.md` on a private one-node cluster,
//!   with a requeue, a merge compared byte for byte, and a failing task ([`slurm`]).
//! - `cargo xtask lifelong`: the committed lifelong results (96 runs) rebuilt with the release
//!   binary and compared byte for byte ([`lifelong`]).
//! - `cargo xtask icount`: instructions per control tick under callgrind ([`icount`]).
//! - `cargo xtask mutants [core | host | all]`: mutation testing with cargo-mutants, a benchmark of
//!   the tests, not part of `ci` ([`mutants`], docs/testing.md).
//! - `cargo xtask lint-core`, `cargo xtask lint-layers`: the two source scans alone.

use anyhow::{Context, Result, bail, ensure};
use std::path::PathBuf;
use std::process::Command;

mod capi;
mod cfirmware;
mod icount;
mod layers;
mod lifelong;
mod mutants;
mod python;
mod qemu;
mod size;
mod slurm;

const THUMB: &str = "thumbv7em-none-eabihf";

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("ci") => ci(),
        Some("python") => python::python(),
        Some("qemu") => qemu::qemu(),
        Some("capi") => capi::capi(),
        Some("qemu-c") => cfirmware::qemu_c(),
        Some("size") => size::size(),
        Some("icount") => icount::icount(),
        Some("slurm") => slurm::slurm(),
        Some("lifelong") => lifelong::lifelong(),
        Some("mutants") => mutants::mutants(&args[1..]),
        Some("lint-core") => check_core_sources(),
        Some("lint-layers") => lint_layers(),
        _ => {
            eprintln!(
                "usage: cargo xtask ci | python | capi | qemu | qemu-c | size | icount | slurm | lifelong | mutants | lint-core | lint-layers"
            );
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

/// The repository root (the xtask crate's parent folder).
pub fn root() -> PathBuf {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    manifest.parent().map(PathBuf::from).unwrap_or(manifest)
}

/// Cargo's target folder as cargo itself chooses it: `CARGO_TARGET_DIR` (relative to the current
/// folder, as cargo reads it) when set and not empty, otherwise `target/` in the repository. Every
/// file `cargo xtask` builds or leaves behind goes under it: the firmware's build
/// (`firmware-example/`), scratch files (`xtask/`), the benchmarks' binaries.
pub fn target_dir() -> PathBuf {
    target_dir_from(
        std::env::var_os("CARGO_TARGET_DIR").as_deref(),
        &root(),
        &std::env::current_dir().unwrap_or_else(|_| root()),
    )
}

/// [`target_dir`] for the given value of `CARGO_TARGET_DIR`, repository root and current folder.
pub fn target_dir_from(
    env: Option<&std::ffi::OsStr>,
    root: &std::path::Path,
    cwd: &std::path::Path,
) -> PathBuf {
    match env {
        Some(v) if !v.is_empty() => {
            let p = PathBuf::from(v);
            if p.is_absolute() { p } else { cwd.join(p) }
        }
        _ => root.join("target"),
    }
}

/// The folder of `cargo xtask`'s scratch files (copies of blobs, callgrind output).
pub fn scratch_dir() -> PathBuf {
    target_dir().join("xtask")
}

/// The cargo that runs this xtask (`CARGO`), or `cargo`.
pub fn cargo() -> Command {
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

/// Make sure rustfmt and clippy are installed (a no-op when they are).
pub fn ensure_components() -> Result<()> {
    let have = |tool: &str| {
        cargo()
            .args([tool, "--version"])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if !(have("fmt") && have("clippy")) {
        run(Command::new("rustup").args(["component", "add", "rustfmt", "clippy"]))?;
    }
    Ok(())
}

/// The core's bit-identical-replay rules that the compiler cannot check: no fused multiply-add
/// (`mul_add`), no `alloc`, and transcendental functions only through libm (no `f32::exp` & co.).
pub fn check_core_sources() -> Result<()> {
    let dir = root().join("core").join("src");
    let forbidden = [
        "mul_add",
        "extern crate alloc",
        "alloc::",
        "f32::exp",
        "f64::exp",
        "f32::ln",
        "f64::ln",
    ];
    let mut found = Vec::new();
    for entry in
        std::fs::read_dir(&dir).with_context(|| format!("cannot read {}", dir.display()))?
    {
        let path = entry?.path();
        if path.extension().is_some_and(|e| e == "rs") {
            let text = std::fs::read_to_string(&path)
                .with_context(|| format!("cannot read {}", path.display()))?;
            for (n, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                for f in forbidden {
                    if code.contains(f) {
                        found.push(format!("{}:{}: `{f}`", path.display(), n + 1));
                    }
                }
            }
        }
    }
    if !found.is_empty() {
        bail!(
            "core/src breaks the replay rules (libm only, no FMA, no alloc):\n{}",
            found.join("\n")
        );
    }
    Ok(())
}

/// The two layer rules of the host side that are not crate boundaries: the experiment
/// (`host-sim/src/eval`) never uses the program (`cmd`), the protocol never the pusher's shapes
/// (docs/architecture.md).
pub fn lint_layers() -> Result<()> {
    let host = root().join("host-sim");
    layers::lint(
        &host.join("src").join("eval"),
        &host.join("protocol").join("src"),
    )
}

/// `python3`, which the end-to-end test of `reprise serve`'s Python client runs, and numpy, which
/// the analysis scripts of docs/results use (`host-sim/tests/docs_scripts.rs` runs them): Debian's
/// packages when they are missing, else numpy from the package index for a `python3` that is not
/// Debian's (whose site-packages Debian's package does not reach).
pub fn ensure_python() -> Result<()> {
    if !qemu::have("python3") {
        eprintln!("xtask: python3 is missing, installing it");
        qemu::apt_install(&["python3"])?;
        ensure!(
            qemu::have("python3"),
            "python3 still does not run after installing it"
        );
    }
    let numpy = || {
        Command::new("python3")
            .args(["-c", "import numpy"])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if !numpy() {
        eprintln!("xtask: python3 has no numpy, installing it");
        if qemu::apt_install(&["python3-numpy"]).is_err() || !numpy() {
            run(Command::new("python3").args(["-m", "pip", "install", "numpy"]))
                .context("installing numpy with pip failed")?;
        }
        ensure!(
            numpy(),
            "python3 still cannot import numpy after installing it"
        );
    }
    Ok(())
}

/// Time one step of `cargo xtask ci` and say how long it took, so that a slow CI run shows where
/// its minutes went.
fn step(name: &str, f: impl FnOnce() -> Result<()>) -> Result<()> {
    let started = std::time::Instant::now();
    let result = f();
    eprintln!(
        "xtask: step {name} took {:.0} s",
        started.elapsed().as_secs_f64()
    );
    result
}

fn ci() -> Result<()> {
    let started = std::time::Instant::now();
    step("install", || {
        ensure_components()?;
        check_core_sources()?;
        lint_layers()?;
        ensure_thumb_target()?;
        ensure_python()
    })?;
    step("fmt", || {
        run(cargo().args(["fmt", "--all", "--check"]))?;
        // the C interface is its own workspace (core/capi/Cargo.toml says why)
        run(cargo()
            .args(["fmt", "--check", "--manifest-path"])
            .arg(capi::capi_dir().join("Cargo.toml")))
    })?;
    step("capi clippy and header", || {
        run(cargo()
            .args(["clippy", "--manifest-path"])
            .arg(capi::capi_dir().join("Cargo.toml"))
            .arg("--target-dir")
            .arg(target_dir().join("capi").join("clippy"))
            .args(["--", "-D", "warnings"]))?;
        capi::check_header()
    })?;
    step("clippy", || {
        run(cargo().args([
            "clippy",
            "--workspace",
            "--all-targets",
            "--",
            "-D",
            "warnings",
        ]))
    })?;
    step("test", || run(cargo().args(["test", "--workspace"])))?;
    step("python", python::python)?;
    // broken intra-doc links fail here
    step("doc", || {
        run(cargo()
            .args(["doc", "--workspace", "--no-deps"])
            .env("RUSTDOCFLAGS", "-D warnings"))
    })?;
    step("thumb build", || {
        run(cargo().args([
            "build",
            "-p",
            "reprise-core",
            "--target",
            THUMB,
            "--release",
        ]))
    })?;
    step("qemu", || {
        qemu::check_firmware()?;
        qemu::qemu()
    })?;
    step("qemu-c", cfirmware::qemu_c)?;
    step("size", size::size)?;
    step("lifelong", lifelong::lifelong)?;
    step("slurm", slurm::slurm)?;
    eprintln!(
        "xtask: ci passed in {:.0} s",
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::OsStr;
    use std::path::Path;

    /// `cargo xtask` follows `CARGO_TARGET_DIR` for the firmware and the scratch files, as cargo
    /// does (empty means unset; a relative path is from the working folder).
    #[test]
    fn the_target_folder_follows_cargo_target_dir() {
        let (root, cwd) = (Path::new("/repo"), Path::new("/work"));
        assert_eq!(target_dir_from(None, root, cwd), Path::new("/repo/target"));
        assert_eq!(
            target_dir_from(Some(OsStr::new("")), root, cwd),
            Path::new("/repo/target")
        );
        assert_eq!(
            target_dir_from(Some(OsStr::new("/t/x")), root, cwd),
            Path::new("/t/x")
        );
        assert_eq!(
            target_dir_from(Some(OsStr::new("rel")), root, cwd),
            Path::new("/work/rel")
        );
        // the firmware's ELF and the scratch files live under it
        assert!(qemu::firmware_elf().starts_with(target_dir()));
        assert!(scratch_dir().starts_with(target_dir()));
    }
}
