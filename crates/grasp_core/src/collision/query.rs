//! Contact queries on parry shapes: a hand shape against an object mesh
//! (triangle by triangle inside the shape's box, so that triangles near an
//! intended contact can be left out), and two links against each other.
//!
//! Exact contact queries (parry's GJK/EPA) are skipped where an *overlap
//! bound* proves the penetration depth at most the tolerance `τ`: for convex
//! `A`, `B` and any unit direction `d`, translating `A` by `−w d`, with
//! `w = max_{a∈A} d·a − min_{b∈B} d·b`, separates them, so the depth is at
//! most `max(w, 0)`; a direction with `w ≤ τ` (or the same for `−d`) decides.
//! Support points (or a box holding the shape, which only raises `w`) give
//! `max d·a`. The directions tried are the separating axes of two boxes (and
//! of a box and a triangle), for which the smallest `w` is the depth: for
//! boxes the bound skips exactly the pairs no deeper than `τ`.

use nalgebra::{Isometry3, Point3, Rotation3, Vector3};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::math::{Matrix, Pose, Vector};
use parry3d_f64::query::contact::contact_support_map_support_map;
use parry3d_f64::query::{contact, Contact, PointQuery};
use parry3d_f64::shape::{Cuboid, Cylinder, Shape, SupportMap};

use super::convert::{from_vector, to_pose, to_vector};
use super::hand_shapes::{support_of, HandCollision, LinkShape};
use super::hull_support::HullSupport;
use super::object::ObjectMesh;
use super::scene::CollisionDepth;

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
    let sphere = &shape.local_sphere;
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
        let c_o = rotation * c_s + x_os.translation.vector;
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
/// `exclude`, with a world witness point; `None` when it does not. With
/// [`CollisionDepth::First`] the depth is that of the first evidence, with
/// [`CollisionDepth::Deepest`] the deepest; whether there is one is the same.
///
/// Decided in steps, cheapest first, by the distance grid: the bounding
/// sphere (clear: no penetration); the sample spheres the grid proves deeper
/// (`ρ − sd` above `tolerance`: with [`CollisionDepth::First`] the depth returned is
/// the grid's lower bound of it). Then exactly: the samples the grid left
/// open, by parry's signed distance. When no sample is deeper than the
/// tolerance (with [`CollisionDepth::Deepest`], always), triangles: none when the BVH
/// has no triangle box meeting the shape's box, none outside the
/// [`near_surface_box`] (empty: no penetration), and of those in it, contact
/// queries on the triangles that a separating-direction bound leaves open
/// ([`exact_depth_beyond`]), which also find object vertices inside the shape.
pub(crate) fn penetration_beyond(
    shape: &LinkShape,
    x_wl: &[Isometry3<f64>],
    object: &ObjectMesh,
    x_wo: &Isometry3<f64>,
    tolerance: f64,
    exclude: Exclusion,
    reported: CollisionDepth,
) -> Option<(f64, Vector3<f64>)> {
    let grid = object.grid();
    let at = Placed::new(shape, x_wl, x_wo, exclude);
    if bounding_sphere_clear(shape, &at.x_os, object, 0.0) || at.inside_exclusion(shape) {
        return None;
    }
    let first = reported == CollisionDepth::First;
    // Samples the grid alone proves deeper than the tolerance: decided.
    let GridSamples {
        mut deepest,
        undecided,
        open,
    } = at.grid_samples(shape, object, tolerance);
    if first && deepest.is_some() {
        return deepest;
    }
    // Samples the grid leaves open: exact signed distances (before the cell
    // search, which a penetrating sample makes unnecessary for the first
    // evidence). The grid's lower bound of the signed distance bounds a
    // sample's depth: one that cannot pass the deepest so far is skipped.
    for (i, &(c_l, rho)) in shape.samples.iter().enumerate().filter(|_| undecided) {
        if i < 64 && open & (1 << i) == 0 {
            continue;
        }
        let local = at.r_ol * c_l + at.t_ol;
        // The first 64 have passed these tests against the tolerance (`open`).
        if i >= 64 && at.excluded(&local) {
            continue;
        }
        if (i >= 64 || deepest.is_some())
            && rho - grid.bounds(&local).0 <= deepest.map_or(tolerance, |(d, _)| d)
        {
            continue;
        }
        if let Some((sd, _)) = exact_sample(object, to_vector(&local), rho) {
            let depth = rho - sd;
            if depth > tolerance && deepest.is_none_or(|(d, _)| depth > d) {
                deepest = Some((depth, (at.x_link * Point3::from(c_l)).coords));
            }
        }
    }
    if first && deepest.is_some() {
        return deepest;
    }
    // No triangle in the shape's box (the shape is in a hole of the object's
    // box, or in the object without crossing its surface, which the samples
    // decide): no triangle is penetrated, without the cell search.
    if mesh_box_is_empty(object, &link_shape_aabb(shape, &to_pose(&at.x_os))) {
        return deepest;
    }
    let Some(search) = near_surface_box(&shape.local_box, &at.x_os, object, 0.0, at.exclude_o)
    else {
        return deepest;
    };
    // Only a triangle deeper than the samples can raise the depth.
    let floor = deepest.map_or(tolerance, |(d, _)| d);
    match exact_depth_beyond(
        shape, &at.x_ws, object, x_wo, floor, exclude, &search, reported,
    ) {
        Some(d) => Some((d, (at.x_ws * Point3::origin()).coords)),
        None => deepest,
    }
}

