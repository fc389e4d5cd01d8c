//! The subcommands of the `reprise` program, one module each: arguments (clap), the calls into the
//! layers below, and what is printed.
//!
//! **May use:** everything of the crate — [`crate::eval`], [`crate::learn`], [`crate::sim`],
//! [`crate::io`], [`crate::plot`] and the shapes. Nothing uses `cmd` but the binary (`main.rs`).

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
