//! The squeeze of a grasp: finger joint values that press every contact a
//! given depth further into the object, along its inward normal.
//!
//! A position-controlled hand only presses on an object when its joint targets
//! lie inside it: at the solved configuration the fingers just touch, and a
//! controller holding them there exerts no force. The squeeze moves, for each
//! contact, the finger's material point at the contact (the offset contact
//! `p + r n` on the distal segment, the same point for pinch and precision)
//! to `p + r n − d n`, with the wrist held. It solves these 3 equations per
//! contact in the DOF by damped Gauss-Newton on the analytic finger Jacobians
//! (`kinematics`), so it follows the chains exactly rather than to first
//! order, and keeps every DOF within its limits (projection after each step,
//! halved until it lowers the error).
//! A contact whose finger cannot move that far (a joint at its limit, fewer
//! DOF than 3) reaches less: [`Squeeze::depths`] says how far each went.

use nalgebra::{DMatrix, DVector, Isometry3, Point3, Vector3};

use crate::error::{Error, Result};
use crate::model::hand::Hand;
use crate::model::kinematics::{finger_state, FingerState};
use crate::problem::GraspProblem;

/// Gauss-Newton iterations of [`squeeze`], at most.
const MAX_ITERATIONS: usize = 30;

/// Weight of a contact's normal row against its two tangential rows: where
/// a limit keeps a finger from reaching its target, the press along the normal
/// is kept at the cost of sliding along the surface.
const NORMAL_WEIGHT: f64 = 10.0;

/// The iteration stops once the largest step of a contact point is below this (m).
const STEP_TOLERANCE: f64 = 1e-9;

/// Halvings of a step that does not lower the cost before the iteration stops.
const HALVINGS: usize = 12;

/// Levenberg damping, relative to the mean diagonal of `JᵀJ`: keeps steps
/// bounded near singular finger poses (a straight finger) without slowing the
/// convergence of a well-conditioned chain.
const DAMPING: f64 = 1e-6;

/// The result of [`squeeze`].
#[derive(Debug, Clone, PartialEq)]
pub struct Squeeze {
    /// DOF values (rad or m), shape `(n_dofs,)`, [`Hand::dof_names`] order,
    /// within the limits.
    pub dofs: Vec<f64>,
    /// How far each contact's finger point moved along the inward normal (m),
    /// contact order: the requested depth where the finger can reach it.
    pub depths: Vec<f64>,
    /// Largest distance of a finger point from its pressed target (m).
    pub max_error: f64,
}

/// DOF values that press each contact of `problem` a distance `depth` (m)
/// further along its inward normal, the wrist held at `x_wh`.
///
/// # Arguments
/// * `problem` — the contacts (world frame, outward normals) and their fingers;
///   only points, normals and fingers are used.
/// * `x_wh` — the wrist pose `X_WH` (world ← URDF root link).
/// * `q` — the solved DOF values (rad or m), shape `(n_dofs,)`: the fingers
///   touch the contacts there.
/// * `depth` — the press depth (m), finite and ≥ 0.
///
/// # Errors
/// [`Error::ShapeMismatch`] or [`Error::NonFinite`] for a bad `q`,
/// [`Error::InvalidOption`] for a bad `depth`, [`Error::InvalidTransform`] for
/// a non-finite `x_wh`.
pub fn squeeze(
    hand: &Hand,
    problem: &GraspProblem,
    x_wh: &Isometry3<f64>,
    q: &[f64],
    depth: f64,
) -> Result<Squeeze> {
    hand.check_dofs(q)?;
    if !(depth.is_finite() && depth >= 0.0) {
        return Err(Error::InvalidOption {
            option: "depth",
            message: format!("must be finite and >= 0, got {depth}"),
        });
    }
    crate::problem::grasp_problem::check_fixed_wrist(x_wh)?;
    let mut state = FingerState::default();
    let anchors = anchor_points(hand, problem, x_wh, q, &mut state);
    let targets: Vec<Vector3<f64>> = problem
        .contacts()
        .iter()
        .zip(&anchors)
        .map(|(c, (_, world))| world - c.normal.into_inner() * depth)
        .collect();
    let mut dofs = clamp_to_limits(hand, q.to_vec());
    let mut cost = weighted_cost(hand, problem, x_wh, &dofs, &anchors, &targets, &mut state);
    for _ in 0..MAX_ITERATIONS {
        let step = gauss_newton_step(hand, problem, x_wh, &dofs, &anchors, &targets, &mut state);
        let Some((next, next_cost)) = backtrack(
            hand, problem, x_wh, &dofs, &step, cost, &anchors, &targets, &mut state,
        ) else {
            break;
        };
        let moved = dofs
            .iter()
            .zip(&next)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        dofs = next;
        cost = next_cost;
        if moved < STEP_TOLERANCE {
            break;
        }
    }
    let (depths, max_error) = measure(hand, problem, x_wh, &dofs, &anchors, &targets, &mut state);
    Ok(Squeeze {
        dofs,
        depths,
        max_error,
    })
}

