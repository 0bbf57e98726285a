//! The starts of the multi-start search: where each start places the wrist
//! and the joints, and the staged LM run from one start to its best answer
//! (figures behind the constants in docs/tuning.md).

use nalgebra::Isometry3;
use rand_chacha::ChaCha8Rng;

use crate::model::hand::Hand;
use crate::options::Objective;
use crate::problem::grasp_problem::GraspProblem;
use crate::problem::initial::{lerp, random_configuration, rigid_fit, unit, Initial};
use crate::report::verify::{verify_into, Verification};
use crate::solver::candidate::Candidate;
use crate::solver::context::Context;
use crate::solver::layout::{Layout, State};
use crate::solver::lm::{run_stage, Budget, LmWorkspace, StageEnd};
use crate::solver::normal_equations::Weights;

/// Weight of the pad and normal directions against the contact points in the
/// rigid fit of the first start (in units of the squared hand scale): with the
/// directions the fit turns the hand to face the contacts.
const FIRST_DIRECTION_WEIGHT: f64 = 0.15;
/// The second start's joints sit at this fraction of their ranges (from the
/// lower limit): a more open hand than mid range, which more often verifies
/// where the first start did not.
const OPEN_HAND_FRACTION: f64 = 0.35;
/// Range of the direction weight of the rigid fit ([`FIRST_DIRECTION_WEIGHT`])
/// drawn for restarts, for diversity.
const RESTART_DIRECTION_WEIGHTS: (f64, f64) = (0.05, 0.5);
/// A repair, and the first stage of a start, end early once [`STALL_STEPS`]
/// accepted steps in a row each lower the cost by at most this fraction: it
/// has levelled off, and the next stage (or start) is the better use of the
/// iterations. A stalled repair has settled where the contacts and the
/// avoidance rows balance; a stalled first stage has left a contact just
/// outside its tolerance, which the stiffer second stage takes in. Later
/// stages keep their full budget, since their first, heavily damped steps
/// lower the cost little while they still converge.
pub(crate) const STALL_DECREASE: f64 = 0.01;
/// See [`STALL_DECREASE`].
pub(crate) const STALL_STEPS: usize = 2;

/// How a start's joints are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum StartKind {
    /// The caller's joints (and wrist), else mid range.
    Given,
    /// An open hand: every bounded DOF at [`OPEN_HAND_FRACTION`] of its range.
    OpenHand,
    /// Random joints in the central 80 % of each range.
    Random,
}

impl StartKind {
    /// The kind of start number `start` of a solve: the caller's (or mid
    /// range), then an open hand, then random ones; with `open_first` the
    /// open hand and mid range swap (a solve avoiding collisions: a curled
    /// mid-range hand often ends deep in the object or in itself; evidence in
    /// docs/tuning.md, "Open hand first").
    pub(crate) fn of(start: usize, open_first: bool) -> Self {
        match (start, open_first) {
            (0, false) | (1, true) => Self::Given,
            (0, true) | (1, false) => Self::OpenHand,
            _ => Self::Random,
        }
    }
}

/// The first start of a solve given no start: the DOFs at mid range (those
/// held, or with equal limits, at their held values) and the wrist `X_WH` by
/// the rigid fit of the hand onto the contacts: its points (pinch: the middle of
/// the distal segment; precision: the tip-sphere centre) onto the contact
/// points, its pads onto the inward normals. A solve tries it first unless it avoids
/// collisions (then an open hand goes first). Exposed so that other solvers
/// can be compared from the same start.
///
/// Returns `(X_WH, DOF values)` (metres; rad or m, `Hand::dofs` order).
#[must_use]
pub fn first_start(hand: &Hand, problem: &GraspProblem) -> (Isometry3<f64>, Vec<f64>) {
    let layout = Layout::new(hand, problem);
    // A given-kind start without a caller's wrist draws nothing from the stream.
    let mut unused = <ChaCha8Rng as rand::SeedableRng>::seed_from_u64(0);
    let state = start_state(
        hand,
        problem,
        &Initial::default(),
        StartKind::Given,
        &layout,
        &mut unused,
    );
    (state.wrist, state.q)
}

