//! Verification, independent of the penalty value.
//!
//! The configuration is first made admissible: every DOF is clamped into its
//! limits. Then, by plain forward kinematics (not the Jacobian code path), each
//! contact is checked:
//!
//! * pinch: the slide `l* = clamp((c − A)·u, 0, L)` is recomputed by projecting
//!   the offset contact `c` onto the segment `A + l u`; the position error is
//!   `|A + l* u − c|`; the orientation condition `|u·n| <= tol`; the pad side
//!   `pad·n < pad_max_dot`.
//! * precision: the error is `|B − c|` for the segment end `B`, and
//!   `u·n <= precision_max_axis_dot`.
//!
//! Mimic joints are recomputed from their DOF and checked against their own limits.

use nalgebra::Isometry3;

use crate::model::contact::GraspType;
use crate::model::hand::Hand;
use crate::model::kinematics::distal_pose;
use crate::options::SolveOptions;
use crate::problem::grasp_problem::GraspProblem;

/// The verification figures of one contact, from the clamped configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactReport {
    /// Finger index in the hand.
    pub finger: usize,
    /// Grasp type of the contact.
    pub grasp: GraspType,
    /// Distance from the offset contact to the segment point (pinch) or the
    /// tip-sphere centre (precision), metres.
    pub position_error: f64,
    /// `axis · n`: distal segment direction against the contact normal.
    pub axis_dot: f64,
    /// `pad · n` (pinch: must be below `pad_max_dot`).
    pub pad_dot: f64,
    /// Distance along the segment from its start to the contact (m), pinch only.
    pub slide: Option<f64>,
    /// Position within tolerance.
    pub position_ok: bool,
    /// Orientation condition holds (pinch: `|axis·n| <= tol`; precision: `axis·n <= max`).
    pub orientation_ok: bool,
    /// Pinch: the pad faces the object. Always true for precision.
    pub pad_ok: bool,
}

impl ContactReport {
    /// All conditions hold.
    #[must_use]
    pub fn ok(&self) -> bool {
        self.position_ok && self.orientation_ok && self.pad_ok
    }
}

/// A joint whose value (after clamping the DOF) is outside its own limits:
/// only possible for mimic joints whose limits disagree with their source.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitViolation {
    /// Joint index in the hand.
    pub joint: usize,
    /// Its value (rad or m).
    pub value: f64,
    /// Its lower limit.
    pub lower: f64,
    /// Its upper limit.
    pub upper: f64,
}

/// The verification of one configuration.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Verification {
    /// DOF values after clamping (rad or m).
    pub dofs: Vec<f64>,
    /// One report per contact.
    pub contacts: Vec<ContactReport>,
    /// Mimic joints outside their limits.
    pub limit_violations: Vec<LimitViolation>,
    /// How far (m) the wrist origin is outside the problem's box (0 inside or without one).
    pub wrist_box_violation: f64,
    /// The angle (rad) by which the approach axis is outside its cone (0 inside or without one).
    pub approach_violation: f64,
}

impl Verification {
    /// Every condition holds.
    #[must_use]
    pub fn feasible(&self) -> bool {
        self.limit_violations.is_empty()
            && self.contacts.iter().all(ContactReport::ok)
            && self.wrist_box_violation <= WRIST_BOX_TOLERANCE
            && self.approach_violation <= APPROACH_TOLERANCE
    }

    /// How far from feasible, in units of the tolerances: 0 exactly when
    /// feasible, positive otherwise (infinite when a figure is NaN). Ranks
    /// infeasible answers.
    #[must_use]
    pub fn violation(&self, options: &SolveOptions) -> f64 {
        if self.feasible() {
            return 0.0;
        }
        let mut worst: f64 = f64::MIN_POSITIVE;
        for c in &self.contacts {
            worst = worst.max(c.position_error / options.position_tolerance - 1.0);
            let orientation = match c.grasp {
                GraspType::Pinch => c.axis_dot.abs() - options.orientation_tolerance,
                GraspType::Precision => c.axis_dot - options.precision_max_axis_dot,
            };
            worst = worst.max(orientation / options.orientation_tolerance);
            if c.grasp == GraspType::Pinch {
                worst =
                    worst.max((c.pad_dot - options.pad_max_dot) / options.orientation_tolerance);
            }
        }
        worst = worst.max(self.wrist_box_violation / WRIST_BOX_TOLERANCE - 1.0);
        worst = worst.max(self.approach_violation / APPROACH_TOLERANCE - 1.0);
        for v in &self.limit_violations {
            worst = worst.max(((v.value - v.upper).max(v.lower - v.value)) / 1e-3);
        }
        // `f64::max` skips NaN: a NaN figure must not look like a near miss.
        let nan = self
            .contacts
            .iter()
            .any(|c| c.position_error.is_nan() || c.axis_dot.is_nan() || c.pad_dot.is_nan())
            || self.wrist_box_violation.is_nan()
            || self.approach_violation.is_nan();
        if nan {
            f64::INFINITY
        } else {
            worst
        }
    }
}

