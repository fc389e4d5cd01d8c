//! `reprise.Learner`: the ask/tell REPS learner of `reprise-learn` on numpy arrays, one instance
//! of `Learner<D>` per weight count ([`reprise_learn::dimensions!`], 1 to 128). A NaN reward is a
//! failed episode, replaced as the pusher replaces a failed rollout: by a finite worst reward, and
//! counted in the iteration's `failed`.

use crate::arrays::{Count, Dim, Values, finite, floats, to_numpy, value_error};
use nalgebra::{SMatrix, SVector};
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use reprise_core::TransferInit;
use reprise_learn::dispatch::MAX_DIMENSION;
use reprise_learn::{
    Algorithm, Ask, Config, IterationRecord, Learner as RustLearner, State, StopRule, Tell,
};
use std::path::{Path, PathBuf};

/// A pending [`Ask`] without its shape (the mean is the learner's current one).
enum Pending {
    /// An iteration's: its samples, `S x D` row-major.
    Iteration { iteration: usize, samples: Vec<f64> },
    /// The final evaluation of the learned mean.
    Final,
}

/// The learner of one weight count, without its const generic.
trait Dynamic: Send + Sync {
    fn dim(&self) -> usize;
    fn ask(&mut self) -> Result<Option<Pending>, String>;
    fn tell(&mut self, tell: &Tell) -> Result<(), String>;
    fn state(&self) -> &State;
    fn mean(&self) -> Vec<f64>;
    fn cov(&self) -> Vec<f64>;
    fn is_finished(&self) -> bool;
    fn stopped_early(&self) -> bool;
    fn save(&self, path: &Path) -> Result<(), String>;
}

struct Typed<const D: usize>(RustLearner<D>);

impl<const D: usize> Dynamic for Typed<D> {
    fn dim(&self) -> usize {
        D
    }
    fn ask(&mut self) -> Result<Option<Pending>, String> {
        Ok(self
            .0
            .ask()
            .map_err(|e| format!("{e:#}"))?
            .map(|a| match a {
                Ask::Iteration {
                    iteration, samples, ..
                } => Pending::Iteration {
                    iteration,
                    samples: samples.iter().flat_map(|s| s.iter().copied()).collect(),
                },
                Ask::Final { .. } => Pending::Final,
            }))
    }
    fn tell(&mut self, tell: &Tell) -> Result<(), String> {
        self.0.tell(tell).map_err(|e| format!("{e:#}"))
    }
    fn state(&self) -> &State {
        self.0.state()
    }
    fn mean(&self) -> Vec<f64> {
        self.0.mean().iter().copied().collect()
    }
    fn cov(&self) -> Vec<f64> {
        self.0.cov().transpose().iter().copied().collect()
    }
    fn is_finished(&self) -> bool {
        self.0.is_finished()
    }
    fn stopped_early(&self) -> bool {
        self.0.stopped_early()
    }
    fn save(&self, path: &Path) -> Result<(), String> {
        self.0.save(path).map_err(|e| format!("{e:#}"))
    }
}

/// How a learner starts.
enum Start<'a> {
    /// From `(mean, cov)`; with a checkpoint path, resuming it when it exists (the Rust
    /// `Learner::open`).
    New {
        mean: &'a [f64],
        cov: &'a [f64],
        checkpoint: Option<&'a Path>,
    },
    /// From a state (a loaded checkpoint or `state()`'s JSON).
    State(State),
}

fn start<const D: usize>(
    how: Start<'_>,
    config: Config,
    fingerprint: &str,
) -> Result<Box<dyn Dynamic>, String> {
    let learner = match how {
        Start::New {
            mean,
            cov,
            checkpoint,
        } => {
            let init = TransferInit {
                mean: SVector::<f64, D>::from_column_slice(mean),
                cov: SMatrix::<f64, D, D>::from_row_slice(cov),
            };
            match checkpoint {
                Some(p) => RustLearner::<D>::open(p, &init, config, fingerprint),
                None => RustLearner::<D>::new(&init, config, fingerprint),
            }
        }
        Start::State(state) => RustLearner::<D>::from_state(state, config),
    }
    .map_err(|e| format!("{e:#}"))?;
    Ok(Box::new(Typed(learner)))
}

