//! `cargo xtask qemu`: the firmware example under QEMU against the host replay.
//!
//! 1. Install what is missing: the `thumbv7em-none-eabihf` target (rustup) and `qemu-system-arm`
//!    (Debian's package, through `apt-get`, with `sudo` only when not root).
//! 2. Build `firmware-example/` (release) with its committed blob `skill.bin`, run it under the QEMU
//!    command line of `firmware-example/.cargo/config.toml` (the `runner`), and read its last line,
//!    `digest: <hex>`; it must exit 0.
//! 3. Run `reprise replay --blob firmware-example/skill.bin --digest` on the host: the digests must be
//!    equal, i.e. x86-64 and the Cortex-M4F computed bit-identical setpoints.
//! 4. Flip one bit of a weight in a copy of the blob (`target/xtask/skill-corrupt.bin`), build the
//!    firmware with it (`REPRISE_BLOB`), run it: it must exit non-zero and report the bad CRC; the host
//!    replay must reject the same file with the same error.

use crate::{cargo, ensure_thumb_target, root, run};
use anyhow::{Context, Result, bail, ensure};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// QEMU runs longer than this are killed (a firmware run takes well under a second).
const QEMU_TIMEOUT: Duration = Duration::from_secs(120);
/// The byte of the blob whose lowest bit the corrupted copy flips (inside the weights).
const CORRUPT_BYTE: usize = 60;

