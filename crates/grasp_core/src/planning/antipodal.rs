//! Antipodal pairs by ray casts: from a surface point, a ray inside its
//! friction cone (around the inward normal) crosses the object; where it
//! leaves it is the partner, accepted when the line between the two lies in
//! the partner's friction cone too. A crossing too close to the anchor (the
//! inner side of a thin wall, as of a mug) or not in the cone is passed
//! through, up to [`MAX_CROSSINGS`] of them.

use std::f64::consts::PI;

use rand::{Rng, RngExt};

use super::sample::SurfacePoint;
use super::surface::Surface;
use super::wrench::tangent_basis;

/// Ray directions tried per anchor before it is given up.
pub const RAY_TRIES: usize = 16;

/// Surface crossings looked at along one ray.
pub const MAX_CROSSINGS: usize = 8;

/// The ray starts this fraction of the object's radius along its direction
/// from the anchor, so that it does not hit the anchor's own face.
const RAY_OFFSET: f64 = 1e-7;

/// What an antipodal partner must satisfy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PairLimits {
    /// Cosine of the friction cone's half-angle, `1 / sqrt(1 + mu^2)`.
    pub(crate) cone_cos: f64,
    /// Smallest distance between the contacts, metres.
    pub(crate) min_separation: f64,
    /// Largest distance between the contacts, metres (may be infinite).
    pub(crate) max_span: f64,
}

/// A partner of `anchor` across the object, or `None` after [`RAY_TRIES`]
/// directions drawn uniformly in the anchor's friction cone all failed.
///
/// The direction `u` from the anchor to the partner satisfies both cones:
/// `-n_anchor . u >= cone_cos` and `n_partner . u >= cone_cos`.
pub(crate) fn antipodal_partner<R: Rng>(
    surface: &Surface,
    anchor: &SurfacePoint,
    limits: &PairLimits,
    rng: &mut R,
) -> Option<SurfacePoint> {
    let inward = -anchor.normal;
    let (t1, t2) = tangent_basis(&inward);
    let offset = RAY_OFFSET * surface.radius();
    for _ in 0..RAY_TRIES {
        // Uniform on the spherical cap: cos(theta) uniform in [cone_cos, 1].
        let cos_theta = 1.0 - rng.random::<f64>() * (1.0 - limits.cone_cos);
        let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
        let phi = 2.0 * PI * rng.random::<f64>();
        let u = (inward * cos_theta + (t1 * phi.cos() + t2 * phi.sin()) * sin_theta).normalize();
        if inward.dot(&u) < limits.cone_cos {
            continue;
        }
        if let Some(partner) = exit_in_cone(surface, anchor, &u, offset, limits) {
            return Some(partner);
        }
    }
    None
}

/// The first surface crossing along `u` from the anchor that lies between
/// `min_separation` and `max_span` from it and whose outward normal is within
/// the cone around `u` (a crossing that leaves the object).
fn exit_in_cone(
    surface: &Surface,
    anchor: &SurfacePoint,
    u: &nalgebra::Vector3<f64>,
    offset: f64,
    limits: &PairLimits,
) -> Option<SurfacePoint> {
    let mut origin = anchor.point + u * offset;
    for _ in 0..MAX_CROSSINGS {
        let travelled = (origin - anchor.point).norm();
        let hit = surface.cast_ray(&origin, u, (limits.max_span - travelled).max(0.0))?;
        let distance = (hit.point - anchor.point).norm();
        if distance > limits.max_span {
            return None;
        }
        if distance >= limits.min_separation && hit.normal.dot(u) >= limits.cone_cos {
            return Some(SurfacePoint {
                point: hit.point,
                normal: hit.normal,
                triangle: hit.triangle,
            });
        }
        origin = hit.point + u * offset;
    }
    None
}
