//! The hand model, the lowest layer above the crate's shared vocabulary
//! (errors, options, penalties, transforms): URDF parsing, the finger
//! specifications of a sidecar, the kinematic tree built from both with its
//! forward kinematics and Jacobians, and the built-in DLR Hand II.

pub(crate) mod builtin;
pub(crate) mod contact;
pub mod finger;
pub mod hand;
pub(crate) mod hand_construction;
pub(crate) mod kinematics;
pub mod sidecar;
pub mod urdf;
