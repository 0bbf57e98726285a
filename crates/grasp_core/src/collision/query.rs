//! Contact queries on parry shapes: a hand shape against an object mesh
//! (triangle by triangle inside the shape's box, so that triangles near an
//! intended contact can be left out), and two links against each other.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::bounding_volume::BoundingVolume;
use parry3d_f64::math::Pose;
use parry3d_f64::query::{contact, PointQuery};
use parry3d_f64::shape::Shape;

use super::convert::{from_vector, to_pose, to_vector};
use super::hand_shapes::{HandCollision, LinkShape};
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

/// Fast penetration witnesses of a hand shape against an object, appended to
/// `out` when closer than `margin` (m):
///
/// * each sample sphere `(c, ρ)` of the shape: signed distance `sd(c) − ρ` of
///   its centre to the object (negative inside, when the mesh is oriented),
///   witness `c`, normal from `c` towards the object's surface;
/// * with `with_vertices`, the deepest object vertex inside (or within `margin` of) the shape:
///   distance to the shape's surface, witness its projection on the shape,
///   normal the shape's outward normal there.
///
/// Samples and vertices inside `exclude` are left out. A sample further than
/// `margin + ρ` from the surface counts only when inside the object, which is
/// tested only for samples inside the object's bounding box.
#[allow(clippy::too_many_arguments)]
pub(crate) fn penetration_witnesses(
    shape: &LinkShape,
    x_wl: &[Isometry3<f64>],
    object: &ObjectMesh,
    x_wo: &Isometry3<f64>,
    margin: f64,
    exclude: Exclusion,
    with_vertices: bool,
    out: &mut Vec<MeshHit>,
) {
    let mesh = object.trimesh();
    let x_ow = x_wo.inverse();
    let object_box = mesh.local_aabb();
    let excluded = |p_w: &Vector3<f64>| exclude.is_some_and(|(c, r)| (p_w - c).norm() < r);
    let x_link = x_wl[shape.link];
    let x_ws = shape.world_pose(x_wl);
    // One query first: no surface within the shape's bounding sphere means
    // clear (or buried whole, told by an inside test of its centre).
    let sphere = shape.shape.compute_local_bounding_sphere();
    let centre_w = x_ws * Point3::from(from_vector(sphere.center()));
    let centre_o = to_vector(&(x_ow * centre_w).coords);
    let reach = sphere.radius() + margin.max(0.0);
    if !object_box.loosened(reach).contains_local_point(centre_o) {
        return;
    }
    if mesh
        .project_local_point_with_max_dist(centre_o, false, reach)
        .is_none()
        && !(object.is_oriented()
            && object_box.contains_local_point(centre_o)
            && mesh.contains_local_point(centre_o))
    {
        return;
    }
    for &(c_l, rho) in &shape.samples {
        let c_w = (x_link * Point3::from(c_l)).coords;
        if excluded(&c_w) {
            continue;
        }
        let local = to_vector(&(x_ow * Point3::from(c_w)).coords);
        let reach = margin + rho;
        if !object_box.loosened(reach).contains_local_point(local) {
            continue;
        }
        // Within reach, one projection also tells inside from outside (pseudo-normals).
        let (proj, inside) = match mesh.project_local_point_with_max_dist(local, false, reach) {
            Some(p) => (p, object.is_oriented() && p.is_inside),
            None if object.is_oriented()
                && object_box.contains_local_point(local)
                && mesh.contains_local_point(local) =>
            {
                (mesh.project_local_point(local, false), true)
            }
            None => continue,
        };
        let to_surface = proj.point - local;
        let d = to_surface.length();
        if d < 1e-12 {
            continue;
        }
        let (sd, towards) = if inside {
            (-d, -to_surface / d)
        } else {
            (d, to_surface / d)
        };
        if sd - rho < margin {
            out.push(MeshHit {
                dist: sd - rho,
                point: c_w,
                normal: x_wo.rotation * from_vector(towards),
            });
        }
    }
    if !with_vertices {
        return;
    }
    // Object vertices inside the shape.
    let pose_os = to_pose(&(x_ow * x_ws));
    let local_box = shape.shape.compute_local_aabb().loosened(margin.max(0.0));
    let search = shape.shape.compute_aabb(&pose_os).loosened(margin.max(0.0));
    let mut deepest: Option<MeshHit> = None;
    let vertices = mesh.vertices();
    for tri in mesh.bvh().intersect_aabb(&search) {
        for &vi in &mesh.indices()[tri as usize] {
            let v_o = vertices[vi as usize];
            let v_s = pose_os.inverse_transform_point(v_o);
            if !local_box.contains_local_point(v_s) {
                continue;
            }
            let proj = shape.shape.project_local_point(v_s, false);
            let offset = proj.point - v_s;
            let d = offset.length();
            if d < 1e-12 {
                continue;
            }
            let dist = if proj.is_inside { -d } else { d };
            if dist >= margin || deepest.is_some_and(|b| b.dist <= dist) {
                continue;
            }
            let v_w = (x_wo * Point3::from(from_vector(v_o))).coords;
            if excluded(&v_w) {
                continue;
            }
            // Outward normal of the shape at the projection (towards the vertex when outside).
            let n_s = if proj.is_inside {
                offset / d
            } else {
                -offset / d
            };
            deepest = Some(MeshHit {
                dist,
                point: (x_wo * Point3::from(from_vector(pose_os.transform_point(proj.point))))
                    .coords,
                normal: x_ws.rotation * from_vector(n_s),
            });
        }
    }
    out.extend(deepest);
}

