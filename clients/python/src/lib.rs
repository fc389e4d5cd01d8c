//! # reprise (Python)
//!
//! Reprise in Python, in-process, on numpy arrays: ProMPs of any supported shape ([`promp`]), the
//! core's PRNG ([`rng`]) and the ask/tell REPS learner ([`learner`]). The numerics are the core's
//! (`reprise-core`) and the learner's (`reprise-learn`); this crate only checks arguments,
//! dispatches run-time shapes to the const generics and converts arrays. No Rapier.
//!
//! Every argument is checked before it reaches the core: a wrong shape, dtype or a non-finite
//! value is a `ValueError` naming the argument, its shape and the one expected ([`arrays`]).

#![allow(non_snake_case)] // T, Y, Ts, Ys: movement_primitives' argument names

mod arrays;
mod learner;
mod promp;
mod rng;
mod shaped;
mod transfer;

use pyo3::prelude::*;

/// Reprise: ProMPs of any shape, transfer from a library and the REPS learner by ask/tell.
#[pymodule]
fn reprise(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<promp::ProMP>()?;
    m.add_class::<rng::Rng>()?;
    m.add_class::<learner::Learner>()?;
    m.add_function(wrap_pyfunction!(transfer::knn, m)?)?;
    m.add_function(wrap_pyfunction!(transfer::partial_transfer, m)?)?;
    m.add_function(wrap_pyfunction!(transfer::full_transfer, m)?)?;
    m.add_function(wrap_pyfunction!(transfer::baseline_start, m)?)?;
    m.add("MAX_WEIGHTS", reprise_learn::dispatch::MAX_DIMENSION)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
