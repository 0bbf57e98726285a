//! Primitive wrenches of soft-finger contacts with linearised friction cones.
//!
//! Contact `i` at `p_i` with outward unit normal `n_i` (object frame, metres)
//! presses with unit normal force along `-n_i`. Its Coulomb cone (coefficient
//! `mu`) is replaced by `edges` forces `f_ij = -n_i + mu (cos a_j t1 + sin a_j
//! t2)`, `a_j = 2 pi j / edges`, `t1, t2` a tangent basis of `n_i`. A soft
//! contact (a finger pad touching a patch of radius `r`) adds two torsion
//! generators: the force `-n_i` with a moment `+-mu r` about `n_i`. Each
//! primitive wrench is `(f, ((p_i - c) x f + torsion) / L)`: `c` is the torque
//! reference and `L` the characteristic length, which make torques and forces
//! commensurate and the measure independent of the object's scale.

use std::f64::consts::PI;

use nalgebra::Vector3;

use crate::error::{Error, Result};

/// Dimension of the wrench space (force, torque).
pub const WRENCH_DIM: usize = 6;

/// A primitive wrench `(f, tau / L)`.
pub type Wrench = [f64; WRENCH_DIM];

/// Default number of friction-cone edges: 8 keeps the inner polygon of the
/// circular cone within cos(pi / 8) = 92 % of its radius.
pub const DEFAULT_EDGES: usize = 8;

/// Default soft-contact patch radius, metres (torsional friction `mu * r` per
/// unit normal force), as for a finger pad pressed on an object.
pub const DEFAULT_CONTACT_RADIUS: f64 = 0.005;

/// The contact model of the grasp quality and its torque scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactModel {
    /// Coulomb friction coefficient `mu`, >= 0.
    pub friction: f64,
    /// Friction-cone edges per contact, >= 3.
    pub edges: usize,
    /// Soft-contact patch radius `r`, metres, >= 0 (0: point contacts).
    pub contact_radius: f64,
    /// Torque reference `c`, object frame, metres.
    pub center: Vector3<f64>,
    /// Characteristic length `L` dividing the torques, metres, > 0.
    pub length: f64,
}

impl ContactModel {
    /// Checks every field.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] for a negative or non-finite friction or contact
    /// radius, fewer than 3 edges, or a length that is not positive and finite;
    /// [`Error::NonFinite`] for a non-finite centre.
    pub fn validate(&self) -> Result<()> {
        let bad = |option: &'static str, message: String| Error::InvalidOption { option, message };
        if !(self.friction >= 0.0 && self.friction.is_finite()) {
            return Err(bad(
                "friction",
                format!("must be finite and >= 0, got {}", self.friction),
            ));
        }
        if !(self.contact_radius >= 0.0 && self.contact_radius.is_finite()) {
            return Err(bad(
                "contact_radius",
                format!("must be finite and >= 0 m, got {}", self.contact_radius),
            ));
        }
        if self.edges < 3 {
            return Err(bad(
                "edges",
                format!("a friction cone needs at least 3 edges, got {}", self.edges),
            ));
        }
        if !(self.length > 0.0 && self.length.is_finite()) {
            return Err(bad(
                "length",
                format!(
                    "the characteristic length must be finite and > 0 m, got {}",
                    self.length
                ),
            ));
        }
        if !self.center.iter().all(|c| c.is_finite()) {
            return Err(Error::NonFinite {
                what: "center".into(),
            });
        }
        Ok(())
    }

    /// Primitive wrenches per contact: `edges`, plus 2 torsion generators when
    /// `friction * contact_radius > 0`.
    #[must_use]
    pub fn wrenches_per_contact(&self) -> usize {
        self.edges + if self.torsion() > 0.0 { 2 } else { 0 }
    }

    /// Torsional moment per unit normal force, divided by `length`.
    fn torsion(&self) -> f64 {
        self.friction * self.contact_radius / self.length
    }
}

/// Checks contacts and returns their unit normals.
///
/// # Errors
/// [`Error::ShapeMismatch`] for different numbers of points and normals or no
/// contact; [`Error::NonFinite`] for a NaN or infinite coordinate;
/// [`Error::InvalidNormal`] for a zero normal.
pub fn unit_normals(
    points: &[Vector3<f64>],
    normals: &[Vector3<f64>],
) -> Result<Vec<Vector3<f64>>> {
    if points.len() != normals.len() || points.is_empty() {
        return Err(Error::ShapeMismatch {
            what: "points and normals".into(),
            expected: "both (n, 3) with n >= 1".into(),
            got: format!("({}, 3) and ({}, 3)", points.len(), normals.len()),
        });
    }
    if points
        .iter()
        .chain(normals)
        .any(|v| !v.iter().all(|c| c.is_finite()))
    {
        return Err(Error::NonFinite {
            what: "contact points or normals".into(),
        });
    }
    normals
        .iter()
        .enumerate()
        .map(|(index, n)| {
            let norm = n.norm();
            if norm > 0.0 {
                Ok(n / norm)
            } else {
                Err(Error::InvalidNormal { index, norm })
            }
        })
        .collect()
}

/// The dot product of two wrenches.
pub(crate) fn dot(a: &Wrench, b: &Wrench) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Two unit tangents `t1, t2` of the unit normal `n`, right-handed with it.
pub(crate) fn tangent_basis(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let helper = if n.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let t1 = n.cross(&helper).normalize();
    (t1, n.cross(&t1))
}

/// The primitive wrenches of the contacts, contact by contact: first the
/// `edges` cone edges, then (soft contacts) the two torsion generators.
///
/// # Errors
/// As [`ContactModel::validate`] and [`unit_normals`].
pub fn contact_wrenches(
    points: &[Vector3<f64>],
    normals: &[Vector3<f64>],
    model: &ContactModel,
) -> Result<Vec<Wrench>> {
    model.validate()?;
    let normals = unit_normals(points, normals)?;
    Ok(wrenches_unchecked(points, &normals, model))
}

/// [`contact_wrenches`] on inputs already checked (unit normals).
pub(crate) fn wrenches_unchecked(
    points: &[Vector3<f64>],
    normals: &[Vector3<f64>],
    model: &ContactModel,
) -> Vec<Wrench> {
    let mut out = Vec::with_capacity(points.len() * model.wrenches_per_contact());
    let torsion = model.torsion();
    for (p, n) in points.iter().zip(normals) {
        let arm = p - model.center;
        let (t1, t2) = tangent_basis(n);
        let wrench = |f: Vector3<f64>, extra: Vector3<f64>| {
            let tau = arm.cross(&f) / model.length + extra;
            [f.x, f.y, f.z, tau.x, tau.y, tau.z]
        };
        for j in 0..model.edges {
            let angle = 2.0 * PI * j as f64 / model.edges as f64;
            let f = -n + (t1 * angle.cos() + t2 * angle.sin()) * model.friction;
            out.push(wrench(f, Vector3::zeros()));
        }
        if torsion > 0.0 {
            out.push(wrench(-n, n * torsion));
            out.push(wrench(-n, -n * torsion));
        }
    }
    out
}
