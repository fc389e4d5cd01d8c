//! `cargo xtask qemu`: the firmware example under QEMU against the host replay.
//!
//! 1. Install what is missing: the `thumbv7em-none-eabihf` target (rustup) and `qemu-system-arm`
//!    (Debian's package, through `apt-get`, with `sudo` only when not root).
//! 2. Build `firmware-example/` (release) with its committed blob `skill.bin`, run it under the QEMU
//!    command line of `firmware-example/.cargo/config.toml` (the `runner`), and read its last line,
//!    `digest: <hex>`; it must exit 0.
//! 3. Run `reprise replay --blob firmware-example/skill.bin --digest` on the host: the digests must be
//!    equal, i.e. x86-64 and the Cortex-M4F computed bit-identical setpoints.
//! 4. The same for a blob that the robot profile's limiter reshapes ([`limited_variant`]: velocity
//!    limit 0.2 rad/s, joint 1 pushed up against its limit): firmware and host digests must agree,
//!    which pins the limiter's arithmetic (braking included) across x86-64 and the Cortex-M4F.
//! 5. Flip one bit of a weight in a copy of the blob (`<target>/xtask/skill-corrupt.bin`), build the
//!    firmware with it (`REPRISE_BLOB`), run it: it must exit non-zero and report the bad CRC; the host
//!    replay must reject the same file with the same error.
//! 6. CRC-valid but implausible blobs ([`implausible_variants`]: limits of +-3.4e38, a 1 µs tick,
//!    weights driving the positions far out of range, velocity limits of 3.4e38): the firmware must
//!    hold safely and exit with `10 +` the profile error's code, and the host replay refuse them with
//!    the same code.
//! 7. The committed blob with `REPRISE_TICK_WORK` (6 M busy cycles, longer than the 4 ms tick) in every
//!    tick: the tick watchdog must trip (exit status 30, `watchdog:` on the output).
//! 8. One stall at tick 100 ([`SHORT_STALL`], 2.5 periods): two missed periods, inside the budget,
//!    so the run ends normally with `overruns: 2` and the host's digest (the movement is delayed, the
//!    setpoints are the same), no setpoint served in a burst (`largest backlog: 1`); and a longer
//!    one ([`LONG_STALL`], 5 periods): five missed periods in one stall trip the watchdog.
//! 9. Every shipped robot (the pusher, the 7-joint arm, the single axis; [`robots`]): the firmware
//!    built from its robot file (`REPRISE_ROBOT`) with its example blob; its digest must equal
//!    `reprise replay --robot FILE --blob BLOB --digest` and the pinned digest
//!    (`reprise_robot::examples::PINNED_DIGESTS`) that `cargo xtask qemu-c` checks the C firmware
//!    against: host = Rust firmware = C firmware.

use crate::slurm::build_reprise;
use crate::{cargo, ensure_thumb_target, root, run, scratch_dir, target_dir};
use anyhow::{Context, Result, anyhow, bail, ensure};
use reprise_core::blob::{SkillBlob, decode, encoded_len};
use reprise_robot::examples::PINNED_DIGESTS;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// QEMU runs longer than this are killed (a firmware run takes well under a second).
const QEMU_TIMEOUT: Duration = Duration::from_secs(120);
/// The byte of the blob whose lowest bit the corrupted copy flips (inside the weights).
const CORRUPT_BYTE: usize = 60;
/// Busy cycles injected into every tick for the watchdog run. Under `-icount shift=0` one instruction
/// takes 1 ns of virtual time, so a 4 ms tick is 4 M instructions; `asm::delay` takes about 2 ns per
/// cycle there (measured: 10 M cycles at one tick missed 5 periods), so 6 M cycles, about 12 ms,
/// make every tick miss about three periods.
const WATCHDOG_TICK_WORK: u32 = 6_000_000;
/// Busy cycles of the one stall at tick [`STALL_AT`] that misses two periods (about 10 ms, 2.5
/// periods, at 2 ns per cycle: see [`WATCHDOG_TICK_WORK`]).
const SHORT_STALL: u32 = 5_000_000;
/// Busy cycles of the one stall that misses five periods (about 22 ms), more than the budget of 3.
const LONG_STALL: u32 = 11_000_000;
/// The tick that stalls.
const STALL_AT: u32 = 100;
/// The firmware's exit status when the tick watchdog trips (`firmware-example/src/main.rs`).
const EXIT_WATCHDOG: i32 = 30;

