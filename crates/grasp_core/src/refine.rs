//! Optimising the secondary objectives inside the solution space.
//!
//! From a verified configuration `x`, each iteration
//!
//! 1. solves the Gauss-Newton step of objective plus constraints with a very
//!    stiff equality weight (`QP_PENALTY`): to first order the step minimises
//!    the objective's linear model subject to the linearised contact
//!    constraints;
//! 2. moves along it (halving until accepted) and *projects back* onto the
//!    solution space by a few Levenberg-Marquardt iterations on the
//!    constraints alone (the curvature of the solution space makes the bare
//!    step leave it; a penalty method alone crawls along the curved valley);
//! 3. accepts the point only if it verifies (the constraints stay verified) and
//!    lowers the objective.
//!
//! It stops when no step is accepted or the objective stops decreasing.

use crate::lm::{run_stage, solve_normal_equations, Context, LmWorkspace};
use crate::objectives::Objective;
use crate::problem::GraspType;
use crate::residuals::{State, Weights};
use crate::solve::Candidate;
use crate::verify::verify;

/// Equality weight of the step computation (step 1).
const QP_PENALTY: f64 = 1e6;
/// Equality weight of the projection (step 2).
const PROJECTION_PENALTY: f64 = 1e4;
/// LM iterations of one projection.
const PROJECTION_ITERATIONS: usize = 10;
/// Step halvings before an iteration gives up.
const HALVINGS: usize = 6;
/// Relative objective decrease below which the refinement has converged.
const CONVERGED: f64 = 1e-12;
/// Damping of the step computation, relative to the diagonal (near Gauss-Newton).
const STEP_LAMBDA: f64 = 1e-10;
/// The bound sharpness of the refinement is that of this continuation stage.
const SHARPNESS_STAGE: i32 = 7;

/// Refines the verified candidate `base`; returns the best verified point found
/// (`None` when none improved on `base`) and the LM iterations used.
pub(crate) fn refine(
    ctx: &Context<'_>,
    ws: &mut LmWorkspace,
    x: &mut State,
    base: &Candidate,
) -> (Option<Candidate>, usize) {
    let options = ctx.options;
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
    let sharpness = options.sharpness_initial * options.sharpness_growth.powi(SHARPNESS_STAGE);
    let step_weights = Weights {
        equality: QP_PENALTY,
        sharpness,
        objective: options.objective,
        collision: 0.0,
    };
    let projection = Weights {
        equality: PROJECTION_PENALTY,
        sharpness,
        objective: Objective::default(),
        collision: 0.0,
    };
    let n = ctx.layout.n_vars;
    let mut merit = merit_of(ctx, ws, x);
    let mut trial = x.clone();
    let mut step = vec![0.0; n];
    let mut scaled = vec![0.0; n];
    let mut best = None;
    let mut used = 0;
    for _ in 0..options.refine_iterations {
        ctx.evaluate(&mut ws.evaluator, x, step_weights, &mut ws.current);
        used += 1;
        if !solve_normal_equations(ctx, ws, STEP_LAMBDA) {
            break;
        }
        // Kept apart: the projection below reuses `ws.step`.
        step.copy_from_slice(&ws.step);
        let mut accepted = false;
        let mut alpha = 1.0;
        for _ in 0..HALVINGS {
            for (d, s) in scaled.iter_mut().zip(&step) {
                *d = s * alpha;
            }
            x.retract(&scaled, ctx.layout, &mut trial);
            ctx.evaluate(&mut ws.evaluator, &trial, projection, &mut ws.current);
            let mut lambda = options.lambda_initial;
            let (_, iters) = run_stage(
                ctx,
                ws,
                &mut trial,
                projection,
                &mut lambda,
                PROJECTION_ITERATIONS,
                &mut |_| false,
            );
            used += iters;
            let v = verify(ctx.hand, ctx.problem, &trial.wrist, &trial.q, options);
            // The answer is the clamped configuration: judge that one.
            trial.q.clone_from(&v.dofs);
            let m = merit_of(ctx, ws, &trial);
            if v.feasible() && m < merit {
                let decrease = merit - m;
                merit = m;
                std::mem::swap(x, &mut trial);
                let violation = v.violation(options);
                best = Some(Candidate {
                    verification: v,
                    wrist: x.wrist,
                    penalty: PROJECTION_PENALTY,
                    sharpness: base.sharpness,
                    violation,
                });
                accepted = decrease > CONVERGED * merit.abs().max(f64::MIN_POSITIVE);
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    (best, used)
}

/// The objective alone at `x`.
fn merit_of(ctx: &Context<'_>, ws: &mut LmWorkspace, x: &State) -> f64 {
    ws.evaluator.objective_value(
        ctx.hand,
        ctx.problem,
        ctx.layout,
        x,
        ctx.options.objective,
        &mut ws.candidate,
    )
}
