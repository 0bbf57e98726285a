//! Residuals of the penalty objective (paper eq. 13 for pinch, eq. 16 for
//! precision contacts) and their analytic Jacobian, accumulated straight into
//! the normal equations `JᵀJ δ = −Jᵀr`.
//!
//! Unknowns `x = (δt, δω, q, l)`: the wrist translation and left rotation
//! increment (world frame), the hand DOF, and one slide `l_i ∈ [0, L]` per pinch
//! contact (the paper's virtual prismatic joint).
//!
//! Per pinch contact, with segment start `A`, unit axis `u`, pad `b` (world),
//! offset contact `c` and normal `n`:
//!
//! ```text
//! r_pos = √pᵉ (A + l u − c) / tol_pos            (3 rows, eq. 4)
//! r_ori = √pᵉ (u · n) / tol_ori                  (eq. 3)
//! r_pad = exp(pᵇ (b · n − pad_max + m_k) / 2)     (pad faces the object)
//! ```
//!
//! per precision contact, with tip centre `B`:
//!
//! ```text
//! r_pos  = √pᵉ (B − c) / tol_pos                     (eq. 15)
//! r_axis = exp(pᵇ (u · n − axis_max + m_k) / 2)       (eq. 14)
//! ```
//!
//! where `m_k = margin · pᵇ₀ / pᵇ` aims the early stages inside the bound and
//! vanishes as `pᵇ` grows; and per bounded DOF, mimic joint and slide the two terms of eq. 11 on the
//! violation normalised by the range (see [`crate::penalty`]). A contact's rows
//! touch only the wrist, its finger's DOF and its slide, so they are stored as
//! short dense rows with a column list (the block-arrow structure).

use nalgebra::{Isometry3, Vector3};

use crate::solver::terms::avoidance::{add_avoidance_rows, AvoidanceBuffers};

use crate::model::contact::GraspType;
use crate::model::hand::Hand;
use crate::model::kinematics::{finger_state, FingerState};
use crate::options::Objective;
use crate::penalty::bound_residual;
use crate::problem::grasp_problem::GraspProblem;
use crate::solver::context::Context;
use crate::solver::layout::{Layout, State, WRIST_VARS};
use crate::solver::normal_equations::{NormalEquations, Weights};
use crate::solver::terms::objectives::add_objectives;
use crate::solver::terms::wrist::add_wrist_terms;

const MAX_CONTACT_ROWS: usize = 5;
/// Exponent below which a bound term `exp(pᵇ g)` is treated as zero.
const NEGLIGIBLE_EXPONENT: f64 = -70.0;

/// Reusable buffers for evaluating residuals without allocating.
#[derive(Debug)]
pub(crate) struct Evaluator {
    state: FingerState,
    /// A contact's point, axis and pad Jacobian columns (world frame), one
    /// buffer of three parts of `max_dofs` each.
    cols: Vec<Vector3<f64>>,
    /// The most DOF of a finger (the length of each part of `cols`).
    max_dofs: usize,
    /// A contact's Jacobian rows by column: entry `[slot][k]` is row `k`'s
    /// value in column `vars[slot]` of its `ContactColumns` (rows as in
    /// `ContactPoint::r`).
    rows: Vec<[f64; MAX_CONTACT_ROWS]>,
    /// Per contact, its part of the last evaluation.
    contacts: Vec<ContactPoint>,
    /// The joint bound terms of the last evaluation (upper, lower per joint bound).
    bounds: Vec<Option<BoundValue>>,
    avoidance: AvoidanceBuffers,
    /// When set, [`Evaluator::evaluate`] also stores the equality rows here.
    pub(crate) record: Option<EqualityRows>,
}

/// The equality rows of the contacts (position, and the pad's orientation),
/// as one evaluation wrote them: residuals `c` and their dense Jacobian `a`
/// (`rows × n`, row-major), in the units of the evaluation's weights.
#[derive(Debug, Clone)]
pub(crate) struct EqualityRows {
    pub(crate) a: Vec<f64>,
    pub(crate) c: Vec<f64>,
    pub(crate) rows: usize,
}

