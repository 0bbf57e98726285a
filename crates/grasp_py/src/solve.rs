//! `solve`: argument handling around [`grasp_core::solve`].

use std::sync::Arc;

use grasp_core::batch::{BatchOptions, BatchProblem};
use grasp_core::{Error, GraspType, Initial, SolveOptions};
use pyo3::prelude::*;
use pyo3::types::PyMapping;

use crate::collision::{scene_from_args, CollisionArgs};
use crate::constraints::{
    approach as approach_cone, joint_values, named, wrist_box as one_wrist_box,
};
use crate::conv::{isometry, non_negative, rows3};
use crate::errors::{shape_error, PyGraspError};
use crate::hand::{dofs_from_mapping, PyHand};
use crate::options::PySolveOptions;
use crate::run::run;
use crate::solution::PySolution;

/// The `grasp` argument: one grasp type for all contacts, or one per contact.
#[derive(Debug, Clone, FromPyObject)]
pub(crate) enum GraspArg {
    /// "pinch" or "precision" for every contact.
    One(String),
    /// One grasp type per contact.
    Many(Vec<String>),
}

impl Default for GraspArg {
    fn default() -> Self {
        Self::One("pinch".to_owned())
    }
}

impl GraspArg {
    /// The parsed grasp types.
    ///
    /// # Errors
    /// `UnknownNameError` for a name other than "pinch" or "precision".
    pub(crate) fn types(&self) -> PyResult<Vec<GraspType>> {
        let names = match self {
            Self::One(s) => std::slice::from_ref(s),
            Self::Many(v) => v.as_slice(),
        };
        names
            .iter()
            .map(|n| n.parse::<GraspType>().map_err(|e| PyGraspError(e).into()))
            .collect()
    }
}

/// The finger names of the contacts: the given ones, or all of the hand's when they match `n`.
fn finger_names(
    hand: &grasp_core::Hand,
    fingers: Option<Vec<String>>,
    n: usize,
) -> PyResult<Vec<String>> {
    if let Some(f) = fingers {
        return Ok(f);
    }
    let all = hand.finger_names();
    if all.len() != n {
        return Err(shape_error(
            "fingers",
            format!(
                "a list of {n} finger names (fingers=None means all {} fingers of the hand: {})",
                all.len(),
                all.join(", ")
            ),
            format!("None with {n} contacts"),
        )
        .into());
    }
    Ok(all.into_iter().map(str::to_owned).collect())
}

