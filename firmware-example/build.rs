//! Puts `memory.x` on the linker's search path and copies the skill blob that the firmware embeds
//! into `OUT_DIR/skill.bin`.
//!
//! The blob is `skill.bin` beside this file, or the file named by the environment variable
//! `REPRISE_BLOB` at build time (`cargo xtask qemu` uses it for the corrupted-blob run).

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
    println!("cargo:rerun-if-changed={}", blob.display());
    Ok(())
}
