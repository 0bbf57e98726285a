//! What a URDF does not say about a finger: where its pad and tip are.
//!
//! The contact model of Borst et al. (2002), section 2.1: the distal link is a
//! cylinder of radius `r` around the *distal segment* from `segment_start` to
//! `segment_end`, capped by a sphere of the same radius centred on
//! `segment_end`. Both points are in the frame of the finger's distal `link`,
//! in metres. `pad` points from the axis to the palmar side (the finger pad),
//! also in the link frame; only its component perpendicular to the segment is
//! used.

use nalgebra::{Unit, Vector3};

use crate::error::{Error, Result};

/// Contact geometry of one finger, in the frame of its distal link.
#[derive(Debug, Clone, PartialEq)]
pub struct FingerSpec {
    /// Unique finger name (e.g. "thumb", "index").
    pub name: String,
    /// Name of the URDF link the segment is fixed to.
    pub link: String,
    /// Start of the distal segment, link frame, metres.
    pub segment_start: Vector3<f64>,
    /// End of the distal segment (fingertip sphere centre), link frame, metres.
    pub segment_end: Vector3<f64>,
    /// Palmar direction, link frame (normalised and made perpendicular to the segment on use).
    pub pad: Vector3<f64>,
    /// Fingertip and distal cylinder radius, metres.
    pub radius: f64,
}

/// The derived, validated contact geometry of a finger (link frame).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FingerGeometry {
    /// Segment length `L`, metres.
    pub(crate) length: f64,
    /// Unit segment axis from start to end, link frame.
    pub(crate) axis: Unit<Vector3<f64>>,
    /// Unit pad direction perpendicular to `axis`, link frame.
    pub(crate) pad: Unit<Vector3<f64>>,
}

impl FingerSpec {
    /// A finger spec; see the field docs for frames and units.
    #[must_use]
    pub fn new(
        name: impl Into<String>,
        link: impl Into<String>,
        segment_start: Vector3<f64>,
        segment_end: Vector3<f64>,
        pad: Vector3<f64>,
        radius: f64,
    ) -> Self {
        Self {
            name: name.into(),
            link: link.into(),
            segment_start,
            segment_end,
            pad,
            radius,
        }
    }

    /// Checks the numbers and derives the unit axis and pad.
    ///
    /// # Errors
    /// [`Error::InvalidFinger`] for non-finite numbers, a negative radius, a
    /// segment shorter than 1 µm, or a pad (anti)parallel to the segment.
    pub(crate) fn geometry(&self) -> Result<FingerGeometry> {
        let bad = |message: &str| Error::InvalidFinger {
            finger: self.name.clone(),
            message: message.to_owned(),
        };
        let finite = self.segment_start.iter().all(|v| v.is_finite())
            && self.segment_end.iter().all(|v| v.is_finite())
            && self.pad.iter().all(|v| v.is_finite())
            && self.radius.is_finite();
        if !finite {
            return Err(bad("non-finite number in the spec"));
        }
        if self.name.is_empty() {
            return Err(bad("empty finger name"));
        }
        if self.radius < 0.0 {
            return Err(bad("negative radius"));
        }
        let along = self.segment_end - self.segment_start;
        let length = along.norm();
        if length < 1e-6 {
            return Err(bad(&format!(
                "segment is {length:e} m long; start and end must differ by at least 1 µm"
            )));
        }
        let axis = Unit::new_normalize(along);
        let pad_perp = self.pad - axis.into_inner() * axis.dot(&self.pad);
        if pad_perp.norm() < 1e-6 * self.pad.norm().max(1.0) || self.pad.norm() < 1e-12 {
            return Err(bad("pad direction is zero or parallel to the segment"));
        }
        Ok(FingerGeometry {
            length,
            axis,
            pad: Unit::new_normalize(pad_perp),
        })
    }
}
