//! Files: what Reprise reads and writes, apart from the checkpoints' contents.
//!
//! - [`atomic`]: atomic file output (temp file, fsync, rename), used for every output file.
//! - [`base64`]: f64 arrays as base64 of their little-endian bytes (the serve protocol's compact
//!   encoding).
//! - [`skill_file`]: the skill file, a learned or library skill as validated, checksummed JSON.
//! - [`skill_shapes`]: the same format for skills of any shape (typed `J`, `B`, `P`, or known only at
//!   run time).
//!
//! Demonstration files (recorded demonstrations of a user's robot) belong here too.
//!
//! **May use:** `reprise_core` and the crate's shapes (`crate::JOINTS`, `crate::HostSkill`, …);
//! nothing else of this crate. Every other folder may use `io`.

pub mod atomic;
pub mod base64;
pub mod skill_file;
pub mod skill_shapes;
