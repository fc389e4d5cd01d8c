//! `cargo xtask icount`: instructions per control tick, counted by callgrind (repeatable to the
//! instruction, unlike a timing).
//!
//! Builds `core/examples/tick_icount.rs` (release), runs it on `firmware-example/skill.bin` under
//! `valgrind --tool=callgrind --toggle-collect=*one_tick*` (only the `#[inline(never)]` tick function,
//! with everything it calls, is counted), and prints the collected instructions divided by the ticks
//! run: `instructions_per_tick: N`. Installs valgrind from Debian's packages when missing.

use crate::qemu::{apt_install, firmware_dir, have};
use crate::{cargo, root, run};
use anyhow::{Context, Result, ensure};
use std::process::Command;

/// `cargo xtask icount`.
pub fn icount() -> Result<()> {
    if !have("valgrind") {
        apt_install(&["valgrind"])?;
    }
    run(cargo().current_dir(root()).args([
        "build",
        "--release",
        "-p",
        "reprise-core",
        "--example",
        "tick_icount",
    ]))?;
    let bench = crate::target_dir().join("release/examples/tick_icount");
    let dir = crate::scratch_dir();
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let out_file = dir.join("callgrind.out");
    let mut cmd = Command::new("valgrind");
    cmd.arg("--tool=callgrind")
        .arg("--toggle-collect=*one_tick*")
        .arg(format!("--callgrind-out-file={}", out_file.display()))
        .arg(&bench)
        .arg(firmware_dir().join("skill.bin"));
    eprintln!("xtask: running {cmd:?}");
    let out = cmd
        .output()
        .with_context(|| format!("could not start {cmd:?}"))?;
    ensure!(
        out.status.success(),
        "the benchmark failed under valgrind: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let ticks: u64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("ticks: "))
        .context("the benchmark printed no `ticks:` line")?
        .trim()
        .parse()
        .context("bad tick count")?;
    let profile = std::fs::read_to_string(&out_file)
        .with_context(|| format!("cannot read {}", out_file.display()))?;
    let total: u64 = profile
        .lines()
        .find_map(|l| l.strip_prefix("summary: ").or(l.strip_prefix("totals: ")))
        .context("no summary line in the callgrind output")?
        .split_whitespace()
        .next()
        .context("empty summary line")?
        .parse()
        .context("bad instruction count")?;
    ensure!(ticks > 0 && total > 0, "nothing was counted");
    println!("instructions: {total} over {ticks} ticks (3 joints x 6 basis functions, f32)");
    println!("instructions_per_tick: {}", total.div_ceil(ticks));
    Ok(())
}
