//! Levenberg-Marquardt on the penalty objective of one continuation stage.
//!
//! Each iteration solves `(JᵀJ + λ D) δ = −Jᵀr` with Marquardt's scaling
//! `D = diag(JᵀJ)` (floored), by an in-place Cholesky factorisation of a
//! preallocated buffer, and updates `λ` by the gain ratio
//! `ρ = (F(x) − F(x ⊞ δ)) / (½ δᵀ(λ D δ − Jᵀr))` (Nielsen's rule). A trial
//! point's normal equations are accumulated only once its step is accepted.
//! No memory is allocated inside the loop.

use crate::model::hand::Hand;
use crate::solver::context::Context;
use crate::solver::evaluator::Evaluator;
use crate::solver::layout::{Layout, State};
use crate::solver::normal_equations::{NormalEquations, Weights};

/// Floor of the damping diagonal, so that unused unknowns stay put.
const DIAGONAL_FLOOR: f64 = 1e-9;
/// Damping past which a stage counts as stalled.
const LAMBDA_MAX: f64 = 1e12;
/// Relative cost decrease below which a stage has converged.
const RELATIVE_DECREASE: f64 = 1e-10;

/// How a stage ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum StageEnd {
    /// The caller's check accepted the current point.
    Accepted,
    /// Converged, stalled or out of iterations: go to the next stage.
    Done,
}

/// Buffers of one LM run, reused across stages and starts.
#[derive(Debug)]
pub(crate) struct LmWorkspace {
    pub(crate) current: NormalEquations,
    pub(crate) candidate: NormalEquations,
    /// The envelope Cholesky factor (`n × n`); empty when the layout is an
    /// arrowhead (solved by `schur` instead).
    pub(crate) factor: Vec<f64>,
    pub(crate) step: Vec<f64>,
    /// Scratch of the block elimination (`schur`); empty when the layout is
    /// not an arrowhead.
    pub(crate) ys: Vec<f64>,
    pub(crate) trial: State,
    pub(crate) evaluator: Evaluator,
}

impl LmWorkspace {
    pub(crate) fn new(hand: &Hand, layout: &Layout, state: &State) -> Self {
        let n = layout.n_vars;
        let (factor, ys) = match &layout.blocks {
            Some(blocks) => (Vec::new(), vec![0.0; blocks.scratch_len()]),
            None => (vec![0.0; n * n], Vec::new()),
        };
        Self {
            current: NormalEquations::new(n),
            candidate: NormalEquations::new(n),
            factor,
            step: vec![0.0; n],
            ys,
            trial: state.clone(),
            evaluator: Evaluator::new(hand),
        }
    }

    /// [`LmWorkspace::new`], in the buffers of `spare` when given: a workspace
    /// made by `new` for the same hand and an identical layout (see
    /// [`crate::solver::pool`]), reset to the very values `new` would give.
    pub(crate) fn renew(
        spare: Option<Box<Self>>,
        hand: &Hand,
        layout: &Layout,
        state: &State,
    ) -> Box<Self> {
        let Some(mut ws) = spare else {
            return Box::new(Self::new(hand, layout, state));
        };
        ws.current.reset();
        ws.candidate.reset();
        ws.factor.fill(0.0);
        ws.step.fill(0.0);
        ws.ys.fill(0.0);
        ws.trial.copy_from(state);
        ws.evaluator.reset();
        ws
    }
}

/// How long a stage may run.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Budget {
    /// At most this many iterations.
    pub(crate) iterations: usize,
    /// An early end once the cost levels off: `.1` accepted steps in a row,
    /// each lowering the cost by at most `.0` of its value before the step.
    pub(crate) stall: Option<(f64, usize)>,
}

#[cfg(test)]
impl Budget {
    /// At most `iterations`, no early end but convergence.
    pub(crate) fn iterations(iterations: usize) -> Self {
        Self {
            iterations,
            stall: None,
        }
    }
}

