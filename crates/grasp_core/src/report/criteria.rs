//! The criteria reported with every solution: the joint margins of a
//! verified configuration and the largest force each finger can press along
//! its contact normal (paper sections 4 and 5).

use nalgebra::Vector3;

use crate::model::hand::{Finger, Hand};
use crate::model::kinematics::{hand_point_columns, FingerState};
use crate::problem::grasp_problem::GraspProblem;

/// Criteria of a configuration, reported with every solution.
#[derive(Debug, Clone, PartialEq)]
pub struct Criteria {
    /// Smallest normalised joint margin over every movable joint with finite limits, in `[0, ½]`.
    pub min_joint_margin: f64,
    /// Mean normalised joint margin.
    pub mean_joint_margin: f64,
    /// Per contact: the largest force (N) the finger can press along the normal,
    /// `min_d effort_d / |J_d · n|`; infinite when no limited DOF resists it.
    pub max_normal_force: Vec<f64>,
}

/// Normalised margins of every movable joint with finite limits, for DOF values `q`.
fn margins<'a>(hand: &'a Hand, q: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
    hand.joints()
        .iter()
        .filter(|j| j.coupling.is_some() && j.lower.is_finite() && j.upper.is_finite())
        .map(|j| {
            let range = j.upper - j.lower;
            if range <= 0.0 {
                0.5
            } else {
                let v = j.value(q);
                ((v - j.lower).min(j.upper - v) / range).clamp(0.0, 0.5)
            }
        })
}

/// The criteria of a verified configuration: `wrist` is `X_WH`, `v` the verification
/// (clamped DOF values, and the slide of each pinch contact).
#[must_use]
pub fn criteria(
    hand: &Hand,
    problem: &GraspProblem,
    wrist: &nalgebra::Isometry3<f64>,
    v: &crate::report::verify::Verification,
) -> Criteria {
    // One pass, no buffer: the smallest margin folded from ½ and the sum, in joint order.
    let (mut min_joint_margin, mut count) = (0.5, 0usize);
    let sum: f64 = margins(hand, &v.dofs)
        .inspect(|&m| {
            min_joint_margin = f64::min(min_joint_margin, m);
            count += 1;
        })
        .sum();
    let mean_joint_margin = if count == 0 { 0.5 } else { sum / count as f64 };
    // Non-finite DOF values have no Jacobian: every force is then NaN.
    let finite = hand.check_dofs(&v.dofs).is_ok();
    let mut state = FingerState::default();
    let mut cols = Vec::new();
    let max_normal_force = problem
        .contacts
        .iter()
        .zip(&v.contacts)
        .map(|(c, report)| {
            if !finite {
                return f64::NAN;
            }
            let f = &hand.fingers()[c.finger];
            let local = match report.slide {
                Some(l) => f.spec.segment_start + f.geometry.axis.into_inner() * l,
                None => f.spec.segment_end,
            };
            let n_h = wrist.rotation.inverse() * c.normal.into_inner();
            hand_point_columns(hand, f, &v.dofs, &local, &mut state, &mut cols);
            max_normal_force(hand, f, &cols, &n_h)
        })
        .collect();
    Criteria {
        min_joint_margin,
        mean_joint_margin,
        max_normal_force,
    }
}

/// `min_d effort_d / |J_d · n|` for finger `finger` with the point Jacobian
/// columns `cols` (hand frame, m per rad or m per m, one per finger DOF in its
/// DOF order) and the normal `n_h` in the hand frame (N); infinite when no DOF
/// with an effort limit resists a force along `n`.
fn max_normal_force(
    hand: &Hand,
    finger: &Finger,
    cols: &[Vector3<f64>],
    n_h: &Vector3<f64>,
) -> f64 {
    finger
        .dofs
        .iter()
        .zip(cols)
        .filter_map(|(&d, col)| {
            let effort = hand.joints()[hand.dofs()[d].joint].effort;
            let lever = col.dot(n_h).abs();
            (effort > 0.0 && lever > MIN_LEVER).then(|| effort / lever)
        })
        .fold(f64::INFINITY, f64::min)
}

/// A DOF whose Jacobian column moves the contact less than this along `n`
/// (m per rad) does not limit the force.
const MIN_LEVER: f64 = 1e-12;
