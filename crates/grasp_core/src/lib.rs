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
//! least squares by Levenberg-Marquardt with analytic Jacobians
//! (`model/kinematics.rs`, `solver/evaluator.rs`), the penalties increasing
//! stage by stage. Every answer is re-checked by [`verify()`], independently of
//! the penalty value, on the configuration clamped into the joint limits.
//!
//! The source folders are the crate's layers, each importing only from those
//! below it: `model/` (the hand), `collision/`, `problem/`, `report/` (the
//! verification and the solution) and `solver/`, over the shared vocabulary at
//! the root (errors, options, penalties, transforms); `docs/layers.md` draws
//! them. The public paths are the re-exports below.
//!
//! Units: metres and radians throughout.

pub mod collision;
pub mod error;
mod model;
pub mod options;
pub mod penalty;
pub mod planning;
pub mod problem;
mod report;
mod solver;
pub mod transform;

#[cfg(test)]
#[allow(unsafe_code)] // a `GlobalAlloc` that forwards to `System`, for the tests only
mod test_alloc;
#[cfg(test)]
mod test_jacobian;

pub use collision::infer;
pub use model::{finger, hand, sidecar, urdf};
pub use problem::{generate, reach, wrist_limits};
pub use report::{solution, verify};
pub use solver::batch;
pub use solver::terms::objectives;

pub use error::{Error, Result};
pub use model::builtin::{DLR_HAND2_SIDECAR, DLR_HAND2_URDF};
pub use model::contact::{Contact, GraspType};
pub use model::finger::FingerSpec;
pub use model::hand::{Coupling, Dof, Finger, Hand, Joint, Link};
pub use model::hand_construction::MAX_LINKS;
pub use options::{Objective, SolveOptions};
pub use problem::initial::Initial;
pub use problem::reach::Unreachability;
pub use problem::squeeze::{squeeze, Squeeze};
pub use problem::wrist_limits::{ApproachCone, WristBox};
pub use problem::GraspProblem;
pub use report::criteria::Criteria;
pub use report::solution::{Solution, Termination};
pub use report::verify::{verify, verify_into, ContactReport, LimitViolation, Verification};
pub use solver::solve::{solve, MAX_VARIABLES};
pub use solver::starts::first_start;