/// A hand shape placed against an object: its link's and its own world
/// poses, its pose in the object frame, the link-to-object rotation and
/// translation of its sample centres, and the exclusion ball in the object
/// frame (distances are the same in both frames).
struct Placed {
    x_link: Isometry3<f64>,
    x_ws: Isometry3<f64>,
    x_os: Isometry3<f64>,
    r_ol: Rotation3<f64>,
    t_ol: Vector3<f64>,
    exclude_o: Exclusion,
}

/// What the distance grid decides of a shape's samples outside the
/// exclusion: the deepest it proves beyond the tolerance (`ρ − upper`, with
/// a world witness point), and those it leaves open (`ρ − lower` above the
/// tolerance): whether any is, and a bit for each of the first 64.
struct GridSamples {
    deepest: Option<(f64, Vector3<f64>)>,
    undecided: bool,
    open: u64,
}

impl Placed {
    fn new(
        shape: &LinkShape,
        x_wl: &[Isometry3<f64>],
        x_wo: &Isometry3<f64>,
        exclude: Exclusion,
    ) -> Self {
        let x_ow = x_wo.inverse();
        let x_link = x_wl[shape.link];
        let x_ws = shape.world_pose(x_wl);
        let x_ol = x_ow * x_link;
        Self {
            x_link,
            x_ws,
            x_os: x_ow * x_ws,
            r_ol: x_ol.rotation.to_rotation_matrix(),
            t_ol: x_ol.translation.vector,
            exclude_o: exclusion_in(&x_ow, exclude),
        }
    }

    /// True when the shape's bounding sphere lies inside the exclusion ball: its
    /// samples, and every triangle that can meet it (a point of it within the
    /// sphere, so within the ball of the contact), are the intended contact.
    fn inside_exclusion(&self, shape: &LinkShape) -> bool {
        let sphere = &shape.local_sphere;
        let centre_o = (self.x_os * Point3::from(from_vector(sphere.center()))).coords;
        self.exclude_o
            .is_some_and(|(c, r)| (centre_o - c).norm() + sphere.radius() < r)
    }

    /// True when the object-frame point `local` is inside the exclusion ball.
    fn excluded(&self, local: &Vector3<f64>) -> bool {
        self.exclude_o.is_some_and(|(c, r)| (local - c).norm() < r)
    }

    /// The grid's verdict on the samples of `shape` (placed here) in `object`.
    fn grid_samples(&self, shape: &LinkShape, object: &ObjectMesh, tolerance: f64) -> GridSamples {
        let grid = object.grid();
        let mut found = GridSamples {
            deepest: None,
            undecided: false,
            open: 0,
        };
        for (i, &(c_l, rho)) in shape.samples.iter().enumerate() {
            let local = self.r_ol * c_l + self.t_ol;
            if self.excluded(&local) {
                continue;
            }
            let (lower, upper) = grid.bounds(&local);
            let depth = rho - upper;
            if depth > tolerance && found.deepest.is_none_or(|(d, _)| depth > d) {
                found.deepest = Some((depth, (self.x_link * Point3::from(c_l)).coords));
            }
            if rho - lower > tolerance {
                found.undecided = true;
                if i < 64 {
                    found.open |= 1 << i;
                }
            }
        }
        found
    }
}

/// The deepest penetration (m) of `shape` into `object` that the distance
/// grid alone proves (its samples' `ρ − upper`, outside `exclude`), 0 when it
/// proves none deeper than `tolerance`: the grid step of [`penetration_beyond`]
/// (the same [`Placed::grid_samples`]), which reports it when its samples
/// decide, so never more than the check's depth.
pub(crate) fn proven_depth(
    shape: &LinkShape,
    x_wl: &[Isometry3<f64>],
    object: &ObjectMesh,
    x_wo: &Isometry3<f64>,
    tolerance: f64,
    exclude: Exclusion,
) -> f64 {
    let at = Placed::new(shape, x_wl, x_wo, exclude);
    if bounding_sphere_clear(shape, &at.x_os, object, 0.0) {
        return 0.0;
    }
    at.grid_samples(shape, object, tolerance)
        .deepest
        .map_or(0.0, |(depth, _)| depth)
}

/// True when no triangle's box of `object` meets the object-frame box `aabb`.
fn mesh_box_is_empty(object: &ObjectMesh, aabb: &Aabb) -> bool {
    object.trimesh().bvh().intersect_aabb(aabb).next().is_none()
}

