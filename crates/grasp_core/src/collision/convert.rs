//! Conversions between nalgebra (the solver's types) and parry's glam types.

use nalgebra::{Isometry3, Vector3};
use parry3d_f64::math::{Pose, Rot3, Vector};

/// `X` as a parry pose.
pub(crate) fn to_pose(x: &Isometry3<f64>) -> Pose {
    let t = x.translation.vector;
    let q = x.rotation.quaternion();
    Pose::from_parts(
        Vector::new(t.x, t.y, t.z),
        Rot3::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

/// A nalgebra vector as a parry vector.
pub(crate) fn to_vector(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// A parry vector as a nalgebra vector.
pub(crate) fn from_vector(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}
