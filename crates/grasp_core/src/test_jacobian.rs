//! Finite-difference checks of every analytic derivative: the kinematic
//! columns of a finger chain, and the gradient `Jᵀr` of the whole penalty
//! objective (contacts of both grasp types, bounds, mimic joints, wrist).

use approx::assert_relative_eq;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;

use crate::model::contact::GraspType;
use crate::model::kinematics::{finger_state, FingerState};
use crate::problem::grasp_problem::GraspProblem;
use crate::solver::context::Context;
use crate::solver::evaluator::{EqualityRows, Evaluator};
use crate::solver::layout::{Layout, State};
use crate::solver::normal_equations::{NormalEquations, Weights};
use crate::{ApproachCone, Hand, Objective, SolveOptions, WristBox};

/// A hand with a prismatic, a continuous and a mimic joint, to cover every joint kind.
const MIXED_URDF: &str = r#"<robot name="mixed">
  <link name="palm"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/>
  <joint name="slide" type="prismatic"><parent link="palm"/><child link="a"/>
    <origin xyz="0 0.02 0" rpy="0.1 0.2 0.3"/><axis xyz="1 1 0"/>
    <limit lower="-0.01" upper="0.02" effort="1" velocity="1"/></joint>
  <joint name="spin" type="continuous"><parent link="a"/><child link="b"/>
    <origin xyz="0.03 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="flex" type="revolute"><parent link="b"/><child link="c"/>
    <origin xyz="0.04 0 0.01" rpy="0 0.3 0"/><axis xyz="0 -1 0"/>
    <limit lower="-0.5" upper="1.5" effort="1" velocity="1"/></joint>
  <joint name="follow" type="revolute"><parent link="c"/><child link="d"/>
    <origin xyz="0.03 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-1" upper="2" effort="1" velocity="1"/>
    <mimic joint="flex" multiplier="0.8" offset="0.1"/></joint>
</robot>"#;

fn mixed_hand() -> Hand {
    let spec = crate::FingerSpec::new(
        "f",
        "d",
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.025, 0.0, 0.002),
        Vector3::new(0.0, 0.0, 1.0),
        0.008,
    );
    Hand::from_urdf_str(MIXED_URDF, vec![spec]).unwrap()
}

fn pose(t: [f64; 3], r: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(t[0], t[1], t[2]),
        UnitQuaternion::from_scaled_axis(Vector3::from(r)),
    )
}

fn dofs_in_limits(hand: &Hand, u: &[f64]) -> Vec<f64> {
    hand.dofs()
        .iter()
        .zip(u)
        .map(|(d, &u)| {
            if d.lower.is_finite() {
                d.lower + (d.upper - d.lower) * u
            } else {
                6.0 * u - 3.0
            }
        })
        .collect()
}

fn check_columns(hand: &Hand, x_wh: &Isometry3<f64>, q: &[f64]) {
    let h = 1e-6;
    for finger in hand.fingers() {
        let mut st = FingerState::default();
        finger_state(hand, finger, x_wh, q, &mut st);
        let p_local = finger.spec.segment_end;
        let d_local = finger.spec.pad;
        let p = st.point(&p_local);
        let d = st.direction(&d_local);
        let nd = finger.dofs.len();
        let mut pc = vec![Vector3::zeros(); nd];
        let mut dc = vec![Vector3::zeros(); nd];
        st.point_columns(&p, &mut pc);
        st.direction_columns(&d, &mut dc);
        for (k, &dof) in finger.dofs.iter().enumerate() {
            let mut qp = q.to_vec();
            let mut qm = q.to_vec();
            qp[dof] += h;
            qm[dof] -= h;
            let (mut sp, mut sm) = (FingerState::default(), FingerState::default());
            finger_state(hand, finger, x_wh, &qp, &mut sp);
            finger_state(hand, finger, x_wh, &qm, &mut sm);
            let fd_p = (sp.point(&p_local) - sm.point(&p_local)) / (2.0 * h);
            let fd_d = (sp.direction(&d_local) - sm.direction(&d_local)) / (2.0 * h);
            assert_relative_eq!(pc[k], fd_p, epsilon = 1e-7, max_relative = 1e-5);
            assert_relative_eq!(dc[k], fd_d, epsilon = 1e-7, max_relative = 1e-5);
        }
    }
}

