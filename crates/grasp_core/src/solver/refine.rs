//! Optimising the secondary objectives inside the solution space.
//!
//! Once a start verifies, the refinement solves
//!
//! ```text
//! minimise f(x)   subject to   h(x) = 0,   x in its box
//! ```
//!
//! where `f` is the secondary objective (see [`crate::solver::terms::objectives`]) plus the
//! smooth one-sided terms that stay (the pad's or the tip's direction, the
//! wrist limits), `h` the contact equalities in units of their tolerances
//! (position, and the pad's orientation), and the box the joint and slide
//! limits. With the joint-margin objective the joint ranges are shrunk at both
//! ends by the start's smallest normalised margin `m₀`, so that the answer's
//! smallest margin is never below it: the cost `Σ d⁸` is a smooth
//! stand-in for the smallest margin, and could otherwise trade the worst
//! joint for the others. It is sequential quadratic programming on the
//! solution space:
//!
//! 1. **Multipliers** by least squares, `μ = −(A Aᵀ)⁻¹ A ∇f`, with `A = ∂h/∂x`
//!    restricted to the unknowns off their bounds.
//! 2. **Hessian of the Lagrangian** `L = f + μᵀh` by central differences of
//!    its analytic gradient, `H e_j ≈ (∇L(x ⊞ h e_j) − ∇L(x ⊞ −h e_j)) / 2h`,
//!    symmetrised and kept to the block-arrow envelope (a contact's terms
//!    couple only the wrist, its finger and its slide). Gauss-Newton's `JᵀJ`
//!    leaves out `Σ μ_i ∇²h_i`, the curvature of the solution space weighted
//!    by the multipliers, which dominates the objective's own curvature along
//!    the space: without it the iteration crawls along the curved valley and
//!    different starts stop at different points of it.
//! 3. **Step**: `(H + ρ AᵀA + λD) δ = −(∇L + ρ Aᵀh)`, the quadratic model of
//!    the Lagrangian with the linearised constraints held by the stiff weight
//!    `ρ`, Marquardt's damping `λ` raised until the matrix is positive
//!    definite and the step is accepted. Unknowns on a bound whose step would
//!    leave their box are pinned (see [`crate::solver::boxes`]).
//! 4. **Projection** of `x ⊞ δ` back onto `h = 0` by Gauss-Newton on the
//!    constraints alone, to convergence: each correction is the smallest that
//!    zeroes the linearised constraints, so it moves across the solution
//!    space, not along it.
//! 5. **Acceptance**: the projected point must verify and lower `f`; when
//!    collisions are avoided, it must also be collision-free (the check of the
//!    repairs, [`crate::solver::repair::first_hit`]), as the base is: the
//!    objective knows nothing of the obstacles, and its steps would otherwise
//!    walk the hand into them. A step refused for a collision raises the
//!    damping like any other, so the iteration ends where the solution space
//!    meets the obstacles.
//!
//! Wrist increments are world-frame left rotations; the gradients at the
//! perturbed points are in the same coordinates, and the asymmetry of the
//! difference quotient that this leaves (the group's commutator times the
//! gradient) is removed by the symmetrisation and vanishes with `∇L`.

use nalgebra::Isometry3;

use crate::collision::{CollisionReport, CollisionScene};
use crate::model::contact::GraspType;
use crate::options::{Objective, SolveOptions};
use crate::report::criteria::criteria;
use crate::report::verify::{verify_into, Verification};
use crate::solver::boxes::{pin, Boxes};
use crate::solver::candidate::Candidate;
use crate::solver::context::Context;
use crate::solver::evaluator::EqualityRows;
use crate::solver::layout::State;
use crate::solver::lm::{damped_solve, solve_normal_equations, LmWorkspace};
use crate::solver::normal_equations::{NormalEquations, Weights};
use crate::solver::repair::first_hit;