impl EqualityRows {
    /// Room for every equality row of `problem` over `n` unknowns.
    pub(crate) fn new(problem: &GraspProblem, n: usize) -> Self {
        let most = 4 * problem.contacts.len();
        Self {
            a: vec![0.0; most * n],
            c: vec![0.0; most],
            rows: 0,
        }
    }

    /// Copies `other`'s rows into `self` (same problem and unknowns), without allocating.
    pub(crate) fn copy_from(&mut self, other: &Self) {
        self.a.copy_from_slice(&other.a);
        self.c.copy_from_slice(&other.c);
        self.rows = other.rows;
    }

    /// Appends the first `r.len()` rows of `block` (by column, as
    /// `Evaluator::rows`, over the columns `vars`).
    fn push(&mut self, n: usize, vars: &[usize], block: &[[f64; MAX_CONTACT_ROWS]], r: &[f64]) {
        for (k, &rk) in r.iter().enumerate() {
            let row = &mut self.a[self.rows * n..(self.rows + 1) * n];
            row.fill(0.0);
            for (&var, values) in vars.iter().zip(block) {
                row[var] = values[k];
            }
            self.c[self.rows] = rk;
            self.rows += 1;
        }
    }
}

impl Evaluator {
    pub(crate) fn new(hand: &Hand) -> Self {
        let max_dofs = hand.fingers.iter().map(|f| f.dofs.len()).max().unwrap_or(0);
        let max_cols = WRIST_VARS + max_dofs + 1;
        Self {
            state: FingerState::default(),
            cols: vec![Vector3::zeros(); 3 * max_dofs],
            max_dofs,
            rows: vec![[0.0; MAX_CONTACT_ROWS]; max_cols],
            contacts: Vec::new(),
            bounds: Vec::with_capacity(2 * hand.joints.len()),
            avoidance: AvoidanceBuffers::default(),
            record: None,
        }
    }

    /// Back to the state of [`Evaluator::new`] for the same hand, keeping the
    /// buffers: every value a new evaluator holds, and per contact of the last
    /// problem a default [`ContactPoint`] (what [`Evaluator::residuals`] gives
    /// a new evaluator before it reads any) that keeps its columns' buffer.
    pub(crate) fn reset(&mut self) {
        self.state.columns.clear();
        self.state.pose = Isometry3::identity();
        self.cols.fill(Vector3::zeros());
        self.rows.fill([0.0; MAX_CONTACT_ROWS]);
        for at in &mut self.contacts {
            let mut columns = std::mem::take(&mut at.state.columns);
            columns.clear();
            *at = ContactPoint::default();
            at.state.columns = columns;
        }
        self.bounds.clear();
        self.avoidance = AvoidanceBuffers::default();
        self.record = None;
    }

    /// Object probes within the avoidance margin at the last evaluation with
    /// avoidance rows (see `collision::avoid`).
    pub(crate) fn avoidance_probes(&self) -> usize {
        self.avoidance.probes_in_reach
    }

    /// The value `½ Σ r²` of the secondary objectives alone at `x` (`scratch` is overwritten).
    pub(crate) fn objective_value(
        &mut self,
        hand: &Hand,
        problem: &GraspProblem,
        layout: &Layout,
        x: &State,
        objective: Objective,
        scratch: &mut NormalEquations,
    ) -> f64 {
        0.5 * add_objectives(
            hand,
            problem,
            layout,
            x,
            objective,
            scratch,
            &mut self.state,
        )
    }

