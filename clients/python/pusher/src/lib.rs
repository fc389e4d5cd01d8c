//! # reprise_pusher (Python)
//!
//! The paper's task in Python: the Rapier planar pusher of `reprise-pusher`, a 3-joint arm with 6
//! basis functions per joint (18 weights, joint-major) pushing a cylinder across a table, 1250
//! ticks of 4 ms. [`rollouts`] runs a batch of weight vectors in parallel (rayon, the calling
//! thread's GIL released) and returns, per rollout, the reward the Rust program's learner is told,
//!
//! ```text
//! reward = -(a r_T + b r_p),   r_T = ||T* - o||_2,   r_p = ||e - o||_2
//! ```
//!
//! (`a`, `b` the dataset's calibration, `T*` the target descriptor, `o` and `e` the cylinder's and
//! the tool point's paths at the descriptor samples; a failed rollout gets the worst cost), the
//! cylinder's path as a descriptor, and whether it failed. Every rollout is independent and
//! deterministic, so the results are bit-identical for any thread count and in input order.
//! [`library`] gives the dataset's ten library skills (means, covariances, descriptors): the
//! targets of the tasks and the sources for transfer with the `reprise` module.
//!
//! **May use:** `reprise-pusher` (its scene, datasets and reward, as the Rust program uses them)
//! and the core; no learner, plotting or command line. Every argument is checked before it reaches
//! the pusher ([`arrays`], shared with the `reprise` module); a panic inside is caught and raised
//! as `RuntimeError`.

// the `reprise` module's array checks, shared by path; not every helper is used here
#[allow(dead_code)]
#[path = "../../src/arrays.rs"]
mod arrays;

use arrays::{Count, Dim, Values, floats, to_numpy, value_error};
use nalgebra::SVector;
use numpy::{PyArray1, PyArrayDyn};
use pusher::sim::dataset::{self, Dataset};
use pusher::sim::reward::Reward;
use pusher::sim::rollout::Scene;
use pusher::{BASIS, DESCRIPTOR_POINTS, HostDescriptor, JOINTS, TICKS, WEIGHTS};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

/// The most threads a call may ask for (a typo such as `threads=10**6` is refused, not obeyed).
const MAX_THREADS: usize = 1024;

fn dataset_of(name: &str) -> PyResult<Dataset> {
    name.parse::<Dataset>().map_err(|e| {
        value_error(format!(
            "dataset is {name:?}; expected \"A\" or \"B\" ({e})"
        ))
    })
}

/// The library of a dataset, built once per process (10 rollouts and fits); the GIL is released
/// meanwhile.
fn library_of(py: Python<'_>, d: Dataset) -> PyResult<&'static [pusher::HostSkill]> {
    guarded(py, move || {
        dataset::library_ref(d).map_err(|e| format!("{e:#}"))
    })?
    .map_err(|e| PyRuntimeError::new_err(format!("the library of dataset {d}: {e}")))
}

/// Run `f` with the GIL released; a panic inside becomes a `RuntimeError` (a bug: report it).
fn guarded<T: Send>(py: Python<'_>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)))
        .map_err(|p| {
            let what = p
                .downcast_ref::<&str>()
                .map(ToString::to_string)
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            PyRuntimeError::new_err(format!(
                "reprise_pusher: internal error (a bug, please report it): {what}"
            ))
        })
}

/// The target descriptor: task `task`'s library skill's descriptor (what the Rust program's
/// experiment learns towards), or the given path.
fn target_of(
    py: Python<'_>,
    d: Dataset,
    task: Option<Count>,
    target: Option<&Bound<'_, PyAny>>,
) -> PyResult<HostDescriptor> {
    let n = dataset::tasks(d).len();
    match (task, target) {
        (Some(_), Some(_)) => Err(value_error(
            "task and target name two targets: give one of them",
        )),
        (None, None) => Err(value_error(format!(
            "no target: give task (1 to {n}) or target (an array of shape (n_points, 2) = \
             ({DESCRIPTOR_POINTS}, 2))"
        ))),
        (Some(t), None) => {
            let t = t.at_least("task", 1)?;
            if t > n {
                return Err(value_error(format!(
                    "task is {t}; dataset {d} has tasks 1 to {n}"
                )));
            }
            Ok(library_of(py, d)?[t - 1].descriptor)
        }
        (None, Some(a)) => {
            let p = floats(
                a,
                "target",
                &[Dim::Is("n_points", DESCRIPTOR_POINTS), Dim::Is("2", 2)],
                Values::Finite,
            )?;
            let mut out = [[0.0; 2]; DESCRIPTOR_POINTS];
            for (slot, xy) in out.iter_mut().zip(p.data.chunks_exact(2)) {
                *slot = [xy[0], xy[1]];
            }
            Ok(out)
        }
    }
}

/// A batch's results before they become arrays: rewards, descriptors (flat), failed.
type Columns = (Vec<f64>, Vec<f64>, Vec<bool>);

type Batch<'py> = (
    Bound<'py, PyArrayDyn<f64>>,
    Bound<'py, PyArrayDyn<f64>>,
    Bound<'py, PyArray1<bool>>,
);

