//! The hand: a kinematic tree read from URDF, plus finger contact geometry.
//!
//! Frames: the *hand frame* `H` is the frame of the URDF root link. A solve
//! places it in the world `W` by the wrist pose `X_WH`.
//!
//! Joint values: every movable joint (revolute, continuous, prismatic) has a
//! value in radians or metres. Independent values are the *degrees of freedom*
//! (DOF); a `<mimic>` joint `j` follows its (ultimately independent) joint `k`
//! as `q_j = m * q_k + o`, chains of mimics folded into one multiplier and
//! offset. Construction lives in `hand_construction.rs`.

use std::path::PathBuf;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::error::{Error, Result};
use crate::model::finger::{FingerGeometry, FingerSpec};
use crate::model::urdf::{Collision, JointKind};

/// Relative tolerance when two joint values must agree through a coupling.
const MIMIC_CONSISTENCY: f64 = 1e-9;

/// How a movable joint's value follows a degree of freedom.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coupling {
    /// Index of the DOF in [`Hand::dof_names`].
    pub dof: usize,
    /// `q_joint = multiplier * q_dof + offset`.
    pub multiplier: f64,
    /// Offset in rad or m.
    pub offset: f64,
}

/// A joint of the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// URDF name.
    pub name: String,
    /// Joint type.
    pub kind: JointKind,
    /// Parent link index.
    pub parent_link: usize,
    /// Child link index.
    pub child_link: usize,
    /// Joint frame in the parent link frame.
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Lower limit (rad or m); `-inf` for continuous joints.
    pub lower: f64,
    /// Upper limit (rad or m); `+inf` for continuous joints.
    pub upper: f64,
    /// Effort limit from the URDF (N m or N), 0 when absent.
    pub effort: f64,
    /// The DOF it follows; `None` for fixed joints.
    pub coupling: Option<Coupling>,
    /// True when this joint carries a `<mimic>`.
    pub is_mimic: bool,
}

impl Joint {
    /// The joint's own motion `X_JC(q)` for a value in rad or m.
    #[must_use]
    pub fn motion(&self, value: f64) -> Isometry3<f64> {
        match self.kind {
            JointKind::Revolute | JointKind::Continuous => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&self.axis, value),
            ),
            JointKind::Prismatic => Isometry3::from_parts(
                Translation3::from(self.axis.into_inner() * value),
                UnitQuaternion::identity(),
            ),
            JointKind::Fixed => Isometry3::identity(),
        }
    }

    /// Its value (rad or m) for DOF values `q`; 0 for a fixed joint.
    #[must_use]
    pub fn value(&self, q: &[f64]) -> f64 {
        self.coupling
            .map_or(0.0, |c| c.multiplier * q[c.dof] + c.offset)
    }

    /// True for revolute and continuous joints.
    #[must_use]
    pub fn is_rotational(&self) -> bool {
        matches!(self.kind, JointKind::Revolute | JointKind::Continuous)
    }
}

/// A link of the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// URDF name.
    pub name: String,
    /// The joint whose child this link is; `None` for the root.
    pub parent_joint: Option<usize>,
    /// Collision geometry from the URDF, link frame.
    pub collisions: Vec<Collision>,
}

/// An independent degree of freedom.
#[derive(Debug, Clone, PartialEq)]
pub struct Dof {
    /// Index of the joint that defines it (not a mimic).
    pub joint: usize,
    /// Lower limit (rad or m).
    pub lower: f64,
    /// Upper limit (rad or m).
    pub upper: f64,
}

/// A finger: its spec and what was derived from it.
#[derive(Debug, Clone, PartialEq)]
pub struct Finger {
    /// The spec as given.
    pub spec: FingerSpec,
    /// Index of its distal link.
    pub link: usize,
    /// Joint indices from the root to `link`, root first (fixed ones included).
    pub chain: Vec<usize>,
    /// The DOF that move the finger, sorted, unique.
    pub dofs: Vec<usize>,
    pub(crate) geometry: FingerGeometry,
    /// The chain's movable joints with the fixed joints before each folded in.
    pub(crate) steps: Vec<ChainStep>,
    /// Fixed transform from the last movable joint's child to the distal link.
    pub(crate) tail: Isometry3<f64>,
    /// `tail`'s rotation is exactly the identity (see [`ChainStep::shift_only`]).
    pub(crate) tail_shift_only: bool,
}

/// One movable joint of a finger chain, for fast forward kinematics.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ChainStep {
    /// From the previous movable joint's child frame (or the root) to this joint's frame.
    pub(crate) origin: Isometry3<f64>,
    /// `origin`'s rotation is exactly the identity quaternion `(0, 0, 0, 1)`:
    /// composing it is a shift of the frame (decided once, at construction).
    pub(crate) shift_only: bool,
    /// The joint index.
    pub(crate) joint: usize,
    /// Position of its DOF in the finger's DOF list.
    pub(crate) local: usize,
    /// The joint's coupling to its DOF (a chain step is a movable joint).
    pub(crate) coupling: Coupling,
    /// The joint's type.
    pub(crate) kind: JointKind,
    /// The joint's unit axis, in its own frame.
    pub(crate) axis: Unit<Vector3<f64>>,
}