/// How deep (m) the link shape at `X_WS` penetrates the triangles (outside
/// `exclude`) in the object-frame box `search` beyond `tolerance`: the first
/// such triangle's depth with [`CollisionDepth::First`], the deepest with
/// [`CollisionDepth::Deepest`]. A triangle whose bounding ball lies in the exclusion
/// ball, or misses the shape's box or (for a primitive) the shape, is skipped
/// before it is read; the others get exact contact queries when the overlap
/// bound ([`overlap_at_most`]: the shape's box shrunk by the threshold, the
/// triangle's normal and the cross products of its edges with the shape's
/// axes) does not prove them at most as deep as the threshold: `tolerance`,
/// and for the deepest, the deepest triangle so far.
#[allow(clippy::too_many_arguments)]
pub(crate) fn exact_depth_beyond(
    link_shape: &LinkShape,
    x_ws: &Isometry3<f64>,
    object: &ObjectMesh,
    x_wo: &Isometry3<f64>,
    tolerance: f64,
    exclude: Exclusion,
    search: &Aabb,
    reported: CollisionDepth,
) -> Option<f64> {
    let shape = &*link_shape.shape;
    let support = link_shape.support_map();
    let x_os = x_wo.inverse() * x_ws;
    let pose_os = to_pose(&x_os);
    let mesh = object.trimesh();
    let local_box = link_shape.local_box;
    let excluded_centre = exclude.map(|(c, r)| {
        let local = x_wo.inverse_transform_point(&Point3::from(c)).coords;
        (to_vector(&local), r)
    });
    let identity = Pose::identity();
    // Object to shape frame: `R_OSᵀ (p − t_OS)`, by a matrix.
    let r_so = Matrix::from_quat(pose_os.rotation).transpose();
    let t_os = pose_os.translation;
    let primitive = is_primitive(shape);
    let cylinder = shape.as_shape::<Cylinder>().is_some();
    // Depths up to this one cannot be reported (or raise the deepest).
    let mut threshold = tolerance;
    let mut deepest = None;
    for tri_id in mesh.bvh().intersect_aabb(search) {
        // A triangle whose ball lies in the exclusion ball is left out, and
        // one whose ball misses the shape cannot penetrate it.
        let (centre_o, radius) = object.triangle_ball(tri_id);
        if excluded_centre.is_some_and(|(c, r)| (centre_o - c).length() + radius < r) {
            continue;
        }
        let centre = r_so * (centre_o - t_os);
        if local_box.distance_to_local_point(centre, true) >= radius
            || (primitive && shape.distance_to_local_point(centre, true) >= radius)
        {
            continue;
        }
        let tri = mesh.triangle(tri_id);
        let corners = [tri.a, tri.b, tri.c].map(|p| r_so * (p - t_os));
        if overlap_at_most(&local_box, support, cylinder, &corners, threshold) {
            continue;
        }
        if let Some((c, r)) = excluded_centre {
            if (tri.project_local_point(c, false).point - c).length() < r {
                continue;
            }
        }
        let depth = if let Some(cuboid) = shape.as_shape::<Cuboid>() {
            // Exact for a box (parry's EPA can fall short of the depth).
            box_triangle_depth(cuboid.half_extents, &corners)
        } else {
            let hull = link_shape.hull_support.as_ref();
            match shape_contact(&pose_os, shape, hull, &identity, &tri, None) {
                Some(hit) => -hit.dist,
                None => continue,
            }
        };
        if depth > threshold {
            if reported == CollisionDepth::First {
                return Some(depth);
            }
            threshold = depth;
            deepest = Some(depth);
        }
    }
    deepest
}

/// Parry's contact query (no prediction) of shape `a` at `pose_a` and `b` at
/// `pose_b` (world; the contact too), where a large hull given its
/// hill-climbing support map (`hull_a`, `hull_b`) has it in place of parry's
/// vertex scan: GJK/EPA on the support maps, as parry does for such shapes.
fn shape_contact(
    pose_a: &Pose,
    a: &dyn Shape,
    hull_a: Option<&HullSupport>,
    pose_b: &Pose,
    b: &dyn Shape,
    hull_b: Option<&HullSupport>,
) -> Option<Contact> {
    match (
        hull_a.is_some() || hull_b.is_some(),
        support_of(hull_a, a),
        support_of(hull_b, b),
    ) {
        (true, Some(sa), Some(sb)) => {
            let mut c = contact_support_map_support_map(&pose_a.inv_mul(pose_b), sa, sb, 0.0)?;
            c.transform_by_mut(pose_a, pose_b);
            Some(c)
        }
        _ => contact(pose_a, a, pose_b, b, 0.0).ok().flatten(),
    }
}

/// True for the shapes whose distance to a point parry computes in closed
/// form (balls, boxes, capsules, cylinders), not by an iterative search.
fn is_primitive(shape: &dyn Shape) -> bool {
    shape.as_ball().is_some()
        || shape.as_cuboid().is_some()
        || shape.as_capsule().is_some()
        || shape.as_cylinder().is_some()
}