/// Each contact's finger point: in its distal link frame, and in the world at `q`.
fn anchor_points(
    hand: &Hand,
    problem: &GraspProblem,
    x_wh: &Isometry3<f64>,
    q: &[f64],
    state: &mut FingerState,
) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    problem
        .contacts()
        .iter()
        .map(|c| {
            finger_state(hand, &hand.fingers[c.finger], x_wh, q, state);
            let local = state.pose.inverse() * Point3::from(c.target);
            (local.coords, c.target)
        })
        .collect()
}

/// The damped Gauss-Newton step `(JᵀJ + λ I)⁻¹ Jᵀ e` in the DOF, over the
/// 3 rows of every contact (`e` = target − finger point, world frame; the
/// normal component of both weighted by [`NORMAL_WEIGHT`]).
fn gauss_newton_step(
    hand: &Hand,
    problem: &GraspProblem,
    x_wh: &Isometry3<f64>,
    q: &[f64],
    anchors: &[(Vector3<f64>, Vector3<f64>)],
    targets: &[Vector3<f64>],
    state: &mut FingerState,
) -> DVector<f64> {
    let n_dofs = hand.n_dofs();
    let rows = 3 * problem.contacts().len();
    let mut jac = DMatrix::zeros(rows, n_dofs);
    let mut err = DVector::zeros(rows);
    let mut cols = Vec::new();
    for (i, c) in problem.contacts().iter().enumerate() {
        let finger = &hand.fingers[c.finger];
        finger_state(hand, finger, x_wh, q, state);
        let p = state.point(&anchors[i].0);
        cols.clear();
        cols.resize(finger.dofs.len(), Vector3::zeros());
        state.point_columns(&p, &mut cols);
        let n = c.normal.into_inner();
        let weigh = |v: &Vector3<f64>| v + n * ((NORMAL_WEIGHT - 1.0) * n.dot(v));
        for (k, &dof) in finger.dofs.iter().enumerate() {
            jac.fixed_view_mut::<3, 1>(3 * i, dof)
                .copy_from(&weigh(&cols[k]));
        }
        err.fixed_rows_mut::<3>(3 * i)
            .copy_from(&weigh(&(targets[i] - p)));
    }
    let mut normal = jac.transpose() * &jac;
    let mean_diagonal = normal.diagonal().mean().max(f64::MIN_POSITIVE);
    for k in 0..n_dofs {
        normal[(k, k)] += DAMPING * mean_diagonal;
    }
    let rhs = jac.transpose() * err;
    normal
        .cholesky()
        .map_or_else(|| DVector::zeros(n_dofs), |ch| ch.solve(&rhs))
}

