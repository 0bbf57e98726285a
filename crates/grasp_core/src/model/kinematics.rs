//! Forward kinematics of one finger chain and its analytic Jacobian columns.
//!
//! For a finger whose distal link `D` hangs off the root `H` through joints
//! `j_1 .. j_k`, and a wrist pose `X_WH`,
//!
//! ```text
//! X_WD(q) = X_WH * Π_i ( X_{P_i J_i} * M_i(q_{j_i}) ),   q_{j} = m_j * q_{dof(j)} + o_j
//! ```
//!
//! with `M_i` a rotation about (revolute) or translation along (prismatic) the
//! joint axis. For a point `p_W` fixed to the distal link and a direction `d_W`
//! fixed to it, joint `j` with world axis `a_W` through the world point `o_W`
//! contributes, per unit of its DOF,
//!
//! ```text
//! revolute:   ∂p/∂q = m_j a × (p − o),   ∂d/∂q = m_j a × d
//! prismatic:  ∂p/∂q = m_j a,             ∂d/∂q = 0
//! ```
//!
//! and a DOF moving several joints of the chain (mimics) sums them. The wrist is
//! perturbed on the left, `X_WH ← (exp(δω) R, t + δt)`, so
//! `∂p/∂δt = I`, `∂p/∂δω = −[p − t]×` and `∂d/∂δω = −[d]×`.

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3, Vector4};

use crate::model::hand::{Finger, Hand, Joint};
use crate::model::urdf::JointKind;

/// One movable joint of a chain, in the world frame, for Jacobian columns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct JointColumn {
    /// Position of the DOF within the finger's sorted DOF list.
    pub(crate) local: usize,
    /// `∂q_joint / ∂q_dof`.
    pub(crate) multiplier: f64,
    /// Revolute or continuous (else prismatic).
    pub(crate) rotational: bool,
    /// Unit axis, world frame.
    pub(crate) axis_w: Vector3<f64>,
    /// A point on the axis, world frame (m).
    pub(crate) origin_w: Vector3<f64>,
}

/// World pose of a finger's distal link and the joint columns of its chain.
#[derive(Debug, Clone, Default)]
pub(crate) struct FingerState {
    /// `X_WD`, the distal link in the world.
    pub(crate) pose: Isometry3<f64>,
    /// Movable joints of the chain, root first.
    pub(crate) columns: Vec<JointColumn>,
}

/// Fills `out` for finger `finger` at wrist pose `X_WH` and DOF values `q` (rad or m).
///
/// The same products as [`distal_pose`] on the chain with its fixed joints
/// folded into the steps' origins, read from the steps (no lookup of the
/// joints), so the pose and columns are bit-identical to composing joint by joint
/// through [`compose_fixed`] and [`move_joint`].
pub(crate) fn finger_state(
    hand: &Hand,
    finger: &Finger,
    x_wh: &Isometry3<f64>,
    q: &[f64],
    out: &mut FingerState,
) {
    out.columns.clear();
    let mut pose = *x_wh;
    for step in &finger.steps {
        compose_origin(&mut pose, &step.origin, step.shift_only);
        let c = step.coupling;
        let rotational = matches!(step.kind, JointKind::Revolute | JointKind::Continuous);
        out.columns.push(JointColumn {
            local: step.local,
            multiplier: c.multiplier,
            rotational,
            axis_w: pose.rotation * step.axis.into_inner(),
            origin_w: pose.translation.vector,
        });
        let value = c.multiplier * q[c.dof] + c.offset;
        if rotational {
            pose.rotation *= UnitQuaternion::from_axis_angle(&step.axis, value);
        } else {
            move_joint(&mut pose, &hand.joints[step.joint], value);
        }
    }
    compose_origin(&mut pose, &finger.tail, finger.tail_shift_only);
    out.pose = pose;
}

/// True when `origin`'s rotation is exactly `(0, 0, 0, 1)` (i, j, k, w):
/// [`compose_fixed`] then only shifts the frame. `UnitQuaternion`'s `==` also
/// takes −q, so the coordinates are compared.
pub(crate) fn is_shift(origin: &Isometry3<f64>) -> bool {
    origin.rotation.quaternion().coords == Vector4::w()
}

/// [`compose_fixed`] with [`is_shift`] of `origin` known (`shift_only`).
#[inline]
fn compose_origin(pose: &mut Isometry3<f64>, origin: &Isometry3<f64>, shift_only: bool) {
    if shift_only {
        *pose *= origin.translation;
    } else {
        *pose *= origin;
    }
}

/// `pose ← pose * origin` for a fixed transform (a joint origin). An origin
/// without rotation (the common URDF `rpy="0 0 0"`) only shifts the frame:
/// composing its identity rotation would change nothing but the sign of a
/// quaternion component that is exactly −0.
#[inline]
fn compose_fixed(pose: &mut Isometry3<f64>, origin: &Isometry3<f64>) {
    compose_origin(pose, origin, is_shift(origin));
}

