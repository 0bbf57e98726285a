//! Solver settings, with documented defaults.

use std::time::Duration;

use crate::error::{Error, Result};

/// Settings of the penalty Levenberg-Marquardt solve and its verification.
///
/// Residuals are made dimensionless by the tolerances, so a residual of 1 is
/// an error equal to its tolerance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveOptions {
    /// Largest accepted distance between an offset contact and where the finger
    /// puts it (m). Default 1e-3. Smaller is stricter and slower.
    pub position_tolerance: f64,
    /// Pinch: largest accepted `|axis · n|` (cosine of the angle between the
    /// distal segment and the contact plane). Default 0.02.
    pub orientation_tolerance: f64,
    /// Precision: largest accepted `axis · n` (0: the tip approaches from
    /// the outside of the tangent plane). Default 0.0.
    pub precision_max_axis_dot: f64,
    /// Pinch: `pad · n` must be below this for the pad to face the object, in
    /// `(−1, 1]`. Default 0.0.
    pub pad_max_dot: f64,
    /// Margin that the pad and axis penalties aim inside their bounds in the
    /// first stage; it shrinks as `1 / pᵇ` in later ones. Default 0.1.
    pub direction_margin: f64,
    /// Before solving, look for a proof that the contacts are out of reach
    /// ([`crate::problem::reach`]) and return at once when there is one. Default true.
    pub precheck_reach: bool,
    /// Restarts after the first start when it does not verify. Default 40.
    pub max_restarts: usize,
    /// LM iterations per start, all penalty stages together. Default 60: a start
    /// that has not verified by then rarely does, and a fresh start is cheaper.
    pub max_iterations: usize,
    /// A start is abandoned when, after its first stage, a contact is further
    /// than this many `position_tolerance`s away. Default 5; `inf` never abandons.
    pub abandon_error: f64,
    /// LM iterations in one penalty stage before the penalties grow, at most
    /// (the first stage also ends once its cost levels off: two accepted steps
    /// in a row each lowering it by under 1 %). Default 40.
    pub stage_iterations: usize,
    /// Penalty stages per start. Default 8.
    pub max_stages: usize,
    /// Initial weight of the equality penalties (paper's `p^e`). Default 0.1: the
    /// first stage then lets the joint-limit and direction terms shape the
    /// configuration before the contacts pull hard (fewer starts end in a
    /// local minimum; `python benchmarks/solve_targets.py` measures it).
    pub penalty_initial: f64,
    /// Factor by which `p^e` grows per stage. Default 10.
    pub penalty_growth: f64,
    /// Initial sharpness of the exponential bound penalties (paper's `p^b`,
    /// per unit of normalised violation). Default 15: on 1000 generated
    /// problems per set, against 20 (both with `lambda_initial` 0.3), median
    /// LM iterations LEAP four-finger precision 9 → 8, DLR Hand II 13 → 11,
    /// DLR four-finger pinch 16 → 14 (90th percentile 81 → 75), and no set of
    /// the DLR, Allegro, LEAP, Ability, Shadow and Barrett hands worse in its
    /// median or verified share; 10 lowered the medians further but raised
    /// the DLR four-finger pinch's 90th percentile to 90.
    pub sharpness_initial: f64,
    /// Factor by which `p^b` grows per stage. Default 3.
    pub sharpness_growth: f64,
    /// Cap on a bound penalty's exponent; past it the residual grows linearly,
    /// so a far-out joint cannot overflow. Default 30.
    pub exponent_cap: f64,
    /// Initial LM damping, relative to the diagonal (also its floor when a
    /// penalty stage begins). Default 0.3: a damped first step overshoots the
    /// exponential bound terms less, so fewer steps are rejected. On 1000
    /// generated problems per set (`benchmarks/common.py`), against 1e-3,
    /// median LM iterations per solve: LEAP four-finger precision 12 → 9,
    /// Allegro 7 → 5, DLR Hand II 15 → 13, DLR four-finger pinch 20 → 16,
    /// two-finger pinch 11 → 8; every problem still verified, the share
    /// within two starts within ±0.003, the 90th percentile of iterations
    /// within ±3 (Ability four-finger precision the one set slightly worse:
    /// mean 16.1 → 16.9 iterations).
    pub lambda_initial: f64,
    /// Secondary objectives optimised once the constraints hold (paper sections
    /// 4-5); all zero by default (the first verified configuration is returned).
    pub objective: crate::Objective,
    /// Iterations (step, projection, check) of the objective refinement. Default 500.
    pub refine_iterations: usize,
    /// With an objective: how many verified starts are refined before the one
    /// with the best objective is returned (the solution space can hold
    /// several local optima). After the first, the starts do not depend on the
    /// seed or the caller's start (the solver's own heuristic when the caller
    /// gave one, then random ones from a fixed stream), so that calls from
    /// different seeds or starts compare their optimum with the same others.
    /// Default 1: the first refined answer, the local optimum nearest the
    /// start (paper section 4).
    pub objective_starts: usize,
    /// Wall-clock budget for the whole solve; `None` for none. A budget makes
    /// the result depend on machine speed. Default `None`.
    pub time_budget: Option<Duration>,
}

