//! What a solve returns: a verified configuration, or the best one found and
//! exactly why it fails.

use std::fmt::Write as _;

use nalgebra::Isometry3;

use crate::model::contact::GraspType;

pub use crate::report::verify::{ContactReport, LimitViolation};

/// Why the solve stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// A configuration verified (see [`Solution::feasible`]).
    Verified,
    /// Every start ran to its iteration or stage limit without verifying.
    RestartsExhausted,
    /// The wall-clock budget ran out.
    TimeBudget,
    /// The contacts are certainly out of reach (see [`Solution::unreachable`]); no
    /// iteration was run.
    Unreachable,
}

impl Termination {
    /// True for [`Termination::Verified`].
    #[must_use]
    pub fn was_successful(self) -> bool {
        self == Self::Verified
    }

    /// A stable lower-case name (`"verified"`, `"restarts_exhausted"`, `"time_budget"`).
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Verified => "verified",
            Self::RestartsExhausted => "restarts_exhausted",
            Self::TimeBudget => "time_budget",
            Self::Unreachable => "unreachable",
        }
    }
}

/// The result of a solve. An infeasible result still carries the best
/// configuration found and its errors.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// True only when every contact report is ok and every joint is within its
    /// limits (DOF clamped, mimic joints checked), by [`crate::verify()`].
    pub feasible: bool,
    /// Why the solve stopped.
    pub termination: Termination,
    /// Wrist pose `X_WH`: the URDF root link in the world.
    pub wrist: Isometry3<f64>,
    /// DOF values (rad or m), shape `(n_dofs,)`, within limits.
    pub dofs: Vec<f64>,
    /// Every movable joint's value, in [`crate::Hand::joint_names`] order.
    pub joints: Vec<f64>,
    /// One report per contact, in input order.
    pub contacts: Vec<ContactReport>,
    /// Joints outside their limits (mimic joints only; empty when feasible).
    pub limit_violations: Vec<LimitViolation>,
    /// How far (m) the wrist origin is outside the problem's box (0 inside or without one).
    pub wrist_box_violation: f64,
    /// The angle (rad) by which the approach axis is outside its cone (0 inside or without one).
    pub approach_violation: f64,
    /// LM iterations over all starts.
    pub iterations: usize,
    /// Starts after the first one.
    pub restarts: usize,
    /// Final penalty weight `p^e` of the start that produced this answer.
    pub penalty: f64,
    /// A certificate that no configuration exists, when one was found before solving.
    pub unreachable: Option<crate::Unreachability>,
    /// Joint margins and finger forces of the reported configuration.
    pub criteria: crate::Criteria,
    /// Collisions of the returned configuration with the problem's obstacles
    /// and between the hand's links; `None` when the problem has no collision
    /// scene.
    pub collisions: Option<crate::collision::CollisionReport>,
}

impl Solution {
    /// Largest contact position error (m).
    #[must_use]
    pub fn max_position_error(&self) -> f64 {
        self.contacts
            .iter()
            .map(|c| c.position_error)
            .fold(0.0, f64::max)
    }

    /// "verified", or which contacts and joints fail and by how much.
    #[must_use]
    pub fn reason(&self, hand: &crate::Hand, tol: &crate::SolveOptions) -> String {
        if self.feasible {
            return "verified".to_owned();
        }
        let finger_names = hand.finger_names();
        let mut out = String::new();
        match self.unreachable {
            Some(crate::Unreachability::ContactsTooFarApart {
                a,
                b,
                distance,
                reach,
            }) => {
                let _ = write!(
                    out,
                    "contacts {a} and {b} are {:.1} mm apart, beyond the {:.1} mm their fingers \
                     can span in any configuration; ",
                    distance * 1e3,
                    reach * 1e3
                );
            }
            Some(crate::Unreachability::OutOfReachOfFixedWrist {
                contact,
                distance,
                reach,
            }) => {
                let _ = write!(
                    out,
                    "contact {contact} is {:.1} mm from the fixed wrist, beyond its finger's \
                     {:.1} mm reach; ",
                    distance * 1e3,
                    reach * 1e3
                );
            }
            None => {}
        }
        for (i, c) in self.contacts.iter().enumerate() {
            let name = finger_names.get(c.finger).copied().unwrap_or("?");
            if !c.position_ok {
                let _ = write!(
                    out,
                    "contact {i} ({name}): position error {:.2} mm > {:.2} mm; ",
                    c.position_error * 1e3,
                    tol.position_tolerance * 1e3
                );
            }
            if !c.orientation_ok {
                match c.grasp {
                    GraspType::Pinch => {
                        let _ = write!(
                            out,
                            "contact {i} ({name}): |axis.n| = {:.3} > {:.3}; ",
                            c.axis_dot.abs(),
                            tol.orientation_tolerance
                        );
                    }
                    GraspType::Precision => {
                        let _ = write!(
                            out,
                            "contact {i} ({name}): axis.n = {:.3} > {:.3}; ",
                            c.axis_dot, tol.precision_max_axis_dot
                        );
                    }
                }
            }
            if !c.pad_ok {
                let _ = write!(
                    out,
                    "contact {i} ({name}): pad.n = {:.3} >= {:.3} (back of the finger); ",
                    c.pad_dot, tol.pad_max_dot
                );
            }
        }
        for v in &self.limit_violations {
            let name = hand.joints().get(v.joint).map_or("?", |j| j.name.as_str());
            let _ = write!(
                out,
                "joint {name} = {:.4} outside [{:.4}, {:.4}]; ",
                v.value, v.lower, v.upper
            );
        }
        if self.wrist_box_violation > crate::report::verify::WRIST_BOX_TOLERANCE {
            let _ = write!(
                out,
                "wrist {:.3} mm outside its box; ",
                self.wrist_box_violation * 1e3
            );
        }
        if self.approach_violation > crate::report::verify::APPROACH_TOLERANCE {
            let _ = write!(
                out,
                "approach axis {:.2} deg outside its cone; ",
                self.approach_violation.to_degrees()
            );
        }
        let _ = write!(out, "stopped: {}", self.termination.as_str());
        out
    }
}