/// Whether a program runs (`prog --version`).
pub fn have(prog: &str) -> bool {
    Command::new(prog)
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// Install Debian packages with apt-get (through sudo when not root).
pub fn apt_install(packages: &[&str]) -> Result<()> {
    let apt = |args: &[&str]| {
        let mut cmd = if is_root() {
            Command::new("apt-get")
        } else {
            let mut c = Command::new("sudo");
            c.arg("apt-get");
            c
        };
        cmd.args(args).env("DEBIAN_FRONTEND", "noninteractive");
        cmd
    };
    run(&mut apt(&["update"]))?;
    let mut install = apt(&["install", "-y", "--no-install-recommends"]);
    install.args(packages);
    run(&mut install).context("installing Debian packages failed")
}

/// Make sure `qemu-system-arm` is available, installing Debian's package when it is not.
pub fn ensure_qemu() -> Result<()> {
    if !have("qemu-system-arm") {
        eprintln!("xtask: qemu-system-arm is missing, installing it");
        apt_install(&["qemu-system-arm"])?;
        ensure!(
            have("qemu-system-arm"),
            "qemu-system-arm still does not run after installing it"
        );
    }
    Ok(())
}

/// The firmware crate's folder.
pub fn firmware_dir() -> PathBuf {
    root().join("firmware-example")
}

/// The firmware ELF of a release build.
pub fn firmware_elf() -> PathBuf {
    firmware_dir().join("target/thumbv7em-none-eabihf/release/reprise-firmware-example")
}

/// Build the firmware (release), embedding `blob` (default: the committed `skill.bin`).
pub fn build_firmware(blob: Option<&Path>) -> Result<PathBuf> {
    ensure_thumb_target()?;
    let mut cmd = cargo();
    // An explicit target folder, so that a CARGO_TARGET_DIR meant for the host workspace does not
    // move the firmware's ELF away from where `firmware_elf` finds it.
    cmd.current_dir(firmware_dir())
        .args(["build", "--release", "--target-dir"])
        .arg(firmware_dir().join("target"));
    match blob {
        Some(b) => cmd.env("REPRISE_BLOB", b),
        None => cmd.env_remove("REPRISE_BLOB"),
    };
    run(&mut cmd)?;
    Ok(firmware_elf())
}

/// `cargo fmt --check` and `cargo clippy -D warnings` of the firmware crate (its own workspace).
pub fn check_firmware() -> Result<()> {
    ensure_thumb_target()?;
    run(cargo()
        .current_dir(firmware_dir())
        .args(["fmt", "--all", "--check"]))?;
    run(cargo()
        .current_dir(firmware_dir())
        .env_remove("REPRISE_BLOB")
        .args(["clippy", "--release", "--target-dir"])
        .arg(firmware_dir().join("target"))
        .args(["--", "-D", "warnings"]))
}

/// The runner of `firmware-example/.cargo/config.toml`, split into words.
fn runner() -> Result<Vec<String>> {
    let path = firmware_dir().join(".cargo/config.toml");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let line = text
        .lines()
        .map(str::trim)
        .find(|l| l.starts_with("runner"))
        .with_context(|| format!("no `runner` in {}", path.display()))?;
    let cmd = line
        .split_once('=')
        .map(|(_, v)| v.trim().trim_matches('"'))
        .with_context(|| format!("malformed runner line {line:?}"))?;
    Ok(cmd.split_whitespace().map(String::from).collect())
}

/// What a QEMU run printed and how it ended.
pub struct QemuRun {
    /// Standard output.
    pub stdout: String,
    /// Exit code (None when killed by a signal).
    pub code: Option<i32>,
    /// Wall-clock time.
    pub elapsed: Duration,
}

/// Run `elf` under QEMU (the firmware's runner command line), with a timeout.
pub fn run_qemu(elf: &Path) -> Result<QemuRun> {
    let words = runner()?;
    let (prog, args) = words.split_first().context("empty runner")?;
    let mut cmd = Command::new(prog);
    cmd.args(args)
        .arg(elf)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit());
    eprintln!("xtask: running {cmd:?}");
    let start = Instant::now();
    let mut child = cmd
        .spawn()
        .with_context(|| format!("could not start {cmd:?}"))?;
    let mut out = child.stdout.take().context("no stdout pipe")?;
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut out, &mut s).map(|_| s)
    });
    let status = loop {
        if let Some(status) = child.try_wait()? {
            break status;
        }
        if start.elapsed() > QEMU_TIMEOUT {
            child.kill()?;
            child.wait()?;
            bail!("QEMU did not finish within {QEMU_TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let elapsed = start.elapsed();
    let stdout = reader
        .join()
        .map_err(|_| anyhow::anyhow!("stdout reader panicked"))?
        .context("reading QEMU's output")?;
    print!("{stdout}");
    Ok(QemuRun {
        stdout,
        code: status.code(),
        elapsed,
    })
}

/// The hex of the last `digest: <hex>` line.
pub fn last_digest(text: &str) -> Option<String> {
    let last = text.lines().rev().find(|l| !l.trim().is_empty())?;
    last.trim().strip_prefix("digest: ").map(str::to_owned)
}

/// `reprise replay --blob BLOB --digest` on the host: (exit success, stdout, stderr).
fn host_replay(blob: &Path) -> Result<(bool, String, String)> {
    let mut cmd = cargo();
    cmd.current_dir(root()).args([
        "run",
        "--quiet",
        "-p",
        "reprise-sim",
        "--bin",
        "reprise",
        "--",
        "replay",
        "--digest",
        "--blob",
    ]);
    cmd.arg(blob);
    eprintln!("xtask: running {cmd:?}");
    let out = cmd
        .output()
        .with_context(|| format!("could not start {cmd:?}"))?;
    Ok((
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    ))
}

/// `cargo xtask qemu`.
pub fn qemu() -> Result<()> {
    ensure_qemu()?;
    let blob = firmware_dir().join("skill.bin");

    // The committed blob: firmware and host must agree bit for bit.
    let elf = build_firmware(None)?;
    let good = run_qemu(&elf)?;
    ensure!(
        good.code == Some(0),
        "the firmware exited with {:?} on the committed blob",
        good.code
    );
    let fw = last_digest(&good.stdout).context("the firmware printed no final `digest:` line")?;
    ensure!(
        good.stdout.contains("overruns: 0"),
        "the firmware reported tick overruns (or none at all)"
    );
    let (ok, out, err) = host_replay(&blob)?;
    ensure!(ok, "reprise replay failed on {}: {err}", blob.display());
    let host = last_digest(&out).context("reprise replay printed no `digest:` line")?;
    ensure!(
        fw == host,
        "digest mismatch: firmware {fw}, host {host}: the Cortex-M4F and x86-64 setpoints differ"
    );
    eprintln!(
        "xtask: firmware digest {fw} == host digest {host} (QEMU run {:.2} s)",
        good.elapsed.as_secs_f64()
    );

    // A corrupted copy: one flipped bit must be caught by the CRC, on both sides.
    let dir = root().join("target/xtask");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let corrupt = dir.join("skill-corrupt.bin");
    let mut bytes =
        std::fs::read(&blob).with_context(|| format!("cannot read {}", blob.display()))?;
    let byte = bytes
        .get_mut(CORRUPT_BYTE)
        .with_context(|| format!("{} is too short to corrupt", blob.display()))?;
    *byte ^= 1;
    std::fs::write(&corrupt, &bytes)
        .with_context(|| format!("cannot write {}", corrupt.display()))?;
    let elf = build_firmware(Some(&corrupt))?;
    let bad = run_qemu(&elf)?;
    // Leave the default build in place again for `cargo run` and `cargo xtask size`.
    build_firmware(None)?;
    ensure!(
        bad.code.is_some_and(|c| c != 0),
        "the firmware exited with {:?} on a corrupted blob, expected a non-zero code",
        bad.code
    );
    ensure!(
        bad.stdout.contains("bad CRC"),
        "the firmware's output on a corrupted blob does not report the bad CRC"
    );
    let (ok, _, err) = host_replay(&corrupt)?;
    ensure!(
        !ok && err.contains("bad CRC"),
        "reprise replay did not reject the corrupted blob with the CRC error: {err}"
    );
    eprintln!(
        "xtask: corrupted blob rejected by firmware (exit code {:?}) and host: bad CRC",
        bad.code
    );
    eprintln!("xtask: qemu passed");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digest_is_read_from_the_last_line_only() {
        assert_eq!(
            last_digest("tick 1\ndigest: 0123abcd\n\n").as_deref(),
            Some("0123abcd")
        );
        assert_eq!(last_digest("digest: 01\novers\n"), None);
        assert_eq!(last_digest(""), None);
    }

    #[test]
    fn the_runner_is_qemu_for_mps2_an386() {
        let words = runner().unwrap();
        assert_eq!(words.first().map(String::as_str), Some("qemu-system-arm"));
        assert!(words.iter().any(|w| w == "mps2-an386"));
        assert_eq!(words.last().map(String::as_str), Some("-kernel"));
    }
}
