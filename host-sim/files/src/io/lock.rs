//! An exclusive lock on an output folder, so that two `reprise` processes never write into the same
//! folder: the second one fails at once, naming the holder.
//!
//! The lock is the operating system's advisory lock (`flock` on Unix, through
//! [`std::fs::File::try_lock`]) on the **folder itself**, opened read-only: no lock file is needed to
//! hold it, the kernel releases it when the process ends (also after `kill -9`), and a folder whose
//! lock was refused is left exactly as it was. While the lock is held, the holder's description
//! (process id, command, start time) is in [`HOLDER_FILE`] inside the folder, for the message of the
//! process that is refused; it is removed when the lock is released. A stale holder file (left by a
//! killed process) is only read when the lock is held by someone, and overwritten by the next holder.
//! Once the lock is taken, the temporary files that a killed process's atomic writes left in the
//! folder are removed ([`crate::io::atomic::remove_stale_temporaries`]).
//!
//! ```no_run
//! # fn main() -> anyhow::Result<()> {
//! let _lock = reprise_files::io::lock::OutputLock::acquire(std::path::Path::new("out"), "reprise learn")?;
//! // ... write into out/ ...
//! # Ok(()) }
//! ```

use anyhow::{Context, Result, bail};
use std::fs::{File, TryLockError};
use std::path::{Path, PathBuf};

/// The file that names the holder of a folder's lock while it is held.
pub const HOLDER_FILE: &str = ".reprise-lock";

/// An exclusive lock on a folder, held until dropped.
#[derive(Debug)]
pub struct OutputLock {
    dir: PathBuf,
    // Holds the lock: the kernel releases it when this handle is closed.
    _handle: File,
}

impl OutputLock {
    /// Lock the existing folder `dir` for `what` (e.g. `"reprise learn"`), or fail at once.
    ///
    /// # Errors
    /// When the folder cannot be opened, or another process (or another lock of this one) holds it:
    /// the message names the folder and the holder as it described itself.
    pub fn acquire(dir: &Path, what: &str) -> Result<Self> {
        let handle = File::open(dir)
            .with_context(|| format!("cannot open output folder {} to lock it", dir.display()))?;
        match handle.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => bail!(
                "output folder {} is in use by another reprise process ({}); wait for it to \
                 finish or choose another folder",
                dir.display(),
                holder(dir)
            ),
            Err(TryLockError::Error(e)) => {
                return Err(e)
                    .with_context(|| format!("cannot lock output folder {}", dir.display()));
            }
        }
        let description = format!(
            "pid {}: {what}, since {} s after the Unix epoch\n",
            std::process::id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs())
        );
        crate::io::atomic::write(&dir.join(HOLDER_FILE), description.as_bytes())?;
        // the lock is ours: no write of another reprise process is under way in the folder
        crate::io::atomic::remove_stale_temporaries(dir)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            _handle: handle,
        })
    }

    /// Create the folder `dir` if it is missing, then [`OutputLock::acquire`] it (what `reprise
    /// sweep` calls in one line).
    ///
    /// # Errors
    /// As [`OutputLock::acquire`], and when the folder cannot be created.
    pub fn create(dir: &Path, what: &str) -> Result<Self> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create output folder {}", dir.display()))?;
        Self::acquire(dir, what)
    }

    /// The locked folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        // Best effort: the lock itself goes with the handle whatever happens here.
        let _ = std::fs::remove_file(self.dir.join(HOLDER_FILE));
    }
}

/// How long a refused process waits for the holder's description: the holder writes it right after
/// taking the lock, but a loaded machine can keep it from running for a while in between. The wait
/// happens only in that window (a described holder is read at once).
const HOLDER_WAIT_STEPS: u32 = 200;

/// How the holder of `dir`'s lock described itself (it may not have written it yet: up to
/// [`HOLDER_WAIT_STEPS`] x 10 ms are given to it).
fn holder(dir: &Path) -> String {
    for _ in 0..HOLDER_WAIT_STEPS {
        if let Ok(text) = crate::io::read_capped(&dir.join(HOLDER_FILE), 4096, "lock holder") {
            let text = text.trim();
            if !text.is_empty() {
                return format!("held by {text}");
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    "the holder has not described itself".into()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_fails_naming_the_holder_and_the_folder_is_left_as_it_was() {
        let dir = tempfile::tempdir().unwrap();
        let first = OutputLock::acquire(dir.path(), "reprise test").unwrap();
        let err = format!(
            "{:#}",
            OutputLock::acquire(dir.path(), "reprise other").unwrap_err()
        );
        assert!(err.contains("in use by another reprise process"), "{err}");
        assert!(
            err.contains(&format!("pid {}: reprise test", std::process::id())),
            "{err}"
        );
        drop(first);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        // released: it can be taken again
        let again = OutputLock::acquire(dir.path(), "reprise again").unwrap();
        assert_eq!(again.dir(), dir.path());
    }

    #[test]
    fn a_missing_folder_is_named() {
        let err = OutputLock::acquire(Path::new("/nonexistent-reprise-lock"), "x").unwrap_err();
        assert!(format!("{err:#}").contains("/nonexistent-reprise-lock"));
    }
}
