//! `squeeze`: argument handling around [`grasp_core::squeeze`].

use grasp_core::{GraspProblem, GraspType};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::conv::{isometry, rows3, vec_to_py};
use crate::hand::{dofs_from_mapping, PyHand};
use crate::run::run;

/// Joint values that press each contact `depth` metres further along its
/// inward normal, the wrist held (the squeeze of a grasp; see the stub).
#[pyfunction]
#[pyo3(
    signature = (hand, wrist, joints, points, normals, fingers, *, depth=0.003),
    text_signature = "(hand, wrist, joints, points, normals, fingers, *, depth=0.003)"
)]
#[allow(clippy::too_many_arguments, clippy::needless_pass_by_value)]
pub(crate) fn squeeze<'py>(
    py: Python<'py>,
    hand: &PyHand,
    wrist: &Bound<'py, PyAny>,
    joints: &Bound<'py, PyAny>,
    points: &Bound<'py, PyAny>,
    normals: &Bound<'py, PyAny>,
    fingers: Vec<String>,
    depth: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let x_wh = isometry(wrist, "wrist")?;
    let core = std::sync::Arc::clone(&hand.inner);
    let q = dofs_from_mapping(&core, joints, "joints", core.mid_configuration())?;
    let points = rows3(points, "points")?;
    let normals = rows3(normals, "normals")?;
    let result = run(py, {
        let core = std::sync::Arc::clone(&core);
        move || {
            let names: Vec<&str> = fingers.iter().map(String::as_str).collect();
            let problem = GraspProblem::new(&core, &points, &normals, &names, &[GraspType::Pinch])?;
            grasp_core::squeeze(&core, &problem, &x_wh, &q, depth)
        }
    })?;
    let values = core
        .joint_values(&result.dofs)
        .map_err(crate::errors::PyGraspError)?;
    let named = PyDict::new(py);
    for (name, value) in core.joint_names().into_iter().zip(values) {
        named.set_item(name, value)?;
    }
    let out = PyDict::new(py);
    out.set_item("joints", named)?;
    out.set_item("dofs", vec_to_py(py, &result.dofs))?;
    out.set_item("depths", vec_to_py(py, &result.depths))?;
    out.set_item("max_error", result.max_error)?;
    Ok(out)
}