    /// Evaluates the objective at `x` into `out` (the normal equations and cost).
    pub(crate) fn evaluate(
        &mut self,
        ctx: &Context<'_>,
        x: &State,
        weights: Weights,
        out: &mut NormalEquations,
    ) {
        let Context {
            hand,
            problem,
            options,
            layout,
            ..
        } = *ctx;
        let mut cost = self.residuals(ctx, x, weights, out);
        self.complete(ctx, x, weights, out);
        cost += add_wrist_terms(
            problem,
            layout,
            x,
            weights.sharpness,
            options.exponent_cap,
            hand.scale,
            out,
        );
        if let (true, Some(avoid), Some(scene)) = (
            weights.collision > 0.0,
            &layout.avoidance,
            problem.collision.as_deref(),
        ) {
            let sw = weights.collision.sqrt() / options.position_tolerance;
            cost += add_avoidance_rows(
                hand,
                problem,
                scene,
                avoid,
                &x.wrist,
                &x.q,
                sw,
                &mut self.avoidance,
                out,
            );
        }
        if !weights.objective.is_none() {
            cost += add_objectives(
                hand,
                problem,
                layout,
                x,
                weights.objective,
                out,
                &mut self.state,
            );
        }
        out.cost = 0.5 * cost;
    }

    /// Like [`Evaluator::evaluate`], but when the objective has only the
    /// contact and bound terms (no wrist box or approach cone, avoidance rows,
    /// secondary objective or recorded rows) only `out.cost` and
    /// `out.near_feasible` are set, and true is returned: the normal equations
    /// then follow from [`Evaluator::complete`] with the same arguments, before
    /// any other evaluation (a rejected LM step never needs them). The cost is
    /// the same sum, in the same order.
    pub(crate) fn evaluate_cost(
        &mut self,
        ctx: &Context<'_>,
        x: &State,
        weights: Weights,
        out: &mut NormalEquations,
    ) -> bool {
        let (problem, layout) = (ctx.problem, ctx.layout);
        let wrist_terms =
            layout.wrist_free && (problem.wrist_box.is_some() || problem.approach.is_some());
        let avoidance = weights.collision > 0.0 && layout.avoidance.is_some();
        if wrist_terms || avoidance || !weights.objective.is_none() || self.record.is_some() {
            self.evaluate(ctx, x, weights, out);
            return false;
        }
        let cost = self.residuals(ctx, x, weights, out);
        out.cost = 0.5 * cost;
        true
    }

