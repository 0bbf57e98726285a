//! The best answer of one start, as the search and the refinement pass it on.

use nalgebra::Isometry3;

use crate::collision::CollisionReport;
use crate::report::verify::Verification;

/// The best answer of one start.
#[derive(Clone)]
pub(crate) struct Candidate {
    pub(crate) verification: Verification,
    pub(crate) wrist: Isometry3<f64>,
    pub(crate) penalty: f64,
    /// `pᵇ` of the stage that produced it.
    pub(crate) sharpness: f64,
    pub(crate) violation: f64,
    /// The collision check of this configuration, when one was made (the
    /// answer's report then needs no second check).
    pub(crate) collisions: Option<CollisionReport>,
}
