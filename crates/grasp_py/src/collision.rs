//! Obstacle lists and collision reports across the boundary (the meshes are
//! `collision_mesh.rs`).

use std::sync::Arc;

use grasp_core::collision::{
    CollisionDepth, CollisionOther, CollisionReport, CollisionScene, CollisionSettings, Obstacle,
};
use grasp_core::Hand;
use nalgebra::Isometry3;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::collision_mesh::PyCollisionMesh;
use crate::conv::isometry;
use crate::errors::{shape_error, PyGraspError};
use crate::hand::PyHand;

/// One colliding link of a solution.
#[pyclass(name = "Collision", module = "pinchgrasp", frozen, get_all)]
#[derive(Debug, Clone)]
pub(crate) struct PyCollision {
    /// The colliding link (URDF name).
    pub(crate) link: String,
    /// What it collides with: an obstacle's name or another link's name.
    pub(crate) other: String,
    /// ``"object"`` or ``"link"``.
    pub(crate) kind: &'static str,
    /// Penetration depth (m), above the collision tolerance.
    pub(crate) depth: f64,
    /// A witness point on the link, world frame (m), as a 3-tuple.
    pub(crate) point: (f64, f64, f64),
}

#[pymethods]
impl PyCollision {
    fn __repr__(&self) -> String {
        format!(
            "Collision(link={:?}, {} {:?}, depth={:.3} mm)",
            self.link,
            self.kind,
            self.other,
            self.depth * 1e3
        )
    }
}

impl PyCollision {
    /// The report with names resolved.
    pub(crate) fn from_report(
        hand: &Hand,
        obstacle_names: &[String],
        report: &CollisionReport,
    ) -> Vec<Self> {
        let link_name = |i: usize| {
            hand.links()
                .get(i)
                .map_or_else(String::new, |l| l.name.clone())
        };
        report
            .hits
            .iter()
            .map(|h| {
                let (kind, other) = match h.other {
                    CollisionOther::Object(o) => {
                        ("object", obstacle_names.get(o).cloned().unwrap_or_default())
                    }
                    CollisionOther::Link(l) => ("link", link_name(l)),
                };
                Self {
                    link: link_name(h.link),
                    other,
                    kind,
                    depth: h.depth,
                    point: (h.point.x, h.point.y, h.point.z),
                }
            })
            .collect()
    }

    /// As a dict of plain values.
    pub(crate) fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("link", &self.link)?;
        d.set_item("other", &self.other)?;
        d.set_item("kind", self.kind)?;
        d.set_item("depth", self.depth)?;
        d.set_item("point", vec![self.point.0, self.point.1, self.point.2])?;
        Ok(d)
    }

    /// From [`Self::to_dict`]'s output.
    pub(crate) fn from_dict(d: &Bound<'_, PyAny>) -> PyResult<Self> {
        let kind: String = d.get_item("kind")?.extract()?;
        let point: [f64; 3] = d.get_item("point")?.extract()?;
        Ok(Self {
            link: d.get_item("link")?.extract()?,
            other: d.get_item("other")?.extract()?,
            kind: if kind == "link" { "link" } else { "object" },
            depth: d.get_item("depth")?.extract()?,
            point: (point[0], point[1], point[2]),
        })
    }
}

/// Collision keyword arguments shared by `solve` and `solve_batch`.
pub(crate) struct CollisionArgs<'a, 'py> {
    pub(crate) obstacles: Option<&'a Bound<'py, PyAny>>,
    pub(crate) avoid: bool,
    pub(crate) self_collision: bool,
    pub(crate) tolerance: f64,
    pub(crate) contact_region: f64,
    /// `collision_depth`: `"first"` or `"deepest"`.
    pub(crate) depth: &'a str,
}

/// The `collision_depth` argument (checked with or without obstacles).
fn collision_depth(name: &str) -> PyResult<CollisionDepth> {
    match name {
        "first" => Ok(CollisionDepth::First),
        "deepest" => Ok(CollisionDepth::Deepest),
        other => Err(crate::errors::option_error(
            "collision_depth",
            format!("must be 'first' or 'deepest', not {other:?}"),
        )
        .into()),
    }
}

/// The scene of `args` (`None` without obstacles) and the obstacle names.
///
/// `obstacles` is a sequence whose items are a `pinchgrasp.Mesh` (or a
/// `CollisionMesh`), placed at the identity, or a `(mesh, X_WO)` pair.
pub(crate) fn scene_from_args(
    py: Python<'_>,
    hand: &PyHand,
    args: &CollisionArgs<'_, '_>,
) -> PyResult<(Option<Arc<CollisionScene>>, Vec<String>)> {
    let depth = collision_depth(args.depth)?;
    let Some(list) = args.obstacles else {
        if args.avoid {
            return Err(crate::errors::option_error(
                "avoid_collisions",
                "needs obstacles (a list of Mesh or (Mesh, X_WO) pairs)",
            )
            .into());
        }
        return Ok((None, Vec::new()));
    };
    let mut obstacles = Vec::new();
    for item in list.try_iter()? {
        let item = item?;
        let (mesh_obj, pose) = if let Ok(t) = item.cast::<PyTuple>() {
            if t.len() != 2 {
                return Err(shape_error(
                    "obstacle",
                    "a Mesh or a (Mesh, X_WO) pair",
                    format!("a tuple of {}", t.len()),
                )
                .into());
            }
            (
                t.get_item(0)?,
                Some(isometry(&t.get_item(1)?, "obstacle pose X_WO")?),
            )
        } else {
            (item, None)
        };
        let core_obj = if mesh_obj.is_instance_of::<PyCollisionMesh>() {
            mesh_obj
        } else {
            mesh_obj.getattr("core").map_err(|_| {
                shape_error(
                    "obstacle",
                    "a pinchgrasp.Mesh or a (Mesh, X_WO) pair",
                    mesh_obj
                        .get_type()
                        .name()
                        .map_or_else(|_| "?".into(), |n| n.to_string()),
                )
            })?
        };
        let mesh: PyRef<'_, PyCollisionMesh> = core_obj.extract()?;
        obstacles.push(Obstacle {
            mesh: Arc::clone(&mesh.inner),
            pose: pose.unwrap_or_else(Isometry3::identity),
        });
    }
    let names = obstacles.iter().map(|o| o.mesh.name().to_owned()).collect();
    let settings = CollisionSettings {
        avoid: args.avoid,
        self_collision: args.self_collision,
        tolerance: args.tolerance,
        contact_region: args.contact_region,
        depth,
        ..CollisionSettings::default()
    };
    let model = hand.collision_model(py)?;
    let scene =
        CollisionScene::new(&hand.inner, model, obstacles, settings).map_err(PyGraspError)?;
    Ok((Some(Arc::new(scene)), names))
}
