//! A hand's collision model as the Python `Hand` exposes it: built once and
//! cached, and its shapes as dicts.

use std::sync::{Arc, OnceLock};

use grasp_core::collision::{HandCollision, ShapeKind};
use grasp_core::Hand;
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::conv::{isometry_to_py, rows3_to_py, vec_to_py};
use crate::run::run;

/// The hand's collision model, built on first use and cached in `cache` (the
/// Hand's).
pub(crate) fn hand_model(
    py: Python<'_>,
    hand: &Arc<Hand>,
    cache: &OnceLock<Arc<HandCollision>>,
) -> PyResult<Arc<HandCollision>> {
    if let Some(m) = cache.get() {
        return Ok(Arc::clone(m));
    }
    let core = Arc::clone(hand);
    let model = Arc::new(run(py, move || HandCollision::new(&core))?);
    Ok(Arc::clone(cache.get_or_init(|| model)))
}

/// The hand's collision shapes as dicts (see `Hand.link_shapes` in the stubs).
pub(crate) fn link_shapes<'py>(
    py: Python<'py>,
    hand: &Hand,
    model: &HandCollision,
) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    for s in model.shapes() {
        let d = PyDict::new(py);
        d.set_item("link", &hand.links()[s.link].name)?;
        d.set_item("origin", isometry_to_py(py, &s.origin))?;
        d.set_item("fallback", s.fallback)?;
        match &s.kind {
            ShapeKind::Box { size } => {
                d.set_item("kind", "box")?;
                d.set_item("size", vec_to_py(py, size.as_slice()))?;
            }
            ShapeKind::Cylinder { radius, length } => {
                d.set_item("kind", "cylinder")?;
                d.set_item("radius", *radius)?;
                d.set_item("length", *length)?;
            }
            ShapeKind::Sphere { radius } => {
                d.set_item("kind", "sphere")?;
                d.set_item("radius", *radius)?;
            }
            ShapeKind::Capsule { a, b, radius } => {
                d.set_item("kind", "capsule")?;
                d.set_item("a", vec_to_py(py, a.as_slice()))?;
                d.set_item("b", vec_to_py(py, b.as_slice()))?;
                d.set_item("radius", *radius)?;
            }
            ShapeKind::Convex { vertices, faces } => {
                d.set_item("kind", "convex")?;
                let rows: Vec<[f64; 3]> = vertices.iter().map(|v| [v.x, v.y, v.z]).collect();
                d.set_item("vertices", rows3_to_py(py, &rows))?;
                let f: Vec<Vec<i64>> = faces
                    .iter()
                    .map(|t| t.iter().map(|&i| i64::from(i)).collect())
                    .collect();
                d.set_item(
                    "faces",
                    PyArray2::from_vec2(py, &f)
                        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?,
                )?;
            }
        }
        out.append(d)?;
    }
    Ok(out)
}
