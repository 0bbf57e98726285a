//! A cheap certificate that a contact set cannot be reached, checked before
//! any iteration.
//!
//! Every point of finger `f`'s distal segment lies within
//! `R_f = Σ |joint origin offsets| + max(|start|, |end|) + prismatic travel`
//! of the hand's root origin, whatever the joint values: each joint moves its
//! subtree rigidly about a point of the chain, and a rotation about a point
//! does not change the distance to it (triangle inequality along the chain).
//! So two offset contacts further apart than `R_a + R_b` cannot be reached by
//! fingers `a` and `b` of one hand at once, for any wrist pose; with the wrist
//! held at `X_WH`, a single offset contact further than `R_f` from the root
//! origin cannot be reached.

use crate::model::hand::Hand;
use crate::model::urdf::JointKind;
use crate::problem::grasp_problem::GraspProblem;

/// Why a contact set is certainly out of reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Unreachability {
    /// Offset contacts `a` and `b` are `distance` apart; their fingers reach at most `reach` (m).
    ContactsTooFarApart {
        /// First contact index.
        a: usize,
        /// Second contact index.
        b: usize,
        /// Distance between the offset contacts (m).
        distance: f64,
        /// `R_a + R_b` (m).
        reach: f64,
    },
    /// With the wrist fixed, offset contact `contact` is `distance` from the root
    /// origin; its finger reaches at most `reach` (m).
    OutOfReachOfFixedWrist {
        /// Contact index.
        contact: usize,
        /// Distance from the root origin (m).
        distance: f64,
        /// `R_f` (m).
        reach: f64,
    },
}

/// `R_f`: no point of finger `finger`'s segment is further than this from the root origin (m).
#[must_use]
pub fn reach_bound(hand: &Hand, finger: usize) -> f64 {
    let f = &hand.fingers()[finger];
    let chain: f64 = f
        .chain
        .iter()
        .map(|&j| {
            let joint = &hand.joints()[j];
            let travel = if joint.kind == JointKind::Prismatic {
                joint.lower.abs().max(joint.upper.abs())
            } else {
                0.0
            };
            joint.origin.translation.vector.norm() + travel
        })
        .sum();
    chain + f.spec.segment_start.norm().max(f.spec.segment_end.norm())
}

/// The first certificate found that `problem` is out of reach, if any.
///
/// `slack` (m) is added to every reach: a contact set within the position
/// tolerance of the reachable set could still verify, so pass that tolerance.
#[must_use]
pub fn certify_unreachable(
    hand: &Hand,
    problem: &GraspProblem,
    slack: f64,
) -> Option<Unreachability> {
    let reach: Vec<f64> = problem
        .contacts
        .iter()
        .map(|c| reach_bound(hand, c.finger) + slack)
        .collect();
    if let Some(x_wh) = &problem.fixed_wrist {
        for (i, c) in problem.contacts.iter().enumerate() {
            let distance = (c.target - x_wh.translation.vector).norm();
            if distance > reach[i] {
                return Some(Unreachability::OutOfReachOfFixedWrist {
                    contact: i,
                    distance,
                    reach: reach[i],
                });
            }
        }
    }
    for (a, ca) in problem.contacts.iter().enumerate() {
        for (b, cb) in problem.contacts.iter().enumerate().skip(a + 1) {
            let distance = (ca.target - cb.target).norm();
            if distance > reach[a] + reach[b] {
                return Some(Unreachability::ContactsTooFarApart {
                    a,
                    b,
                    distance,
                    reach: reach[a] + reach[b],
                });
            }
        }
    }
    None
}
