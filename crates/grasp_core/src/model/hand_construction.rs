//! Building a [`Hand`] from URDF text (or a file) and finger specs.
//!
//! Checks made here, each with its own error: unique link and joint names,
//! joints naming existing links, one parent per link, exactly one root, every
//! link reachable from the root (otherwise there is a cycle), usable limits, a
//! non-zero axis, mimics naming existing movable joints without cycles, and
//! finger specs naming existing links with a usable segment and pad.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::Unit;

use crate::error::{Error, Result};
use crate::model::finger::FingerSpec;
use crate::model::hand::{ChainStep, Coupling, Dof, Finger, Hand, Joint, Link};
use crate::model::sidecar::parse_sidecar;
use crate::model::urdf::{parse_urdf, JointKind, UrdfJoint, UrdfRobot};

/// Upper bound on links and joints, to fail fast on hostile files.
pub const MAX_LINKS: usize = 100_000;

impl Hand {
    /// Builds a hand from URDF text and finger specs.
    ///
    /// # Errors
    /// Any [`Error`] of the URDF parser, [`Error::InvalidTree`],
    /// [`Error::InvalidJointLimits`], [`Error::InvalidMimic`] or [`Error::InvalidFinger`].
    ///
    /// # Example
    /// ```
    /// use grasp_core::{FingerSpec, Hand};
    /// use nalgebra::Vector3;
    /// let urdf = r#"<robot name="one">
    ///   <link name="palm"/><link name="tip"/>
    ///   <joint name="j" type="revolute"><parent link="palm"/><child link="tip"/>
    ///     <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    /// </robot>"#;
    /// let spec = FingerSpec::new("f", "tip", Vector3::zeros(), Vector3::new(0.03, 0.0, 0.0),
    ///     Vector3::y(), 0.01);
    /// let hand = Hand::from_urdf_str(urdf, vec![spec]).unwrap();
    /// assert_eq!(hand.joint_names(), vec!["j"]);
    /// ```
    pub fn from_urdf_str(urdf: &str, fingers: Vec<FingerSpec>) -> Result<Self> {
        let robot = parse_urdf(urdf)?;
        build(&robot, urdf.to_owned(), fingers)
    }

    /// Reads a URDF file and builds a hand with the given finger specs.
    ///
    /// # Errors
    /// [`Error::Io`] when the file cannot be read, else as [`Hand::from_urdf_str`].
    pub fn from_urdf_file(path: &Path, fingers: Vec<FingerSpec>) -> Result<Self> {
        let text = read(path)?;
        let mut hand = Self::from_urdf_str(&text, fingers)?;
        hand.urdf_path = Some(path.to_path_buf());
        Ok(hand)
    }

    /// Reads a URDF and a sidecar TOML (see [`crate::model::sidecar`]). With
    /// `urdf = None` the sidecar's `urdf` key, relative to the sidecar, names it.
    ///
    /// # Errors
    /// [`Error::MalformedSidecar`] when neither names a URDF, else as
    /// [`Hand::from_urdf_file`].
    pub fn from_sidecar_file(sidecar: &Path, urdf: Option<&Path>) -> Result<Self> {
        let parsed = parse_sidecar(&read(sidecar)?)?;
        let urdf_path = match (urdf, &parsed.urdf) {
            (Some(p), _) => p.to_path_buf(),
            (None, Some(rel)) => sidecar.parent().unwrap_or(Path::new(".")).join(rel),
            (None, None) => {
                return Err(Error::MalformedSidecar {
                    message: format!(
                        "{} has no 'urdf' key and no URDF path was given",
                        sidecar.display()
                    ),
                })
            }
        };
        Self::from_urdf_file(&urdf_path, parsed.fingers)
    }
}

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

fn tree_error(message: String) -> Error {
    Error::InvalidTree { message }
}

