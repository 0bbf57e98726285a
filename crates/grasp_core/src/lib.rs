//! # `grasp_core`
//!
//! Hand configurations for precision and pinch grasps, after Borst, Fischer and
//! Hirzinger, "Calculating hand configurations for precision and pinch grasps"
//! (IROS 2002).
//!
//! Given a [`Hand`] (a URDF kinematic tree plus a [`FingerSpec`] per finger)
//! and a [`GraspProblem`] (contact points and outward normals in the world
//! frame, a finger and a [`GraspType`] per contact), [`solve()`] finds the wrist
//! pose `X_WH` (world ← URDF root link) and every joint value that realise the
//! grasp, or reports the best configuration found and why it fails.
//!
//! The method: the contact constraints (position, orientation, pad side) become
//! quadratic penalties, the joint limits and the slide of the virtual prismatic
//! joint exponential ones ([`penalty`]); their sum is minimised as nonlinear
//! least squares by Levenberg-Marquardt with analytic Jacobians (`kinematics`,
//! `residuals`), the penalties increasing stage by stage. Every answer is
//! re-checked by [`verify()`], independently of the penalty value, on the
//! configuration clamped into the joint limits.
//!
//! Units: metres and radians throughout.

pub mod batch;
mod boxes;
mod builtin;
pub mod collision;
pub mod error;
pub mod finger;
pub mod generate;
pub mod hand;
mod hand_construction;
mod initial;
mod kinematics;
mod lm;
pub mod objectives;
pub mod options;
pub mod penalty;
mod pool;
pub mod problem;
pub mod reach;
mod refine;
mod residuals;
mod schur;
pub mod sidecar;
pub mod solution;
mod solve;
pub mod squeeze;
pub mod transform;
mod turn_away;
pub mod urdf;
pub mod verify;
pub mod wrist_limits;

#[cfg(test)]
#[allow(unsafe_code)] // a `GlobalAlloc` that forwards to `System`, for the tests only
mod test_alloc;
#[cfg(test)]
mod test_jacobian;

pub use builtin::{DLR_HAND2_SIDECAR, DLR_HAND2_URDF};
pub use error::{Error, Result};
pub use finger::FingerSpec;
pub use hand::{Coupling, Dof, Finger, Hand, Joint, Link};
pub use hand_construction::MAX_LINKS;
pub use objectives::{Criteria, Objective};
pub use options::SolveOptions;
pub use problem::{Contact, GraspProblem, GraspType};
pub use reach::Unreachability;
pub use solution::{ContactReport, LimitViolation, Solution, Termination};
pub use solve::{solve, Initial, MAX_VARIABLES};
pub use squeeze::{squeeze, Squeeze};
pub use verify::{verify, verify_into, Verification};
pub use wrist_limits::{ApproachCone, WristBox};
