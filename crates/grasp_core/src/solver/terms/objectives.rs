//! The residual rows of the secondary objectives inside the solution space
//! (paper sections 4 and 5); the settings are [`Objective`] and the criteria
//! reported with every solution [`Criteria`] (re-exported here, where they were
//! first published).
//!
//! Once the contact constraints hold, the configuration is moved within the
//! solution space to optimise
//!
//! * **joint margin** — the normalised distance of every joint to its limits,
//!   `m_j = min(q_j − lo_j, hi_j − q_j) / (hi_j − lo_j) ∈ [0, ½]`. The residual
//!   per joint is `√w · d_j⁴` with `d_j = (q_j − mid_j) / (½ range_j)`, so the cost
//!   `w Σ d_j⁸` weighs the joints nearest a limit most (a smooth stand-in for
//!   maximising the smallest margin).
//! * **finger force** — the largest force finger `f` can press along its
//!   contact normal with joint torques `|τ_d| <= effort_d`: with the DOF
//!   Jacobian `J_d` of the contact point, `τ = Jᵀ(−F n)` gives
//!   `F_max = min_d effort_d / |J_d · n|`. The residual per finger DOF is
//!   `√w · s_d²` with `s_d = F_ref (J_d · n) / effort_d`, `F_ref` = 10 N,
//!   pushing every `|J_d · n| / effort_d` down. Its derivative needs the
//!   derivative of the Jacobian: for joints `c` (axis `a_c` through `o_c`) and `k`
//!   of the chain, `∂(a_c × (p − o_c))/∂q_k` is `(a_k × a_c) × (p − o_c) +
//!   a_c × (a_k × (p − o_c))` when `k` is before `c` (it turns `a_c`, `o_c` and
//!   `p` together) and `a_c × ∂p/∂q_k` otherwise; the wrist rotation turns
//!   everything: `∂(J_d · n)/∂ω = J_d × n`.
//!
//! `J_d · n` is the same for the point on the segment axis and the surface
//! point `r` further along `−n`, since `(a × n) · n = 0`.

use nalgebra::Vector3;

use crate::model::contact::GraspType;
use crate::model::hand::Hand;
use crate::model::kinematics::{finger_state, FingerState};
use crate::problem::grasp_problem::GraspProblem;
use crate::solver::layout::{Layout, State};
use crate::solver::normal_equations::{add_row, NormalEquations};

pub use crate::options::Objective;
pub use crate::report::criteria::{criteria, Criteria};

/// Reference force (N) that makes the force residuals dimensionless.
pub(crate) const FORCE_REFERENCE: f64 = 10.0;

/// Adds the objective residuals at `x` to `out`; returns their `Σ r²`.
pub(crate) fn add_objectives(
    hand: &Hand,
    problem: &GraspProblem,
    layout: &Layout,
    x: &State,
    objective: Objective,
    out: &mut NormalEquations,
    state: &mut FingerState,
) -> f64 {
    let mut cost = 0.0;
    let n = layout.n_vars;
    if objective.joint_margin > 0.0 {
        let sw = objective.joint_margin.sqrt();
        for j in hand.joints() {
            let Some(c) = j.coupling else { continue };
            if layout.frozen[c.dof]
                || !j.lower.is_finite()
                || !j.upper.is_finite()
                || j.upper <= j.lower
            {
                continue;
            }
            let half = 0.5 * (j.upper - j.lower);
            let d = (j.value(&x.q) - (0.5 * j.upper + 0.5 * j.lower)) / half;
            let var = layout.dof_var[c.dof];
            let r = sw * d.powi(4);
            let jac = sw * 4.0 * d.powi(3) * c.multiplier / half;
            out.jtj[var * n + var] += jac * jac;
            out.jtr[var] += jac * r;
            cost += r * r;
        }
    }
    if objective.force > 0.0 {
        let sw = objective.force.sqrt();
        for (ci, contact) in problem.contacts.iter().enumerate() {
            cost += add_force_rows(hand, layout, x, ci, contact, sw, out, state);
        }
    }
    cost
}

/// The force residuals of one contact; see the module doc.
#[allow(clippy::too_many_arguments)]
fn add_force_rows(
    hand: &Hand,
    layout: &Layout,
    x: &State,
    ci: usize,
    contact: &crate::model::contact::Contact,
    sw: f64,
    out: &mut NormalEquations,
    st: &mut FingerState,
) -> f64 {
    let finger = &hand.fingers()[contact.finger];
    finger_state(hand, finger, &x.wrist, &x.q, st);
    let cc = &layout.contact_cols[ci];
    let n = contact.normal.into_inner();
    let local = match contact.grasp {
        GraspType::Pinch => {
            finger.spec.segment_start + finger.geometry.axis.into_inner() * x.slides[ci]
        }
        GraspType::Precision => finger.spec.segment_end,
    };
    let p = st.point(&local);
    let u = st.direction(&finger.geometry.axis.into_inner());
    let nd = finger.dofs.len();
    let mut cost = 0.0;
    // Only in the refinement phase, once per contact: small and short-lived.
    let mut row = vec![0.0; cc.vars.len()];
    let mut djd = vec![Vector3::zeros(); nd];
    for d in 0..nd {
        let effort = hand.joints()[hand.dofs()[finger.dofs[d]].joint].effort;
        if effort <= 0.0 || layout.frozen[finger.dofs[d]] {
            continue;
        }
        // J_d and its derivatives, summed over the joints driven by DOF d.
        let mut jd = Vector3::zeros();
        djd.fill(Vector3::zeros());
        let mut djd_slide = Vector3::zeros();
        for (ic, c) in st.columns.iter().enumerate().filter(|(_, c)| c.local == d) {
            let lever = p - c.origin_w;
            if c.rotational {
                jd += c.axis_w.cross(&lever) * c.multiplier;
                djd_slide += c.axis_w.cross(&u) * c.multiplier;
            } else {
                jd += c.axis_w * c.multiplier;
            }
            for (ik, k) in st.columns.iter().enumerate() {
                let dv = if ik < ic {
                    if !k.rotational {
                        Vector3::zeros()
                    } else if c.rotational {
                        k.axis_w.cross(&c.axis_w).cross(&lever)
                            + c.axis_w.cross(&k.axis_w.cross(&lever))
                    } else {
                        k.axis_w.cross(&c.axis_w)
                    }
                } else if c.rotational {
                    let dp = if k.rotational {
                        k.axis_w.cross(&(p - k.origin_w))
                    } else {
                        k.axis_w
                    };
                    c.axis_w.cross(&dp)
                } else {
                    Vector3::zeros()
                };
                djd[k.local] += dv * (c.multiplier * k.multiplier);
            }
        }
        let s = FORCE_REFERENCE * jd.dot(&n) / effort;
        let r = sw * s * s;
        let scale = sw * 2.0 * s * FORCE_REFERENCE / effort;
        row.fill(0.0);
        for (k, &slot) in cc.dof_slot.iter().enumerate() {
            row[slot] = scale * djd[k].dot(&n);
        }
        if let (Some(slot), GraspType::Pinch) = (cc.slide_slot, contact.grasp) {
            row[slot] = scale * djd_slide.dot(&n);
        }
        if let Some(w) = cc.wrist_slot {
            let jxn = jd.cross(&n);
            for a in 0..3 {
                row[w + 3 + a] = scale * jxn[a];
            }
        }
        cost += add_row(out, layout.n_vars, &cc.vars, &row, r);
    }
    cost
}