/// Weight `ρ` of the linearised constraints in the step (tolerance units).
const QP_PENALTY: f64 = 1e6;
/// Most Gauss-Newton iterations of one projection.
const PROJECTION_ITERATIONS: usize = 12;
/// Largest equality residual (tolerance units) at which a projection has converged.
const PROJECTED_RESIDUAL: f64 = 1e-12;
/// Central-difference step of the Hessian (m or rad).
const DIFFERENCE_STEP: f64 = 1e-6;
/// Least damping of the steps, relative to the diagonal (which holds `ρ AᵀA`,
/// some ten orders of magnitude above the objective's curvature): Newton.
const LAMBDA_FLOOR: f64 = 1e-18;
/// Damping from which a refused step starts raising it.
const LAMBDA_RAISED: f64 = 1e-14;
/// Damping past which no step is found and the refinement stops.
const LAMBDA_MAX: f64 = 1e2;
/// Relative decrease of `f` below which the refinement has converged.
const CONVERGED: f64 = 1e-13;
/// Regularisation of `A Aᵀ` in the multiplier estimate, relative to its diagonal.
const MULTIPLIER_DAMPING: f64 = 1e-12;
/// Largest kept margin: a joint at mid range has ½, and a box of zero width
/// would pin every joint.
const KEEP_MAX: f64 = 0.49;
/// The bound sharpness of the refinement is that of this continuation stage.
const SHARPNESS_STAGE: i32 = 7;

/// Buffers of one refinement (allocated once per refinement).
struct Scratch {
    boxes: Boxes,
    /// The step's system, kept across its retries.
    system: NormalEquations,
    /// The equations being solved, before pinning.
    saved: NormalEquations,
    pinned: Vec<bool>,
    /// Unknowns on a bound of their box, or frozen: left out of the multipliers.
    bound: Vec<bool>,
    /// Unknowns held by their bound (or frozen) at the current point.
    active: Vec<bool>,
    /// The difference quotients, column `j` at `j * n ..`.
    hessian: Vec<f64>,
    delta: Vec<f64>,
    /// A projection's correction.
    correction: Vec<f64>,
    /// `∇L` at the current point.
    gradient: Vec<f64>,
    /// `∇f` at the current point, then `∇L` at a perturbed one.
    work: Vec<f64>,
    /// The equality rows at the current point.
    rows: EqualityRows,
    /// Multipliers, one per equality row.
    mu: Vec<f64>,
    /// Right-hand sides and solutions of the Gram systems, one per row.
    rhs: Vec<f64>,
    y: Vec<f64>,
    gram: Gram,
}

/// The Gram system `A_F A_Fᵀ` of the equality rows (dense, `rows × rows` at
/// the front of the buffers).
struct Gram {
    eq: NormalEquations,
    first: Vec<usize>,
    factor: Vec<f64>,
}

/// Refines the verified candidate `base`; returns the best verified point found
/// (`None` when none improved on `base`) and the residual evaluations used.
/// With the joint-margin objective every joint keeps at least `base`'s
/// smallest margin of its range from its limits. With `free_in` (collisions
/// avoided, `base` collision-free in that scene) every point accepted is
/// collision-free too.
pub(crate) fn refine(
    ctx: &Context<'_>,
    ws: &mut LmWorkspace,
    x: &mut State,
    base: &Candidate,
    free_in: Option<&CollisionScene>,
) -> (Option<Candidate>, usize) {
    start_at(ctx, x, base);
    let mut s = Scratch::new(ctx, kept_margin(ctx, base));
    ws.evaluator.record = Some(s.rows.clone());
    let weights = RefineWeights::of(ctx.options);
    let mut sqp = Sqp::start(ctx, ws, &mut s, x, weights, base.sharpness, free_in);
    for _ in 0..ctx.options.refine_iterations {
        if !sqp.iterate(ctx, ws, &mut s, x, weights) {
            break;
        }
    }
    ws.evaluator.record = None;
    (sqp.best, sqp.used)
}

/// `x` at `base`: its wrist, DOF values and (pinch contacts) slides.
fn start_at(ctx: &Context<'_>, x: &mut State, base: &Candidate) {
    x.wrist = base.wrist;
    x.q.clone_from(&base.verification.dofs);
    for ((slide, report), contact) in x
        .slides
        .iter_mut()
        .zip(&base.verification.contacts)
        .zip(&ctx.problem.contacts)
    {
        if contact.grasp == GraspType::Pinch {
            *slide = report.slide.unwrap_or(*slide);
        }
    }
}

/// The normalised margin every joint keeps from its limits: with the
/// joint-margin objective, no joint may end nearer its limits than `base`'s
/// nearest one (the smallest margin never drops); else none.
fn kept_margin(ctx: &Context<'_>, base: &Candidate) -> f64 {
    if ctx.options.objective.joint_margin > 0.0 {
        criteria(ctx.hand, ctx.problem, &base.wrist, &base.verification)
            .min_joint_margin
            .clamp(0.0, KEEP_MAX)
    } else {
        0.0
    }
}

