//! `solve_batch`: many problems on all cores, from [`grasp_core::batch`].
//!
//! The batch runs in one piece with the GIL released; the calling thread
//! looks in on the interpreter every 0.1 s for pending signals (a Ctrl-C stops
//! problems being started) and calls the progress callback.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

use grasp_core::batch::{solve_batch_into as core_batch_into, BatchOptions, BatchProblem};
use grasp_core::{Error, GraspType, SolveOptions, WristBox};
use nalgebra::Isometry3;
use numpy::ndarray::{Array2, Array3};
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayLike3};
use pyo3::prelude::*;
use pyo3::types::PyList;

use crate::collision::{scene_from_args, CollisionArgs};
use crate::constraints::{approach as approach_cone, joint_values, named, wrist_boxes};
use crate::conv::{count, isometries, non_negative, rows3, OneOrEach};
use crate::errors::{shape_error, PyGraspError};
use crate::hand::PyHand;
use crate::joint_names::JointNames;
use crate::options::PySolveOptions;
use crate::run::run_polled;
use crate::solution::PySolution;
use crate::solve::GraspArg;

/// `fingers`: one list for every problem, or one list per problem.
#[derive(Debug, Clone, FromPyObject)]
pub(crate) enum FingersArg {
    /// The same finger names for every problem.
    Same(Vec<String>),
    /// One list of names per problem.
    Each(Vec<Vec<String>>),
}

/// `grasp`: one type for all, one per contact (same for every problem), or one list per problem.
#[derive(Debug, Clone, FromPyObject)]
pub(crate) enum BatchGraspArg {
    /// One value or one per contact, for every problem.
    Same(GraspArg),
    /// One list per problem.
    Each(Vec<Vec<String>>),
}

/// The answers of a batch, in input order.
///
/// `solutions[i]` is the `Solution` of problem i, or None when its input was bad;
/// then `errors[i]` holds the exception (a `PinchGraspError` subclass) that `solve`
/// would have raised. Stacked arrays: `feasible` (B,) bool, `wrists` (B, 4, 4)
/// X_WH in metres, `joints` (B, n_joints) in rad or m, in `joint_names` order
/// (NaN rows for bad inputs).
#[pyclass(name = "BatchResult", module = "pinchgrasp", frozen)]
pub(crate) struct PyBatchResult {
    hand: Arc<grasp_core::Hand>,
    /// The hand's movable joint names, shared with its solutions.
    joint_names: Arc<JointNames>,
    options: SolveOptions,
    /// The core answers; Python objects are made on access (the batch itself
    /// stays parallel: nothing per problem is done under the GIL).
    results: Vec<Result<grasp_core::Solution, Error>>,
    /// Names of the obstacles, for collision reports.
    obstacle_names: Vec<String>,
}

impl PyBatchResult {
    /// The Python `Solution` of the core answer `s`.
    fn make(&self, py: Python<'_>, s: &grasp_core::Solution) -> PyResult<Py<PySolution>> {
        Py::new(
            py,
            PySolution::new(
                &self.hand,
                &self.joint_names,
                &self.options,
                s.clone(),
                &self.obstacle_names,
            ),
        )
    }

    fn solution(&self, py: Python<'_>, i: usize) -> PyResult<Option<Py<PySolution>>> {
        match &self.results[i] {
            Ok(s) => self.make(py, s).map(Some),
            Err(_) => Ok(None),
        }
    }

    fn error(&self, py: Python<'_>, i: usize) -> Option<Py<PyAny>> {
        self.results[i].as_ref().err().map(|e| {
            let err: PyErr = PyGraspError(e.clone()).into();
            err.value(py).clone().into_any().unbind()
        })
    }
}

#[pymethods]
impl PyBatchResult {
    fn __len__(&self) -> usize {
        self.results.len()
    }

