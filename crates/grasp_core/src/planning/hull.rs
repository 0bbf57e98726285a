//! Force closure and the Ferrari-Canny epsilon from the convex hull of the
//! primitive wrenches in 6-D, computed by Qhull (the `qhull` crate builds its
//! C sources; the same library as `SciPy`'s `ConvexHull`).
//!
//! The grasp is force closure when the origin lies strictly inside the hull;
//! the epsilon (L1 measure: total normal force at most 1) is the distance from
//! the origin to the nearest facet, 0 when not force closure or when the hull
//! is degenerate (the wrenches do not span 6-D, or Qhull fails on them).
//!
//! Primitive wrenches are degenerate by construction: a contact's cone edges
//! lie on a 2-D plane and its torsion generators on a line, so many facets are
//! coplanar. Qhull's exact merging of coplanar facets (`Qx`, its default in
//! 6-D) is most of its time on such input. The hull is therefore built from
//! joggled input (`QJ`: each coordinate moved by a tiny random amount, so every
//! facet is a simplex and no merge is needed), and the facets whose offsets lie
//! within [`REFIT_WINDOW`] of the nearest are fitted again through the original
//! coordinates of their six vertices: a simplex of the joggled hull that lies on
//! a true facet has its vertices on that facet's hyperplane, so the refit gives
//! the exact hyperplane, not a joggled one. A refit is kept only when it is a
//! supporting hyperplane of the original wrenches (every wrench on its inner
//! side, to [`SUPPORT_TOLERANCE`]); the epsilon is the smallest kept offset.
//! Qhull's joggle is seeded, so the result is deterministic.

use nalgebra::{DMatrix, SMatrix, SVector, Vector3};
use qhull::{Facet, Qh};

use super::wrench::{dot, unit_normals, wrenches_unchecked, ContactModel, Wrench, WRENCH_DIM};
use crate::error::{Error, Result};

/// Relative singular-value threshold below which the wrenches do not span 6-D.
const RANK_TOLERANCE: f64 = 1e-9;

/// An epsilon at most this is reported as 0 (origin on the boundary, rounding).
pub(crate) const EPSILON_FLOOR: f64 = 1e-12;

/// Qhull's options: joggled input, simplicial facets without merging.
const QHULL_OPTIONS: [&str; 1] = ["QJ"];

/// Facets whose joggled distance from the origin exceeds the nearest one's by at
/// most this share of the wrenches' largest norm are fitted again exactly (the
/// joggle moves a distance by about 1e-11 of that norm).
const REFIT_WINDOW: f64 = 1e-7;

/// A refitted hyperplane supports the wrenches when none lies beyond it by
/// more than this share of the wrenches' largest norm.
const SUPPORT_TOLERANCE: f64 = 1e-10;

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
    let Some(qh) = joggled_hull(&mut coords) else {
        return 0.0;
    };
    // Facets: unit normal . x + offset <= 0 inside; the origin's distance to a
    // facet's hyperplane is -offset.
    let facets = || qh.facets().filter(|f| f.normal().is_some());
    let nearest = facets().map(|f| -f.offset()).fold(f64::INFINITY, f64::min);
    if nearest <= EPSILON_FLOOR {
        // The origin is outside the joggled hull or on its boundary: not force
        // closure. (Refitting would only find the far facets, which support the
        // wrenches too and would give a small positive distance.)
        return 0.0;
    }
    let scale = wrenches
        .iter()
        .map(|w| dot(w, w).sqrt())
        .fold(0.0, f64::max);
    let refitted = facets()
        .filter(|f| -f.offset() <= nearest + REFIT_WINDOW * scale)
        .filter_map(|f| {
            let vertices = facet_vertices(&qh, &f, wrenches.len())?;
            exact_distance(wrenches, &vertices, scale)
        })
        .fold(f64::INFINITY, f64::min);
    let epsilon = if refitted.is_finite() {
        refitted
    } else {
        nearest
    };
    if epsilon > EPSILON_FLOOR {
        epsilon
    } else {
        0.0
    }
}

/// Qhull's hull of the joggled points `coords` (6 per point); None when it fails.
///
/// Qhull's messages are not captured: capturing them opens a temporary file per
/// hull (a few system calls each time, and a panic where no temporary file can be
/// made), while the rank test before the hull leaves Qhull nothing to report.
fn joggled_hull(coords: &mut [f64]) -> Option<Qh<'_>> {
    Qh::builder()
        .capture_stderr(false)
        .qhull_args(QHULL_OPTIONS)
        .ok()?
        .build(WRENCH_DIM, coords)
        .ok()
}

/// The indices (into the `n` input points) of a simplicial facet's six vertices.
fn facet_vertices(qh: &Qh<'_>, facet: &Facet<'_>, n: usize) -> Option<[usize; WRENCH_DIM]> {
    let mut vertices = [0; WRENCH_DIM];
    let mut count = 0;
    for v in facet.vertices()?.iter() {
        let id = usize::try_from(v.point_id(qh).ok()?).ok()?;
        *vertices.get_mut(count)? = id;
        count += 1;
    }
    (count == WRENCH_DIM && vertices.iter().all(|&i| i < n)).then_some(vertices)
}

/// The origin's distance to the hyperplane through the original wrenches at
/// `vertices`, when they span it and it supports every wrench; else None.
fn exact_distance(wrenches: &[Wrench], vertices: &[usize; WRENCH_DIM], scale: f64) -> Option<f64> {
    // A hyperplane not through the origin: x . w = 1 at the six vertices; its
    // distance from the origin is 1 / |x|.
    let m = SMatrix::<f64, WRENCH_DIM, WRENCH_DIM>::from_fn(|r, c| wrenches[vertices[r]][c]);
    let x = m.lu().solve(&SVector::<f64, WRENCH_DIM>::repeat(1.0))?;
    let norm = x.norm();
    if !(norm.is_finite() && norm > 0.0) {
        return None;
    }
    let residual = (m * x).iter().map(|r| (r - 1.0).abs()).fold(0.0, f64::max);
    let distance = 1.0 / norm;
    let x: Wrench = x.into();
    let beyond = wrenches
        .iter()
        .map(|w| (dot(w, &x) - 1.0) * distance)
        .fold(f64::NEG_INFINITY, f64::max);
    (residual * distance <= SUPPORT_TOLERANCE * scale && beyond <= SUPPORT_TOLERANCE * scale)
        .then_some(distance)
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