/// Roll out a batch of weight vectors on the pusher of ``dataset`` and score each against a target.
///
/// The rollouts run in parallel on rayon's threads (all cores, or ``threads``) with the GIL
/// released; each one is deterministic, so the results are bit-identical for any thread count.
///
/// Parameters
/// ----------
/// weights : array-like, shape (n, 18)
///     One ProMP mean per row, joint-major: joint ``j``'s 6 basis weights are
///     ``weights[:, 6 j : 6 j + 6]`` (rad), as in ``reprise.ProMP(3, 6, duration=5.0)``.
/// dataset : {"A", "B"}
///     A: the gripper encloses the cylinder at the start; B: it must first approach it.
/// task : int, optional
///     The target task, 1 to 10: its library skill's descriptor is the target (as ``reprise learn
///     --target TASK``).
/// target : array-like, shape (n_points, 2) = (125, 2), optional
///     Instead of ``task``, the desired cylinder path (m) at the descriptor samples.
/// threads : int, optional
///     Threads of the batch (1 to 1024); default rayon's pool, one thread per core (or
///     ``RAYON_NUM_THREADS``).
///
/// Returns
/// -------
/// rewards : array, shape (n,)
///     ``-(a r_T + b r_p)``, what the Rust program's learner is told: finite, a failed rollout's
///     is :func:`failed_reward`.
/// descriptors : array, shape (n, n_points, 2) = (n, 125, 2)
///     The cylinder's centre (m) every 10 ticks, the last at 5 s.
/// failed : array of bool, shape (n,)
///     The rollout failed (cylinder off the table, non-finite state, weights the controller
///     refuses, beyond 1e6 rad).
#[pyfunction]
#[pyo3(signature = (weights, dataset, task = None, target = None, threads = None))]
fn rollouts<'py>(
    py: Python<'py>,
    weights: &Bound<'py, PyAny>,
    dataset: &str,
    task: Option<Count>,
    target: Option<&Bound<'py, PyAny>>,
    threads: Option<Count>,
) -> PyResult<Batch<'py>> {
    let d = dataset_of(dataset)?;
    let w = floats(
        weights,
        "weights",
        &[Dim::Any("n"), Dim::Is("n_weights", WEIGHTS)],
        Values::Finite,
    )?;
    let threads = threads
        .map(|t| {
            let t = t.at_least("threads", 1)?;
            if t > MAX_THREADS {
                return Err(value_error(format!(
                    "threads is {t}; expected 1 to {MAX_THREADS}"
                )));
            }
            Ok(t)
        })
        .transpose()?;
    let target = target_of(py, d, task, target)?;
    let ws: Vec<SVector<f64, WEIGHTS>> = w
        .data
        .chunks_exact(WEIGHTS)
        .map(SVector::from_column_slice)
        .collect();
    let n = ws.len();
    let run = move || -> Result<Columns, String> {
        let scene = Scene::new(d);
        let batch = || scene.rollout_batch(&ws);
        let rolled = match threads {
            None => batch(),
            Some(t) => rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .map_err(|e| format!("cannot start {t} threads: {e}"))?
                .install(batch),
        };
        let reward = Reward::for_dataset(d);
        let rewards = rolled.iter().map(|r| -reward.cost(&target, r)).collect();
        let descriptors = rolled
            .iter()
            .flat_map(|r| r.descriptor())
            .flatten()
            .collect();
        let failed = rolled.iter().map(|r| r.failed).collect();
        Ok((rewards, descriptors, failed))
    };
    let (rewards, descriptors, failed) =
        guarded(py, run)?.map_err(|e| PyRuntimeError::new_err(format!("rollouts: {e}")))?;
    Ok((
        to_numpy(py, rewards, &[n])?,
        to_numpy(py, descriptors, &[n, DESCRIPTOR_POINTS, 2])?,
        PyArray1::from_vec(py, failed),
    ))
}

