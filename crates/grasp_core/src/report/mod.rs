//! What a solve reports, below the solver that fills it: the independent
//! verification of a configuration and the solution with its per-contact
//! reports.

pub(crate) mod criteria;
pub mod solution;
pub mod verify;
