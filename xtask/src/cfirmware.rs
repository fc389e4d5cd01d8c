//! `cargo xtask qemu-c`: the C firmware example (`firmware-example/c`) under QEMU, once per
//! shipped robot (`reprise_robot::examples`: the planar pusher, the 7-joint arm, the single axis).
//!
//! 1. Install the GNU Arm toolchain when missing (Debian's `gcc-arm-none-eabi` and
//!    `libnewlib-arm-none-eabi`).
//! 2. Build the C interface for `thumbv7em-none-eabihf` with the examples' shapes only
//!    (`REPRISE_SHAPES`), in its size-optimised `firmware` profile.
//! 3. Per robot: write `robot_data.c` (its profile, blob and inner rate), `make` the firmware
//!    (linked with `--gc-sections`, so a reachable panic of the library fails the link), run it
//!    under QEMU and compare its `digest:` with the host's replay of the same blob and its
//!    `sub-tick digest:` (the inner loop at `reprise_robot::examples::SUBTICK_RATE` setpoints per
//!    tick) with the host's `SubTicks`, both also with the pinned ones; then its flash and static
//!    RAM against 32 KiB and 4 KiB, and print the stack it used (`c_stack_ROBOT`).
//! 4. A blob with one flipped byte: the firmware must refuse it with the CRC's code (exit 14).

use crate::qemu::{apt_install, ensure_qemu, have, run_qemu};
use crate::size::{footprint, sections};
use crate::{THUMB, root, run, scratch_dir};
use anyhow::{Context, Result, ensure};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Flash goal of the C example, newlib included (bytes).
pub const C_FLASH_GOAL: u64 = 32 * 1024;
/// Static RAM goal of the C example, newlib included (bytes).
pub const C_RAM_GOAL: u64 = 4 * 1024;

/// The C firmware's folder.
pub fn c_firmware_dir() -> PathBuf {
    root().join("firmware-example").join("c")
}

/// Install the GNU Arm toolchain (compiler and newlib) when `arm-none-eabi-gcc` is missing.
///
/// # Errors
/// When the install fails.
pub fn ensure_arm_gcc() -> Result<()> {
    if !have("arm-none-eabi-gcc") {
        eprintln!("xtask: arm-none-eabi-gcc is missing, installing it");
        apt_install(&["gcc-arm-none-eabi", "libnewlib-arm-none-eabi"])?;
        ensure!(
            have("arm-none-eabi-gcc"),
            "arm-none-eabi-gcc still does not run after installing it"
        );
    }
    Ok(())
}

/// The shipped examples (robot file, blob, host digest).
///
/// # Errors
/// When a robot file or the pusher's blob does not read.
pub fn examples() -> Result<Vec<reprise_robot::examples::Example>> {
    let blob_path = root().join("firmware-example").join("skill.bin");
    let blob = std::fs::read(&blob_path)
        .with_context(|| format!("cannot read {}", blob_path.display()))?;
    Ok(reprise_robot::examples::examples(
        &root().join("host-sim").join("robots"),
        &blob,
    )?)
}

/// The pinned digest of the shipped robot `name` (`reprise_robot::examples::PINNED_DIGESTS`, in
/// the order of [`examples`]).
///
/// # Errors
/// A robot that is not one of the examples.
pub fn pinned_digest(name: &str) -> Result<&'static str> {
    pinned(name, &reprise_robot::examples::PINNED_DIGESTS, "digest")
}

/// The pinned sub-tick digest of the shipped robot `name`
/// (`reprise_robot::examples::PINNED_SUBTICK_DIGESTS`, in the order of [`examples`]).
///
/// # Errors
/// A robot that is not one of the examples.
pub fn pinned_subtick_digest(name: &str) -> Result<&'static str> {
    pinned(
        name,
        &reprise_robot::examples::PINNED_SUBTICK_DIGESTS,
        "sub-tick digest",
    )
}

/// The entry of `table` (in the order of [`examples`]) of the shipped robot `name`.
fn pinned(name: &str, table: &[&'static str], what: &str) -> Result<&'static str> {
    let examples = examples()?;
    let i = examples
        .iter()
        .position(|e| e.robot.name == name)
        .with_context(|| format!("{name} is not a shipped example robot"))?;
    table
        .get(i)
        .copied()
        .with_context(|| format!("no pinned {what} for {name}"))
}

/// What follows `prefix` on the last line of `text` that starts with it.
pub fn line_value<'a>(text: &'a str, prefix: &str) -> Option<&'a str> {
    text.lines()
        .rev()
        .find_map(|l| l.trim().strip_prefix(prefix))
}