/// Runs one stage from `x` (whose normal equations are in `ws.current`),
/// within `budget`. `accept` is called after every accepted step that looks
/// near feasible; returning true ends the stage.
/// Returns how it ended and the iterations used.
///
/// After [`StageEnd::Accepted`], `ws.current` has the cost of the accepted
/// `x` but not its normal equations (they would only be thrown away: every
/// caller evaluates afresh before it solves again); after [`StageEnd::Done`]
/// it has both.
pub(crate) fn run_stage(
    ctx: &Context<'_>,
    ws: &mut LmWorkspace,
    x: &mut State,
    weights: Weights,
    lambda: &mut f64,
    budget: Budget,
    accept: &mut dyn FnMut(&State) -> bool,
) -> (StageEnd, usize) {
    let n = ctx.layout.n_vars;
    let max_iters = budget.iterations;
    let mut nu = 2.0;
    // Accepted steps in a row that lowered the cost by at most the stall fraction.
    let mut level = 0;
    for iter in 1..=max_iters {
        if ctx.deadline.is_some_and(|d| std::time::Instant::now() >= d) {
            return (StageEnd::Done, iter - 1);
        }
        let solved = solve_normal_equations(ctx, ws, *lambda);
        if !solved {
            *lambda *= nu;
            nu *= 2.0;
            if *lambda > LAMBDA_MAX {
                return (StageEnd::Done, iter);
            }
            continue;
        }
        x.retract(&ws.step, ctx.layout, &mut ws.trial);
        // A rejected step needs only the cost: the normal equations follow on acceptance.
        let deferred = ws
            .evaluator
            .evaluate_cost(ctx, &ws.trial, weights, &mut ws.candidate);
        let predicted = predicted_decrease(&ws.current, &ws.step, *lambda, n);
        let actual = ws.current.cost - ws.candidate.cost;
        let rho = if predicted > 0.0 {
            actual / predicted
        } else {
            -1.0
        };
        if ws.candidate.cost.is_finite() && rho > 1e-4 {
            // The check first: a point it accepts ends the stage, and then its
            // normal equations are never read (see the doc above).
            let accepted = ws.candidate.near_feasible && accept(&ws.trial);
            if deferred && !accepted {
                ws.evaluator
                    .complete(ctx, &ws.trial, weights, &mut ws.candidate);
            }
            std::mem::swap(x, &mut ws.trial);
            std::mem::swap(&mut ws.current, &mut ws.candidate);
            *lambda *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
            *lambda = lambda.max(1e-12);
            nu = 2.0;
            if accepted {
                return (StageEnd::Accepted, iter);
            }
            if actual <= RELATIVE_DECREASE * ws.current.cost.max(f64::MIN_POSITIVE) {
                return (StageEnd::Done, iter);
            }
            if let Some((fraction, steps)) = budget.stall {
                // `ws.candidate` now holds the cost before the step.
                level = if actual <= fraction * ws.candidate.cost {
                    level + 1
                } else {
                    0
                };
                if level >= steps {
                    return (StageEnd::Done, iter);
                }
            }
        } else {
            *lambda *= nu;
            nu *= 2.0;
            if *lambda > LAMBDA_MAX {
                return (StageEnd::Done, iter);
            }
        }
    }
    (StageEnd::Done, max_iters)
}

/// The damped step into `ws.step`: by block elimination when the layout is an
/// arrowhead, else by the envelope Cholesky. False when not positive definite.
pub(crate) fn solve_normal_equations(ctx: &Context<'_>, ws: &mut LmWorkspace, lambda: f64) -> bool {
    match &ctx.layout.blocks {
        Some(blocks) => crate::solver::schur::arrowhead_solve(
            &ws.current,
            blocks,
            lambda,
            DIAGONAL_FLOOR,
            &mut ws.ys,
            &mut ws.step,
        ),
        None => damped_solve(
            &ws.current,
            &ctx.layout.first,
            lambda,
            &mut ws.factor,
            &mut ws.step,
        ),
    }
}

/// `½ δᵀ(λ D δ − Jᵀr)`: the decrease the damped linear model predicts.
fn predicted_decrease(eq: &NormalEquations, step: &[f64], lambda: f64, n: usize) -> f64 {
    let s: f64 = step
        .iter()
        .zip(&eq.jtr)
        .enumerate()
        .map(|(i, (d, g))| d * (lambda * eq.jtj[i * n + i].max(DIAGONAL_FLOOR) * d - g))
        .sum();
    0.5 * s
}