impl Finger {
    /// Segment length `L` in metres (the range of the pinch slide).
    #[must_use]
    pub fn segment_length(&self) -> f64 {
        self.geometry.length
    }
}

/// A robot hand ready for solving. Immutable and `Sync`: share it freely.
#[derive(Debug, Clone, PartialEq)]
pub struct Hand {
    pub(crate) name: String,
    pub(crate) links: Vec<Link>,
    /// Joints in topological order (every joint after the joint of its parent link).
    pub(crate) joints: Vec<Joint>,
    pub(crate) root: usize,
    pub(crate) dofs: Vec<Dof>,
    pub(crate) fingers: Vec<Finger>,
    pub(crate) urdf_text: String,
    pub(crate) urdf_path: Option<PathBuf>,
    /// A characteristic size: the mean distance from the root to the fingertips at mid range (m).
    pub(crate) scale: f64,
    /// This hand's identity for the per-thread reuse of solve buffers ([`crate::solver::pool`]).
    pub(crate) id: HandId,
}

/// The identity of a constructed hand: what is derived from a hand alone (a
/// solve's layout) may be reused for any hand of the same identity. A clone
/// keeps it (a clone is equal in every field), a new construction draws a new
/// one; it takes no part in `==` (two hands built alike are equal).
#[derive(Debug, Clone, Copy)]
pub(crate) struct HandId(pub(crate) u64);

impl HandId {
    /// A value no other construction has drawn (in this process).
    pub(crate) fn new() -> Self {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        Self(NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed))
    }
}

impl PartialEq for HandId {
    /// Always true: equality of hands is that of their contents.
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl Hand {
    /// The robot name from the URDF.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The fingers, in spec order.
    #[must_use]
    pub fn fingers(&self) -> &[Finger] {
        &self.fingers
    }

    /// The finger names, in spec order.
    #[must_use]
    pub fn finger_names(&self) -> Vec<&str> {
        self.fingers.iter().map(|f| f.spec.name.as_str()).collect()
    }

    /// Index of a finger by name.
    ///
    /// # Errors
    /// [`Error::UnknownName`] when no finger has that name.
    pub fn finger_index(&self, name: &str) -> Result<usize> {
        self.fingers
            .iter()
            .position(|f| f.spec.name == name)
            .ok_or_else(|| Error::UnknownName {
                kind: "finger",
                name: name.to_owned(),
                known: self.finger_names().join(", "),
            })
    }

    /// The indices of the fingers `names` (a test helper: panics on an
    /// unknown name).
    #[cfg(test)]
    pub(crate) fn finger_indices(&self, names: &[&str]) -> Vec<usize> {
        names
            .iter()
            .map(|f| self.finger_index(f).expect("finger"))
            .collect()
    }

    /// All joints, topological order.
    #[must_use]
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// All links.
    #[must_use]
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// Index of the root link.
    #[must_use]
    pub fn root_link(&self) -> usize {
        self.root
    }

    /// The independent degrees of freedom.
    #[must_use]
    pub fn dofs(&self) -> &[Dof] {
        &self.dofs
    }

    /// Number of DOF.
    #[must_use]
    pub fn n_dofs(&self) -> usize {
        self.dofs.len()
    }

    /// Names of the DOF (the names of their defining joints).
    #[must_use]
    pub fn dof_names(&self) -> Vec<&str> {
        self.dofs
            .iter()
            .map(|d| self.joints[d.joint].name.as_str())
            .collect()
    }

    /// Indices of every movable joint (mimic joints included), topological order.
    pub fn movable_joints(&self) -> impl Iterator<Item = usize> + '_ {
        self.joints
            .iter()
            .enumerate()
            .filter(|(_, j)| j.coupling.is_some())
            .map(|(i, _)| i)
    }

    /// Names of every movable joint (mimic joints included), topological order.
    #[must_use]
    pub fn joint_names(&self) -> Vec<&str> {
        self.movable_joints()
            .map(|i| self.joints[i].name.as_str())
            .collect()
    }

    /// The URDF text the hand was built from.
    #[must_use]
    pub fn urdf_text(&self) -> &str {
        &self.urdf_text
    }

    /// The URDF file it was read from; `None` for built-in hands and text input.
    #[must_use]
    pub fn urdf_path(&self) -> Option<&std::path::Path> {
        self.urdf_path.as_deref()
    }

