//! `SolveOptions`: the solver settings, one keyword per field of [`grasp_core::SolveOptions`].

use std::time::Duration;

use grasp_core::{Objective, SolveOptions};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::conv::count;
use crate::errors::{option_error, PyGraspError};

/// The `objective` option: a name, or a mapping of weights.
#[derive(Debug, Clone, FromPyObject)]
pub(crate) enum ObjectiveArg {
    /// "none", "joint_margin" or "force" (weight 1).
    Name(String),
    /// {"joint_margin": w, "force": w}.
    Weights(std::collections::HashMap<String, f64>),
}

impl ObjectiveArg {
    fn parse(&self) -> PyResult<Objective> {
        let mut o = Objective::default();
        let mut set = |name: &str, w: f64| -> PyResult<()> {
            match name {
                "joint_margin" => o.joint_margin = w,
                "force" => o.force = w,
                "none" => {}
                other => {
                    return Err(PyGraspError(grasp_core::Error::UnknownName {
                        kind: "objective",
                        name: other.to_owned(),
                        known: "none, joint_margin, force".to_owned(),
                    })
                    .into())
                }
            }
            Ok(())
        };
        match self {
            Self::Name(n) => set(n, 1.0)?,
            Self::Weights(m) => {
                let mut names: Vec<_> = m.iter().collect();
                names.sort_by(|a, b| a.0.cmp(b.0));
                for (n, w) in names {
                    set(n, *w)?;
                }
            }
        }
        Ok(o)
    }
}

/// Every keyword of `SolveOptions(...)`, in `repr` order: what a pickle
/// carries (each read back through its getter).
const FIELDS: [&str; 21] = [
    "position_tolerance",
    "orientation_tolerance",
    "precision_max_axis_dot",
    "pad_max_dot",
    "direction_margin",
    "precheck_reach",
    "max_restarts",
    "max_iterations",
    "abandon_error",
    "stage_iterations",
    "max_stages",
    "penalty_initial",
    "penalty_growth",
    "sharpness_initial",
    "sharpness_growth",
    "exponent_cap",
    "lambda_initial",
    "time_budget",
    "objective",
    "refine_iterations",
    "objective_starts",
];

/// Settings of the penalty Levenberg-Marquardt solve and its verification.
///
/// Every argument is keyword-only; None (the default) takes the core's default, so
/// `SolveOptions()` shows them. Lengths
/// in metres, `time_budget` in seconds (None: no budget; a budget makes results
/// depend on machine speed).
#[pyclass(name = "SolveOptions", module = "pinchgrasp", frozen, eq)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct PySolveOptions {
    pub(crate) inner: SolveOptions,
}