    /// The Solution of problem `index`; raises that problem's error if its input was bad.
    fn __getitem__(&self, py: Python<'_>, index: isize) -> PyResult<Py<PySolution>> {
        let n = self.results.len();
        let i = if index < 0 {
            n.checked_sub(index.unsigned_abs())
        } else {
            Some(index.unsigned_abs())
        };
        let Some(i) = i.filter(|&i| i < n) else {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "batch index {index} out of range for {n} problems"
            )));
        };
        match &self.results[i] {
            Ok(s) => self.make(py, s),
            Err(e) => Err(PyGraspError(e.clone()).into()),
        }
    }

    /// One Solution per problem (None where the input was bad).
    #[getter]
    fn solutions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let items: PyResult<Vec<_>> = (0..self.results.len())
            .map(|i| self.solution(py, i))
            .collect();
        PyList::new(py, items?)
    }

    /// One exception per problem (None where the input was good).
    #[getter]
    fn errors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        PyList::new(py, (0..self.results.len()).map(|i| self.error(py, i)))
    }

    /// (B,) bool: verified answers.
    #[getter]
    fn feasible<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        let f: Vec<bool> = self
            .results
            .iter()
            .map(|r| r.as_ref().is_ok_and(|s| s.feasible))
            .collect();
        PyArray1::from_vec(py, f)
    }

    /// (B, 4, 4) wrist poses X_WH (world <- URDF root link), metres; NaN for bad inputs.
    #[getter]
    fn wrists<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let mut w = Array3::from_elem((self.results.len(), 4, 4), f64::NAN);
        for (i, r) in self.results.iter().enumerate() {
            if let Ok(s) = r {
                let h = s.wrist.to_homogeneous();
                for ((r, c), v) in w
                    .slice_mut(numpy::ndarray::s![i, .., ..])
                    .indexed_iter_mut()
                {
                    *v = h[(r, c)];
                }
            }
        }
        w.into_pyarray(py)
    }

    /// (B, n_joints) joint values in rad or m, `joint_names` order; NaN for bad inputs.
    #[getter]
    fn joints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let n = self.hand.joint_names().len();
        let mut j = Array2::from_elem((self.results.len(), n), f64::NAN);
        for (i, r) in self.results.iter().enumerate() {
            if let Ok(s) = r {
                for (k, v) in s.joints.iter().enumerate() {
                    j[[i, k]] = *v;
                }
            }
        }
        j.into_pyarray(py)
    }

    /// Names of the columns of `joints` (every movable joint, mimic included).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.hand
            .joint_names()
            .iter()
            .map(|s| (*s).to_owned())
            .collect()
    }

    fn __repr__(&self) -> String {
        let bad = self.results.iter().filter(|r| r.is_err()).count();
        let ok = self
            .results
            .iter()
            .filter(|r| r.as_ref().is_ok_and(|s| s.feasible))
            .count();
        format!(
            "BatchResult({} problems, {ok} feasible, {bad} bad inputs)",
            self.results.len()
        )
    }
}

/// Reads the points or normals of every problem: a (B, n, 3) array or a sequence of (n_i, 3).
fn read_sets(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Vec<[f64; 3]>>> {
    if let Ok(array) = obj.extract::<PyArrayLike3<'_, f64, AllowTypeChange>>() {
        let a = array.as_array();
        let (b, n, k) = a.dim();
        if k != 3 {
            return Err(shape_error(what, "(B, n, 3)", format!("({b}, {n}, {k})")).into());
        }
        return Ok((0..b)
            .map(|i| {
                (0..n)
                    .map(|j| [a[[i, j, 0]], a[[i, j, 1]], a[[i, j, 2]]])
                    .collect()
            })
            .collect());
    }
    let mut sets = Vec::new();
    for item in obj
        .try_iter()
        .map_err(|_| shape_error(what, "(B, n, 3) or a list of (n, 3)", "not a sequence"))?
    {
        sets.push(rows3(&item?, what)?);
    }
    Ok(sets)
}

fn per_problem<T: Clone>(
    same: Option<T>,
    each: Option<Vec<T>>,
    b: usize,
    what: &str,
) -> PyResult<Vec<T>> {
    match (same, each) {
        (Some(v), _) => Ok(vec![v; b]),
        (None, Some(v)) if v.len() == b => Ok(v),
        (None, Some(v)) => Err(shape_error(
            what,
            format!("{b} entries, one per problem"),
            format!("{}", v.len()),
        )
        .into()),
        (None, None) => Ok(Vec::new()),
    }
}

