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
//! r_pad = exp(pᵇ (b · n − pad_max + margin) / 2)  (pad faces the object)
//! ```
//!
//! per precision contact, with tip centre `B`:
//!
//! ```text
//! r_pos  = √pᵉ (B − c) / tol_pos                     (eq. 15)
//! r_axis = exp(pᵇ (u · n − axis_max + margin) / 2)    (eq. 14)
//! ```
//!
//! and per bounded DOF, mimic joint and slide the two terms of eq. 11 on the
//! violation normalised by the range (see [`crate::penalty`]). A contact's rows
//! touch only the wrist, its finger's DOF and its slide, so they are stored as
//! short dense rows with a column list (the block-arrow structure).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::hand::Hand;
use crate::kinematics::{finger_state, FingerState};
use crate::options::SolveOptions;
use crate::penalty::bound_residual;
use crate::problem::{GraspProblem, GraspType};

/// Number of wrist unknowns (translation, rotation).
pub(crate) const WRIST_VARS: usize = 6;
const MAX_CONTACT_ROWS: usize = 5;

/// A two-sided bound `lower <= m · x[var] + o <= upper`.
#[derive(Debug, Clone, Copy)]
struct BoundTerm {
    var: usize,
    multiplier: f64,
    offset: f64,
    lower: f64,
    upper: f64,
    inv_range: f64,
}

/// Where each unknown lives in `x`.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    pub(crate) n_vars: usize,
    pub(crate) wrist_free: bool,
    /// Slide variable of each contact (pinch only).
    pub(crate) slide_var: Vec<Option<usize>>,
    /// DOF with equal limits: held at that value.
    pub(crate) frozen: Vec<bool>,
    joint_bounds: Vec<BoundTerm>,
}

/// Range below which a DOF counts as fixed (rad or m).
const FROZEN_RANGE: f64 = 1e-12;

impl Layout {
    pub(crate) fn new(hand: &Hand, problem: &GraspProblem) -> Self {
        let n_dofs = hand.n_dofs();
        let mut next = WRIST_VARS + n_dofs;
        let slide_var = problem
            .contacts
            .iter()
            .map(|c| {
                (c.grasp == GraspType::Pinch).then(|| {
                    next += 1;
                    next - 1
                })
            })
            .collect();
        let frozen: Vec<bool> = hand
            .dofs
            .iter()
            .map(|d| d.upper - d.lower < FROZEN_RANGE)
            .collect();
        let mut joint_bounds = Vec::new();
        for j in &hand.joints {
            let Some(c) = j.coupling else { continue };
            let finite = j.lower.is_finite() && j.upper.is_finite();
            if !finite || frozen[c.dof] || c.multiplier == 0.0 {
                continue;
            }
            joint_bounds.push(BoundTerm {
                var: WRIST_VARS + c.dof,
                multiplier: c.multiplier,
                offset: c.offset,
                lower: j.lower,
                upper: j.upper,
                inv_range: 1.0 / (j.upper - j.lower).max(1e-9),
            });
        }
        Self {
            n_vars: next,
            wrist_free: problem.fixed_wrist.is_none(),
            slide_var,
            frozen,
            joint_bounds,
        }
    }
}

/// A point of the search: wrist pose, DOF values, slides (one per contact; unused for precision).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct State {
    pub(crate) wrist: Isometry3<f64>,
    pub(crate) q: Vec<f64>,
    pub(crate) slides: Vec<f64>,
}

impl State {
    /// `out = self ⊞ delta` (left rotation increment on the wrist).
    pub(crate) fn retract(&self, delta: &[f64], layout: &Layout, out: &mut State) {
        let (t, rotation) = if layout.wrist_free {
            let dt = Vector3::new(delta[0], delta[1], delta[2]);
            let dw = Vector3::new(delta[3], delta[4], delta[5]);
            (
                self.wrist.translation.vector + dt,
                UnitQuaternion::from_scaled_axis(dw) * self.wrist.rotation,
            )
        } else {
            (self.wrist.translation.vector, self.wrist.rotation)
        };
        out.wrist = Isometry3::from_parts(Translation3::from(t), rotation);
        for (i, (o, s)) in out.q.iter_mut().zip(&self.q).enumerate() {
            *o = if layout.frozen[i] {
                *s
            } else {
                s + delta[WRIST_VARS + i]
            };
        }
        for (i, (o, s)) in out.slides.iter_mut().zip(&self.slides).enumerate() {
            *o = layout.slide_var[i].map_or(*s, |v| s + delta[v]);
        }
    }
}

