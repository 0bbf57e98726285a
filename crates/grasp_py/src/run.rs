//! The one way into the core: detach from the interpreter, run, catch panics, map errors.

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::prelude::*;

use crate::errors::{InternalError, PyGraspError};

/// Runs `f` with the GIL released (other Python threads run meanwhile).
///
/// A panic inside `f` becomes [`InternalError`] instead of a `PanicException`;
/// a [`grasp_core::Error`] becomes its `PinchGraspError` subclass.
///
/// # Errors
/// As described above.
pub(crate) fn run<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> grasp_core::Result<T> + Send,
{
    let outcome = py.detach(|| catch_unwind(AssertUnwindSafe(f)));
    match outcome {
        Ok(result) => result.map_err(|e| PyGraspError(e).into()),
        Err(payload) => {
            let detail = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic payload".to_owned());
            Err(InternalError::new_err(format!(
                "internal error in pinchgrasp (please report): {detail}"
            )))
        }
    }
}
