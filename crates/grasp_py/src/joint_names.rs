//! The joint names a hand and its solutions share.

use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyTuple;

/// Joint names (a hand's movable joints, topological order, or a `from_dict`'s),
/// with their Python strings, made on the first `Solution.joints` read and then
/// reused by every solution sharing the names.
pub(crate) struct JointNames {
    pub(crate) text: Vec<String>,
    py: PyOnceLock<Py<PyTuple>>,
}

impl JointNames {
    pub(crate) fn new(text: Vec<String>) -> Self {
        Self {
            text,
            py: PyOnceLock::new(),
        }
    }

    /// The names as a tuple of Python strings.
    pub(crate) fn py<'py>(&self, py: Python<'py>) -> PyResult<&Bound<'py, PyTuple>> {
        self.py
            .get_or_try_init(py, || PyTuple::new(py, &self.text).map(Bound::unbind))
            .map(|t| t.bind(py))
    }
}

impl std::fmt::Debug for JointNames {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.text.fmt(f)
    }
}