fn build(robot: &UrdfRobot, urdf_text: String, specs: Vec<FingerSpec>) -> Result<Hand> {
    check_size(robot)?;
    let tree = Tree::new(robot)?;
    let root = tree.root(robot)?;
    let order = tree.joint_order(robot, root)?;
    let new_index: HashMap<usize, usize> = order.iter().enumerate().map(|(n, &o)| (o, n)).collect();
    let (mut joints, dofs) = build_joints(robot, &order, &tree.link_index)?;
    resolve_mimics(robot, &order, &new_index, &tree.joint_index, &mut joints)?;
    let links: Vec<Link> = robot
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| Link {
            name: l.name.clone(),
            parent_joint: tree.parent_of[i].map(|o| new_index[&o]),
            collisions: l.collisions.clone(),
        })
        .collect();

    let mut hand = Hand {
        name: robot.name.clone(),
        links,
        joints,
        root,
        dofs,
        fingers: Vec::new(),
        urdf_text,
        urdf_path: None,
        scale: 0.0,
        id: crate::model::hand::HandId::new(),
    };
    hand.fingers = build_fingers(&hand, &tree.link_index, specs)?;
    hand.scale = characteristic_scale(&hand);
    Ok(hand)
}

/// Fails on more than [`MAX_LINKS`] links or joints, and on no link at all.
fn check_size(robot: &UrdfRobot) -> Result<()> {
    if robot.links.len() > MAX_LINKS || robot.joints.len() > MAX_LINKS {
        return Err(tree_error(format!(
            "{} links and {} joints exceed the limit of {MAX_LINKS}",
            robot.links.len(),
            robot.joints.len()
        )));
    }
    if robot.links.is_empty() {
        return Err(tree_error("the URDF has no links".to_owned()));
    }
    Ok(())
}

/// The links and joints of a URDF as a tree, indices as in the file.
struct Tree<'a> {
    /// Index of each link by name.
    link_index: HashMap<&'a str, usize>,
    /// Index of each joint by name.
    joint_index: HashMap<&'a str, usize>,
    /// The joint whose child each link is, if any.
    parent_of: Vec<Option<usize>>,
    /// The joints whose parent each link is, in file order.
    children: Vec<Vec<usize>>,
}

impl<'a> Tree<'a> {
    /// Indexes the links and joints, checking unique names, joints naming
    /// existing links, and one parent per link (in that order, link by link
    /// then joint by joint).
    fn new(robot: &'a UrdfRobot) -> Result<Self> {
        let mut link_index = HashMap::with_capacity(robot.links.len());
        for (i, l) in robot.links.iter().enumerate() {
            if link_index.insert(l.name.as_str(), i).is_some() {
                return Err(tree_error(format!("link '{}' is defined twice", l.name)));
            }
        }
        let mut joint_index = HashMap::with_capacity(robot.joints.len());
        let mut parent_of = vec![None; robot.links.len()];
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
        for (i, j) in robot.joints.iter().enumerate() {
            if joint_index.insert(j.name.as_str(), i).is_some() {
                return Err(tree_error(format!("joint '{}' is defined twice", j.name)));
            }
            let find = |name: &str, role: &str| {
                link_index.get(name).copied().ok_or_else(|| {
                    tree_error(format!(
                        "joint '{}' names a missing {role} link '{name}'",
                        j.name
                    ))
                })
            };
            let parent = find(&j.parent, "parent")?;
            let child = find(&j.child, "child")?;
            if let Some(other) = parent_of[child].replace(i) {
                return Err(tree_error(format!(
                    "link '{}' is the child of both '{}' and '{}'",
                    j.child, robot.joints[other].name, j.name
                )));
            }
            children[parent].push(i);
        }
        Ok(Self {
            link_index,
            joint_index,
            parent_of,
            children,
        })
    }

    /// The one link without a parent joint.
    fn root(&self, robot: &UrdfRobot) -> Result<usize> {
        let roots: Vec<usize> = (0..robot.links.len())
            .filter(|&l| self.parent_of[l].is_none())
            .collect();
        match roots.as_slice() {
            [r] => Ok(*r),
            [] => Err(tree_error(
                "every link has a parent: the joints form a cycle".to_owned(),
            )),
            many => {
                let names: Vec<&str> = many
                    .iter()
                    .take(5)
                    .map(|&l| robot.links[l].name.as_str())
                    .collect();
                Err(tree_error(format!(
                    "{} links have no parent joint (several roots): {}",
                    many.len(),
                    names.join(", ")
                )))
            }
        }
    }