#[pymethods]
impl PySolveOptions {
    #[new]
    #[pyo3(signature = (
        *,
        position_tolerance = None,
        orientation_tolerance = None,
        precision_max_axis_dot = None,
        pad_max_dot = None,
        direction_margin = None,
        precheck_reach = None,
        max_restarts = None,
        max_iterations = None,
        abandon_error = None,
        stage_iterations = None,
        max_stages = None,
        penalty_initial = None,
        penalty_growth = None,
        sharpness_initial = None,
        sharpness_growth = None,
        exponent_cap = None,
        lambda_initial = None,
        time_budget = None,
        objective = None,
        refine_iterations = None,
        objective_starts = None,
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        position_tolerance: Option<f64>,
        orientation_tolerance: Option<f64>,
        precision_max_axis_dot: Option<f64>,
        pad_max_dot: Option<f64>,
        direction_margin: Option<f64>,
        precheck_reach: Option<bool>,
        max_restarts: Option<i128>,
        max_iterations: Option<i128>,
        abandon_error: Option<f64>,
        stage_iterations: Option<i128>,
        max_stages: Option<i128>,
        penalty_initial: Option<f64>,
        penalty_growth: Option<f64>,
        sharpness_initial: Option<f64>,
        sharpness_growth: Option<f64>,
        exponent_cap: Option<f64>,
        lambda_initial: Option<f64>,
        time_budget: Option<f64>,
        objective: Option<ObjectiveArg>,
        refine_iterations: Option<i128>,
        objective_starts: Option<i128>,
    ) -> PyResult<Self> {
        let time_budget = time_budget
            .map(|s| {
                Duration::try_from_secs_f64(s).map_err(|_| {
                    option_error(
                        "time_budget",
                        format!("must be a finite number of seconds >= 0, got {s}"),
                    )
                })
            })
            .transpose()?;
        let mut inner = SolveOptions {
            time_budget,
            ..SolveOptions::default()
        };
        if let Some(v) = position_tolerance {
            inner.position_tolerance = v;
        }
        if let Some(v) = orientation_tolerance {
            inner.orientation_tolerance = v;
        }
        if let Some(v) = precision_max_axis_dot {
            inner.precision_max_axis_dot = v;
        }
        if let Some(v) = pad_max_dot {
            inner.pad_max_dot = v;
        }
        if let Some(v) = direction_margin {
            inner.direction_margin = v;
        }
        if let Some(v) = precheck_reach {
            inner.precheck_reach = v;
        }
        if let Some(v) = max_restarts {
            inner.max_restarts = count(v, "max_restarts")?;
        }
        if let Some(v) = max_iterations {
            inner.max_iterations = count(v, "max_iterations")?;
        }
        if let Some(v) = abandon_error {
            inner.abandon_error = v;
        }
        if let Some(v) = stage_iterations {
            inner.stage_iterations = count(v, "stage_iterations")?;
        }
        if let Some(v) = max_stages {
            inner.max_stages = count(v, "max_stages")?;
        }
        if let Some(v) = penalty_initial {
            inner.penalty_initial = v;
        }
        if let Some(v) = penalty_growth {
            inner.penalty_growth = v;
        }
        if let Some(v) = sharpness_initial {
            inner.sharpness_initial = v;
        }
        if let Some(v) = sharpness_growth {
            inner.sharpness_growth = v;
        }
        if let Some(v) = exponent_cap {
            inner.exponent_cap = v;
        }
        if let Some(v) = lambda_initial {
            inner.lambda_initial = v;
        }
        if let Some(v) = refine_iterations {
            inner.refine_iterations = count(v, "refine_iterations")?;
        }
        if let Some(v) = objective_starts {
            inner.objective_starts = count(v, "objective_starts")?;
        }
        if let Some(o) = objective {
            inner.objective = o.parse()?;
        }
        inner.validate().map_err(PyGraspError)?;
        Ok(Self { inner })
    }

    /// Largest accepted contact position error (m).
    #[getter]
    fn position_tolerance(&self) -> f64 {
        self.inner.position_tolerance
    }
    /// Pinch: largest accepted |axis . n|.
    #[getter]
    fn orientation_tolerance(&self) -> f64 {
        self.inner.orientation_tolerance
    }
    /// Precision: largest accepted axis . n.
    #[getter]
    fn precision_max_axis_dot(&self) -> f64 {
        self.inner.precision_max_axis_dot
    }
    /// Pinch: pad . n must be below this.
    #[getter]
    fn pad_max_dot(&self) -> f64 {
        self.inner.pad_max_dot
    }
    /// Margin that the pad and axis penalties aim inside their bounds.
    #[getter]
    fn direction_margin(&self) -> f64 {
        self.inner.direction_margin
    }
    /// The secondary objectives' weights: {"joint_margin": w, "force": w}.
    #[getter]
    fn objective(&self) -> std::collections::HashMap<&'static str, f64> {
        [
            ("joint_margin", self.inner.objective.joint_margin),
            ("force", self.inner.objective.force),
        ]
        .into()
    }
    /// Iterations of the objective refinement.
    #[getter]
    fn refine_iterations(&self) -> usize {
        self.inner.refine_iterations
    }
    /// Verified starts refined before the best objective is returned.
    #[getter]
    fn objective_starts(&self) -> usize {
        self.inner.objective_starts
    }
    /// Look for a proof that the contacts are out of reach before solving.
    #[getter]
    fn precheck_reach(&self) -> bool {
        self.inner.precheck_reach
    }
    /// Restarts after the first start.
    #[getter]
    fn max_restarts(&self) -> usize {
        self.inner.max_restarts
    }
    /// LM iterations per start.
    #[getter]
    fn max_iterations(&self) -> usize {
        self.inner.max_iterations
    }
    /// A start is abandoned when, after its first stage, a contact is further than
    /// this many position tolerances away.
    #[getter]
    fn abandon_error(&self) -> f64 {
        self.inner.abandon_error
    }
    /// LM iterations per penalty stage.
    #[getter]
    fn stage_iterations(&self) -> usize {
        self.inner.stage_iterations
    }
    /// Penalty stages per start.
    #[getter]
    fn max_stages(&self) -> usize {
        self.inner.max_stages
    }
    /// Initial equality penalty weight.
    #[getter]
    fn penalty_initial(&self) -> f64 {
        self.inner.penalty_initial
    }
    /// Growth of the equality penalty weight per stage.
    #[getter]
    fn penalty_growth(&self) -> f64 {
        self.inner.penalty_growth
    }
    /// Initial sharpness of the bound penalties.
    #[getter]
    fn sharpness_initial(&self) -> f64 {
        self.inner.sharpness_initial
    }
    /// Growth of the bound-penalty sharpness per stage.
    #[getter]
    fn sharpness_growth(&self) -> f64 {
        self.inner.sharpness_growth
    }
    /// Cap on a bound penalty's exponent.
    #[getter]
    fn exponent_cap(&self) -> f64 {
        self.inner.exponent_cap
    }
    /// Initial LM damping, relative to the diagonal.
    #[getter]
    fn lambda_initial(&self) -> f64 {
        self.inner.lambda_initial
    }
    /// Wall-clock budget in seconds, or None.
    #[getter]
    fn time_budget(&self) -> Option<f64> {
        self.inner.time_budget.map(|d| d.as_secs_f64())
    }

    /// Pickles by every field: `SolveOptions(**fields)` (through
    /// `copyreg.__newobj_ex__`) rebuilds it.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let fields = PyDict::new(py);
        for name in FIELDS {
            fields.set_item(name, slf.getattr(name)?)?;
        }
        let rebuild = py.import("copyreg")?.getattr("__newobj_ex__")?;
        (rebuild, (slf.get_type(), (), fields)).into_pyobject(py)
    }

    fn __repr__(&self) -> String {
        let o = &self.inner;
        let budget = o
            .time_budget
            .map_or_else(|| "None".to_owned(), |d| format!("{:?}", d.as_secs_f64()));
        format!(
            "SolveOptions(position_tolerance={:?}, orientation_tolerance={:?}, \
             precision_max_axis_dot={:?}, pad_max_dot={:?}, direction_margin={:?}, \
             precheck_reach={}, max_restarts={}, max_iterations={}, abandon_error={:?}, stage_iterations={}, \
             max_stages={}, \
             penalty_initial={:?}, penalty_growth={:?}, sharpness_initial={:?}, \
             sharpness_growth={:?}, exponent_cap={:?}, lambda_initial={:?}, time_budget={budget}, \
             objective={{'joint_margin': {:?}, 'force': {:?}}}, refine_iterations={}, objective_starts={})",
            o.position_tolerance,
            o.orientation_tolerance,
            o.precision_max_axis_dot,
            o.pad_max_dot,
            o.direction_margin,
            if o.precheck_reach { "True" } else { "False" },
            o.max_restarts,
            o.max_iterations,
            o.abandon_error,
            o.stage_iterations,
            o.max_stages,
            o.penalty_initial,
            o.penalty_growth,
            o.sharpness_initial,
            o.sharpness_growth,
            o.exponent_cap,
            o.lambda_initial,
            o.objective.joint_margin,
            o.objective.force,
            o.refine_iterations,
            o.objective_starts,
        )
    }
}
