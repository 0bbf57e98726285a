//! Starting configurations.
//!
//! The paper assumes an initial hand configuration is given. When it is not,
//! the wrist is placed by the best rigid fit of the hand, at given joint values,
//! onto the contacts: with hand-frame contact points `h_i` (pinch: the middle
//! of the distal segment; precision: the tip-sphere centre) and hand-frame
//! directions `d_i` (pinch: the pad; precision: halfway between pad and axis),
//! the rotation `R` and translation `t` minimise
//!
//! ```text
//! Σ |R h_i + t − c_i|² + w Σ |R d_i + n_i|²
//! ```
//!
//! which is Wahba's problem on `H = Σ (h_i − h̄)(c_i − c̄)ᵀ − w Σ d_i n_iᵀ`:
//! with `H = U S Vᵀ`, `R = V diag(1, 1, det(V Uᵀ)) Uᵀ` and `t = c̄ − R h̄`.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::Rng;

use crate::model::contact::GraspType;
use crate::model::hand::Hand;
use crate::model::kinematics::distal_pose;
use crate::problem::grasp_problem::GraspProblem;

/// A start given by the caller (as when a grasp is tracked or refined online).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Initial {
    /// Wrist pose `X_WH`; `None`: placed by the rigid fit.
    pub wrist: Option<Isometry3<f64>>,
    /// DOF values (rad or m), shape `(n_dofs,)`; `None`: mid range.
    pub dofs: Option<Vec<f64>>,
}

/// The rigid fit of the hand at DOF values `q` onto the contacts; `direction_weight`
/// is `w` above in units of the squared hand scale.
#[must_use]
pub(crate) fn rigid_fit(
    hand: &Hand,
    problem: &GraspProblem,
    q: &[f64],
    direction_weight: f64,
) -> Isometry3<f64> {
    let n = problem.contacts.len() as f64;
    // Per contact: the hand-frame point `h_i` and direction `d_i` (one buffer).
    let mut hd: Vec<(Vector3<f64>, Vector3<f64>)> = Vec::with_capacity(problem.contacts.len());
    for contact in &problem.contacts {
        let finger = &hand.fingers[contact.finger];
        let pose = distal_pose(hand, finger, &Isometry3::identity(), q);
        let local = match contact.grasp {
            GraspType::Pinch => 0.5 * (finger.spec.segment_start + finger.spec.segment_end),
            GraspType::Precision => finger.spec.segment_end,
        };
        let pad = finger.geometry.pad.into_inner();
        let dir = match contact.grasp {
            GraspType::Pinch => pad,
            GraspType::Precision => (pad + finger.geometry.axis.into_inner()).normalize(),
        };
        hd.push(((pose * Point3::from(local)).coords, pose.rotation * dir));
    }
    let h_mean = hd.iter().map(|(h, _)| h).sum::<Vector3<f64>>() / n;
    let c_mean = problem
        .contacts
        .iter()
        .map(|c| c.target)
        .sum::<Vector3<f64>>()
        / n;
    let w = direction_weight * hand.scale * hand.scale;
    let mut h = Matrix3::zeros();
    for ((hi, di), c) in hd.iter().zip(&problem.contacts) {
        h += (hi - h_mean) * (c.target - c_mean).transpose();
        h -= w * di * c.normal.transpose();
    }
    let rotation = wahba(&h);
    let t = c_mean - rotation * h_mean;
    Isometry3::from_parts(Translation3::from(t), rotation)
}

/// The rotation maximising `tr(R H)`-type alignment for `H = Σ a bᵀ` (a: body, b: world).
fn wahba(h: &Matrix3<f64>) -> UnitQuaternion<f64> {
    let svd = h.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return UnitQuaternion::identity();
    };
    let v = v_t.transpose();
    let d = (v * u.transpose()).determinant().signum();
    let r = v
        * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, if d == 0.0 { 1.0 } else { d }))
        * u.transpose();
    if r.iter().all(|x| x.is_finite()) {
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r))
    } else {
        UnitQuaternion::identity()
    }
}

/// Random DOF values inside the central 80 % of each range (continuous joints in
/// `[−π, π]`, fixed-range DOF at their value).
pub(crate) fn random_configuration<R: Rng>(hand: &Hand, rng: &mut R) -> Vec<f64> {
    hand.dofs
        .iter()
        .map(|d| {
            let u: f64 = unit(rng);
            if d.lower.is_finite() && d.upper.is_finite() {
                lerp(d.lower, d.upper, 0.1 + 0.8 * u)
            } else {
                std::f64::consts::PI * (2.0 * u - 1.0)
            }
        })
        .collect()
}

/// A uniform number in `[0, 1)` from 53 random bits.
pub(crate) fn unit<R: Rng>(rng: &mut R) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// `a + (b − a) t` without overflow for huge `a`, `b` (finite for finite inputs, `t ∈ [0, 1]`).
pub(crate) fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a * (1.0 - t) + b * t
}
