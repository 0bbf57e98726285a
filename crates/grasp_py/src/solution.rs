//! `Solution`: a solve's answer with every name resolved (its contacts are
//! `ContactReport`s, `contact_report.rs`).
//!
//! A `Solution` of a solve shares its joint names with the `Hand` and formats
//! the reason of an infeasible answer only when it is read: making one costs no
//! string per joint, and reading a field gives what an eager copy would.

use std::sync::{Arc, OnceLock};

use grasp_core::{Hand, SolveOptions};
use nalgebra::Isometry3;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::collision::PyCollision;
use crate::contact_report::PyContactReport;
use crate::conv::{isometry, isometry_to_py, vec_to_py};
use crate::errors::option_error;
use crate::joint_names::JointNames;

/// What the reason of an infeasible solve is formatted from, and the text once it is.
#[derive(Debug, Clone)]
struct Unverified {
    hand: Arc<Hand>,
    /// The tolerances the text quotes.
    options: SolveOptions,
    core: grasp_core::Solution,
    text: OnceLock<String>,
}

/// `Solution.reason`.
#[derive(Debug, Clone)]
enum Reason {
    /// A feasible solve's: "verified".
    Verified,
    /// An infeasible solve's: formatted from the core's answer when first read.
    Infeasible(Box<Unverified>),
    /// `from_dict`'s: the text it was given.
    Given(String),
}

impl Reason {
    fn text(&self) -> &str {
        match self {
            Self::Verified => "verified",
            Self::Infeasible(u) => u.text.get_or_init(|| u.core.reason(&u.hand, &u.options)),
            Self::Given(text) => text,
        }
    }
}

/// The result of a solve: a verified configuration, or the best one found and why it fails.
///
/// `wrist` is X_WH, the URDF root link in the world frame; joint values are in
/// rad (revolute) or m (prismatic); errors in metres.
#[pyclass(name = "Solution", module = "pinchgrasp", frozen)]
#[derive(Debug, Clone)]
pub(crate) struct PySolution {
    feasible: bool,
    pub(crate) wrist: Isometry3<f64>,
    /// Names of `joint_values` (a solve's: the hand's, shared).
    joint_names: Arc<JointNames>,
    /// Value (rad or m) of every movable joint, topological order.
    joint_values: Vec<f64>,
    dofs: Vec<f64>,
    contacts: Vec<PyContactReport>,
    reason: Reason,
    termination: &'static str,
    iterations: usize,
    restarts: usize,
    penalty: f64,
    limit_violations: Vec<(String, f64, f64, f64)>,
    criteria: grasp_core::Criteria,
    wrist_box_violation: f64,
    approach_violation: f64,
    /// Collisions of the configuration; `None` when no obstacle was given.
    collisions: Option<Vec<PyCollision>>,
}

impl PySolution {
    /// Resolves the finger and obstacle names of a core solution; `joint_names`
    /// are the hand's movable joints (shared), and the reason of an infeasible
    /// answer is formatted from `s` when first read.
    pub(crate) fn new(
        hand: &Arc<Hand>,
        joint_names: &Arc<JointNames>,
        options: &SolveOptions,
        s: grasp_core::Solution,
        obstacle_names: &[String],
    ) -> Self {
        let contacts = s
            .contacts
            .iter()
            .map(|c| PyContactReport {
                finger: hand
                    .fingers()
                    .get(c.finger)
                    .map_or_else(String::new, |f| f.spec.name.clone()),
                grasp: c.grasp.as_str(),
                position_error: c.position_error,
                axis_dot: c.axis_dot,
                pad_dot: c.pad_dot,
                slide: c.slide,
                position_ok: c.position_ok,
                orientation_ok: c.orientation_ok,
                pad_ok: c.pad_ok,
                ok: c.ok(),
            })
            .collect();
        let limit_violations = s
            .limit_violations
            .iter()
            .map(|v| {
                let name = hand
                    .joints()
                    .get(v.joint)
                    .map_or_else(String::new, |j| j.name.clone());
                (name, v.value, v.lower, v.upper)
            })
            .collect();
        let collisions = s
            .collisions
            .as_ref()
            .map(|r| PyCollision::from_report(hand, obstacle_names, r));
        let reason = if s.feasible {
            Reason::Verified
        } else {
            Reason::Infeasible(Box::new(Unverified {
                hand: Arc::clone(hand),
                options: *options,
                core: s.clone(),
                text: OnceLock::new(),
            }))
        };
        Self {
            feasible: s.feasible,
            wrist: s.wrist,
            joint_names: Arc::clone(joint_names),
            joint_values: s.joints,
            dofs: s.dofs,
            contacts,
            reason,
            termination: s.termination.as_str(),
            iterations: s.iterations,
            restarts: s.restarts,
            penalty: s.penalty,
            limit_violations,
            criteria: s.criteria,
            wrist_box_violation: s.wrist_box_violation,
            approach_violation: s.approach_violation,
            collisions,
        }
    }

