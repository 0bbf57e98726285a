//! The hand's collision geometry: the URDF `<collision>` elements as parry
//! shapes fixed to their links, and the link pairs never tested against each
//! other.
//!
//! Boxes, spheres and cylinders map to parry's cuboids, balls and cylinders
//! (a URDF cylinder runs along its local `z`, parry's along `y`, so the shape
//! frame is turned by +90° about `x`). A mesh becomes the convex hull of its
//! vertices, with the URDF `scale`. A link whose geometry cannot be used (a
//! mesh file that is missing or unreadable, or a hand built from URDF text with
//! no folder to resolve paths) and, when the URDF has no collision geometry at
//! all, every link, gets a *fallback*: a capsule from the link origin to each
//! child joint and, on a finger's distal link, one along the distal segment with
//! the finger radius. [`HandCollision::notes`] says which links got one.
//!
//! Self-collision skips *adjacent* pairs: links joined by a joint or rigidly
//! through fixed joints (one group), and pairs of groups joined by one movable
//! joint; and pairs already touching at the mid-range configuration (as a
//! generated SRDF would disable them).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use parry3d_f64::bounding_volume::{Aabb, BoundingSphere};
use parry3d_f64::math::Vector;
use parry3d_f64::query::gjk::VoronoiSimplex;
use parry3d_f64::query::point::local_point_projection_on_support_map;
use parry3d_f64::query::PointProjection;
use parry3d_f64::shape::{
    Ball, Capsule, ConvexPolyhedron, Cuboid, Cylinder, Shape, SharedShape, SupportMap,
};

use super::convert::{from_vector, to_vector};
use super::hull_support::HullSupport;
use super::mesh_file::read_mesh_file;
use super::probes::{shape_probes, Probes};
use crate::error::Result;
use crate::hand::Hand;
use crate::urdf::Geometry;

/// Radius of fallback capsules on links that are not fingertips, as a share of
/// the mean finger radius.
const FALLBACK_RADIUS_SHARE: f64 = 0.8;

/// What a collision shape is, for drawing and reports (link frame `L` via `origin`).
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeKind {
    /// Box with full side lengths along its x, y, z (m).
    Box {
        /// Full sizes (m).
        size: Vector3<f64>,
    },
    /// Cylinder along its local z, centred (m).
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Full length (m).
        length: f64,
    },
    /// Sphere at its origin (m).
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// Capsule between two points of the shape frame (m).
    Capsule {
        /// First end (m).
        a: Vector3<f64>,
        /// Second end (m).
        b: Vector3<f64>,
        /// Radius (m).
        radius: f64,
    },
    /// Convex hull of a mesh, as triangles (shape frame, m).
    Convex {
        /// Hull vertices (m).
        vertices: Vec<Vector3<f64>>,
        /// Hull triangles (indices into `vertices`).
        faces: Vec<[u32; 3]>,
    },
}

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
    /// [`shape_probes`].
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
    fn hull_support_of(kind: &ShapeKind) -> Option<HullSupport> {
        match kind {
            ShapeKind::Convex { vertices, faces } => HullSupport::new(vertices, faces),
            _ => None,
        }
    }

    /// The ball holding `shape` at `X_LS = parry_origin`, link frame.
    fn ball_of(shape: &SharedShape, parry_origin: &Isometry3<f64>) -> (Vector3<f64>, f64) {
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
    shapes: Vec<LinkShape>,
    /// Shape indices per link.
    by_link: Vec<Vec<usize>>,
    /// Link pairs `(a, b)`, `a < b`, never tested against each other.
    disabled: BTreeSet<(usize, usize)>,
    /// Per link, the link its rigid body hangs from: the first up the tree
    /// whose parent joint moves (or the root).
    body: Vec<usize>,
    notes: Vec<String>,
    n_links: usize,
    hand_name: String,
}

