//! The one error type of the core.
//!
//! Every variant is misuse or malformed input (a wrong shape, a NaN, an unknown
//! name, a broken URDF). A grasp that cannot be realised is *not* an error: it is
//! a [`crate::Solution`] with `feasible == false` and a reason.

use thiserror::Error;

/// Result alias of the core.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong before or around a solve.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Error {
    /// The URDF text is not well-formed XML or not a `<robot>`.
    #[error("malformed URDF: {message}")]
    MalformedUrdf {
        /// What is wrong and where (line:column when known).
        message: String,
    },
    /// The URDF's links and joints do not form a tree.
    #[error("invalid kinematic tree: {message}")]
    InvalidTree {
        /// What is wrong (missing link, cycle, several roots, ...).
        message: String,
    },
    /// A joint's limits are not usable (lower > upper, NaN).
    #[error("invalid limits on joint '{joint}': lower {lower} > upper {upper} or not finite")]
    InvalidJointLimits {
        /// URDF joint name.
        joint: String,
        /// Lower limit (rad or m).
        lower: f64,
        /// Upper limit (rad or m).
        upper: f64,
    },
    /// A `<mimic>` element names a joint that does not exist or is unusable.
    #[error("joint '{joint}' mimics '{target}': {message}")]
    InvalidMimic {
        /// The mimicking joint.
        joint: String,
        /// The joint it names.
        target: String,
        /// Why it is unusable.
        message: String,
    },
    /// A finger specification is unusable.
    #[error("finger '{finger}': {message}")]
    InvalidFinger {
        /// Finger name.
        finger: String,
        /// Why it is unusable.
        message: String,
    },
    /// A hand sidecar file (TOML) could not be read.
    #[error("malformed hand sidecar: {message}")]
    MalformedSidecar {
        /// What is wrong.
        message: String,
    },
    /// Input arrays of the wrong size.
    #[error("shape mismatch for {what}: expected {expected}, got {got}")]
    ShapeMismatch {
        /// Which argument.
        what: String,
        /// The expected shape, e.g. `(n, 3)`.
        expected: String,
        /// The shape received.
        got: String,
    },
    /// A NaN or infinite number where a finite one is needed.
    #[error("non-finite value in {what}")]
    NonFinite {
        /// Which argument.
        what: String,
    },
    /// A contact normal that is zero (or too short to normalise).
    #[error("contact {index}: normal has length {norm}, must be a unit vector")]
    InvalidNormal {
        /// Contact index.
        index: usize,
        /// The normal's length.
        norm: f64,
    },
    /// A name that the hand does not know.
    #[error("unknown {kind} '{name}'; known: {known}")]
    UnknownName {
        /// "finger", "joint" or "link".
        kind: &'static str,
        /// The name given.
        name: String,
        /// The names that exist, comma separated.
        known: String,
    },
    /// A finger named for two contacts.
    #[error("finger '{finger}' is given for more than one contact")]
    RepeatedFinger {
        /// Finger name.
        finger: String,
    },
    /// An invalid option value.
    #[error("invalid option {option}: {message}")]
    InvalidOption {
        /// Option name.
        option: &'static str,
        /// Why it is invalid.
        message: String,
    },
    /// A matrix that is not a rigid transform.
    #[error("{what} is not a rigid transform: {message}")]
    InvalidTransform {
        /// Which argument.
        what: String,
        /// What is wrong.
        message: String,
    },
    /// Joint values that contradict each other through a mimic coupling.
    #[error("conflicting joint values: {message}")]
    ConflictingJointValues {
        /// Which joints disagree, and by how much.
        message: String,
    },
    /// The batch was cancelled before this problem started.
    #[error("cancelled before this problem was started")]
    Cancelled,
    /// A triangle mesh that cannot be used (no triangle, bad index, unreadable file).
    #[error("mesh '{name}': {message}")]
    InvalidMesh {
        /// The mesh's name or file.
        name: String,
        /// What is wrong.
        message: String,
    },
    /// Reading a file failed.
    #[error("cannot read {path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// The OS error text.
        message: String,
    },
}
