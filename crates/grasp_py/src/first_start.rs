//! `first_start`: argument handling around [`grasp_core::first_start`].

use std::sync::Arc;

use grasp_core::GraspProblem;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::conv::{isometry_to_py, rows3};
use crate::errors::PyGraspError;
use crate::hand::PyHand;
use crate::run::run;
use crate::solve::GraspArg;

/// The wrist `X_WH` and joint values of the first start `solve` tries given no
/// start (see the stub).
#[pyfunction]
#[pyo3(
    signature = (hand, points, normals, fingers, *, grasp=GraspArg::default()),
    text_signature = "(hand, points, normals, fingers, *, grasp='pinch')"
)]
#[allow(clippy::needless_pass_by_value)]
pub(crate) fn first_start<'py>(
    py: Python<'py>,
    hand: &PyHand,
    points: &Bound<'py, PyAny>,
    normals: &Bound<'py, PyAny>,
    fingers: Vec<String>,
    grasp: GraspArg,
) -> PyResult<Bound<'py, PyDict>> {
    let points = rows3(points, "points")?;
    let normals = rows3(normals, "normals")?;
    let grasp = grasp.types()?;
    let core = Arc::clone(&hand.inner);
    let (wrist, dofs) = run(py, {
        let core = Arc::clone(&core);
        move || {
            let names: Vec<&str> = fingers.iter().map(String::as_str).collect();
            let problem = GraspProblem::new(&core, &points, &normals, &names, &grasp)?;
            Ok(grasp_core::first_start(&core, &problem))
        }
    })?;
    let values = core.joint_values(&dofs).map_err(PyGraspError)?;
    let joints = PyDict::new(py);
    for (name, value) in core.joint_names().into_iter().zip(values) {
        joints.set_item(name, value)?;
    }
    let out = PyDict::new(py);
    out.set_item("wrist", isometry_to_py(py, &wrist))?;
    out.set_item("joints", joints)?;
    Ok(out)
}