impl HandCollision {
    /// Builds the collision model of `hand` from its URDF geometry, reading mesh
    /// files relative to the URDF's folder.
    ///
    /// # Errors
    /// None today for geometry problems (those links get fallbacks, listed in
    /// [`Self::notes`]); the `Result` is kept for stricter modes.
    pub fn new(hand: &Hand) -> Result<Self> {
        let links = hand.links();
        let base = hand
            .urdf_path()
            .and_then(Path::parent)
            .map(Path::to_path_buf);
        let mean_radius = if hand.fingers().is_empty() {
            0.008 * hand.scale().max(1e-6) / 0.1
        } else {
            hand.fingers().iter().map(|f| f.spec.radius).sum::<f64>() / hand.fingers().len() as f64
        };
        let any_geometry = links.iter().any(|l| !l.collisions.is_empty());
        let mut shapes = Vec::new();
        let mut notes = Vec::new();
        let mut fallback_links = Vec::new();
        for (li, link) in links.iter().enumerate() {
            let mut failed = false;
            for c in &link.collisions {
                match urdf_shape(&c.geometry, base.as_deref()) {
                    Ok((kind, shape, turn)) => shapes.push(LinkShape {
                        link: li,
                        origin: c.origin,
                        samples: shape_samples(&kind, &c.origin),
                        probes: shape_probes(&kind, &c.origin),
                        ball: LinkShape::ball_of(&shape, &(c.origin * turn)),
                        hull_support: LinkShape::hull_support_of(&kind),
                        local_box: shape.compute_local_aabb(),
                        local_sphere: shape.compute_local_bounding_sphere(),
                        kind,
                        fallback: false,
                        shape,
                        parry_origin: c.origin * turn,
                    }),
                    Err(why) => {
                        notes.push(format!(
                            "link '{}': {why}; fallback capsules used",
                            link.name
                        ));
                        failed = true;
                    }
                }
            }
            if failed || (!any_geometry && link.collisions.is_empty()) {
                fallback_links.push(li);
            }
        }
        if !any_geometry {
            notes.push(format!(
                "hand '{}' has no collision geometry: fallback capsules along every link",
                hand.name()
            ));
        }
        for &li in &fallback_links {
            shapes.extend(fallback_shapes(
                hand,
                li,
                FALLBACK_RADIUS_SHARE * mean_radius,
            ));
        }
        let mut by_link = vec![Vec::new(); links.len()];
        for (i, s) in shapes.iter().enumerate() {
            by_link[s.link].push(i);
        }
        let mut model = Self {
            shapes,
            by_link,
            disabled: BTreeSet::new(),
            body: rigid_bodies(hand),
            notes,
            n_links: links.len(),
            hand_name: hand.name().to_owned(),
        };
        model.disabled = model.adjacent_pairs(hand);
        let touching = model.touching_pairs(hand, &hand.mid_configuration());
        model.disabled.extend(touching);
        Ok(model)
    }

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

    fn adjacent_pairs(&self, hand: &Hand) -> BTreeSet<(usize, usize)> {
        let links = hand.links();
        let group = &self.body;
        let mut pairs = BTreeSet::new();
        let mut mark = |a: usize, b: usize| {
            if a != b {
                pairs.insert((a.min(b), a.max(b)));
            }
        };
        for a in 0..links.len() {
            for b in a + 1..links.len() {
                if group[a] == group[b] {
                    mark(a, b);
                }
            }
        }
        for j in hand.joints().iter().filter(|j| j.coupling.is_some()) {
            let (pg, cg) = (group[j.parent_link], group[j.child_link]);
            for a in (0..links.len()).filter(|&a| group[a] == pg) {
                for b in (0..links.len()).filter(|&b| group[b] == cg) {
                    mark(a, b);
                }
            }
        }
        pairs
    }

    fn touching_pairs(&self, hand: &Hand, q: &[f64]) -> Vec<(usize, usize)> {
        let Ok(x_hl) = hand.link_poses(q) else {
            return Vec::new();
        };
        let frames = super::query::shape_frames(self, &x_hl);
        let mut out = Vec::new();
        for a in 0..self.n_links {
            for b in a + 1..self.n_links {
                if self.is_disabled(a, b) {
                    continue;
                }
                if super::query::link_pair_depth(self, a, b, &frames, 0.0).is_some() {
                    out.push((a, b));
                }
            }
        }
        out
    }
}

/// The parry shape of a URDF geometry and the turn from the URDF shape frame to parry's.
pub(crate) fn urdf_shape(
    geometry: &Geometry,
    base: Option<&Path>,
) -> std::result::Result<(ShapeKind, SharedShape, Isometry3<f64>), String> {
    let identity = Isometry3::identity();
    let positive = |v: f64, what: &str| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(format!("{what} {v} is not positive"))
        }
    };
    Ok(match geometry {
        Geometry::Box { size } => {
            for &v in size.iter() {
                positive(v, "box size")?;
            }
            (
                ShapeKind::Box { size: *size },
                SharedShape::new(Cuboid::new(to_vector(&(size * 0.5)))),
                identity,
            )
        }
        Geometry::Sphere { radius } => (
            ShapeKind::Sphere { radius: *radius },
            SharedShape::new(Ball::new(positive(*radius, "sphere radius")?)),
            identity,
        ),
        Geometry::Cylinder { radius, length } => {
            let turn = Isometry3::from_parts(
                nalgebra::Translation3::identity(),
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
            );
            (
                ShapeKind::Cylinder {
                    radius: *radius,
                    length: *length,
                },
                SharedShape::new(Cylinder::new(
                    0.5 * positive(*length, "cylinder length")?,
                    positive(*radius, "cylinder radius")?,
                )),
                turn,
            )
        }
        Geometry::Mesh { filename, scale } => {
            let path = resolve_mesh_path(filename, base)?;
            let (vertices, _) = read_mesh_file(&path, scale).map_err(|e| e.to_string())?;
            let points: Vec<_> = vertices.iter().map(to_vector).collect();
            let hull = ConvexPolyhedron::from_convex_hull(&points)
                .ok_or_else(|| format!("mesh {} has a degenerate convex hull", path.display()))?;
            let (hv, hf) = hull.to_trimesh();
            (
                ShapeKind::Convex {
                    vertices: hv.into_iter().map(from_vector).collect(),
                    faces: hf,
                },
                SharedShape::new(hull),
                identity,
            )
        }
    })
}