/// Largest accepted distance (m) of the wrist origin outside its box.
pub const WRIST_BOX_TOLERANCE: f64 = 1e-5;
/// Largest accepted angle (rad) of the approach axis outside its cone.
pub const APPROACH_TOLERANCE: f64 = 1e-4;

/// Tolerance on mimic joint limits for rounding in `m q + o` (rad or m).
const MIMIC_LIMIT_SLACK: f64 = 1e-9;

/// Verifies wrist pose `x_wh` and DOF values `q` for `problem`.
#[must_use]
pub fn verify(
    hand: &Hand,
    problem: &GraspProblem,
    x_wh: &Isometry3<f64>,
    q: &[f64],
    options: &SolveOptions,
) -> Verification {
    let mut v = Verification::default();
    verify_into(&mut v, hand, problem, x_wh, q, options);
    v.shrink_to_fit();
    v
}

impl Verification {
    /// An empty verification with room for `problem` on `hand`: [`verify_into`]
    /// refills it without allocating.
    #[must_use]
    pub fn for_problem(hand: &Hand, problem: &GraspProblem) -> Self {
        Self {
            dofs: Vec::with_capacity(hand.dofs.len()),
            contacts: Vec::with_capacity(problem.contacts.len()),
            limit_violations: Vec::with_capacity(hand.joints.len()),
            wrist_box_violation: 0.0,
            approach_violation: 0.0,
        }
    }

    /// Drops the vectors' spare room (an answer keeps only what it holds; no
    /// limit violation then holds no allocation).
    pub fn shrink_to_fit(&mut self) {
        self.dofs.shrink_to_fit();
        self.contacts.shrink_to_fit();
        self.limit_violations.shrink_to_fit();
    }
}

/// [`verify`] into `out`, whose vectors are cleared and refilled: with the
/// room of [`Verification::for_problem`] nothing is allocated (the LM loop
/// verifies its near-feasible steps this way).
pub fn verify_into(
    out: &mut Verification,
    hand: &Hand,
    problem: &GraspProblem,
    x_wh: &Isometry3<f64>,
    q: &[f64],
    options: &SolveOptions,
) {
    out.dofs.clear();
    out.dofs.extend(
        q.iter()
            .zip(&hand.dofs)
            .map(|(&v, d)| v.clamp(d.lower, d.upper)),
    );
    let dofs = &out.dofs;
    out.limit_violations.clear();
    out.limit_violations.extend(
        hand.joints
            .iter()
            .enumerate()
            .filter(|(_, j)| j.is_mimic && j.coupling.is_some())
            .filter_map(|(i, j)| {
                let value = j.value(dofs);
                let outside =
                    value < j.lower - MIMIC_LIMIT_SLACK || value > j.upper + MIMIC_LIMIT_SLACK;
                outside.then_some(LimitViolation {
                    joint: i,
                    value,
                    lower: j.lower,
                    upper: j.upper,
                })
            }),
    );
    out.contacts.clear();
    out.contacts.extend(problem.contacts.iter().map(|contact| {
        let finger = &hand.fingers[contact.finger];
        let pose = distal_pose(hand, finger, x_wh, dofs);
        let start = pose * nalgebra::Point3::from(finger.spec.segment_start);
        let axis = pose.rotation * finger.geometry.axis.into_inner();
        let pad = pose.rotation * finger.geometry.pad.into_inner();
        let n = contact.normal.into_inner();
        let axis_dot = axis.dot(&n);
        let pad_dot = pad.dot(&n);
        let (error, slide, orientation_ok) = match contact.grasp {
            GraspType::Pinch => {
                let slide = (contact.target - start.coords)
                    .dot(&axis)
                    .clamp(0.0, finger.geometry.length);
                let error = (start.coords + axis * slide - contact.target).norm();
                (
                    error,
                    Some(slide),
                    axis_dot.abs() <= options.orientation_tolerance,
                )
            }
            GraspType::Precision => {
                let end = pose * nalgebra::Point3::from(finger.spec.segment_end);
                let error = (end.coords - contact.target).norm();
                (error, None, axis_dot <= options.precision_max_axis_dot)
            }
        };
        ContactReport {
            finger: contact.finger,
            grasp: contact.grasp,
            position_error: error,
            axis_dot,
            pad_dot,
            slide,
            position_ok: error <= options.position_tolerance,
            orientation_ok,
            // The pad side is a pinch condition only.
            pad_ok: contact.grasp == GraspType::Precision || pad_dot < options.pad_max_dot,
        }
    }));
    out.wrist_box_violation = problem.wrist_box.map_or(0.0, |b| b.violation(x_wh));
    out.approach_violation = problem.approach.map_or(0.0, |c| c.violation(x_wh));
}
