//! Generated problems with known answers, for tests and benchmarks.
//!
//! *Reachable* problems are read off the hand: random DOF values inside the
//! limits and a random wrist pose; then for each chosen finger a contact on its
//! distal segment (pinch: a random slide, a normal perpendicular to the segment
//! within 60° of the reversed pad; precision: the tip-sphere centre, a normal
//! within 60° of the reversed pad-and-axis direction with `axis · n <= 0`), and
//! the surface point one radius beyond it. A configuration realising the grasp
//! exists by construction.
//!
//! *Unreachable* problems are certified by a reach bound: every point of a
//! finger's segment lies within `R_f = Σ |joint origin offsets| + max(|start|,
//! |end|) + prismatic travel` of the root origin, whatever the joints, so two
//! offset contacts further apart than `R_a + R_b` cannot both be reached by
//! fingers `a` and `b` of one hand, for any wrist pose.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::Rng;

use crate::model::contact::GraspType;
use crate::model::hand::Hand;
use crate::problem::initial::{lerp, random_configuration, unit};
pub use crate::problem::reach::reach_bound;

/// A generated problem: surface points and normals (world frame), and for a
/// reachable one the configuration it was read off.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneratedProblem {
    /// Surface points, shape `(n, 3)`, metres.
    pub points: Vec<[f64; 3]>,
    /// Outward unit normals, shape `(n, 3)`.
    pub normals: Vec<[f64; 3]>,
    /// Finger index per contact.
    pub fingers: Vec<usize>,
    /// Grasp type per contact.
    pub grasp: Vec<GraspType>,
    /// The wrist pose it was read off (reachable problems).
    pub wrist: Isometry3<f64>,
    /// The DOF values it was read off (reachable problems).
    pub dofs: Vec<f64>,
}

fn unit_vector<R: Rng>(rng: &mut R) -> Vector3<f64> {
    loop {
        let v = Vector3::new(
            2.0 * unit(rng) - 1.0,
            2.0 * unit(rng) - 1.0,
            2.0 * unit(rng) - 1.0,
        );
        let n = v.norm();
        if n > 1e-3 && n <= 1.0 {
            return v / n;
        }
    }
}

/// A direction within `max_angle` (rad) of the unit vector `axis`.
fn within_cone<R: Rng>(axis: &Vector3<f64>, max_angle: f64, rng: &mut R) -> Vector3<f64> {
    let perp = axis.cross(&unit_vector(rng)).normalize();
    let angle = max_angle * unit(rng);
    (axis * angle.cos() + perp * angle.sin()).normalize()
}

/// A reachable problem for `fingers` with one grasp type per finger.
///
/// # Errors
/// [`crate::Error::UnknownName`] for a finger index out of range,
/// [`crate::Error::ShapeMismatch`] when `grasp` is not one per finger, and the
/// errors of [`Hand::link_poses`] (non-finite joint values from unusable limits).
pub fn reachable<R: Rng>(
    hand: &Hand,
    fingers: &[usize],
    grasp: &[GraspType],
    rng: &mut R,
) -> crate::Result<GeneratedProblem> {
    if let Some(&bad) = fingers.iter().find(|&&f| f >= hand.fingers().len()) {
        return Err(crate::Error::UnknownName {
            kind: "finger index",
            name: bad.to_string(),
            known: format!("0..{}", hand.fingers().len()),
        });
    }
    if grasp.len() != fingers.len() {
        return Err(crate::Error::ShapeMismatch {
            what: "grasp".into(),
            expected: format!("{} grasp types", fingers.len()),
            got: grasp.len().to_string(),
        });
    }
    let dofs = random_full_range(hand, rng);
    let rotation =
        UnitQuaternion::from_scaled_axis(unit_vector(rng) * std::f64::consts::PI * unit(rng));
    let translation = unit_vector(rng) * hand.scale() * unit(rng);
    let wrist = Isometry3::from_parts(Translation3::from(translation), rotation);
    let poses = hand.link_poses(&dofs)?;
    let cone = 60f64.to_radians();
    let mut points = Vec::new();
    let mut normals = Vec::new();
    for (&f, &g) in fingers.iter().zip(grasp) {
        let finger = &hand.fingers()[f];
        let x_wd = wrist * poses[finger.link];
        let axis = x_wd.rotation * finger.geometry.axis.into_inner();
        let pad = x_wd.rotation * finger.geometry.pad.into_inner();
        let (centre, normal) = match g {
            GraspType::Pinch => {
                let slide = finger.segment_length() * unit(rng);
                let local = finger.spec.segment_start + finger.geometry.axis.into_inner() * slide;
                // Rotate −pad about the axis by up to 60°: stays ⊥ axis, pad·n <= −0.5.
                let phi = cone * (2.0 * unit(rng) - 1.0);
                let side = axis.cross(&pad);
                (
                    (x_wd * Point3::from(local)).coords,
                    -(pad * phi.cos() + side * phi.sin()),
                )
            }
            GraspType::Precision => {
                let mean = -(pad + axis).normalize();
                let n = loop {
                    let n = within_cone(&mean, cone, rng);
                    if axis.dot(&n) <= -0.05 {
                        break n;
                    }
                };
                ((x_wd * Point3::from(finger.spec.segment_end)).coords, n)
            }
        };
        points.push((centre - normal * finger.spec.radius).into());
        normals.push(normal.into());
    }
    Ok(GeneratedProblem {
        points,
        normals,
        fingers: fingers.to_vec(),
        grasp: grasp.to_vec(),
        wrist,
        dofs,
    })
}

/// Uniform DOF values over the whole range of each DOF.
fn random_full_range<R: Rng>(hand: &Hand, rng: &mut R) -> Vec<f64> {
    let mut q = random_configuration(hand, rng);
    for (v, d) in q.iter_mut().zip(hand.dofs()) {
        if d.lower.is_finite() && d.upper.is_finite() {
            *v = lerp(d.lower, d.upper, unit(rng));
        }
    }
    q
}

/// A certified unreachable problem: a reachable one whose last contact is moved
/// (with its normal) so far from the first that no wrist pose can reach both.
///
/// # Errors
/// [`crate::Error::InvalidOption`] unless the first and last fingers differ (one
/// finger alone reaches any single contact by moving the wrist).
pub fn unreachable<R: Rng>(
    hand: &Hand,
    fingers: &[usize],
    grasp: &[GraspType],
    rng: &mut R,
) -> crate::Result<GeneratedProblem> {
    let (Some(&a), Some(&b)) = (fingers.first(), fingers.last()) else {
        return Err(two_fingers());
    };
    if a == b {
        return Err(two_fingers());
    }
    let mut p = reachable(hand, fingers, grasp, rng)?;
    let last = p.points.len() - 1;
    let (ra, rb) = (hand.fingers()[a].spec.radius, hand.fingers()[b].spec.radius);
    let c_a = Vector3::from(p.points[0]) + Vector3::from(p.normals[0]) * ra;
    let bound = reach_bound(hand, a) + reach_bound(hand, b);
    let distance = bound * (1.05 + 0.5 * unit(rng));
    let c_b = c_a + unit_vector(rng) * distance;
    let n_b = Vector3::from(p.normals[last]);
    p.points[last] = (c_b - n_b * rb).into();
    Ok(p)
}

fn two_fingers() -> crate::Error {
    crate::Error::InvalidOption {
        option: "fingers",
        message: "an unreachable problem needs two different fingers, first and last".into(),
    }
}