/// Solves `(JᵀJ + λD) δ = −Jᵀr` by an envelope Cholesky factorisation in
/// `factor`: row `i` of the matrix and of its factor is zero left of
/// `first[i]` (see `Layout`), so only the envelope is computed. False when the
/// matrix is not positive definite.
pub(crate) fn damped_solve(
    eq: &NormalEquations,
    first: &[usize],
    lambda: f64,
    factor: &mut [f64],
    step: &mut [f64],
) -> bool {
    let n = first.len();
    for i in 0..n {
        let row = &mut factor[i * n..(i + 1) * n];
        row[first[i]..=i].copy_from_slice(&eq.jtj[i * n + first[i]..=i * n + i]);
        let d = eq.jtj[i * n + i];
        row[i] = d + lambda * d.max(DIAGONAL_FLOOR);
    }
    // L Lᵀ in the lower triangle (row-oriented; slices let the compiler drop bounds checks).
    for i in 0..n {
        let (above, rest) = factor.split_at_mut(i * n);
        let row_i = &mut rest[..n];
        let fi = first[i];
        for j in fi..i {
            let row_j = &above[j * n..=j * n + j];
            let k0 = fi.max(first[j]);
            let dot: f64 = row_i[k0..j]
                .iter()
                .zip(&row_j[k0..j])
                .map(|(a, b)| a * b)
                .sum();
            row_i[j] = (row_i[j] - dot) / row_j[j];
        }
        let d = row_i[i] - row_i[fi..i].iter().map(|a| a * a).sum::<f64>();
        if !crate::solver::schur::is_pivot(d) {
            return false;
        }
        row_i[i] = d.sqrt();
    }
    // Forward: L y = −Jᵀr.
    for i in 0..n {
        let fi = first[i];
        let row = &factor[i * n..=i * n + i];
        let dot: f64 = row[fi..i]
            .iter()
            .zip(&step[fi..i])
            .map(|(a, b)| a * b)
            .sum();
        step[i] = (-eq.jtr[i] - dot) / row[i];
    }
    // Backward: Lᵀ δ = y, column-oriented.
    for i in (0..n).rev() {
        step[i] /= factor[i * n + i];
        let yi = step[i];
        let fi = first[i];
        let row = &factor[i * n + fi..i * n + i];
        for (s, l) in step[fi..i].iter_mut().zip(row) {
            *s -= l * yi;
        }
    }
    step.iter().all(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::options::SolveOptions;
    use crate::problem::grasp_problem::GraspProblem;

    #[test]
    fn cholesky_solves_a_known_system() {
        // JᵀJ = [[4, 2], [2, 3]] (lower triangle), Jᵀr = [-2, -1]; λ = 0 → δ solves JᵀJ δ = [2, 1].
        let eq = NormalEquations {
            jtj: vec![4.0, 0.0, 2.0, 3.0],
            jtr: vec![-2.0, -1.0],
            cost: 0.0,
            near_feasible: false,
        };
        let mut f = vec![0.0; 4];
        let mut s = vec![0.0; 2];
        assert!(damped_solve(&eq, &[0, 0], 0.0, &mut f, &mut s));
        assert!((4.0 * s[0] + 2.0 * s[1] - 2.0).abs() < 1e-12);
        assert!((2.0 * s[0] + 3.0 * s[1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn cholesky_refuses_an_indefinite_matrix() {
        let eq = NormalEquations {
            jtj: vec![1.0, 0.0, 3.0, 1.0],
            jtr: vec![1.0, 1.0],
            cost: 0.0,
            near_feasible: false,
        };
        let mut f = vec![0.0; 4];
        let mut s = vec![0.0; 2];
        assert!(!damped_solve(&eq, &[0, 0], 0.0, &mut f, &mut s));
    }

    /// One stage on a DLR Hand II four-finger pinch from the mid-range hand,
    /// with the given budget: its end, iterations and final cost.
    fn stage_with(budget: Budget) -> (StageEnd, usize, f64) {
        use nalgebra::{Isometry3, Vector3};
        let hand = Hand::dlr_hand2();
        let q = hand.mid_configuration();
        let poses = hand.link_poses(&q).unwrap_or_else(|e| panic!("{e}"));
        let (mut points, mut normals) = (Vec::new(), Vec::new());
        for f in hand.fingers() {
            // Off the answer: every contact row starts non-zero.
            let tip = poses[f.link] * nalgebra::Point3::from(f.spec.segment_end);
            points.push((tip.coords + Vector3::new(0.01, -0.008, 0.006)).into());
            normals.push(Vector3::new(0.3, -0.2, 0.9).normalize().into());
        }
        let names = hand.finger_names();
        let grasp = vec![crate::GraspType::Pinch; names.len()];
        let problem = GraspProblem::new(&hand, &points, &normals, &names, &grasp)
            .unwrap_or_else(|e| panic!("{e}"));
        let options = SolveOptions::default();
        let layout = Layout::new(&hand, &problem);
        let slides = vec![0.01; names.len()];
        let mut x = State {
            wrist: Isometry3::identity(),
            q,
            slides,
        };
        let ctx = Context::untimed(&hand, &problem, &options, &layout);
        let mut ws = LmWorkspace::new(&hand, &layout, &x);
        let weights = Weights {
            equality: 1.0,
            sharpness: options.sharpness_initial,
            objective: crate::Objective::default(),
            collision: 0.0,
            variable_bounds: false,
        };
        ws.evaluator.evaluate(&ctx, &x, weights, &mut ws.current);
        let mut lambda = options.lambda_initial;
        let (end, used) = run_stage(
            &ctx,
            &mut ws,
            &mut x,
            weights,
            &mut lambda,
            budget,
            &mut |_| false,
        );
        (end, used, ws.current.cost)
    }

    #[test]
    fn a_stall_budget_ends_a_stage_once_its_cost_levels_off() {
        let full = stage_with(Budget::iterations(200));
        // An accepted step always lowers the cost: a zero fraction never stalls.
        let never = stage_with(Budget {
            iterations: 200,
            stall: Some((0.0, 1)),
        });
        assert_eq!(full, never);
        // Steps that each take off under half the cost end it much sooner.
        let (end, used, cost) = stage_with(Budget {
            iterations: 200,
            stall: Some((0.5, 2)),
        });
        assert_eq!(end, StageEnd::Done);
        assert!(used < full.1, "{used} iterations, {} without", full.1);
        assert!(
            cost >= full.2,
            "cost {cost} below the full stage's {}",
            full.2
        );
    }
}