    /// The contact residuals and the slide and joint bound terms at `x`: sets
    /// `out.near_feasible`, keeps per contact its finger state and residuals
    /// and per bound term `(r, dr/dg)` for [`Evaluator::complete`], and
    /// returns their `Σ r²` (contacts in order, each with its slide bounds,
    /// then the joint bounds).
    fn residuals(
        &mut self,
        ctx: &Context<'_>,
        x: &State,
        weights: Weights,
        out: &mut NormalEquations,
    ) -> f64 {
        let Context {
            hand,
            problem,
            options,
            layout,
            ..
        } = *ctx;
        let mut cost = 0.0;
        let mut near = true;
        let sw_pos = weights.equality.sqrt() / options.position_tolerance;
        let sw_ori = weights.equality.sqrt() / options.orientation_tolerance;
        let (kappa, cap) = (weights.sharpness, options.exponent_cap);
        // The direction margin shrinks as the bounds sharpen, so that the bound
        // itself is the limit (isolated solutions on it stay reachable).
        let margin = options.direction_margin * options.sharpness_initial / kappa;
        if self.contacts.len() != problem.contacts.len() {
            self.contacts
                .resize_with(problem.contacts.len(), ContactPoint::default);
        }
        for ((ci, contact), at) in problem.contacts.iter().enumerate().zip(&mut self.contacts) {
            let finger = &hand.fingers[contact.finger];
            finger_state(hand, finger, &x.wrist, &x.q, &mut at.state);
            let nrm = contact.normal.into_inner();
            at.axis = at.state.direction(&finger.geometry.axis.into_inner());
            let (p, slide) = match contact.grasp {
                GraspType::Pinch => {
                    let l = x.slides[ci];
                    let local = finger.spec.segment_start + finger.geometry.axis.into_inner() * l;
                    (at.state.point(&local), Some(l))
                }
                GraspType::Precision => (at.state.point(&finger.spec.segment_end), None),
            };
            at.p = p;
            let err = p - contact.target;
            near &= err.norm() <= 1.5 * options.position_tolerance;
            for k in 0..3 {
                at.r[k] = sw_pos * err[k];
            }
            let axis_dot = at.axis.dot(&nrm);
            at.rows = match contact.grasp {
                GraspType::Pinch => {
                    // Orientation row 3: √pᵉ (u·n)/tol.
                    at.r[3] = sw_ori * axis_dot;
                    near &= axis_dot.abs() <= 1.5 * options.orientation_tolerance;
                    // Pad row 4: exp(pᵇ g / 2), g = b·n − pad_max + margin.
                    at.pad = at.state.direction(&finger.geometry.pad.into_inner());
                    let pad_dot = at.pad.dot(&nrm);
                    near &= pad_dot < options.pad_max_dot;
                    let g = pad_dot - options.pad_max_dot + margin;
                    (at.r[4], at.bound_dr) = bound_residual(g, kappa, cap);
                    5
                }
                GraspType::Precision => {
                    near &= axis_dot <= options.precision_max_axis_dot;
                    let g = axis_dot - options.precision_max_axis_dot + margin;
                    (at.r[3], at.bound_dr) = bound_residual(g, kappa, cap);
                    4
                }
            };
            for &rk in &at.r[..at.rows] {
                cost += rk * rk;
            }
            // Slide bounds 0 <= l <= L.
            at.slide_bounds = [None; 2];
            if let (true, Some(l), Some(_)) = (weights.variable_bounds, slide, layout.slide_var[ci])
            {
                let inv = 1.0 / finger.geometry.length;
                at.slide_bounds = [
                    bound_term((l - finger.geometry.length) * inv, inv, kappa, cap),
                    bound_term(-l * inv, -inv, kappa, cap),
                ];
                for term in &at.slide_bounds {
                    cost += term.map_or(0.0, |t| t.r * t.r);
                }
            }
        }
        // Joint bounds (DOF and mimic joints).
        self.bounds.clear();
        if weights.variable_bounds {
            for b in &layout.joint_bounds {
                let v = b.multiplier * x.q[b.dof] + b.offset;
                let slope = b.multiplier * b.inv_range;
                for term in [
                    bound_term((v - b.upper) * b.inv_range, slope, kappa, cap),
                    bound_term((b.lower - v) * b.inv_range, -slope, kappa, cap),
                ] {
                    cost += term.map_or(0.0, |t| t.r * t.r);
                    self.bounds.push(term);
                }
            }
        }
        out.near_feasible = near;
        cost
    }

