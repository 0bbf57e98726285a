//! The Python exception hierarchy, mirroring [`grasp_core::Error`].
//!
//! Guide: every core error variant has its own subclass of [`PinchGraspError`],
//! which subclasses `ValueError` (every variant is bad input). A panic caught in
//! the core becomes [`InternalError`]. "No grasp found" is never an exception: it
//! is a `Solution` with `feasible == False`.
//!
//! The orphan rule forbids `From<grasp_core::Error> for PyErr` here, so the local
//! newtype [`PyGraspError`] carries the conversion.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::PyErr;

create_exception!(
    pinchgrasp,
    PinchGraspError,
    PyValueError,
    "Base class of every pinchgrasp error (a subclass of ValueError)."
);
create_exception!(
    pinchgrasp,
    UrdfError,
    PinchGraspError,
    "The URDF text is not well-formed XML or not a <robot>."
);
create_exception!(
    pinchgrasp,
    HandTreeError,
    PinchGraspError,
    "The URDF's links and joints do not form a tree (missing link, cycle, several roots, ...)."
);
create_exception!(
    pinchgrasp,
    JointLimitsError,
    PinchGraspError,
    "A joint's limits are unusable (lower > upper, or not finite)."
);
create_exception!(
    pinchgrasp,
    MimicError,
    PinchGraspError,
    "A <mimic> element names a joint that does not exist or cannot be followed."
);
create_exception!(
    pinchgrasp,
    FingerSpecError,
    PinchGraspError,
    "A finger specification is unusable (missing link, zero-length segment, bad pad, ...)."
);
create_exception!(
    pinchgrasp,
    SidecarError,
    PinchGraspError,
    "A hand sidecar (TOML finger specs) is malformed or could not be found."
);
create_exception!(
    pinchgrasp,
    ShapeError,
    PinchGraspError,
    "An input array or list has the wrong shape or length."
);
create_exception!(
    pinchgrasp,
    NonFiniteError,
    PinchGraspError,
    "A NaN or infinite number where a finite one is needed."
);
create_exception!(
    pinchgrasp,
    NormalError,
    PinchGraspError,
    "A contact normal that is not a unit vector (zero or far from length 1)."
);
create_exception!(
    pinchgrasp,
    MeshError,
    PinchGraspError,
    "A triangle mesh that cannot be used (no triangle, bad index, unreadable file)."
);
create_exception!(
    pinchgrasp,
    UnknownNameError,
    PinchGraspError,
    "A finger, joint, link, grasp type or hand name that is not known."
);
create_exception!(
    pinchgrasp,
    RepeatedFingerError,
    PinchGraspError,
    "One finger named for more than one contact."
);
create_exception!(
    pinchgrasp,
    OptionError,
    PinchGraspError,
    "An invalid option or argument value (bad tolerance, non-rigid wrist transform, ...)."
);
create_exception!(
    pinchgrasp,
    HandFileError,
    PinchGraspError,
    "A hand file (URDF or sidecar) could not be read."
);
create_exception!(
    pinchgrasp,
    TransformError,
    PinchGraspError,
    "A (4, 4) matrix that is not a rigid transform (last row, orthonormal rotation, det +1)."
);
create_exception!(
    pinchgrasp,
    JointValueError,
    PinchGraspError,
    "Joint values that contradict each other through a mimic coupling."
);
create_exception!(
    pinchgrasp,
    CancelledError,
    PinchGraspError,
    "The batch was cancelled (Ctrl-C) before this problem started."
);
create_exception!(
    pinchgrasp,
    MissingDependencyError,
    PinchGraspError,
    "An optional package that this feature needs is not installed; the message names the extra."
);
create_exception!(
    pinchgrasp,
    InternalError,
    PinchGraspError,
    "A bug in pinchgrasp (a caught Rust panic); please report it."
);

/// A core error on its way to Python.
#[derive(Debug)]
pub(crate) struct PyGraspError(pub(crate) grasp_core::Error);

impl From<grasp_core::Error> for PyGraspError {
    fn from(e: grasp_core::Error) -> Self {
        Self(e)
    }
}

impl From<PyGraspError> for PyErr {
    fn from(e: PyGraspError) -> Self {
        use grasp_core::Error as E;
        let message = e.0.to_string();
        match e.0 {
            E::MalformedUrdf { .. } => UrdfError::new_err(message),
            E::InvalidTree { .. } => HandTreeError::new_err(message),
            E::InvalidJointLimits { .. } => JointLimitsError::new_err(message),
            E::InvalidMimic { .. } => MimicError::new_err(message),
            E::InvalidFinger { .. } => FingerSpecError::new_err(message),
            E::MalformedSidecar { .. } => SidecarError::new_err(message),
            E::ShapeMismatch { .. } => ShapeError::new_err(message),
            E::NonFinite { .. } => NonFiniteError::new_err(message),
            E::InvalidNormal { .. } => NormalError::new_err(message),
            E::UnknownName { .. } => UnknownNameError::new_err(message),
            E::RepeatedFinger { .. } => RepeatedFingerError::new_err(message),
            E::InvalidOption { .. } => OptionError::new_err(message),
            E::Io { .. } => HandFileError::new_err(message),
            E::InvalidTransform { .. } => TransformError::new_err(message),
            E::ConflictingJointValues { .. } => JointValueError::new_err(message),
            E::Cancelled => CancelledError::new_err(message),
            E::InvalidMesh { .. } => MeshError::new_err(message),
            // `Error` is non-exhaustive: a variant added later still maps to the base class.
            _ => PinchGraspError::new_err(message),
        }
    }
}

/// Shorthand for the binding's own checks: a [`grasp_core::Error::ShapeMismatch`].
pub(crate) fn shape_error(
    what: &str,
    expected: impl Into<String>,
    got: impl Into<String>,
) -> PyGraspError {
    PyGraspError(grasp_core::Error::ShapeMismatch {
        what: what.to_owned(),
        expected: expected.into(),
        got: got.into(),
    })
}

/// Shorthand: a [`grasp_core::Error::InvalidOption`].
pub(crate) fn option_error(option: &'static str, message: impl Into<String>) -> PyGraspError {
    PyGraspError(grasp_core::Error::InvalidOption {
        option,
        message: message.into(),
    })
}
