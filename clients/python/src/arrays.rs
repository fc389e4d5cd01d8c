//! numpy arrays in and out: every array argument is checked for its dtype, shape and values here,
//! and refused with a `ValueError` that names the argument, the shape it has and the one expected.

use numpy::prelude::*;
use numpy::{PyArray1, PyArrayDyn};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyInt;

/// One axis of an expected shape: its name, and its length when it is fixed.
#[derive(Debug, Clone, Copy)]
pub enum Dim {
    /// Any length.
    Any(&'static str),
    /// Exactly this length.
    Is(&'static str, usize),
}

/// What values an array may hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Values {
    /// Finite numbers only.
    Finite,
    /// Finite numbers or NaN (a failed evaluation); never an infinity.
    FiniteOrNan,
}

/// A checked array: its values in C order and its shape.
#[derive(Debug, Clone)]
pub struct Floats {
    /// The values, row-major.
    pub data: Vec<f64>,
    /// The shape.
    pub shape: Vec<usize>,
}

/// `(5, 2)`, `(5,)`.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// `(n_steps, n_dims) = (*, 3)`, or `(n_steps,)` when no axis is fixed.
pub fn expected_text(dims: &[Dim]) -> String {
    let names: Vec<&str> = dims
        .iter()
        .map(|d| match d {
            Dim::Any(n) | Dim::Is(n, _) => *n,
        })
        .collect();
    let names = if names.len() == 1 {
        format!("({},)", names[0])
    } else {
        format!("({})", names.join(", "))
    };
    if dims.iter().all(|d| matches!(d, Dim::Any(_))) {
        return names;
    }
    let lens: Vec<String> = dims
        .iter()
        .map(|d| match d {
            Dim::Any(_) => "*".to_string(),
            Dim::Is(_, n) => n.to_string(),
        })
        .collect();
    let lens = if lens.len() == 1 {
        format!("({},)", lens[0])
    } else {
        format!("({})", lens.join(", "))
    };
    format!("{names} = {lens}")
}

/// A `ValueError` with this message.
pub fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// `obj` as a float64 array of shape `dims` (integer and floating dtypes are converted; lists and
/// other sequences too), its values checked by `values`.
///
/// # Errors
/// `ValueError` naming `name`: not numbers (ragged, objects, strings, complex), another number of
/// axes or another length of a fixed axis (its shape and the expected one), or a value that
/// `values` refuses (its index and value).
pub fn floats(
    obj: &Bound<'_, PyAny>,
    name: &str,
    dims: &[Dim],
    values: Values,
) -> PyResult<Floats> {
    let py = obj.py();
    let array = match obj.cast::<PyArrayDyn<f64>>() {
        Ok(a) => a.clone(),
        Err(_) => {
            let np = py.import("numpy")?;
            let any = np.call_method1("asarray", (obj,)).map_err(|e| {
                value_error(format!(
                    "{name} is not an array of numbers of shape {}: {e}",
                    expected_text(dims)
                ))
            })?;
            let dtype = any.getattr("dtype")?;
            let kind: String = dtype.getattr("kind")?.extract()?;
            if !matches!(kind.as_str(), "f" | "i" | "u") {
                let shape: Vec<usize> = any.getattr("shape")?.extract()?;
                return Err(value_error(format!(
                    "{name} has dtype {} and shape {}; expected float64 numbers of shape {}",
                    dtype.str()?,
                    shape_text(&shape),
                    expected_text(dims)
                )));
            }
            any.call_method1("astype", ("float64",))?
                .cast_into::<PyArrayDyn<f64>>()
                .map_err(|e| value_error(format!("{name}: {e}")))?
        }
    };
    let ro = array.readonly();
    let view = ro.as_array();
    let shape = view.shape().to_vec();
    let fits = shape.len() == dims.len()
        && shape.iter().zip(dims).all(|(&n, d)| match d {
            Dim::Any(_) => true,
            Dim::Is(_, m) => n == *m,
        });
    if !fits {
        return Err(value_error(format!(
            "{name} has shape {}; expected {}",
            shape_text(&shape),
            expected_text(dims)
        )));
    }
    let data: Vec<f64> = view.iter().copied().collect();
    let bad = data.iter().position(|v| match values {
        Values::Finite => !v.is_finite(),
        Values::FiniteOrNan => v.is_infinite(),
    });
    if let Some(i) = bad {
        return Err(value_error(format!(
            "{name}{} is {}; {name} (shape {}) must hold finite numbers{}",
            index_text(i, &shape),
            data[i],
            shape_text(&shape),
            if values == Values::FiniteOrNan {
                " or NaN (a failed evaluation)"
            } else {
                ""
            }
        )));
    }
    Ok(Floats { data, shape })
}

/// The multi-index `[i, j]` of the flat index `flat` in an array of `shape`.
fn index_text(flat: usize, shape: &[usize]) -> String {
    let mut rest = flat;
    let mut idx = vec![0; shape.len()];
    for (k, &n) in shape.iter().enumerate().rev() {
        if n > 0 {
            idx[k] = rest % n;
            rest /= n;
        }
    }
    format!(
        "[{}]",
        idx.iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// A finite float argument.
///
/// # Errors
/// `ValueError` naming `name` when it is not finite, or not `> 0` with `positive`.
pub fn finite(value: f64, name: &str, positive: bool) -> PyResult<f64> {
    if !value.is_finite() || (positive && value <= 0.0) {
        return Err(value_error(format!(
            "{name} is {value}; expected a finite number{}",
            if positive { " above 0" } else { "" }
        )));
    }
    Ok(value)
}

/// A size, count or seed argument as Python gave it: any int, negative or beyond 64 bits included,
/// so that [`Count::at_least`] and [`Count::seed`] refuse a bad one with a `ValueError` naming the
/// argument. (A `usize` or `u64` argument would raise `OverflowError` for a negative int.) What is
/// not an int at all is a `TypeError`, as for any other argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Count {
    /// An int from `-2**63` to `2**64 - 1`.
    Int(i128),
    /// An int beyond those bounds, below (`negative`) or above.
    Huge {
        /// Below `-2**63`.
        negative: bool,
    },
}

impl Count {
    /// The count `n` (an argument's default).
    pub const fn of(n: usize) -> Self {
        Self::Int(n as i128)
    }

    /// The value as a `usize` from `min` on.
    ///
    /// # Errors
    /// `ValueError` naming `name` when the int is below `min` or beyond `usize`.
    pub fn at_least(self, name: &str, min: usize) -> PyResult<usize> {
        let refuse = |shown: String| {
            value_error(format!(
                "{name} is {shown}; expected an integer from {min} to {}",
                usize::MAX
            ))
        };
        match self {
            Self::Int(v) => match usize::try_from(v) {
                Ok(n) if n >= min => Ok(n),
                _ => Err(refuse(v.to_string())),
            },
            Self::Huge { negative: true } => Err(refuse("below -2**63".into())),
            Self::Huge { negative: false } => Err(refuse("beyond 2**64 - 1".into())),
        }
    }

    /// The value as a seed, `0` to `2**64 - 1`.
    ///
    /// # Errors
    /// `ValueError` naming `name` when the int is negative or beyond 64 bits.
    pub fn seed(self, name: &str) -> PyResult<u64> {
        match self {
            Self::Int(v) => u64::try_from(v).ok(),
            Self::Huge { .. } => None,
        }
        .ok_or_else(|| {
            let shown = match self {
                Self::Int(v) => v.to_string(),
                Self::Huge { negative: true } => "below -2**63".into(),
                Self::Huge { negative: false } => "beyond 2**64 - 1".into(),
            };
            value_error(format!(
                "{name} is {shown}; expected a seed, an integer from 0 to 2**64 - 1"
            ))
        })
    }
}

impl<'a, 'py> FromPyObject<'a, 'py> for Count {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        if let Ok(v) = obj.extract::<i64>() {
            return Ok(Self::Int(i128::from(v)));
        }
        if let Ok(v) = obj.extract::<u64>() {
            return Ok(Self::Int(i128::from(v)));
        }
        if obj.is_instance_of::<PyInt>() {
            return Ok(Self::Huge {
                negative: obj.lt(0)?,
            });
        }
        Err(PyTypeError::new_err(format!(
            "expected an integer, not {}",
            obj.get_type().name()?
        )))
    }
}

/// `data` as a numpy array of `shape` (C order).
///
/// # Errors
/// Only when numpy cannot reshape (the lengths are the caller's: a bug).
pub fn to_numpy<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    PyArray1::from_vec(py, data).reshape(shape.to_vec())
}