/// The first of `step`, `step / 2`, ... (at most [`HALVINGS`] halvings),
/// added to `dofs` and clamped into the limits, that lowers the weighted cost
/// below `cost`: the new DOF and cost, or None when none does (converged, or
/// a limit blocks every descent).
#[allow(clippy::too_many_arguments)]
fn backtrack(
    hand: &Hand,
    problem: &GraspProblem,
    x_wh: &Isometry3<f64>,
    dofs: &[f64],
    step: &DVector<f64>,
    cost: f64,
    anchors: &[(Vector3<f64>, Vector3<f64>)],
    targets: &[Vector3<f64>],
    state: &mut FingerState,
) -> Option<(Vec<f64>, f64)> {
    let mut scale = 1.0;
    for _ in 0..=HALVINGS {
        let next: Vec<f64> = dofs
            .iter()
            .zip(hand.dofs())
            .enumerate()
            .map(|(k, (v, d))| (v + scale * step[k]).clamp(d.lower, d.upper))
            .collect();
        let next_cost = weighted_cost(hand, problem, x_wh, &next, anchors, targets, state);
        if next_cost < cost {
            return Some((next, next_cost));
        }
        scale *= 0.5;
    }
    None
}

/// `Σ |W (target − finger point)|²` over the contacts (m²), `W` weighting the
/// normal component by [`NORMAL_WEIGHT`].
fn weighted_cost(
    hand: &Hand,
    problem: &GraspProblem,
    x_wh: &Isometry3<f64>,
    q: &[f64],
    anchors: &[(Vector3<f64>, Vector3<f64>)],
    targets: &[Vector3<f64>],
    state: &mut FingerState,
) -> f64 {
    problem
        .contacts()
        .iter()
        .enumerate()
        .map(|(i, c)| {
            finger_state(hand, &hand.fingers[c.finger], x_wh, q, state);
            let e = targets[i] - state.point(&anchors[i].0);
            let n = c.normal.into_inner();
            (e + n * ((NORMAL_WEIGHT - 1.0) * n.dot(&e))).norm_squared()
        })
        .sum()
}

/// `q` with every DOF clamped into its limits (continuous joints unbounded).
fn clamp_to_limits(hand: &Hand, mut q: Vec<f64>) -> Vec<f64> {
    for (value, d) in q.iter_mut().zip(hand.dofs()) {
        *value = value.clamp(d.lower, d.upper);
    }
    q
}

/// Depth reached along each inward normal (m) and the largest target error (m).
fn measure(
    hand: &Hand,
    problem: &GraspProblem,
    x_wh: &Isometry3<f64>,
    q: &[f64],
    anchors: &[(Vector3<f64>, Vector3<f64>)],
    targets: &[Vector3<f64>],
    state: &mut FingerState,
) -> (Vec<f64>, f64) {
    let mut max_error: f64 = 0.0;
    let depths = problem
        .contacts()
        .iter()
        .enumerate()
        .map(|(i, c)| {
            finger_state(hand, &hand.fingers[c.finger], x_wh, q, state);
            let p = state.point(&anchors[i].0);
            max_error = max_error.max((targets[i] - p).norm());
            (anchors[i].1 - p).dot(&c.normal)
        })
        .collect();
    (depths, max_error)
}

#[cfg(test)]
mod tests {
    use approx::assert_relative_eq;

    use super::*;
    use crate::model::kinematics::distal_pose;
    use crate::GraspType;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// A DLR Hand II thumb-index pinch read off a known configuration: the
    /// generator's wrist and DOF touch its contacts exactly.
    fn pinch(seed: u64) -> (Hand, GraspProblem, Isometry3<f64>, Vec<f64>) {
        let hand = Hand::dlr_hand2();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let g =
            crate::problem::generate::reachable(&hand, &[0, 1], &[GraspType::Pinch; 2], &mut rng)
                .unwrap();
        let names = hand.finger_names();
        let fingers: Vec<&str> = g.fingers.iter().map(|&f| names[f]).collect();
        let problem = GraspProblem::new(&hand, &g.points, &g.normals, &fingers, &g.grasp).unwrap();
        (hand, problem, g.wrist, g.dofs)
    }