/// Where a URDF mesh `filename` lives: relative to the URDF's folder, with
/// `file://` stripped and `package://NAME/` tried against the folder and its
/// ancestors.
fn resolve_mesh_path(filename: &str, base: Option<&Path>) -> std::result::Result<PathBuf, String> {
    let Some(base) = base else {
        return Err(format!(
            "mesh '{filename}' cannot be resolved: the hand was not loaded from a file"
        ));
    };
    let mut candidates = Vec::new();
    if let Some(rest) = filename.strip_prefix("package://") {
        let after_pkg = rest.split_once('/').map_or(rest, |(_, r)| r);
        for dir in base.ancestors().take(4) {
            candidates.push(dir.join(after_pkg));
            candidates.push(dir.join(rest));
        }
    } else {
        let plain = filename.strip_prefix("file://").unwrap_or(filename);
        candidates.push(base.join(plain));
    }
    candidates
        .into_iter()
        .find(|p| p.is_file())
        .ok_or_else(|| format!("mesh file '{filename}' not found next to the URDF"))
}

/// Capsules along a link: to each child joint, and along the distal segment of
/// each finger ending on it.
fn fallback_shapes(hand: &Hand, link: usize, radius: f64) -> Vec<LinkShape> {
    let capsule = |a: Vector3<f64>, b: Vector3<f64>, r: f64| {
        let kind = ShapeKind::Capsule { a, b, radius: r };
        let shape = SharedShape::new(Capsule::new(to_vector(&a), to_vector(&b), r));
        LinkShape {
            link,
            origin: Isometry3::identity(),
            samples: shape_samples(&kind, &Isometry3::identity()),
            probes: shape_probes(&kind, &Isometry3::identity()),
            ball: LinkShape::ball_of(&shape, &Isometry3::identity()),
            hull_support: None,
            local_box: shape.compute_local_aabb(),
            local_sphere: shape.compute_local_bounding_sphere(),
            kind,
            fallback: true,
            shape,
            parry_origin: Isometry3::identity(),
        }
    };
    let mut out: Vec<LinkShape> = hand
        .joints()
        .iter()
        .filter(|j| j.parent_link == link)
        .map(|j| capsule(Vector3::zeros(), j.origin.translation.vector, radius))
        .filter(|s| matches!(&s.kind, ShapeKind::Capsule { b, .. } if b.norm() > 1e-9))
        .collect();
    for f in hand.fingers().iter().filter(|f| f.link == link) {
        out.push(capsule(
            f.spec.segment_start,
            f.spec.segment_end,
            f.spec.radius,
        ));
    }
    if out.is_empty() && hand.joints().iter().any(|j| j.child_link == link) {
        // A leaf link with no finger: a small sphere at its origin.
        out.push(LinkShape {
            link,
            origin: Isometry3::identity(),
            samples: vec![(Vector3::zeros(), radius)],
            probes: shape_probes(&ShapeKind::Sphere { radius }, &Isometry3::identity()),
            ball: (Vector3::zeros(), radius),
            hull_support: None,
            local_box: Aabb::new(Vector::splat(-radius), Vector::splat(radius)),
            local_sphere: BoundingSphere::new(Vector::ZERO, radius),
            kind: ShapeKind::Sphere { radius },
            fallback: true,
            shape: SharedShape::new(Ball::new(radius)),
            parry_origin: Isometry3::identity(),
        });
    }
    out
}

/// Per link of `hand`, the link its rigid body hangs from: up the tree through
/// fixed joints to the first link whose parent joint moves, or the root.
fn rigid_bodies(hand: &Hand) -> Vec<usize> {
    let joints = hand.joints();
    (0..hand.links().len())
        .map(|mut link| {
            while let Some(j) = hand.links()[link].parent_joint {
                if joints[j].coupling.is_some() {
                    break;
                }
                link = joints[j].parent_link;
            }
            link
        })
        .collect()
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
