//! Finger specs inferred from a hand's kinematic tree and collision geometry,
//! for a URDF that comes without a sidecar.
//!
//! A *finger* ends in a *distal body*: the child link of a movable joint with
//! no movable joint below it, together with the links fixed to it. Sensor and
//! marker frames fixed to the palm or to a finger (the Ability hand's `fsr*`)
//! have no movable joint of their own and so start no finger. The user may
//! instead name the tip links (`tips`); each then ends the finger whose
//! distal body holds it.
//!
//! Per finger, in the frame of the distal link `D` (the child of the last
//! movable joint, whose axis `a` passes through the origin of `D`):
//!
//! * the *tip point*: the origin of the named tip link, else of a link fixed
//!   to `D` whose name holds `tip` or `anchor`, else of the only link fixed to
//!   `D` without children; none when there is no such link or it lies on the
//!   joint axis;
//! * the collision geometry of the distal body as triangles (boxes, spheres,
//!   cylinders tessellated; meshes as their convex hulls, as the collision
//!   model uses them);
//! * the segment: from `start`, the foot of the end on the joint axis, along
//!   `d`, to `end`. `end` lies at the distance `s = min(s_tip, e - r)` from
//!   `start` along `d`, with `e` the geometry's farthest extent along `d`
//!   (the fingertip sphere of radius `r` then fits inside the finger's end)
//!   and `s_tip` the tip point's distance (a tip frame on the pad surface or
//!   inside the finger is kept); `end` is centred in the cross-section of the
//!   geometry at `s`. These depend on each other and are iterated to a fixed
//!   point, starting from the tip point or the geometry's centroid;
//! * the radius `r`: half the thickness of that cross-section along the pad;
//! * the pad: `±(a × d)`, the way the fingertip moves for a positive joint
//!   value, signed by the flexion direction: positive when the joint's range
//!   reaches farther above 0 than below.
//!
//! Finger names come from the link and joint names along the finger
//! (`thumb`, `index`, `middle`, `ring`, `little`, `pinky`, or Shadow's `th`,
//! `ff`, `mf`, `rf`, `lf` prefixes) when every finger gets a distinct one,
//! else `finger0`, `finger1`, ... in tree order.

use std::path::Path;

use nalgebra::{Isometry3, Point3, Unit, Vector3};

use super::{urdf_shape, ShapeKind};
use crate::error::{Error, Result};
use crate::model::finger::FingerSpec;
use crate::model::hand::Hand;
use crate::model::urdf::JointKind;

/// Iterations of the segment fixed point; it settles in a few.
const MAX_ITERATIONS: usize = 50;

/// The fixed point is reached when the end moves less than this (m).
const SETTLED: f64 = 1e-8;

/// A tip frame closer than this to the distal joint axis is not used (m).
const MIN_TIP_OFFSET: f64 = 1e-3;

/// Where along the geometry's reach the first radius is measured, tried in
/// order (the pieces of a distal body may leave gaps between them).
const START_FRACTIONS: [f64; 7] = [0.5, 0.6, 0.4, 0.7, 0.3, 0.8, 0.9];

/// Segments around a cylinder and a sphere's latitude rings when tessellated.
const ROUND_SEGMENTS: usize = 24;

/// Name tokens and the finger names they give, tried in order.
const NAME_TOKENS: [(&str, &str); 6] = [
    ("thumb", "thumb"),
    ("index", "index"),
    ("middle", "middle"),
    ("ring", "ring"),
    ("little", "little"),
    ("pinky", "pinky"),
];

/// Prefixes of hand side skipped before reading a name.
const SIDE_PREFIXES: [&str; 6] = ["rh_", "lh_", "right_", "left_", "r_", "l_"];

/// Shadow-style two-letter prefixes of link and joint names.
const NAME_PREFIXES: [(&str, &str); 5] = [
    ("th", "thumb"),
    ("ff", "index"),
    ("mf", "middle"),
    ("rf", "ring"),
    ("lf", "little"),
];

impl Hand {
    /// Reads a URDF file and builds a hand with finger specs inferred from it
    /// (see [`infer_finger_specs`]).
    ///
    /// # Errors
    /// As [`Hand::from_urdf_file`], and [`Error::InvalidFinger`] when a finger
    /// cannot be inferred.
    pub fn from_urdf_file_inferred(path: &Path, tips: Option<&[String]>) -> Result<Self> {
        let bare = Self::from_urdf_file(path, Vec::new())?;
        let specs = infer_finger_specs(&bare, tips)?;
        Self::from_urdf_file(path, specs)
    }
}