    /// `JᵀJ` and `Jᵀr` of the contact and bound terms of the last
    /// [`Evaluator::residuals`] (same arguments) into `out`, its envelope
    /// zeroed first: the deferred part after an [`Evaluator::evaluate_cost`]
    /// that returned true.
    pub(crate) fn complete(
        &mut self,
        ctx: &Context<'_>,
        x: &State,
        weights: Weights,
        out: &mut NormalEquations,
    ) {
        let Context {
            hand,
            problem,
            options,
            layout,
            ..
        } = *ctx;
        let n = layout.n_vars;
        // Only the envelope of the lower triangle is ever written or read.
        for span in &layout.zero_spans {
            out.jtj[span.clone()].fill(0.0);
        }
        out.jtr.iter_mut().for_each(|v| *v = 0.0);
        if let Some(record) = self.record.as_mut() {
            record.rows = 0;
        }
        let sw_pos = weights.equality.sqrt() / options.position_tolerance;
        let sw_ori = weights.equality.sqrt() / options.orientation_tolerance;
        let t_w = x.wrist.translation.vector;

        for (ci, (contact, at)) in problem.contacts.iter().zip(&self.contacts).enumerate() {
            let finger = &hand.fingers[contact.finger];
            let nd = finger.dofs.len();
            let cc = &layout.contact_cols[ci];
            let m = cc.vars.len();
            let rows = &mut self.rows[..m];
            rows.fill([0.0; MAX_CONTACT_ROWS]);
            let nrm = contact.normal.into_inner();
            let (p, axis) = (at.p, at.axis);
            let (point_cols, rest) = self.cols.split_at_mut(self.max_dofs);
            let (dir_cols, pad_cols) = rest.split_at_mut(self.max_dofs);
            at.state.direction_columns(&axis, &mut dir_cols[..nd]);
            at.state.point_columns(&p, &mut point_cols[..nd]);
            // Position rows 0..3.
            for k in 0..3 {
                if let Some(w) = cc.wrist_slot {
                    rows[w + k][k] = sw_pos;
                    for a in 0..3 {
                        rows[w + 3 + a][k] = sw_pos * Vector3::ith(a, 1.0).cross(&(p - t_w))[k];
                    }
                }
                for (d, &slot) in cc.dof_slot.iter().enumerate() {
                    rows[slot][k] = sw_pos * point_cols[d][k];
                }
                if let Some(s) = cc.slide_slot {
                    rows[s][k] = sw_pos * axis[k];
                }
            }
            let u_cross_n = axis.cross(&nrm);
            let dr = at.bound_dr;
            match contact.grasp {
                GraspType::Pinch => {
                    if let Some(w) = cc.wrist_slot {
                        for a in 0..3 {
                            rows[w + 3 + a][3] = sw_ori * u_cross_n[a];
                        }
                    }
                    for (d, &slot) in cc.dof_slot.iter().enumerate() {
                        rows[slot][3] = sw_ori * dir_cols[d].dot(&nrm);
                    }
                    let pad = at.pad;
                    at.state.direction_columns(&pad, &mut pad_cols[..nd]);
                    let b_cross_n = pad.cross(&nrm);
                    if let Some(w) = cc.wrist_slot {
                        for a in 0..3 {
                            rows[w + 3 + a][4] = dr * b_cross_n[a];
                        }
                    }
                    for (d, &slot) in cc.dof_slot.iter().enumerate() {
                        rows[slot][4] = dr * pad_cols[d].dot(&nrm);
                    }
                }
                GraspType::Precision => {
                    if let Some(w) = cc.wrist_slot {
                        for a in 0..3 {
                            rows[w + 3 + a][3] = dr * u_cross_n[a];
                        }
                    }
                    for (d, &slot) in cc.dof_slot.iter().enumerate() {
                        rows[slot][3] = dr * dir_cols[d].dot(&nrm);
                    }
                }
            }
            let r = &at.r[..at.rows];
            // Accumulate the block into JᵀJ (lower triangle; `vars` ascends) and Jᵀr.
            if let Some(record) = self.record.as_mut() {
                let equalities = match contact.grasp {
                    GraspType::Pinch => 4,
                    GraspType::Precision => 3,
                };
                record.push(n, &cc.vars, rows, &r[..equalities]);
            }
            match *r {
                [r0, r1, r2, r3] => add_rows(out, n, &cc.vars, rows, [r0, r1, r2, r3]),
                [r0, r1, r2, r3, r4] => add_rows(out, n, &cc.vars, rows, [r0, r1, r2, r3, r4]),
                _ => unreachable!("a contact has 4 or 5 rows"),
            }
            if let Some(var) = layout.slide_var[ci] {
                for term in at.slide_bounds.iter().flatten() {
                    add_bound(out, n, var, term);
                }
            }
        }
        // Joint bounds (DOF and mimic joints), two terms each as `residuals` kept them.
        for (b, terms) in layout.joint_bounds.iter().zip(self.bounds.chunks_exact(2)) {
            for term in terms.iter().flatten() {
                add_bound(out, n, b.var, term);
            }
        }
    }
}

