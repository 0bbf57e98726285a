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
mod collision_mesh;
mod constraints;
mod contact_report;
mod contacts;
mod conv;
mod errors;
mod finger;
mod first_start;
mod generate;
mod hand;
mod hand_shapes;
mod joint_names;
mod mesh_file;
mod options;
mod planning_constants;
mod run;
mod solution;
mod solve;
mod squeeze;
mod surface_cache;
mod transform;

use pyo3::prelude::*;

/// Hand configurations for precision and pinch grasps (Rust core).
#[pymodule(gil_used = false)]
mod _core {
    #[pymodule_export]
    use super::batch::{solve_batch, PyBatchResult};
    #[pymodule_export]
    use super::collision::PyCollision;
    #[pymodule_export]
    use super::collision_mesh::PyCollisionMesh;
    #[pymodule_export]
    use super::contact_report::PyContactReport;
    #[pymodule_export]
    use super::contacts::{
        contact_sets, contact_wrenches, ferrari_canny, hull_epsilon, surface_reference,
    };
    #[pymodule_export]
    use super::errors::{
        CancelledError, FingerSpecError, HandFileError, HandTreeError, InternalError,
        JointLimitsError, JointValueError, MeshError, MimicError, MissingDependencyError,
        NonFiniteError, NormalError, OptionError, PinchGraspError, RepeatedFingerError, ShapeError,
        SidecarError, TransformError, UnknownNameError, UrdfError,
    };
    #[pymodule_export]
    use super::finger::PyFingerSpec;
    #[pymodule_export]
    use super::first_start::first_start;
    #[pymodule_export]
    use super::generate::generate_problem;
    #[pymodule_export]
    use super::hand::PyHand;
    #[pymodule_export]
    use super::mesh_file::read_mesh;
    #[pymodule_export]
    use super::options::PySolveOptions;
    #[pymodule_export]
    use super::solution::PySolution;
    #[pymodule_export]
    use super::solve::solve;
    #[pymodule_export]
    use super::squeeze::squeeze;
    #[pymodule_export]
    use super::transform::check_rigid_transform;

    use pyo3::prelude::*;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        super::planning_constants::add(m)
    }
}
