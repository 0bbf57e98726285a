//! Constraints on the wrist from the robot that carries the hand (paper
//! section 3.2): a box for its position and a cone for its approach direction.
//!
//! * Position box: every coordinate of the wrist origin `t` (world frame, m)
//!   within `[lower, upper]`; two exponential bound terms per axis, normalised
//!   by the hand scale.
//! * Approach cone: a hand axis `a_H` (e.g. the palm normal), turned into the
//!   world, within `max_angle` of a world direction `d`:
//!   `g = cos(max_angle) − (R a_H) · d <= 0`, with `∂g/∂ω = −(R a_H) × d`.
//!
//! Both are checked exactly by the verification.

use nalgebra::{Isometry3, Unit, Vector3};

use crate::error::{Error, Result};

/// The wrist origin must stay in this axis-aligned box (world frame, m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WristBox {
    /// Lower corner (m).
    pub lower: Vector3<f64>,
    /// Upper corner (m).
    pub upper: Vector3<f64>,
}

/// A hand axis must point within a cone around a world direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApproachCone {
    /// The axis in the hand (URDF root) frame, e.g. the palm normal.
    pub hand_axis: Unit<Vector3<f64>>,
    /// The cone's axis in the world frame.
    pub direction: Unit<Vector3<f64>>,
    /// Half-angle of the cone (rad), in `[0, π]`.
    pub max_angle: f64,
}

impl WristBox {
    /// A box; `lower <= upper` per axis, finite.
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::InvalidOption`].
    pub fn new(lower: Vector3<f64>, upper: Vector3<f64>) -> Result<Self> {
        if lower.iter().chain(upper.iter()).any(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                what: "wrist box".into(),
            });
        }
        if lower.iter().zip(upper.iter()).any(|(l, u)| l > u) {
            return Err(Error::InvalidOption {
                option: "wrist_box",
                message: format!("lower {lower:?} exceeds upper {upper:?}"),
            });
        }
        Ok(Self { lower, upper })
    }

    /// How far (m) the wrist origin is outside the box (0 inside).
    #[must_use]
    pub fn violation(&self, x_wh: &Isometry3<f64>) -> f64 {
        let t = x_wh.translation.vector;
        (0..3)
            .map(|k| (self.lower[k] - t[k]).max(t[k] - self.upper[k]).max(0.0))
            .fold(0.0, f64::max)
    }
}

impl ApproachCone {
    /// A cone; the two axes are normalised.
    ///
    /// # Errors
    /// [`Error::NonFinite`], or [`Error::InvalidOption`] for a zero axis or an
    /// angle outside `[0, π]`.
    pub fn new(hand_axis: Vector3<f64>, direction: Vector3<f64>, max_angle: f64) -> Result<Self> {
        if hand_axis
            .iter()
            .chain(direction.iter())
            .any(|v| !v.is_finite())
            || !max_angle.is_finite()
        {
            return Err(Error::NonFinite {
                what: "approach cone".into(),
            });
        }
        if hand_axis.norm() < 1e-9 || direction.norm() < 1e-9 {
            return Err(Error::InvalidOption {
                option: "approach",
                message: "axis and direction must be non-zero".into(),
            });
        }
        if !(0.0..=std::f64::consts::PI).contains(&max_angle) {
            return Err(Error::InvalidOption {
                option: "approach",
                message: format!("max_angle {max_angle} rad outside [0, pi]"),
            });
        }
        Ok(Self {
            hand_axis: Unit::new_normalize(hand_axis),
            direction: Unit::new_normalize(direction),
            max_angle,
        })
    }

    /// The angle (rad) by which the hand axis lies outside the cone (0 inside).
    #[must_use]
    pub fn violation(&self, x_wh: &Isometry3<f64>) -> f64 {
        let c = (x_wh.rotation * self.hand_axis.into_inner())
            .dot(&self.direction)
            .clamp(-1.0, 1.0);
        (c.acos() - self.max_angle).max(0.0)
    }
}
