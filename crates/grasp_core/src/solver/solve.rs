//! The solve: penalty continuation (`pᵉ, pᵇ → ∞`, paper section 3.3) around
//! Levenberg-Marquardt, stopping as soon as a configuration verifies; a first
//! stage whose cost levels off hands over to the next
//! ([`STALL_DECREASE`](crate::solver::starts::STALL_DECREASE)).
//! The starts: the caller's (or the mid-range hand rigidly fitted to the
//! contacts), then an open hand fitted the same way, then seeded random ones
//! (with collision avoidance and no start from the caller, the open hand goes
//! first: it collides less, see [`StartKind::of`]; with two contacts each
//! start of the solver's own wrist is turned about the contact line away
//! from the obstacles, see [`crate::solver::turn_away`]).
//! With a secondary objective each verified start is refined
//! ([`crate::solver::refine`]) and `objective_starts` of them are compared;
//! with collision avoidance the answer the collision screen accepts (below) is
//! the one refined, and every step of its refinement stays collision-free. With
//! collision avoidance a verified start that collides is repaired at once
//! with the avoidance rows on (`terms/avoidance.rs`), their weight scaled down
//! when many probes are in reach (`REPAIR_PROBES` in `repair.rs`); a start deeper than
//! [`DEEPEST_REPAIR`] is never repaired (nor checked exactly when the
//! distance grid alone proves it so, and it is no less deep than the least
//! colliding answer so far); a repair ends early once its cost levels off (as
//! a first stage does), and one that ends collision-free but off its contacts
//! goes on with the contact weight and bound sharpness raised
//! (`STIFF_REPAIR_ITERATIONS` in `repair.rs`);
//! after [`MAX_REPAIRS`] repairs, or [`MAX_COLLIDING_STARTS`] colliding
//! starts, the least colliding answer is returned.

use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::collision::{check_collisions, proven_object_depth, CollisionDepth, CollisionScene};
use crate::error::{Error, Result};
use crate::model::hand::Hand;
use crate::options::SolveOptions;
use crate::problem::grasp_problem::GraspProblem;
use crate::problem::initial::Initial;
use crate::problem::reach::{certify_unreachable, Unreachability};
use crate::report::criteria::criteria;
use crate::report::solution::{Solution, Termination};
use crate::report::verify::verify;
use crate::solver::candidate::Candidate;
use crate::solver::context::Context;
use crate::solver::layout::{Layout, State};
use crate::solver::lm::LmWorkspace;
use crate::solver::pool::Pooled;
use crate::solver::refine::refine;
use crate::solver::repair::{collision_depth, repair};
use crate::solver::starts::{run_start, start_state, StartKind};
use crate::solver::turn_away::turn_away;

// The figures behind the values of these constants are in docs/tuning.md.

/// Rounding allowed when a later start's smallest margin is compared with the
/// first refined answer's (normalised).
const MARGIN_SLACK: f64 = 1e-12;
/// Seed of the further starts of an objective solve (see [`solve()`]).
const EXPLORE_SEED: u64 = 0x0b5e_55ed;
/// `ChaCha` stream of the restarts (see [`solve()`]).
const RESTART_STREAM: u64 = 0x5245_5354_4152_5453;

/// Repairs per solve; once spent, the solve returns the least colliding
/// verified answer (a repair costs tens of evaluations with avoidance rows:
/// this bounds the cost of problems that have no collision-free answer).
const MAX_REPAIRS: usize = 10;
/// A colliding start deeper than this (m) is not repaired, since such repairs
/// rarely succeed and take most of the repairs' iterations; one no deeper is
/// repaired at once.
const DEEPEST_REPAIR: f64 = 12e-3;
/// Verified but colliding starts per solve; once reached, the least colliding
/// answer is returned, so that a solve whose starts all come out deeper than
/// [`DEEPEST_REPAIR`] does not spend every restart.
const MAX_COLLIDING_STARTS: usize = 32;

