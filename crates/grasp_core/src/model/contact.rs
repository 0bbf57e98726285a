//! One contact of a grasp: a surface point and outward normal (world frame),
//! the finger that touches it and how (pinch or precision).

use nalgebra::{Unit, Vector3};

use crate::error::{Error, Result};

/// How a finger touches its contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GraspType {
    /// The pad of the distal link lies on the surface (paper eq. 3-6, 13).
    Pinch,
    /// The fingertip sphere touches the surface (paper eq. 14-16).
    Precision,
}

impl GraspType {
    /// "pinch" or "precision".
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Pinch => "pinch",
            Self::Precision => "precision",
        }
    }
}

impl std::str::FromStr for GraspType {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        match s {
            "pinch" => Ok(Self::Pinch),
            "precision" => Ok(Self::Precision),
            other => Err(Error::UnknownName {
                kind: "grasp type",
                name: other.to_owned(),
                known: "pinch, precision".to_owned(),
            }),
        }
    }
}

/// One contact, validated against a hand.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// Finger index in the hand.
    pub finger: usize,
    /// Surface point, world frame (m).
    pub point: Vector3<f64>,
    /// Outward unit normal, world frame.
    pub normal: Unit<Vector3<f64>>,
    /// Grasp type.
    pub grasp: GraspType,
    /// The offset contact `p + r n` (m), where the segment must reach.
    pub target: Vector3<f64>,
}