/// The state of a start of `kind`; the wrist fixed, given (for
/// [`StartKind::Given`]), or rigidly fitted to the contacts.
pub(crate) fn start_state(
    hand: &Hand,
    problem: &GraspProblem,
    initial: &Initial,
    kind: StartKind,
    layout: &Layout,
    rng: &mut ChaCha8Rng,
) -> State {
    let mut q = match kind {
        StartKind::Given => initial
            .dofs
            .clone()
            .unwrap_or_else(|| hand.mid_configuration()),
        StartKind::OpenHand => hand
            .dofs
            .iter()
            .map(|d| {
                if d.lower.is_finite() && d.upper.is_finite() {
                    lerp(d.lower, d.upper, OPEN_HAND_FRACTION)
                } else {
                    0.0
                }
            })
            .collect(),
        StartKind::Random => random_configuration(hand, rng),
    };
    for (v, (frozen, value)) in q
        .iter_mut()
        .zip(layout.frozen.iter().zip(&layout.frozen_value))
    {
        if *frozen {
            *v = *value;
        }
    }
    let weight = if kind == StartKind::Random {
        let (lo, hi) = RESTART_DIRECTION_WEIGHTS;
        lo + (hi - lo) * unit(rng)
    } else {
        FIRST_DIRECTION_WEIGHT
    };
    let wrist = match (problem.fixed_wrist, initial.wrist, kind) {
        (Some(w), _, _) | (None, Some(w), StartKind::Given) => w,
        _ => rigid_fit(hand, problem, &q, weight),
    };
    let slides = problem
        .contacts
        .iter()
        .map(|c| 0.5 * hand.fingers[c.finger].geometry.length)
        .collect();
    State { wrist, q, slides }
}

/// After the first stage, a start whose worst contact is still further than
/// `abandon_error` tolerances away rarely verifies (on generated DLR Hand II
/// pinch sets: 6 of 299 successful starts were past 5 mm then, against 197 of
/// 204 failed ones); a fresh start is the better bet.
/// `scratch` takes the verification (and keeps its room).
pub(crate) fn hopeless(ctx: &Context<'_>, x: &State, scratch: &mut Verification) -> bool {
    let limit = ctx.options.abandon_error * ctx.options.position_tolerance;
    verify_into(scratch, ctx.hand, ctx.problem, &x.wrist, &x.q, ctx.options);
    scratch.contacts.iter().any(|c| c.position_error > limit)
}

/// Penalty continuation from `x`; returns the best verification of this start.
pub(crate) fn run_start(
    ctx: &Context<'_>,
    ws: &mut LmWorkspace,
    x: &mut State,
) -> (Candidate, usize) {
    let options = ctx.options;
    let mut weights = Weights {
        equality: options.penalty_initial,
        sharpness: options.sharpness_initial,
        objective: Objective::default(),
        collision: 0.0,
        variable_bounds: true,
    };
    let mut lambda = options.lambda_initial;
    let mut used = 0;
    let mut accepted: Option<(Verification, Isometry3<f64>)> = None;
    // Every verification of this start is made into this one (no allocation
    // inside the LM loop); an accepted one is moved out.
    let mut scratch = Verification::for_problem(ctx.hand, ctx.problem);
    ws.evaluator.evaluate(ctx, x, weights, &mut ws.current);
    // The start itself may already hold (a tracked grasp refined online).
    verify_into(&mut scratch, ctx.hand, ctx.problem, &x.wrist, &x.q, options);
    if scratch.feasible() {
        accepted = Some((std::mem::take(&mut scratch), x.wrist));
    }
    for stage in 0..options.max_stages {
        if accepted.is_some() || used >= options.max_iterations {
            break;
        }
        let budget = options.stage_iterations.min(options.max_iterations - used);
        let mut check = |s: &State| {
            verify_into(&mut scratch, ctx.hand, ctx.problem, &s.wrist, &s.q, options);
            let ok = scratch.feasible();
            if ok {
                accepted = Some((std::mem::take(&mut scratch), s.wrist));
            }
            ok
        };
        let (end, iters) = run_stage(
            ctx,
            ws,
            x,
            weights,
            &mut lambda,
            Budget {
                iterations: budget,
                // The first stage only (see `STALL_DECREASE`).
                stall: (stage == 0).then_some((STALL_DECREASE, STALL_STEPS)),
            },
            &mut check,
        );
        used += iters;
        if end == StageEnd::Accepted {
            break;
        }
        if stage == 0 && hopeless(ctx, x, &mut scratch) {
            break;
        }
        weights.equality *= options.penalty_growth;
        weights.sharpness *= options.sharpness_growth;
        lambda = lambda.max(options.lambda_initial);
        ws.evaluator.evaluate(ctx, x, weights, &mut ws.current);
    }
    let (verification, wrist) = accepted.unwrap_or_else(|| {
        verify_into(&mut scratch, ctx.hand, ctx.problem, &x.wrist, &x.q, options);
        (scratch, x.wrist)
    });
    let violation = verification.violation(options);
    (
        Candidate {
            verification,
            wrist,
            penalty: weights.equality,
            sharpness: weights.sharpness,
            violation,
            collisions: None,
        },
        used,
    )
}
