//! Contact queries on parry shapes: a hand shape against an object mesh
//! (triangle by triangle inside the shape's box, so that triangles near an
//! intended contact can be left out), and two links against each other.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::{contact, PointQuery};
use parry3d_f64::shape::Shape;

use super::convert::{from_vector, to_pose, to_vector};
use super::hand_shapes::{HandCollision, LinkShape};
use super::object::ObjectMesh;

/// A ball of the world (centre in m, radius in m) whose triangles are left out.
pub(crate) type Exclusion = Option<(Vector3<f64>, f64)>;

/// Largest number of cells of one shape tested against the distance grid by
/// [`near_surface_box`]: bounds its cost (a few microseconds) when a shape
/// runs along the surface; the cells left over count as near.
const MAX_CELLS: usize = 64;
/// Cells with a circumradius below this many grid spacings are not split
/// further: the grid's bounds are about two spacings apart near the surface.
const MIN_CELL_SPACINGS: f64 = 2.0;
/// Depth of the cell stack of [`near_surface_box`] (binary splits).
const CELL_STACK: usize = 32;

/// The exclusion ball in the object frame.
fn exclusion_in(x_ow: &Isometry3<f64>, exclude: Exclusion) -> Exclusion {
    exclude.map(|(c, r)| ((x_ow * Point3::from(c)).coords, r))
}

/// True when the shape's bounding sphere is, by the distance grid, further
/// than `margin` (m) from the object's surface and outside it: nothing of the
/// shape can touch the object.
fn bounding_sphere_clear(
    shape: &LinkShape,
    x_os: &Isometry3<f64>,
    object: &ObjectMesh,
    margin: f64,
) -> bool {
    let sphere = shape.shape.compute_local_bounding_sphere();
    let centre_o = (x_os * Point3::from(from_vector(sphere.center()))).coords;
    object
        .grid()
        .lower_exceeds(&centre_o, sphere.radius() + margin)
}

/// The object-frame box holding every part of `shape` (at `X_OS`, local box
/// `local` in its frame) that may come within `margin` (m) of the surface
/// outside the exclusion ball `exclude_o` (object frame); `None` when no part
/// does.
///
/// The shape's box is split in halves along its longest side, depth first; a
/// cell of circumradius `r` around `c` is clear when the grid's lower bound of
/// the signed distance at `c` exceeds `r + margin` (no surface in the grown
/// cell, and the cell outside), and left out when it lies in the exclusion
/// ball. Cells below [`MIN_CELL_SPACINGS`] grid spacings, or beyond
/// [`MAX_CELLS`] tests, are near: their boxes, grown by `margin`, are merged;
/// a cell the grid proves inside the object makes the whole shape's box near.
/// Every triangle that meets the grown shape outside the ball, and every
/// vertex within `margin` of it, is in the box.
pub(crate) fn near_surface_box(
    local: &Aabb,
    x_os: &Isometry3<f64>,
    object: &ObjectMesh,
    margin: f64,
    exclude_o: Exclusion,
) -> Option<Aabb> {
    let grid = object.grid();
    let min_radius = MIN_CELL_SPACINGS * grid.spacing();
    let rotation = x_os.rotation.to_rotation_matrix();
    let abs_rotation = rotation.matrix().abs();
    let mut stack = [(Vector3::zeros(), Vector3::zeros()); CELL_STACK];
    stack[0] = (
        from_vector(local.center()),
        from_vector(local.half_extents()),
    );
    let mut depth = 1;
    let mut tested = 0;
    let mut near: Option<Aabb> = None;
    while depth > 0 {
        depth -= 1;
        let (c_s, half) = stack[depth];
        tested += 1;
        let c_o = (x_os * Point3::from(c_s)).coords;
        let r = half.norm();
        if exclude_o.is_some_and(|(e, er)| (c_o - e).norm() + r < er) {
            continue;
        }
        let (lower, upper) = grid.bounds(&c_o);
        if lower > r + margin {
            continue;
        }
        if upper < -r {
            // The cell is inside the object: the whole shape is near.
            let whole = local.transform_by(&to_pose(x_os)).loosened(margin);
            return Some(near.map_or(whole, |b| b.merged(&whole)));
        }
        if r <= min_radius || tested >= MAX_CELLS || depth + 2 > CELL_STACK {
            let half_o = abs_rotation * half + Vector3::repeat(margin);
            let cell = Aabb::new(to_vector(&(c_o - half_o)), to_vector(&(c_o + half_o)));
            near = Some(near.map_or(cell, |b| b.merged(&cell)));
            continue;
        }
        let axis = half.imax();
        let mut child = half;
        child[axis] *= 0.5;
        let mut step = Vector3::zeros();
        step[axis] = child[axis];
        stack[depth] = (c_s - step, child);
        stack[depth + 1] = (c_s + step, child);
        depth += 2;
    }
    near
}

