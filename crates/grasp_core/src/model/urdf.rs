//! Reading URDF text into plain records (no kinematics yet).
//!
//! The XML is parsed with `roxmltree`; this module only interprets the URDF
//! elements the solver needs: `<link>` (with its `<collision>` geometry, kept for
//! collision checking), and `<joint>` with `type`, `<parent>`, `<child>`,
//! `<origin xyz rpy>`, `<axis xyz>`, `<limit lower upper effort velocity>` and
//! `<mimic joint multiplier offset>`. Unknown elements and attributes (vendor
//! extensions such as `<joint_properties>` or a `name` on `<geometry>`) are
//! ignored. Numbers may use exponents and any amount of white space.
//!
//! Conventions (URDF): lengths in metres, angles in radians, `rpy` is fixed-axis
//! roll about x, then pitch about y, then yaw about z, i.e.
//! `R = Rz(yaw) * Ry(pitch) * Rx(roll)`.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::error::{Error, Result};

/// The kind of a URDF joint that the hand model supports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis, within limits (radians).
    Revolute,
    /// Rotation about the axis without limits.
    Continuous,
    /// Translation along the axis, within limits (metres).
    Prismatic,
    /// No motion.
    Fixed,
}

/// Collision geometry of a link, in the link frame (metres).
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// Box with full side lengths.
    Box {
        /// Full size along x, y, z (m).
        size: Vector3<f64>,
    },
    /// Cylinder along the local z axis, centred on the origin.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Full length (m).
        length: f64,
    },
    /// Sphere centred on the origin.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// Mesh file, resolved later relative to the URDF.
    Mesh {
        /// The `filename` attribute as written.
        filename: String,
        /// Per-axis scale.
        scale: Vector3<f64>,
    },
}

/// One `<collision>` element: geometry placed in the link frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    /// Pose of the geometry in the link frame.
    pub origin: Isometry3<f64>,
    /// The geometry.
    pub geometry: Geometry,
}

/// A `<link>` element.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfLink {
    /// Link name.
    pub name: String,
    /// Collision geometry, in the link frame.
    pub collisions: Vec<Collision>,
}

/// A `<mimic>` element: `value = multiplier * value(joint) + offset`.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfMimic {
    /// The joint that is followed.
    pub joint: String,
    /// Multiplier (default 1).
    pub multiplier: f64,
    /// Offset in rad or m (default 0).
    pub offset: f64,
}

/// A `<joint>` element.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfJoint {
    /// Joint name.
    pub name: String,
    /// Joint type.
    pub kind: JointKind,
    /// Parent link name.
    pub parent: String,
    /// Child link name.
    pub child: String,
    /// Pose of the joint frame in the parent link frame.
    pub origin: Isometry3<f64>,
    /// Joint axis in the joint frame (not yet normalised).
    pub axis: Vector3<f64>,
    /// Lower and upper limit (rad or m); `None` when the file has no `<limit>`.
    pub limits: Option<(f64, f64)>,
    /// Maximal effort (N m or N) from `<limit effort>`, 0 when absent.
    pub effort: f64,
    /// Coupling to another joint.
    pub mimic: Option<UrdfMimic>,
}

/// A parsed `<robot>`.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfRobot {
    /// Robot name.
    pub name: String,
    /// Links in file order.
    pub links: Vec<UrdfLink>,
    /// Joints in file order.
    pub joints: Vec<UrdfJoint>,
}

/// Parses URDF text.
///
/// # Errors
/// [`Error::MalformedUrdf`] for XML errors, a missing `<robot>` root, missing
/// required attributes, unparsable or non-finite numbers and unsupported joint
/// types (`floating`, `planar`).
pub fn parse_urdf(text: &str) -> Result<UrdfRobot> {
    let doc = roxmltree::Document::parse(text).map_err(|e| Error::MalformedUrdf {
        message: e.to_string(),
    })?;
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        return Err(malformed(
            &doc,
            robot,
            format!(
                "root element is <{}>, expected <robot>",
                robot.tag_name().name()
            ),
        ));
    }
    let name = robot.attribute("name").unwrap_or("").to_owned();
    let mut links = Vec::new();
    let mut joints = Vec::new();
    for node in robot.children().filter(roxmltree::Node::is_element) {
        match node.tag_name().name() {
            "link" => links.push(parse_link(&doc, node)?),
            "joint" => joints.push(parse_joint(&doc, node)?),
            _ => {}
        }
    }
    Ok(UrdfRobot {
        name,
        links,
        joints,
    })
}