fn dispatch(
    d: usize,
    how: Start<'_>,
    config: Config,
    fingerprint: &str,
) -> PyResult<Box<dyn Dynamic>> {
    reprise_learn::dimensions!(d, start(how, config, fingerprint))
        .ok_or_else(|| {
            value_error(format!(
                "{d} weights: the learner takes 1 to {MAX_DIMENSION} weights"
            ))
        })?
        .map_err(value_error)
}

/// Episodic REPS by ask/tell (the Rust ``reprise_learn::Learner``): each iteration ``ask()`` gives
/// ``samples`` weight vectors drawn from the search distribution ``N(mean, cov)``, the caller
/// evaluates them and the current ``mean``, and ``tell(rewards, mean_reward)`` performs the REPS
/// update (KL bound ``epsilon``, covariance floor ``floor``). After ``iterations`` iterations (or
/// when the ``stop`` rule holds) one final ask has no samples: evaluate the learned ``mean`` once
/// and tell its reward; then ``done`` is true. Rewards: higher is better.
///
/// Iteration ``i`` draws from the core's PRNG stream ``(seed, i)``: the same seed and rewards give
/// the Rust learner's samples, states and checkpoints bit for bit, and a resumed run equals an
/// uninterrupted one.
///
/// Parameters
/// ----------
/// mean : array, shape (n_weights,)
///     Initial search mean (1 to 128 weights).
/// cov : array, shape (n_weights, n_weights)
///     Initial search covariance, exactly symmetric positive definite.
/// iterations : int, default 100
/// samples : int, default 20
///     Samples per iteration, at least 2.
/// epsilon : float, default 0.5
///     REPS KL bound.
/// floor : float, default 1e-8
///     Added to the covariance's diagonal after every update.
/// seed : int, default 0
/// stop : (int, float), optional
///     ``(window, tol)``: stop once the reward of the mean spans less than ``tol`` over the last
///     ``window`` iterations.
/// failed_reward : float, optional
///     The reward given to a failed episode (a NaN reward). Default: the lowest finite reward of
///     the same tell (samples and mean), so a failure ranks with the worst episode of its
///     iteration; a tell whose every reward is NaN then needs ``failed_reward``.
/// checkpoint : str or path, optional
///     Resume this checkpoint when it exists (same ``fingerprint`` and start) and write it
///     atomically after every tell: the file the Rust learner writes.
/// fingerprint : str, default "python"
///     Names the run in its checkpoint; a checkpoint of another fingerprint is refused.
/// progress : bool, default True
///     A progress line on standard error after every iteration (a bar on a terminal).
/// learner : str, default "reps"
///     The update: ``"reps"`` (the paper's) or ``"cma-es"`` (the tutorial's defaults for
///     ``samples``, started from the scale and shape of ``cov``; ``epsilon`` and ``floor`` do not
///     apply).
#[pyclass(module = "reprise")]
pub struct Learner {
    inner: Box<dyn Dynamic>,
    config: Config,
    fingerprint: String,
    failed_reward: Option<f64>,
    checkpoint: Option<PathBuf>,
    progress: bool,
}

#[allow(clippy::too_many_arguments)]
fn config_of(
    iterations: Count,
    samples: Count,
    epsilon: f64,
    floor: f64,
    seed: Count,
    stop: Option<(Count, f64)>,
    learner: &str,
) -> PyResult<Config> {
    let iterations = iterations.at_least("iterations", 0)?;
    let samples = samples.at_least("samples", 0)?;
    let seed = seed.seed("seed")?;
    let stop = match stop {
        Some((window, tol)) => Some((window.at_least("stop's window", 0)?, tol)),
        None => None,
    };
    let Some(&(learner, _)) = Algorithm::ALL.iter().find(|(_, name)| *name == learner) else {
        return Err(value_error(format!(
            "learner = {learner:?}; expected one of {}",
            Algorithm::ALL
                .iter()
                .map(|(_, n)| format!("{n:?}"))
                .collect::<Vec<_>>()
                .join(", ")
        )));
    };
    let config = Config {
        iterations,
        samples,
        epsilon,
        floor,
        seed,
        stop: stop.map(|(window, tol)| StopRule { window, tol }),
        learner,
    };
    config
        .validate()
        .map_err(|e| value_error(format!("{e:#}")))?;
    Ok(config)
}

