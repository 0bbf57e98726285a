//! The simple bounds of the unknowns, kept by an active set in the refinement.
//!
//! During the continuation the joints and slides stay in their ranges through
//! the exponential penalties of eq. 11. Inside the solution space those terms
//! would blur the optimum the refinement looks for: the Gauss-Newton model of
//! `r = exp(pᵇ g / 2)` has half the curvature of `r²`, and an optimum *on* a
//! bound — the contact at an end of the pad, which the joint-margin objective
//! often prefers — is approached at the penalty's pace, `e⁻²` in cost per step,
//! never reached. The refinement therefore drops those terms
//! (`Weights::variable_bounds = false`) and keeps each unknown `x_v` in its box
//! `[lo_v, hi_v]` itself:
//!
//! * **active set**: an unknown on a bound whose descent direction `−∇L` leads
//!   out of its box (the bound's multiplier is positive) is *pinned*: it gets
//!   the identity as its row and column of the normal matrix and 0 as its
//!   right-hand side, so its step component is 0. Any other unknown on a bound
//!   whose solved step would still leave the box is pinned too, and the step
//!   solved again (at most once per unknown);
//! * **ratio test**: a step is shortened to stop at the first bound it meets,
//!   where that unknown is on its bound for the next step;
//! * **clamping**: every trial point is put back into the boxes, which only
//!   moves unknowns that overshoot a bound by rounding or in the projection.
//!
//! The boxes are those of [`Layout::variable_boxes`]: DOF and mimic-joint
//! limits (rad or m), optionally moved inwards by a normalised margin, and
//! `[0, L]` for the pad slides (m); the wrist is free.

use crate::model::hand::Hand;
use crate::problem::grasp_problem::GraspProblem;
use crate::solver::layout::{Layout, State};
use crate::solver::normal_equations::NormalEquations;

/// Distance to a bound (relative to `1 + |bound|`) within which an unknown is on it.
const ON_BOUND: f64 = 1e-12;

/// Where an unknown's value lives in a [`State`].
#[derive(Debug, Clone, Copy)]
enum Slot {
    Dof(usize),
    Slide(usize),
    /// A free wrist unknown: no box.
    Free,
    /// A frozen DOF, or a wrist unknown of a fixed wrist: never moves.
    Frozen,
}

/// The box of every unknown of a layout.
#[derive(Debug, Clone)]
pub(crate) struct Boxes {
    bounds: Vec<(f64, f64)>,
    slots: Vec<Slot>,
}

impl Boxes {
    /// The boxes of `layout`'s unknowns, every joint kept `keep` (normalised, in
    /// `[0, ½)`) away from its limits.
    pub(crate) fn new(hand: &Hand, problem: &GraspProblem, layout: &Layout, keep: f64) -> Self {
        let wrist = if layout.wrist_free {
            Slot::Free
        } else {
            Slot::Frozen
        };
        let mut slots = vec![wrist; layout.n_vars];
        for (d, &var) in layout.dof_var.iter().enumerate() {
            slots[var] = if layout.frozen[d] {
                Slot::Frozen
            } else {
                Slot::Dof(d)
            };
        }
        for (ci, var) in layout.slide_var.iter().enumerate() {
            if let Some(var) = var {
                slots[*var] = Slot::Slide(ci);
            }
        }
        Self {
            bounds: layout.variable_boxes(hand, problem, keep),
            slots,
        }
    }

    fn value(&self, x: &State, var: usize) -> Option<f64> {
        match self.slots[var] {
            Slot::Dof(d) => Some(x.q[d]),
            Slot::Slide(ci) => Some(x.slides[ci]),
            Slot::Free | Slot::Frozen => None,
        }
    }

    /// True when unknown `var` never moves (a frozen DOF, or a fixed wrist).
    pub(crate) fn is_frozen(&self, var: usize) -> bool {
        matches!(self.slots[var], Slot::Frozen)
    }

    /// Sets `active` to the frozen unknowns and those held by a bound at `x`:
    /// on a bound of their box with the descent direction `−gradient` leading
    /// out of it (the bound's multiplier is positive).
    pub(crate) fn active(&self, x: &State, gradient: &[f64], active: &mut [bool]) {
        for (var, (a, (&(lo, hi), &g))) in active
            .iter_mut()
            .zip(self.bounds.iter().zip(gradient))
            .enumerate()
        {
            *a = match self.value(x, var) {
                Some(v) => {
                    let on_lower = v - lo <= ON_BOUND * (1.0 + lo.abs());
                    let on_upper = hi - v <= ON_BOUND * (1.0 + hi.abs());
                    (on_lower && g >= 0.0) || (on_upper && g <= 0.0)
                }
                None => self.is_frozen(var),
            };
        }
    }