/// Largest number of unknowns (wrist, DOF, slides) of one solve: its dense
/// buffers take about `3 · 8 · n²` bytes (100 MB at the limit).
pub const MAX_VARIABLES: usize = 2048;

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
    check_initial(hand, initial)?;
    let started = Instant::now();
    // The layout, and the LM buffers of an earlier solve of this structure on
    // this thread (both go back to the thread's pool at the end).
    let mut pooled = Pooled::take(hand, problem);
    let (layout, workspace, spare) = pooled.parts();
    check_size(layout)?;
    let ctx = Context {
        deadline: options.time_budget.map(|b| started + b),
        hand,
        problem,
        options,
        layout,
    };
    let mut rng = restart_rng(seed);
    let certificate = if options.precheck_reach {
        certify_unreachable(hand, problem, options.position_tolerance)
    } else {
        None
    };
    if let Some(certificate) = certificate {
        return Ok(unreachable_answer(&ctx, initial, certificate, &mut rng));
    }
    let mut search = Search::new(&ctx, initial, started, rng);
    for start in 0..=options.max_restarts {
        let mut x = search.next_start(start);
        let ws =
            workspace.get_or_insert_with(|| LmWorkspace::renew(spare.take(), hand, layout, &x));
        if let Some(answer) = search.run(start, ws, &mut x) {
            return Ok(answer);
        }
    }
    Err(Error::InvalidOption {
        option: "max_restarts",
        message: "no start was run".into(),
    })
}

/// The caller's start: DOF values as many as the hand's, a finite wrist pose.
fn check_initial(hand: &Hand, initial: &Initial) -> Result<()> {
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
    Ok(())
}

/// The solve's unknowns within [`MAX_VARIABLES`].
fn check_size(layout: &Layout) -> Result<()> {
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
    Ok(())
}

/// The restarts' random stream for `seed`.
fn restart_rng(seed: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // A stream of its own: `generate` draws its problems from stream 0 of the
    // same seeds, and a restart drawing the very configuration a problem was
    // read off would make a solve look better than it is.
    rng.set_stream(RESTART_STREAM);
    rng
}

/// The answer to a problem certified unreachable: the start configuration
/// and the certificate (no iteration can help).
fn unreachable_answer(
    ctx: &Context<'_>,
    initial: &Initial,
    certificate: Unreachability,
    rng: &mut ChaCha8Rng,
) -> Solution {
    let (hand, problem, options) = (ctx.hand, ctx.problem, ctx.options);
    let x = start_state(hand, problem, initial, StartKind::Given, ctx.layout, rng);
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
    sol
}

/// The multi-start search of one solve: what it draws its starts from, the
/// best answers so far of each kind, and the counters that end it.
struct Search<'a> {
    ctx: &'a Context<'a>,
    initial: &'a Initial,
    started: Instant,
    /// The restarts' stream ([`restart_rng`] of the caller's seed).
    rng: ChaCha8Rng,
    /// Once an objective solve has its first refined answer, its further
    /// starts (`objective_starts`) come from this stream, which depends on
    /// neither `seed` nor `initial`: every call compares its own optimum with
    /// the same others, so calls from different seeds or starts agree whenever
    /// one of those is the best. The first of them is the solver's own
    /// heuristic (start 0 without the caller's guess) when the caller gave one.
    explore: ChaCha8Rng,
    /// The scene, when collisions are avoided.
    avoid: Option<&'a CollisionScene>,
    /// The least violating answer that does not verify.
    best: Option<Candidate>,
    /// The least colliding verified answer (avoidance on) with its depth (m):
    /// kept while restarts look for better.
    colliding: Option<(Candidate, f64)>,
    /// Repairs made (at most [`MAX_REPAIRS`]).
    repairs: usize,
    /// Verified starts that collided (avoidance on).
    colliding_starts: usize,
    /// LM iterations of every start, refinement and repair so far.
    iterations: usize,
    /// With an objective: the best refined answer with its objective value.
    optimum: Option<(Candidate, f64)>,
    /// With an objective: the refined answers so far.
    optima: usize,
    /// The solver's own heuristic start was drawn from `explore`.
    tried_heuristic: bool,
    /// With the joint-margin objective: the smallest margin of the first
    /// answer refined (verified, and with avoidance collision-free).
    margin_floor: Option<f64>,
}

impl<'a> Search<'a> {
    fn new(ctx: &'a Context<'a>, initial: &'a Initial, started: Instant, rng: ChaCha8Rng) -> Self {
        let problem = ctx.problem;
        let mut explore = ChaCha8Rng::seed_from_u64(EXPLORE_SEED);
        explore.set_stream(RESTART_STREAM);
        Self {
            ctx,
            initial,
            started,
            rng,
            explore,
            avoid: problem
                .collision
                .as_deref()
                .filter(|scene| scene.settings().avoid),
            best: None,
            colliding: None,
            repairs: 0,
            colliding_starts: 0,
            iterations: 0,
            optimum: None,
            optima: 0,
            tried_heuristic: false,
            margin_floor: None,
        }
    }

