//! The penalty rows of a problem's wrist box and approach cone (exponential
//! bound terms, like the joint limits').

use crate::penalty::bound_residual;
use crate::problem::grasp_problem::GraspProblem;
use crate::solver::layout::{Layout, State};
use crate::solver::normal_equations::{add_row, NormalEquations};

/// Adds the wrist box and cone terms at `x`; returns their `Σ r²`.
pub(crate) fn add_wrist_terms(
    problem: &GraspProblem,
    layout: &Layout,
    x: &State,
    kappa: f64,
    cap: f64,
    scale: f64,
    out: &mut NormalEquations,
) -> f64 {
    if !layout.wrist_free {
        return 0.0;
    }
    let n = layout.n_vars;
    let w = layout.wrist_var;
    let mut cost = 0.0;
    if let Some(b) = &problem.wrist_box {
        let t = x.wrist.translation.vector;
        let inv = 1.0 / scale;
        for k in 0..3 {
            for (g, slope) in [
                ((t[k] - b.upper[k]) * inv, inv),
                ((b.lower[k] - t[k]) * inv, -inv),
            ] {
                let (r, dr) = bound_residual(g, kappa, cap);
                cost += add_row(out, n, &[w + k], &[dr * slope], r);
            }
        }
    }
    if let Some(c) = &problem.approach {
        let a_w = x.wrist.rotation * c.hand_axis.into_inner();
        let g = c.max_angle.cos() - a_w.dot(&c.direction);
        let (r, dr) = bound_residual(g, kappa, cap);
        let dg = -a_w.cross(&c.direction);
        let cols = [w + 3, w + 4, w + 5];
        cost += add_row(out, n, &cols, &[dr * dg.x, dr * dg.y, dr * dg.z], r);
    }
    cost
}