    /// Puts every bounded unknown of `x` back into its box.
    pub(crate) fn clamp(&self, x: &mut State) {
        for (&(lo, hi), slot) in self.bounds.iter().zip(&self.slots) {
            let v = match *slot {
                Slot::Dof(d) => &mut x.q[d],
                Slot::Slide(ci) => &mut x.slides[ci],
                Slot::Free | Slot::Frozen => continue,
            };
            *v = v.clamp(lo, hi);
        }
    }

    /// Sets `bound` to the unknowns on a bound of their box at `x`, and the frozen ones.
    pub(crate) fn on_bound(&self, x: &State, bound: &mut [bool]) {
        for (var, (b, &(lo, hi))) in bound.iter_mut().zip(&self.bounds).enumerate() {
            *b = match self.value(x, var) {
                Some(v) => {
                    v - lo <= ON_BOUND * (1.0 + lo.abs()) || hi - v <= ON_BOUND * (1.0 + hi.abs())
                }
                None => self.is_frozen(var),
            };
        }
    }

    /// The largest `α <= 1` such that `x ⊞ α step` keeps every bounded unknown
    /// in its box (the unknowns move additively, so this is a ratio test).
    pub(crate) fn step_fraction(&self, x: &State, step: &[f64]) -> f64 {
        let mut alpha: f64 = 1.0;
        for (var, (&(lo, hi), &s)) in self.bounds.iter().zip(step).enumerate() {
            let Some(v) = self.value(x, var) else {
                continue;
            };
            if s > 0.0 && v + s > hi {
                alpha = alpha.min(((hi - v) / s).max(0.0));
            } else if s < 0.0 && v + s < lo {
                alpha = alpha.min(((lo - v) / s).max(0.0));
            }
        }
        alpha
    }

    /// Marks in `pinned` every unknown on a bound of its box at `x` whose
    /// `step` component leaves the box; true when it marked any.
    pub(crate) fn pin_leaving(&self, x: &State, step: &[f64], pinned: &mut [bool]) -> bool {
        let mut any = false;
        for (var, (&(lo, hi), &s)) in self.bounds.iter().zip(step).enumerate() {
            if pinned[var] || s == 0.0 {
                continue;
            }
            let Some(v) = self.value(x, var) else {
                continue;
            };
            let on_lower = v - lo <= ON_BOUND * (1.0 + lo.abs());
            let on_upper = hi - v <= ON_BOUND * (1.0 + hi.abs());
            if (on_lower && s < 0.0) || (on_upper && s > 0.0) {
                pinned[var] = true;
                any = true;
            }
        }
        any
    }
}

/// Replaces the rows and columns of the `pinned` unknowns in `eq` (lower
/// envelope `first[i] ..= i` of each row) by those of the identity, and their
/// right-hand side by 0: the solved step then leaves them where they are.
pub(crate) fn pin(eq: &mut NormalEquations, first: &[usize], pinned: &[bool]) {
    let n = first.len();
    for (i, &fi) in first.iter().enumerate() {
        let row = &mut eq.jtj[i * n..i * n + n];
        if pinned[i] {
            row[fi..i].iter_mut().for_each(|v| *v = 0.0);
            row[i] = 1.0;
            eq.jtr[i] = 0.0;
        } else {
            for (j, v) in row.iter_mut().enumerate().take(i).skip(fi) {
                if pinned[j] {
                    *v = 0.0;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::pin;
    use crate::solver::normal_equations::NormalEquations;

    #[test]
    fn pinned_unknown_gets_the_identity_row_and_column() {
        // Lower triangle of [[4, 1, 2], [1, 3, 1], [2, 1, 5]], pin unknown 1.
        let mut eq = NormalEquations {
            jtj: vec![4.0, 0.0, 0.0, 1.0, 3.0, 0.0, 2.0, 1.0, 5.0],
            jtr: vec![1.0, 2.0, 3.0],
            cost: 0.0,
            near_feasible: false,
        };
        pin(&mut eq, &[0, 0, 0], &[false, true, false]);
        assert_eq!(eq.jtj, vec![4.0, 0.0, 0.0, 0.0, 1.0, 0.0, 2.0, 0.0, 5.0]);
        assert_eq!(eq.jtr, vec![1.0, 0.0, 3.0]);
    }
}