/// Solve many problems on all cores; see the stub for the full contract.
#[pyfunction]
#[pyo3(
    signature = (
        hand, points, normals, *, fingers=None, grasp=BatchGraspArg::Same(GraspArg::default()),
        seed=0, threads=None, options=None, fixed_wrist=None, wrist_box=None, approach=None,
        hold=None, rest=None, progress=None, obstacles=None, avoid_collisions=false,
        self_collision=true, collision_tolerance=1e-3, contact_region=0.015,
        collision_depth="first"
    ),
    text_signature = "(hand, points, normals, *, fingers=None, grasp='pinch', seed=0, \
                      threads=None, options=None, fixed_wrist=None, wrist_box=None, \
                      approach=None, hold=None, rest=None, progress=None, obstacles=None, \
                      avoid_collisions=False, self_collision=True, \
                      collision_tolerance=0.001, contact_region=0.015, \
                      collision_depth='first')"
)]
#[allow(clippy::too_many_arguments, clippy::needless_pass_by_value)]
pub(crate) fn solve_batch(
    py: Python<'_>,
    hand: &PyHand,
    points: &Bound<'_, PyAny>,
    normals: &Bound<'_, PyAny>,
    fingers: Option<FingersArg>,
    grasp: BatchGraspArg,
    seed: i128,
    threads: Option<i128>,
    options: Option<PyRef<'_, PySolveOptions>>,
    fixed_wrist: Option<&Bound<'_, PyAny>>,
    wrist_box: Option<&Bound<'_, PyAny>>,
    approach: Option<&Bound<'_, PyAny>>,
    hold: Option<std::collections::HashMap<String, f64>>,
    rest: Option<std::collections::HashMap<String, f64>>,
    progress: Option<Bound<'_, PyAny>>,
    obstacles: Option<&Bound<'_, PyAny>>,
    avoid_collisions: bool,
    self_collision: bool,
    collision_tolerance: f64,
    contact_region: f64,
    collision_depth: &str,
) -> PyResult<PyBatchResult> {
    // The arguments, in the order their errors are raised.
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
    let fixed_wrist = fixed_wrist
        .map(|w| isometries(w, "fixed_wrist"))
        .transpose()?;
    let wrist_box = wrist_box.map(wrist_boxes).transpose()?;
    let approach = approach.map(approach_cone).transpose()?;
    let (hold, rest) = (joint_values(hold), joint_values(rest));
    let seed = non_negative(seed, "seed")?;
    let threads = threads.map(|t| count(t, "threads")).transpose()?;
    let core = Arc::clone(&hand.inner);
    let inputs = read_problems(
        &core,
        points,
        normals,
        fingers,
        grasp,
        fixed_wrist,
        wrist_box,
    )?;
    let (hold, rest) = (named(&hold), named(&rest));
    let shared = BatchOptions {
        threads,
        seed,
        scene: scene.as_ref(),
        fixed_wrist: inputs.fixed_wrist,
        wrist_box: inputs.wrist_box,
        approach,
        hold: &hold,
        rest: &rest,
        ..BatchOptions::default()
    };
    // The thread count and the shared constraints raise here, also for an
    // empty batch.
    shared.validate(&core).map_err(PyGraspError)?;
    let options: SolveOptions = options.map(|o| o.inner).unwrap_or_default();
    // The pool is built here rather than by the core's batch, so that this
    // thread stays free to poll for Ctrl-C while it works.
    let pool = shared.thread_pool().map_err(PyGraspError)?;
    let run = PolledBatch {
        hand: &core,
        problems: &inputs.problems,
        options: &options,
        pool: pool.as_ref(),
        progress: progress.as_ref(),
    };
    let results = run.run(py, &shared)?;
    Ok(PyBatchResult {
        hand: core,
        joint_names: Arc::clone(&hand.joint_names),
        options,
        results,
        obstacle_names,
    })
}

/// The problems of a batch as read from the arguments, with the fixed wrist
/// and wrist box shared by all (`None` when each problem has its own).
struct BatchInputs {
    problems: Vec<BatchProblem>,
    fixed_wrist: Option<Isometry3<f64>>,
    wrist_box: Option<WristBox>,
}