/// A finger found in the tree: its distal link and tip point.
struct FoundFinger {
    /// The distal link (child of the last movable joint).
    distal: usize,
    /// The tip link's origin in the distal link frame (m), if any.
    tip: Option<Vector3<f64>>,
}

/// Triangles of the distal body in the distal link frame (m).
struct Triangles {
    vertices: Vec<Vector3<f64>>,
    faces: Vec<[usize; 3]>,
}

/// Infers one finger spec per finger of `hand` (its own specs are ignored).
///
/// `tips` names the tip links, one per finger; `None` finds every finger.
/// Mesh files are read relative to the hand's URDF file.
///
/// # Errors
/// [`Error::InvalidFinger`] for a tip link that is not in the hand or not
/// below a movable joint, two tips on one distal body, a hand without
/// fingers, a distal joint that is not rotational, or a distal body without
/// usable collision geometry.
pub fn infer_finger_specs(hand: &Hand, tips: Option<&[String]>) -> Result<Vec<FingerSpec>> {
    let found = match tips {
        Some(names) => fingers_from_tips(hand, names)?,
        None => fingers_from_tree(hand),
    };
    if found.is_empty() {
        return Err(invalid(
            hand.name(),
            "no movable joint ends a chain: the hand has no fingers to infer",
        ));
    }
    let names = finger_names(hand, &found);
    let base = hand.urdf_path().and_then(Path::parent);
    found
        .iter()
        .zip(names)
        .map(|(finger, name)| infer_one(hand, finger, name, base))
        .collect()
}

fn invalid(finger: &str, message: impl Into<String>) -> Error {
    Error::InvalidFinger {
        finger: finger.to_owned(),
        message: message.into(),
    }
}

/// Children joints of every link.
fn child_joints(hand: &Hand) -> Vec<Vec<usize>> {
    let mut children = vec![Vec::new(); hand.links().len()];
    for (j, joint) in hand.joints().iter().enumerate() {
        children[joint.parent_link].push(j);
    }
    children
}

/// Links fixed to `link` (itself excluded) with their poses in its frame.
fn fixed_descendants(
    hand: &Hand,
    children: &[Vec<usize>],
    link: usize,
) -> Vec<(usize, Isometry3<f64>)> {
    let mut out = Vec::new();
    let mut stack = vec![(link, Isometry3::identity())];
    while let Some((at, pose)) = stack.pop() {
        for &j in &children[at] {
            let joint = &hand.joints()[j];
            if joint.kind == JointKind::Fixed {
                let child_pose = pose * joint.origin;
                out.push((joint.child_link, child_pose));
                stack.push((joint.child_link, child_pose));
            }
        }
    }
    out
}

/// True when a movable joint lies anywhere below `link`.
fn moves_below(hand: &Hand, children: &[Vec<usize>], link: usize) -> bool {
    let mut stack = vec![link];
    while let Some(at) = stack.pop() {
        for &j in &children[at] {
            if hand.joints()[j].kind != JointKind::Fixed {
                return true;
            }
            stack.push(hand.joints()[j].child_link);
        }
    }
    false
}

/// Every distal body, in the hand's joint order, with its tip frame chosen by name.
fn fingers_from_tree(hand: &Hand) -> Vec<FoundFinger> {
    let children = child_joints(hand);
    hand.joints()
        .iter()
        .filter(|j| j.kind != JointKind::Fixed && !moves_below(hand, &children, j.child_link))
        .map(|j| {
            let fixed = fixed_descendants(hand, &children, j.child_link);
            FoundFinger {
                distal: j.child_link,
                tip: choose_tip(hand, &children, &fixed),
            }
        })
        .collect()
}

/// The tip frame among the links fixed to a distal link: one named `tip` or
/// `anchor`, else the only leaf.
fn choose_tip(
    hand: &Hand,
    children: &[Vec<usize>],
    fixed: &[(usize, Isometry3<f64>)],
) -> Option<Vector3<f64>> {
    let named = fixed.iter().find(|(l, _)| {
        let name = hand.links()[*l].name.to_ascii_lowercase();
        name.contains("tip") || name.contains("anchor")
    });
    let leaves: Vec<_> = fixed
        .iter()
        .filter(|(l, _)| children[*l].is_empty())
        .collect();
    named
        .or(if leaves.len() == 1 {
            Some(leaves[0])
        } else {
            None
        })
        .map(|(_, pose)| pose.translation.vector)
}