/// The exact signed distance (m) of the object-frame point `local` when the
/// surface is within `reach` (m) of it or it is inside, with the unit direction
/// from it towards the surface (object frame). Inside needs an oriented mesh.
fn exact_sample(object: &ObjectMesh, local: Vector, reach: f64) -> Option<(f64, Vector3<f64>)> {
    let mesh = object.trimesh();
    let object_box = mesh.local_aabb();
    if !object_box.loosened(reach).contains_local_point(local) {
        return None;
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
        None => return None,
    };
    let to_surface = proj.point - local;
    let d = to_surface.length();
    if d < 1e-12 {
        return None;
    }
    let towards = from_vector(to_surface / d);
    Some(if inside { (-d, -towards) } else { (d, towards) })
}

/// How deep (m) a hand shape penetrates an object beyond `tolerance`, outside
/// `exclude`, with a world witness point; `None` when it does not.
///
/// Decided in steps, cheapest first, by the distance grid: the bounding
/// sphere (clear: no penetration); the sample spheres the grid proves deeper
/// (`ρ − sd` above `tolerance`: the depth reported is the grid's lower bound
/// of it); the [`near_surface_box`] (empty: no penetration). Then exactly:
/// the samples the grid left open, by parry's signed distance; and when no
/// sample is deeper than the tolerance, contact queries on the triangles in
/// the near box ([`exact_depth_beyond`]), which also find object vertices
/// inside the shape.
pub(crate) fn penetration_beyond(
    shape: &LinkShape,
    x_wl: &[Isometry3<f64>],
    object: &ObjectMesh,
    x_wo: &Isometry3<f64>,
    tolerance: f64,
    exclude: Exclusion,
) -> Option<(f64, Vector3<f64>)> {
    let grid = object.grid();
    let x_ow = x_wo.inverse();
    let x_link = x_wl[shape.link];
    let x_ws = shape.world_pose(x_wl);
    let x_os = x_ow * x_ws;
    if bounding_sphere_clear(shape, &x_os, object, 0.0) {
        return None;
    }
    // Samples the grid alone proves deeper than the tolerance: decided.
    let mut deepest: Option<(f64, Vector3<f64>)> = None;
    let mut undecided = false;
    for &(c_l, rho) in &shape.samples {
        let c_w = (x_link * Point3::from(c_l)).coords;
        if exclude.is_some_and(|(c, r)| (c_w - c).norm() < r) {
            continue;
        }
        let (lower, upper) = grid.bounds(&(x_ow * Point3::from(c_w)).coords);
        let depth = rho - upper;
        if depth > tolerance && deepest.is_none_or(|(d, _)| depth > d) {
            deepest = Some((depth, c_w));
        }
        undecided |= rho - lower > tolerance;
    }
    if deepest.is_some() {
        return deepest;
    }
    // Samples the grid leaves open: exact signed distances (before the cell
    // search, which a penetrating sample makes unnecessary).
    for &(c_l, rho) in shape.samples.iter().filter(|_| undecided) {
        let c_w = (x_link * Point3::from(c_l)).coords;
        if exclude.is_some_and(|(c, r)| (c_w - c).norm() < r) {
            continue;
        }
        let local = (x_ow * Point3::from(c_w)).coords;
        if rho - grid.bounds(&local).0 <= tolerance {
            continue;
        }
        if let Some((sd, _)) = exact_sample(object, to_vector(&local), rho) {
            let depth = rho - sd;
            if depth > tolerance && deepest.is_none_or(|(d, _)| depth > d) {
                deepest = Some((depth, c_w));
            }
        }
    }
    if deepest.is_some() {
        return deepest;
    }
    let search = near_surface_box(
        &shape.shape.compute_local_aabb(),
        &x_os,
        object,
        0.0,
        exclusion_in(&x_ow, exclude),
    )?;
    exact_depth_beyond(
        &*shape.shape,
        &x_ws,
        object,
        x_wo,
        tolerance,
        exclude,
        &search,
    )
    .map(|d| (d, (x_ws * Point3::origin()).coords))
}

/// The first triangle (outside `exclude`) in the object-frame box `search`
/// that `shape` at `X_WS` penetrates deeper than `tolerance` (m), by exact
/// contact queries on the triangles whose box in the shape frame meets the
/// shape's; its depth.
pub(crate) fn exact_depth_beyond(
    shape: &dyn Shape,
    x_ws: &Isometry3<f64>,
    object: &ObjectMesh,
    x_wo: &Isometry3<f64>,
    tolerance: f64,
    exclude: Exclusion,
    search: &Aabb,
) -> Option<f64> {
    let x_os = x_wo.inverse() * x_ws;
    let pose_os = to_pose(&x_os);
    let mesh = object.trimesh();
    let local_box = shape.compute_local_aabb();
    let excluded_centre = exclude.map(|(c, r)| {
        let local = x_wo.inverse_transform_point(&Point3::from(c)).coords;
        (to_vector(&local), r)
    });
    let identity = Pose::identity();
    for tri_id in mesh.bvh().intersect_aabb(search) {
        let tri = mesh.triangle(tri_id);
        let corners = [tri.a, tri.b, tri.c].map(|p| pose_os.inverse_transform_point(p));
        let tri_box = Aabb::from_points(corners);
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
) -> (Vec<Pose>, Vec<Aabb>) {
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
    frames: &(Vec<Pose>, Vec<Aabb>),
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
