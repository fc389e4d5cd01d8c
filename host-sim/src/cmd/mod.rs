//! The subcommands of the `reprise` program, one module each: arguments (clap), the calls into the
//! layers below, and what is printed.
//!
//! **May use:** everything of the crate — [`crate::eval`], [`crate::learn`], [`crate::sim`],
//! [`crate::io`], [`crate::plot`] and the shapes. Nothing uses `cmd` but the binary (`main.rs`).

/// `println!` that returns an error instead of panicking: [`StdoutClosed`] when the reader has gone
/// (as `reprise … | head` does), on which `main` exits quietly with 141, as a program the shell's
/// `SIGPIPE` ends; every output written so far stays as it was.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*).map_err(|e| {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                anyhow::Error::new($crate::cmd::StdoutClosed(e))
            } else {
                anyhow::Error::new(e).context("cannot write to standard output")
            }
        })
    }};
}

/// Standard output's reader has gone while a command printed its report (only the `say!` macro
/// gives it: a broken pipe elsewhere, such as `reprise serve`'s client going away mid-reply, stays
/// an error with its message).
#[derive(Debug, thiserror::Error)]
#[error("standard output was closed: {0}")]
pub struct StdoutClosed(pub std::io::Error);

/// Whether `e` is [`StdoutClosed`].
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| c.is::<StdoutClosed>())
}

pub mod bench;
pub mod demo;
pub mod export;
pub mod figures;
pub mod learn;
pub mod library;
pub mod lifelong;
pub mod replay;
pub mod serve;
pub mod skill;
pub mod skill_robot;
pub mod sweep;
