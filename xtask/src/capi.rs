//! `cargo xtask capi`: the C interface of the core (`core/capi`): writes its header
//! `core/capi/include/reprise.h` with cbindgen and builds the static library for the host and for
//! `thumbv7em-none-eabihf`. `cargo xtask ci` runs [`check_header`]: it fails when the committed
//! header differs from the one the source gives.

use crate::{THUMB, cargo, root, run, target_dir};
use anyhow::{Context, Result, ensure};
use std::path::{Path, PathBuf};

/// The C crate's folder.
pub fn capi_dir() -> PathBuf {
    root().join("core").join("capi")
}

/// The committed header.
pub fn header_path() -> PathBuf {
    capi_dir().join("include").join("reprise.h")
}

/// The header as cbindgen writes it from the crate's source and `cbindgen.toml`.
///
/// # Errors
/// When cbindgen cannot read the crate or its configuration.
pub fn generate_header() -> Result<Vec<u8>> {
    let dir = capi_dir();
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml"))
        .map_err(|e| anyhow::anyhow!("{e}"))
        .context("reading core/capi/cbindgen.toml")?;
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src").join("lib.rs"))
        .generate()
        .context("cbindgen could not generate the header of core/capi")?;
    let mut out = Vec::new();
    bindings.write(&mut out);
    Ok(out)
}

/// Fail when the committed header is not the one [`generate_header`] gives.
///
/// # Errors
/// A stale or missing header, naming the command that writes it.
pub fn check_header() -> Result<()> {
    let fresh = generate_header()?;
    let path = header_path();
    let committed = std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?;
    ensure!(
        committed == fresh,
        "{} is stale: it differs from what core/capi/src/lib.rs gives; run `cargo xtask capi` \
         and commit the header",
        path.display()
    );
    eprintln!("xtask: {} is up to date", path.display());
    Ok(())
}

/// Build the static library with cargo's `profile` (`release`, or `firmware`: optimised for
/// size), for `target` (the host when `None`), holding the shapes `shapes` (`REPRISE_SHAPES`,
/// e.g. `3x6,7x8`; every shape when `None`). Returns the path of `libreprise_capi.a`.
///
/// # Errors
/// When cargo fails.
pub fn build_library(profile: &str, target: Option<&str>, shapes: Option<&str>) -> Result<PathBuf> {
    let dir = target_dir()
        .join("capi")
        .join(shapes.map_or("all".to_string(), |s| s.replace(',', "-")));
    let mut cmd = cargo();
    cmd.current_dir(capi_dir())
        .args(["build", "--profile", profile, "--target-dir"])
        .arg(&dir)
        .env_remove("RUSTFLAGS")
        .env("REPRISE_SHAPES", shapes.unwrap_or(""));
    if let Some(t) = target {
        cmd.args(["--target", t]);
    }
    run(&mut cmd)?;
    let lib = match target {
        Some(t) => dir.join(t).join(profile),
        None => dir.join(profile),
    }
    .join("libreprise_capi.a");
    ensure!(lib.is_file(), "cargo built no {}", lib.display());
    Ok(lib)
}

/// Write the header, then build the library for the host and for the Cortex-M4F.
///
/// # Errors
/// As [`generate_header`] and [`build_library`].
pub fn capi() -> Result<()> {
    let fresh = generate_header()?;
    let path = header_path();
    write_if_changed(&path, &fresh)?;
    crate::ensure_thumb_target()?;
    for target in [None, Some(THUMB)] {
        let lib = build_library("release", target, None)?;
        eprintln!("xtask: built {}", lib.display());
    }
    Ok(())
}

fn write_if_changed(path: &Path, bytes: &[u8]) -> Result<()> {
    if std::fs::read(path).ok().as_deref() == Some(bytes) {
        eprintln!("xtask: {} is up to date", path.display());
        return Ok(());
    }
    std::fs::write(path, bytes).with_context(|| format!("writing {}", path.display()))?;
    eprintln!("xtask: wrote {}", path.display());
    Ok(())
}