/// Penalty weights of one continuation stage.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Weights {
    /// `pᵉ`, equality weight.
    pub(crate) equality: f64,
    /// `pᵇ`, bound sharpness.
    pub(crate) sharpness: f64,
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
}

/// Reusable buffers for evaluating residuals without allocating.
#[derive(Debug)]
pub(crate) struct Evaluator {
    state: FingerState,
    point_cols: Vec<Vector3<f64>>,
    dir_cols: Vec<Vector3<f64>>,
    pad_cols: Vec<Vector3<f64>>,
    cols: Vec<usize>,
    rows: Vec<f64>,
}

impl Evaluator {
    pub(crate) fn new(hand: &Hand) -> Self {
        let max_dofs = hand.fingers.iter().map(|f| f.dofs.len()).max().unwrap_or(0);
        let max_cols = WRIST_VARS + max_dofs + 1;
        Self {
            state: FingerState::default(),
            point_cols: vec![Vector3::zeros(); max_dofs],
            dir_cols: vec![Vector3::zeros(); max_dofs],
            pad_cols: vec![Vector3::zeros(); max_dofs],
            cols: Vec::with_capacity(max_cols),
            rows: vec![0.0; MAX_CONTACT_ROWS * max_cols],
        }
    }

    /// Evaluates the objective at `x` into `out` (the normal equations and cost).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn evaluate(
        &mut self,
        hand: &Hand,
        problem: &GraspProblem,
        options: &SolveOptions,
        layout: &Layout,
        x: &State,
        weights: Weights,
        out: &mut NormalEquations,
    ) {
        let n = layout.n_vars;
        out.jtj.iter_mut().for_each(|v| *v = 0.0);
        out.jtr.iter_mut().for_each(|v| *v = 0.0);
        let mut cost = 0.0;
        let mut near = true;
        let sw_pos = weights.equality.sqrt() / options.position_tolerance;
        let sw_ori = weights.equality.sqrt() / options.orientation_tolerance;
        let (kappa, cap) = (weights.sharpness, options.exponent_cap);
        let t_w = x.wrist.translation.vector;

        for (ci, contact) in problem.contacts.iter().enumerate() {
            let finger = &hand.fingers[contact.finger];
            finger_state(hand, finger, &x.wrist, &x.q, &mut self.state);
            let nd = finger.dofs.len();
            // Column list: wrist, finger DOF, slide.
            self.cols.clear();
            if layout.wrist_free {
                self.cols.extend(0..WRIST_VARS);
            }
            let dof0 = self.cols.len();
            self.cols.extend(finger.dofs.iter().map(|d| WRIST_VARS + d));
            let slide_col = layout.slide_var[ci].map(|v| {
                self.cols.push(v);
                self.cols.len() - 1
            });
            let m = self.cols.len();
            self.rows[..MAX_CONTACT_ROWS * m]
                .iter_mut()
                .for_each(|v| *v = 0.0);
            let mut r = [0.0; MAX_CONTACT_ROWS];
            let nrm = contact.normal.into_inner();
            let axis = self.state.direction(&finger.geometry.axis.into_inner());
            self.state
                .direction_columns(&axis, &mut self.dir_cols[..nd]);

            let (p, slide) = match contact.grasp {
                GraspType::Pinch => {
                    let l = x.slides[ci];
                    let local = finger.spec.segment_start + finger.geometry.axis.into_inner() * l;
                    (self.state.point(&local), Some(l))
                }
                GraspType::Precision => (self.state.point(&finger.spec.segment_end), None),
            };
            self.state.point_columns(&p, &mut self.point_cols[..nd]);
            let err = p - contact.target;
            near &= err.norm() <= 1.5 * options.position_tolerance;
            // Position rows 0..3.
            for k in 0..3 {
                r[k] = sw_pos * err[k];
                let row = &mut self.rows[k * m..(k + 1) * m];
                if layout.wrist_free {
                    row[k] = sw_pos;
                    for a in 0..3 {
                        row[3 + a] = sw_pos * Vector3::ith(a, 1.0).cross(&(p - t_w))[k];
                    }
                }
                for d in 0..nd {
                    row[dof0 + d] = sw_pos * self.point_cols[d][k];
                }
                if let Some(s) = slide_col {
                    row[s] = sw_pos * axis[k];
                }
            }
            let axis_dot = axis.dot(&nrm);
            let u_cross_n = axis.cross(&nrm);
            let rows_used = match contact.grasp {
                GraspType::Pinch => {
                    // Orientation row 3: √pᵉ (u·n)/tol.
                    r[3] = sw_ori * axis_dot;
                    near &= axis_dot.abs() <= 1.5 * options.orientation_tolerance;
                    let row = &mut self.rows[3 * m..4 * m];
                    if layout.wrist_free {
                        for a in 0..3 {
                            row[3 + a] = sw_ori * u_cross_n[a];
                        }
                    }
                    for d in 0..nd {
                        row[dof0 + d] = sw_ori * self.dir_cols[d].dot(&nrm);
                    }
                    // Pad row 4: exp(pᵇ g / 2), g = b·n − pad_max + margin.
                    let pad = self.state.direction(&finger.geometry.pad.into_inner());
                    self.state.direction_columns(&pad, &mut self.pad_cols[..nd]);
                    let pad_dot = pad.dot(&nrm);
                    near &= pad_dot < options.pad_max_dot;
                    let g = pad_dot - options.pad_max_dot + options.direction_margin;
                    let (rv, dr) = bound_residual(g, kappa, cap);
                    r[4] = rv;
                    let b_cross_n = pad.cross(&nrm);
                    let row = &mut self.rows[4 * m..5 * m];
                    if layout.wrist_free {
                        for a in 0..3 {
                            row[3 + a] = dr * b_cross_n[a];
                        }
                    }
                    for d in 0..nd {
                        row[dof0 + d] = dr * self.pad_cols[d].dot(&nrm);
                    }
                    5
                }
                GraspType::Precision => {
                    near &= axis_dot <= options.precision_max_axis_dot;
                    let g = axis_dot - options.precision_max_axis_dot + options.direction_margin;
                    let (rv, dr) = bound_residual(g, kappa, cap);
                    r[3] = rv;
                    let row = &mut self.rows[3 * m..4 * m];
                    if layout.wrist_free {
                        for a in 0..3 {
                            row[3 + a] = dr * u_cross_n[a];
                        }
                    }
                    for d in 0..nd {
                        row[dof0 + d] = dr * self.dir_cols[d].dot(&nrm);
                    }
                    4
                }
            };
            // Accumulate the block into JᵀJ (lower triangle) and Jᵀr.
            for a in 0..m {
                let ca = self.cols[a];
                let mut gr = 0.0;
                for k in 0..rows_used {
                    gr += self.rows[k * m + a] * r[k];
                }
                out.jtr[ca] += gr;
                for b in 0..m {
                    let cb = self.cols[b];
                    if cb > ca {
                        continue;
                    }
                    let mut s = 0.0;
                    for k in 0..rows_used {
                        s += self.rows[k * m + a] * self.rows[k * m + b];
                    }
                    out.jtj[ca * n + cb] += s;
                }
            }
            cost += r[..rows_used].iter().map(|v| v * v).sum::<f64>();
            // Slide bounds 0 <= l <= L.
            if let (Some(l), Some(var)) = (slide, layout.slide_var[ci]) {
                let inv = 1.0 / finger.geometry.length;
                cost += add_bound(
                    out,
                    n,
                    var,
                    (l - finger.geometry.length) * inv,
                    inv,
                    kappa,
                    cap,
                );
                cost += add_bound(out, n, var, -l * inv, -inv, kappa, cap);
            }
        }
        // Joint bounds (DOF and mimic joints).
        for b in &layout.joint_bounds {
            let v = b.multiplier * x.q[b.var - WRIST_VARS] + b.offset;
            let slope = b.multiplier * b.inv_range;
            cost += add_bound(
                out,
                n,
                b.var,
                (v - b.upper) * b.inv_range,
                slope,
                kappa,
                cap,
            );
            cost += add_bound(
                out,
                n,
                b.var,
                (b.lower - v) * b.inv_range,
                -slope,
                kappa,
                cap,
            );
        }
        out.cost = 0.5 * cost;
        out.near_feasible = near;
    }
}

/// Adds one bound residual on a single variable; returns `r²`.
fn add_bound(
    out: &mut NormalEquations,
    n: usize,
    var: usize,
    g: f64,
    dg_dx: f64,
    kappa: f64,
    cap: f64,
) -> f64 {
    let (r, dr) = bound_residual(g, kappa, cap);
    let j = dr * dg_dx;
    out.jtj[var * n + var] += j * j;
    out.jtr[var] += j * r;
    r * r
}
