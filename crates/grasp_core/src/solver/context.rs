//! What every step of one solve reads and none changes: the hand, the
//! problem, the options, the variable layout and the deadline.

use crate::model::hand::Hand;
use crate::options::SolveOptions;
use crate::problem::grasp_problem::GraspProblem;
use crate::solver::layout::Layout;

/// The fixed context of a solve.
pub(crate) struct Context<'a> {
    /// When set, LM stages stop at this instant (the solve's time budget).
    pub(crate) deadline: Option<std::time::Instant>,
    pub(crate) hand: &'a Hand,
    pub(crate) problem: &'a GraspProblem,
    pub(crate) options: &'a SolveOptions,
    pub(crate) layout: &'a Layout,
}

#[cfg(test)]
impl<'a> Context<'a> {
    /// A context without a deadline, for tests.
    pub(crate) fn untimed(
        hand: &'a Hand,
        problem: &'a GraspProblem,
        options: &'a SolveOptions,
        layout: &'a Layout,
    ) -> Self {
        Self {
            deadline: None,
            hand,
            problem,
            options,
            layout,
        }
    }
}