/// A blob the firmware accepts but whose replay the limiter reshapes: the committed blob with velocity
/// limits of 0.2 rad/s (the skill moves at up to 0.27 rad/s) and 0.5 rad added to every weight of
/// joint 1 (which then reaches 2.709 rad, past its 2.7 rad limit but inside the 0.05 rad tolerance,
/// so the limiter brakes into the limit). `host-sim/tests/firmware_blob.rs` pins its digest.
///
/// # Errors
/// When `committed` does not decode or the variant cannot be encoded.
pub fn limited_variant(committed: &[u8]) -> Result<Vec<u8>> {
    let b = decode::<3, 6>(committed).map_err(|e| anyhow!("the committed blob: {e}"))?;
    let mut weights = *b.weights();
    for w in &mut weights[1] {
        *w += 0.5;
    }
    encode(&SkillBlob::new(
        b.width(),
        b.tick_us(),
        b.ticks(),
        *b.position_limits(),
        [0.2; 3],
        weights,
    ))
}

/// CRC-valid blobs that exceed the robot profile: (name, bytes, expected profile error code).
///
/// # Errors
/// When `committed` does not decode or a variant cannot be encoded.
pub fn implausible_variants(committed: &[u8]) -> Result<Vec<(&'static str, Vec<u8>, u8)>> {
    let b = decode::<3, 6>(committed).map_err(|e| anyhow!("the committed blob: {e}"))?;
    let with = |tick_us: u16, limits: [[f32; 2]; 3], velocity: [f32; 3], weights: [[f32; 6]; 3]| {
        encode(&SkillBlob::new(
            b.width(),
            tick_us,
            b.ticks(),
            limits,
            velocity,
            weights,
        ))
    };
    let (lim, vel, w) = (*b.position_limits(), *b.velocity_limits(), *b.weights());
    Ok(vec![
        (
            "limits +-3.4e38",
            with(b.tick_us(), [[-3.4e38, 3.4e38]; 3], vel, w)?,
            13,
        ),
        ("tick 1 us", with(1, lim, vel, w)?, 11),
        (
            "weights of 100 rad",
            with(b.tick_us(), lim, vel, [[100.0; 6]; 3])?,
            15,
        ),
        (
            "velocity limits 3.4e38",
            with(b.tick_us(), lim, [3.4e38; 3], w)?,
            14,
        ),
    ])
}

fn encode(blob: &Result<SkillBlob<3, 6>, reprise_core::BlobError>) -> Result<Vec<u8>> {
    let blob = blob
        .as_ref()
        .map_err(|e| anyhow!("cannot build the blob: {e}"))?;
    let mut out = vec![0u8; encoded_len(3, 6)];
    blob.encode(&mut out)
        .map_err(|e| anyhow!("cannot encode the blob: {e}"))?;
    Ok(out)
}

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

/// The firmware's own target folder: `firmware-example/` under [`target_dir`] (so that the thumb
/// build follows `CARGO_TARGET_DIR` without mixing with the host workspace's build).
pub fn firmware_target_dir() -> PathBuf {
    target_dir().join("firmware-example")
}

/// The firmware ELF of a release build.
pub fn firmware_elf() -> PathBuf {
    firmware_target_dir().join("thumbv7em-none-eabihf/release/reprise-firmware-example")
}

/// Build the firmware (release) for the pusher, embedding `blob` (default: the committed
/// `skill.bin`), with `tick_work` busy cycles injected into every tick (0: none), or into tick `at`
/// only.
pub fn build_firmware_with(
    blob: Option<&Path>,
    tick_work: u32,
    at: Option<u32>,
) -> Result<PathBuf> {
    build_firmware_full(None, blob, tick_work, at)
}

/// Build the firmware (release) for the robot file `robot` (`REPRISE_ROBOT`), embedding `blob`.
pub fn build_firmware_for(robot: &Path, blob: &Path) -> Result<PathBuf> {
    build_firmware_full(Some(robot), Some(blob), 0, None)
}

