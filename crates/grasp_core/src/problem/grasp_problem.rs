//! A grasp problem: contacts on an object, the finger and grasp type of each.
//!
//! Contact `i` is a surface point `p_i` (world frame, metres) with outward unit
//! normal `n_i`. The solver works with the *offset contact*
//! `c_i = p_i + r_f n_i` (paper section 3.1), where `r_f` is the radius of the
//! finger's tip: for a pinch it must lie on the distal segment, for a precision
//! grasp at its end (the fingertip sphere centre).

use std::sync::Arc;

use nalgebra::{Isometry3, Unit, Vector3};

use crate::collision::CollisionScene;

use crate::error::{Error, Result};
use crate::model::contact::{Contact, GraspType};
use crate::model::hand::Hand;
use crate::problem::wrist_limits::{ApproachCone, WristBox};

/// A validated grasp problem for one hand.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspProblem {
    pub(crate) contacts: Vec<Contact>,
    pub(crate) fixed_wrist: Option<Isometry3<f64>>,
    pub(crate) wrist_box: Option<WristBox>,
    pub(crate) approach: Option<ApproachCone>,
    /// DOF held at a value: `(dof, value)`.
    pub(crate) held: Vec<(usize, f64)>,
    /// Values of the DOF that move no contact's finger (rad or m); `None`: mid range.
    pub(crate) rest: Option<Vec<f64>>,
    /// Obstacles to check against (and avoid, if the scene says so).
    pub(crate) collision: Option<Arc<CollisionScene>>,
}

/// Largest accepted contact coordinate (m): beyond it the rounding of `f64`
/// positions (~1e-16 relative) approaches the micrometres a tolerance needs.
pub const MAX_COORDINATE: f64 = 1e6;

/// Tolerance on the length of a given normal before it is refused (it is
/// renormalised within it).
pub const NORMAL_LENGTH_TOLERANCE: f64 = 1e-3;

