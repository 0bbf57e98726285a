//! Contact queries on parry shapes: a hand shape against an object mesh
//! (triangle by triangle inside the shape's box, so that triangles near an
//! intended contact can be left out), and two links against each other.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::bounding_volume::BoundingVolume;
use parry3d_f64::math::Pose;
use parry3d_f64::query::{contact, PointQuery};
use parry3d_f64::shape::Shape;

use super::convert::{from_vector, to_pose, to_vector};
use super::hand_shapes::HandCollision;
use super::object::ObjectMesh;

/// The deepest contact of a hand shape with an object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MeshHit {
    /// Signed distance (m): negative when penetrating.
    pub(crate) dist: f64,
    /// Witness point on the hand shape, world frame (m).
    pub(crate) point: Vector3<f64>,
    /// Unit normal from the hand shape towards the object, world frame.
    pub(crate) normal: Vector3<f64>,
}

/// A ball of the world (centre in m, radius in m) whose triangles are left out.
pub(crate) type Exclusion = Option<(Vector3<f64>, f64)>;

/// The smallest signed distance between `shape` at `X_WS` and the object at
/// `X_WO`, among triangles within `prediction` (m) of the shape and outside
/// `exclude`; `None` when no triangle is that close. When no triangle is close
/// and the mesh is closed and oriented, a shape whose centre lies inside the
/// object reports the depth of that centre.
pub(crate) fn deepest_on_mesh(
    shape: &dyn Shape,
    x_ws: &Isometry3<f64>,
    object: &ObjectMesh,
    x_wo: &Isometry3<f64>,
    prediction: f64,
    exclude: Exclusion,
) -> Option<MeshHit> {
    let x_os = x_wo.inverse() * x_ws;
    let pose_os = to_pose(&x_os);
    let mesh = object.trimesh();
    let aabb = shape.compute_aabb(&pose_os).loosened(prediction.max(0.0));
    let excluded_centre = exclude.map(|(c, r)| {
        let local = x_wo.inverse_transform_point(&Point3::from(c)).coords;
        (to_vector(&local), r)
    });
    let identity = Pose::identity();
    let mut best: Option<parry3d_f64::query::Contact> = None;
    for tri_id in mesh.bvh().intersect_aabb(&aabb) {
        let tri = mesh.triangle(tri_id);
        if let Some((c, r)) = excluded_centre {
            if (tri.project_local_point(c, false).point - c).length() < r {
                continue;
            }
        }
        if let Ok(Some(hit)) = contact(&pose_os, shape, &identity, &tri, prediction) {
            if best.is_none_or(|b| hit.dist < b.dist) {
                best = Some(hit);
            }
        }
    }
    if let Some(b) = best {
        return Some(MeshHit {
            dist: b.dist,
            point: (x_wo * Point3::from(from_vector(b.point1))).coords,
            normal: x_wo.rotation * from_vector(b.normal1),
        });
    }
    if !object.is_oriented() || !aabb.intersects(&mesh.local_aabb()) {
        return None;
    }
    // No crossing: the shape is either clear of the object or buried in it.
    let centre_local = shape.compute_local_bounding_sphere().center();
    let centre_w = (x_ws * Point3::from(from_vector(centre_local))).coords;
    let (sd, surface) = object.signed_distance(x_wo, &centre_w);
    if sd >= 0.0 {
        return None;
    }
    if let Some((c, r)) = exclude {
        if (surface - c).norm() < r {
            return None;
        }
    }
    let towards = surface - centre_w;
    let normal = if towards.norm() > 0.0 {
        towards.normalize()
    } else {
        Vector3::z()
    };
    Some(MeshHit {
        dist: sd,
        point: centre_w,
        normal,
    })
}

/// The penetration depth (m) and a world witness point between links `a` and
/// `b` at link poses `X_WL`, when deeper than `tolerance`.
pub(crate) fn link_pair_depth(
    model: &HandCollision,
    a: usize,
    b: usize,
    x_wl: &[Isometry3<f64>],
    tolerance: f64,
) -> Option<(f64, Vector3<f64>)> {
    let mut deepest: Option<(f64, Vector3<f64>)> = None;
    for &sa in model.link_shapes(a) {
        let shape_a = &model.shapes()[sa];
        let pose_a = to_pose(&shape_a.world_pose(x_wl));
        let box_a = shape_a.shape.compute_aabb(&pose_a);
        for &sb in model.link_shapes(b) {
            let shape_b = &model.shapes()[sb];
            let pose_b = to_pose(&shape_b.world_pose(x_wl));
            if !box_a.intersects(&shape_b.shape.compute_aabb(&pose_b)) {
                continue;
            }
            if let Ok(Some(c)) = contact(&pose_a, &*shape_a.shape, &pose_b, &*shape_b.shape, 0.0) {
                let depth = -c.dist;
                if depth > tolerance && deepest.is_none_or(|(d, _)| depth > d) {
                    deepest = Some((depth, from_vector(c.point1)));
                }
            }
        }
    }
    deepest
}