fn build_firmware_full(
    robot: Option<&Path>,
    blob: Option<&Path>,
    tick_work: u32,
    at: Option<u32>,
) -> Result<PathBuf> {
    ensure_thumb_target()?;
    let mut cmd = cargo();
    // An explicit target folder under CARGO_TARGET_DIR (or target/), where `firmware_elf` finds
    // the ELF; the firmware is its own workspace and keeps its own build folder.
    cmd.current_dir(firmware_dir())
        .args(["build", "--release", "--target-dir"])
        .arg(firmware_target_dir());
    match blob {
        Some(b) => cmd.env("REPRISE_BLOB", b),
        None => cmd.env_remove("REPRISE_BLOB"),
    };
    match robot {
        Some(r) => cmd.env("REPRISE_ROBOT", r),
        None => cmd.env_remove("REPRISE_ROBOT"),
    };
    if tick_work > 0 {
        cmd.env("REPRISE_TICK_WORK", tick_work.to_string());
    } else {
        cmd.env_remove("REPRISE_TICK_WORK");
    }
    match at {
        Some(n) => cmd.env("REPRISE_TICK_WORK_AT", n.to_string()),
        None => cmd.env_remove("REPRISE_TICK_WORK_AT"),
    };
    run(&mut cmd)?;
    Ok(firmware_elf())
}

/// Build the firmware (release), embedding `blob` (default: the committed `skill.bin`).
pub fn build_firmware(blob: Option<&Path>) -> Result<PathBuf> {
    build_firmware_with(blob, 0, None)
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
        .env_remove("REPRISE_ROBOT")
        .env_remove("REPRISE_TICK_WORK")
        .env_remove("REPRISE_TICK_WORK_AT")
        .args(["clippy", "--release", "--target-dir"])
        .arg(firmware_target_dir())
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
    host_replay_robot(None, blob)
}

/// `reprise replay [--robot ROBOT] --blob BLOB --digest` on the host: (exit success, stdout,
/// stderr).
/// The binary is [`build_reprise`]'s (the tests' build of it).
fn host_replay_robot(robot: Option<&Path>, blob: &Path) -> Result<(bool, String, String)> {
    let mut cmd = Command::new(build_reprise()?);
    cmd.current_dir(root())
        .args(["replay", "--digest", "--blob"]);
    cmd.arg(blob);
    if let Some(r) = robot {
        cmd.arg("--robot").arg(r);
    }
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
    let committed_digest = committed_blob(&blob)?;
    let dir = scratch_dir();
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let committed =
        std::fs::read(&blob).with_context(|| format!("cannot read {}", blob.display()))?;
    limited_blob(&dir, &committed)?;
    corrupted_blob(&dir, &blob, &committed)?;
    implausible_blobs(&dir, &committed)?;
    watchdog()?;
    stalls(&committed_digest)?;
    // Every shipped robot: the firmware built from its robot file, the host's replay of the
    // same blob under the same file, and the pinned digest that the C firmware prints too.
    robots(&dir)?;
    // Leave the default build in place again for `cargo run` and `cargo xtask size`.
    build_firmware(None)?;
    eprintln!("xtask: qemu passed");
    Ok(())
}

/// The committed blob: firmware and host must agree bit for bit, with no tick overrun. Returns
/// the digest.
fn committed_blob(blob: &Path) -> Result<String> {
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
    let (ok, out, err) = host_replay(blob)?;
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
    Ok(host)
}

/// A blob the limiter reshapes (rate and braking into a limit): still bit for bit on both sides.
fn limited_blob(dir: &Path, committed: &[u8]) -> Result<()> {
    let limited = dir.join("skill-limited.bin");
    write(&limited, &limited_variant(committed)?)?;
    let elf = build_firmware(Some(&limited))?;
    let lim = run_qemu(&elf)?;
    ensure!(
        lim.code == Some(0),
        "the firmware exited with {:?} on the limited blob",
        lim.code
    );
    let fw = last_digest(&lim.stdout).context("no final `digest:` line on the limited blob")?;
    let (ok, out, err) = host_replay(&limited)?;
    ensure!(ok, "reprise replay failed on the limited blob: {err}");
    let host = last_digest(&out).context("reprise replay printed no `digest:` line")?;
    ensure!(
        fw == host,
        "limited blob: firmware digest {fw}, host {host}: the limiter differs between the targets"
    );
    eprintln!("xtask: limited blob: firmware digest {fw} == host digest {host}");
    Ok(())
}