    /// A characteristic hand size in metres (mean root-to-fingertip distance at mid range).
    #[must_use]
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The middle of every DOF's range (0 for continuous joints), rad or m, shape `(n_dofs,)`.
    #[must_use]
    pub fn mid_configuration(&self) -> Vec<f64> {
        self.dofs
            .iter()
            .map(|d| {
                if d.lower.is_finite() && d.upper.is_finite() {
                    // Halves first: `lower + upper` overflows for huge limits.
                    0.5 * d.lower + 0.5 * d.upper
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// Value of joint `joint` for DOF values `q` (rad or m); 0 for fixed joints.
    #[must_use]
    pub fn joint_value(&self, joint: usize, q: &[f64]) -> f64 {
        self.joints[joint].value(q)
    }

    /// Values of every movable joint ([`Hand::joint_names`] order) for DOF values `q`.
    ///
    /// # Errors
    /// [`Error::ShapeMismatch`] when `q` is not of length `n_dofs`.
    pub fn joint_values(&self, q: &[f64]) -> Result<Vec<f64>> {
        self.check_dofs(q)?;
        Ok(self
            .movable_joints()
            .map(|j| self.joint_value(j, q))
            .collect())
    }

    /// Pose of every link in the hand frame, `X_HL`, for DOF values `q`.
    ///
    /// # Errors
    /// [`Error::ShapeMismatch`] or [`Error::NonFinite`] for a bad `q`.
    pub fn link_poses(&self, q: &[f64]) -> Result<Vec<Isometry3<f64>>> {
        self.check_dofs(q)?;
        let mut poses = vec![Isometry3::identity(); self.links.len()];
        for joint in &self.joints {
            poses[joint.child_link] =
                poses[joint.parent_link] * joint.origin * joint.motion(joint.value(q));
        }
        Ok(poses)
    }

    pub(crate) fn check_dofs(&self, q: &[f64]) -> Result<()> {
        if q.len() != self.dofs.len() {
            return Err(Error::ShapeMismatch {
                what: "DOF values".to_owned(),
                expected: format!("({},)", self.dofs.len()),
                got: format!("({},)", q.len()),
            });
        }
        if q.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                what: "DOF values".to_owned(),
            });
        }
        Ok(())
    }

    /// DOF values from joint values by name (any movable joint; a mimic joint's
    /// value is turned into its DOF's by inverting `q = m q_dof + o`), starting
    /// from `base` (shape `(n_dofs,)`) for the DOF not named.
    ///
    /// # Errors
    /// [`Error::UnknownName`], [`Error::NonFinite`], [`Error::ShapeMismatch`] for
    /// `base`, and [`Error::ConflictingJointValues`] when two given values imply
    /// different values of one DOF (beyond 1e-9 relative) or a mimic joint with
    /// multiplier 0 is given.
    pub fn dofs_from_joint_values(
        &self,
        values: &[(&str, f64)],
        base: Vec<f64>,
    ) -> Result<Vec<f64>> {
        self.check_dofs(&base)?;
        let mut q = base;
        let mut set_by: Vec<Option<usize>> = vec![None; q.len()];
        let mut given = Vec::with_capacity(values.len());
        for &(name, value) in values {
            if !value.is_finite() {
                return Err(Error::NonFinite {
                    what: format!("joint value '{name}'"),
                });
            }
            given.push((self.movable_joint_index(name)?, value));
        }
        // Independent joints first, then mimic joints (checked against them).
        given.sort_by_key(|&(j, _)| self.joints[j].is_mimic);
        for (j, value) in given {
            let joint = &self.joints[j];
            let Some(c) = joint.coupling else { continue };
            if c.multiplier == 0.0 {
                return Err(Error::ConflictingJointValues {
                    message: format!(
                        "mimic joint '{}' has multiplier 0 and cannot set its DOF",
                        joint.name
                    ),
                });
            }
            let dof_value = (value - c.offset) / c.multiplier;
            match set_by[c.dof] {
                Some(previous)
                    if (q[c.dof] - dof_value).abs()
                        > MIMIC_CONSISTENCY * q[c.dof].abs().max(1.0) =>
                {
                    return Err(Error::ConflictingJointValues {
                        message: format!(
                            "joint '{}' = {value} implies '{}' = {dof_value}, but joint '{}' gives {}",
                            joint.name,
                            self.joints[self.dofs[c.dof].joint].name,
                            self.joints[previous].name,
                            q[c.dof]
                        ),
                    });
                }
                Some(_) => {}
                None => {
                    q[c.dof] = dof_value;
                    set_by[c.dof] = Some(j);
                }
            }
        }
        Ok(q)
    }

    /// Index of a movable joint by name (mimic joints included).
    ///
    /// # Errors
    /// [`Error::UnknownName`] when no movable joint has that name.
    pub fn movable_joint_index(&self, name: &str) -> Result<usize> {
        self.movable_joints()
            .find(|&j| self.joints[j].name == name)
            .ok_or_else(|| Error::UnknownName {
                kind: "joint",
                name: name.to_owned(),
                known: self.joint_names().join(", "),
            })
    }
}