    /// A secondary objective is set: verified starts are refined and compared.
    fn objective(&self) -> bool {
        !self.ctx.options.objective.is_none()
    }

    /// The caller gave DOF values or a wrist pose.
    fn given(&self) -> bool {
        self.initial.dofs.is_some() || self.initial.wrist.is_some()
    }

    /// No fixed wrist, wrist box or approach cone: the solver places the wrist.
    fn free_wrist(&self) -> bool {
        let problem = self.ctx.problem;
        problem.fixed_wrist.is_none() && problem.wrist_box.is_none() && problem.approach.is_none()
    }

    /// The state start `start` begins from.
    fn next_start(&mut self, start: usize) -> State {
        let ctx = self.ctx;
        let (hand, problem, layout) = (ctx.hand, ctx.problem, ctx.layout);
        // The start, and whether its wrist is the caller's.
        let (mut x, callers_wrist) = if self.objective() && self.optima > 0 {
            let heuristic = self.given() && self.optima == 1 && !self.tried_heuristic;
            self.tried_heuristic |= heuristic;
            let kind = if heuristic {
                StartKind::Given
            } else {
                StartKind::Random
            };
            let none = Initial::default();
            let x = start_state(hand, problem, &none, kind, layout, &mut self.explore);
            (x, false)
        } else {
            let kind = StartKind::of(start, self.avoid.is_some() && !self.given());
            let x = start_state(hand, problem, self.initial, kind, layout, &mut self.rng);
            (x, kind == StartKind::Given && self.initial.wrist.is_some())
        };
        // An avoiding start of the solver's own wrist turns away from the
        // obstacles (`turn_away`); the caller's wrist, or one a wrist box or
        // approach cone constrains, is left as it is.
        if let (Some(scene), true) = (self.avoid, !callers_wrist && self.free_wrist()) {
            x.wrist = turn_away(hand, problem, scene, &x.q, &x.wrist);
        }
        x
    }

    /// Runs start `start` from `x`: the solve's answer when the search ends
    /// with it.
    fn run(&mut self, start: usize, ws: &mut LmWorkspace, x: &mut State) -> Option<Solution> {
        let (found, used) = run_start(self.ctx, ws, x);
        self.iterations += used;
        let verified = found.verification.feasible();
        let accepted = if !verified {
            if self
                .best
                .as_ref()
                .is_none_or(|b| found.violation < b.violation)
            {
                self.best = Some(found);
            }
            None
        } else if let Some(scene) = self.avoid {
            self.screen_collisions(ws, x, found, scene)
        } else {
            Some(found)
        };
        // With an objective the accepted answer is refined: with avoidance it
        // is the collision-free answer the screen accepted, and it stays so.
        let accepted = match accepted {
            Some(c) if self.objective() => {
                let c = self.refined(ws, x, c, self.avoid);
                self.choose_optimum(ws, c)
            }
            other => other,
        };
        self.finish_start(start, accepted)
    }

    /// A verified answer refined for the objective (itself when the
    /// refinement finds no better); with `free_in`, `found` is collision-free
    /// in that scene and so is every point the refinement accepts.
    fn refined(
        &mut self,
        ws: &mut LmWorkspace,
        x: &mut State,
        found: Candidate,
        free_in: Option<&CollisionScene>,
    ) -> Candidate {
        let ctx = self.ctx;
        if self.margin_floor.is_none() && ctx.options.objective.joint_margin > 0.0 {
            // The first answer refined is what the plain solve returns.
            let m = criteria(ctx.hand, ctx.problem, &found.wrist, &found.verification);
            self.margin_floor = Some(m.min_joint_margin);
        }
        // Each refinement keeps its own start's smallest margin: the later
        // starts' refinements then do not depend on the caller's start.
        let (refined, used) = refine(ctx, ws, x, &found, free_in);
        self.iterations += used;
        refined.unwrap_or(found)
    }