/// The first triangle (outside `exclude`) that `shape` at `X_WS` penetrates
/// deeper than `tolerance` (m), by exact contact queries on the triangles whose
/// box in the shape frame meets the shape's; its depth.
pub(crate) fn exact_depth_beyond(
    shape: &dyn Shape,
    x_ws: &Isometry3<f64>,
    object: &ObjectMesh,
    x_wo: &Isometry3<f64>,
    tolerance: f64,
    exclude: Exclusion,
) -> Option<f64> {
    let x_os = x_wo.inverse() * x_ws;
    let pose_os = to_pose(&x_os);
    let mesh = object.trimesh();
    let local_box = shape.compute_local_aabb();
    let search = shape.compute_aabb(&pose_os);
    let excluded_centre = exclude.map(|(c, r)| {
        let local = x_wo.inverse_transform_point(&Point3::from(c)).coords;
        (to_vector(&local), r)
    });
    let identity = Pose::identity();
    for tri_id in mesh.bvh().intersect_aabb(&search) {
        let tri = mesh.triangle(tri_id);
        let corners = [tri.a, tri.b, tri.c].map(|p| pose_os.inverse_transform_point(p));
        let tri_box = parry3d_f64::bounding_volume::Aabb::from_points(corners);
        if !tri_box.intersects(&local_box) {
            continue;
        }
        if let Some((c, r)) = excluded_centre {
            if (tri.project_local_point(c, false).point - c).length() < r {
                continue;
            }
        }
        if let Ok(Some(hit)) = contact(&pose_os, shape, &identity, &tri, 0.0) {
            if -hit.dist > tolerance {
                return Some(-hit.dist);
            }
        }
    }
    None
}

/// World poses and boxes of every shape of `model` at link poses `X_WL`.
pub(crate) fn shape_frames(
    model: &HandCollision,
    x_wl: &[Isometry3<f64>],
) -> (Vec<Pose>, Vec<parry3d_f64::bounding_volume::Aabb>) {
    model
        .shapes()
        .iter()
        .map(|s| {
            let pose = to_pose(&s.world_pose(x_wl));
            let aabb = s.shape.compute_aabb(&pose);
            (pose, aabb)
        })
        .unzip()
}

/// The penetration depth (m) and a world witness point between links `a` and
/// `b`, when deeper than `tolerance`, with shape poses and boxes from
/// [`shape_frames`].
pub(crate) fn link_pair_depth(
    model: &HandCollision,
    a: usize,
    b: usize,
    frames: &(Vec<Pose>, Vec<parry3d_f64::bounding_volume::Aabb>),
    tolerance: f64,
) -> Option<(f64, Vector3<f64>)> {
    let (poses, boxes) = frames;
    let mut deepest: Option<(f64, Vector3<f64>)> = None;
    for &sa in model.link_shapes(a) {
        for &sb in model.link_shapes(b) {
            if !boxes[sa].intersects(&boxes[sb]) {
                continue;
            }
            let (shape_a, shape_b) = (&model.shapes()[sa].shape, &model.shapes()[sb].shape);
            if let Ok(Some(c)) = contact(&poses[sa], &**shape_a, &poses[sb], &**shape_b, 0.0) {
                let depth = -c.dist;
                if depth > tolerance && deepest.is_none_or(|(d, _)| depth > d) {
                    deepest = Some((depth, from_vector(c.point1)));
                }
            }
        }
    }
    deepest
}
