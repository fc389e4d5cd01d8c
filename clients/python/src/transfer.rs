//! Transfer from a library (section III.C of the paper), the core's `reprise_core::transfer`:
//! k-NN on task descriptors, and the partial, full and baseline initial search distributions.
//!
//! The core's functions take a fixed-size `Library<T, J, B, D, P, N>`. Here a library holds up to
//! [`CAPACITY`] skills (the host's `LIBRARY_CAPACITY`). k-NN reads only the descriptors: they are
//! padded with zero points to [`MAX_POINTS`] (a zero point adds exactly zero to every squared
//! distance, so the distances and the order are the core's bit for bit) in a library whose
//! skills carry nothing else. The starts read only the ProMPs: their library has no descriptors.

use crate::arrays::{Count, Dim, Values, finite, floats, to_numpy, value_error};
use crate::promp::ProMP;
use nalgebra::{SMatrix, SVector};
use numpy::PyArrayDyn;
use numpy::prelude::*;
use pyo3::prelude::*;
use reprise_core::skill::Descriptor;
use reprise_core::transfer::{baseline, full, knn as core_knn, partial};
use reprise_core::{Basis, Combine, Library, ProMp, Skill};

/// The most skills of a library.
pub const CAPACITY: usize = 16;
/// The most points of a descriptor.
pub const MAX_POINTS: usize = 256;

/// Which start, with its settings.
pub enum Start {
    /// `(mu_k, s I)` over the selected skills.
    Partial { selected: Vec<usize>, scale: f64 },
    /// `(mu_k, s / max(Sigma_k) Sigma_k)` over the selected skills.
    Full {
        selected: Vec<usize>,
        scale: f64,
        combine: Combine,
    },
    /// `(lambda mu_N + (1 - lambda) mu_r, s I)` over the whole library.
    Baseline { mu_r: Vec<f64>, scale: f64 },
}

/// The start `how` from the library `(means, covs)` of shape `J x B` with `basis`.
///
/// # Errors
/// A library skill the core refuses (naming it), too many skills, or the transfer's own error.
pub fn start<const J: usize, const B: usize, const D: usize>(
    basis: &Basis<f64, B>,
    means: &[Vec<f64>],
    covs: &[Vec<f64>],
    how: &Start,
) -> Result<(Vec<f64>, Vec<f64>), String> {
    let mut library = Box::new(Library::<f64, J, B, D, 1, CAPACITY>::new());
    for (i, (m, c)) in means.iter().zip(covs).enumerate() {
        let promp = ProMp::<f64, J, B, D>::new(
            *basis,
            SVector::from_column_slice(m),
            SMatrix::from_row_slice(c),
            0.0,
        )
        .map_err(|e| format!("library[{i}]: {e}"))?;
        library
            .push(Skill {
                promp,
                descriptor: [[0.0; 2]; 1],
            })
            .map_err(|e| format!("library[{i}]: {e} (at most {CAPACITY} skills)"))?;
    }
    let init = match how {
        Start::Partial { selected, scale } => partial(&library, selected, *scale),
        Start::Full {
            selected,
            scale,
            combine,
        } => full(&library, selected, *scale, *combine),
        Start::Baseline { mu_r, scale } => baseline(
            &library,
            basis,
            &SVector::<f64, D>::from_column_slice(mu_r),
            *scale,
        ),
    }
    .map_err(|e| e.to_string())?;
    Ok((
        init.mean.iter().copied().collect(),
        init.cov.transpose().iter().copied().collect(),
    ))
}