/// `pose ← pose * M(value)`, the joint's motion (rad or m) applied in its own
/// frame. A rotation moves no origin, so only the rotation is composed, and a
/// fixed joint does not move: the full product would add the zero translation
/// rotated (and compose the identity rotation), which changes nothing but the
/// sign of a component that is exactly −0.
#[inline]
fn move_joint(pose: &mut Isometry3<f64>, joint: &Joint, value: f64) {
    match joint.kind {
        JointKind::Revolute | JointKind::Continuous => {
            pose.rotation *= UnitQuaternion::from_axis_angle(&joint.axis, value);
        }
        JointKind::Prismatic => *pose *= joint.motion(value),
        JointKind::Fixed => {}
    }
}

impl FingerState {
    /// Adds `∂p/∂q_dof` for a world point `p_W` on the distal link into `out`
    /// (one `Vector3` per finger DOF, in the finger's DOF order), after zeroing it.
    pub(crate) fn point_columns(&self, p_w: &Vector3<f64>, out: &mut [Vector3<f64>]) {
        out.fill(Vector3::zeros());
        for c in &self.columns {
            let d = if c.rotational {
                c.axis_w.cross(&(p_w - c.origin_w))
            } else {
                c.axis_w
            };
            out[c.local] += d * c.multiplier;
        }
    }

    /// Adds `∂d/∂q_dof` for a world direction `d_W` fixed to the distal link.
    pub(crate) fn direction_columns(&self, d_w: &Vector3<f64>, out: &mut [Vector3<f64>]) {
        out.fill(Vector3::zeros());
        for c in self.columns.iter().filter(|c| c.rotational) {
            out[c.local] += c.axis_w.cross(d_w) * c.multiplier;
        }
    }

    /// A point given in the distal link frame, in the world (m).
    pub(crate) fn point(&self, p_d: &Vector3<f64>) -> Vector3<f64> {
        (self.pose * Point3::from(*p_d)).coords
    }

    /// A direction given in the distal link frame, in the world.
    pub(crate) fn direction(&self, d_d: &Vector3<f64>) -> Vector3<f64> {
        self.pose.rotation * d_d
    }
}

/// `X_WD` of a finger's distal link by plain composition (no Jacobian): the
/// independent path used by verification.
pub(crate) fn distal_pose(
    hand: &Hand,
    finger: &Finger,
    x_wh: &Isometry3<f64>,
    q: &[f64],
) -> Isometry3<f64> {
    finger.chain.iter().fold(*x_wh, |mut pose, &j| {
        let joint = &hand.joints[j];
        compose_fixed(&mut pose, &joint.origin);
        move_joint(&mut pose, joint, joint.value(q));
        pose
    })
}

impl Hand {
    /// Position of a point fixed to finger `finger`'s distal link, and its
    /// Jacobian with respect to the DOF, both in the hand (URDF root) frame.
    ///
    /// # Arguments
    /// * `finger` — finger index; `q` — DOF values (rad or m), shape `(n_dofs,)`;
    /// * `p_local` — the point in the distal link frame (m).
    ///
    /// # Returns
    /// `(p_H, J)` with `J` of shape `(3, n_dofs)`, m per rad (or m per m); columns of
    /// DOF that do not move the finger are zero. Mimic joints are folded in.
    ///
    /// # Errors
    /// [`crate::Error::UnknownName`] for a bad finger index, or a bad `q`.
    pub fn point_jacobian(
        &self,
        finger: usize,
        q: &[f64],
        p_local: &Vector3<f64>,
    ) -> crate::Result<(Vector3<f64>, nalgebra::Matrix3xX<f64>)> {
        self.check_dofs(q)?;
        let f = self
            .fingers
            .get(finger)
            .ok_or_else(|| crate::Error::UnknownName {
                kind: "finger",
                name: finger.to_string(),
                known: self.finger_names().join(", "),
            })?;
        let mut state = FingerState::default();
        let mut cols = Vec::new();
        let p = hand_point_columns(self, f, q, p_local, &mut state, &mut cols);
        let mut jac = nalgebra::Matrix3xX::zeros(self.n_dofs());
        for (k, &d) in f.dofs.iter().enumerate() {
            jac.set_column(d, &cols[k]);
        }
        Ok((p, jac))
    }
}

/// The point `p_local` (m, distal link frame) of `finger` in the hand frame at
/// DOF values `q` (rad or m), returned, and `∂p_H/∂q_dof` into `cols` (resized
/// to one `Vector3` per finger DOF, in the finger's DOF order). `state` is
/// scratch; reusing it and `cols` avoids allocating per call.
pub(crate) fn hand_point_columns(
    hand: &Hand,
    finger: &Finger,
    q: &[f64],
    p_local: &Vector3<f64>,
    state: &mut FingerState,
    cols: &mut Vec<Vector3<f64>>,
) -> Vector3<f64> {
    finger_state(hand, finger, &Isometry3::identity(), q, state);
    let p = state.point(p_local);
    cols.clear();
    cols.resize(finger.dofs.len(), Vector3::zeros());
    state.point_columns(&p, cols);
    p
}
