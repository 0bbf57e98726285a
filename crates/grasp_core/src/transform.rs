//! Rigid transforms given as homogeneous `4 × 4` matrices (row-major), as they
//! come from `NumPy` or JSON.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion};

use crate::error::{Error, Result};

/// Largest accepted deviation of the last row from `(0, 0, 0, 1)`.
pub const LAST_ROW_TOLERANCE: f64 = 1e-9;
/// Largest accepted deviation of `RᵀR` from the identity (and of `det R` from 1).
pub const ORTHONORMAL_TOLERANCE: f64 = 1e-6;

/// A rigid transform from a row-major homogeneous matrix.
///
/// # Errors
/// [`Error::NonFinite`] for NaN or infinity; [`Error::InvalidTransform`] when the
/// last row is not `(0, 0, 0, 1)` or the rotation block is not orthonormal with
/// determinant +1 (within the tolerances above). `what` names the argument.
pub fn isometry_from_rows(m: &[f64; 16], what: &str) -> Result<Isometry3<f64>> {
    if m.iter().any(|v| !v.is_finite()) {
        return Err(Error::NonFinite {
            what: what.to_owned(),
        });
    }
    let at = |i: usize, j: usize| m[4 * i + j];
    let last = [at(3, 0), at(3, 1), at(3, 2), at(3, 3)];
    if last
        .iter()
        .zip([0.0, 0.0, 0.0, 1.0])
        .any(|(v, e)| (v - e).abs() > LAST_ROW_TOLERANCE)
    {
        return Err(Error::InvalidTransform {
            what: what.to_owned(),
            message: format!("last row is {last:?}, must be (0, 0, 0, 1)"),
        });
    }
    let r = Matrix3::from_fn(at);
    let deviation = (r.transpose() * r - Matrix3::identity()).abs().max();
    let det = r.determinant();
    if deviation > ORTHONORMAL_TOLERANCE || (det - 1.0).abs() > ORTHONORMAL_TOLERANCE {
        return Err(Error::InvalidTransform {
            what: what.to_owned(),
            message: format!(
                "not a rigid transform: the rotation block deviates from orthonormal by \
                 {deviation:.3e} and has determinant {det:.6}"
            ),
        });
    }
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(
        Translation3::new(at(0, 3), at(1, 3), at(2, 3)),
        rotation,
    ))
}

/// The row-major homogeneous matrix of a rigid transform.
#[must_use]
pub fn isometry_to_rows(x: &Isometry3<f64>) -> [f64; 16] {
    let h = x.to_homogeneous();
    std::array::from_fn(|k| h[(k / 4, k % 4)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_refuses_non_rigid_matrices() {
        let x = Isometry3::new(
            nalgebra::Vector3::new(0.1, -0.2, 0.3),
            nalgebra::Vector3::new(0.4, 0.5, -0.6),
        );
        let rows = isometry_to_rows(&x);
        let back = isometry_from_rows(&rows, "wrist").unwrap();
        assert!((back.to_homogeneous() - x.to_homogeneous()).abs().max() < 1e-12);
        let mut scaled = rows;
        scaled[0] *= 2.0;
        assert!(matches!(
            isometry_from_rows(&scaled, "wrist"),
            Err(Error::InvalidTransform { .. })
        ));
        let mut mirrored = isometry_to_rows(&Isometry3::identity());
        mirrored[0] = -1.0;
        assert!(matches!(
            isometry_from_rows(&mirrored, "wrist"),
            Err(Error::InvalidTransform { .. })
        ));
        let mut nan = rows;
        nan[3] = f64::NAN;
        assert!(matches!(
            isometry_from_rows(&nan, "wrist"),
            Err(Error::NonFinite { .. })
        ));
    }
}
