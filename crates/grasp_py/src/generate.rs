//! `generate_problem`: seeded test problems with known answers, from [`grasp_core::generate`].

use std::sync::Arc;

use grasp_core::generate::{reachable as gen_reachable, unreachable as gen_unreachable};
use grasp_core::Error;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::conv::{isometry_to_py, non_negative, rows3_to_py};
use crate::errors::{shape_error, PyGraspError};
use crate::hand::PyHand;
use crate::run::run;
use crate::solve::GraspArg;

/// A generated problem as a dict (see the stub for the keys).
#[pyfunction]
#[pyo3(
    signature = (hand, fingers, grasp=GraspArg::default(), *, seed=0, reachable=true),
    text_signature = "(hand, fingers, grasp='pinch', *, seed=0, reachable=True)"
)]
#[allow(clippy::needless_pass_by_value)]
pub(crate) fn generate_problem<'py>(
    py: Python<'py>,
    hand: &PyHand,
    fingers: Vec<String>,
    grasp: GraspArg,
    seed: i128,
    reachable: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let seed = non_negative(seed, "seed")?;
    let core = Arc::clone(&hand.inner);
    let mut indices = Vec::with_capacity(fingers.len());
    for name in &fingers {
        let i = core.finger_index(name).map_err(PyGraspError)?;
        if indices.contains(&i) {
            return Err(PyGraspError(Error::RepeatedFinger {
                finger: name.clone(),
            })
            .into());
        }
        indices.push(i);
    }
    if indices.is_empty() || (!reachable && indices.len() < 2) {
        let need = if reachable { 1 } else { 2 };
        return Err(shape_error(
            "fingers",
            format!("at least {need} finger names"),
            format!("{} names", indices.len()),
        )
        .into());
    }
    let mut grasp = grasp.types()?;
    if grasp.len() == 1 {
        grasp = vec![grasp[0]; indices.len()];
    } else if grasp.len() != indices.len() {
        return Err(shape_error(
            "grasp",
            format!("1 or {} grasp types", indices.len()),
            format!("{}", grasp.len()),
        )
        .into());
    }
    let (g, joints) = {
        let grasp = grasp.clone();
        let core = Arc::clone(&core);
        run(py, move || {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let g = if reachable {
                gen_reachable(&core, &indices, &grasp, &mut rng)?
            } else {
                gen_unreachable(&core, &indices, &grasp, &mut rng)?
            };
            let joints = core.joint_values(&g.dofs)?;
            Ok((g, joints))
        })?
    };
    let d = PyDict::new(py);
    d.set_item("points", rows3_to_py(py, &g.points))?;
    d.set_item("normals", rows3_to_py(py, &g.normals))?;
    d.set_item("fingers", fingers)?;
    d.set_item(
        "grasp",
        grasp.iter().map(|t| t.as_str()).collect::<Vec<_>>(),
    )?;
    if reachable {
        d.set_item("wrist", isometry_to_py(py, &g.wrist))?;
        let jd = PyDict::new(py);
        for (name, value) in core.joint_names().into_iter().zip(joints) {
            jd.set_item(name, value)?;
        }
        d.set_item("joints", jd)?;
    }
    Ok(d)
}