/// The indices of the ``k`` library skills whose descriptors are nearest to ``query`` (Euclidean
/// over all points), nearest first, ties to the lower index.
///
/// Parameters
/// ----------
/// descriptors : array, shape (n_skills, n_points, 2)
///     The library's task descriptors (object positions), at most 16 skills and 256 points.
/// query : array, shape (n_points, 2)
///     The new task's descriptor.
/// k : int
///
/// Returns
/// -------
/// array of int64, shape (k,)
#[pyfunction]
pub fn knn<'py>(
    py: Python<'py>,
    descriptors: &Bound<'py, PyAny>,
    query: &Bound<'py, PyAny>,
    k: Count,
) -> PyResult<Bound<'py, PyArrayDyn<i64>>> {
    let k = k.at_least("k", 0)?;
    let lib = floats(
        descriptors,
        "descriptors",
        &[Dim::Any("n_skills"), Dim::Any("n_points"), Dim::Is("2", 2)],
        Values::Finite,
    )?;
    let (n, p) = (lib.shape[0], lib.shape[1]);
    let q = floats(
        query,
        "query",
        &[Dim::Is("n_points", p), Dim::Is("2", 2)],
        Values::Finite,
    )?;
    if n > CAPACITY || p > MAX_POINTS {
        return Err(value_error(format!(
            "descriptors has shape ({n}, {p}, 2); at most {CAPACITY} skills of {MAX_POINTS} points"
        )));
    }
    let pad = |flat: &[f64]| {
        let mut d: Descriptor<f64, MAX_POINTS> = [[0.0; 2]; MAX_POINTS];
        for (slot, xy) in d.iter_mut().zip(flat.chunks_exact(2)) {
            *slot = [xy[0], xy[1]];
        }
        d
    };
    let basis = Basis::<f64, 2>::with_default_width(1.0).map_err(|e| value_error(e.to_string()))?;
    let promp = ProMp::<f64, 1, 2, 2>::new(basis, SVector::zeros(), SMatrix::identity(), 0.0)
        .map_err(|e| value_error(e.to_string()))?;
    let mut library = Box::new(Library::<f64, 1, 2, 2, MAX_POINTS, CAPACITY>::new());
    for skill in lib.data.chunks_exact(p * 2) {
        library
            .push(Skill {
                promp: promp.clone(),
                descriptor: pad(skill),
            })
            .map_err(|e| value_error(e.to_string()))?;
    }
    let order =
        core_knn(&library, &pad(&q.data), k).map_err(|e| value_error(format!("knn: {e}")))?;
    let out: Vec<i64> = order.iter().map(|&i| i as i64).collect();
    numpy::PyArray1::from_vec(py, out).reshape(vec![order.len()])
}

/// A library's ProMPs, weight means and covariances (row-major).
type Skills = (Vec<Py<ProMP>>, Vec<Vec<f64>>, Vec<Vec<f64>>);

fn library(skills: &Bound<'_, PyAny>) -> PyResult<Skills> {
    let mut list = Vec::new();
    for (i, s) in skills.try_iter()?.enumerate() {
        let s = s?;
        let p = s
            .cast::<ProMP>()
            .map_err(|_| value_error(format!("skills[{i}] is not a reprise.ProMP")))?;
        list.push(p.clone().unbind());
    }
    let Some(first) = list.first() else {
        return Err(value_error(
            "skills is empty: the library needs at least one ProMP",
        ));
    };
    let py = skills.py();
    let (j, b) = {
        let f = first.borrow(py);
        (f.joints(), f.basis_len())
    };
    let (mut means, mut covs) = (Vec::new(), Vec::new());
    for (i, p) in list.iter().enumerate() {
        let p = p.borrow(py);
        if (p.joints(), p.basis_len()) != (j, b) {
            return Err(value_error(format!(
                "skills[{i}] has {} dims x {} weights; skills[0] has {j} x {b}",
                p.joints(),
                p.basis_len()
            )));
        }
        means.push(p.shaped().mean());
        covs.push(p.shaped().cov());
    }
    Ok((list, means, covs))
}

fn selected_of(selected: &Bound<'_, PyAny>) -> PyResult<Vec<usize>> {
    selected
        .try_iter()?
        .enumerate()
        .map(|(i, v)| {
            v?.extract::<usize>().map_err(|_| {
                value_error(format!("selected[{i}] is not a skill index (an int >= 0)"))
            })
        })
        .collect()
}

type Init<'py> = (Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyArrayDyn<f64>>);

