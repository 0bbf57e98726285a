//! `Hand`: a URDF kinematic tree plus finger specs, shared read-only.

use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use grasp_core::{Error, Hand};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyMapping, PyTuple};

use crate::conv::{isometry_to_py, vec_to_py};
use crate::errors::{option_error, PyGraspError};
use crate::finger::PyFingerSpec;
use crate::joint_names::JointNames;
use crate::run::run;

/// A robot hand: the URDF kinematic tree plus a `FingerSpec` per finger.
///
/// The hand frame is the frame of the URDF root link. Joint values are in
/// radians (revolute, continuous) or metres (prismatic). Immutable; safe to
/// share between threads.
#[pyclass(name = "Hand", module = "pinchgrasp", frozen)]
#[derive(Debug, Clone)]
pub(crate) struct PyHand {
    pub(crate) inner: Arc<Hand>,
    /// Names of the movable joints, topological order, shared by every `Solution`.
    pub(crate) joint_names: Arc<JointNames>,
    /// The collision model, built on first use.
    pub(crate) collision: Arc<std::sync::OnceLock<Arc<grasp_core::collision::HandCollision>>>,
}

fn specs(fingers: &[PyRef<'_, PyFingerSpec>]) -> Vec<grasp_core::FingerSpec> {
    fingers.iter().map(|f| f.inner.clone()).collect()
}

/// The built-in hand whose URDF text and finger specs are `hand`'s, if any
/// (the built-in hands are built once per process).
fn builtin_name(hand: &Hand) -> Option<&'static str> {
    static BUILTINS: OnceLock<Vec<(&'static str, Hand)>> = OnceLock::new();
    let builtins = BUILTINS.get_or_init(|| {
        Hand::builtin_names()
            .iter()
            .filter_map(|&name| Hand::builtin(name).ok().map(|h| (name, h)))
            .collect()
    });
    let same = |b: &Hand| {
        b.urdf_text() == hand.urdf_text()
            && b.fingers().len() == hand.fingers().len()
            && b.fingers()
                .iter()
                .zip(hand.fingers())
                .all(|(x, y)| x.spec == y.spec)
    };
    builtins
        .iter()
        .find(|(_, b)| same(b))
        .map(|(name, _)| *name)
}

/// `<dir>/<stem>.hand.toml` for `<dir>/<stem>.urdf`.
fn default_sidecar(urdf: &Path) -> PathBuf {
    let stem = urdf
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    urdf.with_file_name(format!("{stem}.hand.toml"))
}

impl PyHand {
    fn wrap(hand: Hand) -> Self {
        Self {
            joint_names: Arc::new(JointNames::new(
                hand.joint_names().into_iter().map(str::to_owned).collect(),
            )),
            inner: Arc::new(hand),
            collision: Arc::default(),
        }
    }

    /// The hand's collision model, built on first use and cached.
    pub(crate) fn collision_model(
        &self,
        py: Python<'_>,
    ) -> PyResult<Arc<grasp_core::collision::HandCollision>> {
        crate::hand_shapes::hand_model(py, &self.inner, &self.collision)
    }
}

/// DOF values (rad or m, shape `(n_dofs,)`) from a mapping of joint name -> value.
///
/// Names may be DOF names or any movable joint (mimic included); a mimic joint's
/// value is turned into its source DOF's value through the coupling. DOF not
/// named keep their value in `base`.
///
/// # Errors
/// `UnknownNameError` for an unknown joint, `OptionError` for a value of a mimic
/// joint that disagrees with its source's given value (or a multiplier of 0),
/// `NonFiniteError` for NaN or infinity.
pub(crate) fn dofs_from_mapping(
    hand: &Hand,
    mapping: &Bound<'_, PyAny>,
    what: &'static str,
    base: Vec<f64>,
) -> PyResult<Vec<f64>> {
    let mapping = mapping
        .cast::<PyMapping>()
        .map_err(|_| option_error(what, "must be a mapping of joint name -> value (rad or m)"))?;
    let mut given: Vec<(String, f64)> = Vec::new();
    for item in mapping.items()?.iter() {
        given.push(item.extract()?);
    }
    let pairs: Vec<(&str, f64)> = given.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    Ok(hand
        .dofs_from_joint_values(&pairs, base)
        .map_err(PyGraspError)?)
}

#[pymethods]
impl PyHand {
    /// Load a hand from a URDF file.
    ///
    /// Finger specs come from `fingers`; if None, from `sidecar`; if None, from
    /// `<urdf stem>.hand.toml` beside the URDF; if there is none, they are
    /// inferred from the tree and collision geometry (`tips`, when given,
    /// names the tip links and always infers).
    #[staticmethod]
    #[pyo3(signature = (path, fingers=None, *, sidecar=None, tips=None))]
    fn from_urdf(
        py: Python<'_>,
        path: PathBuf,
        fingers: Option<Vec<PyRef<'_, PyFingerSpec>>>,
        sidecar: Option<PathBuf>,
        tips: Option<Vec<String>>,
    ) -> PyResult<Self> {
        let fingers = fingers.map(|f| specs(&f));
        if !path.is_file() {
            return Err(PyGraspError(Error::Io {
                path: path.display().to_string(),
                message: "no such file".into(),
            })
            .into());
        }
        if tips.is_some() && (fingers.is_some() || sidecar.is_some()) {
            return Err(option_error(
                "tips",
                "names tip links to infer the fingers from; give it without fingers or sidecar",
            )
            .into());
        }
        let hand = run(py, move || match (fingers, sidecar, tips) {
            (_, _, Some(t)) => Hand::from_urdf_file_inferred(&path, Some(&t)),
            (Some(f), _, None) => Hand::from_urdf_file(&path, f),
            (None, Some(s), None) => Hand::from_sidecar_file(&s, Some(&path)),
            (None, None, None) => {
                let s = default_sidecar(&path);
                if s.is_file() {
                    Hand::from_sidecar_file(&s, Some(&path))
                } else {
                    Hand::from_urdf_file_inferred(&path, None)
                }
            }
        })?;
        Ok(Self::wrap(hand))
    }

    /// Load a hand from an MJCF file, compiled by MuJoCo (`pinchgrasp.mjcf`).
    #[staticmethod]
    #[pyo3(signature = (path, fingers=None, *, tips=None))]
    fn from_mjcf(
        py: Python<'_>,
        path: &Bound<'_, PyAny>,
        fingers: Option<&Bound<'_, PyAny>>,
        tips: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let loaded = py
            .import("pinchgrasp.mjcf")?
            .getattr("load")?
            .call1((path, fingers, tips))?;
        Ok(loaded.cast::<Self>()?.get().clone())
    }

    /// Load a hand from a sidecar TOML; the URDF is `urdf`, else the sidecar's `urdf` key.
    #[staticmethod]
    #[pyo3(signature = (path, *, urdf=None))]
    fn from_sidecar(py: Python<'_>, path: PathBuf, urdf: Option<PathBuf>) -> PyResult<Self> {
        let hand = run(py, move || Hand::from_sidecar_file(&path, urdf.as_deref()))?;
        Ok(Self::wrap(hand))
    }

    /// Build a hand from URDF text and finger specs.
    #[staticmethod]
    #[allow(clippy::needless_pass_by_value)] // pyo3 extracts arguments by value
    fn from_urdf_string(
        py: Python<'_>,
        text: String,
        fingers: Vec<PyRef<'_, PyFingerSpec>>,
    ) -> PyResult<Self> {
        let fingers = specs(&fingers);
        let hand = run(py, move || Hand::from_urdf_str(&text, fingers))?;
        Ok(Self::wrap(hand))
    }

    /// A pickled hand rebuilt (see `__reduce__`): read from `path` while that
    /// file still holds `text` (so relative mesh paths in the URDF keep
    /// resolving), else built from `text`.
    #[staticmethod]
    #[pyo3(name = "_unpickle", signature = (text, fingers, path))]
    #[allow(clippy::needless_pass_by_value)] // pyo3 extracts arguments by value
    fn unpickle(
        py: Python<'_>,
        text: String,
        fingers: Vec<PyRef<'_, PyFingerSpec>>,
        path: Option<PathBuf>,
    ) -> PyResult<Self> {
        let same_file = |p: &PathBuf| std::fs::read_to_string(p).is_ok_and(|t| t == text);
        match path.filter(same_file) {
            Some(path) => Self::from_urdf(py, path, Some(fingers), None, None),
            None => Self::from_urdf_string(py, text, fingers),
        }
    }

    /// Pickles by value, never by pointer: a built-in hand (URDF text and
    /// finger specs those of `Hand.builtin`) by its name alone, any other by
    /// its URDF text, finger specs and the file it was read from.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let (hand, ty) = (slf.get(), slf.get_type());
        if let Some(name) = builtin_name(&hand.inner) {
            return Ok((ty.getattr("builtin")?, (name,).into_pyobject(py)?));
        }
        let args = (
            hand.inner.urdf_text(),
            hand.finger_specs(),
            hand.urdf_path(),
        );
        Ok((ty.getattr("_unpickle")?, args.into_pyobject(py)?))
    }

    /// The built-in DLR Hand II (4 fingers, 16 joints, 12 DOF).
    #[staticmethod]
    fn dlr_hand2(py: Python<'_>) -> PyResult<Self> {
        let hand = run(py, || Ok(Hand::dlr_hand2()))?;
        Ok(Self::wrap(hand))
    }

    /// A built-in hand by name (see `Hand.builtin_names()`).
    #[staticmethod]
    fn builtin(py: Python<'_>, name: String) -> PyResult<Self> {
        let hand = run(py, move || Hand::builtin(&name))?;
        Ok(Self::wrap(hand))
    }

    /// Names accepted by `Hand.builtin`.
    #[staticmethod]
    fn builtin_names() -> Vec<&'static str> {
        Hand::builtin_names().to_vec()
    }

    /// The robot name from the URDF.
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// Finger names, in spec order.
    #[getter]
    fn finger_names(&self) -> Vec<&str> {
        self.inner.finger_names()
    }

    /// Every movable joint (mimic joints included), topological order.
    #[getter]
    fn joint_names(&self) -> Vec<&str> {
        self.inner.joint_names()
    }

    /// The independent degrees of freedom (names of their defining joints).
    #[getter]
    fn dof_names(&self) -> Vec<&str> {
        self.inner.dof_names()
    }

    /// Number of independent degrees of freedom.
    #[getter]
    fn n_dofs(&self) -> usize {
        self.inner.n_dofs()
    }

    /// The finger specs, in order.
    #[getter]
    fn finger_specs(&self) -> Vec<PyFingerSpec> {
        self.inner
            .fingers()
            .iter()
            .map(|f| PyFingerSpec {
                inner: f.spec.clone(),
            })
            .collect()
    }

    /// The URDF file the hand was read from; None for built-in hands and URDF text.
    #[getter]
    fn urdf_path(&self) -> Option<String> {
        self.inner.urdf_path().map(|p| p.display().to_string())
    }

    /// Return the hand's collision shapes, one dict per shape.
    ///
    /// Keys: ``"link"`` (URDF link name), ``"kind"`` (``"box"``, ``"cylinder"``,
    /// ``"sphere"``, ``"capsule"`` or ``"convex"``), ``"origin"`` ((4, 4) pose
    /// X_LS of the shape in the link frame), ``"fallback"`` (True for capsules
    /// substituted for missing geometry), and per kind ``"size"`` (full box
    /// sizes, m), ``"radius"`` and ``"length"`` (m; cylinders along their z),
    /// ``"a"``/``"b"`` (capsule ends, shape frame, m), ``"vertices"`` ((V, 3),
    /// m) and ``"faces"`` ((F, 3)) for convex hulls of URDF meshes.
    fn link_shapes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyList>> {
        let model = self.collision_model(py)?;
        crate::hand_shapes::link_shapes(py, &self.inner, &model)
    }

    /// What the collision model substituted: links whose mesh could not be
    /// read, or a hand without collision geometry (fallback capsules).
    #[getter]
    fn collision_notes(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        Ok(self.collision_model(py)?.notes().to_vec())
    }

    /// The URDF text the hand was built from (also for built-in hands).
    #[getter]
    fn urdf_text(&self) -> &str {
        self.inner.urdf_text()
    }

    /// Joint name -> (lower, upper) in rad or m, every movable joint; +-inf for continuous joints.
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for j in self.inner.movable_joints() {
            let joint = &self.inner.joints()[j];
            d.set_item(&joint.name, (joint.lower, joint.upper))?;
        }
        Ok(d)
    }

    /// The middle of every DOF's range (0 for continuous joints), rad or m, shape (n_dofs,).
    fn mid_configuration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_to_py(py, &self.inner.mid_configuration())
    }

    /// Link name -> pose X_HL as a (4, 4) array in the hand (URDF root) frame.
    #[pyo3(signature = (joints=None))]
    fn link_poses<'py>(
        &self,
        py: Python<'py>,
        joints: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mid = self.inner.mid_configuration();
        let q = match joints {
            Some(m) => dofs_from_mapping(&self.inner, m, "joints", mid)?,
            None => mid,
        };
        let hand = Arc::clone(&self.inner);
        let poses = run(py, move || hand.link_poses(&q))?;
        let d = PyDict::new(py);
        for (link, pose) in self.inner.links().iter().zip(&poses) {
            d.set_item(&link.name, isometry_to_py(py, pose))?;
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Hand(name={:?}, fingers={:?}, joints={}, dofs={})",
            self.inner.name(),
            self.inner.finger_names(),
            self.inner.joint_names().len(),
            self.inner.n_dofs()
        )
    }
}