/// Build the C firmware of every example robot (the library with the examples' shapes, in its
/// `firmware` profile), each in its own folder under the scratch folder: (example, ELF).
///
/// # Errors
/// A failed build.
pub fn build_all() -> Result<Vec<(reprise_robot::examples::Example, PathBuf)>> {
    ensure_arm_gcc()?;
    crate::ensure_thumb_target()?;
    let examples = examples()?;
    let shapes: Vec<&str> = examples.iter().map(|e| e.shape.as_str()).collect();
    let lib = crate::capi::build_library("firmware", Some(THUMB), Some(&shapes.join(",")))?;
    let base = scratch_dir().join("c-firmware");
    let mut out = Vec::new();
    for ex in examples {
        let elf = build_in(&lib, &base.join(&ex.robot.name), &ex)?;
        out.push((ex, elf));
    }
    Ok(out)
}

/// Build the C firmware of `ex` (its `robot_data.c`, written there) in `dir`, linked with `lib`.
fn build_in(lib: &Path, dir: &Path, ex: &reprise_robot::examples::Example) -> Result<PathBuf> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let source = dir.join("robot_data.c");
    std::fs::write(&source, ex.c_source())
        .with_context(|| format!("writing {}", source.display()))?;
    make(lib, &source, dir)
}

/// Build the C firmware for `source` (a `robot_data.c`) in `out`, linked with `lib`.
fn make(lib: &Path, source: &Path, out: &Path) -> Result<PathBuf> {
    run(Command::new("make")
        .arg("-s")
        .arg("-C")
        .arg(c_firmware_dir())
        .arg(format!("CAPI_LIB={}", lib.display()))
        .arg(format!("ROBOT_DATA={}", source.display()))
        .arg(format!("OUT={}", out.display())))?;
    Ok(out.join("firmware.elf"))
}