    /// The joints in depth-first pre-order from the root, children in file
    /// order: every joint after its parent's, each finger's chain together,
    /// fingers as in the file. Fails when a joint is not reached (a cycle).
    fn joint_order(&self, robot: &UrdfRobot, root: usize) -> Result<Vec<usize>> {
        let mut order = Vec::with_capacity(robot.joints.len());
        let mut stack: Vec<usize> = self.children[root].iter().rev().copied().collect();
        while let Some(j) = stack.pop() {
            order.push(j);
            let child = self.link_index[robot.joints[j].child.as_str()];
            stack.extend(self.children[child].iter().rev());
        }
        if order.len() != robot.joints.len() {
            return Err(tree_error(
                "some links are not reachable from the root: the joints form a cycle".to_owned(),
            ));
        }
        Ok(order)
    }
}

/// The joints in `order`, and a DOF for each movable joint that mimics none
/// (couplings of mimic joints are left to [`resolve_mimics`]). Checks each
/// joint's limits, then its axis, joint by joint.
fn build_joints(
    robot: &UrdfRobot,
    order: &[usize],
    link_index: &HashMap<&str, usize>,
) -> Result<(Vec<Joint>, Vec<Dof>)> {
    let mut joints = Vec::with_capacity(order.len());
    let mut dofs = Vec::new();
    for &o in order {
        let j = &robot.joints[o];
        let (lower, upper) = limits_of(j)?;
        let axis = axis_of(j)?;
        let coupling = if j.kind == JointKind::Fixed || j.mimic.is_some() {
            None
        } else {
            dofs.push(Dof {
                joint: joints.len(),
                lower,
                upper,
            });
            Some(Coupling {
                dof: dofs.len() - 1,
                multiplier: 1.0,
                offset: 0.0,
            })
        };
        joints.push(Joint {
            name: j.name.clone(),
            kind: j.kind,
            parent_link: link_index[j.parent.as_str()],
            child_link: link_index[j.child.as_str()],
            origin: j.origin,
            axis,
            lower,
            upper,
            effort: j.effort,
            coupling,
            is_mimic: j.mimic.is_some(),
        });
    }
    Ok((joints, dofs))
}

/// The joint's unit axis; a fixed joint with a zero axis gets `x`, a movable
/// one fails.
fn axis_of(j: &UrdfJoint) -> Result<Unit<nalgebra::Vector3<f64>>> {
    let norm = j.axis.norm();
    if j.kind == JointKind::Fixed || norm > 1e-12 {
        Ok(Unit::new_normalize(if norm > 1e-12 {
            j.axis
        } else {
            nalgebra::Vector3::x()
        }))
    } else {
        Err(tree_error(format!("joint '{}' has a zero axis", j.name)))
    }
}

fn limits_of(j: &UrdfJoint) -> Result<(f64, f64)> {
    let bad = |lower: f64, upper: f64| Error::InvalidJointLimits {
        joint: j.name.clone(),
        lower,
        upper,
    };
    match j.kind {
        JointKind::Fixed => Ok((0.0, 0.0)),
        JointKind::Continuous => Ok((f64::NEG_INFINITY, f64::INFINITY)),
        JointKind::Revolute | JointKind::Prismatic => {
            let (lower, upper) = j.limits.ok_or_else(|| Error::InvalidTree {
                message: format!("joint '{}' is {:?} but has no <limit>", j.name, j.kind),
            })?;
            if lower > upper || !lower.is_finite() || !upper.is_finite() {
                return Err(bad(lower, upper));
            }
            Ok((lower, upper))
        }
    }
}

