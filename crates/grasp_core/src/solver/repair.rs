//! The repair of a start that verifies but collides: LM with the avoidance
//! rows on, from the verified configuration, until it verifies collision-free
//! (figures behind the constants in docs/tuning.md).

use nalgebra::Isometry3;

use crate::collision::{check_until_first_hit, find_collisions, CollisionReport, CollisionScene};
use crate::model::hand::Hand;
use crate::options::Objective;
use crate::problem::grasp_problem::GraspProblem;
use crate::report::verify::{verify_into, Verification};
use crate::solver::candidate::Candidate;
use crate::solver::context::Context;
use crate::solver::layout::State;
use crate::solver::lm::{run_stage, Budget, LmWorkspace};
use crate::solver::normal_equations::Weights;

use crate::solver::starts::{STALL_DECREASE, STALL_STEPS};

/// Least equality and collision weight of a repair (the weights of the stage
/// where the start verified, when larger).
const REPAIR_PENALTY_FLOOR: f64 = 1.0;
/// LM damping of a repair at its start and after each of its stages: a repair
/// starts at a verified configuration, near a solution, where lighter damping
/// than a start from afar needs (`lambda_initial`) suits it.
const REPAIR_LAMBDA: f64 = 0.01;
/// LM iterations of a repair (at most `stage_iterations`), in one stage: a
/// repair that finds no collision-free configuration this soon rarely finds
/// one later.
const REPAIR_ITERATIONS: usize = 25;
/// LM iterations of a repair's second stage, with the contact weight raised by
/// `penalty_growth` and the bound sharpness by `sharpness_growth`: it runs when
/// the first ends collision-free but off its contacts (where the avoidance rows
/// and the contacts balanced). The sharpness grows too so that a slide held
/// past the end of its segment by the bounds is pulled back.
const STIFF_REPAIR_ITERATIONS: usize = 10;
/// Object probes within the avoidance margin at a repair's start above which
/// its collision weight is scaled down in proportion, so that the avoidance
/// rows' stiffness (their `JᵀJ`, a sum over the probes) is that of this many
/// probes at the full weight: a hand whose bulky links lie along the surface is
/// otherwise pushed off its contacts.
const REPAIR_PROBES: usize = 200;

/// The deepest collision (m) of a candidate by [`find_collisions`] (each
/// shape's depth at its first evidence), 0 when collision-free; the candidate
/// keeps the report.
pub(crate) fn collision_depth(
    hand: &Hand,
    problem: &GraspProblem,
    scene: &CollisionScene,
    c: &mut Candidate,
) -> f64 {
    let report = find_collisions(
        hand,
        scene,
        &c.wrist,
        &c.verification.dofs,
        &problem.contacts,
    );
    let depth = report
        .as_ref()
        .map_or(f64::INFINITY, CollisionReport::max_depth);
    c.collisions = report.ok();
    depth
}

/// LM with the avoidance rows on, from a verified but colliding `x`, for at
/// most [`REPAIR_ITERATIONS`], ended early once its cost levels off
/// ([`STALL_DECREASE`]); the first configuration that verifies and is
/// collision-free ends it. A repair that ends collision-free but off its
/// contacts goes on for at most [`STIFF_REPAIR_ITERATIONS`] with the contact
/// weight raised by `penalty_growth` and the bound sharpness by
/// `sharpness_growth` (the next stage of the continuation).
pub(crate) fn repair(
    ctx: &Context<'_>,
    ws: &mut LmWorkspace,
    x: &mut State,
    from: &Candidate,
    scene: &CollisionScene,
) -> (Option<Candidate>, usize) {
    let options = ctx.options;
    let mut weights = Weights {
        equality: from.penalty.max(REPAIR_PENALTY_FLOOR),
        sharpness: from.sharpness.max(options.sharpness_initial),
        objective: Objective::default(),
        collision: from.penalty.max(REPAIR_PENALTY_FLOOR),
        variable_bounds: true,
    };
    let mut lambda = REPAIR_LAMBDA;
    let mut test = RepairTest::new(ctx, from);
    ws.evaluator.evaluate(ctx, x, weights, &mut ws.current);
    let in_reach = ws.evaluator.avoidance_probes();
    if in_reach > REPAIR_PROBES {
        // As stiff as REPAIR_PROBES probes would be at the full weight.
        weights.collision *= REPAIR_PROBES as f64 / in_reach as f64;
        ws.evaluator.evaluate(ctx, x, weights, &mut ws.current);
    }
    let stall = Some((STALL_DECREASE, STALL_STEPS));
    let budget = Budget {
        iterations: options.stage_iterations.min(REPAIR_ITERATIONS),
        stall,
    };
    let mut accepts = |s: &State| test.accepts(ctx, scene, s);
    let (_, mut used) = run_stage(ctx, ws, x, weights, &mut lambda, budget, &mut accepts);
    if test.accepted.is_none() && test.pushed_off_contacts(ctx, scene, x) {
        weights.equality *= options.penalty_growth;
        weights.sharpness *= options.sharpness_growth;
        ws.evaluator.evaluate(ctx, x, weights, &mut ws.current);
        let budget = Budget {
            iterations: options.stage_iterations.min(STIFF_REPAIR_ITERATIONS),
            stall,
        };
        let mut accepts = |s: &State| test.accepts(ctx, scene, s);
        let (_, more) = run_stage(ctx, ws, x, weights, &mut lambda, budget, &mut accepts);
        used += more;
    }
    let candidate = test.accepted.map(|(verification, wrist, report)| {
        let violation = verification.violation(options);
        Candidate {
            verification,
            wrist,
            penalty: weights.equality,
            sharpness: weights.sharpness,
            violation,
            collisions: Some(report),
        }
    });
    (candidate, used)
}

