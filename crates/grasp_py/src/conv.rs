//! NumPy and Python values in and out, each checked once.
//!
//! Inputs are read through `PyArrayLike` (lists are accepted, other dtypes cast
//! to float64) and copied element by element into owned Rust values: nalgebra is
//! column-major and NumPy row-major, so memory is never reinterpreted. A
//! C-contiguous float64 ndarray, the common case, is copied in one go without
//! `PyArrayLike`'s borrow bookkeeping (the values and their order are the same).
//! Outputs are freshly allocated C-ordered float64 arrays.

use grasp_core::transform::isometry_from_rows;
use nalgebra::Isometry3;
use numpy::ndarray::Array2;
use numpy::{
    AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyArrayLikeDyn, PyArrayMethods,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;

use crate::errors::{option_error, shape_error, PyGraspError};

/// Reads any array-like of numbers as a float64 array, with its shape; the
/// values in C (row-major) order.
pub(crate) fn read_array(
    obj: &Bound<'_, PyAny>,
    what: &str,
    expected: &str,
) -> Result<(Vec<usize>, Vec<f64>), PyGraspError> {
    // Fast path: a C-contiguous, aligned, native float64 ndarray is one slice copy.
    // `to_vec` copies in memory order, which is C order only for C-contiguous arrays;
    // any other array (Fortran order, strided, unaligned) takes the general path.
    if let Ok(array) = obj.cast::<PyArrayDyn<f64>>() {
        if array.is_c_contiguous() {
            if let Ok(values) = array.to_vec() {
                return Ok((array.shape().to_vec(), values));
            }
        }
    }
    let array: PyArrayLikeDyn<'_, f64, AllowTypeChange> = obj.extract().map_err(|e| {
        shape_error(
            what,
            expected,
            format!("a value that is not an array of numbers ({e})"),
        )
    })?;
    let shape = array.shape().to_vec();
    let values = array.as_array().iter().copied().collect();
    Ok((shape, values))
}