/// Folds every `<mimic>` (chains included) into a coupling on an independent DOF.
fn resolve_mimics(
    robot: &UrdfRobot,
    order: &[usize],
    new_index: &HashMap<usize, usize>,
    joint_index: &HashMap<&str, usize>,
    joints: &mut [Joint],
) -> Result<()> {
    for (n, &o) in order.iter().enumerate() {
        let Some(first) = &robot.joints[o].mimic else {
            continue;
        };
        if robot.joints[o].kind == JointKind::Fixed {
            continue;
        }
        let name = &robot.joints[o].name;
        let (mut multiplier, mut offset) = (first.multiplier, first.offset);
        let mut target = first.joint.as_str();
        let mut steps = 0;
        let coupling = loop {
            let err = |message: &str| Error::InvalidMimic {
                joint: name.clone(),
                target: target.to_owned(),
                message: message.to_owned(),
            };
            let &t = joint_index
                .get(target)
                .ok_or_else(|| err("no joint has that name"))?;
            let tj = &robot.joints[t];
            if tj.kind == JointKind::Fixed {
                return Err(err("the named joint is fixed"));
            }
            if t == o {
                return Err(err("the joint mimics itself"));
            }
            match &tj.mimic {
                None => {
                    let base = joints[new_index[&t]]
                        .coupling
                        .ok_or_else(|| err("the named joint has no degree of freedom"))?;
                    break Coupling {
                        dof: base.dof,
                        multiplier,
                        offset,
                    };
                }
                Some(next) => {
                    steps += 1;
                    if steps > order.len() {
                        return Err(err("the mimic chain is a cycle"));
                    }
                    // q = m * (m2 * q2 + o2) + o
                    offset += multiplier * next.offset;
                    multiplier *= next.multiplier;
                    target = next.joint.as_str();
                }
            }
        };
        if !coupling.multiplier.is_finite() || !coupling.offset.is_finite() {
            return Err(Error::InvalidMimic {
                joint: name.clone(),
                target: first.joint.clone(),
                message: "multiplier or offset is not finite".to_owned(),
            });
        }
        joints[n].coupling = Some(coupling);
    }
    Ok(())
}

fn build_fingers(
    hand: &Hand,
    link_index: &HashMap<&str, usize>,
    specs: Vec<FingerSpec>,
) -> Result<Vec<Finger>> {
    let mut fingers: Vec<Finger> = Vec::with_capacity(specs.len());
    for spec in specs {
        if fingers.iter().any(|f| f.spec.name == spec.name) {
            return Err(Error::InvalidFinger {
                finger: spec.name,
                message: "two fingers have this name".to_owned(),
            });
        }
        let geometry = spec.geometry()?;
        let &link = link_index
            .get(spec.link.as_str())
            .ok_or_else(|| Error::InvalidFinger {
                finger: spec.name.clone(),
                message: format!("link '{}' is not in the URDF", spec.link),
            })?;
        let mut chain = Vec::new();
        let mut at = link;
        while let Some(j) = hand.links[at].parent_joint {
            chain.push(j);
            at = hand.joints[j].parent_link;
        }
        chain.reverse();
        let mut dofs: Vec<usize> = chain
            .iter()
            .filter_map(|&j| hand.joints[j].coupling.map(|c| c.dof))
            .collect();
        dofs.sort_unstable();
        dofs.dedup();
        let mut steps = Vec::new();
        let mut pending = nalgebra::Isometry3::identity();
        for &j in &chain {
            let joint = &hand.joints[j];
            pending *= joint.origin;
            if let Some(c) = joint.coupling {
                let local = dofs.binary_search(&c.dof).unwrap_or(0);
                steps.push(ChainStep {
                    origin: pending,
                    shift_only: crate::model::kinematics::is_shift(&pending),
                    joint: j,
                    local,
                    coupling: c,
                    kind: joint.kind,
                    axis: joint.axis,
                });
                pending = nalgebra::Isometry3::identity();
            }
        }
        fingers.push(Finger {
            spec,
            link,
            chain,
            dofs,
            geometry,
            steps,
            tail: pending,
            tail_shift_only: crate::model::kinematics::is_shift(&pending),
        });
    }
    Ok(fingers)
}

fn characteristic_scale(hand: &Hand) -> f64 {
    let q = hand.mid_configuration();
    let Ok(poses) = hand.link_poses(&q) else {
        return 0.1;
    };
    let distances: Vec<f64> = hand
        .fingers
        .iter()
        .map(|f| {
            (poses[f.link] * nalgebra::Point3::from(f.spec.segment_end))
                .coords
                .norm()
        })
        .collect();
    let mean = distances.iter().sum::<f64>() / distances.len().max(1) as f64;
    if mean.is_finite() && mean > 1e-6 {
        mean
    } else {
        0.1
    }
}
