//! The transport: JSON lines over a byte stream, bounded line length, and how vectors travel
//! ([`Encoding`]: JSON numbers or base64).
//!
//! **May use:** [`super::message`], [`super::parse`], [`reprise_files::io::base64`].

use super::MAX_LINE_BYTES;
use super::message::Encoding;
use super::message::{DescriptorCheck, ServerMsg};
use anyhow::{Context, Result, anyhow};
use std::io::{BufRead, Write};

/// The server's side of the byte stream: where messages come from and go to, the log, and the
/// encoding of vectors.
pub struct Wire<'a> {
    /// The client's messages, one per line.
    pub input: &'a mut dyn BufRead,
    /// The server's messages, one per line (flushed after each).
    pub output: &'a mut dyn Write,
    /// What the server does, for a human (stderr).
    pub log: &'a mut dyn FnMut(&str),
    /// How `ask` carries its vectors.
    pub encoding: Encoding,
    /// What a final tell's descriptor must satisfy beyond its number of points (the scene's
    /// table, for a skill of the pusher), checked before the tell is accepted; `None`: nothing.
    pub check_descriptor: Option<DescriptorCheck<'a>>,
}

impl Wire<'_> {
    /// One line of input: `Ok(None)` at the end, `Err` for a line that cannot be a message (too
    /// long, not UTF-8), which is skipped.
    pub(super) fn read_line(&mut self, buf: &mut Vec<u8>) -> Result<Option<Result<String>>> {
        buf.clear();
        let n = std::io::Read::take(&mut *self.input, MAX_LINE_BYTES as u64 + 1)
            .read_until(b'\n', buf)
            .context("cannot read the client's input")?;
        if n == 0 {
            return Ok(None);
        }
        if buf.last() != Some(&b'\n') && buf.len() > MAX_LINE_BYTES {
            // skip the rest of the line
            let mut rest = Vec::new();
            self.input
                .read_until(b'\n', &mut rest)
                .context("cannot read the client's input")?;
            return Ok(Some(Err(anyhow!(
                "the line is longer than {MAX_LINE_BYTES} bytes"
            ))));
        }
        Ok(Some(
            String::from_utf8(std::mem::take(buf)).map_err(|_| anyhow!("the line is not UTF-8")),
        ))
    }

    pub(super) fn send(&mut self, msg: &ServerMsg<'_>) -> Result<()> {
        serde_json::to_writer(&mut *self.output, msg).context("cannot write to the client")?;
        self.output
            .write_all(b"\n")
            .and_then(|()| self.output.flush())
            .context("cannot write to the client")
    }

    pub(super) fn log(&mut self, line: &str) {
        (self.log)(line);
    }
}