impl Default for SolveOptions {
    fn default() -> Self {
        Self {
            position_tolerance: 1e-3,
            orientation_tolerance: 0.02,
            precision_max_axis_dot: 0.0,
            pad_max_dot: 0.0,
            direction_margin: 0.1,
            precheck_reach: true,
            max_restarts: 40,
            max_iterations: 60,
            abandon_error: 5.0,
            stage_iterations: 40,
            max_stages: 8,
            penalty_initial: 0.1,
            penalty_growth: 10.0,
            sharpness_initial: 15.0,
            sharpness_growth: 3.0,
            exponent_cap: 30.0,
            lambda_initial: 0.3,
            objective: crate::Objective::default(),
            refine_iterations: 500,
            objective_starts: 1,
            time_budget: None,
        }
    }
}

impl SolveOptions {
    /// Sets [`SolveOptions::position_tolerance`].
    ///
    /// # Panics
    /// When `tol` is not finite and positive.
    #[must_use]
    pub fn with_position_tolerance(mut self, tol: f64) -> Self {
        assert!(
            tol.is_finite() && tol > 0.0,
            "position tolerance must be > 0"
        );
        self.position_tolerance = tol;
        self
    }

    /// Sets [`SolveOptions::max_restarts`].
    #[must_use]
    pub fn with_max_restarts(mut self, n: usize) -> Self {
        self.max_restarts = n;
        self
    }

    /// Sets [`SolveOptions::time_budget`].
    #[must_use]
    pub fn with_time_budget(mut self, budget: Option<Duration>) -> Self {
        self.time_budget = budget;
        self
    }

    /// Checks every field, for options built field by field (as from Python).
    ///
    /// # Errors
    /// [`Error::InvalidOption`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("position_tolerance", self.position_tolerance),
            ("orientation_tolerance", self.orientation_tolerance),
            ("penalty_initial", self.penalty_initial),
            ("sharpness_initial", self.sharpness_initial),
            ("exponent_cap", self.exponent_cap),
            ("lambda_initial", self.lambda_initial),
        ];
        for (option, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::InvalidOption {
                    option,
                    message: format!("must be finite and > 0, got {v}"),
                });
            }
        }
        for (option, v) in [
            ("penalty_growth", self.penalty_growth),
            ("sharpness_growth", self.sharpness_growth),
        ] {
            if !(v.is_finite() && v >= 1.0) {
                return Err(Error::InvalidOption {
                    option,
                    message: format!("must be finite and >= 1, got {v}"),
                });
            }
        }
        for (option, v) in [
            ("precision_max_axis_dot", self.precision_max_axis_dot),
            ("pad_max_dot", self.pad_max_dot),
            ("direction_margin", self.direction_margin),
        ] {
            if !(v.is_finite() && (-1.0..=1.0).contains(&v)) {
                return Err(Error::InvalidOption {
                    option,
                    message: format!("must be in [-1, 1], got {v}"),
                });
            }
        }
        if self.pad_max_dot <= -1.0 {
            return Err(Error::InvalidOption {
                option: "pad_max_dot",
                message: format!(
                    "must be above -1 (pad · n < {} never holds), got {}",
                    self.pad_max_dot, self.pad_max_dot
                ),
            });
        }
        for (option, v) in [
            ("objective.joint_margin", self.objective.joint_margin),
            ("objective.force", self.objective.force),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::InvalidOption {
                    option,
                    message: format!("must be finite and >= 0, got {v}"),
                });
            }
        }
        if self.abandon_error.is_nan() || self.abandon_error <= 1.0 {
            return Err(Error::InvalidOption {
                option: "abandon_error",
                message: format!("must be > 1 (or inf), got {}", self.abandon_error),
            });
        }
        if self.objective_starts == 0 {
            return Err(Error::InvalidOption {
                option: "objective_starts",
                message: "must be >= 1".into(),
            });
        }
        if self.max_iterations == 0 || self.stage_iterations == 0 || self.max_stages == 0 {
            return Err(Error::InvalidOption {
                option: "max_iterations",
                message: "iteration and stage counts must be >= 1".into(),
            });
        }
        Ok(())
    }
}

/// Weights of the secondary objectives; all zero: constraints only.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Objective {
    /// Weight of the joint-margin objective (0: off).
    pub joint_margin: f64,
    /// Weight of the finger-force objective (0: off).
    pub force: f64,
}

impl Objective {
    /// True when no objective is active.
    #[must_use]
    pub fn is_none(&self) -> bool {
        self.joint_margin == 0.0 && self.force == 0.0
    }
}
