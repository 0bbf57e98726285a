//! The solve: penalty continuation (`pᵉ, pᵇ → ∞`, paper section 3.3) around
//! Levenberg-Marquardt, stopping as soon as a configuration verifies; a first
//! stage whose cost levels off hands over to the next ([`STALL_DECREASE`]).
//! The starts: the caller's (or the mid-range hand rigidly fitted to the
//! contacts), then an open hand fitted the same way, then seeded random ones
//! (with collision avoidance and no start from the caller, the open hand goes
//! first: it collides less, see [`StartKind::of`]; with two contacts each
//! start of the solver's own wrist is turned about the contact line away
//! from the obstacles, see [`crate::turn_away`]).
//! With a secondary objective each verified start is refined
//! ([`crate::refine`]) and `objective_starts` of them are compared. With
//! collision avoidance a verified start that collides is repaired at once
//! with the avoidance rows on (`collision::avoid`), their weight scaled down
//! when many probes are in reach ([`REPAIR_PROBES`]); a start deeper than
//! [`DEEPEST_REPAIR`] is never repaired (nor checked exactly when the
//! distance grid alone proves it so, and it is no less deep than the least
//! colliding answer so far); a repair ends early once its cost levels off (as
//! a first stage does), and one that ends collision-free but off its contacts
//! goes on with the contact weight and bound sharpness raised
//! ([`STIFF_REPAIR_ITERATIONS`]);
//! after [`MAX_REPAIRS`] repairs, or [`MAX_COLLIDING_STARTS`] colliding
//! starts, the least colliding answer is returned.

use std::time::Instant;

use nalgebra::Isometry3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::collision::{
    check_collisions, check_until_first_hit, find_collisions, proven_object_depth, CollisionDepth,
    CollisionReport, CollisionScene,
};
use crate::error::{Error, Result};
use crate::hand::Hand;
use crate::initial::{lerp, random_configuration, rigid_fit, unit};
use crate::lm::{run_stage, Budget, Context, LmWorkspace, StageEnd};
use crate::objectives::{criteria, Objective};
use crate::options::SolveOptions;
use crate::pool::Pooled;
use crate::problem::GraspProblem;
use crate::reach::certify_unreachable;
use crate::refine::refine;
use crate::residuals::{Layout, State, Weights};
use crate::solution::{Solution, Termination};
use crate::turn_away::turn_away;
use crate::verify::{verify, verify_into, Verification};

/// Weight of the pad and normal directions against the contact points in the
/// rigid fit of the first start (in units of the squared hand scale). Chosen on
/// generated DLR Hand II problems: 0.15 verified 83 % of first starts, 1.0 80 %,
/// 0 (points only) 54 %.
const FIRST_DIRECTION_WEIGHT: f64 = 0.15;
/// The second start's joints sit at this fraction of their ranges (from the
/// lower limit): a more open hand than mid range. On 1500 generated DLR Hand II
/// four-finger pinches (seeds 40 000 on) the share verified within two starts
/// rose from 0.896 (a random second start) to 0.926, and the 90th percentile of
/// LM iterations fell from 96 to 69; the other test hands stayed within ±0.01.
const OPEN_HAND_FRACTION: f64 = 0.35;
/// Least equality and collision weight of a repair (the weights of the stage
/// where the start verified, when larger).
const REPAIR_PENALTY_FLOOR: f64 = 1.0;
/// LM damping of a repair at its start and after each of its stages. A repair
/// starts at a verified configuration, near a solution, where lighter damping
/// than a start from afar needs (`lambda_initial`, 0.3) suits it. Thumb-index
/// pinches with avoidance (`benchmarks/collisions.py`, and 64 other pinches
/// per object), collision-free counts of marker, mug and sponge and the
/// sponge's median time: with 0.3, 31, 17, 26 of 32 at 2.5 and 3.5 ms (two
/// runs), and 61, 31, 52 of 64 at 2.3 and 1.4 ms; with 0.01, 31, 17, 27 at
/// 1.3 and 1.4 ms, and 60, 30, 54 at 1.5 and 1.1 ms.
const REPAIR_LAMBDA: f64 = 0.01;
/// Rounding allowed when a later start's smallest margin is compared with the
/// first verified answer's (normalised).
const MARGIN_SLACK: f64 = 1e-12;
/// Seed of the further starts of an objective solve (see [`solve()`]).
const EXPLORE_SEED: u64 = 0x0b5e_55ed;
/// `ChaCha` stream of the restarts (see [`solve()`]).
const RESTART_STREAM: u64 = 0x5245_5354_4152_5453;
/// Range of that weight drawn for restarts, for diversity.
const RESTART_DIRECTION_WEIGHTS: (f64, f64) = (0.05, 0.5);

