//! The subcommands of the `reprise` program, one module each: arguments (clap), the calls into the
//! layers below, and what is printed.
//!
//! **May use:** everything of the crate — [`crate::eval`], [`crate::learn`], [`crate::sim`],
//! [`crate::io`], [`crate::plot`] and the shapes. Nothing uses `cmd` but the binary (`main.rs`).

/// `println!` that returns an error (`std::io::Error` of kind `BrokenPipe` when the reader has
/// gone, as `reprise … | head` does) instead of panicking: `main` then exits quietly with 141, as a
/// program the shell's `SIGPIPE` ends, and every output written so far stays as it was.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*)
    }};
}

/// Whether `e` is standard output's reader having gone (the error the `say!` macro returns then).
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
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
pub mod sweep;
