//! What the learner needs of files: atomic writes ([`atomic`]) and reading a file with a size cap
//! ([`read_capped`], [`read_capped_bytes`]). `reprise_sim::io` re-exports them for every other
//! output of the host.

pub mod atomic;

use anyhow::{Context, Result, ensure};
use std::io::Read;
use std::path::Path;

/// Read the file `path`, at most `cap` bytes of it (`what` names the kind of file in messages). It
/// must be a regular file (a device such as `/dev/zero` reports no length, and a named pipe blocks
/// on opening), refused past `cap` by its length before it is read, and again by what was read
/// (a file that grows while it is read).
///
/// # Errors
/// Unreadable, not a regular file, or too long, naming the file.
pub fn read_capped_bytes(path: &Path, cap: u64, what: &str) -> Result<Vec<u8>> {
    let meta = std::fs::metadata(path)
        .with_context(|| format!("cannot read {what} {}", path.display()))?;
    ensure!(
        meta.is_file(),
        "{what} {} is not a regular file",
        path.display()
    );
    ensure!(
        meta.len() <= cap,
        "{what} {} is {} bytes, more than the {cap} bytes this program reads",
        path.display(),
        meta.len()
    );
    let file = std::fs::File::open(path)
        .with_context(|| format!("cannot read {what} {}", path.display()))?;
    let mut bytes = Vec::new();
    file.take(cap + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("cannot read {what} {}", path.display()))?;
    ensure!(
        bytes.len() as u64 <= cap,
        "{what} {} grew past {cap} bytes while it was read",
        path.display()
    );
    Ok(bytes)
}

/// [`read_capped_bytes`] of a text file.
///
/// # Errors
/// As [`read_capped_bytes`], or not UTF-8, naming the file, and the row (line) and the column
/// (character on that line, from 1) of the first byte that is not.
pub fn read_capped(path: &Path, cap: u64, what: &str) -> Result<String> {
    String::from_utf8(read_capped_bytes(path, cap, what)?).map_err(|e| {
        let bytes = e.as_bytes();
        let at = e.utf8_error().valid_up_to();
        let before = String::from_utf8_lossy(&bytes[..at]);
        let row = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        anyhow::anyhow!(
            "cannot read {what} {} as UTF-8 text: row {row} column {column} (character {column} \
             of line {row}) holds the byte 0x{:02x}, which is not UTF-8",
            path.display(),
            bytes[at]
        )
    })
}
