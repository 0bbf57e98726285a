//! Surface probes of the hand's collision shapes: points spread over each
//! shape's surface (link frame, m), every surface point within about
//! [`PROBE_SPACING`] of one (1.5 spacings on a thinned hull), where the
//! avoidance rows read the object's signed distance field and the other
//! links' distances.
//!
//! An object feature thicker than the spacing that enters a shape crosses its
//! surface over a patch at least that wide, so some probe lies inside it; a
//! shape wholly inside the object has all its probes inside. Thinner features
//! can slip between probes: the check after the solve, with exact queries,
//! still finds them.
//!
//! Boxes get a lattice on each face; cylinders rings along the side and on
//! both caps; spheres and a capsule's ends Fibonacci lattices; convex hulls a
//! barycentric lattice on each face, thinned to one probe per cell of a
//! quarter spacing (hulls of link meshes have thousands of faces smaller than
//! the spacing). Every shape has at most [`MAX_PROBES`]: the spacing grows for
//! very large shapes, so that no part of a surface is left without probes.

use std::f64::consts::{PI, TAU};

use nalgebra::{Isometry3, Point3, Vector3};

use super::shape::ShapeKind;

/// Largest distance between neighbouring probes (m).
pub(crate) const PROBE_SPACING: f64 = 4e-3;
/// Largest number of probes of one shape.
const MAX_PROBES: usize = 2048;
/// Largest number of probes of one cluster.
const CLUSTER_SIZE: usize = 24;

/// Probes of one shape in clusters (link frame, m): a cluster of neighbouring
/// probes with the smallest ball around their centroid holding them, so that
/// a cluster the distance grid proves clear of the object is skipped whole.
#[derive(Debug, Clone, Default)]
pub(crate) struct Probes {
    /// The probes, each cluster's contiguous.
    pub(crate) points: Vec<Vector3<f64>>,
    /// Per cluster: ball centre (m), radius (m), and its range in `points`.
    pub(crate) clusters: Vec<(Vector3<f64>, f64, std::ops::Range<usize>)>,
}

impl Probes {
    /// Clusters `points` by halving their box along its longest side until at
    /// most [`CLUSTER_SIZE`] remain in each part.
    pub(crate) fn new(mut points: Vec<Vector3<f64>>) -> Self {
        let mut clusters = Vec::new();
        let mut stack: Vec<std::ops::Range<usize>> = Vec::new();
        stack.push(0..points.len());
        while let Some(range) = stack.pop() {
            if range.is_empty() {
                continue;
            }
            let part = &mut points[range.clone()];
            if part.len() <= CLUSTER_SIZE {
                let centre = part.iter().sum::<Vector3<f64>>() / part.len() as f64;
                let radius = part.iter().map(|p| (p - centre).norm()).fold(0.0, f64::max);
                clusters.push((centre, radius, range));
                continue;
            }
            let lo = part.iter().fold(part[0], |a, p| a.inf(p));
            let hi = part.iter().fold(part[0], |a, p| a.sup(p));
            let axis = (hi - lo).imax();
            part.sort_unstable_by(|a, b| a[axis].total_cmp(&b[axis]));
            let mid = range.start + part.len() / 2;
            stack.push(range.start..mid);
            stack.push(mid..range.end);
        }
        Self { points, clusters }
    }
}

/// The probes of a shape of kind `kind` at `X_LS = origin`, link frame (m),
/// clustered.
pub(crate) fn shape_probes(kind: &ShapeKind, origin: &Isometry3<f64>) -> Probes {
    let area = surface_area(kind);
    let mut spacing = PROBE_SPACING.max((area / MAX_PROBES as f64).sqrt());
    // A wider spacing until the probes fit (never a cut: that would leave a
    // part of the surface without any).
    let out = loop {
        let out = probes_at(kind, spacing);
        if out.len() <= MAX_PROBES {
            break out;
        }
        spacing *= SPACING_GROWTH;
    };
    Probes::new(
        out.iter()
            .map(|p| (origin * Point3::from(*p)).coords)
            .collect(),
    )
}

