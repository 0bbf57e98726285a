//! The core's rigid-transform check for the Python package's own pose arguments
//! (`object_pose` of a plan, a scene's wrist), so that every (4, 4) pose is judged
//! by one rule: [`grasp_core::transform::isometry_from_rows`].

use grasp_core::transform::isometry_from_rows;
use pyo3::prelude::*;

use crate::conv::{read_array, shape_str};
use crate::errors::{shape_error, PyGraspError};

/// check_rigid_transform(x, name="transform")
/// --
///
/// Check that `x` is a (4, 4) rigid transform (translation in metres), by the rule
/// every pose argument of the solver follows; raise `ShapeError`, `NonFiniteError`
/// or `TransformError` naming `name` otherwise.
#[pyfunction]
#[pyo3(signature = (x, name = "transform"))]
pub(crate) fn check_rigid_transform(x: &Bound<'_, PyAny>, name: &str) -> PyResult<()> {
    let (shape, m) = read_array(x, name, "(4, 4)")?;
    if shape != [4, 4] {
        return Err(shape_error(name, "(4, 4)", shape_str(&shape)).into());
    }
    let rows: [f64; 16] = m
        .try_into()
        .map_err(|_| shape_error(name, "(4, 4)", shape_str(&shape)))?;
    isometry_from_rows(&rows, name).map_err(PyGraspError)?;
    Ok(())
}