/// Reads one [`BatchProblem`] per set of `points`: its normals, fingers,
/// grasp types, and its own fixed wrist and wrist box when given per problem.
fn read_problems(
    hand: &grasp_core::Hand,
    points: &Bound<'_, PyAny>,
    normals: &Bound<'_, PyAny>,
    fingers: Option<FingersArg>,
    grasp: BatchGraspArg,
    fixed_wrist: Option<OneOrEach<Isometry3<f64>>>,
    wrist_box: Option<OneOrEach<WristBox>>,
) -> PyResult<BatchInputs> {
    let points = read_sets(points, "points")?;
    let normals = read_sets(normals, "normals")?;
    let b = points.len();
    if normals.len() != b {
        return Err(shape_error(
            "normals",
            format!("{b} problems"),
            format!("{}", normals.len()),
        )
        .into());
    }
    let fingers = finger_lists(hand, fingers, b)?;
    let grasp = grasp_lists(grasp, b)?;
    let (shared_wrist, wrists) =
        OneOrEach::split(fixed_wrist, b, "fixed_wrist", "(4, 4) or (B, 4, 4)", |n| {
            format!("({n}, 4, 4)")
        })?;
    let (shared_box, boxes) = OneOrEach::split(
        wrist_box,
        b,
        "wrist_box",
        "(lower, upper), each of shape (3,) or (B, 3)",
        |n| format!("lower and upper ({n}, 3)"),
    )?;
    let problems = points
        .into_iter()
        .zip(normals)
        .zip(fingers)
        .zip(grasp)
        .zip(wrists.into_iter().zip(boxes))
        .map(
            |((((points, normals), fingers), grasp), (fixed_wrist, wrist_box))| BatchProblem {
                points,
                normals,
                fingers,
                grasp,
                fixed_wrist,
                wrist_box,
            },
        )
        .collect();
    Ok(BatchInputs {
        problems,
        fixed_wrist: shared_wrist,
        wrist_box: shared_box,
    })
}

/// The finger names of each of `b` problems (`None`: every finger of `hand`).
fn finger_lists(
    hand: &grasp_core::Hand,
    fingers: Option<FingersArg>,
    b: usize,
) -> PyResult<Vec<Vec<String>>> {
    match fingers {
        None => {
            let all: Vec<String> = hand
                .finger_names()
                .iter()
                .map(|s| (*s).to_owned())
                .collect();
            Ok(vec![all; b])
        }
        Some(FingersArg::Same(f)) => Ok(vec![f; b]),
        Some(FingersArg::Each(f)) => per_problem(None, Some(f), b, "fingers"),
    }
}

/// The grasp types of each of `b` problems.
fn grasp_lists(grasp: BatchGraspArg, b: usize) -> PyResult<Vec<Vec<GraspType>>> {
    match grasp {
        BatchGraspArg::Same(g) => per_problem(Some(g.types()?), None, b, "grasp"),
        BatchGraspArg::Each(each) => {
            let parsed: PyResult<Vec<Vec<GraspType>>> = each
                .iter()
                .map(|g| GraspArg::Many(g.clone()).types())
                .collect();
            per_problem(None, Some(parsed?), b, "grasp")
        }
    }
}

/// A batch run as one job of `pool` (`None`: rayon's global pool) while the
/// calling thread polls for Ctrl-C and reports progress.
struct PolledBatch<'a, 'py> {
    hand: &'a grasp_core::Hand,
    problems: &'a [BatchProblem],
    options: &'a SolveOptions,
    pool: Option<&'a rayon::ThreadPool>,
    /// Called with `(done, total)` at every poll and once at the end.
    progress: Option<&'a Bound<'py, PyAny>>,
}

impl PolledBatch<'_, '_> {
    /// The answers of every problem, with `shared`'s constraints and seed
    /// (its thread count is the pool's).
    fn run(
        &self,
        py: Python<'_>,
        shared: &BatchOptions<'_>,
    ) -> PyResult<Vec<Result<grasp_core::Solution, Error>>> {
        let b = self.problems.len();
        let (cancel, done) = (AtomicBool::new(false), AtomicUsize::new(0));
        let batch = BatchOptions {
            threads: None,
            cancel: Some(&cancel),
            done: Some(&done),
            ..*shared
        };
        // Reserved on this thread, not by the worker that happens to run the
        // job (see `solve_batch_into`).
        let mut results = Vec::with_capacity(b);
        let (hand, problems, options, out) = (self.hand, self.problems, self.options, &mut results);
        let work = move || core_batch_into(hand, problems, options, &batch, out);
        run_polled(py, self.pool, &cancel, work, || match self.progress {
            Some(cb) => cb.call1((done.load(Ordering::Relaxed).min(b), b)).map(drop),
            None => Ok(()),
        })?;
        if let Some(cb) = self.progress {
            cb.call1((b, b))?;
        }
        Ok(results)
    }
}