impl Scratch {
    /// The buffers of a refinement of `ctx`'s problem whose joint ranges keep
    /// the normalised margin `keep`.
    fn new(ctx: &Context<'_>, keep: f64) -> Self {
        let n = ctx.layout.n_vars;
        let rows = EqualityRows::new(ctx.problem, n);
        let m = rows.c.len();
        let mut s = Self {
            boxes: Boxes::new(ctx.hand, ctx.problem, ctx.layout, keep),
            system: NormalEquations::new(n),
            saved: NormalEquations::new(n),
            pinned: vec![false; n],
            bound: vec![false; n],
            active: vec![false; n],
            hessian: vec![0.0; n * n],
            delta: vec![0.0; n],
            correction: vec![0.0; n],
            gradient: vec![0.0; n],
            work: vec![0.0; n],
            rows,
            mu: vec![0.0; m],
            rhs: vec![0.0; m],
            y: vec![0.0; m],
            gram: Gram {
                eq: NormalEquations::new(m),
                first: vec![0; m],
                factor: vec![0.0; m * m],
            },
        };
        for (j, a) in s.active.iter_mut().enumerate() {
            *a = s.boxes.is_frozen(j);
        }
        s
    }
}

/// The weights of the refinement's evaluations: the Lagrangian's terms (the
/// objective, the contact equalities, the smooth one-sided terms), and the
/// projection's (the same without the objective).
#[derive(Clone, Copy)]
struct RefineWeights {
    lagrangian: Weights,
    projection: Weights,
}

impl RefineWeights {
    fn of(options: &SolveOptions) -> Self {
        let lagrangian = Weights {
            equality: 1.0,
            sharpness: options.sharpness_initial * options.sharpness_growth.powi(SHARPNESS_STAGE),
            objective: options.objective,
            collision: 0.0,
            variable_bounds: false,
        };
        let projection = Weights {
            objective: Objective::default(),
            ..lagrangian
        };
        Self {
            lagrangian,
            projection,
        }
    }
}

/// The SQP iteration of one refinement: the merit, damping and best answer so
/// far, with the trial point and the verification every check is made into.
struct Sqp<'a> {
    /// `f` at the current point (`∞` while it does not verify).
    merit: f64,
    lambda: f64,
    /// The point a step leads to.
    trial: State,
    /// Every verification of the refinement is made into this one.
    scratch: Verification,
    /// The best verified point so far.
    best: Option<Candidate>,
    /// The base's bound sharpness, which its answers report.
    sharpness: f64,
    /// Residual evaluations so far.
    used: usize,
    /// The scene every accepted point must be collision-free in (collisions
    /// avoided), with the link its check tests first (the last one hit).
    free_in: Option<&'a CollisionScene>,
    first_link: usize,
}

impl<'a> Sqp<'a> {
    /// Projects `x` (clamped into its box) onto the contact equalities and
    /// takes its merit when it verifies; with `free_in` every point it accepts
    /// must be collision-free in that scene.
    fn start(
        ctx: &Context<'_>,
        ws: &mut LmWorkspace,
        s: &mut Scratch,
        x: &mut State,
        weights: RefineWeights,
        sharpness: f64,
        free_in: Option<&'a CollisionScene>,
    ) -> Self {
        s.boxes.clamp(x);
        let mut used = project(ctx, ws, s, x, weights.projection);
        let mut scratch = Verification::for_problem(ctx.hand, ctx.problem);
        verify_into(
            &mut scratch,
            ctx.hand,
            ctx.problem,
            &x.wrist,
            &x.q,
            ctx.options,
        );
        let merit = if scratch.feasible() {
            ws.evaluator
                .evaluate(ctx, x, weights.lagrangian, &mut ws.candidate);
            used += 1;
            ws.candidate.cost
        } else {
            f64::INFINITY
        };
        Self {
            merit,
            lambda: LAMBDA_FLOOR,
            trial: x.clone(),
            scratch,
            best: None,
            sharpness,
            used,
            free_in,
            first_link: 0,
        }
    }

