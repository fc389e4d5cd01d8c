//! Files: what Reprise reads and writes, apart from the checkpoints' contents.
//!
//! - [`atomic`]: atomic file output (temp file, fsync, rename), used for every output file; with
//!   [`read_capped`] it lives in `reprise_learn::io` (the checkpoint needs them) and is re-exported here.
//! - [`base64`]: f64 arrays as base64 of their little-endian bytes (the serve protocol's compact
//!   encoding).
//! - [`skill_file`]: the skill file, a learned or library skill as validated, checksummed JSON, with
//!   its dataset and provenance.
//! - [`skill_shapes`]: the same format for skills of any shape (typed `J`, `B`, `P`, or known only at
//!   run time).
//! - [`csv`]: demonstrations (`t, q1, …, qJ`) and object paths (`x, y` or `t, x, y`) as CSV,
//!   validated row by row and resampled to phase (`docs/formats.md`).
//! - [`library`]: a library folder of skill files: listing, adding atomically.
//! - [`blob`]: the firmware blob of a skill's mean, checked against the robot profile as the
//!   firmware checks it.
//! - [`lock`]: an exclusive lock on an output folder, naming its holder.
//! - [`fnv1a64`]: the one hash of the host's checksums, seeds and digests (the core's
//!   [`reprise_core::Fnv1a64`]).
//!
//! What a file must satisfy to be used by the pusher (its scene, table, basis) is `sim::plausible`'s:
//! `io` knows the robot profile of `reprise_core`, not the scene.
//!
//! **May use:** `reprise_core` and the crate's shapes (`crate::JOINTS`, `crate::HostSkill`, …);
//! nothing else of this crate. Every other folder may use `io`.

pub mod base64;
pub mod blob;
pub mod csv;
pub mod library;
pub mod lock;
pub mod skill_file;
pub mod skill_shapes;

pub use reprise_learn::io::{atomic, read_capped, read_capped_bytes};

use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// FNV-1a (64 bit) of `bytes`, with the core's [`reprise_core::Fnv1a64`]: the hash of every
/// checksum (`fnv1a64:` and 16 hex digits), of the sweep's and lifelong's seeds, and of the
/// rollout digests.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h = reprise_core::Fnv1a64::new();
    h.write(bytes);
    h.digest()
}

/// The first entry of the folder `dir` that `ours(name, its file type)` does not accept; `None`
/// when there is none, or when `dir` is absent or not a folder (whoever creates it says so).
///
/// # Errors
/// When the folder cannot be listed.
pub fn foreign_entry(
    dir: &Path,
    ours: impl Fn(&str, Option<std::fs::FileType>) -> bool,
) -> Result<Option<String>> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(None);
    };
    for entry in entries {
        let entry = entry.with_context(|| format!("cannot list folder {}", dir.display()))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if !ours(&name, entry.file_type().ok()) {
            return Ok(Some(name));
        }
    }
    Ok(None)
}

/// `v` for a message: as Rust prints it between 1e-5 and 1e16 in magnitude (and 0, infinities,
/// NaN), in exponent form outside (`1e308` rather than its 309 digits, `1e-12` rather than
/// `0.000000000001`).
pub fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-5..1e16).contains(&v.abs()) {
        v.to_string()
    } else {
        format!("{v:e}")
    }
}

/// Whether `a` and `b` are the same file (device and inode; links followed). `false` when either
/// does not exist.
pub fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
        _ => false,
    }
}

/// Refuse the output file `out` when it is the same file as one of `inputs` (`what` names the
/// output's option, e.g. `--out`): writing it would replace the input it is made from.
///
/// # Errors
/// Naming the output and the input.
pub fn refuse_output_is_input(what: &str, out: &Path, inputs: &[&Path]) -> Result<()> {
    if let Some(input) = inputs.iter().find(|i| same_file(out, i)) {
        anyhow::bail!(
            "{what} {} is the input {}: refusing to write an output over its own input",
            out.display(),
            input.display()
        );
    }
    Ok(())
}

/// Refuse the output folder `dir` when a file the run writes into it (`written`, names in `dir`)
/// is one of `inputs` (`what` names the folder's option, e.g. `--out`).
///
/// # Errors
/// Naming the folder, the file and the input.
pub fn refuse_input_in_output_folder(
    what: &str,
    dir: &Path,
    written: &[&str],
    inputs: &[&Path],
) -> Result<()> {
    for name in written {
        let out = dir.join(name);
        if let Some(input) = inputs.iter().find(|i| same_file(&out, i)) {
            anyhow::bail!(
                "{what} {} would overwrite its own input {} (as {name}): give another output \
                 folder, or keep the input elsewhere",
                dir.display(),
                input.display()
            );
        }
    }
    Ok(())
}

/// What a command creates, undone when it fails: the folders it made and the files it wrote that
/// did not exist before it. Dropped without [`Created::keep`] (the command returned an error), it
/// removes those files, then those folders if they are empty; what existed before is never
/// touched. Declare it before the folder's lock, so that the lock (and its holder file) goes
/// first.
#[derive(Debug, Default)]
pub struct Created {
    dirs: Vec<PathBuf>,
    files: Vec<PathBuf>,
    kept: bool,
}

impl Created {
    /// Create the folder `dir` and its missing parents, remembering the ones made here.
    ///
    /// # Errors
    /// When a folder cannot be created, naming it.
    pub fn dir_all(dir: &Path) -> Result<Self> {
        let mut created = Self::default();
        created.mkdirs(dir)?;
        Ok(created)
    }

    /// Create the folder `dir` and its missing parents, remembering the ones made here.
    ///
    /// # Errors
    /// When a folder cannot be created, naming it.
    pub fn mkdirs(&mut self, dir: &Path) -> Result<()> {
        let mut missing = Vec::new();
        let mut at = Some(dir);
        while let Some(d) = at.filter(|d| !d.as_os_str().is_empty()) {
            if std::fs::symlink_metadata(d).is_ok() {
                break;
            }
            missing.push(d.to_path_buf());
            at = d.parent();
        }
        for d in missing.into_iter().rev() {
            match std::fs::create_dir(&d) {
                Ok(()) => self.dirs.push(d),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                Err(e) => {
                    return Err(e)
                        .with_context(|| format!("cannot create output folder {}", d.display()));
                }
            }
        }
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create output folder {}", dir.display()))
    }

    /// Before writing `path`: remember it when it does not exist yet (a file that exists is
    /// replaced by the write and stays when the command fails).
    pub fn file(&mut self, path: &Path) {
        if std::fs::symlink_metadata(path).is_err() {
            self.files.push(path.to_path_buf());
        }
    }

    /// The command succeeded: keep everything.
    pub fn keep(mut self) {
        self.kept = true;
    }
}

impl Drop for Created {
    fn drop(&mut self) {
        if self.kept {
            return;
        }
        // best effort: the command's own error is what is reported
        for f in self.files.iter().rev() {
            let _ = std::fs::remove_file(f);
        }
        for d in self.dirs.iter().rev() {
            let _ = std::fs::remove_dir(d);
        }
    }
}