fn malformed(
    doc: &roxmltree::Document<'_>,
    node: roxmltree::Node<'_, '_>,
    message: impl std::fmt::Display,
) -> Error {
    let pos = doc.text_pos_at(node.range().start);
    Error::MalformedUrdf {
        message: format!("line {}:{}: {message}", pos.row, pos.col),
    }
}

fn required_attr<'a>(
    doc: &roxmltree::Document<'_>,
    node: roxmltree::Node<'a, '_>,
    attr: &str,
) -> Result<&'a str> {
    node.attribute(attr).ok_or_else(|| {
        malformed(
            doc,
            node,
            format!("<{}> lacks the '{attr}' attribute", node.tag_name().name()),
        )
    })
}

fn child<'a, 'i>(node: roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == tag)
}

fn parse_numbers<const N: usize>(
    doc: &roxmltree::Document<'_>,
    node: roxmltree::Node<'_, '_>,
    attr: &str,
    text: &str,
) -> Result<[f64; N]> {
    let mut out = [0.0; N];
    let mut count = 0;
    for token in text.split_ascii_whitespace() {
        let value: f64 = token
            .parse()
            .map_err(|_| malformed(doc, node, format!("'{attr}' has a non-number '{token}'")))?;
        if !value.is_finite() {
            return Err(malformed(
                doc,
                node,
                format!("'{attr}' has a non-finite '{token}'"),
            ));
        }
        if count < N {
            out[count] = value;
        }
        count += 1;
    }
    if count != N {
        return Err(malformed(
            doc,
            node,
            format!("'{attr}' needs {N} numbers, found {count} in '{text}'"),
        ));
    }
    Ok(out)
}

fn parse_scalar(
    doc: &roxmltree::Document<'_>,
    node: roxmltree::Node<'_, '_>,
    attr: &str,
    default: Option<f64>,
) -> Result<f64> {
    match node.attribute(attr) {
        Some(text) => Ok(parse_numbers::<1>(doc, node, attr, text)?[0]),
        None => default.ok_or_else(|| {
            malformed(
                doc,
                node,
                format!("<{}> lacks the '{attr}' attribute", node.tag_name().name()),
            )
        }),
    }
}

fn parse_vec3(
    doc: &roxmltree::Document<'_>,
    node: roxmltree::Node<'_, '_>,
    attr: &str,
    default: Vector3<f64>,
) -> Result<Vector3<f64>> {
    match node.attribute(attr) {
        Some(text) => Ok(Vector3::from(parse_numbers::<3>(doc, node, attr, text)?)),
        None => Ok(default),
    }
}

/// `<origin xyz rpy>` to a pose; identity when absent.
fn parse_origin(
    doc: &roxmltree::Document<'_>,
    parent: roxmltree::Node<'_, '_>,
) -> Result<Isometry3<f64>> {
    let Some(node) = child(parent, "origin") else {
        return Ok(Isometry3::identity());
    };
    let xyz = parse_vec3(doc, node, "xyz", Vector3::zeros())?;
    let rpy = parse_vec3(doc, node, "rpy", Vector3::zeros())?;
    Ok(Isometry3::from_parts(
        Translation3::from(xyz),
        UnitQuaternion::from_euler_angles(rpy.x, rpy.y, rpy.z),
    ))
}

fn parse_geometry(
    doc: &roxmltree::Document<'_>,
    collision: roxmltree::Node<'_, '_>,
) -> Result<Option<Geometry>> {
    let Some(geometry) = child(collision, "geometry") else {
        return Ok(None);
    };
    let Some(shape) = geometry.children().find(roxmltree::Node::is_element) else {
        return Ok(None);
    };
    let parsed = match shape.tag_name().name() {
        "box" => Geometry::Box {
            size: Vector3::from(parse_numbers::<3>(
                doc,
                shape,
                "size",
                required_attr(doc, shape, "size")?,
            )?),
        },
        "cylinder" | "capsule" => Geometry::Cylinder {
            radius: parse_scalar(doc, shape, "radius", None)?,
            length: parse_scalar(doc, shape, "length", None)?,
        },
        "sphere" => Geometry::Sphere {
            radius: parse_scalar(doc, shape, "radius", None)?,
        },
        "mesh" => Geometry::Mesh {
            filename: required_attr(doc, shape, "filename")?.to_owned(),
            scale: parse_vec3(doc, shape, "scale", Vector3::new(1.0, 1.0, 1.0))?,
        },
        _ => return Ok(None),
    };
    Ok(Some(parsed))
}