/// Run the C firmware for every example and compare digests; report and check its size.
///
/// # Errors
/// A failed build, a digest that differs from the host's, a refusal not reported, or a size
/// beyond the goals.
pub fn qemu_c() -> Result<()> {
    ensure_qemu()?;
    ensure_arm_gcc()?;
    crate::ensure_thumb_target()?;
    let examples = examples()?;
    let shapes: Vec<&str> = examples.iter().map(|e| e.shape.as_str()).collect();
    let lib = crate::capi::build_library("firmware", Some(THUMB), Some(&shapes.join(",")))?;
    let base = scratch_dir().join("c-firmware");
    for ex in &examples {
        let elf = build_in(&lib, &base.join(&ex.robot.name), ex)?;
        let got = run_qemu(&elf)?;
        ensure!(
            got.code == Some(0),
            "{}: the C firmware exited with {:?}",
            ex.robot.name,
            got.code
        );
        let fw = line_value(&got.stdout, "digest: ")
            .with_context(|| format!("{}: the C firmware printed no digest", ex.robot.name))?;
        let host = format!("{:016x}", ex.digest);
        ensure!(
            fw == host,
            "{} ({}): C firmware digest {fw}, host {host}: the setpoints differ",
            ex.robot.name,
            ex.shape
        );
        // The pinned digest, which `cargo xtask qemu` checks the Rust firmware against.
        let pinned = pinned_digest(&ex.robot.name)?;
        ensure!(
            fw == pinned,
            "{}: C firmware digest {fw}, pinned (and the Rust firmware's) {pinned}",
            ex.robot.name
        );
        // The inner loop's, against the host's `SubTicks` and the pinned one.
        let rate = reprise_robot::examples::SUBTICK_RATE;
        let fw_sub = line_value(&got.stdout, "sub-tick digest: ").with_context(|| {
            format!(
                "{}: the C firmware printed no sub-tick digest",
                ex.robot.name
            )
        })?;
        let host_sub = format!("{:016x}", ex.subtick_digest);
        ensure!(
            fw_sub == host_sub,
            "{} ({}): C firmware sub-tick digest {fw_sub} at rate {rate}, host {host_sub}: the \
             sub-tick setpoints differ",
            ex.robot.name,
            ex.shape
        );
        let pinned_sub = pinned_subtick_digest(&ex.robot.name)?;
        ensure!(
            fw_sub == pinned_sub,
            "{}: C firmware sub-tick digest {fw_sub}, pinned {pinned_sub}",
            ex.robot.name
        );
        let stack: u64 = line_value(&got.stdout, "stack: ")
            .and_then(|v| v.strip_suffix(" bytes")?.parse().ok())
            .with_context(|| format!("{}: the C firmware printed no stack", ex.robot.name))?;
        let bytes = std::fs::read(&elf).with_context(|| format!("reading {}", elf.display()))?;
        let (flash, ram) = footprint(&sections(&bytes)?);
        eprintln!(
            "xtask: C firmware, {} ({}): digest {fw} == host {host}, sub-tick digest {fw_sub} == \
             host {host_sub} (rate {rate}); flash {flash} bytes, static RAM {ram} bytes, stack \
             {stack} bytes (QEMU {:.2} s)",
            ex.robot.name,
            ex.shape,
            got.elapsed.as_secs_f64()
        );
        println!("c_flash_{}: {flash}", ex.robot.name);
        println!("c_static_ram_{}: {ram}", ex.robot.name);
        println!("c_stack_{}: {stack}", ex.robot.name);
        ensure!(
            flash <= C_FLASH_GOAL,
            "{}: the C firmware's flash {flash} exceeds {C_FLASH_GOAL}",
            ex.robot.name
        );
        ensure!(
            ram <= C_RAM_GOAL,
            "{}: the C firmware's static RAM {ram} exceeds {C_RAM_GOAL}",
            ex.robot.name
        );
    }
    // One flipped byte in a weight: refused by the CRC (code 4, exit 14), nothing replayed.
    let mut bad = examples.first().context("no example robot")?.clone();
    let n = bad.blob.len();
    if let Some(b) = bad.blob.get_mut(n / 2) {
        *b ^= 0x10;
    }
    let elf = build_in(&lib, &base.join("corrupted"), &bad)?;
    let got = run_qemu(&elf)?;
    ensure!(
        got.code == Some(14) && got.stdout.contains("blob refused: error code 4"),
        "the corrupted blob was not refused with the CRC's code 4 (exit 14): exit {:?}",
        got.code
    );
    ensure!(
        line_value(&got.stdout, "digest: ").is_none()
            && line_value(&got.stdout, "sub-tick digest: ").is_none(),
        "the C firmware replayed a corrupted blob"
    );
    eprintln!("xtask: C firmware refuses a corrupted blob with error code 4 (exit 14)");
    Ok(())
}

/// Build the host C test (`core/capi/tests/host_test.c`) of `ex` in `dir` with the system C
/// compiler, linked to the host library at opt-level 3 holding `shapes` (`REPRISE_SHAPES`; every
/// shape when `None`); returns the program.
///
/// # Errors
/// When the library or the program does not build.
pub fn build_host_test(
    ex: &reprise_robot::examples::Example,
    shapes: Option<&str>,
    dir: &Path,
) -> Result<PathBuf> {
    let lib = crate::capi::build_library("release", None, shapes)?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let source = dir.join("robot_data.c");
    std::fs::write(&source, ex.c_source())
        .with_context(|| format!("writing {}", source.display()))?;
    let exe = dir.join("host_test");
    let capi = crate::capi::capi_dir();
    run(Command::new("cc")
        .args([
            "-std=c11",
            "-O2",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-ffunction-sections",
        ])
        .arg("-I")
        .arg(capi.join("include"))
        .arg("-I")
        .arg(c_firmware_dir())
        .arg(capi.join("tests").join("host_test.c"))
        .arg(&source)
        .arg(&lib)
        .args(["-lm", "-Wl,--gc-sections", "-o"])
        .arg(&exe))?;
    Ok(exe)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_value_is_the_last_line_with_the_prefix() {
        let out = "ticks: 3\ndigest: 01\nsub-ticks: 12\nsub-tick digest: 02\nstack: 9 bytes\n";
        assert_eq!(line_value(out, "digest: "), Some("01"));
        assert_eq!(line_value(out, "sub-tick digest: "), Some("02"));
        assert_eq!(line_value(out, "stack: "), Some("9 bytes"));
        assert_eq!(
            line_value("digest: 01\ndigest: 03\n", "digest: "),
            Some("03")
        );
        assert_eq!(line_value("blob refused: error code 4\n", "digest: "), None);
    }
}