/// LM iterations of a repair (at most `stage_iterations`), in one stage: a
/// repair that finds no collision-free configuration this soon rarely finds
/// one later. On 32 thumb-index pinches per YCB object
/// (`benchmarks/collisions.py`), every successful repair succeeded within 10
/// (marker), 13 (mug) and 30 (sponge) iterations, and none in the second
/// stage of 10 that a 10-fold collision weight used to add; with one stage of
/// 20, 25 or 30 iterations instead of 40 + 10 the collision-free counts stayed
/// 31, 17, 27 (at 20, the mug's mean instructions per solve fell from 303 M to
/// 161 M, the sponge's from 63 M to 38 M). On 64 other pinches per object
/// (seed 7), one stage of 25 kept the marker at 60 and the mug at 30, the
/// sponge fell from 54 to 53 (53 at 20 and 30 too), and the mug's median time
/// fell from 63 to 31 ms.
const REPAIR_ITERATIONS: usize = 25;
/// A repair, and the first stage of a start, end early once [`STALL_STEPS`]
/// accepted steps in a row each lower the cost by at most this fraction: it
/// has levelled off, and the next stage (or start) is the better use of the
/// iterations.
///
/// A repair has then settled where the contacts and the avoidance rows
/// balance, still colliding. Replayed on the logged costs of every repair of
/// 32 thumb-index pinches per YCB object (`benchmarks/collisions.py`; mug,
/// sponge, marker: 174, 96, 18 repairs, of which 19, 25, 7 succeeded), this
/// rule ends no successful repair early and saves 35 %, 22 % and 42 % of the
/// failing ones' iterations (1 % and one step would cut one mug and two
/// sponge successes; 3 % and two steps, three sponge ones). Run, it kept every
/// collision-free count there and on 64 other sets per object (seeds 7 and 3);
/// the mug's median fell from 12.3 to 6.7–7.3 ms.
///
/// A first stage has then typically left a contact just outside its
/// tolerance, held there by the bound terms at the low first penalty, and the
/// stiffer second stage takes it in; or it has stalled far off and the start
/// is abandoned sooner (`hopeless`). On the benchmark problems
/// (`benchmarks/run.py`: DLR Hand II, Allegro, LEAP, Ability; pinch and
/// precision; 2, 3 and 4 fingers; 1000 each) the mean LM iterations per
/// solve, summed over the 24 cases, fell from 294.5 to 252.1, with 23 999 of
/// 24 000 answers verified instead of all; on 1000 other problems per case,
/// from 302.9 to 257.6, 23 998 verified either way. Later stages keep their
/// full budget: each starts with the damping reset to `lambda_initial`, and
/// its first, heavily damped steps can lower the cost by less than 1 % while
/// it is still converging (with the rule in every stage, 7 of 1000
/// three-finger Ability precision problems of `benchmarks/solve_targets.py`
/// failed, none without it).
const STALL_DECREASE: f64 = 0.01;
/// See [`STALL_DECREASE`].
const STALL_STEPS: usize = 2;
/// LM iterations of a repair's second stage, with the contact weight raised by
/// `penalty_growth` (and the bound sharpness, below): it runs when the first
/// ends collision-free but off its contacts (position errors of 1-4 mm, where
/// the avoidance rows and the contacts balanced). On 32 thumb-index pinches
/// per YCB object (`benchmarks/collisions.py`) collision-free answers (mug,
/// sponge) went from 22, 28 to 23, 30, and on 64 other sets each from 33, 52
/// to 33, 59 (seed 7) and from 37, 58 to 39, 62 (seed 3); 5 or 20 here, or a
/// growth of 3 or 100 instead of 10, gave the same to within one answer a run.
///
/// The bound sharpness grows too (by `sharpness_growth`), as in every next
/// stage of the continuation. With the contact weight alone, a short finger's
/// slide stayed past the end of its segment, held there by bounds no stiffer
/// than before: on the Shadow hand's mug pinches the second stage ended
/// collision-free but still 1.5-2.1 mm off (by the verification, which clamps
/// the slide), and with the sharpness raised most such repairs succeeded in
/// 1-7 iterations. Collision-free answers over 32 sets of seed 1 and 64 each
/// of seeds 7 and 3 (as for [`REPAIR_PROBES`]), without and with it: Shadow
/// mug 109 and 129 (median LM iterations of the seed-1 sets 123 and 45),
/// sponge 134 and 136; LEAP mug 98 and 103, sponge 153 and 154; Ability mug 92
/// and 96; Allegro mug 117 and 120; DLR Hand II mug 118 and 118, sponge 154 and
/// 155, marker 154 and 154.
const STIFF_REPAIR_ITERATIONS: usize = 10;
/// Object probes within the avoidance margin at a repair's start above which
/// its collision weight is scaled down in proportion, so that the avoidance
/// rows' stiffness (their `JᵀJ`, a sum over the probes) is that of this many
/// probes at the full weight. A hand whose bulky links lie along the surface
/// (the URDF hands' boxes and hulls: a median of 760-770 probes in reach at a
/// repair's start on the YCB mug, against 180 for the DLR Hand II and 290 for
/// the Allegro) was otherwise pushed off its contacts, and its repairs failed.
/// Thumb-index pinches with avoidance (32 sets of seed 1 and 64 each of seeds
/// 7 and 3, as `benchmarks/collisions.py --seed` forms and seeds them),
/// collision-free answers summed, without this and with it: DLR Hand II mug
/// 119 and 118, sponge 154 and 154; Allegro mug 112 and 116; LEAP mug 90 and
/// 97, sponge 134 and 153 (LM iterations 17 094 and 7 339); Ability mug 79 and
/// 92; Shadow mug 63 and 111 (iterations 30 041 and 19 099), sponge 131 and
/// 135. With 150 instead, the Shadow mug got 116 and the DLR sponge 152; with
/// 250, the Shadow mug 102.
const REPAIR_PROBES: usize = 200;
/// Repairs per solve; once spent, the solve returns the least colliding
/// verified answer (a repair costs tens of evaluations with avoidance rows:
/// this bounds the cost of problems that have no collision-free answer).
const MAX_REPAIRS: usize = 10;
/// A colliding start deeper than this (m) is not repaired; one no deeper is
/// repaired at once. On 32 thumb-index pinches of the YCB mug, 96 of 174
/// repairs started deeper than 12 mm and none of them succeeded, against 19
/// of the other 78; they took 62 % of the repairs' iterations. Skipped (with
/// [`MAX_COLLIDING_STARTS`] at 32), the freed repairs go to shallower later
/// starts: collision-free answers (marker, mug, sponge) went from 31, 19, 27
/// to 31, 22, 28 on those sets and from 60, 32, 52 to 60, 33, 52 and 61, 36,
/// 57 to 61, 37, 58 on 64 other sets each (seeds 7 and 3), while the mug's mean time per solve fell by 18-36 % and the
/// sponge's by 16-26 %.
///
/// Starts deeper than 8 mm used to wait until six of them did and then go
/// shallowest first (a repair from 8-12 mm rarely succeeded then). With the
/// repairs' collision weight scaled to the probes in reach
/// ([`REPAIR_PROBES`]), repairing every start within this depth at once kept
/// the collision-free answers (DLR Hand II mug 118, sponge 154, marker 154 of
/// 160; Allegro mug 116 → 117, LEAP mug 97 → 98, Shadow mug 111 → 109, sponge
/// 135 → 134; seeds 1, 7 and 3 as for [`REPAIR_PROBES`]), and the median LM
/// iterations of the DLR mug's 32 seed-1 sets fell from 69 to 34 (seed 7: 96
/// to 78): a start 10-12 mm deep that waited for five more was often
/// repaired in a few iterations.
const DEEPEST_REPAIR: f64 = 12e-3;
/// Verified but colliding starts per solve; once reached, the least colliding
/// answer is returned. Without it a solve whose starts all come out deeper than
/// [`DEEPEST_REPAIR`] would spend every restart; with 16 or 24 instead of 32,
/// 1-3 collision-free answers were lost on the 64-set mug and sponge runs above.
const MAX_COLLIDING_STARTS: usize = 32;