/// The penetration depth (m) of the triangle `corners` and the box of half
/// sizes `half` centred at the origin (both in the box's frame), 0 when they
/// are apart: the smallest overlap over the separating axes of box and
/// triangle (the box's axes, the triangle's normal, and the cross products of
/// its edges with the box's axes), which for two convex polytopes is the
/// shortest translation that separates them.
pub(crate) fn box_triangle_depth(half: Vector, corners: &[Vector; 3]) -> f64 {
    let [a, b, c] = *corners;
    let mut depth = f64::INFINITY;
    let mut along = |d: Vector| {
        let length = d.length();
        if length.is_nan() || length <= 1e-12 {
            return;
        }
        let d = d / length;
        let reach = d.abs().dot(half);
        let p = [d.dot(a), d.dot(b), d.dot(c)];
        let (low, high) = (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]));
        depth = depth.min((reach - low).min(high + reach));
    };
    for axis in [Vector::X, Vector::Y, Vector::Z] {
        along(axis);
    }
    let edges = [b - a, c - b, a - c];
    along(edges[0].cross(edges[1]));
    for e in edges {
        for axis in [Vector::X, Vector::Y, Vector::Z] {
            along(e.cross(axis));
        }
    }
    depth.max(0.0)
}

/// True when the triangle `corners` (shape frame) provably overlaps the convex
/// shape with local box `local_box` (and support map `support`, when it has
/// one) by at most `tolerance` (m), so that their penetration depth is at
/// most `tolerance`.
///
/// For any unit direction `d`, translating the shape by `−w(d) d`, with the
/// overlap `w(d) = max_{s∈S} d·s − min_{t∈T} d·t`, leaves shape and triangle
/// on either side of a plane (and likewise for `−d`): the penetration depth
/// (the shortest separating translation) is at most `max(min(w(d), w(−d)), 0)`.
/// The directions tried are the shape frame's axes (`max d·s` bounded by the
/// local box, so `w` only grows), then with the support map the triangle's
/// normal and the cross products of its edges with the axes. For a box these
/// are all the separating axes of box and triangle, whose smallest overlap is
/// the penetration depth: the test is then exact. For a cylinder (`cylinder`:
/// parry's, round about its local `y`) the directions from the axis out
/// through each corner follow: a corner in the curved side is decided along
/// its own radius, which the box's axes miss (on the DLR hand against the
/// YCB mug, they decide 73 % of the triangles the other directions leave to
/// parry's EPA).
fn overlap_at_most(
    local_box: &Aabb,
    support: Option<&dyn SupportMap>,
    cylinder: bool,
    corners: &[Vector; 3],
    tolerance: f64,
) -> bool {
    let [a, b, c] = *corners;
    let lo = a.min(b).min(c);
    let hi = a.max(b).max(c);
    if (lo - local_box.maxs).max_element() >= -tolerance
        || (local_box.mins - hi).max_element() >= -tolerance
    {
        return true;
    }
    let Some(support) = support else {
        return false;
    };
    let within = |d: Vector| {
        let length = d.length();
        if length.is_nan() || length <= 0.0 {
            return false;
        }
        let along = [d.dot(a), d.dot(b), d.dot(c)];
        let (low, high) = (
            along[0].min(along[1]).min(along[2]),
            along[0].max(along[1]).max(along[2]),
        );
        let allowed = tolerance * length;
        d.dot(support.local_support_point(d)) - low <= allowed
            || high - d.dot(support.local_support_point(-d)) <= allowed
    };
    let edges = [b - a, c - b, a - c];
    within(edges[0].cross(edges[1]))
        || edges.iter().any(|e| {
            within(Vector::new(0.0, e.z, -e.y))
                || within(Vector::new(-e.z, 0.0, e.x))
                || within(Vector::new(e.y, -e.x, 0.0))
        })
        || (cylinder && corners.iter().any(|p| within(Vector::new(p.x, 0.0, p.z))))
}

/// True when the convex shapes `a` at `pose_a` and `b` at `pose_b` (world)
/// provably penetrate each other by at most `tolerance` (m), by the overlap
/// bound of [`overlap_at_most`] along the line between their origins, the
/// axes of either and the cross products of an axis of each (all the
/// separating axes of two boxes: exact for them). `false` for a shape without
/// a support map.
fn pair_overlap_at_most(
    pose_a: &Pose,
    a: Option<&dyn SupportMap>,
    pose_b: &Pose,
    b: Option<&dyn SupportMap>,
    tolerance: f64,
) -> bool {
    let (Some(support_a), Some(support_b)) = (a, b) else {
        return false;
    };
    // In the frame of `a`.
    let ab = pose_a.inv_mul(pose_b);
    let within = |d: Vector| {
        let length = d.length();
        if length.is_nan() || length <= 0.0 {
            return false;
        }
        let d_b = ab.inverse_transform_vector(d);
        let offset = d.dot(ab.translation);
        let a_max = d.dot(support_a.local_support_point(d));
        let a_min = d.dot(support_a.local_support_point(-d));
        let b_max = offset + d_b.dot(support_b.local_support_point(d_b));
        let b_min = offset + d_b.dot(support_b.local_support_point(-d_b));
        let allowed = tolerance * length;
        a_max - b_min <= allowed || b_max - a_min <= allowed
    };
    let axes = [Vector::X, Vector::Y, Vector::Z];
    let axes_b = axes.map(|e| ab.transform_vector(e));
    within(ab.translation)
        || axes.into_iter().any(within)
        || axes_b.into_iter().any(within)
        || axes
            .iter()
            .any(|e| axes_b.iter().any(|f| within(e.cross(*f))))
}

