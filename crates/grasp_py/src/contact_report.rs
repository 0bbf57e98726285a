//! `ContactReport`: the verification figures of one contact.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::option_error;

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

    /// Pickles by its fields, as in `Solution.to_dict()["contacts"]`.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyDict>,))> {
        let rebuild = slf.get_type().getattr("_from_dict")?;
        Ok((rebuild, (slf.get().to_dict(slf.py())?,)))
    }

    /// The report of the fields of `to_dict` (unpickling).
    #[staticmethod]
    #[pyo3(name = "_from_dict")]
    fn unpickle(d: &Bound<'_, PyDict>) -> PyResult<Self> {
        Self::from_dict(d)
    }
}

impl PyContactReport {
    /// A report from the fields of [`Self::to_dict`] (one contact of a
    /// solution dict).
    ///
    /// # Errors
    /// `OptionError` naming the solution dict for a missing field or an
    /// unknown grasp; the extraction's error for a value of the wrong kind.
    pub(crate) fn from_dict(c: &Bound<'_, PyDict>) -> PyResult<Self> {
        let field = |key: &'static str| -> PyResult<Bound<'_, PyAny>> {
            c.get_item(key)?.ok_or_else(|| {
                option_error("solution dict", format!("contact lacks '{key}'")).into()
            })
        };
        let grasp: String = field("grasp")?.extract()?;
        Ok(Self {
            finger: field("finger")?.extract()?,
            grasp: match grasp.as_str() {
                "pinch" => "pinch",
                "precision" => "precision",
                _ => {
                    return Err(
                        option_error("solution dict", format!("unknown grasp '{grasp}'")).into(),
                    )
                }
            },
            position_error: field("position_error")?.extract()?,
            axis_dot: field("axis_dot")?.extract()?,
            pad_dot: field("pad_dot")?.extract()?,
            slide: field("slide")?.extract()?,
            position_ok: field("position_ok")?.extract()?,
            orientation_ok: field("orientation_ok")?.extract()?,
            pad_ok: field("pad_ok")?.extract()?,
            ok: field("ok")?.extract()?,
        })
    }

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