/// Largest number of unknowns (wrist, DOF, slides) of one solve: its dense
/// buffers take about `3 · 8 · n²` bytes (100 MB at the limit).
pub const MAX_VARIABLES: usize = 2048;

/// A start given by the caller (as when a grasp is tracked or refined online).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Initial {
    /// Wrist pose `X_WH`; `None`: placed by the rigid fit.
    pub wrist: Option<Isometry3<f64>>,
    /// DOF values (rad or m), shape `(n_dofs,)`; `None`: mid range.
    pub dofs: Option<Vec<f64>>,
}

/// The best answer of one start.
#[derive(Clone)]
pub(crate) struct Candidate {
    pub(crate) verification: Verification,
    pub(crate) wrist: Isometry3<f64>,
    pub(crate) penalty: f64,
    /// `pᵇ` of the stage that produced it.
    pub(crate) sharpness: f64,
    pub(crate) violation: f64,
    /// The collision check of this configuration, when one was made (the
    /// answer's report then needs no second check).
    pub(crate) collisions: Option<CollisionReport>,
}

/// Finds a wrist pose and joint values realising `problem`, or the best
/// configuration found with the reason it fails.
///
/// Deterministic: the same inputs and `seed` give bit-identical results
/// (unless `options.time_budget` stops the solve).
///
/// # Errors
/// [`Error::InvalidOption`] for bad options, [`Error::ShapeMismatch`] or
/// [`Error::NonFinite`] for a bad `initial`. Not finding a grasp is not an error.
///
/// # Example
/// ```
/// use grasp_core::{solve, GraspProblem, GraspType, Hand, Initial, SolveOptions};
/// let hand = Hand::dlr_hand2();
/// // Read a reachable contact off the index finger at mid range.
/// let q = hand.mid_configuration();
/// let finger = &hand.fingers()[hand.finger_index("index").unwrap()];
/// let poses = hand.link_poses(&q).unwrap();
/// let tip = poses[finger.link] * nalgebra::Point3::from(finger.spec.segment_end);
/// let normal = (poses[finger.link].rotation * finger.spec.pad).normalize();
/// let point = tip.coords + normal * finger.spec.radius; // the surface, beyond the pad
/// let problem = GraspProblem::new(&hand, &[point.into()], &[(-normal).into()], &["index"],
///     &[GraspType::Precision]).unwrap();
/// let sol = solve(&hand, &problem, &SolveOptions::default(), &Initial::default(), 0).unwrap();
/// assert!(sol.feasible, "{}", sol.reason(&hand, &SolveOptions::default()));
/// ```
pub fn solve(
    hand: &Hand,
    problem: &GraspProblem,
    options: &SolveOptions,
    initial: &Initial,
    seed: u64,
) -> Result<Solution> {
    options.validate()?;
    if let Some(q) = &initial.dofs {
        hand.check_dofs(q).map_err(|e| match e {
            Error::ShapeMismatch { expected, got, .. } => Error::ShapeMismatch {
                what: "initial DOF values".into(),
                expected,
                got,
            },
            other => other,
        })?;
    }
    if let Some(w) = &initial.wrist {
        if !w.to_homogeneous().iter().all(|v| v.is_finite()) {
            return Err(Error::NonFinite {
                what: "initial wrist pose".into(),
            });
        }
    }
    let started = Instant::now();
    // The layout, and the LM buffers of an earlier solve of this structure on
    // this thread (both go back to the thread's pool at the end).
    let mut pooled = Pooled::take(hand, problem);
    let (layout, workspace, spare) = pooled.parts();
    if layout.n_vars > MAX_VARIABLES {
        return Err(Error::InvalidOption {
            option: "hand",
            message: format!(
                "{} unknowns exceed the solver's limit of {MAX_VARIABLES} (memory grows as the \
                 square, time as the cube of the unknowns)",
                layout.n_vars
            ),
        });
    }
    let ctx = Context {
        deadline: options.time_budget.map(|b| started + b),
        hand,
        problem,
        options,
        layout,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // A stream of its own: `generate` draws its problems from stream 0 of the
    // same seeds, and a restart drawing the very configuration a problem was
    // read off would make a solve look better than it is.
    rng.set_stream(RESTART_STREAM);
    let certificate = if options.precheck_reach {
        certify_unreachable(hand, problem, options.position_tolerance)
    } else {
        None
    };
    if let Some(certificate) = certificate {
        // Report the start configuration and the certificate; no iteration can help.
        let x = start_state(hand, problem, initial, StartKind::Given, layout, &mut rng);
        let verification = verify(hand, problem, &x.wrist, &x.q, options);
        let violation = verification.violation(options);
        let start = Candidate {
            verification,
            wrist: x.wrist,
            penalty: 0.0,
            sharpness: 0.0,
            violation,
            collisions: None,
        };
        let mut sol = finish(hand, problem, start, Termination::Unreachable, 0, 0);
        sol.unreachable = Some(certificate);
        return Ok(sol);
    }
    let avoid = problem
        .collision
        .as_deref()
        .filter(|scene| scene.settings().avoid);
    let mut best: Option<Candidate> = None;
    // Verified but colliding (avoidance on): kept while restarts look for better.
    let mut colliding: Option<(Candidate, f64)> = None;
    let mut repairs = 0;
    // Verified starts that collided (avoidance on).
    let mut colliding_starts = 0;
    let mut iterations = 0;
    // With an objective: the refined answers so far, the best kept with its objective value.
    let objective = !options.objective.is_none();
    let mut optimum: Option<(Candidate, f64)> = None;
    let mut optima = 0;
    let mut tried_heuristic = false;
    // With the joint-margin objective: the smallest margin of the first verified answer.
    let mut margin_floor: Option<f64> = None;
    let given = initial.dofs.is_some() || initial.wrist.is_some();
    // No fixed wrist, wrist box or approach cone: the solver places the wrist.
    let free_wrist =
        problem.fixed_wrist.is_none() && problem.wrist_box.is_none() && problem.approach.is_none();
    // Once an objective solve has its first refined answer, its further starts
    // (`objective_starts`) come from a stream that depends on neither `seed`
    // nor `initial`: every call compares its own optimum with the same others,
    // so calls from different seeds or starts agree whenever one of those is
    // the best. The first of them is the solver's own heuristic (start 0
    // without the caller's guess) when the caller gave one.
    let mut explore = ChaCha8Rng::seed_from_u64(EXPLORE_SEED);
    explore.set_stream(RESTART_STREAM);
    for start in 0..=options.max_restarts {
        // The start, and whether its wrist is the caller's.
        let (mut x, callers_wrist) = if objective && optima > 0 {
            let heuristic = given && optima == 1 && !tried_heuristic;
            tried_heuristic |= heuristic;
            let kind = if heuristic {
                StartKind::Given
            } else {
                StartKind::Random
            };
            let x = start_state(
                hand,
                problem,
                &Initial::default(),
                kind,
                layout,
                &mut explore,
            );
            (x, false)
        } else {
            let kind = StartKind::of(start, avoid.is_some() && !given);
            let x = start_state(hand, problem, initial, kind, layout, &mut rng);
            (x, kind == StartKind::Given && initial.wrist.is_some())
        };
        // An avoiding start of the solver's own wrist turns away from the
        // obstacles (`turn_away`); the caller's wrist, or one a wrist box or
        // approach cone constrains, is left as it is.
        if let (Some(scene), true) = (avoid, !callers_wrist && free_wrist) {
            x.wrist = turn_away(hand, problem, scene, &x.q, &x.wrist);
        }
        let ws =
            workspace.get_or_insert_with(|| LmWorkspace::renew(spare.take(), hand, layout, &x));
        let (mut found, used) = run_start(&ctx, ws, &mut x);
        iterations += used;
        let verified = found.verification.feasible();
        if verified && objective {
            if margin_floor.is_none() && options.objective.joint_margin > 0.0 {
                // The first verified answer is what the plain solve returns.
                let m = criteria(hand, problem, &found.wrist, &found.verification);
                margin_floor = Some(m.min_joint_margin);
            }
            // Each refinement keeps its own start's smallest margin: the later
            // starts' refinements then do not depend on the caller's start.
            let (refined, used) = refine(&ctx, ws, &mut x, &found);
            iterations += used;
            if let Some(r) = refined {
                found = r;
            }
        }
        let accepted = if !verified {
            if best.as_ref().is_none_or(|b| found.violation < b.violation) {
                best = Some(found);
            }
            None
        } else if let Some(scene) = avoid {
            // Once an answer collides, a start the distance grid alone proves
            // deeper than any repair takes, and no less deep than the least
            // colliding answer so far, can be neither repaired nor returned:
            // its exact check is skipped (the grid's depth is at most the
            // check's, see `proven_object_depth`).
            let proven = colliding.as_ref().and_then(|(_, least)| {
                let p = proven_object_depth(
                    hand,
                    scene,
                    &found.wrist,
                    &found.verification.dofs,
                    &problem.contacts,
                )
                .ok()?;
                (p > DEEPEST_REPAIR && p >= *least).then_some(p)
            });
            let depth = match proven {
                Some(p) => p,
                None => collision_depth(hand, problem, scene, &mut found),
            };
            if depth <= 0.0 {
                Some(found)
            } else {
                colliding_starts += 1;
                let repaired = if depth > DEEPEST_REPAIR || repairs >= MAX_REPAIRS {
                    None
                } else {
                    repairs += 1;
                    let (repaired, used) = repair(&ctx, ws, &mut x, &found, scene);
                    iterations += used;
                    repaired
                };
                // The start's own answer is kept while it is the least colliding.
                if colliding.as_ref().is_none_or(|(_, d)| depth < *d) {
                    colliding = Some((found, depth));
                }
                repaired
            }
        } else {
            Some(found)
        };
        let accepted = match accepted {
            Some(c) if objective => {
                let value = objective_value(&ctx, ws, &c);
                // A later start's answer nearer a limit than the first verified
                // one is not taken (the smallest margin never drops).
                // The first is always taken: its refinement kept its margin.
                let floor = margin_floor.unwrap_or(0.0);
                let kept = optima == 0
                    || floor <= 0.0
                    || criteria(hand, problem, &c.wrist, &c.verification).min_joint_margin
                        >= floor - MARGIN_SLACK;
                if kept && optimum.as_ref().is_none_or(|(_, v)| value < *v) {
                    optimum = Some((c, value));
                }
                optima += 1;
                (optima >= options.objective_starts)
                    .then(|| optimum.take().map(|(c, _)| c))
                    .flatten()
            }
            other => other,
        };
        let out_of_time = options
            .time_budget
            .is_some_and(|budget| started.elapsed() >= budget);
        // With avoidance, once every repair is spent on colliding answers (or
        // enough starts collided), the least colliding is returned.
        let repaired_out = avoid.is_some()
            && colliding.is_some()
            && (repairs >= MAX_REPAIRS || colliding_starts >= MAX_COLLIDING_STARTS);
        let last = out_of_time || start == options.max_restarts || repaired_out;
        // On the last start: the best refined answer so far, else a verified
        // answer that collides; either beats one that does not verify.
        let verified = accepted.or_else(|| {
            last.then(|| optimum.take().or_else(|| colliding.take()))
                .flatten()
                .map(|(c, _)| c)
        });
        if let Some(c) = verified {
            return Ok(finish(
                hand,
                problem,
                c,
                Termination::Verified,
                iterations,
                start,
            ));
        }
        if last {
            let termination = if out_of_time {
                Termination::TimeBudget
            } else {
                Termination::RestartsExhausted
            };
            if let Some(b) = best.take() {
                return Ok(finish(hand, problem, b, termination, iterations, start));
            }
        }
    }
    Err(Error::InvalidOption {
        option: "max_restarts",
        message: "no start was run".into(),
    })
}

/// The secondary objective `½ Σ r²` of a verified candidate, for choosing among
/// the refined answers of several starts.
fn objective_value(ctx: &Context<'_>, ws: &mut LmWorkspace, c: &Candidate) -> f64 {
    let x = State {
        wrist: c.wrist,
        q: c.verification.dofs.clone(),
        slides: c
            .verification
            .contacts
            .iter()
            .map(|r| r.slide.unwrap_or(0.0))
            .collect(),
    };
    ws.evaluator.objective_value(
        ctx.hand,
        ctx.problem,
        ctx.layout,
        &x,
        ctx.options.objective,
        &mut ws.candidate,
    )
}

fn finish(
    hand: &Hand,
    problem: &GraspProblem,
    c: Candidate,
    termination: Termination,
    iterations: usize,
    restarts: usize,
) -> Solution {
    let feasible = c.verification.feasible();
    // The solver's verifications keep room for reuse (`Verification::for_problem`);
    // an answer keeps only what it holds.
    let mut verification = c.verification;
    verification.shrink_to_fit();
    let criteria = criteria(hand, problem, &c.wrist, &verification);
    // Sized once (the filtered iterator's length is not known up front).
    let mut joints = Vec::with_capacity(hand.joints.len());
    joints.extend(
        hand.movable_joints()
            .map(|j| hand.joint_value(j, &verification.dofs)),
    );
    // A colliding answer's report from the solver's ranking (first evidence,
    // `find_collisions`) is made anew when the scene asks for the deepest.
    let scene = problem.collision.as_deref();
    let deepest = scene.is_some_and(|s| s.settings().depth == CollisionDepth::Deepest);
    let collisions = match c.collisions {
        Some(report) if report.collision_free() || !deepest => Some(report),
        _ => scene.and_then(|scene| {
            check_collisions(hand, scene, &c.wrist, &verification.dofs, &problem.contacts).ok()
        }),
    };
    Solution {
        feasible,
        // The termination follows the answer returned, never the other way round.
        termination: match (feasible, termination) {
            (true, _) => Termination::Verified,
            (false, Termination::Verified) => Termination::RestartsExhausted,
            (false, t) => t,
        },
        wrist: c.wrist,
        joints,
        dofs: verification.dofs,
        contacts: verification.contacts,
        limit_violations: verification.limit_violations,
        wrist_box_violation: verification.wrist_box_violation,
        approach_violation: verification.approach_violation,
        iterations,
        restarts,
        penalty: c.penalty,
        unreachable: None,
        criteria,
        collisions,
    }
}

/// The deepest collision (m) of a candidate by [`find_collisions`] (each
/// shape's depth at its first evidence), 0 when collision-free; the candidate
/// keeps the report.
fn collision_depth(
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
fn repair(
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
struct RepairTest {
    /// The link tested first.
    first: usize,
    /// The accepted configuration: its verification, wrist and (empty) report.
    accepted: Option<(Verification, Isometry3<f64>, CollisionReport)>,
    /// Every verification of the repair is made into this one; an accepted
    /// one is moved out.
    scratch: Verification,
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
    fn accepts(&mut self, ctx: &Context<'_>, scene: &CollisionScene, s: &State) -> bool {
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
    fn pushed_off_contacts(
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
fn first_hit(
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

/// How a start's joints are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum StartKind {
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
    /// open hand and mid range swap. A curled mid-range hand often ends
    /// deep in the object or in itself: with avoidance on, on 32 thumb-index
    /// pinches per YCB object (`benchmarks/collisions.py`), the open hand
    /// first kept the collision-free counts (marker 31, mug 20, sponge 27)
    /// and cut the median time from 0.6 to 0.4 ms (marker) and from 1.6 to
    /// 1.0 ms (sponge), mug 23 to 22 ms; on 64 other pinches per object the
    /// counts were again equal, the medians 0.4 to 0.3 ms (marker), 1.1 ms
    /// both (sponge) and 57 to 59 ms (mug); measured with the earlier LM
    /// defaults, `lambda_initial` 1e-3 and `sharpness_initial` 20.
    fn of(start: usize, open_first: bool) -> Self {
        match (start, open_first) {
            (0, false) | (1, true) => Self::Given,
            (0, true) | (1, false) => Self::OpenHand,
            _ => Self::Random,
        }
    }
}

/// The state of a start of `kind`; the wrist fixed, given (for
/// [`StartKind::Given`]), or rigidly fitted to the contacts.
fn start_state(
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
fn hopeless(ctx: &Context<'_>, x: &State, scratch: &mut Verification) -> bool {
    let limit = ctx.options.abandon_error * ctx.options.position_tolerance;
    verify_into(scratch, ctx.hand, ctx.problem, &x.wrist, &x.q, ctx.options);
    scratch.contacts.iter().any(|c| c.position_error > limit)
}

/// Penalty continuation from `x`; returns the best verification of this start.
fn run_start(ctx: &Context<'_>, ws: &mut LmWorkspace, x: &mut State) -> (Candidate, usize) {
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

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::collision::test_shapes::thumb_index_pinch_with_box;
    use crate::problem::GraspType;

    /// A generated thumb-index pinch with one box obstacle of half size `half`
    /// at the contacts' midpoint moved by `offset` (m), avoidance on; and the
    /// configuration it was read off.
    fn pinch_with_box(hand: &Hand, half: f64, offset: Vector3<f64>) -> (GraspProblem, State) {
        let (problem, g) = thumb_index_pinch_with_box(hand, 3, half, |g| {
            (Vector3::from(g.points[0]) + Vector3::from(g.points[1])) / 2.0 + offset
        });
        let state = State {
            wrist: g.wrist,
            q: g.dofs,
            slides: vec![0.0; 2],
        };
        (problem, state)
    }

    /// A start's penalty continuation allocates its verification's room once
    /// and nothing inside the LM loop, however many iterations and
    /// verifications it takes (generated DLR Hand II problems, pinch and
    /// precision, mid-range and random starts).
    #[test]
    fn a_start_allocates_nothing_inside_the_lm_loop() {
        use crate::test_alloc::allocations;
        let hand = Hand::dlr_hand2();
        let options = SolveOptions::default();
        let names = ["thumb", "index", "middle", "ring"];
        let fingers = hand.finger_indices(&names);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (mut long, mut verified, mut starts) = (0, 0, 0);
        for grasp in [GraspType::Pinch, GraspType::Precision] {
            for _ in 0..15 {
                let g = crate::generate::reachable(&hand, &fingers, &[grasp; 4], &mut rng)
                    .expect("a grasp");
                let problem = GraspProblem::new(&hand, &g.points, &g.normals, &names, &[grasp; 4])
                    .expect("problem");
                let layout = Layout::new(&hand, &problem);
                let ctx = Context::untimed(&hand, &problem, &options, &layout);
                // One workspace for the problem's starts, as in a solve; the
                // first start sizes its buffers that grow on first use.
                let mut ws = None;
                for (i, kind) in [StartKind::Random, StartKind::Given, StartKind::Random]
                    .into_iter()
                    .enumerate()
                {
                    let mut x = start_state(
                        &hand,
                        &problem,
                        &Initial::default(),
                        kind,
                        &layout,
                        &mut rng,
                    );
                    let ws = ws.get_or_insert_with(|| LmWorkspace::renew(None, &hand, &layout, &x));
                    let before = allocations();
                    let (found, used) = run_start(&ctx, ws, &mut x);
                    let made = allocations() - before;
                    if i == 0 {
                        continue;
                    }
                    // The scratch verification's three vectors.
                    assert!(
                        made <= 3,
                        "{made} allocations in a start of {used} iterations"
                    );
                    starts += 1;
                    long += usize::from(used >= 15);
                    verified += usize::from(found.verification.feasible());
                }
            }
        }
        assert!(
            long >= 5 && verified >= starts / 2,
            "{long} long, {verified} verified of {starts}"
        );
    }

    /// An answer keeps no spare room from the solver's reused verifications
    /// (datasets hold answers by the million): its vectors are as long as
    /// their capacity, and no limit violation allocates nothing.
    #[test]
    fn an_answer_holds_no_spare_capacity() {
        let hand = Hand::dlr_hand2();
        let names = ["thumb", "index", "middle"];
        let fingers = hand.finger_indices(&names);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for grasp in [GraspType::Pinch, GraspType::Precision] {
            let g = crate::generate::reachable(&hand, &fingers, &[grasp; 3], &mut rng)
                .expect("a grasp");
            let problem = GraspProblem::new(&hand, &g.points, &g.normals, &names, &[grasp; 3])
                .expect("problem");
            let sol = solve(
                &hand,
                &problem,
                &SolveOptions::default(),
                &Initial::default(),
                1,
            )
            .expect("solve");
            assert!(sol.feasible);
            assert!(sol.limit_violations.is_empty());
            assert_eq!(sol.limit_violations.capacity(), 0);
            assert_eq!(sol.contacts.capacity(), sol.contacts.len());
            assert_eq!(sol.dofs.capacity(), sol.dofs.len());
            // The public verification of a configuration is as tight.
            let options = SolveOptions::default();
            let v = verify(&hand, &problem, &sol.wrist, &sol.dofs, &options);
            assert_eq!(v.limit_violations.capacity(), v.limit_violations.len());
            assert_eq!(v.contacts.capacity(), v.contacts.len());
            assert_eq!(v.dofs.capacity(), v.dofs.len());
        }
    }

    #[test]
    fn a_repair_goes_on_stiffer_only_when_pushed_off_its_contacts_collision_free() {
        let hand = Hand::dlr_hand2();
        let options = SolveOptions::default();
        // The wrist 5 mm off: the contacts no longer verify.
        let shift = |x: &State| State {
            wrist: Isometry3::translation(0.005, 0.0, 0.0) * x.wrist,
            ..x.clone()
        };
        for (half, offset, collides) in [
            (0.01, Vector3::new(5.0, 0.0, 0.0), false), // far away
            (0.15, Vector3::zeros(), true),             // around the hand
        ] {
            let (problem, on) = pinch_with_box(&hand, half, offset);
            let layout = Layout::new(&hand, &problem);
            let ctx = Context::untimed(&hand, &problem, &options, &layout);
            let scene = problem.collision.as_deref().unwrap();
            let mut test = RepairTest {
                first: 0,
                accepted: None,
                scratch: Verification::default(),
            };
            // On the contacts: no second stage, whether or not it collides.
            assert!(!test.pushed_off_contacts(&ctx, scene, &on));
            assert_eq!(test.accepts(&ctx, scene, &on), !collides);
            assert_eq!(test.accepted.is_some(), !collides);
            // Off them: a second stage exactly when nothing collides.
            let off = shift(&on);
            assert_eq!(test.pushed_off_contacts(&ctx, scene, &off), !collides);
            let mut fresh = RepairTest {
                first: 0,
                accepted: None,
                scratch: Verification::default(),
            };
            assert!(!fresh.accepts(&ctx, scene, &off));
            assert!(fresh.accepted.is_none());
        }
    }
}
