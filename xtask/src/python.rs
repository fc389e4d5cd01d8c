//! `cargo xtask python`: the Python modules `reprise` (`clients/python`) and `reprise_pusher`
//! (`clients/python/pusher`, the Rapier pusher): their format and lints, the wheels built and
//! installed with pip (`pip install ./clients/python ./clients/python/pusher`, what the README tells
//! a user), and their pytest tests. Installs what it needs when missing: pip, maturin and pytest, and
//! movement-primitives (`--no-deps`, with scipy) for the equality tests; without the latter those
//! tests are skipped, and say so.

use crate::{cargo, root, run, target_dir};
use anyhow::{Context, Result, ensure};
use std::path::PathBuf;
use std::process::{Command, Stdio};

/// The versions installed when missing (FIELD-NOTES: what was measured).
const MATURIN: &str = "maturin>=1.16,<2";
const PYTEST: &str = "pytest>=7";
const MOVEMENT_PRIMITIVES: &str = "movement-primitives==0.9.1";

/// The Python project.
pub fn python_dir() -> PathBuf {
    root().join("clients").join("python")
}

fn imports(module: &str) -> bool {
    Command::new("python3")
        .args(["-c", &format!("import {module}")])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// `python3 -m pip install ARGS`; again with `--break-system-packages` when the interpreter is an
/// externally managed one (Debian's), whose pip refuses otherwise.
fn pip_install(args: &[&str]) -> Result<()> {
    let pip = |extra: &[&str]| {
        let mut c = Command::new("python3");
        c.args(["-m", "pip", "install", "--disable-pip-version-check"])
            .args(extra)
            .args(args);
        c
    };
    if run(&mut pip(&[])).is_ok() {
        return Ok(());
    }
    run(&mut pip(&["--break-system-packages"]))
        .with_context(|| format!("pip install {} failed", args.join(" ")))
}

fn ensure_tools() -> Result<()> {
    if !imports("pip") {
        eprintln!("xtask: python3 has no pip, installing it");
        crate::qemu::apt_install(&["python3-pip"])?;
    }
    for (module, spec) in [("maturin", MATURIN), ("pytest", PYTEST)] {
        let found = if module == "maturin" {
            Command::new("python3")
                .args(["-m", "maturin", "--version"])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .status()
                .is_ok_and(|s| s.success())
        } else {
            imports(module)
        };
        if !found {
            eprintln!("xtask: python3 has no {module}, installing {spec}");
            pip_install(&[spec])?;
        }
    }
    if !imports("movement_primitives.promp") {
        // optional: the equality tests skip without it
        eprintln!(
            "xtask: installing {MOVEMENT_PRIMITIVES} (--no-deps) and scipy for the equality tests"
        );
        if let Err(e) =
            pip_install(&["scipy"]).and_then(|()| pip_install(&["--no-deps", MOVEMENT_PRIMITIVES]))
        {
            eprintln!("xtask: {e:#}; the movement_primitives equality tests will be skipped");
        }
    }
    Ok(())
}

/// The pusher's Python project (`reprise_pusher`, Rapier inside): a package of its own, so that
/// `reprise` stays free of Rapier.
pub fn pusher_dir() -> PathBuf {
    python_dir().join("pusher")
}

/// `pip install DIR` as the README tells a user, with the build's folder `target` kept between
/// runs (again with `--break-system-packages` for an externally managed interpreter).
fn pip_install_project(dir: &std::path::Path, target: &std::path::Path) -> Result<()> {
    let install = |extra: &[&str]| {
        let mut c = Command::new("python3");
        c.args([
            "-m",
            "pip",
            "install",
            "--disable-pip-version-check",
            "--no-build-isolation",
            "--force-reinstall",
            "--no-deps",
        ])
        .args(extra)
        .arg(dir)
        .env("CARGO_TARGET_DIR", target);
        c
    };
    run(&mut install(&[]))
        .or_else(|_| run(&mut install(&["--break-system-packages"])))
        .with_context(|| format!("pip install {} failed", dir.display()))
}

/// Lint, build, install and test the Python modules: `reprise` (`clients/python`) and
/// `reprise_pusher` (`clients/python/pusher`).
///
/// # Errors
/// A failed step (format, clippy, the build, a test).
pub fn python() -> Result<()> {
    crate::ensure_python()?;
    ensure_tools()?;
    // each its own workspace (clients/python/Cargo.toml says why), one target folder for both
    let target = target_dir().join("python");
    let projects = [("reprise", python_dir()), ("reprise_pusher", pusher_dir())];
    for (module, dir) in &projects {
        let manifest = dir.join("Cargo.toml");
        run(cargo()
            .args(["fmt", "--check", "--manifest-path"])
            .arg(&manifest))?;
        run(cargo()
            .args(["clippy", "--all-targets", "--manifest-path"])
            .arg(&manifest)
            .arg("--target-dir")
            .arg(&target)
            .args(["--", "-D", "warnings"]))?;
        pip_install_project(dir, &target)?;
        ensure!(
            imports(module),
            "python3 cannot import {module} after installing it"
        );
    }
    // from the repository root, so that the modules are the installed ones; the identity tests
    // build their Rust references with cargo in the workspace's target folder. One pytest run per
    // project: each test folder has its own helpers.
    for (module, dir) in &projects {
        run(Command::new("python3")
            .args(["-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider"])
            .arg(dir.join("tests"))
            .current_dir(root())
            .env("CARGO_TARGET_DIR", target_dir()))
        .with_context(|| format!("the tests of the Python module {module} failed"))?;
    }
    Ok(())
}
