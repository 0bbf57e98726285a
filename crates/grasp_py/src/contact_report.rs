//! `ContactReport`: the verification figures of one contact.

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The verification figures of one contact (from the configuration clamped into the limits).
#[pyclass(name = "ContactReport", module = "pinchgrasp", frozen, get_all)]
#[derive(Debug, Clone)]
#[allow(clippy::struct_excessive_bools)] // one flag per verified condition, as in the Python API
pub(crate) struct PyContactReport {
    /// Finger name.
    pub(crate) finger: String,
    /// "pinch" or "precision".
    pub(crate) grasp: &'static str,
    /// Distance (m) from the offset contact to the segment (pinch) or tip-sphere centre (precision).
    pub(crate) position_error: f64,
    /// axis . n: distal segment direction against the contact normal.
    pub(crate) axis_dot: f64,
    /// pad . n (pinch: must be below `pad_max_dot`).
    pub(crate) pad_dot: f64,
    /// Distance along the segment from its start to the contact (m); None for precision.
    pub(crate) slide: Option<f64>,
    /// Position within tolerance.
    pub(crate) position_ok: bool,
    /// Orientation condition holds.
    pub(crate) orientation_ok: bool,
    /// Pinch: the pad faces the object (always True for precision).
    pub(crate) pad_ok: bool,
    /// Every condition holds.
    pub(crate) ok: bool,
}

#[pymethods]
impl PyContactReport {
    fn __repr__(&self) -> String {
        format!(
            "ContactReport(finger={:?}, grasp={:?}, position_error={:.3} mm, axis_dot={:.4}, \
             pad_dot={:.4}, ok={})",
            self.finger,
            self.grasp,
            self.position_error * 1e3,
            self.axis_dot,
            self.pad_dot,
            if self.ok { "True" } else { "False" }
        )
    }
}

impl PyContactReport {
    pub(crate) fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("finger", &self.finger)?;
        d.set_item("grasp", self.grasp)?;
        d.set_item("position_error", self.position_error)?;
        d.set_item("axis_dot", self.axis_dot)?;
        d.set_item("pad_dot", self.pad_dot)?;
        d.set_item("slide", self.slide)?;
        d.set_item("position_ok", self.position_ok)?;
        d.set_item("orientation_ok", self.orientation_ok)?;
        d.set_item("pad_ok", self.pad_ok)?;
        d.set_item("ok", self.ok)?;
        Ok(d)
    }
}