/// Central differences of `f` along each unknown of `layout` at `state` (step 1e-7).
fn fd_gradient(layout: &Layout, state: &State, mut f: impl FnMut(&State) -> f64) -> Vec<f64> {
    let h = 1e-7;
    let (mut sp, mut sm) = (state.clone(), state.clone());
    (0..layout.n_vars)
        .map(|i| {
            let mut delta = vec![0.0; layout.n_vars];
            delta[i] = h;
            state.retract(&delta, layout, &mut sp);
            delta[i] = -h;
            state.retract(&delta, layout, &mut sm);
            (f(&sp) - f(&sm)) / (2.0 * h)
        })
        .collect()
}

/// `Jᵀr` against the central difference of the cost along each unknown.
fn check_gradient(hand: &Hand, problem: &GraspProblem, state: &State, weights: Weights) {
    let options = SolveOptions::default();
    let layout = Layout::new(hand, problem);
    let mut ev = Evaluator::new(hand);
    let ctx = Context::untimed(hand, problem, &options, &layout);
    let mut at = NormalEquations::new(layout.n_vars);
    ev.evaluate(&ctx, state, weights, &mut at);
    let mut scratch = NormalEquations::new(layout.n_vars);
    let fd = fd_gradient(&layout, state, |s| {
        ev.evaluate(&ctx, s, weights, &mut scratch);
        scratch.cost
    });
    for (i, fd) in fd.into_iter().enumerate() {
        assert_relative_eq!(
            at.jtr[i],
            fd,
            epsilon = 1e-4 * (1.0 + at.cost),
            max_relative = 1e-4
        );
    }
}