    /// The press reaches the depth exactly on well-conditioned fingers, stays
    /// near it elsewhere (a limit, or a finger nearly straight, where moving
    /// along its own axis is out of reach), and never far past it.
    #[test]
    fn presses_each_contact_by_the_depth() {
        let mut exact = 0;
        for seed in 0..12 {
            let (hand, problem, x_wh, q) = pinch(seed);
            let s = squeeze(&hand, &problem, &x_wh, &q, 0.003).unwrap();
            assert!(
                s.depths.iter().all(|d| *d > 0.0 && *d < 0.0031),
                "seed {seed}: {:?}",
                s.depths
            );
            assert!(s.dofs.iter().zip(&q).any(|(a, b)| (a - b).abs() > 1e-4));
            if s.max_error < 1e-9 {
                exact += 1;
                for d in &s.depths {
                    assert_relative_eq!(*d, 0.003, epsilon = 1e-9);
                }
            }
        }
        assert!(exact >= 6, "only {exact} of 12 seeds pressed exactly");
    }

    #[test]
    fn zero_depth_keeps_the_configuration() {
        let (hand, problem, x_wh, q) = pinch(1);
        let s = squeeze(&hand, &problem, &x_wh, &q, 0.0).unwrap();
        for (a, b) in s.dofs.iter().zip(&q) {
            assert_relative_eq!(*a, *b, epsilon = 1e-6);
        }
    }

    /// The squeezed finger points, recomposed by the verification's plain
    /// forward kinematics (not the Jacobian path), lie `depth` inside.
    #[test]
    fn squeezed_points_checked_by_plain_kinematics() {
        for seed in [3, 5, 8] {
            let (hand, problem, x_wh, q) = pinch(seed);
            let s = squeeze(&hand, &problem, &x_wh, &q, 0.004).unwrap();
            for c in problem.contacts() {
                let finger = &hand.fingers[c.finger];
                let before = distal_pose(&hand, finger, &x_wh, &q);
                let local = before.inverse() * Point3::from(c.target);
                let after = distal_pose(&hand, finger, &x_wh, &s.dofs) * local;
                let expected = c.target - c.normal.into_inner() * 0.004;
                let reached = (after.coords - expected).norm();
                let inward = (c.target - after.coords).dot(&c.normal);
                assert!(reached < 1e-6 || inward < 0.004, "seed {seed}: {reached}");
                assert_relative_eq!(
                    inward,
                    s.depths[problem.contacts().iter().position(|x| x == c).unwrap()],
                    epsilon = 1e-9
                );
            }
        }
    }

    /// The Jacobian columns the squeeze steps with match central finite
    /// differences of the plain forward kinematics, for every DOF.
    #[test]
    fn jacobian_matches_finite_differences() {
        let (hand, problem, x_wh, q) = pinch(1);
        let mut state = FingerState::default();
        let anchors = anchor_points(&hand, &problem, &x_wh, &q, &mut state);
        let h = 1e-7;
        for (i, c) in problem.contacts().iter().enumerate() {
            let finger = &hand.fingers[c.finger];
            finger_state(&hand, finger, &x_wh, &q, &mut state);
            let p = state.point(&anchors[i].0);
            let mut cols = vec![Vector3::zeros(); finger.dofs.len()];
            state.point_columns(&p, &mut cols);
            for dof in 0..hand.n_dofs() {
                let at = |delta: f64| {
                    let mut dofs = q.clone();
                    dofs[dof] += delta;
                    (distal_pose(&hand, finger, &x_wh, &dofs) * Point3::from(anchors[i].0)).coords
                };
                let numeric = (at(h) - at(-h)) / (2.0 * h);
                let analytic = finger
                    .dofs
                    .iter()
                    .position(|&d| d == dof)
                    .map_or_else(Vector3::zeros, |k| cols[k]);
                assert_relative_eq!(analytic, numeric, epsilon = 1e-6);
            }
        }
    }

    #[test]
    fn refuses_a_negative_depth() {
        let (hand, problem, x_wh, q) = pinch(1);
        assert!(matches!(
            squeeze(&hand, &problem, &x_wh, &q, -0.001),
            Err(Error::InvalidOption { .. })
        ));
    }
}
