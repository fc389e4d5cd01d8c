//! # reprise-core
//!
//! The algorithms of *Experience Reuse with Probabilistic Movement Primitives* (Stark, Peters,
//! Rueckert), in `no_std`, allocation-free, fixed-size form, so that the same code runs in host-side
//! learning and in a microcontroller's joint controller.
//!
//! | module | concept | paper |
//! |---|---|---|
//! | [`basis`] | normalised Gaussian basis over the phase | III.A |
//! | [`promp`] | ProMP evaluation, fitting, conditioning | III.A, eq. for `p(tau_t; theta)` |
//! | [`gaussian`] | sampling `N(mu, Sigma)` through Cholesky | III.B |
//! | [`rng`] | the deterministic PCG32 + Box–Muller stream | — |
//! | [`reps`] | episodic REPS: dual, weights, weighted ML update | III.B |
//! | [`cmaes`] | CMA-ES, the drop-in for REPS the paper names (Hansen's tutorial) | III.B |
//! | [`skill`] | skills and the fixed-capacity library | III |
//! | [`blob`] | the compact binary skill blob for flash (with [`crc32`]) | — |
//! | [`profile`] | the robot profile a controller checks blobs against | — |
//! | [`tick`] | the per-tick replay a joint controller runs (limited to the profile), and its digest | — |
//! | [`subtick`] | setpoints for an inner loop at a multiple of the tick, within the profile | — |
//! | [`transfer`] | k-NN selection and the initial search distributions | III.C |
//!
//! Shapes are const generics: `J` joints, `B` basis functions per joint, `D = J B` weights (checked at
//! compile time), `P` descriptor points, `N` library slots. Values live at runtime. The scalar is any
//! [`Real`] (`f32` on the target, `f64` for learning); transcendental functions always come from libm
//! and no fused multiply-add is used, so host and target agree bit for bit.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// Index loops mirror the equations (w[j B + b], Sigma[(i, j)]) and read better than iterator chains.
#![allow(clippy::needless_range_loop)]

// std is linked only for the unit tests and the opt-in `std` feature; the library itself never uses it.
#[cfg(any(test, feature = "std"))]
extern crate std;

pub mod basis;
pub mod blob;
pub mod cmaes;
pub mod crc32;
pub mod gaussian;
pub mod linalg;
pub mod profile;
pub mod promp;
pub mod real;
pub mod reps;
pub mod rng;
pub mod skill;
pub mod subtick;
pub mod tick;
pub mod transfer;

#[cfg(test)]
mod testing;

pub use basis::{Basis, BasisError};
pub use blob::{BlobError, SkillBlob};
pub use cmaes::{CmaError, CmaEs, CmaParams};
pub use gaussian::{MvNormal, NotPositiveDefinite};
pub use profile::{PLANAR_PUSHER, PLANAR_PUSHER_F32, ProfileError, RobotProfile};
pub use promp::{CovarianceEstimator, JointState, ProMp, PrompError};
pub use real::Real;
pub use reps::{RepsError, RepsUpdate};
pub use rng::Rng;
pub use skill::{Library, LibraryError, Skill};
pub use subtick::{SubTickError, SubTicks};
pub use tick::{Fnv1a64, Replay, Setpoint, SetpointSink};
pub use transfer::{Combine, TransferError, TransferInit};