fn parse_link(doc: &roxmltree::Document<'_>, node: roxmltree::Node<'_, '_>) -> Result<UrdfLink> {
    let name = required_attr(doc, node, "name")?.to_owned();
    let mut collisions = Vec::new();
    for c in node
        .children()
        .filter(|c| c.is_element() && c.tag_name().name() == "collision")
    {
        if let Some(geometry) = parse_geometry(doc, c)? {
            collisions.push(Collision {
                origin: parse_origin(doc, c)?,
                geometry,
            });
        }
    }
    Ok(UrdfLink { name, collisions })
}

fn parse_joint(doc: &roxmltree::Document<'_>, node: roxmltree::Node<'_, '_>) -> Result<UrdfJoint> {
    let name = required_attr(doc, node, "name")?.to_owned();
    let kind = match required_attr(doc, node, "type")? {
        "revolute" => JointKind::Revolute,
        "continuous" => JointKind::Continuous,
        "prismatic" => JointKind::Prismatic,
        "fixed" => JointKind::Fixed,
        other => {
            return Err(malformed(
                doc,
                node,
                format!("joint '{name}' has unsupported type '{other}'"),
            ))
        }
    };
    let link_of = |tag: &str| -> Result<String> {
        let element = child(node, tag)
            .ok_or_else(|| malformed(doc, node, format!("joint '{name}' has no <{tag}>")))?;
        Ok(required_attr(doc, element, "link")?.to_owned())
    };
    let parent = link_of("parent")?;
    let child_link = link_of("child")?;
    let origin = parse_origin(doc, node)?;
    let axis = match child(node, "axis") {
        Some(a) => parse_vec3(doc, a, "xyz", Vector3::x())?,
        None => Vector3::x(),
    };
    let (limits, effort) = match child(node, "limit") {
        Some(l) => (
            Some((
                parse_scalar(doc, l, "lower", Some(0.0))?,
                parse_scalar(doc, l, "upper", Some(0.0))?,
            )),
            parse_scalar(doc, l, "effort", Some(0.0))?,
        ),
        None => (None, 0.0),
    };
    let mimic = match child(node, "mimic") {
        Some(m) => Some(UrdfMimic {
            joint: required_attr(doc, m, "joint")?.to_owned(),
            multiplier: parse_scalar(doc, m, "multiplier", Some(1.0))?,
            offset: parse_scalar(doc, m, "offset", Some(0.0))?,
        }),
        None => None,
    };
    Ok(UrdfJoint {
        name,
        kind,
        parent,
        child: child_link,
        origin,
        axis,
        limits,
        effort,
        mimic,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO_LINK: &str = r#"<?xml version="1.0"?>
<robot name="t">
  <link name="a"/>
  <link name="b"><collision><geometry name="x"><sphere radius="0.01"/></geometry></collision></link>
  <joint name="0" type="revolute">
    <parent link="a"/><child link="b"/>
    <origin xyz="31.5e-3  -1e-3 0" rpy="0 0 1.5707963267948966"/>
    <axis xyz="0 0 -1"/><limit lower="-1" upper="1" effort="2" velocity="1"/>
    <joint_properties damping="0"/>
  </joint>
</robot>"#;

    #[test]
    fn reads_exponents_numeric_names_and_vendor_tags() {
        let robot = parse_urdf(TWO_LINK).unwrap();
        assert_eq!(robot.joints[0].name, "0");
        assert!((robot.joints[0].origin.translation.x - 0.0315).abs() < 1e-15);
        assert_eq!(robot.joints[0].axis, Vector3::new(0.0, 0.0, -1.0));
        assert_eq!(robot.joints[0].limits, Some((-1.0, 1.0)));
        assert_eq!(robot.links[1].collisions.len(), 1);
    }

    #[test]
    fn rpy_is_fixed_axis_xyz() {
        let q = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.9);
        let expected = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), 0.9)
            * nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), -0.2)
            * nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), 0.3);
        assert!((q.to_rotation_matrix().matrix() - expected.matrix()).norm() < 1e-12);
    }

    #[test]
    fn rejects_bad_numbers_with_a_line() {
        let bad = TWO_LINK.replace("31.5e-3  -1e-3 0", "1 two 3");
        let err = parse_urdf(&bad).unwrap_err();
        assert!(
            matches!(err, Error::MalformedUrdf { ref message } if message.contains("line 7:")),
            "{err}"
        );
        let nan = TWO_LINK.replace("31.5e-3  -1e-3 0", "NaN 0 0");
        assert!(parse_urdf(&nan).is_err());
    }

    #[test]
    fn rejects_unsupported_joint_type_and_non_robot_root() {
        assert!(parse_urdf(&TWO_LINK.replace("revolute", "floating")).is_err());
        assert!(parse_urdf("<model/>").is_err());
        assert!(parse_urdf("<robot><link").is_err());
    }
}