/// The fingers ending in the named tip links.
fn fingers_from_tips(hand: &Hand, names: &[String]) -> Result<Vec<FoundFinger>> {
    let mut found: Vec<FoundFinger> = Vec::with_capacity(names.len());
    for name in names {
        let link = hand
            .links()
            .iter()
            .position(|l| &l.name == name)
            .ok_or_else(|| invalid(name, format!("tip link '{name}' is not in the hand")))?;
        let mut at = link;
        let mut pose = Isometry3::identity();
        let distal = loop {
            let Some(j) = hand.links()[at].parent_joint else {
                return Err(invalid(
                    name,
                    format!("tip link '{name}' has no movable joint above it"),
                ));
            };
            let joint = &hand.joints()[j];
            if joint.kind != JointKind::Fixed {
                break at;
            }
            pose = joint.origin * pose;
            at = joint.parent_link;
        };
        if found.iter().any(|f| f.distal == distal) {
            return Err(invalid(
                name,
                format!(
                    "two tips are fixed to the distal link '{}'",
                    hand.links()[distal].name
                ),
            ));
        }
        let tip = (link != distal).then_some(pose.translation.vector);
        found.push(FoundFinger { distal, tip });
    }
    Ok(found)
}

/// Finger names from link and joint names; `finger<i>` for a finger without
/// one, and for all when two would share a name.
fn finger_names(hand: &Hand, found: &[FoundFinger]) -> Vec<String> {
    let named: Vec<Option<&str>> = found
        .iter()
        .map(|f| name_from_chain(hand, f.distal))
        .collect();
    let mut unique: Vec<&str> = named.iter().flatten().copied().collect();
    let count = unique.len();
    unique.sort_unstable();
    unique.dedup();
    let distinct = unique.len() == count;
    named
        .iter()
        .enumerate()
        .map(|(i, n)| match n {
            Some(name) if distinct => (*name).to_owned(),
            _ => format!("finger{i}"),
        })
        .collect()
}

/// The finger name told by the first of the link and joint names from
/// `distal` up to the first branching link that holds a Shadow-style prefix
/// or a finger word (side prefixes such as `rh_` skipped).
fn name_from_chain(hand: &Hand, distal: usize) -> Option<&'static str> {
    let children = child_joints(hand);
    let mut at = distal;
    while let Some(j) = hand.links()[at].parent_joint {
        for name in [&hand.links()[at].name, &hand.joints()[j].name] {
            if let Some(found) = finger_word(name) {
                return Some(found);
            }
        }
        at = hand.joints()[j].parent_link;
        if children[at].len() > 1 {
            break;
        }
    }
    None
}

/// The finger a link or joint name tells, if any.
fn finger_word(name: &str) -> Option<&'static str> {
    let lower = name.to_ascii_lowercase();
    let bare = SIDE_PREFIXES
        .iter()
        .find_map(|p| lower.strip_prefix(p))
        .unwrap_or(&lower);
    NAME_PREFIXES
        .iter()
        .find(|(prefix, _)| bare.starts_with(prefix))
        .or_else(|| NAME_TOKENS.iter().find(|(token, _)| bare.contains(token)))
        .map(|(_, finger)| *finger)
}

/// Infers the spec of one finger.
fn infer_one(
    hand: &Hand,
    finger: &FoundFinger,
    name: String,
    base: Option<&Path>,
) -> Result<FingerSpec> {
    let link = &hand.links()[finger.distal];
    let joint = link
        .parent_joint
        .map(|j| &hand.joints()[j])
        .ok_or_else(|| invalid(&name, "the distal link is the root"))?;
    if !joint.is_rotational() {
        return Err(invalid(
            &name,
            format!(
                "the distal joint '{}' is not rotational: no pad direction to infer; give the specs",
                joint.name
            ),
        ));
    }
    let triangles = distal_triangles(hand, finger.distal, base);
    if triangles.faces.is_empty() {
        return Err(invalid(
            &name,
            format!(
                "the distal body of link '{}' has no usable collision geometry to infer the \
                 segment and radius from; give the specs",
                link.name
            ),
        ));
    }
    let axis = joint.axis;
    let (start, end, radius) = fit_segment(&triangles, &axis, finger.tip)
        .ok_or_else(|| invalid(&name, "no distal segment fits the collision geometry (no cross-section, or the end lies on the joint axis); give the specs or tips"))?;
    let flexion = if joint.upper + joint.lower >= 0.0 {
        1.0
    } else {
        -1.0
    };
    let pad = axis.cross(&(end - start)).normalize() * flexion;
    Ok(FingerSpec::new(
        name,
        link.name.clone(),
        start,
        end,
        pad,
        radius,
    ))
}

