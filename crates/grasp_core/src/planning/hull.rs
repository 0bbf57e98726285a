//! Force closure and the Ferrari-Canny epsilon from the convex hull of the
//! primitive wrenches in 6-D, computed by Qhull (the `qhull` crate builds its
//! C sources; the same library as `SciPy`'s `ConvexHull`, with the same options).
//!
//! The grasp is force closure when the origin lies strictly inside the hull;
//! the epsilon (L1 measure: total normal force at most 1) is the distance from
//! the origin to the nearest facet, 0 when not force closure or when the hull
//! is degenerate (the wrenches do not span 6-D, or Qhull fails on them).

use nalgebra::{DMatrix, Vector3};
use qhull::Qh;

use super::wrench::{unit_normals, wrenches_unchecked, ContactModel, Wrench, WRENCH_DIM};
use crate::error::{Error, Result};

/// Relative singular-value threshold below which the wrenches do not span 6-D.
const RANK_TOLERANCE: f64 = 1e-9;

/// An epsilon at most this is reported as 0 (origin on the boundary, rounding).
pub(crate) const EPSILON_FLOOR: f64 = 1e-12;

/// Qhull's options: triangulated output, as `SciPy`'s `ConvexHull` asks; in 5-D
/// and higher Qhull merges exactly (`Qx`) by default.
const QHULL_OPTIONS: [&str; 1] = ["Qt"];

/// Distance from the origin to the boundary of the convex hull of `wrenches`.
///
/// Returns the Ferrari-Canny epsilon: > 0 when the origin is strictly inside
/// the hull (force closure), 0 otherwise, also when there are at most 6
/// wrenches, they do not span 6-D, or Qhull fails on a degenerate set.
///
/// # Errors
/// [`Error::NonFinite`] for a NaN or infinite coordinate.
pub fn hull_epsilon(wrenches: &[Wrench]) -> Result<f64> {
    if wrenches.iter().flatten().any(|c| !c.is_finite()) {
        return Err(Error::NonFinite {
            what: "wrenches".into(),
        });
    }
    Ok(epsilon_unchecked(wrenches))
}

/// [`hull_epsilon`] on finite wrenches.
pub(crate) fn epsilon_unchecked(wrenches: &[Wrench]) -> f64 {
    if wrenches.len() <= WRENCH_DIM || !spans_wrench_space(wrenches) {
        return 0.0;
    }
    let mut coords: Vec<f64> = wrenches.iter().flatten().copied().collect();
    let Ok(builder) = Qh::builder().qhull_args(QHULL_OPTIONS) else {
        return 0.0;
    };
    let Ok(qh) = builder.build(WRENCH_DIM, &mut coords) else {
        return 0.0;
    };
    // Facets: unit normal . x + offset <= 0 inside; the origin's distance to a
    // facet's hyperplane is -offset.
    let largest_offset = qh
        .facets()
        .filter(|f| f.normal().is_some())
        .map(|f| f.offset())
        .fold(f64::NEG_INFINITY, f64::max);
    let epsilon = -largest_offset;
    if epsilon > EPSILON_FLOOR {
        epsilon
    } else {
        0.0
    }
}

/// Whether the wrenches, centred on their mean, have full rank 6.
fn spans_wrench_space(wrenches: &[Wrench]) -> bool {
    let k = wrenches.len();
    let mut mean = [0.0; WRENCH_DIM];
    for w in wrenches {
        for (m, c) in mean.iter_mut().zip(w) {
            *m += c;
        }
    }
    for m in &mut mean {
        *m /= k as f64;
    }
    let centred = DMatrix::from_fn(k, WRENCH_DIM, |i, j| wrenches[i][j] - mean[j]);
    let singular = centred.singular_values();
    let largest = singular.max();
    let smallest = singular.min();
    smallest > RANK_TOLERANCE * largest.max(1.0)
}

/// Ferrari-Canny epsilon of one contact set (0 when not force closure);
/// dimensionless (wrench units of unit total normal force, torques divided by
/// the model's length).
///
/// # Errors
/// As [`super::contact_wrenches`].
pub fn ferrari_canny(
    points: &[Vector3<f64>],
    normals: &[Vector3<f64>],
    model: &ContactModel,
) -> Result<f64> {
    model.validate()?;
    let normals = unit_normals(points, normals)?;
    Ok(epsilon_unchecked(&wrenches_unchecked(
        points, &normals, model,
    )))
}

/// Whether the linearised contacts can resist every wrench (epsilon > 0).
///
/// # Errors
/// As [`ferrari_canny`].
pub fn is_force_closure(
    points: &[Vector3<f64>],
    normals: &[Vector3<f64>],
    model: &ContactModel,
) -> Result<bool> {
    Ok(ferrari_canny(points, normals, model)? > 0.0)
}
