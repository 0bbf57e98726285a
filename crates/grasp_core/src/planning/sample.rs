//! Area-weighted sampling of surface points with their outward normals.

use nalgebra::Vector3;
use rand::{Rng, RngExt};

use super::surface::Surface;

/// A point on the surface and the outward normal of its face.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// Object frame, metres.
    pub point: Vector3<f64>,
    /// Outward unit normal, object frame.
    pub normal: Vector3<f64>,
    /// Index of the triangle the point lies on.
    pub triangle: usize,
}

/// `count` points uniformly distributed by area over `surface`.
///
/// A triangle is drawn with probability proportional to its area, then a point
/// uniformly inside it (the unit square's barycentric coordinates folded onto
/// the triangle). `rng` is the only source of randomness.
#[must_use]
pub fn sample_surface<R: Rng>(surface: &Surface, count: usize, rng: &mut R) -> Vec<SurfacePoint> {
    let area = surface.area();
    (0..count)
        .map(|_| {
            let triangle = surface.triangle_at_area(rng.random::<f64>() * area);
            let (mut u, mut v) = (rng.random::<f64>(), rng.random::<f64>());
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            let [a, b, c] = surface.corners(triangle);
            SurfacePoint {
                point: a + (b - a) * u + (c - a) * v,
                normal: surface.normal(triangle),
                triangle,
            }
        })
        .collect()
}