type Library<'py> = (
    Bound<'py, PyArrayDyn<f64>>,
    Bound<'py, PyArrayDyn<f64>>,
    Bound<'py, PyArrayDyn<f64>>,
);

/// The ten library skills of ``dataset`` (row ``i`` is task ``i + 1``), fitted to their scripted
/// demonstrations as the Rust program fits them (built once per process).
///
/// Returns
/// -------
/// means : array, shape (10, 18)
///     The skills' weight means.
/// covs : array, shape (10, 18, 18)
///     Their weight covariances (Normal-inverse-Wishart posterior mean).
/// descriptors : array, shape (10, n_points, 2) = (10, 125, 2)
///     The cylinder's path of each skill's mean: task ``t``'s target is ``descriptors[t - 1]``.
#[pyfunction]
fn library<'py>(py: Python<'py>, dataset: &str) -> PyResult<Library<'py>> {
    let d = dataset_of(dataset)?;
    let lib = library_of(py, d)?;
    let n = lib.len();
    let means = lib.iter().flat_map(|s| s.promp.mean().iter().copied());
    // nalgebra is column-major; the covariance is symmetric, so its columns are its rows
    let covs = lib.iter().flat_map(|s| s.promp.cov().iter().copied());
    let descriptors = lib.iter().flat_map(|s| s.descriptor).flatten();
    Ok((
        to_numpy(py, means.collect(), &[n, WEIGHTS])?,
        to_numpy(py, covs.collect(), &[n, WEIGHTS, WEIGHTS])?,
        to_numpy(py, descriptors.collect(), &[n, DESCRIPTOR_POINTS, 2])?,
    ))
}

/// The reward of a failed rollout on ``dataset``: ``-(a + b) sqrt(n_points) D``, ``D`` the
/// table's diagonal (below the reward of any rollout that stays on the table).
#[pyfunction]
fn failed_reward(dataset: &str) -> PyResult<f64> {
    Ok(-Reward::for_dataset(dataset_of(dataset)?).worst())
}

/// The weights ``(a, b)`` of the reward's terms on ``dataset`` (its recorded calibration).
#[pyfunction]
fn reward_weights(dataset: &str) -> PyResult<(f64, f64)> {
    let r = Reward::for_dataset(dataset_of(dataset)?);
    Ok((r.a, r.b))
}

/// The paper's Rapier pusher: batches of rollouts of given weights, their rewards and descriptors.
#[pymodule(name = "reprise_pusher")]
fn pusher_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(rollouts, m)?)?;
    m.add_function(wrap_pyfunction!(library, m)?)?;
    m.add_function(wrap_pyfunction!(failed_reward, m)?)?;
    m.add_function(wrap_pyfunction!(reward_weights, m)?)?;
    m.add("JOINTS", JOINTS)?;
    m.add("BASIS", BASIS)?;
    m.add("WEIGHTS", WEIGHTS)?;
    m.add("TICKS", TICKS)?;
    m.add("TICK_S", pusher::TICK_S)?;
    m.add("DURATION_S", pusher::DURATION_S)?;
    m.add("DESCRIPTOR_POINTS", DESCRIPTOR_POINTS)?;
    m.add("TASKS", dataset::TASK_TABLE.len())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