fn mixed_problem(hand: &Hand, q: &[f64], fixed: bool) -> (GraspProblem, State) {
    let poses = hand.link_poses(q).unwrap();
    let names = hand.finger_names();
    let mut points = Vec::new();
    let mut normals = Vec::new();
    for (i, f) in hand.fingers().iter().enumerate() {
        let tip = poses[f.link] * nalgebra::Point3::from(f.spec.segment_end);
        // Deliberately off the answer, so that every residual is non-zero.
        let n = Vector3::new(0.3, -0.5 + 0.1 * i as f64, 0.8).normalize();
        points.push((tip.coords + Vector3::new(0.004, -0.003, 0.002)).into());
        normals.push(n.into());
    }
    let grasp: Vec<GraspType> = (0..names.len())
        .map(|i| {
            if i % 2 == 0 {
                GraspType::Pinch
            } else {
                GraspType::Precision
            }
        })
        .collect();
    let mut problem = GraspProblem::new(hand, &points, &normals, &names, &grasp).unwrap();
    let wrist = pose([0.01, -0.02, 0.005], [0.05, 0.1, -0.2]);
    if fixed {
        problem = problem.with_fixed_wrist(wrist).unwrap();
    } else {
        // Box and cone that the wrist slightly violates, so that both terms are active.
        let b = WristBox::new(
            Vector3::new(0.0, -0.05, 0.0),
            Vector3::new(0.005, 0.05, 0.05),
        )
        .unwrap();
        let cone = ApproachCone::new(Vector3::x(), Vector3::new(1.0, 0.4, 0.1), 0.2).unwrap();
        problem = problem.with_wrist_box(b).with_approach(cone);
    }
    let slides = problem
        .contacts()
        .iter()
        .map(|c| 0.3 * hand.fingers()[c.finger].segment_length())
        .collect();
    (
        problem,
        State {
            wrist,
            q: q.to_vec(),
            slides,
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn kinematic_columns_match_finite_differences(
        u in prop::collection::vec(0.0f64..1.0, 12),
        t in prop::array::uniform3(-0.2f64..0.2),
        r in prop::array::uniform3(-2.0f64..2.0),
    ) {
        let x_wh = pose(t, r);
        let dlr = Hand::dlr_hand2();
        check_columns(&dlr, &x_wh, &dofs_in_limits(&dlr, &u));
        let mixed = mixed_hand();
        check_columns(&mixed, &x_wh, &dofs_in_limits(&mixed, &u[..mixed.n_dofs()]));
    }

    #[test]
    fn gradient_matches_finite_differences(
        u in prop::collection::vec(-0.1f64..1.1, 12),
        eq in 0.5f64..50.0,
        sharp in 5.0f64..200.0,
        fixed in any::<bool>(),
    ) {
        let weights = Weights { equality: eq, sharpness: sharp, objective: Objective { joint_margin: 0.7, force: 0.3 }, collision: 0.0, variable_bounds: true };
        for hand in [Hand::dlr_hand2(), mixed_hand()] {
            // u outside [0, 1] puts DOF beyond their limits: bound terms active.
            let q = dofs_in_limits(&hand, &u[..hand.n_dofs()]);
            let (problem, state) = mixed_problem(&hand, &q, fixed);
            check_gradient(&hand, &problem, &state, weights);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// The objectives alone, so that an error in the force term's second
    /// derivatives cannot hide under the contact terms.
    #[test]
    fn objective_gradient_matches_finite_differences(
        u in prop::collection::vec(0.05f64..0.95, 12),
        margin in 0.0f64..2.0,
        force in 0.0f64..2.0,
        fixed in any::<bool>(),
    ) {
        let objective = Objective { joint_margin: margin, force };
        for hand in [Hand::dlr_hand2(), mixed_hand()] {
            let q = dofs_in_limits(&hand, &u[..hand.n_dofs()]);
            let (problem, state) = mixed_problem(&hand, &q, fixed);
            let layout = Layout::new(&hand, &problem);
            let mut ev = Evaluator::new(&hand);
            let mut at = NormalEquations::new(layout.n_vars);
            let mut scratch = NormalEquations::new(layout.n_vars);
            let f0 = ev.objective_value(&hand, &problem, &layout, &state, objective, &mut at);
            let fd = fd_gradient(&layout, &state, |s| {
                ev.objective_value(&hand, &problem, &layout, s, objective, &mut scratch)
            });
            for (i, fd) in fd.into_iter().enumerate() {
                // `at.jtr` holds Jᵀr of ½Σr² (objective_value is ½Σr²).
                assert_relative_eq!(at.jtr[i], fd, epsilon = 1e-6 * (1.0 + f0), max_relative = 1e-4);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// The equality rows the refinement records: each row of `A` against the
    /// central difference of its residual.
    #[test]
    fn recorded_equality_rows_match_finite_differences(
        u in prop::collection::vec(0.05f64..0.95, 12),
        fixed in any::<bool>(),
    ) {
        let options = SolveOptions::default();
        let weights = Weights { equality: 1.0, sharpness: 50.0, objective: Objective::default(), collision: 0.0, variable_bounds: false };
        for hand in [Hand::dlr_hand2(), mixed_hand()] {
            let q = dofs_in_limits(&hand, &u[..hand.n_dofs()]);
            let (problem, state) = mixed_problem(&hand, &q, fixed);
            let layout = Layout::new(&hand, &problem);
            let n = layout.n_vars;
            let mut ev = Evaluator::new(&hand);
            ev.record = Some(EqualityRows::new(&problem, n));
            let mut scratch = NormalEquations::new(n);
            let ctx = Context { deadline: None, hand: &hand, problem: &problem, options: &options, layout: &layout };
            ev.evaluate(&ctx, &state, weights, &mut scratch);
            let at = ev.record.clone().unwrap();
            prop_assert!(at.rows > 0);
            for row in 0..at.rows {
                let fd = fd_gradient(&layout, &state, |s| {
                    ev.evaluate(&ctx, s, weights, &mut scratch);
                    ev.record.as_ref().unwrap().c[row]
                });
                for (j, fd) in fd.into_iter().enumerate() {
                    assert_relative_eq!(at.a[row * n + j], fd, epsilon = 1e-5, max_relative = 1e-4);
                }
            }
        }
    }
}
