//! Puts `memory.x` on the linker's search path, copies the skill blob that the firmware embeds into
//! `OUT_DIR/skill.bin` and writes `OUT_DIR/tick_work.rs` (the watchdog test's injected work).
//!
//! The blob is `skill.bin` beside this file, or the file named by the environment variable
//! `REPRISE_BLOB` at build time (`cargo xtask qemu` uses it for the corrupted and implausible blobs).
//! `REPRISE_TICK_WORK=<cycles>` makes every tick burn that many extra cycles (default 0; `cargo xtask
//! qemu` uses it to check that overrunning ticks trip the watchdog), or only the tick numbered
//! `REPRISE_TICK_WORK_AT=<n>` when that is set too (a single stall).

use std::path::PathBuf;
use std::{env, fs};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(env::var("OUT_DIR")?);
    let dir = PathBuf::from(env::var("CARGO_MANIFEST_DIR")?);
    fs::copy(dir.join("memory.x"), out.join("memory.x"))?;
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");

    let blob = match env::var_os("REPRISE_BLOB") {
        Some(p) => PathBuf::from(p),
        None => dir.join("skill.bin"),
    };
    fs::copy(&blob, out.join("skill.bin"))
        .map_err(|e| format!("cannot copy the skill blob {}: {e}", blob.display()))?;
    println!("cargo:rerun-if-env-changed=REPRISE_BLOB");

    let number = |var: &str| -> Result<String, String> {
        match env::var(var) {
            Ok(v) if !v.trim().is_empty() => {
                let n: u32 = v
                    .trim()
                    .parse()
                    .map_err(|e| format!("{var}={v:?} is not a count: {e}"))?;
                Ok(format!("Some({n})"))
            }
            _ => Ok("None".to_owned()),
        }
    };
    let (work, at) = (
        number("REPRISE_TICK_WORK")?,
        number("REPRISE_TICK_WORK_AT")?,
    );
    fs::write(
        out.join("tick_work.rs"),
        format!(
            "/// Busy cycles added to every tick (`REPRISE_TICK_WORK` at build time; none normally).\n\
             pub const INJECTED_TICK_WORK: Option<u32> = {work};\n\
             /// The one tick (counted from 1) that gets them, if not every tick\n\
             /// (`REPRISE_TICK_WORK_AT`).\n\
             pub const INJECTED_TICK_WORK_AT: Option<u32> = {at};\n"
        ),
    )?;
    println!("cargo:rerun-if-env-changed=REPRISE_TICK_WORK");
    println!("cargo:rerun-if-env-changed=REPRISE_TICK_WORK_AT");
    println!("cargo:rerun-if-changed={}", blob.display());
    Ok(())
}