fn run<'py>(py: Python<'py>, skills: &Bound<'py, PyAny>, how: Start) -> PyResult<Init<'py>> {
    let (list, means, covs) = library(skills)?;
    let first = list[0].borrow(py);
    let (m, c) = first
        .shaped()
        .transfer(&means, &covs, &how)
        .map_err(|e| value_error(format!("transfer: {e}")))?;
    let d = m.len();
    Ok((to_numpy(py, m, &[d])?, to_numpy(py, c, &[d, d])?))
}

/// Partial transfer: ``(mu_k, scale I)``, ``mu_k`` the mean of the selected skills' weight means.
///
/// Parameters
/// ----------
/// skills : sequence of ProMP
///     The library (same shape, at most 16).
/// selected : sequence of int
///     Library indices (e.g. :func:`knn`'s).
/// scale : float
///     ``s > 0``.
///
/// Returns
/// -------
/// (mean, cov) : arrays of shapes (n_weights,) and (n_weights, n_weights)
#[pyfunction]
pub fn partial_transfer<'py>(
    py: Python<'py>,
    skills: &Bound<'py, PyAny>,
    selected: &Bound<'py, PyAny>,
    scale: f64,
) -> PyResult<Init<'py>> {
    let how = Start::Partial {
        selected: selected_of(selected)?,
        scale: finite(scale, "scale", true)?,
    };
    run(py, skills, how)
}

/// Full transfer: ``(mu_k, scale / max(Sigma_k) Sigma_k)`` with ``Sigma_k`` combined from the
/// selected skills by ``combine``: ``"mixture"`` (their spread included), ``"average"``, or an
/// int percentage ``p`` (the average plus ``p`` % of the spread).
///
/// Returns
/// -------
/// (mean, cov) : arrays of shapes (n_weights,) and (n_weights, n_weights)
#[pyfunction]
#[pyo3(signature = (skills, selected, scale, combine = None))]
pub fn full_transfer<'py>(
    py: Python<'py>,
    skills: &Bound<'py, PyAny>,
    selected: &Bound<'py, PyAny>,
    scale: f64,
    combine: Option<&Bound<'py, PyAny>>,
) -> PyResult<Init<'py>> {
    let combine = match combine {
        None => Combine::Mixture,
        Some(c) => {
            if let Ok(p) = c.extract::<u8>() {
                if p > 100 {
                    return Err(value_error(format!("combine = {p}: a blend is 0 to 100 %")));
                }
                Combine::Blend { percent: p }
            } else {
                match c.extract::<String>().as_deref() {
                    Ok("mixture") => Combine::Mixture,
                    Ok("average") => Combine::Average,
                    _ => {
                        return Err(value_error(
                            "combine must be \"mixture\", \"average\" or a percentage 0-100",
                        ));
                    }
                }
            }
        }
    };
    let how = Start::Full {
        selected: selected_of(selected)?,
        scale: finite(scale, "scale", true)?,
        combine,
    };
    run(py, skills, how)
}

/// The baseline without transfer: ``(lambda mu_N + (1 - lambda) mu_r, scale I)``, ``mu_N`` the
/// mean over the whole library, ``lambda`` the basis value at phase 0 relative to its largest,
/// ``mu_r`` (shape ``(n_weights,)``) random parameters drawn by the caller.
///
/// Returns
/// -------
/// (mean, cov) : arrays of shapes (n_weights,) and (n_weights, n_weights)
#[pyfunction]
pub fn baseline_start<'py>(
    py: Python<'py>,
    skills: &Bound<'py, PyAny>,
    mu_r: &Bound<'py, PyAny>,
    scale: f64,
) -> PyResult<Init<'py>> {
    let (list, _, _) = library(skills)?;
    let d = list[0].borrow(py).shaped().mean().len();
    let mu_r = floats(mu_r, "mu_r", &[Dim::Is("n_weights", d)], Values::Finite)?.data;
    let how = Start::Baseline {
        mu_r,
        scale: finite(scale, "scale", true)?,
    };
    run(py, skills, how)
}
