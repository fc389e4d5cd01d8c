//! # reprise-sim
//!
//! The host side of Reprise: simulation, datasets, rewards, learning and the `reprise` program.