/// Triangles of every collision geometry of the distal body, distal link frame.
fn distal_triangles(hand: &Hand, distal: usize, base: Option<&Path>) -> Triangles {
    let children = child_joints(hand);
    let mut links = vec![(distal, Isometry3::identity())];
    links.extend(fixed_descendants(hand, &children, distal));
    let mut out = Triangles {
        vertices: Vec::new(),
        faces: Vec::new(),
    };
    for (l, pose) in links {
        for collision in &hand.links()[l].collisions {
            let Ok((kind, _, _)) = urdf_shape(&collision.geometry, base) else {
                continue;
            };
            let (vertices, faces) = tessellate(&kind);
            let offset = out.vertices.len();
            let place = pose * collision.origin;
            out.vertices
                .extend(vertices.iter().map(|v| (place * Point3::from(*v)).coords));
            out.faces.extend(
                faces
                    .iter()
                    .map(|f| [f[0] + offset, f[1] + offset, f[2] + offset]),
            );
        }
    }
    out
}

/// Triangles of a shape in its frame (m).
fn tessellate(kind: &ShapeKind) -> (Vec<Vector3<f64>>, Vec<[usize; 3]>) {
    match kind {
        ShapeKind::Box { size } => {
            let h = size * 0.5;
            let vertices = (0..8)
                .map(|i| {
                    let sign = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
                    Vector3::new(sign(1) * h.x, sign(2) * h.y, sign(4) * h.z)
                })
                .collect();
            let faces = vec![
                [0, 1, 3],
                [0, 3, 2],
                [4, 6, 7],
                [4, 7, 5],
                [0, 4, 5],
                [0, 5, 1],
                [2, 3, 7],
                [2, 7, 6],
                [0, 2, 6],
                [0, 6, 4],
                [1, 5, 7],
                [1, 7, 3],
            ];
            (vertices, faces)
        }
        ShapeKind::Sphere { radius } => sphere(*radius),
        ShapeKind::Cylinder { radius, length } => cylinder(*radius, *length),
        ShapeKind::Capsule { a, b, radius } => {
            // A capsule as the hull of two spheres: their triangles and the
            // ones joining them cut the same cross-sections for extents.
            let (mut vertices, mut faces) = sphere(*radius);
            let n = vertices.len();
            let (v2, f2) = sphere(*radius);
            for v in &mut vertices {
                *v += a;
            }
            vertices.extend(v2.iter().map(|v| v + b));
            faces.extend(f2.iter().map(|f| [f[0] + n, f[1] + n, f[2] + n]));
            faces.extend((0..n).map(|i| [i, i + n, (i + 1) % n + n]));
            (vertices, faces)
        }
        ShapeKind::Convex { vertices, faces } => (
            vertices.clone(),
            faces
                .iter()
                .map(|f| [f[0] as usize, f[1] as usize, f[2] as usize])
                .collect(),
        ),
    }
}

/// A UV sphere (poles included), centred.
fn sphere(radius: f64) -> (Vec<Vector3<f64>>, Vec<[usize; 3]>) {
    let n = ROUND_SEGMENTS;
    let rings = n / 2;
    let mut vertices = Vec::with_capacity(n * (rings + 1));
    for i in 0..=rings {
        let polar = std::f64::consts::PI * i as f64 / rings as f64;
        for k in 0..n {
            let azimuth = std::f64::consts::TAU * k as f64 / n as f64;
            vertices.push(
                radius
                    * Vector3::new(
                        polar.sin() * azimuth.cos(),
                        polar.sin() * azimuth.sin(),
                        polar.cos(),
                    ),
            );
        }
    }
    let mut faces = Vec::with_capacity(2 * n * rings);
    for i in 0..rings {
        for k in 0..n {
            let (a, b) = (i * n + k, i * n + (k + 1) % n);
            let (c, d) = (a + n, b + n);
            faces.push([a, c, d]);
            faces.push([a, d, b]);
        }
    }
    (vertices, faces)
}

/// A closed cylinder along z, centred.
fn cylinder(radius: f64, length: f64) -> (Vec<Vector3<f64>>, Vec<[usize; 3]>) {
    let n = ROUND_SEGMENTS;
    let mut vertices = Vec::with_capacity(2 * n + 2);
    for z in [-0.5 * length, 0.5 * length] {
        for k in 0..n {
            let azimuth = std::f64::consts::TAU * k as f64 / n as f64;
            vertices.push(Vector3::new(
                radius * azimuth.cos(),
                radius * azimuth.sin(),
                z,
            ));
        }
    }
    vertices.push(Vector3::new(0.0, 0.0, -0.5 * length));
    vertices.push(Vector3::new(0.0, 0.0, 0.5 * length));
    let mut faces = Vec::with_capacity(4 * n);
    for k in 0..n {
        let (a, b) = (k, (k + 1) % n);
        faces.push([a, b, b + n]);
        faces.push([a, b + n, a + n]);
        faces.push([2 * n, b, a]);
        faces.push([2 * n + 1, a + n, b + n]);
    }
    (vertices, faces)
}