fn record_dict<'py>(py: Python<'py>, r: &IterationRecord) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("iteration", r.iteration)?;
    d.set_item("mean_reward", r.mean_reward)?;
    d.set_item("reward_of_mean", r.reward_of_mean)?;
    d.set_item("best_sample", r.best_sample)?;
    d.set_item("eta", r.eta)?;
    d.set_item("kl", r.kl)?;
    d.set_item("failed", r.failed)?;
    Ok(d)
}

impl Learner {
    fn pending(&mut self) -> PyResult<Option<Pending>> {
        self.inner.ask().map_err(value_error)
    }

    fn report(&self, py: Python<'_>) -> PyResult<()> {
        if !self.progress {
            return Ok(());
        }
        let state = self.inner.state();
        let Some(last) = state.records.last() else {
            return Ok(());
        };
        let total = self.config.iterations;
        let done = state.records.len();
        let stderr = py.import("sys")?.getattr("stderr")?;
        let tty: bool = stderr
            .call_method0("isatty")
            .and_then(|b| b.extract())
            .unwrap_or(false);
        let width = 24;
        let filled = (done * width).checked_div(total).unwrap_or(width);
        let line = format!(
            "reprise: [{}{}] {done}/{total} reward of mean {:.6} best sample {:.6}{}",
            "=".repeat(filled),
            " ".repeat(width - filled.min(width)),
            last.reward_of_mean,
            last.best_sample,
            if last.failed > 0 {
                format!(" ({} failed)", last.failed)
            } else {
                String::new()
            }
        );
        let finished = self.inner.stopped_early() || done == total;
        let text = if tty {
            format!("\r{line}{}", if finished { "\n" } else { "" })
        } else {
            let every = (total / 10).max(1);
            if done.is_multiple_of(every) || finished {
                format!("{line}\n")
            } else {
                return Ok(());
            }
        };
        stderr.call_method1("write", (text,))?;
        stderr.call_method0("flush")?;
        Ok(())
    }
}

