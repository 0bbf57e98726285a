//! Sets of three to five contacts: an anchor (the thumb's, contact 0) and the
//! other fingers' contacts across from it, side by side.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use rand::{Rng, RngExt};

use super::sample::SurfacePoint;

/// Largest angle (rad) between a non-anchor contact's inward normal and the
/// direction back to the anchor: 60 degrees.
pub const OPPOSITION_ANGLE: f64 = std::f64::consts::FRAC_PI_3;

/// What the contacts across from an anchor must satisfy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct OpposedLimits {
    /// Contacts per set, anchor included (3 to 5).
    pub(crate) n_contacts: usize,
    /// Smallest distance from the anchor, metres.
    pub(crate) min_separation: f64,
    /// Smallest distance between two of the other contacts, metres.
    pub(crate) spacing: f64,
    /// Largest distance from the anchor, metres (may be infinite).
    pub(crate) max_span: f64,
}

/// Indices into `pool` of a set `(anchor, j1, ..., j_{n-1})`, or `None` when
/// the pool does not offer enough contacts across from the anchor.
///
/// A candidate `j` lies at least `min_separation` and at most `max_span` from
/// the anchor, faces away from it (`n_j . n_anchor < 0`) and its inward normal
/// points back to the anchor within [`OPPOSITION_ANGLE`]. The `j` are drawn
/// one after the other with probability proportional to that alignment, each
/// at least `spacing` from those drawn before, then ordered along their
/// principal direction ([`side_by_side`]).
pub(crate) fn opposed_set<R: Rng>(
    pool: &[SurfacePoint],
    anchor: usize,
    limits: &OpposedLimits,
    rng: &mut R,
) -> Option<Vec<usize>> {
    let a = &pool[anchor];
    let opposition_cos = OPPOSITION_ANGLE.cos();
    let mut weights: Vec<f64> = pool
        .iter()
        .map(|s| {
            let d = a.point - s.point;
            let dist = d.norm();
            let toward = if dist > 0.0 {
                -s.normal.dot(&d) / dist
            } else {
                0.0
            };
            let ok = dist >= limits.min_separation
                && dist <= limits.max_span
                && toward >= opposition_cos
                && s.normal.dot(&a.normal) < 0.0;
            if ok {
                toward
            } else {
                0.0
            }
        })
        .collect();
    let mut chosen = Vec::with_capacity(limits.n_contacts - 1);
    for _ in 1..limits.n_contacts {
        let j = weighted_pick(&weights, rng)?;
        chosen.push(j);
        for (w, s) in weights.iter_mut().zip(pool) {
            if (s.point - pool[j].point).norm() < limits.spacing {
                *w = 0.0;
            }
        }
        // `j` itself is out even when `spacing` is 0.
        weights[j] = 0.0;
    }
    let mut set = vec![anchor];
    set.extend(side_by_side(pool, &chosen));
    Some(set)
}

/// An index drawn with probability proportional to its non-negative weight,
/// `None` when every weight is 0.
fn weighted_pick<R: Rng>(weights: &[f64], rng: &mut R) -> Option<usize> {
    let total: f64 = weights.iter().sum();
    if total.is_nan() || total <= 0.0 {
        return None;
    }
    let target = rng.random::<f64>() * total;
    let mut sum = 0.0;
    let mut last = None;
    for (i, &w) in weights.iter().enumerate() {
        if w > 0.0 {
            sum += w;
            last = Some(i);
            if sum > target {
                return last;
            }
        }
    }
    last
}

/// `chosen` ordered along the principal direction of their points (the line
/// the fingers lie side by side on). The direction's sign is fixed by its
/// largest component being positive, so the order is deterministic; the
/// planner also tries the reverse order.
pub(crate) fn side_by_side(pool: &[SurfacePoint], chosen: &[usize]) -> Vec<usize> {
    let points: Vec<Vector3<f64>> = chosen.iter().map(|&j| pool[j].point).collect();
    let mean = points.iter().sum::<Vector3<f64>>() / points.len() as f64;
    let scatter: Matrix3<f64> = points
        .iter()
        .map(|p| (p - mean) * (p - mean).transpose())
        .sum();
    let eigen = SymmetricEigen::new(scatter);
    let top = eigen.eigenvalues.imax();
    let mut axis: Vector3<f64> = eigen.eigenvectors.column(top).into_owned();
    if axis[axis.iamax()] < 0.0 {
        axis = -axis;
    }
    let mut order: Vec<(f64, usize)> = points
        .iter()
        .zip(chosen)
        .map(|(p, &j)| ((p - mean).dot(&axis), j))
        .collect();
    order.sort_by(|x, y| x.0.total_cmp(&y.0));
    order.into_iter().map(|(_, j)| j).collect()
}
