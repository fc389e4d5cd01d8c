//! `reprise.ProMP`: a ProMP of any supported shape, named and shaped as movement_primitives'
//! `ProMP` where the operation is the same.

use crate::arrays::{Count, Dim, Values, finite, floats, to_numpy, value_error};
use crate::rng::Rng;
use crate::shaped::{Shaped, new_shape};
use numpy::PyArrayDyn;

/// Two arrays of the same shape.
type Pair<'py> = (Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyArrayDyn<f64>>);
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use reprise_core::CovarianceEstimator;
use reprise_core::promp::{DEFAULT_FLOOR, DEFAULT_RIDGE};
use reprise_robot::{MAX_BASIS, MAX_JOINTS};

/// A probabilistic movement primitive over ``n_dims`` joints with ``n_weights_per_dim`` normalised
/// Gaussian basis functions per joint: a Gaussian ``N(weight_mean, weight_cov)`` over the
/// ``n_weights = n_dims * n_weights_per_dim`` weights, joint-major (weight ``j * n_weights_per_dim
/// + b`` weights basis ``b`` of joint ``j``).
///
/// Times ``T`` are seconds from the start; the phase is ``T / duration``, clamped to [0, 1].
/// (movement_primitives divides by ``max(T)`` instead: the two agree when ``T`` ends at
/// ``duration``.) Velocities are per second. Shapes: 1 to 8 joints, 4 to 16 weights per joint.
///
/// Parameters
/// ----------
/// n_dims : int
///     Joints, 1 to 8.
/// n_weights_per_dim : int, default 10
///     Basis functions per joint, 4 to 16.
/// width : float, optional
///     Basis width (a standard deviation, phase units); default the centre spacing
///     ``1 / (n_weights_per_dim - 1)``. movement_primitives' basis is ``width = sqrt(-1 / (8
///     n_weights_per_dim**2 ln 0.7))``.
/// duration : float, default 1.0
///     Movement duration (s).
/// obs_var : float, default 0.0
///     Observation variance ``sigma_y^2`` added to the position variance.
#[pyclass(module = "reprise")]
pub struct ProMP {
    inner: Box<dyn Shaped>,
}

fn shape_error(joints: usize, basis: usize) -> PyErr {
    value_error(format!(
        "n_dims = {joints}, n_weights_per_dim = {basis}: the supported shapes are 1 to {MAX_JOINTS} \
         dims of 4 to {MAX_BASIS} weights each"
    ))
}

impl ProMP {
    /// The shaped ProMP.
    pub(crate) fn shaped(&self) -> &dyn Shaped {
        self.inner.as_ref()
    }

    /// Joints.
    pub(crate) fn joints(&self) -> usize {
        self.inner.joints()
    }

    /// Basis functions per joint.
    pub(crate) fn basis_len(&self) -> usize {
        self.inner.basis_len()
    }

    fn dims(&self) -> usize {
        self.inner.joints()
    }

    fn n_weights(&self) -> usize {
        self.inner.joints() * self.inner.basis_len()
    }

    fn phases(&self, t: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
        let t = floats(t, name, &[Dim::Any("n_steps")], Values::Finite)?;
        let d = self.inner.duration();
        Ok(t.data.iter().map(|x| x / d).collect())
    }

    fn weights_arg(&self, w: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
        Ok(floats(
            w,
            name,
            &[Dim::Is("n_weights", self.n_weights())],
            Values::Finite,
        )?
        .data)
    }

    fn trajectory(&self, t: &Bound<'_, PyAny>, w: &[f64], velocity: bool) -> PyResult<Vec<f64>> {
        let zs = self.phases(t, "T")?;
        let (mut pos, mut vel) = (Vec::new(), Vec::new());
        for z in zs {
            self.inner.eval(w, z, &mut pos, &mut vel);
        }
        Ok(if velocity { vel } else { pos })
    }