/// Extents of the cross-section of `triangles` by the plane through `point`
/// with unit normal `normal`, along `u` and `w`: `((u_min, u_max), (w_min,
/// w_max))` relative to `point` (m); `None` when the plane misses them.
fn cross_section(
    triangles: &Triangles,
    point: &Vector3<f64>,
    normal: &Vector3<f64>,
    u: &Vector3<f64>,
    w: &Vector3<f64>,
) -> Option<((f64, f64), (f64, f64))> {
    let height: Vec<f64> = triangles
        .vertices
        .iter()
        .map(|v| (v - point).dot(normal))
        .collect();
    let mut extents: Option<((f64, f64), (f64, f64))> = None;
    let mut add = |p: Vector3<f64>| {
        let (a, b) = ((p - point).dot(u), (p - point).dot(w));
        let e = extents.get_or_insert(((a, a), (b, b)));
        e.0 = (e.0 .0.min(a), e.0 .1.max(a));
        e.1 = (e.1 .0.min(b), e.1 .1.max(b));
    };
    for face in &triangles.faces {
        for k in 0..3 {
            let (i, j) = (face[k], face[(k + 1) % 3]);
            let (hi, hj) = (height[i], height[j]);
            if (hi <= 0.0 && hj >= 0.0) || (hi >= 0.0 && hj <= 0.0) {
                let t = if (hj - hi).abs() > 0.0 {
                    hi / (hi - hj)
                } else {
                    0.0
                };
                add(triangles.vertices[i] + (triangles.vertices[j] - triangles.vertices[i]) * t);
            }
        }
    }
    extents
}

/// The distal segment `(start, end)` and radius (m, distal link frame) by the
/// fixed point described in the module docs (the last iterate when it has not
/// settled within [`MAX_ITERATIONS`]); `None` when the geometry gives no
/// cross-section there or the end falls on the joint axis.
fn fit_segment(
    triangles: &Triangles,
    axis: &Unit<Vector3<f64>>,
    tip: Option<Vector3<f64>>,
) -> Option<(Vector3<f64>, Vector3<f64>, f64)> {
    let a = axis.into_inner();
    // A tip frame on the joint axis (an MJCF tip body at the distal body's
    // origin) tells nothing about the segment's direction.
    let tip = tip.filter(|t| (t - a * a.dot(t)).norm() > MIN_TIP_OFFSET);
    let centroid =
        triangles.vertices.iter().sum::<Vector3<f64>>() / triangles.vertices.len() as f64;
    let mut end = tip.unwrap_or(centroid);
    let mut radius: Option<f64> = None;
    for _ in 0..MAX_ITERATIONS {
        let start = a * a.dot(&end);
        let d = Unit::try_new(end - start, 1e-9)?.into_inner();
        let pad = a.cross(&d);
        let reach = triangles
            .vertices
            .iter()
            .map(|v| (v - start).dot(&d))
            .fold(f64::NEG_INFINITY, f64::max);
        let r = match radius {
            Some(r) => r,
            None => START_FRACTIONS.iter().find_map(|f| {
                let at = start + d * (f * reach);
                let ((lo, hi), _) = cross_section(triangles, &at, &d, &pad, &a)?;
                Some(0.5 * (hi - lo))
            })?,
        };
        let tip_reach = tip.map_or(f64::INFINITY, |t| (t - start).dot(&d));
        let s = (reach - r).min(tip_reach);
        let at = start + d * s;
        let ((u_lo, u_hi), (w_lo, w_hi)) = cross_section(triangles, &at, &d, &pad, &a)?;
        let next = at + pad * (0.5 * (u_lo + u_hi)) + a * (0.5 * (w_lo + w_hi));
        let next_radius = 0.5 * (u_hi - u_lo);
        let settled = (next - end).norm() < SETTLED && (next_radius - r).abs() < SETTLED;
        end = next;
        radius = Some(next_radius);
        if settled {
            break;
        }
    }
    let start = a * a.dot(&end);
    let radius = radius?;
    ((end - start).norm() > 1e-6 && radius > 0.0).then_some((start, end, radius))
}