    /// (joint name, value (rad or m)) of every movable joint, in order.
    pub(crate) fn named_joints(&self) -> impl Iterator<Item = (&str, f64)> + '_ {
        self.joint_names
            .text
            .iter()
            .map(String::as_str)
            .zip(self.joint_values.iter().copied())
    }

    fn max_error(&self) -> f64 {
        self.contacts
            .iter()
            .map(|c| c.position_error)
            .fold(0.0, f64::max)
    }

    fn joints_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let names = self.joint_names.py(py)?;
        for (name, value) in names.iter().zip(&self.joint_values) {
            d.set_item(name, value)?;
        }
        Ok(d)
    }

    fn criteria_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("min_joint_margin", self.criteria.min_joint_margin)?;
        d.set_item("mean_joint_margin", self.criteria.mean_joint_margin)?;
        d.set_item("max_normal_force", self.criteria.max_normal_force.clone())?;
        Ok(d)
    }

    fn slides_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for c in &self.contacts {
            if let Some(slide) = c.slide {
                d.set_item(&c.finger, slide)?;
            }
        }
        Ok(d)
    }
}

#[pymethods]
impl PySolution {
    /// True when every contact verifies and every joint is within its limits.
    #[getter]
    fn feasible(&self) -> bool {
        self.feasible
    }