/// A shape as NumPy prints it: `(3,)`, `(2, 4, 4)`.
pub(crate) fn shape_str(shape: &[usize]) -> String {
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

/// An `(n, 3)` array-like (points or normals), row by row.
///
/// # Errors
/// `ShapeError` naming `what` and the shape received.
pub(crate) fn rows3(obj: &Bound<'_, PyAny>, what: &str) -> Result<Vec<[f64; 3]>, PyGraspError> {
    // Fast path of `read_array` for a C-contiguous float64 `(n, 3)` ndarray:
    // its shape is checked in place, not copied.
    if let Ok(array) = obj.cast::<PyArrayDyn<f64>>() {
        if array.is_c_contiguous() && matches!(array.shape(), [_, 3]) {
            if let Ok(values) = array.to_vec() {
                return Ok(values.chunks_exact(3).map(|r| [r[0], r[1], r[2]]).collect());
            }
        }
    }
    let (shape, values) = read_array(obj, what, "(n, 3)")?;
    if shape.len() != 2 || shape[1] != 3 {
        return Err(shape_error(what, "(n, 3)", shape_str(&shape)));
    }
    Ok(values.chunks_exact(3).map(|r| [r[0], r[1], r[2]]).collect())
}

/// A rigid transform from a `(4, 4)` homogeneous matrix.
///
/// # Errors
/// `ShapeError` for another shape or a last row other than `(0, 0, 0, 1)`,
/// `NonFiniteError` for NaN or infinity, `OptionError` (naming `option`) when
/// the rotation block is not orthonormal with determinant +1.
pub(crate) fn isometry(
    obj: &Bound<'_, PyAny>,
    option: &'static str,
) -> Result<Isometry3<f64>, PyGraspError> {
    let (shape, m) = read_array(obj, option, "(4, 4)")?;
    let rows: [f64; 16] = m
        .try_into()
        .map_err(|_| shape_error(option, "(4, 4)", shape_str(&shape)))?;
    if shape != [4, 4] {
        return Err(shape_error(option, "(4, 4)", shape_str(&shape)));
    }
    isometry_from_rows(&rows, option).map_err(PyGraspError)
}

/// One value for every problem of a batch, or one value per problem.
#[derive(Debug, Clone)]
pub(crate) enum OneOrEach<T> {
    /// The same value for every problem.
    One(T),
    /// One value per problem, in problem order.
    Each(Vec<T>),
}

impl<T: Clone> OneOrEach<T> {
    /// `(shared, per problem)`: `One` as the shared value, `Each` as `b` values
    /// (`None` everywhere when absent).
    ///
    /// # Errors
    /// `ShapeError` naming `what` when `Each` has other than `b` values;
    /// `expected` describes the accepted shapes, e.g. `"(4, 4) or (B, 4, 4)"`,
    /// and `got` the received one.
    pub(crate) fn split(
        this: Option<Self>,
        b: usize,
        what: &str,
        expected: &str,
        got: impl Fn(usize) -> String,
    ) -> Result<(Option<T>, Vec<Option<T>>), PyGraspError> {
        match this {
            None => Ok((None, vec![None; b])),
            Some(Self::One(v)) => Ok((Some(v), vec![None; b])),
            Some(Self::Each(v)) if v.len() == b => Ok((None, v.into_iter().map(Some).collect())),
            Some(Self::Each(v)) => Err(shape_error(
                what,
                format!("{expected} with B = {b}, the number of problems"),
                got(v.len()),
            )),
        }
    }
}

/// A core error of problem `i` of a batch, its message naming the problem.
pub(crate) fn of_problem(e: grasp_core::Error, i: usize) -> grasp_core::Error {
    use grasp_core::Error as E;
    match e {
        E::NonFinite { what } => E::NonFinite {
            what: format!("{what} of problem {i}"),
        },
        E::InvalidOption { option, message } => E::InvalidOption {
            option,
            message: format!("problem {i}: {message}"),
        },
        other => other,
    }
}

/// A `(4, 4)` rigid transform for every problem, or a `(B, 4, 4)` stack of one
/// per problem (checked as [`isometry`]; errors of the stack name the problem,
/// as `option[i]`).
///
/// # Errors
/// As [`isometry`]; `ShapeError` for a shape other than `(4, 4)` or `(B, 4, 4)`.
pub(crate) fn isometries(
    obj: &Bound<'_, PyAny>,
    option: &'static str,
) -> Result<OneOrEach<Isometry3<f64>>, PyGraspError> {
    const EXPECTED: &str = "(4, 4) or (B, 4, 4)";
    let (shape, m) = read_array(obj, option, EXPECTED)?;
    let rows = |r: &[f64], what: &str| -> Result<Isometry3<f64>, PyGraspError> {
        let r: &[f64; 16] = r
            .try_into()
            .map_err(|_| shape_error(option, EXPECTED, shape_str(&shape)))?;
        isometry_from_rows(r, what).map_err(PyGraspError)
    };
    match shape.as_slice() {
        [4, 4] => Ok(OneOrEach::One(rows(&m, option)?)),
        [_, 4, 4] => m
            .chunks_exact(16)
            .enumerate()
            .map(|(i, r)| rows(r, &format!("{option}[{i}]")))
            .collect::<Result<_, _>>()
            .map(OneOrEach::Each),
        _ => Err(shape_error(option, EXPECTED, shape_str(&shape))),
    }
}

/// A rigid transform as a fresh C-ordered `(4, 4)` float64 array.
pub(crate) fn isometry_to_py<'py>(
    py: Python<'py>,
    x: &Isometry3<f64>,
) -> Bound<'py, PyArray2<f64>> {
    let h = x.to_homogeneous();
    Array2::from_shape_fn((4, 4), |(i, j)| h[(i, j)]).into_pyarray(py)
}

/// `(n, 3)` rows as a fresh float64 array.
pub(crate) fn rows3_to_py<'py>(py: Python<'py>, rows: &[[f64; 3]]) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((rows.len(), 3), |(i, j)| rows[i][j]).into_pyarray(py)
}

/// A vector as a fresh 1-D float64 array.
pub(crate) fn vec_to_py<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    v.to_vec().into_pyarray(py)
}

/// A non-negative integer argument (Python ints of any sign arrive here, so that a
/// negative one gives `OptionError` instead of pyo3's `OverflowError`).
///
/// # Errors
/// `OptionError` naming `what` for a value below 0 or above `u64::MAX`.
pub(crate) fn non_negative(value: i128, what: &'static str) -> Result<u64, PyGraspError> {
    u64::try_from(value).map_err(|_| {
        option_error(
            what,
            format!("must be an integer in [0, 2**64), got {value}"),
        )
    })
}

/// As [`non_negative`], for counts (`usize`).
///
/// # Errors
/// `OptionError` naming `what`.
pub(crate) fn count(value: i128, what: &'static str) -> Result<usize, PyGraspError> {
    usize::try_from(value)
        .map_err(|_| option_error(what, format!("must be an integer >= 0, got {value}")))
}

/// A 3-vector array-like.
///
/// # Errors
/// `ShapeError` naming `what` for another shape.
pub(crate) fn vec3(obj: &Bound<'_, PyAny>, what: &str) -> Result<[f64; 3], PyGraspError> {
    let (shape, values) = read_array(obj, what, "(3,)")?;
    <[f64; 3]>::try_from(values.as_slice())
        .ok()
        .filter(|_| shape == [3])
        .ok_or_else(|| shape_error(what, "(3,)", shape_str(&shape)))
}