/// A corrupted copy: one flipped bit must be caught by the CRC, on both sides.
fn corrupted_blob(dir: &Path, blob: &Path, committed: &[u8]) -> Result<()> {
    let corrupt = dir.join("skill-corrupt.bin");
    let mut bytes = committed.to_vec();
    let byte = bytes
        .get_mut(CORRUPT_BYTE)
        .with_context(|| format!("{} is too short to corrupt", blob.display()))?;
    *byte ^= 1;
    write(&corrupt, &bytes)?;
    let elf = build_firmware(Some(&corrupt))?;
    let bad = run_qemu(&elf)?;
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
    Ok(())
}

/// CRC-valid but implausible blobs: refused by the robot profile, with its code, on both sides.
fn implausible_blobs(dir: &Path, committed: &[u8]) -> Result<()> {
    for (i, (name, bytes, code)) in implausible_variants(committed)?.into_iter().enumerate() {
        let path = dir.join(format!("skill-implausible-{i}.bin"));
        write(&path, &bytes)?;
        let elf = build_firmware(Some(&path))?;
        let got = run_qemu(&elf)?;
        let exit = 10 + i32::from(code);
        ensure!(
            got.code == Some(exit),
            "{name}: the firmware exited with {:?}, expected {exit} (profile error code {code})",
            got.code
        );
        ensure!(
            got.stdout.contains("safe posture")
                && got.stdout.contains("refused by the robot profile"),
            "{name}: the firmware did not hold safely and report the profile refusal"
        );
        let (ok, _, err) = host_replay(&path)?;
        let tag = format!("(error code {code})");
        ensure!(
            !ok && err.contains("refused by the robot profile") && err.contains(&tag),
            "{name}: reprise replay did not refuse it with {tag}: {err}"
        );
        eprintln!("xtask: {name}: refused by firmware (exit code {exit}) and host {tag}");
    }
    Ok(())
}

/// The tick watchdog: every tick overruns, so the run must end in the safe hold, non-zero.
fn watchdog() -> Result<()> {
    let elf = build_firmware_with(None, WATCHDOG_TICK_WORK, None)?;
    let wd = run_qemu(&elf)?;
    ensure!(
        wd.code == Some(EXIT_WATCHDOG),
        "with {WATCHDOG_TICK_WORK} busy cycles per tick the firmware exited with {:?}, expected the \
         watchdog's {EXIT_WATCHDOG}",
        wd.code
    );
    ensure!(
        wd.stdout.contains("watchdog:") && wd.stdout.contains("safe posture"),
        "the firmware's output does not report the watchdog and the safe hold"
    );
    eprintln!("xtask: overrunning ticks tripped the watchdog (exit code {EXIT_WATCHDOG})");
    Ok(())
}

/// One stall: every period it misses is an overrun, none is served late in a burst, and the
/// setpoints stay the host's (`committed_digest`); a stall of more than the watchdog's overruns
/// trips it.
fn stalls(committed_digest: &str) -> Result<()> {
    let elf = build_firmware_with(None, SHORT_STALL, Some(STALL_AT))?;
    let short = run_qemu(&elf)?;
    ensure!(
        short.code == Some(0),
        "with one stall of {SHORT_STALL} cycles at tick {STALL_AT} the firmware exited with {:?}: \
         {}",
        short.code,
        short.stdout
    );
    ensure!(
        short.stdout.contains("overruns: 2,") && short.stdout.contains("largest backlog: 1 tick"),
        "one stall of 2.5 periods must count two overruns and serve no tick late: {}",
        short.stdout
    );
    ensure!(
        last_digest(&short.stdout).as_deref() == Some(committed_digest),
        "the stalled run's setpoints differ from the host's"
    );
    let elf = build_firmware_with(None, LONG_STALL, Some(STALL_AT))?;
    let long = run_qemu(&elf)?;
    ensure!(
        long.code == Some(EXIT_WATCHDOG) && long.stdout.contains("watchdog: 5 tick overruns"),
        "one stall of 5.5 periods must trip the watchdog with 5 overruns, exited {:?}: {}",
        long.code,
        long.stdout
    );
    eprintln!(
        "xtask: one stall of 2.5 periods: 2 overruns, the host's digest; of 5.5 periods: the watchdog"
    );
    Ok(())
}