/// The box of `shape` at `pose`: parry's, but for a cylinder (axis `a`, unit,
/// half height `l`, radius `r`) in closed form, `l |a_i| + r √(1 − a_i²)`
/// about its centre along each world axis `i` (parry takes six support
/// points).
pub(crate) fn shape_aabb(shape: &dyn Shape, pose: &Pose) -> Aabb {
    match shape.as_shape::<Cylinder>() {
        Some(cylinder) => {
            let axis = pose.rotation * Vector::Y;
            let radial = (Vector::ONE - axis * axis).max(Vector::ZERO);
            let half = axis.abs() * cylinder.half_height
                + Vector::new(radial.x.sqrt(), radial.y.sqrt(), radial.z.sqrt()) * cylinder.radius;
            Aabb::new(pose.translation - half, pose.translation + half)
        }
        None => shape.compute_aabb(pose),
    }
}

/// The box of the link shape `shape` at `pose` ([`shape_aabb`]), for a large
/// hull from its hill-climbing support map: along each world axis `e`, the
/// support points along `±R_WSᵀ e` are the hull's extreme vertices, where
/// parry transforms and compares every vertex.
pub(crate) fn link_shape_aabb(shape: &LinkShape, pose: &Pose) -> Aabb {
    match &shape.hull_support {
        Some(hull) => hull_aabb(hull, pose),
        None => shape_aabb(&*shape.shape, pose),
    }
}

/// The box of the hull of `hull` at `pose`, from its extreme vertices.
fn hull_aabb(hull: &HullSupport, pose: &Pose) -> Aabb {
    let rotation = Matrix::from_quat(pose.rotation);
    let (mut mins, mut maxs) = (Vector::ZERO, Vector::ZERO);
    for axis in 0..3 {
        let along = rotation.row(axis);
        mins[axis] = (pose * hull.local_support_point(-along))[axis];
        maxs[axis] = (pose * hull.local_support_point(along))[axis];
    }
    Aabb::new(mins, maxs)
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
            let aabb = link_shape_aabb(s, &pose);
            (pose, aabb)
        })
        .unzip()
}

