//! Builds a hand's collision model ([`HandCollision::new`]) from its URDF.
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
//! generated SRDF would disable them), found by the exact link-pair query
//! (`query.rs`), which is why building sits above it.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use parry3d_f64::bounding_volume::{Aabb, BoundingSphere};
use parry3d_f64::math::Vector;
use parry3d_f64::shape::{Ball, Capsule, ConvexPolyhedron, Cuboid, Cylinder, SharedShape};

use super::convert::{from_vector, to_vector};
use super::hand_shapes::{shape_samples, HandCollision, LinkShape};
use super::mesh_file::read_mesh_file;
use super::probes::shape_probes;
use super::shape::ShapeKind;
use crate::error::Result;
use crate::model::hand::Hand;
use crate::model::urdf::Geometry;

/// Radius of fallback capsules on links that are not fingertips, as a share of
/// the mean finger radius.
const FALLBACK_RADIUS_SHARE: f64 = 0.8;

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
