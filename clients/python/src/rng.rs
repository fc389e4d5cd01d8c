//! `reprise.Rng`: the core's PRNG (PCG32 with Box–Muller Gaussians), so that a seed gives the same
//! numbers in Python as in Rust.

use crate::arrays::{Count, to_numpy};
use numpy::PyArrayDyn;
use pyo3::prelude::*;

/// The core's deterministic random number generator: PCG32 and Box–Muller Gaussians, computed with
/// libm, the same stream bit for bit as ``reprise_core::Rng`` in Rust.
///
/// ``Rng(seed)`` is ``Rng::from_seed(seed)``; ``Rng(seed, stream)`` is ``Rng::with_stream(seed,
/// stream)`` (the learner draws iteration ``i`` from stream ``(seed, i)``).
#[pyclass(module = "reprise")]
#[derive(Debug, Clone)]
pub struct Rng {
    pub(crate) inner: reprise_core::Rng,
}

#[pymethods]
impl Rng {
    #[new]
    #[pyo3(signature = (seed, stream = None))]
    fn new(seed: Count, stream: Option<Count>) -> PyResult<Self> {
        let seed = seed.seed("seed")?;
        let inner = match stream {
            Some(s) => reprise_core::Rng::with_stream(seed, s.seed("stream")?),
            None => reprise_core::Rng::from_seed(seed),
        };
        Ok(Self { inner })
    }

    /// The next raw 32-bit output.
    fn next_u32(&mut self) -> u32 {
        self.inner.next_u32()
    }

    /// ``n`` uniform variates in (0, 1], shape ``(n,)``.
    fn uniform<'py>(&mut self, py: Python<'py>, n: Count) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = n.at_least("n", 0)?;
        let v = (0..n).map(|_| self.inner.uniform()).collect();
        to_numpy(py, v, &[n])
    }

    /// ``n`` standard normal variates, shape ``(n,)``.
    fn normal<'py>(&mut self, py: Python<'py>, n: Count) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = n.at_least("n", 0)?;
        let v = (0..n).map(|_| self.inner.gaussian()).collect();
        to_numpy(py, v, &[n])
    }

    fn __repr__(&self) -> String {
        "reprise.Rng(...)".to_string()
    }
}