/// Growth of the spacing while a shape's probes exceed [`MAX_PROBES`].
const SPACING_GROWTH: f64 = 1.25;

/// The probes of `kind` at `spacing` (m), shape frame.
fn probes_at(kind: &ShapeKind, spacing: f64) -> Vec<Vector3<f64>> {
    let mut out = Vec::new();
    match kind {
        ShapeKind::Box { size } => box_probes(&(size * 0.5), spacing, &mut out),
        ShapeKind::Cylinder { radius, length } => {
            cylinder_probes(*radius, *length, spacing, &mut out);
        }
        ShapeKind::Sphere { radius } => {
            sphere_probes(&Vector3::zeros(), *radius, None, spacing, &mut out);
        }
        ShapeKind::Capsule { a, b, radius } => capsule_probes(a, b, *radius, spacing, &mut out),
        ShapeKind::Convex { vertices, faces } => {
            for f in faces {
                let [p, q, r] = f.map(|i| vertices[i as usize]);
                triangle_probes(&p, &q, &r, spacing, &mut out);
            }
            // Hulls of link meshes have thousands of faces far smaller than
            // the spacing, each giving its corners: one probe per cell of a
            // quarter spacing (the first, in face order) keeps every dropped
            // point within 0.44 spacings of a kept one.
            out = thinned(&out, 0.25 * spacing);
        }
    }
    out
}

/// The first of `points` in each cube of side `cell` (m) of a lattice.
fn thinned(points: &[Vector3<f64>], cell: f64) -> Vec<Vector3<f64>> {
    let mut seen = std::collections::HashSet::new();
    points
        .iter()
        .filter(|p| {
            let key = [p.x, p.y, p.z].map(|c| (c / cell).floor() as i64);
            seen.insert(key)
        })
        .copied()
        .collect()
}

/// Surface area of a shape (m²).
fn surface_area(kind: &ShapeKind) -> f64 {
    match kind {
        ShapeKind::Box { size } => 2.0 * (size.x * size.y + size.y * size.z + size.z * size.x),
        ShapeKind::Cylinder { radius, length } => TAU * radius * (radius + length),
        ShapeKind::Sphere { radius } => 4.0 * PI * radius * radius,
        ShapeKind::Capsule { a, b, radius } => {
            TAU * radius * (b - a).norm() + 4.0 * PI * radius * radius
        }
        ShapeKind::Convex { vertices, faces } => faces
            .iter()
            .map(|f| {
                let [p, q, r] = f.map(|i| vertices[i as usize]);
                0.5 * (q - p).cross(&(r - p)).norm()
            })
            .sum(),
    }
}

/// Intervals of `[-half, half]` no longer than `spacing`: their end points.
fn stations(half: f64, spacing: f64) -> impl Iterator<Item = f64> {
    let n = ((2.0 * half / spacing).ceil() as usize).max(1);
    (0..=n).map(move |k| -half + 2.0 * half * k as f64 / n as f64)
}

/// A lattice on each face of the box of half sizes `half`, centred.
fn box_probes(half: &Vector3<f64>, spacing: f64, out: &mut Vec<Vector3<f64>>) {
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        for side in [-1.0, 1.0] {
            for a in stations(half[u], spacing) {
                for b in stations(half[v], spacing) {
                    let mut p = Vector3::zeros();
                    p[axis] = side * half[axis];
                    p[u] = a;
                    p[v] = b;
                    out.push(p);
                }
            }
        }
    }
}

/// Points around a circle of radius `r` at height `z` (local z axis).
fn ring(r: f64, z: f64, spacing: f64, out: &mut Vec<Vector3<f64>>) {
    let n = ((TAU * r / spacing).ceil() as usize).max(3);
    for k in 0..n {
        let a = TAU * k as f64 / n as f64;
        out.push(Vector3::new(r * a.cos(), r * a.sin(), z));
    }
}