#[pymethods]
impl Learner {
    #[new]
    #[pyo3(signature = (mean, cov, iterations = Count::of(100), samples = Count::of(20), epsilon = 0.5, floor = 1e-8, seed = Count::of(0), stop = None, failed_reward = None, checkpoint = None, fingerprint = "python", progress = true, learner = "reps"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        mean: &Bound<'_, PyAny>,
        cov: &Bound<'_, PyAny>,
        iterations: Count,
        samples: Count,
        epsilon: f64,
        floor: f64,
        seed: Count,
        stop: Option<(Count, f64)>,
        failed_reward: Option<f64>,
        checkpoint: Option<PathBuf>,
        fingerprint: &str,
        progress: bool,
        learner: &str,
    ) -> PyResult<Self> {
        let m = floats(mean, "mean", &[Dim::Any("n_weights")], Values::Finite)?;
        let d = m.shape[0];
        let c = floats(
            cov,
            "cov",
            &[Dim::Is("n_weights", d), Dim::Is("n_weights", d)],
            Values::Finite,
        )?;
        if let Some(r) = failed_reward {
            finite(r, "failed_reward", false)?;
        }
        let config = config_of(iterations, samples, epsilon, floor, seed, stop, learner)?;
        let how = Start::New {
            mean: &m.data,
            cov: &c.data,
            checkpoint: checkpoint.as_deref(),
        };
        let inner = dispatch(d, how, config, fingerprint)?;
        Ok(Self {
            inner,
            config,
            fingerprint: fingerprint.to_string(),
            failed_reward,
            checkpoint,
            progress,
        })
    }

    /// A learner continuing from ``state`` (the JSON text of :meth:`state`) with these settings;
    /// ``checkpoint`` as in the constructor is where it saves.
    #[staticmethod]
    #[pyo3(signature = (state, iterations = Count::of(100), samples = Count::of(20), epsilon = 0.5, floor = 1e-8, seed = Count::of(0), stop = None, failed_reward = None, checkpoint = None, progress = true, learner = "reps"))]
    #[allow(clippy::too_many_arguments)]
    fn from_state(
        state: &str,
        iterations: Count,
        samples: Count,
        epsilon: f64,
        floor: f64,
        seed: Count,
        stop: Option<(Count, f64)>,
        failed_reward: Option<f64>,
        checkpoint: Option<PathBuf>,
        progress: bool,
        learner: &str,
    ) -> PyResult<Self> {
        let state: State = serde_json::from_str(state)
            .map_err(|e| value_error(format!("state is not a learner state: {e}")))?;
        if let Some(r) = failed_reward {
            finite(r, "failed_reward", false)?;
        }
        let config = config_of(iterations, samples, epsilon, floor, seed, stop, learner)?;
        let fingerprint = state.fingerprint.clone();
        let d = state.mean.len();
        let inner = dispatch(d, Start::State(state), config, &fingerprint)?;
        Ok(Self {
            inner,
            config,
            fingerprint,
            failed_reward,
            checkpoint,
            progress,
        })
    }

    /// The weights to evaluate: shape ``(samples, n_weights)``; shape ``(0, n_weights)`` for the
    /// final evaluation (evaluate ``mean`` only). Asking again before telling gives the same
    /// samples.
    ///
    /// Raises ``ValueError`` when the run is finished.
    fn ask<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let d = self.inner.dim();
        let samples = match self.pending()? {
            Some(Pending::Iteration { samples, .. }) => samples,
            Some(Pending::Final) => Vec::new(),
            None => return Err(value_error("ask: the run is finished (see `done`)")),
        };
        let n = samples.len() / d;
        to_numpy(py, samples, &[n, d])
    }

    /// Tell the rewards of the pending ask: ``rewards`` of shape ``(samples,)`` in the ask's
    /// order (shape ``(0,)`` for the final evaluation) and the reward of ``mean``. NaN marks a
    /// failed episode (see ``failed_reward``); infinities are refused. Nothing changes on error.
    #[pyo3(signature = (rewards, mean_reward))]
    fn tell(
        &mut self,
        py: Python<'_>,
        rewards: &Bound<'_, PyAny>,
        mean_reward: f64,
    ) -> PyResult<()> {
        let Some(p) = self.pending()? else {
            return Err(value_error("tell: the run is finished (see `done`)"));
        };
        let n = match &p {
            Pending::Iteration { samples, .. } => samples.len() / self.inner.dim(),
            Pending::Final => 0,
        };
        let r = floats(
            rewards,
            "rewards",
            &[Dim::Is("samples", n)],
            Values::FiniteOrNan,
        )?;
        if mean_reward.is_infinite() {
            return Err(value_error(format!(
                "mean_reward is {mean_reward}; expected a finite number or NaN (a failed evaluation)"
            )));
        }
        let mut returns = r.data;
        let failed =
            returns.iter().filter(|v| v.is_nan()).count() + usize::from(mean_reward.is_nan());
        let mut mean_return = mean_reward;
        if failed > 0 {
            let worst = returns
                .iter()
                .chain(std::iter::once(&mean_reward))
                .copied()
                .filter(|v| !v.is_nan())
                .reduce(f64::min);
            let Some(fill) = self.failed_reward.or(worst) else {
                return Err(value_error(format!(
                    "iteration {}: every evaluation failed (NaN) and no failed_reward is set: \
                     give Learner(failed_reward=...) the reward of a failed episode",
                    self.inner.state().records.len()
                )));
            };
            for v in returns.iter_mut().filter(|v| v.is_nan()) {
                *v = fill;
            }
            if mean_return.is_nan() {
                mean_return = fill;
            }
        }
        let tell = match p {
            Pending::Iteration { iteration, .. } => Tell::Iteration {
                iteration,
                returns,
                mean_return,
                failed,
            },
            // the learner records no failure of the final evaluation: a NaN reward of the mean is
            // filled as an iteration's is, and told as its return
            Pending::Final => Tell::Final { mean_return },
        };
        self.inner.tell(&tell).map_err(value_error)?;
        if let Some(path) = &self.checkpoint {
            self.inner
                .save(path)
                .map_err(pyo3::exceptions::PyOSError::new_err)?;
        }
        if let Tell::Iteration { .. } = tell {
            self.report(py)?;
        }
        Ok(())
    }

    /// The search mean: what to evaluate with the samples, and after the last iteration the learned
    /// weights. Shape ``(n_weights,)``.
    #[getter]
    fn mean<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        to_numpy(py, self.inner.mean(), &[self.inner.dim()])
    }

    /// The search covariance, shape ``(n_weights, n_weights)``.
    #[getter]
    fn cov<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let d = self.inner.dim();
        to_numpy(py, self.inner.cov(), &[d, d])
    }

    /// Weights.
    #[getter]
    fn n_weights(&self) -> usize {
        self.inner.dim()
    }

    /// Iterations told so far.
    #[getter]
    fn iteration(&self) -> usize {
        self.inner.state().records.len()
    }

    /// The pending ask is the final evaluation of the learned mean.
    #[getter]
    fn is_final(&mut self) -> PyResult<bool> {
        Ok(matches!(self.pending()?, Some(Pending::Final)))
    }

    /// Every iteration and the final mean are told.
    #[getter]
    fn done(&self) -> bool {
        self.inner.is_finished()
    }

    /// The stop rule ended the run before its last iteration.
    #[getter]
    fn stopped_early(&self) -> bool {
        self.inner.stopped_early()
    }

    /// The reward of the learned mean, once told; else ``None``.
    #[getter]
    fn final_reward(&self) -> Option<f64> {
        self.inner.state().final_reward
    }

    /// One dict per told iteration: ``iteration``, ``mean_reward``, ``reward_of_mean``,
    /// ``best_sample``, ``eta``, ``kl``, ``failed`` (the columns of the Rust ``curve.csv``).
    #[getter]
    fn records<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let items = self
            .inner
            .state()
            .records
            .iter()
            .map(|r| record_dict(py, r))
            .collect::<PyResult<Vec<_>>>()?;
        PyList::new(py, items)
    }

    /// The settings: a dict of ``iterations``, ``samples``, ``epsilon``, ``floor``, ``seed``,
    /// ``stop``, ``learner`` and ``fingerprint``.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("iterations", self.config.iterations)?;
        d.set_item("samples", self.config.samples)?;
        d.set_item("epsilon", self.config.epsilon)?;
        d.set_item("floor", self.config.floor)?;
        d.set_item("seed", self.config.seed)?;
        d.set_item("stop", self.config.stop.map(|s| (s.window, s.tol)))?;
        d.set_item("learner", self.config.learner.name())?;
        d.set_item("fingerprint", &self.fingerprint)?;
        Ok(d)
    }

    /// The learner's state as JSON text: the checkpoint's contents without its checksum (every
    /// float round-trips exactly). :meth:`from_state` continues from it.
    fn state(&self) -> PyResult<String> {
        serde_json::to_string(self.inner.state())
            .map_err(|e| value_error(format!("cannot serialise the state: {e}")))
    }

    /// Write the checkpoint to ``path`` atomically (the Rust learner's file, with its checksum).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        self.inner
            .save(&path)
            .map_err(pyo3::exceptions::PyOSError::new_err)
    }

    fn __repr__(&self) -> String {
        format!(
            "reprise.Learner(n_weights={}, iteration={}/{}, samples={}, done={})",
            self.inner.dim(),
            self.inner.state().records.len(),
            self.config.iterations,
            self.config.samples,
            self.inner.is_finished()
        )
    }
}
