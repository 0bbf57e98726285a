//! The wrist and joint constraints of `solve` and `solve_batch`: the keyword
//! arguments `wrist_box`, `approach`, `hold` and `rest`, read here once for both
//! (`fixed_wrist` is read by [`crate::conv::isometry`] and
//! [`crate::conv::isometries`]).

use std::collections::HashMap;

use grasp_core::{ApproachCone, WristBox};
use nalgebra::Vector3;
use pyo3::prelude::*;

use crate::conv::{of_problem, read_array, shape_str, vec3, OneOrEach};
use crate::errors::{shape_error, PyGraspError};

/// The items of a tuple or list argument of `n` parts.
fn parts<'py>(
    obj: &Bound<'py, PyAny>,
    what: &str,
    n: usize,
    expected: &str,
) -> Result<Vec<Bound<'py, PyAny>>, PyGraspError> {
    let items: Option<Vec<Bound<'py, PyAny>>> = obj
        .try_iter()
        .ok()
        .and_then(|it| it.collect::<PyResult<_>>().ok());
    match items {
        Some(v) if v.len() == n => Ok(v),
        Some(v) => Err(shape_error(what, expected, format!("{} items", v.len()))),
        None => Err(shape_error(what, expected, "not a sequence")),
    }
}

/// `wrist_box=(lower, upper)`: corners of the box of the wrist origin (world
/// frame, m), each `(3,)` (every problem) or `(B, 3)` (one box per problem).
///
/// # Errors
/// `ShapeError` for another form, `NonFiniteError` for NaN or infinity,
/// `OptionError` for a lower corner above the upper one (naming the problem).
pub(crate) fn wrist_boxes(obj: &Bound<'_, PyAny>) -> Result<OneOrEach<WristBox>, PyGraspError> {
    const EXPECTED: &str = "(lower, upper), each of shape (3,) or (B, 3)";
    let corners = parts(obj, "wrist_box", 2, EXPECTED)?;
    let (lo_shape, lo) = read_array(&corners[0], "wrist_box lower", "(3,) or (B, 3)")?;
    let (hi_shape, hi) = read_array(&corners[1], "wrist_box upper", "(3,) or (B, 3)")?;
    if lo_shape != hi_shape || !matches!(lo_shape.as_slice(), [3] | [_, 3]) {
        return Err(shape_error(
            "wrist_box",
            EXPECTED,
            format!(
                "lower {} and upper {}",
                shape_str(&lo_shape),
                shape_str(&hi_shape)
            ),
        ));
    }
    let one = |l: &[f64], h: &[f64]| {
        WristBox::new(Vector3::from_row_slice(l), Vector3::from_row_slice(h))
    };
    if lo_shape.len() == 1 {
        return Ok(OneOrEach::One(one(&lo, &hi)?));
    }
    lo.chunks_exact(3)
        .zip(hi.chunks_exact(3))
        .enumerate()
        .map(|(i, (l, h))| one(l, h).map_err(|e| PyGraspError(of_problem(e, i))))
        .collect::<Result<_, _>>()
        .map(OneOrEach::Each)
}

/// `wrist_box=(lower, upper)` of a single solve: each corner `(3,)`.
///
/// # Errors
/// As [`wrist_boxes`], and `ShapeError` for corners of shape `(B, 3)`.
pub(crate) fn wrist_box(obj: &Bound<'_, PyAny>) -> Result<WristBox, PyGraspError> {
    match wrist_boxes(obj)? {
        OneOrEach::One(b) => Ok(b),
        OneOrEach::Each(v) => Err(shape_error(
            "wrist_box",
            "(lower, upper), each of shape (3,)",
            format!("lower and upper ({}, 3)", v.len()),
        )),
    }
}

/// `approach=(hand_axis, direction, max_angle)`: the hand axis (hand frame)
/// within `max_angle` (rad) of the world direction.
///
/// # Errors
/// `ShapeError` for another form, `NonFiniteError` for NaN or infinity,
/// `OptionError` for a zero axis or an angle outside `[0, pi]`.
pub(crate) fn approach(obj: &Bound<'_, PyAny>) -> Result<ApproachCone, PyGraspError> {
    const EXPECTED: &str = "(hand_axis (3,), direction (3,), max_angle)";
    let p = parts(obj, "approach", 3, EXPECTED)?;
    let axis = vec3(&p[0], "approach hand_axis")?;
    let direction = vec3(&p[1], "approach direction")?;
    let (shape, angle) = read_array(&p[2], "approach max_angle", "a number")?;
    match (shape.as_slice(), angle.as_slice()) {
        ([], &[angle]) => Ok(ApproachCone::new(
            Vector3::from(axis),
            Vector3::from(direction),
            angle,
        )?),
        _ => Err(shape_error(
            "approach max_angle",
            "a number",
            shape_str(&shape),
        )),
    }
}

/// `hold` or `rest`: joint name -> value (rad or m), sorted by name (the core
/// receives them in one order whatever the dict's).
pub(crate) fn joint_values(m: Option<HashMap<String, f64>>) -> Vec<(String, f64)> {
    let mut v: Vec<(String, f64)> = m.unwrap_or_default().into_iter().collect();
    v.sort_by(|a, b| a.0.cmp(&b.0));
    v
}

/// `(name, value)` pairs borrowed from owned ones.
pub(crate) fn named(v: &[(String, f64)]) -> Vec<(&str, f64)> {
    v.iter().map(|(n, x)| (n.as_str(), *x)).collect()
}