impl GraspProblem {
    /// Validates contacts against `hand`.
    ///
    /// # Arguments
    /// * `points`, `normals` — shape `(n, 3)`, world frame; points in metres.
    /// * `fingers` — one finger name per contact, no repeats.
    /// * `grasp` — one grasp type per contact, or a single one for all.
    ///
    /// # Errors
    /// [`Error::ShapeMismatch`], [`Error::NonFinite`], [`Error::InvalidNormal`],
    /// [`Error::UnknownName`] or [`Error::RepeatedFinger`].
    pub fn new(
        hand: &Hand,
        points: &[[f64; 3]],
        normals: &[[f64; 3]],
        fingers: &[&str],
        grasp: &[GraspType],
    ) -> Result<Self> {
        let n = points.len();
        let shape = |what: &str, expected: String, got: String| Error::ShapeMismatch {
            what: what.to_owned(),
            expected,
            got,
        };
        if n == 0 {
            return Err(shape(
                "points",
                "(n, 3) with n >= 1".into(),
                "(0, 3)".into(),
            ));
        }
        if normals.len() != n {
            return Err(shape(
                "normals",
                format!("({n}, 3)"),
                format!("({}, 3)", normals.len()),
            ));
        }
        if fingers.len() != n {
            return Err(shape(
                "fingers",
                format!("{n} names"),
                format!("{} names", fingers.len()),
            ));
        }
        if grasp.len() != n && grasp.len() != 1 {
            return Err(shape(
                "grasp",
                format!("1 or {n} grasp types"),
                format!("{}", grasp.len()),
            ));
        }
        if points.iter().flatten().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                what: "points".into(),
            });
        }
        if points.iter().flatten().any(|v| v.abs() > MAX_COORDINATE) {
            return Err(Error::InvalidOption {
                option: "points",
                message: format!(
                    "a coordinate beyond {MAX_COORDINATE:e} m from the world origin: too far for \
                     millimetre tolerances in double precision (move the world origin nearer)"
                ),
            });
        }
        if normals.iter().flatten().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                what: "normals".into(),
            });
        }
        let mut contacts = Vec::with_capacity(n);
        for i in 0..n {
            let finger = hand.finger_index(fingers[i])?;
            if contacts.iter().any(|c: &Contact| c.finger == finger) {
                return Err(Error::RepeatedFinger {
                    finger: fingers[i].to_owned(),
                });
            }
            let normal = Vector3::from(normals[i]);
            let norm = normal.norm();
            if (norm - 1.0).abs() > NORMAL_LENGTH_TOLERANCE {
                return Err(Error::InvalidNormal { index: i, norm });
            }
            let normal = Unit::new_normalize(normal);
            let point = Vector3::from(points[i]);
            let radius = hand.fingers[finger].spec.radius;
            contacts.push(Contact {
                finger,
                point,
                normal,
                grasp: grasp[if grasp.len() == 1 { 0 } else { i }],
                target: point + normal.into_inner() * radius,
            });
        }
        Ok(Self {
            contacts,
            fixed_wrist: None,
            wrist_box: None,
            approach: None,
            held: Vec::new(),
            rest: None,
            collision: None,
        })
    }

    /// Holds the wrist at `X_WH` (only the finger joints move).
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a pose with NaN or infinite entries.
    pub fn with_fixed_wrist(mut self, x_wh: Isometry3<f64>) -> Result<Self> {
        check_fixed_wrist(&x_wh)?;
        self.fixed_wrist = Some(x_wh);
        Ok(self)
    }

    /// Keeps the wrist origin inside a box (world frame, m).
    #[must_use]
    pub fn with_wrist_box(mut self, b: WristBox) -> Self {
        self.wrist_box = Some(b);
        self
    }

    /// Keeps a hand axis within a cone around a world direction.
    #[must_use]
    pub fn with_approach(mut self, cone: ApproachCone) -> Self {
        self.approach = Some(cone);
        self
    }

    /// Holds the named joints at the given values (rad or m; a mimic joint holds
    /// its DOF through the coupling).
    ///
    /// # Errors
    /// As [`Hand::dofs_from_joint_values`], and [`Error::InvalidOption`] for a
    /// value outside the joint's limits.
    pub fn with_held_joints(mut self, hand: &Hand, values: &[(&str, f64)]) -> Result<Self> {
        let q = dofs_within_limits(hand, values, "hold")?;
        for &(name, _) in values {
            let j = hand.movable_joint_index(name)?;
            if let Some(c) = hand.joints()[j].coupling {
                if !self.held.iter().any(|(d, _)| *d == c.dof) {
                    self.held.push((c.dof, q[c.dof]));
                }
            }
        }
        Ok(self)
    }

    /// The posture (rad or m) of the DOF that move no contact's finger (unused
    /// fingers); the joints not named stay at mid range. Without it, a solve
    /// avoiding collisions holds them at zero clamped into their limits.
    ///
    /// # Errors
    /// As [`GraspProblem::with_held_joints`].
    pub fn with_rest_posture(mut self, hand: &Hand, values: &[(&str, f64)]) -> Result<Self> {
        self.rest = Some(dofs_within_limits(hand, values, "rest")?);
        Ok(self)
    }

    /// Checks the answer against the obstacles of `scene` (and avoids them
    /// during the solve when `scene.settings().avoid`, which also holds the
    /// unused fingers straight unless a rest posture is given: see
    /// [`GraspProblem::with_rest_posture`]). The scene's model must have been
    /// built for the hand that solves.
    #[must_use]
    pub fn with_collision_scene(mut self, scene: Arc<CollisionScene>) -> Self {
        self.collision = Some(scene);
        self
    }

    /// The collision scene, if any.
    #[must_use]
    pub fn collision_scene(&self) -> Option<&CollisionScene> {
        self.collision.as_deref()
    }

    /// The contacts, in input order.
    #[must_use]
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// The fixed wrist pose, if any.
    #[must_use]
    pub fn fixed_wrist(&self) -> Option<&Isometry3<f64>> {
        self.fixed_wrist.as_ref()
    }
}

/// The check of [`GraspProblem::with_fixed_wrist`]: every entry finite.
pub(crate) fn check_fixed_wrist(x_wh: &Isometry3<f64>) -> Result<()> {
    if x_wh.to_homogeneous().iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite {
            what: "fixed wrist pose".into(),
        })
    }
}

/// DOF values from named joint values (mid range elsewhere), each within its limits;
/// the check of [`GraspProblem::with_held_joints`] and
/// [`GraspProblem::with_rest_posture`].
pub(crate) fn dofs_within_limits(
    hand: &Hand,
    values: &[(&str, f64)],
    option: &'static str,
) -> Result<Vec<f64>> {
    let q = hand.dofs_from_joint_values(values, hand.mid_configuration())?;
    for &(name, value) in values {
        let j = &hand.joints()[hand.movable_joint_index(name)?];
        let v = j.value(&q);
        if v < j.lower || v > j.upper {
            return Err(Error::InvalidOption {
                option,
                message: format!(
                    "joint '{name}' = {value} is outside [{}, {}]",
                    j.lower, j.upper
                ),
            });
        }
    }
    Ok(q)
}