/// Rings on the side and on the caps of a centred cylinder along z.
fn cylinder_probes(radius: f64, length: f64, spacing: f64, out: &mut Vec<Vector3<f64>>) {
    for z in stations(0.5 * length, spacing) {
        ring(radius, z, spacing, out);
    }
    let rings = (radius / spacing).ceil() as usize;
    for z in [-0.5 * length, 0.5 * length] {
        out.push(Vector3::new(0.0, 0.0, z));
        for k in 1..rings {
            ring(radius * k as f64 / rings as f64, z, spacing, out);
        }
    }
}

/// A Fibonacci lattice on the sphere of `radius` around `centre`; with
/// `towards`, only the half facing that unit direction.
fn sphere_probes(
    centre: &Vector3<f64>,
    radius: f64,
    towards: Option<&Vector3<f64>>,
    spacing: f64,
    out: &mut Vec<Vector3<f64>>,
) {
    let n = ((4.0 * PI * radius * radius / (spacing * spacing)).ceil() as usize).max(6);
    let golden = PI * (3.0 - 5f64.sqrt());
    for k in 0..n {
        let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let a = golden * k as f64;
        let d = Vector3::new(r * a.cos(), r * a.sin(), z);
        if towards.is_none_or(|t| d.dot(t) >= 0.0) {
            out.push(centre + radius * d);
        }
    }
}

/// Rings along the segment `ab` and a half sphere at each end.
fn capsule_probes(
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    radius: f64,
    spacing: f64,
    out: &mut Vec<Vector3<f64>>,
) {
    let axis = b - a;
    let length = axis.norm();
    if length < 1e-12 {
        sphere_probes(a, radius, None, spacing, out);
        return;
    }
    let dir = axis / length;
    // Frame with z along the segment, from its middle.
    let turn = nalgebra::UnitQuaternion::rotation_between(&Vector3::z(), &dir)
        .unwrap_or_else(|| nalgebra::UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI));
    let middle = 0.5 * (a + b);
    let mut side = Vec::new();
    for z in stations(0.5 * length, spacing) {
        ring(radius, z, spacing, &mut side);
    }
    out.extend(side.iter().map(|p| middle + turn * p));
    sphere_probes(b, radius, Some(&dir), spacing, out);
    sphere_probes(a, radius, Some(&-dir), spacing, out);
}

