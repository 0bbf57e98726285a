//! `FingerSpec`: the contact geometry of one finger, in its distal link's frame.

use nalgebra::Vector3;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::conv::{rows3, vec3};
use crate::errors::shape_error;

/// Contact geometry of one finger, in the frame of its distal link.
///
/// The distal link is a cylinder of radius `radius` around the segment from
/// `segment[0]` to `segment[1]`, capped by a sphere of that radius centred on
/// `segment[1]` (the fingertip). `pad` points from the segment to the palmar
/// side. All vectors are in the frame of `link`; lengths in metres.
#[pyclass(name = "FingerSpec", module = "pinchgrasp", frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PyFingerSpec {
    pub(crate) inner: grasp_core::FingerSpec,
}

fn tuple3(v: &Vector3<f64>) -> (f64, f64, f64) {
    (v.x, v.y, v.z)
}

#[pymethods]
impl PyFingerSpec {
    #[new]
    #[pyo3(signature = (name, link, segment, pad, radius))]
    fn new(
        name: String,
        link: String,
        segment: &Bound<'_, PyAny>,
        pad: &Bound<'_, PyAny>,
        radius: f64,
    ) -> PyResult<Self> {
        let ends = rows3(segment, "segment")?;
        let [start, end] = ends.as_slice() else {
            return Err(shape_error(
                "segment",
                "(2, 3): start and end",
                format!("({}, 3)", ends.len()),
            )
            .into());
        };
        Ok(Self {
            inner: grasp_core::FingerSpec::new(
                name,
                link,
                Vector3::from(*start),
                Vector3::from(*end),
                Vector3::from(vec3(pad, "pad")?),
                radius,
            ),
        })
    }

    /// Unique finger name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// Name of the URDF link (the distal link) the segment is fixed to.
    #[getter]
    fn link(&self) -> &str {
        &self.inner.link
    }

    /// `(start, end)` of the distal segment, link frame, metres; `end` is the tip-sphere centre.
    #[getter]
    fn segment(&self) -> ((f64, f64, f64), (f64, f64, f64)) {
        (
            tuple3(&self.inner.segment_start),
            tuple3(&self.inner.segment_end),
        )
    }

    /// Palmar (pad) direction, link frame; only its part perpendicular to the segment is used.
    #[getter]
    fn pad(&self) -> (f64, f64, f64) {
        tuple3(&self.inner.pad)
    }

    /// Fingertip sphere and distal cylinder radius, metres.
    #[getter]
    fn radius(&self) -> f64 {
        self.inner.radius
    }

    /// Pickles by its constructor arguments (link frame, m).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let s = slf.get();
        let args = (
            s.name().to_owned(),
            s.link().to_owned(),
            s.segment(),
            s.pad(),
            s.radius(),
        );
        (slf.get_type(), args).into_pyobject(slf.py())
    }

    fn __repr__(&self) -> String {
        let s = &self.inner;
        format!(
            "FingerSpec(name={:?}, link={:?}, segment=({:?}, {:?}), pad={:?}, radius={:?})",
            s.name,
            s.link,
            tuple3(&s.segment_start),
            tuple3(&s.segment_end),
            tuple3(&s.pad),
            s.radius
        )
    }
}