    /// One SQP iteration from `x`, the damping raised until a step is
    /// accepted; `false` once the refinement stops (converged, or no step).
    fn iterate(
        &mut self,
        ctx: &Context<'_>,
        ws: &mut LmWorkspace,
        s: &mut Scratch,
        x: &mut State,
        weights: RefineWeights,
    ) -> bool {
        self.used += step_system(ctx, ws, s, x, weights.lagrangian);
        s.system.jtj.copy_from_slice(&ws.current.jtj);
        s.system.jtr.copy_from_slice(&ws.current.jtr);
        loop {
            if self.lambda > LAMBDA_MAX {
                return false;
            }
            ws.current.jtj.copy_from_slice(&s.system.jtj);
            ws.current.jtr.copy_from_slice(&s.system.jtr);
            if !solve_in_boxes(ctx, ws, s, x, self.lambda) {
                self.lambda = (self.lambda * 10.0).max(LAMBDA_RAISED);
                continue;
            }
            if let Some(decrease) = self.try_step(ctx, ws, s, x, weights) {
                self.lambda = (self.lambda / 3.0).max(LAMBDA_FLOOR);
                return decrease > CONVERGED * self.merit.abs();
            }
            self.lambda = (self.lambda * 4.0).max(LAMBDA_RAISED);
        }
    }

    /// Takes the solved step `ws.step` from `x`, stopped at the first bound
    /// it meets, and projects it; when the point verifies, lowers `f` and (with
    /// `free_in`) is collision-free, `x` moves there, it becomes the best
    /// answer, and the decrease is returned.
    fn try_step(
        &mut self,
        ctx: &Context<'_>,
        ws: &mut LmWorkspace,
        s: &mut Scratch,
        x: &mut State,
        weights: RefineWeights,
    ) -> Option<f64> {
        // Stop at the first bound the step meets; that unknown is on its
        // bound at the next step, where the active set decides.
        let alpha = s.boxes.step_fraction(x, &ws.step);
        ws.step.iter_mut().for_each(|d| *d *= alpha);
        x.retract(&ws.step, ctx.layout, &mut self.trial);
        s.boxes.clamp(&mut self.trial);
        self.used += project(ctx, ws, s, &mut self.trial, weights.projection);
        let (v, trial) = (&mut self.scratch, &mut self.trial);
        verify_into(
            v,
            ctx.hand,
            ctx.problem,
            &trial.wrist,
            &trial.q,
            ctx.options,
        );
        // The answer is the clamped configuration: judge that one.
        trial.q.clone_from(&v.dofs);
        ws.evaluator
            .evaluate(ctx, trial, weights.lagrangian, &mut ws.candidate);
        self.used += 1;
        let value = ws.candidate.cost;
        if !(v.feasible() && value < self.merit) {
            return None;
        }
        let collisions = match self.free_in {
            Some(scene) => Some(self.collision_free(ctx, scene)?),
            None => None,
        };
        let decrease = self.merit - value;
        self.merit = value;
        std::mem::swap(x, &mut self.trial);
        self.keep(ctx, x.wrist, collisions);
        Some(decrease)
    }

    /// The report of the trial point (its verified DOF values) when it is
    /// collision-free in `scene`; `None` when it collides or the check fails.
    fn collision_free(
        &mut self,
        ctx: &Context<'_>,
        scene: &CollisionScene,
    ) -> Option<CollisionReport> {
        let dofs = &self.scratch.dofs;
        first_hit(&mut self.first_link, ctx, scene, &self.trial, dofs)
            .filter(CollisionReport::collision_free)
    }

    /// Moves the verification of the accepted point with wrist `wrist` (and
    /// its collision report, when checked) into the best answer; the one it
    /// replaces becomes the scratch (the first answer replaces none: its
    /// scratch is the loop's one allocation).
    fn keep(
        &mut self,
        ctx: &Context<'_>,
        wrist: Isometry3<f64>,
        collisions: Option<CollisionReport>,
    ) {
        let violation = self.scratch.violation(ctx.options);
        let verification = match self.best.take() {
            Some(Candidate {
                verification: mut old,
                ..
            }) => {
                std::mem::swap(&mut old, &mut self.scratch);
                old
            }
            None => std::mem::replace(
                &mut self.scratch,
                Verification::for_problem(ctx.hand, ctx.problem),
            ),
        };
        self.best = Some(Candidate {
            verification,
            wrist,
            penalty: QP_PENALTY,
            sharpness: self.sharpness,
            violation,
            collisions,
        });
    }
}

