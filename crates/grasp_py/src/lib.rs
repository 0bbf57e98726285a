//! `pinchgrasp._core`: the Python bindings of [`grasp_core`].
//!
//! Thin by design: this crate converts types ([`conv`]), maps errors
//! ([`errors`]) and releases the GIL around every call into the core ([`run`]).
//! All maths lives in `grasp_core`. The public Python API is re-exported by the
//! `pinchgrasp` package; `_core` itself is private.

#![warn(missing_docs)]
// The doc comments of #[pyclass]/#[pymethods] items are Python docstrings (numpy style,
// Python names such as X_WH or n_dofs), not rustdoc: backticks would show up in `help()`.
#![allow(clippy::doc_markdown)]

mod batch;
mod collision;
mod constraints;
mod contacts;
mod conv;
mod errors;
mod finger;
mod generate;
mod hand;
mod mesh_file;
mod options;
mod run;
mod solution;
mod solve;

use pyo3::prelude::*;

/// Hand configurations for precision and pinch grasps (Rust core).
#[pymodule(gil_used = false)]
mod _core {
    #[pymodule_export]
    use super::batch::{solve_batch, PyBatchResult};
    #[pymodule_export]
    use super::collision::{PyCollision, PyCollisionMesh};
    #[pymodule_export]
    use super::contacts::{contact_sets, contact_wrenches, ferrari_canny, hull_epsilon};
    #[pymodule_export]
    use super::errors::{
        CancelledError, FingerSpecError, HandFileError, HandTreeError, InternalError,
        JointLimitsError, JointValueError, MeshError, MimicError, NonFiniteError, NormalError,
        OptionError, PinchGraspError, RepeatedFingerError, ShapeError, SidecarError,
        TransformError, UnknownNameError, UrdfError,
    };
    #[pymodule_export]
    use super::finger::PyFingerSpec;
    #[pymodule_export]
    use super::generate::generate_problem;
    #[pymodule_export]
    use super::hand::PyHand;
    #[pymodule_export]
    use super::mesh_file::read_mesh;
    #[pymodule_export]
    use super::options::PySolveOptions;
    #[pymodule_export]
    use super::solution::{PyContactReport, PySolution};
    #[pymodule_export]
    use super::solve::solve;

    use pyo3::prelude::*;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))
    }
}