/// The acceptance test of a repair's iterates: verified, then collision-free
/// by a check that stops at the first hit, testing first the link that
/// collided last (at first, the start's deepest hit).
pub(crate) struct RepairTest {
    /// The link tested first.
    pub(crate) first: usize,
    /// The accepted configuration: its verification, wrist and (empty) report.
    pub(crate) accepted: Option<(Verification, Isometry3<f64>, CollisionReport)>,
    /// Every verification of the repair is made into this one; an accepted
    /// one is moved out.
    pub(crate) scratch: Verification,
}

impl RepairTest {
    fn new(ctx: &Context<'_>, from: &Candidate) -> Self {
        let first = from
            .collisions
            .as_ref()
            .and_then(|r| r.hits.iter().max_by(|a, b| a.depth.total_cmp(&b.depth)))
            .map_or(0, |h| h.link);
        Self {
            first,
            accepted: None,
            scratch: Verification::for_problem(ctx.hand, ctx.problem),
        }
    }

    /// Whether `s` verifies and is collision-free (then kept in `accepted`).
    pub(crate) fn accepts(&mut self, ctx: &Context<'_>, scene: &CollisionScene, s: &State) -> bool {
        let v = &mut self.scratch;
        verify_into(v, ctx.hand, ctx.problem, &s.wrist, &s.q, ctx.options);
        if !v.feasible() {
            return false;
        }
        match first_hit(&mut self.first, ctx, scene, s, &v.dofs) {
            Some(report) if report.collision_free() => {
                self.accepted = Some((std::mem::take(v), s.wrist, report));
                true
            }
            _ => false,
        }
    }

    /// Whether `s` does not verify yet collides nowhere: the avoidance rows
    /// have pushed the hand off its contacts.
    pub(crate) fn pushed_off_contacts(
        &mut self,
        ctx: &Context<'_>,
        scene: &CollisionScene,
        s: &State,
    ) -> bool {
        let v = &mut self.scratch;
        verify_into(v, ctx.hand, ctx.problem, &s.wrist, &s.q, ctx.options);
        !v.feasible()
            && first_hit(&mut self.first, ctx, scene, s, &v.dofs)
                .is_some_and(|r| r.collision_free())
    }
}

/// The check of `s` (DOF values `dofs`) up to its first hit, testing link
/// `first` first; the hit's link is tested first next time. `None` if the
/// check fails.
pub(crate) fn first_hit(
    first: &mut usize,
    ctx: &Context<'_>,
    scene: &CollisionScene,
    s: &State,
    dofs: &[f64],
) -> Option<CollisionReport> {
    let report = check_until_first_hit(
        ctx.hand,
        scene,
        &s.wrist,
        dofs,
        &ctx.problem.contacts,
        *first,
    )
    .ok()?;
    if let Some(h) = report.hits.first() {
        *first = h.link;
    }
    Some(report)
}
