//! What the solver is asked, above the hand model and the collision scene:
//! the contacts of a grasp with their fingers and grasp types, the wrist
//! limits and held joints a problem carries, the reach bound that certifies
//! problems unreachable, the starting configurations, and the generated
//! problems with known answers of the tests and benchmarks.

pub mod generate;
pub(crate) mod grasp_problem;
pub(crate) mod initial;
pub mod reach;
pub mod squeeze;
pub mod wrist_limits;

pub use crate::model::contact::{Contact, GraspType};
pub use grasp_problem::{GraspProblem, MAX_COORDINATE, NORMAL_LENGTH_TOLERANCE};
