//! The hand's collision geometry: the URDF `<collision>` elements as parry
//! shapes fixed to their links ([`LinkShape`]), and the model of a whole hand
//! ([`HandCollision`]) with the link pairs never tested against each other.
//! Building the model from a hand is `hand_model.rs`.

use std::collections::BTreeSet;

use nalgebra::{Isometry3, Vector3};
use parry3d_f64::bounding_volume::{Aabb, BoundingSphere};
use parry3d_f64::math::Vector;
use parry3d_f64::query::gjk::VoronoiSimplex;
use parry3d_f64::query::point::local_point_projection_on_support_map;
use parry3d_f64::query::PointProjection;
use parry3d_f64::shape::{Shape, SharedShape, SupportMap};

use super::convert::from_vector;
use super::hull_support::HullSupport;
use super::probes::Probes;
use super::shape::ShapeKind;
use crate::model::hand::Hand;

/// One collision shape fixed to a link.
#[derive(Clone)]
pub struct LinkShape {
    /// Link index in [`Hand::links`].
    pub link: usize,
    /// Pose of the shape in the link frame, `X_LS` (for drawing `kind`).
    pub origin: Isometry3<f64>,
    /// What the shape is.
    pub kind: ShapeKind,
    /// True for a fallback capsule, not geometry from the URDF.
    pub fallback: bool,
    /// The parry shape and its pose in the link frame (differs from `origin`
    /// for cylinders, turned onto parry's y axis).
    pub(crate) shape: SharedShape,
    pub(crate) parry_origin: Isometry3<f64>,
    /// Sample spheres `(centre, radius)` in the link frame (m): corners, rims,
    /// an inscribed core; see [`shape_samples`].
    pub(crate) samples: Vec<(Vector3<f64>, f64)>,
    /// Points on the surface, link frame (m), for the avoidance rows; see
    /// [`shape_probes`](super::probes::shape_probes).
    pub(crate) probes: Probes,
    /// A ball holding the shape, link frame: centre (m) and radius (m).
    pub(crate) ball: (Vector3<f64>, f64),
    /// A large hull's support map by hill climbing (see `hull_support.rs`).
    pub(crate) hull_support: Option<HullSupport>,
    /// The parry shape's box and bounding sphere in its own frame (m), kept:
    /// a hull's are scans of every vertex.
    pub(crate) local_box: Aabb,
    pub(crate) local_sphere: BoundingSphere,
}

/// The hill-climbing support map `hull` when given, else `shape`'s own
/// (`None` for a shape without one).
pub(crate) fn support_of<'a>(
    hull: Option<&'a HullSupport>,
    shape: &'a dyn Shape,
) -> Option<&'a dyn SupportMap> {
    match hull {
        Some(h) => Some(h),
        None => shape.as_support_map(),
    }
}

impl LinkShape {
    /// The support map of the parry shape (shape frame), the fast one for a
    /// large hull; `None` for a shape without one.
    pub(crate) fn support_map(&self) -> Option<&dyn SupportMap> {
        support_of(self.hull_support.as_ref(), &*self.shape)
    }

    /// The projection of the point `p` (shape frame, m) on the shape's
    /// boundary (`solid` false) or the shape: parry's own for primitives and
    /// small hulls, GJK on the hill-climbing support map for a large hull
    /// (parry's scans every vertex per support point).
    pub(crate) fn project_local_point(&self, p: Vector, solid: bool) -> PointProjection {
        match &self.hull_support {
            Some(h) => {
                local_point_projection_on_support_map(h, &mut VoronoiSimplex::new(), p, solid)
            }
            None => self.shape.project_local_point(p, solid),
        }
    }

    /// The hill-climbing support map of a large hull.
    pub(crate) fn hull_support_of(kind: &ShapeKind) -> Option<HullSupport> {
        match kind {
            ShapeKind::Convex { vertices, faces } => HullSupport::new(vertices, faces),
            _ => None,
        }
    }

    /// The ball holding `shape` at `X_LS = parry_origin`, link frame.
    pub(crate) fn ball_of(
        shape: &SharedShape,
        parry_origin: &Isometry3<f64>,
    ) -> (Vector3<f64>, f64) {
        let sphere = shape.compute_local_bounding_sphere();
        let centre = parry_origin * nalgebra::Point3::from(from_vector(sphere.center()));
        (centre.coords, sphere.radius())
    }

    /// World pose of the parry shape given the link poses `X_WL`.
    pub(crate) fn world_pose(&self, x_wl: &[Isometry3<f64>]) -> Isometry3<f64> {
        x_wl[self.link] * self.parry_origin
    }
}