/// The step's system at `x` into `ws.current` (lower envelope of `jtj`, and
/// `jtr`): `H + ρ AᵀA` and `∇L + ρ Aᵀh`. Returns the evaluations used.
fn step_system(
    ctx: &Context<'_>,
    ws: &mut LmWorkspace,
    s: &mut Scratch,
    x: &State,
    weights: Weights,
) -> usize {
    let n = ctx.layout.n_vars;
    ws.evaluator.evaluate(ctx, x, weights, &mut ws.current);
    let mut used = 1;
    if let Some(record) = ws.evaluator.record.as_ref() {
        s.rows.copy_from(record);
    }
    let rows = s.rows.rows;
    // ∇f = Jᵀr − Aᵀh (the equality rows' share of Jᵀr removed).
    s.work.copy_from_slice(&ws.current.jtr);
    for r in 0..rows {
        let a = &s.rows.a[r * n..(r + 1) * n];
        for (g, &v) in s.work.iter_mut().zip(a) {
            *g -= v * s.rows.c[r];
        }
    }
    multipliers(s, x, n);
    // ∇L = ∇f + Aᵀμ.
    s.gradient.copy_from_slice(&s.work);
    for r in 0..rows {
        let a = &s.rows.a[r * n..(r + 1) * n];
        for (g, &v) in s.gradient.iter_mut().zip(a) {
            *g += v * s.mu[r];
        }
    }
    s.boxes.active(x, &s.gradient, &mut s.active);
    for j in 0..n {
        if s.boxes.is_frozen(j) {
            s.hessian[j * n..(j + 1) * n]
                .iter_mut()
                .for_each(|v| *v = 0.0);
            continue;
        }
        for sign in [1.0, -1.0] {
            s.delta[j] = sign * DIFFERENCE_STEP;
            x.retract(&s.delta, ctx.layout, &mut ws.trial);
            ws.evaluator
                .evaluate(ctx, &ws.trial, weights, &mut ws.candidate);
            used += 1;
            // ∇L at the perturbed point: Jᵀr + Aᵀ(μ − h).
            s.work.copy_from_slice(&ws.candidate.jtr);
            if let Some(record) = ws.evaluator.record.as_ref() {
                for r in 0..record.rows {
                    let a = &record.a[r * n..(r + 1) * n];
                    let weight = s.mu[r] - record.c[r];
                    for (g, &v) in s.work.iter_mut().zip(a) {
                        *g += v * weight;
                    }
                }
            }
            let column = &mut s.hessian[j * n..(j + 1) * n];
            let scale = 0.5 * sign / DIFFERENCE_STEP;
            if sign > 0.0 {
                column.fill(0.0);
            }
            for (h, g) in column.iter_mut().zip(&s.work) {
                *h += scale * g;
            }
        }
        s.delta[j] = 0.0;
    }
    for (i, &fi) in ctx.layout.first.iter().enumerate() {
        for j in fi..=i {
            let mut k = 0.5 * (s.hessian[j * n + i] + s.hessian[i * n + j]);
            for r in 0..rows {
                k += QP_PENALTY * s.rows.a[r * n + i] * s.rows.a[r * n + j];
            }
            ws.current.jtj[i * n + j] = k;
        }
        let mut g = s.gradient[i];
        for r in 0..rows {
            g += QP_PENALTY * s.rows.a[r * n + i] * s.rows.c[r];
        }
        ws.current.jtr[i] = g;
    }
    used
}

/// Least-squares multipliers `μ = −(A Aᵀ)⁻¹ A ∇f` into `s.mu`, with `∇f` in
/// `s.work` and the columns of unknowns on a bound (or frozen) left out: a
/// bound's own multiplier takes up those components.
fn multipliers(s: &mut Scratch, x: &State, n: usize) {
    let rows = s.rows.rows;
    s.boxes.on_bound(x, &mut s.bound);
    for r in 0..rows {
        s.rhs[r] = s.rows.a[r * n..(r + 1) * n]
            .iter()
            .zip(&s.work)
            .zip(&s.bound)
            .filter(|(_, &b)| !b)
            .map(|((v, g), _)| v * g)
            .sum();
    }
    if !gram_solve(&s.rows, n, &s.bound, &s.rhs, &mut s.gram, &mut s.mu) {
        s.mu.iter_mut().for_each(|v| *v = 0.0);
    }
}

