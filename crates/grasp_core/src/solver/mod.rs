//! The solver, the top layer: the variables and normal equations of the
//! penalty least-squares problem, its residual terms, the Levenberg-Marquardt
//! iteration with its Schur-complement solve, and the multi-start search of
//! [`solve()`](crate::solve()) and the batch around it.

pub mod batch;
pub(crate) mod boxes;
pub(crate) mod candidate;
pub(crate) mod context;
pub(crate) mod evaluator;
pub(crate) mod layout;
pub(crate) mod lm;
pub(crate) mod normal_equations;
pub(crate) mod pool;
pub(crate) mod refine;
pub(crate) mod repair;
pub(crate) mod schur;
pub(crate) mod solve;
pub(crate) mod starts;
pub(crate) mod terms;
pub(crate) mod turn_away;