    fn demos(
        &self,
        ts: Option<&Bound<'_, PyAny>>,
        ys: &Bound<'_, PyAny>,
    ) -> PyResult<Vec<Vec<f64>>> {
        let j = self.dims();
        let mut demos = Vec::new();
        for (i, y) in ys.try_iter()?.enumerate() {
            let y = y?;
            let name = format!("Ys[{i}]");
            let y = floats(
                &y,
                &name,
                &[Dim::Any("n_steps"), Dim::Is("n_dims", j)],
                Values::Finite,
            )?;
            let n = y.shape[0];
            if n < 2 {
                return Err(value_error(format!(
                    "{name} has shape ({n}, {j}); a demonstration needs at least 2 steps"
                )));
            }
            if let Some(ts) = ts {
                let t = ts.get_item(i).map_err(|_| {
                    value_error(format!("Ts has fewer demonstrations than Ys (no Ts[{i}])"))
                })?;
                let tname = format!("Ts[{i}]");
                let t = floats(&t, &tname, &[Dim::Is("n_steps", n)], Values::Finite)?;
                let (t0, t1) = (t.data[0], t.data[n - 1]);
                let step = (t1 - t0) / (n - 1) as f64;
                if step.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                    return Err(value_error(format!(
                        "{tname} does not increase ({t0} to {t1})"
                    )));
                }
                if let Some(k) = (0..n)
                    .find(|&k| ((t.data[k] - t0) - step * k as f64).abs() > 1e-9 * (t1 - t0).abs())
                {
                    return Err(value_error(format!(
                        "{tname}[{k}] = {} is not on even steps from {t0} to {t1}: the core fits a \
                         demonstration sampled at even steps over the whole movement; resample it",
                        t.data[k]
                    )));
                }
            }
            demos.push(y.data);
        }
        if demos.is_empty() {
            return Err(value_error("Ys holds no demonstrations"));
        }
        if let Some(ts) = ts
            && ts.len()? != demos.len()
        {
            return Err(value_error(format!(
                "Ts has {} demonstrations and Ys {}",
                ts.len()?,
                demos.len()
            )));
        }
        Ok(demos)
    }

    fn rng_of(random_state: &Bound<'_, PyAny>) -> PyResult<reprise_core::Rng> {
        if let Ok(r) = random_state.cast::<Rng>() {
            return Ok(r.borrow().inner.clone());
        }
        let seed: u64 = random_state.extract().map_err(|_| {
            value_error("random_state must be a reprise.Rng or a seed (an int from 0 to 2**64 - 1)")
        })?;
        Ok(reprise_core::Rng::from_seed(seed))
    }

    fn advance(random_state: &Bound<'_, PyAny>, rng: reprise_core::Rng) {
        if let Ok(r) = random_state.cast::<Rng>() {
            r.borrow_mut().inner = rng;
        }
    }
}

#[pymethods]
impl ProMP {
    #[new]
    #[pyo3(signature = (n_dims, n_weights_per_dim = Count::of(10), width = None, duration = 1.0, obs_var = 0.0))]
    fn new(
        n_dims: Count,
        n_weights_per_dim: Count,
        width: Option<f64>,
        duration: f64,
        obs_var: f64,
    ) -> PyResult<Self> {
        let n_dims = n_dims.at_least("n_dims", 0)?;
        let n_weights_per_dim = n_weights_per_dim.at_least("n_weights_per_dim", 0)?;
        if let Some(w) = width {
            finite(w, "width", true)?;
        }
        finite(duration, "duration", true)?;
        finite(obs_var, "obs_var", false)?;
        let made = reprise_robot::by_shape!(weights: n_dims, n_weights_per_dim, new_shape(width, duration, obs_var))
            .ok_or_else(|| shape_error(n_dims, n_weights_per_dim))?;
        Ok(Self {
            inner: made.map_err(value_error)?,
        })
    }

    /// Joints.
    #[getter]
    fn n_dims(&self) -> usize {
        self.dims()
    }