/// Solves `(A_F A_Fᵀ) y = −rhs` for `y` (the first `rows.rows` entries of
/// `y`), with `A_F` the recorded rows without the columns in `mask`. False
/// when `A_F A_Fᵀ` is singular (a constraint no free unknown moves).
fn gram_solve(
    rows: &EqualityRows,
    n: usize,
    mask: &[bool],
    rhs: &[f64],
    gram: &mut Gram,
    y: &mut [f64],
) -> bool {
    let m = rows.rows;
    for (a, &rhs_a) in rhs.iter().enumerate().take(m) {
        let ra = &rows.a[a * n..(a + 1) * n];
        for b in 0..=a {
            let rb = &rows.a[b * n..(b + 1) * n];
            gram.eq.jtj[a * m + b] = ra
                .iter()
                .zip(rb)
                .zip(mask)
                .filter(|(_, &masked)| !masked)
                .map(|((u, v), _)| u * v)
                .sum();
        }
        gram.eq.jtr[a] = rhs_a;
    }
    // `damped_solve` reads an `m × m` system from the front of the buffers.
    damped_solve(
        &gram.eq,
        &gram.first[..m],
        MULTIPLIER_DAMPING,
        &mut gram.factor[..m * m],
        &mut y[..m],
    )
}

/// Solves the normal equations in `ws.current` (damping `lambda`) for
/// `ws.step`, with the unknowns that would leave their boxes pinned (see
/// [`crate::solver::boxes`]). False when the matrix is not positive definite.
fn solve_in_boxes(
    ctx: &Context<'_>,
    ws: &mut LmWorkspace,
    s: &mut Scratch,
    x: &State,
    lambda: f64,
) -> bool {
    s.saved.jtj.copy_from_slice(&ws.current.jtj);
    s.saved.jtr.copy_from_slice(&ws.current.jtr);
    s.pinned.copy_from_slice(&s.active);
    pin(&mut ws.current, &ctx.layout.first, &s.pinned);
    for _ in 0..=ctx.layout.n_vars {
        if !solve_normal_equations(ctx, ws, lambda) {
            return false;
        }
        if !s.boxes.pin_leaving(x, &ws.step, &mut s.pinned) {
            return true;
        }
        ws.current.jtj.copy_from_slice(&s.saved.jtj);
        ws.current.jtr.copy_from_slice(&s.saved.jtr);
        pin(&mut ws.current, &ctx.layout.first, &s.pinned);
    }
    true
}

/// Projects `x` onto the solution space `h = 0` by Gauss-Newton on the
/// equality rows alone, inside the boxes; returns the evaluations used.
///
/// Each step is the least-norm correction `δ = −A_Fᵀ (A_F A_Fᵀ)⁻¹ h` over the
/// unknowns not held by a bound: it moves `x` across the solution space, not
/// along it, and a point on it stays put. It stops when `|h|∞` is below
/// `PROJECTED_RESIDUAL` or stops decreasing; from nearby it converges
/// quadratically.
fn project(
    ctx: &Context<'_>,
    ws: &mut LmWorkspace,
    s: &mut Scratch,
    x: &mut State,
    weights: Weights,
) -> usize {
    let n = ctx.layout.n_vars;
    let mut previous = f64::INFINITY;
    for iter in 1..=PROJECTION_ITERATIONS {
        ws.evaluator.evaluate(ctx, x, weights, &mut ws.candidate);
        let Some(rows) = ws.evaluator.record.as_ref() else {
            return iter;
        };
        let residual = rows.c[..rows.rows]
            .iter()
            .fold(0.0_f64, |a, c| a.max(c.abs()));
        if residual <= PROJECTED_RESIDUAL || residual >= previous {
            return iter;
        }
        previous = residual;
        s.rhs[..rows.rows].copy_from_slice(&rows.c[..rows.rows]);
        if !gram_solve(rows, n, &s.active, &s.rhs, &mut s.gram, &mut s.y) {
            return iter;
        }
        s.correction.iter_mut().for_each(|d| *d = 0.0);
        for r in 0..rows.rows {
            let a = &rows.a[r * n..(r + 1) * n];
            for ((d, &v), &held) in s.correction.iter_mut().zip(a).zip(&s.active) {
                if !held {
                    *d += v * s.y[r];
                }
            }
        }
        x.retract(&s.correction, ctx.layout, &mut ws.trial);
        s.boxes.clamp(&mut ws.trial);
        std::mem::swap(x, &mut ws.trial);
    }
    PROJECTION_ITERATIONS
}