impl std::fmt::Debug for LinkShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LinkShape")
            .field("link", &self.link)
            .field("kind", &self.kind)
            .field("fallback", &self.fallback)
            .finish_non_exhaustive()
    }
}

/// The collision model of a hand.
#[derive(Debug, Clone)]
pub struct HandCollision {
    pub(crate) shapes: Vec<LinkShape>,
    /// Shape indices per link.
    pub(crate) by_link: Vec<Vec<usize>>,
    /// Link pairs `(a, b)`, `a < b`, never tested against each other.
    pub(crate) disabled: BTreeSet<(usize, usize)>,
    /// Per link, the link its rigid body hangs from: the first up the tree
    /// whose parent joint moves (or the root).
    pub(crate) body: Vec<usize>,
    pub(crate) notes: Vec<String>,
    pub(crate) n_links: usize,
    pub(crate) hand_name: String,
}

impl HandCollision {
    /// Every shape.
    #[must_use]
    pub fn shapes(&self) -> &[LinkShape] {
        &self.shapes
    }

    /// Shape indices of link `link`.
    #[must_use]
    pub fn link_shapes(&self, link: usize) -> &[usize] {
        self.by_link.get(link).map_or(&[], Vec::as_slice)
    }

    /// What was substituted or skipped while building the model.
    #[must_use]
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// True when some link uses fallback capsules.
    #[must_use]
    pub fn uses_fallback(&self) -> bool {
        self.shapes.iter().any(|s| s.fallback)
    }

    /// True when links `a` and `b` are never tested against each other.
    #[must_use]
    pub fn is_disabled(&self, a: usize, b: usize) -> bool {
        a == b || self.disabled.contains(&(a.min(b), a.max(b)))
    }

    /// True when links `a` and `b` are one rigid body: joined through fixed
    /// joints only (as a fingertip link fixed to its distal link).
    #[must_use]
    pub fn same_body(&self, a: usize, b: usize) -> bool {
        a == b || (a < self.body.len() && b < self.body.len() && self.body[a] == self.body[b])
    }

    /// Number of link pairs excluded from self-collision.
    #[must_use]
    pub fn n_disabled_pairs(&self) -> usize {
        self.disabled.len()
    }

    /// True when this model was built for a hand with the same name and links.
    #[must_use]
    pub fn fits(&self, hand: &Hand) -> bool {
        self.n_links == hand.links().len() && self.hand_name == hand.name()
    }
}

/// Largest number of hull vertices used as samples of a convex mesh.
const MAX_HULL_SAMPLES: usize = 48;

/// Sample spheres of a shape, link frame (m), for the fast penetration
/// estimate: the corners of a box with its inscribed sphere, the rims of a
/// cylinder with its inscribed sphere, spheres along a capsule's segment, the
/// sphere itself, and (up to [`MAX_HULL_SAMPLES`]) the vertices of a hull. A
/// sample with radius `ρ` is inside the object when its signed distance is
/// below `ρ`; together with the object's vertices inside the shape this finds
/// every penetration deeper than the object's triangle size.
pub(crate) fn shape_samples(kind: &ShapeKind, origin: &Isometry3<f64>) -> Vec<(Vector3<f64>, f64)> {
    let at = |p: Vector3<f64>| (origin * nalgebra::Point3::from(p)).coords;
    let mut out = Vec::new();
    match kind {
        ShapeKind::Box { size } => {
            let h = size * 0.5;
            for i in 0..8 {
                let sign = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
                out.push((
                    at(Vector3::new(sign(1) * h.x, sign(2) * h.y, sign(4) * h.z)),
                    0.0,
                ));
            }
            out.push((at(Vector3::zeros()), h.min()));
        }
        ShapeKind::Cylinder { radius, length } => {
            let hh = 0.5 * length;
            for k in 0..8 {
                let a = std::f64::consts::TAU * f64::from(k) / 8.0;
                for z in [-hh, hh] {
                    out.push((at(Vector3::new(radius * a.cos(), radius * a.sin(), z)), 0.0));
                }
            }
            out.push((at(Vector3::zeros()), radius.min(hh)));
        }
        ShapeKind::Sphere { radius } => out.push((at(Vector3::zeros()), *radius)),
        ShapeKind::Capsule { a, b, radius } => {
            let steps = ((b - a).norm() / radius.max(1e-9)).ceil().max(1.0) as usize;
            for k in 0..=steps {
                let t = k as f64 / steps as f64;
                out.push((at(a + (b - a) * t), *radius));
            }
        }
        ShapeKind::Convex { vertices, .. } => {
            let stride = vertices.len().div_ceil(MAX_HULL_SAMPLES).max(1);
            out.extend(vertices.iter().step_by(stride).map(|v| (at(*v), 0.0)));
        }
    }
    out
}