/// The penetration depth (m) and a world witness point between links `a` and
/// `b`, when deeper than `tolerance`, with shape poses and boxes from
/// [`shape_frames`]: parry's contact query on the pairs of shapes whose boxes
/// meet and that [`pair_overlap_at_most`] leaves open.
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
            let (link_a, link_b) = (&model.shapes()[sa], &model.shapes()[sb]);
            let (shape_a, shape_b) = (&link_a.shape, &link_b.shape);
            if pair_overlap_at_most(
                &poses[sa],
                link_a.support_map(),
                &poses[sb],
                link_b.support_map(),
                tolerance,
            ) {
                continue;
            }
            if let Some(c) = shape_contact(
                &poses[sa],
                &**shape_a,
                link_a.hull_support.as_ref(),
                &poses[sb],
                &**shape_b,
                link_b.hull_support.as_ref(),
            ) {
                let depth = -c.dist;
                if depth > tolerance && deepest.is_none_or(|(d, _)| depth > d) {
                    deepest = Some((depth, from_vector(c.point1)));
                }
            }
        }
    }
    deepest
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::test_shapes::spiral_points;
    use parry3d_f64::math::Rot3;
    use parry3d_f64::shape::{Ball, Capsule, ConvexPolyhedron, Cuboid, Cylinder, Triangle};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The shapes of the hand's collision models, a few centimetres across.
    fn shapes() -> Vec<Box<dyn Shape>> {
        let hull: Vec<Vector> = [
            (0.0, 0.0, 0.0),
            (0.02, 0.0, 0.001),
            (0.0, 0.015, 0.0),
            (0.003, 0.002, 0.012),
            (0.018, 0.014, 0.009),
            (0.01, -0.004, 0.006),
        ]
        .iter()
        .map(|&(x, y, z)| Vector::new(x, y, z))
        .collect();
        vec![
            Box::new(Cuboid::new(Vector::new(0.012, 0.004, 0.008))),
            Box::new(Cylinder::new(0.015, 0.007)),
            Box::new(Ball::new(0.009)),
            Box::new(Capsule::new(
                Vector::new(-0.01, 0.0, 0.002),
                Vector::new(0.012, 0.003, 0.0),
                0.006,
            )),
            Box::new(ConvexPolyhedron::from_convex_hull(&hull).expect("a hull")),
        ]
    }

    /// The hull of 600 points on the ellipsoid of semi-axes 2, 1.2 and 0.8 cm, as parry's
    /// shape and as the hill-climbing support map of its vertices.
    fn large_hull() -> (ConvexPolyhedron, HullSupport) {
        let cloud: Vec<Vector> = spiral_points(600, Vector3::new(0.02, 0.012, 0.008))
            .iter()
            .map(to_vector)
            .collect();
        let hull = ConvexPolyhedron::from_convex_hull(&cloud).expect("a hull");
        let (points, faces) = hull.to_trimesh();
        let vertices: Vec<Vector3<f64>> = points.iter().map(|p| from_vector(*p)).collect();
        let climbing = HullSupport::new(&vertices, &faces).expect("a large hull");
        (hull, climbing)
    }

    /// With a large hull's hill-climbing support map, the contact query finds
    /// parry's depths (its vertex scan) against boxes, cylinders, balls,
    /// capsules, another hull and triangles, at random poses where they meet
    /// (to 0.1 µm), and no contact where parry finds none.
    #[test]
    fn hull_contacts_by_climbing_match_parrys() {
        let mut rng = ChaCha8Rng::seed_from_u64(29);
        let (hull, climbing) = large_hull();
        let mut others = shapes();
        others.push(Box::new(hull.clone()));
        others.push(Box::new(Triangle::new(
            Vector::new(-0.02, -0.01, 0.0),
            Vector::new(0.02, -0.012, 0.001),
            Vector::new(0.0, 0.02, -0.002),
        )));
        let mut unit = || rng.random_range(-1.0..1.0);
        let mut met = 0;
        for k in 0..3000 {
            let other = &*others[k % others.len()];
            let pose_b = Pose::from_parts(
                Vector::new(unit(), unit(), unit()) * 0.025,
                Rot3::from_scaled_axis(Vector::new(unit(), unit(), unit()) * 3.0),
            );
            let pose_a = Pose::from_parts(
                Vector::new(unit(), unit(), unit()) * 0.01,
                Rot3::from_scaled_axis(Vector::new(unit(), unit(), unit()) * 3.0),
            );
            let parrys = contact(&pose_a, &hull, &pose_b, other, 0.0).expect("supported");
            let ours = shape_contact(&pose_a, &hull, Some(&climbing), &pose_b, other, None);
            match (parrys, ours) {
                (Some(p), Some(o)) => {
                    // EPA stops within its own tolerance: ties between
                    // support points it meets can move the depth by ~1e-9 m.
                    assert!(
                        (p.dist - o.dist).abs() < 1e-7,
                        "{k}: {} vs {}",
                        p.dist,
                        o.dist
                    );
                    met += 1;
                }
                (None, None) => {}
                (p, o) => panic!("{k}: parry {p:?}, climbing {o:?}"),
            }
        }
        assert!(met > 1000, "only {met} pairs met");
    }

    /// Wherever the pair bound skips two shapes, they penetrate no deeper
    /// than the tolerance by two lower bounds: parry's contact query (EPA) and
    /// the deepest point in both (the smaller of its depths in either). For
    /// two boxes, a pair kept has overlaps above the tolerance along many
    /// directions: the bound is exact.
    #[test]
    fn pair_bound_skips_no_pair_deeper_than_the_tolerance() {
        let tolerance = 1e-3;
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let dirs = directions(4000);
        let all = shapes();
        let lattice: Vec<Vector> = (0..7 * 7 * 7)
            .map(|i| {
                let f = |k: usize| f64::from(u32::try_from(k % 7).unwrap_or(0)) / 6.0;
                Vector::new(f(i), f(i / 7), f(i / 49))
            })
            .collect();
        for (ia, a) in all.iter().enumerate() {
            for (ib, b) in all.iter().enumerate() {
                let (mut skipped, mut deeper) = (0, 0);
                for _ in 0..1500 {
                    let mut unit = || rng.random_range(-1.0..1.0);
                    let pose =
                        |t: Vector, r: Vector| Pose::from_parts(t, Rot3::from_scaled_axis(r));
                    let pose_a = pose(
                        Vector::new(unit(), unit(), unit()) * 0.01,
                        Vector::new(unit(), unit(), unit()) * 3.0,
                    );
                    let pose_b = pose(
                        Vector::new(unit(), unit(), unit()) * 0.02,
                        Vector::new(unit(), unit(), unit()) * 3.0,
                    );
                    let epa = match contact(&pose_a, &**a, &pose_b, &**b, 0.0) {
                        Ok(Some(hit)) => -hit.dist,
                        _ => 0.0,
                    };
                    let box_b = b.compute_local_aabb();
                    let mut inside: f64 = 0.0;
                    for f in &lattice {
                        let p_b = box_b.mins + (box_b.maxs - box_b.mins) * *f;
                        let in_b = b.project_local_point(p_b, false);
                        if !in_b.is_inside {
                            continue;
                        }
                        let p_a = pose_a.inverse_transform_point(pose_b.transform_point(p_b));
                        let in_a = a.project_local_point(p_a, false);
                        if in_a.is_inside {
                            let depth =
                                (in_a.point - p_a).length().min((in_b.point - p_b).length());
                            inside = inside.max(depth);
                        }
                    }
                    let lower = epa.max(inside);
                    let skip = pair_overlap_at_most(
                        &pose_a,
                        a.as_support_map(),
                        &pose_b,
                        b.as_support_map(),
                        tolerance,
                    );
                    assert!(
                        !skip || lower <= tolerance + 1e-9,
                        "shapes {ia} {ib}: skipped a pair {:.3} mm deep",
                        lower * 1e3
                    );
                    if ia == 0 && ib == 0 && !skip {
                        let ab = pose_a.inv_mul(&pose_b);
                        let (sa, sb) = (
                            a.as_support_map().expect("a support map"),
                            b.as_support_map().expect("a support map"),
                        );
                        let upper = dirs
                            .iter()
                            .map(|&d| {
                                let d_b = ab.inverse_transform_vector(d);
                                let offset = d.dot(ab.translation);
                                let a_max = d.dot(sa.local_support_point(d));
                                let a_min = d.dot(sa.local_support_point(-d));
                                let b_max = offset + d_b.dot(sb.local_support_point(d_b));
                                let b_min = offset + d_b.dot(sb.local_support_point(-d_b));
                                (a_max - b_min).min(b_max - a_min)
                            })
                            .fold(f64::INFINITY, f64::min);
                        assert!(
                            upper > tolerance - 1e-9,
                            "boxes: kept a pair at most {:.3} mm deep",
                            upper * 1e3
                        );
                    }
                    skipped += usize::from(skip);
                    deeper += usize::from(lower > tolerance);
                }
                assert!(
                    skipped > 100 && deeper > 100,
                    "shapes {ia} {ib}: {skipped} skipped, {deeper} deeper"
                );
            }
        }
    }

    /// The closed-form box of a cylinder is parry's (up to rounding).
    #[test]
    fn cylinder_box_is_parrys() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let cylinder = Cylinder::new(0.015, 0.007);
        for _ in 0..200 {
            let mut unit = || rng.random_range(-1.0..1.0);
            let pose = Pose::from_parts(
                Vector::new(unit(), unit(), unit()) * 0.1,
                Rot3::from_scaled_axis(Vector::new(unit(), unit(), unit()) * 3.0),
            );
            let ours = shape_aabb(&cylinder, &pose);
            let parrys = cylinder.compute_aabb(&pose);
            assert!((ours.mins - parrys.mins).abs().max_element() < 1e-12);
            assert!((ours.maxs - parrys.maxs).abs().max_element() < 1e-12);
        }
    }

    /// Unit directions spread over the sphere (a Fibonacci lattice).
    /// The deepest of 45 points spread over the triangle `corners` inside
    /// `shape` (its distance to the surface; 0 when none is inside): a lower
    /// bound of their penetration depth.
    fn deepest_inside(shape: &dyn Shape, corners: &[Vector; 3]) -> f64 {
        let mut inside: f64 = 0.0;
        for i in 0..=8 {
            for j in 0..=8 - i {
                let (u, v) = (f64::from(i) / 8.0, f64::from(j) / 8.0);
                let p = corners[0] * (1.0 - u - v) + corners[1] * u + corners[2] * v;
                let proj = shape.project_local_point(p, false);
                if proj.is_inside {
                    inside = inside.max((proj.point - p).length());
                }
            }
        }
        inside
    }

    /// The smallest overlap of the shape with support map `support` and the
    /// triangle `corners` along the unit directions `dirs`: an upper bound of
    /// their penetration depth (negative when one direction separates them).
    fn smallest_overlap(dirs: &[Vector], support: &dyn SupportMap, corners: &[Vector; 3]) -> f64 {
        dirs.iter()
            .map(|&d| {
                let along = corners.map(|p| d.dot(p));
                let low = along[0].min(along[1]).min(along[2]);
                let high = along[0].max(along[1]).max(along[2]);
                (d.dot(support.local_support_point(d)) - low)
                    .min(high - d.dot(support.local_support_point(-d)))
            })
            .fold(f64::INFINITY, f64::min)
    }

    fn directions(n: usize) -> Vec<Vector> {
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let r = (1.0 - z * z).sqrt();
                let phi = golden * i as f64;
                Vector::new(r * phi.cos(), r * phi.sin(), z)
            })
            .collect()
    }

    /// Wherever the overlap bound skips a triangle, the penetration depth is
    /// no deeper than the tolerance by two lower bounds of it: parry's contact
    /// query (EPA, which stays inside the Minkowski difference) and the
    /// deepest point of the triangle in the shape. For a box, a triangle kept
    /// has overlaps above the tolerance along many directions (the smallest
    /// is an upper bound of the depth): the bound is exact.
    #[test]
    fn overlap_bound_skips_no_triangle_deeper_than_the_tolerance() {
        let tolerance = 1e-3;
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let identity = Pose::identity();
        let dirs = directions(4000);
        for (si, shape) in shapes().iter().enumerate() {
            let support = shape.as_support_map().expect("a support map");
            let local_box = shape.compute_local_aabb().loosened(0.004);
            let (mut skipped, mut deeper) = (0, 0);
            for _ in 0..4000 {
                let mut point = |lo: Vector, hi: Vector| {
                    Vector::new(
                        rng.random_range(lo.x..hi.x),
                        rng.random_range(lo.y..hi.y),
                        rng.random_range(lo.z..hi.z),
                    )
                };
                let centre = point(local_box.mins, local_box.maxs);
                let spread = Vector::splat(0.003);
                let corners = [0; 3].map(|_| centre + point(-spread, spread));
                let tri = Triangle::new(corners[0], corners[1], corners[2]);
                let epa = match contact(&identity, &**shape, &identity, &tri, 0.0) {
                    Ok(Some(hit)) => -hit.dist,
                    _ => 0.0,
                };
                let inside = deepest_inside(&**shape, &corners);
                let lower = epa.max(inside);
                let skip = overlap_at_most(
                    &shape.compute_local_aabb(),
                    Some(support),
                    shape.as_shape::<Cylinder>().is_some(),
                    &corners,
                    tolerance,
                );
                assert!(
                    !skip || lower <= tolerance + 1e-9,
                    "shape {si}: skipped a triangle {:.3} mm deep: {corners:?}",
                    lower * 1e3
                );
                if si == 0 && !skip {
                    let upper = smallest_overlap(&dirs, support, &corners);
                    assert!(
                        upper > tolerance - 1e-9,
                        "box: kept a triangle at most {:.3} mm deep: {corners:?}",
                        upper * 1e3
                    );
                }
                skipped += usize::from(skip);
                deeper += usize::from(lower > tolerance);
            }
            assert!(
                skipped > 500 && deeper > 500,
                "shape {si}: {skipped} skipped, {deeper} deeper"
            );
        }
    }

    /// A large hull's box from its extreme vertices is parry's (which
    /// transforms every vertex) at random poses.
    #[test]
    fn a_hulls_box_from_its_extreme_vertices_is_parrys() {
        let mut rng = ChaCha8Rng::seed_from_u64(31);
        let (hull, climbing) = large_hull();
        for _ in 0..200 {
            let axis = Vector::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let shift = Vector::new(rng.random_range(-0.1..0.1), 0.03, -0.02);
            let pose = Pose::from_parts(shift, Rot3::from_scaled_axis(axis * 2.0));
            let (ours, parrys) = (hull_aabb(&climbing, &pose), hull.aabb(&pose));
            assert!(
                (ours.mins - parrys.mins).abs().max_element() < 1e-15
                    && (ours.maxs - parrys.maxs).abs().max_element() < 1e-15,
                "{ours:?} against parry's {parrys:?}"
            );
        }
    }

    /// A triangle whose corner dips 0.5 mm into a cylinder's curved side,
    /// half-way between the box's axes, is decided by the corner's radius
    /// alone: the box's axes, the normal and the edge crosses leave it to the
    /// contact query, whose depth agrees that it is no deeper than 1 mm.
    #[test]
    fn a_corner_in_a_cylinders_side_is_decided_along_its_radius() {
        let tolerance = 1e-3;
        let cylinder = Cylinder::new(0.015, 0.007);
        let out = Vector::new(1.0, 0.0, 1.0).normalize();
        let along = Vector::new(-1.0, 0.0, 1.0).normalize();
        let dip = out * 0.0065;
        let corners = [
            dip,
            dip + out * 0.002 + Vector::Y * 0.002 + along * 0.001,
            dip + out * 0.004 - Vector::Y * 0.002 - along * 0.0015,
        ];
        let local_box = cylinder.compute_local_aabb();
        let decide =
            |round: bool| overlap_at_most(&local_box, Some(&cylinder), round, &corners, tolerance);
        assert!(decide(true), "the radius through the corner decides it");
        assert!(!decide(false), "without it the triangle is left open");
        let tri = Triangle::new(corners[0], corners[1], corners[2]);
        let identity = Pose::identity();
        let depth = contact(&identity, &cylinder, &identity, &tri, 0.0)
            .expect("a supported pair")
            .map_or(0.0, |hit| -hit.dist);
        assert!(
            depth > 1e-4 && depth <= tolerance,
            "parry's depth {:.3} mm",
            depth * 1e3
        );
    }

    /// The box–triangle depth lies between two lower bounds (parry's EPA and
    /// the deepest sampled triangle point inside the box) and the smallest
    /// overlap over 4000 directions (an upper bound), and is 0 for triangles
    /// apart from the box.
    #[test]
    fn box_triangle_depth_is_the_penetration_depth() {
        let half = Vector::new(0.012, 0.004, 0.008);
        let cuboid = Cuboid::new(half);
        let identity = Pose::identity();
        let dirs = directions(4000);
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (mut apart, mut deep, mut above_epa) = (0, 0, 0);
        for _ in 0..3000 {
            let mut point = |r: f64| {
                Vector::new(
                    rng.random_range(-r..r),
                    rng.random_range(-r..r),
                    rng.random_range(-r..r),
                )
            };
            let centre = point(0.016);
            let corners = [0; 3].map(|_| centre + point(0.006));
            let depth = box_triangle_depth(half, &corners);
            let tri = Triangle::new(corners[0], corners[1], corners[2]);
            let epa = match contact(&identity, &cuboid, &identity, &tri, 0.0) {
                Ok(Some(hit)) => (-hit.dist).max(0.0),
                _ => 0.0,
            };
            let inside = deepest_inside(&cuboid, &corners);
            let upper = smallest_overlap(&dirs, &cuboid, &corners).max(0.0);
            assert!(
                depth >= epa - 1e-9,
                "{depth} below EPA's {epa}: {corners:?}"
            );
            assert!(
                depth >= inside - 1e-9,
                "{depth} below {inside}: {corners:?}"
            );
            assert!(depth <= upper + 1e-9, "{depth} above {upper}: {corners:?}");
            apart += usize::from(depth == 0.0);
            deep += usize::from(depth > 1e-3);
            above_epa += usize::from(depth > epa + 1e-6);
        }
        assert!(apart > 300 && deep > 300, "{apart} apart, {deep} deep");
        eprintln!("deeper than EPA by more than 1 µm: {above_epa} of 3000");
    }
}
