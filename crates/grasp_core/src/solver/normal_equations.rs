//! The normal equations `JᵀJ δ = −Jᵀr` that every residual term adds its rows
//! to, and the penalty weights of one continuation stage.

use crate::options::Objective;

/// Penalty weights of one continuation stage.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Weights {
    /// `pᵉ`, equality weight.
    pub(crate) equality: f64,
    /// `pᵇ`, bound sharpness.
    pub(crate) sharpness: f64,
    /// Secondary objectives (zero while the constraints are being met).
    pub(crate) objective: Objective,
    /// Weight of the collision-avoidance rows (0: off), like `equality`.
    pub(crate) collision: f64,
    /// Whether the exponential terms of the slide and joint bounds are added;
    /// false when the caller keeps those unknowns inside their boxes itself
    /// (the refinement's active set, see [`crate::solver::boxes`]).
    pub(crate) variable_bounds: bool,
}

/// The normal equations at a point: `JᵀJ` (row-major, lower triangle) and `Jᵀr`.
#[derive(Debug, Clone)]
pub(crate) struct NormalEquations {
    pub(crate) jtj: Vec<f64>,
    pub(crate) jtr: Vec<f64>,
    pub(crate) cost: f64,
    /// The contacts are within (1.5×) their tolerances: worth a verification.
    pub(crate) near_feasible: bool,
}

impl NormalEquations {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            jtj: vec![0.0; n * n],
            jtr: vec![0.0; n],
            cost: 0.0,
            near_feasible: false,
        }
    }

    /// Back to the values of [`NormalEquations::new`] of the same size.
    pub(crate) fn reset(&mut self) {
        self.jtj.fill(0.0);
        self.jtr.fill(0.0);
        self.cost = 0.0;
        self.near_feasible = false;
    }
}

/// Adds one residual `r` with Jacobian row `vals` over the ascending columns
/// `cols` (inside the envelope); returns `r²`.
pub(crate) fn add_row(
    out: &mut NormalEquations,
    n: usize,
    cols: &[usize],
    vals: &[f64],
    r: f64,
) -> f64 {
    for (a, (&va, &ca)) in vals.iter().zip(cols).enumerate() {
        if va == 0.0 {
            continue;
        }
        out.jtr[ca] += va * r;
        let target = &mut out.jtj[ca * n..=ca * n + ca];
        for (&vb, &cb) in vals[..=a].iter().zip(&cols[..=a]) {
            target[cb] += va * vb;
        }
    }
    r * r
}
