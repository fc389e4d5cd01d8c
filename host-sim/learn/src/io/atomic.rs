//! Atomic file output: write to a temporary file in the destination's folder, flush it to disk, then
//! rename it over the destination. A reader (or a resumed run after `kill -9`) sees either the old
//! file or the complete new one, never a half-written file.
//!
//! Only a regular file is ever replaced: an existing destination that is anything else (a device
//! such as `/dev/null`, a named pipe, a socket, a folder, a symbolic link) is refused before anything
//! is written, since the rename would put a regular file in its place.

use anyhow::{Context, Result};
use std::io::Write;
use std::path::Path;

/// How the temporary file of an atomic write is named: `.reprise-` + random characters + `.tmp`,
/// in the destination's folder.
pub const TEMP_PREFIX: &str = ".reprise-";
/// See [`TEMP_PREFIX`].
pub const TEMP_SUFFIX: &str = ".tmp";

/// Write `bytes` to `path` atomically (temp file + fsync + rename).
///
/// # Errors
/// When the folder does not exist or is not writable, or `path` exists and is not a regular file,
/// naming the path.
pub fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    write_with(path, bytes, false)
}

/// Write `bytes` to the new file `path` atomically, refusing to replace an existing file.
///
/// # Errors
/// As [`write()`], and when `path` exists.
pub fn write_new(path: &Path, bytes: &[u8]) -> Result<()> {
    write_with(path, bytes, true)
}

fn write_with(path: &Path, bytes: &[u8], new: bool) -> Result<()> {
    refuse_non_regular(path)?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(TEMP_PREFIX)
        .suffix(TEMP_SUFFIX)
        .tempfile_in(dir)
        .with_context(|| format!("cannot create a temporary file in {}", dir.display()))?;
    // tempfile creates 0600 files; outputs are ordinary files.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))
            .with_context(|| format!("cannot set permissions of {}", path.display()))?;
    }
    tmp.write_all(bytes)
        .with_context(|| format!("cannot write {}", path.display()))?;
    tmp.as_file()
        .sync_all()
        .with_context(|| format!("cannot flush {}", path.display()))?;
    if new {
        tmp.persist_noclobber(path).with_context(|| {
            format!("cannot create {} (does it exist already?)", path.display())
        })?;
    } else {
        tmp.persist(path).with_context(|| {
            format!("cannot move the new file into place at {}", path.display())
        })?;
    }
    Ok(())
}

/// Whether `name` is the name of an atomic write's temporary file.
pub fn is_temporary(name: &str) -> bool {
    name.len() > TEMP_PREFIX.len() + TEMP_SUFFIX.len()
        && name.starts_with(TEMP_PREFIX)
        && name.ends_with(TEMP_SUFFIX)
}

/// Remove the temporary files that interrupted atomic writes left in `dir` and in the folders
/// below it, two levels deep (a sweep's `cells/ID/`): regular files named as [`write()`] names
/// them, nothing else; symbolic links are not followed. Call it only while holding the folder's
/// lock (the output lock calls it once it holds the folder), so that no running write's file is
/// removed. Returns how many were removed.
///
/// # Errors
/// When a folder cannot be listed or a temporary file cannot be removed, naming it.
pub fn remove_stale_temporaries(dir: &Path) -> Result<usize> {
    fn walk(dir: &Path, depth: usize) -> Result<usize> {
        let entries = std::fs::read_dir(dir)
            .with_context(|| format!("cannot list folder {}", dir.display()))?;
        let mut removed = 0;
        for entry in entries {
            let entry = entry.with_context(|| format!("cannot list folder {}", dir.display()))?;
            let Ok(kind) = entry.file_type() else {
                continue;
            };
            let name = entry.file_name();
            if kind.is_file() && name.to_str().is_some_and(is_temporary) {
                std::fs::remove_file(entry.path()).with_context(|| {
                    format!(
                        "cannot remove the stale temporary file {}",
                        entry.path().display()
                    )
                })?;
                removed += 1;
            } else if kind.is_dir() && depth > 0 {
                removed += walk(&entry.path(), depth - 1)?;
            }
        }
        Ok(removed)
    }
    walk(dir, 2)
}

/// What a file type is, in words, for messages ("a symbolic link", "a named pipe (FIFO)", …).
pub fn kind_of(t: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a named pipe (FIFO)";
        }
        if t.is_socket() {
            return "a socket";
        }
        if t.is_block_device() || t.is_char_device() {
            return "a device";
        }
    }
    if t.is_symlink() {
        "a symbolic link"
    } else if t.is_dir() {
        "a folder"
    } else if t.is_file() {
        "a regular file"
    } else {
        "not a regular file"
    }
}

/// Refuse an existing `path` that is not a regular file (the link itself is looked at, not what it
/// points to); an absent `path` is fine.
fn refuse_non_regular(path: &Path) -> Result<()> {
    match std::fs::symlink_metadata(path) {
        Ok(meta) if !meta.file_type().is_file() => anyhow::bail!(
            "{} is {}, not a regular file: refusing to replace it with an output file",
            path.display(),
            kind_of(meta.file_type())
        ),
        Ok(_) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(e).with_context(|| format!("cannot inspect {}", path.display())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_and_replaces() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.txt");
        write(&p, b"one").unwrap();
        write(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        // no temporary file left behind
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn write_new_never_replaces() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.txt");
        write_new(&p, b"one").unwrap();
        assert!(write_new(&p, b"two").is_err());
        assert_eq!(std::fs::read(&p).unwrap(), b"one");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn only_a_regular_file_is_replaced() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("target");
        std::fs::write(&target, b"keep").unwrap();
        let link = dir.path().join("link");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        let err = format!("{:#}", write(&link, b"x").unwrap_err());
        assert!(
            err.contains("is a symbolic link, not a regular file"),
            "{err}"
        );
        let sub = dir.path().join("sub");
        std::fs::create_dir(&sub).unwrap();
        let err = format!("{:#}", write_new(&sub, b"x").unwrap_err());
        assert!(err.contains("is a folder, not a regular file"), "{err}");
        assert_eq!(std::fs::read(&target).unwrap(), b"keep");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3);
    }

    #[test]
    fn only_our_stale_temporaries_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        let cell = dir.path().join("cells").join("a");
        std::fs::create_dir_all(&cell).unwrap();
        for p in [
            dir.path().join(".reprise-abc123.tmp"),
            cell.join(".reprise-XYZ.tmp"),
        ] {
            std::fs::write(p, b"partial").unwrap();
        }
        let kept = [
            dir.path().join(".reprise-lock"),
            dir.path().join("x.tmp"),
            dir.path().join(".reprise-.tmp"),
            cell.join("result.json"),
        ];
        for p in &kept {
            std::fs::write(p, b"keep").unwrap();
        }
        // a folder and a link with our naming stay
        std::fs::create_dir(dir.path().join(".reprise-d.tmp")).unwrap();
        std::os::unix::fs::symlink(&kept[0], dir.path().join(".reprise-l.tmp")).unwrap();
        assert_eq!(remove_stale_temporaries(dir.path()).unwrap(), 2);
        assert!(kept.iter().all(|p| p.exists()));
        assert!(dir.path().join(".reprise-d.tmp").is_dir());
        assert!(dir.path().join(".reprise-l.tmp").is_symlink());
        assert!(!cell.join(".reprise-XYZ.tmp").exists());
    }

    #[test]
    fn missing_folder_is_an_error_naming_it() {
        let err = write(Path::new("/nonexistent-dir-reprise/x"), b"x").unwrap_err();
        assert!(format!("{err:#}").contains("/nonexistent-dir-reprise"));
    }
}
