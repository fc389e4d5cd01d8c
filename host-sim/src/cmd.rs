//! The subcommands of the `reprise` program, one module each.

pub mod bench;
pub mod demo;
pub mod export;
pub mod figures;
pub mod learn;
pub mod replay;
pub mod sweep;