    /// Basis functions per joint.
    #[getter]
    fn n_weights_per_dim(&self) -> usize {
        self.inner.basis_len()
    }

    /// Weights, ``n_dims * n_weights_per_dim``.
    #[getter(n_weights)]
    fn get_n_weights(&self) -> usize {
        self.n_weights()
    }

    /// Basis width (phase units).
    #[getter]
    fn width(&self) -> f64 {
        self.inner.width()
    }

    /// Movement duration (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }

    /// Observation variance.
    #[getter]
    fn obs_var(&self) -> f64 {
        self.inner.obs_var()
    }

    /// Basis centres in phase, shape ``(n_weights_per_dim,)``.
    #[getter]
    fn centers<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        to_numpy(py, self.inner.centres(), &[self.inner.basis_len()])
    }

    /// Weight mean, shape ``(n_weights,)`` (a copy).
    #[getter]
    fn weight_mean<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        to_numpy(py, self.inner.mean(), &[self.n_weights()])
    }

    /// Weight covariance, shape ``(n_weights, n_weights)`` (a copy).
    #[getter]
    fn weight_cov<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let d = self.n_weights();
        to_numpy(py, self.inner.cov(), &[d, d])
    }

    /// The basis at times ``T`` (shape ``(n_steps,)``): ``(psi, dpsi)``, each of shape ``(n_steps,
    /// n_weights_per_dim)``; ``dpsi`` per second.
    #[pyo3(name = "basis")]
    fn basis_values<'py>(&self, py: Python<'py>, T: &Bound<'py, PyAny>) -> PyResult<Pair<'py>> {
        let zs = self.phases(T, "T")?;
        let (mut p, mut d) = (Vec::new(), Vec::new());
        for &z in &zs {
            let (a, b) = self.inner.psi(z);
            p.extend(a);
            d.extend(b);
        }
        let shape = [zs.len(), self.inner.basis_len()];
        Ok((to_numpy(py, p, &shape)?, to_numpy(py, d, &shape)?))
    }

    /// Set the weight distribution (``mean`` shape ``(n_weights,)``, ``cov`` shape ``(n_weights,
    /// n_weights)``, exactly symmetric positive definite); returns ``self``.
    fn from_weight_distribution<'py>(
        mut slf: PyRefMut<'py, Self>,
        mean: &Bound<'py, PyAny>,
        cov: &Bound<'py, PyAny>,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let d = slf.n_weights();
        let m = floats(mean, "mean", &[Dim::Is("n_weights", d)], Values::Finite)?;
        let c = floats(
            cov,
            "cov",
            &[Dim::Is("n_weights", d), Dim::Is("n_weights", d)],
            Values::Finite,
        )?;
        slf.inner = slf
            .inner
            .with_distribution(&m.data, &c.data)
            .map_err(|e| value_error(format!("cov: {e}")))?;
        Ok(slf)
    }

    /// Ridge-regression weights of one demonstration ``Y`` (shape ``(n_steps, n_dims)``) at times
    /// ``T`` (shape ``(n_steps,)``, even steps: the demonstration spans the movement), regulariser
    /// ``lmbda``. Returns shape ``(n_weights,)``.
    #[pyo3(signature = (T, Y, lmbda = DEFAULT_RIDGE))]
    fn weights<'py>(
        &self,
        py: Python<'py>,
        T: &Bound<'py, PyAny>,
        Y: &Bound<'py, PyAny>,
        lmbda: f64,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        finite(lmbda, "lmbda", false)?;
        let ts = pyo3::types::PyList::new(py, [T])?;
        let ys = pyo3::types::PyList::new(py, [Y])?;
        let demos = self.demos(Some(ts.as_any()), ys.as_any())?;
        let w = self.inner.fit_one(&demos[0], lmbda).map_err(value_error)?;
        to_numpy(py, w, &[self.n_weights()])
    }

    /// Fit the weight distribution to demonstrations ``Ys`` (a sequence of arrays of shape
    /// ``(n_steps_i, n_dims)``, e.g. one array ``(n_demos, n_steps, n_dims)``) at times ``Ts``
    /// (``(n_demos, n_steps)``, even steps, or ``None``): ridge regression per demonstration
    /// (``lmbda``), the sample mean of the weights, and the covariance by ``covariance``:
    ///
    /// - ``"maximum_likelihood"``: ``S / M + floor I``;
    /// - ``"inverse_wishart"``: the Normal-inverse-Wishart posterior mean ``(nu sigma0^2 I + S) /
    ///   (nu + M)`` with ``nu = prior_weight``, ``sigma0^2 = prior_variance``.
    ///
    /// (movement_primitives' ``imitate`` runs EM instead.) Returns ``self``.
    #[pyo3(signature = (Ts, Ys, lmbda = DEFAULT_RIDGE, covariance = "maximum_likelihood", floor = DEFAULT_FLOOR, prior_weight = 8.0, prior_variance = 0.01))]
    #[allow(clippy::too_many_arguments)]
    fn imitate<'py>(
        mut slf: PyRefMut<'py, Self>,
        Ts: Option<&Bound<'py, PyAny>>,
        Ys: &Bound<'py, PyAny>,
        lmbda: f64,
        covariance: &str,
        floor: f64,
        prior_weight: f64,
        prior_variance: f64,
    ) -> PyResult<PyRefMut<'py, Self>> {
        finite(lmbda, "lmbda", false)?;
        let estimator = match covariance {
            "maximum_likelihood" => CovarianceEstimator::MaximumLikelihood {
                floor: finite(floor, "floor", false)?,
            },
            "inverse_wishart" => CovarianceEstimator::InverseWishart {
                prior_weight: finite(prior_weight, "prior_weight", true)?,
                prior_variance: finite(prior_variance, "prior_variance", true)?,
            },
            other => {
                return Err(value_error(format!(
                    "covariance = {other:?}; expected \"maximum_likelihood\" or \"inverse_wishart\""
                )));
            }
        };
        let demos = slf.demos(Ts, Ys)?;
        slf.inner = slf
            .inner
            .fit(&demos, lmbda, &estimator)
            .map_err(|e| value_error(format!("imitate: {e}")))?;
        Ok(slf)
    }

    /// Positions of the weights ``weights`` (shape ``(n_weights,)``) at times ``T`` (shape
    /// ``(n_steps,)``): shape ``(n_steps, n_dims)``.
    fn trajectory_from_weights<'py>(
        &self,
        py: Python<'py>,
        T: &Bound<'py, PyAny>,
        weights: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let w = self.weights_arg(weights, "weights")?;
        let y = self.trajectory(T, &w, false)?;
        let n = y.len() / self.dims();
        to_numpy(py, y, &[n, self.dims()])
    }

    /// Mean positions at times ``T`` (shape ``(n_steps,)``): shape ``(n_steps, n_dims)``.
    fn mean_trajectory<'py>(
        &self,
        py: Python<'py>,
        T: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let y = self.trajectory(T, &self.inner.mean(), false)?;
        let n = y.len() / self.dims();
        to_numpy(py, y, &[n, self.dims()])
    }

    /// Mean velocities (per second) at times ``T``: shape ``(n_steps, n_dims)``.
    fn mean_velocities<'py>(
        &self,
        py: Python<'py>,
        T: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let y = self.trajectory(T, &self.inner.mean(), true)?;
        let n = y.len() / self.dims();
        to_numpy(py, y, &[n, self.dims()])
    }

    /// Position variance per joint at times ``T`` (``Phi^T Sigma Phi + obs_var``): shape
    /// ``(n_steps, n_dims)``.
    fn var_trajectory<'py>(
        &self,
        py: Python<'py>,
        T: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let zs = self.phases(T, "T")?;
        let mut out = Vec::with_capacity(zs.len() * self.dims());
        for &z in &zs {
            self.inner.var(z, false, &mut out);
        }
        to_numpy(py, out, &[zs.len(), self.dims()])
    }

    /// Velocity variance per joint at times ``T`` (``dPhi^T Sigma dPhi``, per second squared):
    /// shape ``(n_steps, n_dims)``.
    fn var_velocities<'py>(
        &self,
        py: Python<'py>,
        T: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let zs = self.phases(T, "T")?;
        let mut out = Vec::with_capacity(zs.len() * self.dims());
        for &z in &zs {
            self.inner.var(z, true, &mut out);
        }
        to_numpy(py, out, &[zs.len(), self.dims()])
    }

    /// The joint position covariance at each time of ``T``: shape ``(n_steps, n_dims, n_dims)``.
    fn cov_positions<'py>(
        &self,
        py: Python<'py>,
        T: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let zs = self.phases(T, "T")?;
        let j = self.dims();
        let mut out = Vec::with_capacity(zs.len() * j * j);
        for &z in &zs {
            self.inner.cov_at(z, &mut out);
        }
        to_numpy(py, out, &[zs.len(), j, j])
    }

    /// The covariance of the whole trajectory at times ``T`` (shape ``(n_steps,)``), every joint
    /// at every time against every other: ``Psi^T Sigma Psi + obs_var I``, shape ``(n_dims *
    /// n_steps, n_dims * n_steps)``, joint-major (row ``j * n_steps + s`` is joint ``j`` at
    /// ``T[s]``), as movement_primitives' ``cov_trajectory``. Its diagonal, reshaped to
    /// ``(n_dims, n_steps)`` and transposed, is :meth:`var_trajectory`.
    fn cov_trajectory<'py>(
        &self,
        py: Python<'py>,
        T: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let zs = self.phases(T, "T")?;
        let (j, b, n) = (self.dims(), self.inner.basis_len(), zs.len());
        let d = j * b;
        let cov = self.inner.cov(); // row-major (d, d)
        let psi: Vec<Vec<f64>> = zs.iter().map(|&z| self.inner.psi(z).0).collect();
        // rows[(i, s)] = Psi_(i, s)^T Sigma: row i*B..(i+1)*B of Sigma weighted by psi(T[s])
        let mut rows = vec![0.0; j * n * d];
        for i in 0..j {
            for (s, p) in psi.iter().enumerate() {
                let row = &mut rows[(i * n + s) * d..(i * n + s + 1) * d];
                for (a, pa) in p.iter().enumerate() {
                    let c = &cov[(i * b + a) * d..(i * b + a + 1) * d];
                    for (r, x) in row.iter_mut().zip(c) {
                        *r += pa * x;
                    }
                }
            }
        }
        let m = j * n;
        let mut out = vec![0.0; m * m];
        for (r, row) in rows.chunks_exact(d).enumerate() {
            for k in 0..j {
                for (u, p) in psi.iter().enumerate() {
                    let w = &row[k * b..(k + 1) * b];
                    out[r * m + k * n + u] = w.iter().zip(p).map(|(x, y)| x * y).sum();
                }
            }
            out[r * m + r] += self.inner.obs_var();
        }
        to_numpy(py, out, &[m, m])
    }

    /// The ProMP conditioned on the via-point ``y_mean`` (shape ``(n_dims,)``) with covariance
    /// ``y_cov`` (shape ``(n_dims, n_dims)``, default zero) at time ``t`` of a movement of
    /// ``t_max`` seconds (default ``duration``); the covariance is floored by ``floor`` afterwards
    /// (with ``y_cov = 0`` the result is singular without it). Returns a new ProMP.
    #[pyo3(signature = (y_mean, y_cov = None, t = 0.0, t_max = None, floor = DEFAULT_FLOOR))]
    fn condition_position(
        &self,
        y_mean: &Bound<'_, PyAny>,
        y_cov: Option<&Bound<'_, PyAny>>,
        t: f64,
        t_max: Option<f64>,
        floor: f64,
    ) -> PyResult<Self> {
        let j = self.dims();
        finite(t, "t", false)?;
        finite(floor, "floor", false)?;
        let t_max = finite(t_max.unwrap_or(self.inner.duration()), "t_max", true)?;
        let y = floats(y_mean, "y_mean", &[Dim::Is("n_dims", j)], Values::Finite)?;
        let c = match y_cov {
            Some(c) => {
                floats(
                    c,
                    "y_cov",
                    &[Dim::Is("n_dims", j), Dim::Is("n_dims", j)],
                    Values::Finite,
                )?
                .data
            }
            None => vec![0.0; j * j],
        };
        let inner = self
            .inner
            .condition(t / t_max, &y.data, &c, floor)
            .map_err(|e| value_error(format!("condition_position: {e}")))?;
        Ok(Self { inner })
    }

    /// ``n_samples`` weight vectors from ``N(weight_mean, weight_cov)``, shape ``(n_samples,
    /// n_weights)``, drawn with the core's PRNG: ``random_state`` is a ``reprise.Rng`` (advanced)
    /// or a seed (``Rng(seed)``), so a seed gives the Rust program's samples.
    fn sample_weights<'py>(
        &self,
        py: Python<'py>,
        n_samples: Count,
        random_state: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n_samples = n_samples.at_least("n_samples", 0)?;
        let mut rng = Self::rng_of(random_state)?;
        let w = self
            .inner
            .sample(n_samples, &mut rng)
            .map_err(|e| value_error(format!("weight_cov: {e}")))?;
        Self::advance(random_state, rng);
        to_numpy(py, w, &[n_samples, self.n_weights()])
    }

    /// ``n_samples`` trajectories at times ``T`` (shape ``(n_steps,)``) from weights drawn as
    /// :meth:`sample_weights` draws them: shape ``(n_samples, n_steps, n_dims)``.
    fn sample_trajectories<'py>(
        &self,
        py: Python<'py>,
        T: &Bound<'py, PyAny>,
        n_samples: Count,
        random_state: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n_samples = n_samples.at_least("n_samples", 0)?;
        let zs = self.phases(T, "T")?;
        let mut rng = Self::rng_of(random_state)?;
        let w = self
            .inner
            .sample(n_samples, &mut rng)
            .map_err(|e| value_error(format!("weight_cov: {e}")))?;
        Self::advance(random_state, rng);
        let d = self.n_weights();
        let (mut pos, mut vel) = (Vec::new(), Vec::new());
        for s in w.chunks_exact(d) {
            for &z in &zs {
                self.inner.eval(s, z, &mut pos, &mut vel);
            }
        }
        to_numpy(py, pos, &[n_samples, zs.len(), self.dims()])
    }

    /// The firmware blob of the mean movement for the robot file ``robot`` (a path, e.g.
    /// ``host-sim/robots/planar-pusher.toml``): its joint limits and speeds, its tick; the duration
    /// must be a whole number of ticks, and the movement is checked as the firmware checks it.
    fn to_blob<'py>(&self, py: Python<'py>, robot: &str) -> PyResult<Bound<'py, PyBytes>> {
        let r = reprise_robot::Robot::read(std::path::Path::new(robot))
            .map_err(|e| value_error(e.to_string()))?;
        if r.skill.basis_per_joint != self.inner.basis_len() {
            return Err(value_error(format!(
                "robot {robot} takes skills of {} basis functions per joint; this ProMP has {}",
                r.skill.basis_per_joint,
                self.inner.basis_len()
            )));
        }
        let bytes = self.inner.blob(&r, robot).map_err(value_error)?;
        Ok(PyBytes::new(py, &bytes))
    }

    fn __repr__(&self) -> String {
        format!(
            "reprise.ProMP(n_dims={}, n_weights_per_dim={}, width={}, duration={}, obs_var={})",
            self.dims(),
            self.inner.basis_len(),
            self.inner.width(),
            self.inner.duration(),
            self.inner.obs_var()
        )
    }
}