/// One contact's part of an evaluation, kept between [`Evaluator::residuals`]
/// and [`Evaluator::complete`] (world frame, m).
#[derive(Debug, Clone, Default)]
struct ContactPoint {
    /// The contact finger's distal pose and joint columns.
    state: FingerState,
    /// The contact point on the finger (segment end, or the slide's point).
    p: Vector3<f64>,
    /// The segment axis `u`.
    axis: Vector3<f64>,
    /// The pad direction `b` (pinch).
    pad: Vector3<f64>,
    /// Residuals: position (3), then orientation and pad (pinch) or axis (precision).
    r: [f64; MAX_CONTACT_ROWS],
    /// How many of `r` are used (5 pinch, 4 precision).
    rows: usize,
    /// `dr/dg` of the contact's bound row (pad or axis).
    bound_dr: f64,
    /// The slide's upper and lower bound terms (pinch, with variable bounds).
    slide_bounds: [Option<BoundValue>; 2],
}

/// A bound term `r = exp(pᵇ g / 2)` with `dr/dx = dr/dg · dg/dx`.
#[derive(Debug, Clone, Copy)]
struct BoundValue {
    r: f64,
    dr: f64,
    dg_dx: f64,
}

/// The bound term on a normalised violation `g` with slope `dg_dx`; `None`
/// far inside the bound (below 1e-30, its exp skipped).
fn bound_term(g: f64, dg_dx: f64, kappa: f64, cap: f64) -> Option<BoundValue> {
    if kappa * g < NEGLIGIBLE_EXPONENT {
        return None;
    }
    let (r, dr) = bound_residual(g, kappa, cap);
    Some(BoundValue { r, dr, dg_dx })
}

/// Adds the `R` rows of one contact, `vals[slot][k]` the value of row `k`
/// (residual `r[k]`) in column `cols[slot]` (ascending, inside the envelope),
/// to `JᵀJ` and `Jᵀr`: the very sums `add_row` gives row by row.
///
/// Each entry of `JᵀJ` and `Jᵀr` takes the same products in the same order
/// (row `0` first), one entry at a time, so it reads the short columns once
/// for all rows. `add_row` skips a column whose value is zero; adding its
/// product `±0` instead changes nothing when every value is finite (the entries
/// start at `+0` and a sum is never `−0`), so the zero test is dropped then;
/// with a value or residual that is not finite, the rows go through the same
/// steps as `add_row`.
fn add_rows<const R: usize>(
    out: &mut NormalEquations,
    n: usize,
    cols: &[usize],
    vals: &[[f64; MAX_CONTACT_ROWS]],
    r: [f64; R],
) {
    let finite = r.iter().all(|v| v.is_finite())
        && vals.iter().all(|v| v[..R].iter().all(|x| x.is_finite()));
    if !finite {
        for (k, &rk) in r.iter().enumerate() {
            for (a, (&ca, va)) in cols.iter().zip(vals).enumerate() {
                let va = va[k];
                if va == 0.0 {
                    continue;
                }
                out.jtr[ca] += va * rk;
                let target = &mut out.jtj[ca * n..=ca * n + ca];
                for (&cb, vb) in cols[..=a].iter().zip(&vals[..=a]) {
                    target[cb] += va * vb[k];
                }
            }
        }
        return;
    }
    for (a, (&ca, va)) in cols.iter().zip(vals).enumerate() {
        let mut g = out.jtr[ca];
        for k in 0..R {
            g += va[k] * r[k];
        }
        out.jtr[ca] = g;
        let target = &mut out.jtj[ca * n..=ca * n + ca];
        for (&cb, vb) in cols[..=a].iter().zip(&vals[..=a]) {
            let mut t = target[cb];
            for k in 0..R {
                t += va[k] * vb[k];
            }
            target[cb] = t;
        }
    }
}

/// Adds the Jacobian of one bound term on the single unknown `var` to `JᵀJ` and `Jᵀr`.
fn add_bound(out: &mut NormalEquations, n: usize, var: usize, term: &BoundValue) {
    let j = term.dr * term.dg_dx;
    out.jtj[var * n + var] += j * j;
    out.jtr[var] += j * term.r;
}