    /// A verified answer with collisions avoided: itself when it is
    /// collision-free, else its repair when one is made and succeeds (the
    /// answer is kept while it is the least colliding).
    fn screen_collisions(
        &mut self,
        ws: &mut LmWorkspace,
        x: &mut State,
        mut found: Candidate,
        scene: &CollisionScene,
    ) -> Option<Candidate> {
        let ctx = self.ctx;
        // Once an answer collides, a start the distance grid alone proves
        // deeper than any repair takes, and no less deep than the least
        // colliding answer so far, can be neither repaired nor returned:
        // its exact check is skipped (the grid's depth is at most the
        // check's, see `proven_object_depth`).
        let proven = self.colliding.as_ref().and_then(|(_, least)| {
            let p = proven_object_depth(
                ctx.hand,
                scene,
                &found.wrist,
                &found.verification.dofs,
                &ctx.problem.contacts,
            )
            .ok()?;
            (p > DEEPEST_REPAIR && p >= *least).then_some(p)
        });
        let depth = match proven {
            Some(p) => p,
            None => collision_depth(ctx.hand, ctx.problem, scene, &mut found),
        };
        if depth <= 0.0 {
            return Some(found);
        }
        self.colliding_starts += 1;
        let repaired = if depth > DEEPEST_REPAIR || self.repairs >= MAX_REPAIRS {
            None
        } else {
            self.repairs += 1;
            let (repaired, used) = repair(ctx, ws, x, &found, scene);
            self.iterations += used;
            repaired
        };
        // The start's own answer is kept while it is the least colliding.
        if self.colliding.as_ref().is_none_or(|(_, d)| depth < *d) {
            self.colliding = Some((found, depth));
        }
        repaired
    }

    /// Compares an accepted answer of an objective solve with the optimum so
    /// far: the optimum once `objective_starts` answers are in.
    fn choose_optimum(&mut self, ws: &mut LmWorkspace, c: Candidate) -> Option<Candidate> {
        let ctx = self.ctx;
        let value = objective_value(ctx, ws, &c);
        // A later start's answer nearer a limit than the first refined
        // one is not taken (the smallest margin never drops).
        // The first is always taken: its refinement kept its margin.
        let floor = self.margin_floor.unwrap_or(0.0);
        let kept = self.optima == 0
            || floor <= 0.0
            || criteria(ctx.hand, ctx.problem, &c.wrist, &c.verification).min_joint_margin
                >= floor - MARGIN_SLACK;
        if kept && self.optimum.as_ref().is_none_or(|(_, v)| value < *v) {
            self.optimum = Some((c, value));
        }
        self.optima += 1;
        if self.optima >= ctx.options.objective_starts {
            self.optimum.take().map(|(c, _)| c)
        } else {
            None
        }
    }

    /// The solve's answer when the search ends with start `start`: the
    /// accepted answer; on the last start, else the best refined answer, else
    /// a verified answer that collides, else the least violating one.
    fn finish_start(&mut self, start: usize, accepted: Option<Candidate>) -> Option<Solution> {
        let (hand, problem, options) = (self.ctx.hand, self.ctx.problem, self.ctx.options);
        let out_of_time = options
            .time_budget
            .is_some_and(|budget| self.started.elapsed() >= budget);
        // With avoidance, once every repair is spent on colliding answers (or
        // enough starts collided), the least colliding is returned.
        let repaired_out = self.avoid.is_some()
            && self.colliding.is_some()
            && (self.repairs >= MAX_REPAIRS || self.colliding_starts >= MAX_COLLIDING_STARTS);
        let last = out_of_time || start == options.max_restarts || repaired_out;
        // A verified answer beats one that does not verify.
        let verified = accepted.or_else(|| {
            last.then(|| self.optimum.take().or_else(|| self.colliding.take()))
                .flatten()
                .map(|(c, _)| c)
        });
        if let Some(c) = verified {
            let termination = Termination::Verified;
            return Some(finish(
                hand,
                problem,
                c,
                termination,
                self.iterations,
                start,
            ));
        }
        if !last {
            return None;
        }
        let termination = if out_of_time {
            Termination::TimeBudget
        } else {
            Termination::RestartsExhausted
        };
        let best = self.best.take()?;
        Some(finish(
            hand,
            problem,
            best,
            termination,
            self.iterations,
            start,
        ))
    }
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

#[cfg(test)]
mod tests {
    use nalgebra::{Isometry3, Vector3};

    use super::*;
    use crate::collision::test_shapes::thumb_index_pinch_with_box;
    use crate::model::contact::GraspType;
    use crate::report::verify::Verification;
    use crate::solver::layout::Layout;
    use crate::solver::repair::RepairTest;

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
                let g = crate::problem::generate::reachable(&hand, &fingers, &[grasp; 4], &mut rng)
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
            let g = crate::problem::generate::reachable(&hand, &fingers, &[grasp; 3], &mut rng)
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