/// The start: None, a mapping with optional "wrist" and "joints", or a `Solution`.
fn initial_start(hand: &grasp_core::Hand, obj: Option<&Bound<'_, PyAny>>) -> PyResult<Initial> {
    let Some(obj) = obj else {
        return Ok(Initial::default());
    };
    if obj.is_none() {
        return Ok(Initial::default());
    }
    if let Ok(sol) = obj.cast::<PySolution>() {
        let sol = sol.get();
        let mut q = hand.mid_configuration();
        for (name, value) in sol.named_joints() {
            let j = hand.movable_joint_index(name).map_err(PyGraspError)?;
            if let (false, Some(c)) = (hand.joints()[j].is_mimic, hand.joints()[j].coupling) {
                q[c.dof] = value;
            }
        }
        return Ok(Initial {
            wrist: Some(sol.wrist),
            dofs: Some(q),
        });
    }
    let mapping = obj.cast::<PyMapping>().map_err(|_| {
        PyGraspError(Error::InvalidOption {
            option: "initial",
            message: "must be None, a Solution, or a mapping with keys \"wrist\" and/or \"joints\""
                .into(),
        })
    })?;
    let mut start = Initial::default();
    for item in mapping.items()?.iter() {
        let (key, value): (String, Bound<'_, PyAny>) = item.extract()?;
        match key.as_str() {
            "wrist" => start.wrist = Some(isometry(&value, "initial wrist")?),
            "joints" => {
                start.dofs = Some(dofs_from_mapping(
                    hand,
                    &value,
                    "initial joints",
                    hand.mid_configuration(),
                )?);
            }
            _ => {
                return Err(PyGraspError(Error::UnknownName {
                    kind: "initial key",
                    name: key,
                    known: "wrist, joints".into(),
                })
                .into())
            }
        }
    }
    Ok(start)
}

/// Solve for a wrist pose and joint values that realise the contacts.
#[pyfunction]
#[pyo3(
    signature = (
        hand, points, normals, *, fingers=None, grasp=GraspArg::default(), seed=0, initial=None,
        fixed_wrist=None, options=None, wrist_box=None, approach=None, hold=None, rest=None,
        obstacles=None, avoid_collisions=false, self_collision=true, collision_tolerance=1e-3,
        contact_region=0.015, collision_depth="first"
    ),
    text_signature = "(hand, points, normals, *, fingers=None, grasp='pinch', seed=0, \
                      initial=None, fixed_wrist=None, options=None, wrist_box=None, \
                      approach=None, hold=None, rest=None, obstacles=None, \
                      avoid_collisions=False, self_collision=True, \
                      collision_tolerance=0.001, contact_region=0.015, \
                      collision_depth='first')"
)]
#[allow(clippy::too_many_arguments, clippy::needless_pass_by_value)]
pub(crate) fn solve(
    py: Python<'_>,
    hand: &PyHand,
    points: &Bound<'_, PyAny>,
    normals: &Bound<'_, PyAny>,
    fingers: Option<Vec<String>>,
    grasp: GraspArg,
    seed: i128,
    initial: Option<&Bound<'_, PyAny>>,
    fixed_wrist: Option<&Bound<'_, PyAny>>,
    options: Option<PyRef<'_, PySolveOptions>>,
    wrist_box: Option<&Bound<'_, PyAny>>,
    approach: Option<&Bound<'_, PyAny>>,
    hold: Option<std::collections::HashMap<String, f64>>,
    rest: Option<std::collections::HashMap<String, f64>>,
    obstacles: Option<&Bound<'_, PyAny>>,
    avoid_collisions: bool,
    self_collision: bool,
    collision_tolerance: f64,
    contact_region: f64,
    collision_depth: &str,
) -> PyResult<PySolution> {
    let (scene, obstacle_names) = scene_from_args(
        py,
        hand,
        &CollisionArgs {
            obstacles,
            avoid: avoid_collisions,
            self_collision,
            tolerance: collision_tolerance,
            contact_region,
            depth: collision_depth,
        },
    )?;
    let wrist_box = wrist_box.map(one_wrist_box).transpose()?;
    let approach = approach.map(approach_cone).transpose()?;
    let (hold, rest) = (joint_values(hold), joint_values(rest));
    let seed = non_negative(seed, "seed")?;
    let points = rows3(points, "points")?;
    let normals = rows3(normals, "normals")?;
    let grasp = grasp.types()?;
    let fingers = finger_names(&hand.inner, fingers, points.len())?;
    let start = initial_start(&hand.inner, initial)?;
    let fixed = fixed_wrist
        .map(|w| isometry(w, "fixed_wrist"))
        .transpose()?;
    let options: SolveOptions = options.map(|o| o.inner).unwrap_or_default();
    let core = Arc::clone(&hand.inner);
    let solution = run(py, move || {
        let (hold, rest) = (named(&hold), named(&rest));
        let raw = BatchProblem {
            points,
            normals,
            fingers,
            grasp,
            fixed_wrist: fixed,
            wrist_box,
        };
        let build = BatchOptions {
            scene: scene.as_ref(),
            approach,
            hold: &hold,
            rest: &rest,
            ..BatchOptions::default()
        };
        let problem = build.problem(&core, &raw)?;
        grasp_core::solve(&core, &problem, &options, &start, seed)
    })?;
    Ok(PySolution::new(
        &hand.inner,
        &hand.joint_names,
        &options,
        solution,
        &obstacle_names,
    ))
}
