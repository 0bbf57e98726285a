//! The residual terms that the evaluator sums into the normal equations,
//! besides the contact rows: secondary objectives, wrist limits and
//! collision avoidance.

pub(crate) mod avoidance;
pub mod objectives;
pub(crate) mod wrist;