/// A barycentric lattice on the triangle `pqr`, sides cut into pieces no
/// longer than `spacing`.
fn triangle_probes(
    p: &Vector3<f64>,
    q: &Vector3<f64>,
    r: &Vector3<f64>,
    spacing: f64,
    out: &mut Vec<Vector3<f64>>,
) {
    let longest = (q - p).norm().max((r - q).norm()).max((p - r).norm());
    let n = ((longest / spacing).ceil() as usize).max(1);
    for i in 0..=n {
        for j in 0..=n - i {
            let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
            out.push(p + (q - p) * u + (r - p) * v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::test_shapes::spiral_points;
    use parry3d_f64::shape::{Capsule, Cuboid, Cylinder, Shape};

    /// Every probe lies on the shape's surface, and every point of the surface
    /// has a probe within the spacing.
    fn covers(kind: &ShapeKind, shape: &dyn Shape, turn: &Isometry3<f64>) {
        let clustered = shape_probes(kind, &Isometry3::identity());
        let probes = &clustered.points;
        assert!(!probes.is_empty() && probes.len() <= MAX_PROBES);
        // Every cluster's ball holds its probes, and the clusters cover all.
        let mut covered = 0;
        for (centre, radius, range) in &clustered.clusters {
            assert!(range.len() <= CLUSTER_SIZE);
            covered += range.len();
            for p in &probes[range.clone()] {
                assert!((p - centre).norm() <= radius + 1e-12);
            }
        }
        assert_eq!(covered, probes.len());
        let to_parry = |p: &Vector3<f64>| {
            let l = turn.inverse_transform_point(&Point3::from(*p)).coords;
            parry3d_f64::math::Vector::new(l.x, l.y, l.z)
        };
        for p in probes {
            let proj = shape.project_local_point(to_parry(p), false);
            let d = (proj.point - to_parry(p)).length();
            assert!(d < 1e-9, "probe {p:?} is {d} m off the surface");
        }
        // Surface points: projections of a sphere of directions from far away.
        for far in spiral_points(400, Vector3::repeat(1.0)) {
            let s = shape.project_local_point(to_parry(&far), false).point;
            let s = (turn * Point3::new(s.x, s.y, s.z)).coords;
            let nearest = probes
                .iter()
                .map(|p| (p - s).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest <= PROBE_SPACING,
                "surface point {s:?} is {nearest} m from every probe"
            );
        }
    }

    #[test]
    fn probes_lie_on_and_cover_boxes_cylinders_and_capsules() {
        let size = Vector3::new(0.03, 0.011, 0.05);
        covers(
            &ShapeKind::Box { size },
            &Cuboid::new(parry3d_f64::math::Vector::new(0.015, 0.0055, 0.025)),
            &Isometry3::identity(),
        );
        let turn = Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2);
        covers(
            &ShapeKind::Cylinder {
                radius: 0.009,
                length: 0.04,
            },
            &Cylinder::new(0.02, 0.009),
            &turn,
        );
        let (a, b) = (Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.01, 0.02, 0.03));
        covers(
            &ShapeKind::Capsule {
                a,
                b,
                radius: 0.008,
            },
            &Capsule::new(
                parry3d_f64::math::Vector::new(a.x, a.y, a.z),
                parry3d_f64::math::Vector::new(b.x, b.y, b.z),
                0.008,
            ),
            &Isometry3::identity(),
        );
    }

    /// A hull with thousands of small faces (a dense point cloud on an
    /// ellipsoid) gets probes on its surface that cover it, within the budget.
    #[test]
    fn probes_cover_a_hull_of_many_small_faces() {
        use parry3d_f64::query::PointQuery;
        use parry3d_f64::shape::ConvexPolyhedron;
        let n = 3000;
        let golden = PI * (3.0 - 5f64.sqrt());
        let cloud: Vec<parry3d_f64::math::Vector> = (0..n)
            .map(|k| {
                let z = 1.0 - 2.0 * (f64::from(k) + 0.5) / f64::from(n);
                let r = (1.0 - z * z).sqrt();
                let a = golden * f64::from(k);
                parry3d_f64::math::Vector::new(0.03 * r * a.cos(), 0.012 * r * a.sin(), 0.01 * z)
            })
            .collect();
        let hull = ConvexPolyhedron::from_convex_hull(&cloud).expect("a hull");
        let (points, faces) = hull.to_trimesh();
        let vertices: Vec<Vector3<f64>> =
            points.iter().map(|p| Vector3::new(p.x, p.y, p.z)).collect();
        assert!(faces.len() > 2000, "{} faces", faces.len());
        let kind = ShapeKind::Convex { vertices, faces };
        let probes = shape_probes(&kind, &Isometry3::identity()).points;
        assert!(probes.len() <= MAX_PROBES);
        let to_parry = |p: &Vector3<f64>| parry3d_f64::math::Vector::new(p.x, p.y, p.z);
        for p in &probes {
            let proj = hull.project_local_point(to_parry(p), false);
            assert!((proj.point - to_parry(p)).length() < 1e-9);
        }
        for far in spiral_points(400, Vector3::repeat(1.0)) {
            let s = hull.project_local_point(to_parry(&far), false).point;
            let s = Vector3::new(s.x, s.y, s.z);
            let nearest = probes
                .iter()
                .map(|p| (p - s).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest <= 1.5 * PROBE_SPACING,
                "surface point {s:?} is {nearest} m from every probe"
            );
        }
    }
}