    /// Wrist pose X_WH (world <- URDF root link) as a (4, 4) float64 array.
    #[getter]
    fn wrist<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        isometry_to_py(py, &self.wrist)
    }

    /// Joint name -> value (rad or m) for every movable joint, mimic joints included.
    #[getter]
    fn joints<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.joints_dict(py)
    }

    /// DOF values (rad or m), shape (n_dofs,), in `Hand.dof_names` order.
    #[getter]
    fn dofs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to_py(py, &self.dofs)
    }

    /// Finger name -> slide along its distal segment (m), pinch contacts only.
    #[getter]
    fn slides<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.slides_dict(py)
    }

    /// One report per contact, input order.
    #[getter]
    fn contacts(&self) -> Vec<PyContactReport> {
        self.contacts.clone()
    }

    /// Position error of every contact (m), shape (n,).
    #[getter]
    fn errors<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let e: Vec<f64> = self.contacts.iter().map(|c| c.position_error).collect();
        vec_to_py(py, &e)
    }

    /// Largest contact position error (m).
    #[getter]
    fn max_position_error(&self) -> f64 {
        self.max_error()
    }

    /// "verified", or which contacts and joints fail and by how much.
    #[getter]
    fn reason(&self) -> &str {
        self.reason.text()
    }

    /// Why the solve stopped: "verified", "restarts_exhausted" or "time_budget".
    #[getter]
    fn termination(&self) -> &'static str {
        self.termination
    }

    /// Levenberg-Marquardt iterations over all starts.
    #[getter]
    fn iterations(&self) -> usize {
        self.iterations
    }

    /// Starts after the first one.
    #[getter]
    fn restarts(&self) -> usize {
        self.restarts
    }

    /// Final equality-penalty weight of the start that produced this answer.
    #[getter]
    fn penalty(&self) -> f64 {
        self.penalty
    }

    /// Finger name of each contact, input order.
    #[getter]
    fn fingers(&self) -> Vec<String> {
        self.contacts.iter().map(|c| c.finger.clone()).collect()
    }

    /// (joint name, value, lower, upper) of each joint outside its limits (mimic joints only).
    #[getter]
    fn limit_violations(&self) -> Vec<(String, f64, f64, f64)> {
        self.limit_violations.clone()
    }

    /// Criteria of the configuration: "min_joint_margin" and "mean_joint_margin"
    /// (normalised distance of the joints to their limits, in [0, 0.5]) and
    /// "max_normal_force" (per contact, the largest force in N the finger can press
    /// along the normal within its joint effort limits; inf when unlimited).
    #[getter]
    fn criteria<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.criteria_dict(py)
    }

    /// How far (m) the wrist origin is outside the `wrist_box` (0 inside or without one).
    #[getter]
    fn wrist_box_violation(&self) -> f64 {
        self.wrist_box_violation
    }

    /// Angle (rad) by which the approach axis is outside its cone (0 inside or without one).
    #[getter]
    fn approach_violation(&self) -> f64 {
        self.approach_violation
    }

    /// True when the configuration collides with neither the obstacles nor
    /// itself; None when the solve had no obstacles.
    #[getter]
    fn collision_free(&self) -> Option<bool> {
        self.collisions.as_ref().map(Vec::is_empty)
    }

    /// The colliding links (empty when collision-free or unchecked).
    #[getter]
    fn collisions(&self) -> Vec<PyCollision> {
        self.collisions.clone().unwrap_or_default()
    }

    /// The Solution a `to_dict()` came from (for results read back from JSON).
    ///
    /// Raises
    /// ------
    /// OptionError
    ///     For a missing key or a value of the wrong kind; TransformError for a
    ///     wrist that is not a rigid transform.
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyDict>) -> PyResult<Self> {
        let get = |key: &'static str| -> PyResult<Bound<'_, PyAny>> {
            d.get_item(key)?
                .ok_or_else(|| option_error("solution dict", format!("missing key '{key}'")).into())
        };
        let named =
            |key: &'static str, text: &str, choices: &[&'static str]| -> PyResult<&'static str> {
                choices
                    .iter()
                    .find(|c| **c == text)
                    .copied()
                    .ok_or_else(|| {
                        option_error("solution dict", format!("unknown {key} '{text}'")).into()
                    })
            };
        let mut wrist = isometry(&get("wrist")?, "solution wrist")?;
        if let Some(q) = d.get_item("wrist_quaternion")? {
            let [x, y, z, w]: [f64; 4] = q.extract()?;
            let quaternion = nalgebra::Quaternion::new(w, x, y, z);
            if (quaternion.norm() - 1.0).abs() > 1e-9 {
                return Err(option_error(
                    "solution dict",
                    "'wrist_quaternion' is not a unit quaternion",
                )
                .into());
            }
            let exact = nalgebra::UnitQuaternion::new_unchecked(quaternion);
            if exact.angle_to(&wrist.rotation) > 1e-9 {
                return Err(option_error(
                    "solution dict",
                    "'wrist' and 'wrist_quaternion' disagree",
                )
                .into());
            }
            wrist.rotation = exact;
        }
        let joints_dict = get("joints")?;
        let joints_dict = joints_dict
            .cast::<PyDict>()
            .map_err(|_| option_error("solution dict", "'joints' must be a dict"))?;
        let mut joint_names = Vec::with_capacity(joints_dict.len());
        let mut joint_values = Vec::with_capacity(joints_dict.len());
        for (k, v) in joints_dict.iter() {
            joint_names.push(k.extract::<String>()?);
            joint_values.push(v.extract::<f64>()?);
        }
        let mut contacts = Vec::new();
        for c in get("contacts")?.try_iter()? {
            let c = c?;
            let c = c
                .cast::<PyDict>()
                .map_err(|_| option_error("solution dict", "each contact must be a dict"))?;
            contacts.push(PyContactReport::from_dict(c)?);
        }
        let termination: String = get("termination")?.extract()?;
        let criteria = get("criteria")?;
        let criteria = criteria
            .cast::<PyDict>()
            .map_err(|_| option_error("solution dict", "'criteria' must be a dict"))?;
        let crit = |key: &'static str| -> PyResult<Bound<'_, PyAny>> {
            criteria.get_item(key)?.ok_or_else(|| {
                option_error("solution dict", format!("criteria lack '{key}'")).into()
            })
        };
        Ok(Self {
            feasible: get("feasible")?.extract()?,
            wrist,
            joint_names: Arc::new(JointNames::new(joint_names)),
            joint_values,
            dofs: get("dofs")?.extract()?,
            contacts,
            reason: Reason::Given(get("reason")?.extract()?),
            termination: named(
                "termination",
                &termination,
                &[
                    "verified",
                    "restarts_exhausted",
                    "time_budget",
                    "unreachable",
                ],
            )?,
            iterations: get("iterations")?.extract()?,
            restarts: get("restarts")?.extract()?,
            penalty: get("penalty")?.extract()?,
            limit_violations: get("limit_violations")?.extract()?,
            criteria: grasp_core::Criteria {
                min_joint_margin: crit("min_joint_margin")?.extract()?,
                mean_joint_margin: crit("mean_joint_margin")?.extract()?,
                max_normal_force: crit("max_normal_force")?.extract()?,
            },
            wrist_box_violation: get("wrist_box_violation")?.extract()?,
            approach_violation: get("approach_violation")?.extract()?,
            collisions: match d.get_item("collisions")? {
                Some(list) if !list.is_none() => Some(
                    list.try_iter()?
                        .map(|item| PyCollision::from_dict(&item?))
                        .collect::<PyResult<Vec<_>>>()?,
                ),
                _ => None,
            },
        })
    }

    /// Pickles losslessly by `to_dict` (`from_dict` rebuilds it).
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyDict>,))> {
        let rebuild = slf.get_type().getattr("from_dict")?;
        Ok((rebuild, (slf.get().to_dict(slf.py())?,)))
    }

    /// A plain, JSON-serialisable dict of every field.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("feasible", self.feasible)?;
        let h = self.wrist.to_homogeneous();
        let rows: Vec<Vec<f64>> = (0..4)
            .map(|i| (0..4).map(|j| h[(i, j)]).collect())
            .collect();
        d.set_item("wrist", rows)?;
        // The exact internal rotation (x, y, z, w), so that `from_dict` is lossless.
        let q = self.wrist.rotation.coords;
        d.set_item("wrist_quaternion", vec![q.x, q.y, q.z, q.w])?;
        d.set_item("joints", self.joints_dict(py)?)?;
        d.set_item("dofs", self.dofs.clone())?;
        d.set_item("slides", self.slides_dict(py)?)?;
        let contacts = PyList::empty(py);
        for c in &self.contacts {
            contacts.append(c.to_dict(py)?)?;
        }
        d.set_item("contacts", contacts)?;
        let errors: Vec<f64> = self.contacts.iter().map(|c| c.position_error).collect();
        d.set_item("errors", errors)?;
        d.set_item("max_position_error", self.max_error())?;
        d.set_item("reason", self.reason.text())?;
        d.set_item("termination", self.termination)?;
        d.set_item("iterations", self.iterations)?;
        d.set_item("restarts", self.restarts)?;
        d.set_item("penalty", self.penalty)?;
        d.set_item("fingers", self.fingers())?;
        let violations: Vec<Vec<Py<PyAny>>> = self
            .limit_violations
            .iter()
            .map(|(n, v, l, u)| {
                Ok(vec![
                    n.into_pyobject(py)?.into_any().unbind(),
                    v.into_pyobject(py)?.into_any().unbind(),
                    l.into_pyobject(py)?.into_any().unbind(),
                    u.into_pyobject(py)?.into_any().unbind(),
                ])
            })
            .collect::<PyResult<_>>()?;
        d.set_item("limit_violations", violations)?;
        d.set_item("criteria", self.criteria_dict(py)?)?;
        d.set_item("wrist_box_violation", self.wrist_box_violation)?;
        d.set_item("approach_violation", self.approach_violation)?;
        d.set_item("collision_free", self.collision_free())?;
        match &self.collisions {
            Some(list) => {
                let items = list
                    .iter()
                    .map(|c| c.to_dict(py))
                    .collect::<PyResult<Vec<_>>>()?;
                d.set_item("collisions", items)?;
            }
            None => d.set_item("collisions", py.None())?,
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Solution(feasible={}, max_error={:.3} mm, iterations={}, restarts={})",
            if self.feasible { "True" } else { "False" },
            self.max_error() * 1e3,
            self.iterations,
            self.restarts
        )
    }
}