/// The robot file of a shipped robot.
pub fn robot_file(name: &str) -> PathBuf {
    root()
        .join("host-sim")
        .join("robots")
        .join(format!("{name}.toml"))
}

/// Per shipped robot (`reprise_robot::examples`): build the firmware for its robot file with its
/// blob (written into `dir`), run it under QEMU, and check that its digest equals `reprise replay
/// --robot FILE --blob BLOB --digest` and the pinned digest (which `cargo xtask qemu-c` checks
/// the C firmware against).
fn robots(dir: &Path) -> Result<()> {
    let examples = crate::cfirmware::examples()?;
    ensure!(
        examples.len() == PINNED_DIGESTS.len(),
        "{} example robots, {} pinned digests",
        examples.len(),
        PINNED_DIGESTS.len()
    );
    for (ex, pinned) in examples.iter().zip(PINNED_DIGESTS) {
        let name = ex.robot.name.as_str();
        let file = robot_file(name);
        let blob = dir.join(format!("robot-{name}.bin"));
        write(&blob, &ex.blob)?;
        let elf = build_firmware_for(&file, &blob)?;
        let got = run_qemu(&elf)?;
        ensure!(
            got.code == Some(0),
            "{name}: the firmware exited with {:?}",
            got.code
        );
        ensure!(
            got.stdout.contains("overruns: 0"),
            "{name}: the firmware reported tick overruns (or none at all)"
        );
        let fw = last_digest(&got.stdout)
            .with_context(|| format!("{name}: the firmware printed no final `digest:` line"))?;
        let (ok, out, err) = host_replay_robot(Some(&file), &blob)?;
        ensure!(ok, "{name}: reprise replay --robot failed: {err}");
        let host = last_digest(&out).context("reprise replay printed no `digest:` line")?;
        ensure!(
            fw == host && host == pinned,
            "{name} ({}): firmware digest {fw}, host {host}, pinned (and the C firmware's) \
             {pinned}",
            ex.shape
        );
        let bytes = std::fs::read(&elf).with_context(|| format!("reading {}", elf.display()))?;
        let (flash, ram) = crate::size::footprint(&crate::size::sections(&bytes)?);
        let ns = got
            .stdout
            .lines()
            .find_map(|l| l.strip_prefix("tick work: "))
            .and_then(|l| l.split_whitespace().next())
            .unwrap_or("?");
        eprintln!(
            "xtask: {name} ({}): Rust firmware digest {fw} == host {host} == C firmware's \
             (pinned); flash {flash} bytes, static RAM {ram} bytes, {ns} ns of tick work (QEMU \
             {:.2} s)",
            ex.shape,
            got.elapsed.as_secs_f64()
        );
        println!("firmware_digest_{name}: {fw}");
        println!("firmware_tick_instructions_{name}: {ns}");
    }
    Ok(())
}

fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).with_context(|| format!("cannot write {}", path.display()))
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
    fn the_variants_are_crc_valid_and_differ_from_the_committed_blob() {
        let committed = std::fs::read(firmware_dir().join("skill.bin")).unwrap();
        let limited = limited_variant(&committed).unwrap();
        assert!(decode::<3, 6>(&limited).is_ok());
        assert_ne!(limited, committed);
        for (name, bytes, code) in implausible_variants(&committed).unwrap() {
            assert!(decode::<3, 6>(&bytes).is_ok(), "{name} must pass the CRC");
            assert!((11..=16).contains(&code), "{name}");
        }
    }

    #[test]
    fn the_runner_is_qemu_for_mps2_an386() {
        let words = runner().unwrap();
        assert_eq!(words.first().map(String::as_str), Some("qemu-system-arm"));
        assert!(words.iter().any(|w| w == "mps2-an386"));
        assert_eq!(words.last().map(String::as_str), Some("-kernel"));
    }
}
