//! Solving generated problems: reachable ones verify (and pass an independent
//! check), certified unreachable ones never do, answers are deterministic.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests: unwrap is the assertion; exact values are intended

mod common;

use grasp_core::generate::{reachable, unreachable, GeneratedProblem};
use grasp_core::{
    solve, GraspProblem, GraspType, Hand, Initial, Solution, SolveOptions, Termination,
};
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn solve_generated(hand: &Hand, g: &GeneratedProblem, seed: u64) -> Solution {
    common::solve_default(hand, &common::problem_of(hand, g), seed)
}

/// Solves `count` reachable problems; returns how many verified, checking each
/// verified one independently.
fn reachable_success(
    hand: &Hand,
    fingers: &[usize],
    grasp: &[GraspType],
    count: usize,
    seed: u64,
) -> usize {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut ok = 0;
    for i in 0..count {
        let g = reachable(hand, fingers, grasp, &mut rng).unwrap();
        let sol = solve_generated(hand, &g, i as u64);
        if sol.feasible {
            assert_eq!(sol.termination, Termination::Verified);
            common::independent_check(hand, &sol, &g.points, &g.normals, &g.grasp, 1e-3)
                .unwrap_or_else(|e| panic!("problem {i}: claimed feasible but {e}"));
            ok += 1;
        }
    }
    ok
}

#[test]
fn dlr_reachable_pinch_and_precision_sets_verify() {
    let hand = Hand::dlr_hand2();
    for grasp in [GraspType::Pinch, GraspType::Precision] {
        for k in [2, 3, 4] {
            let fingers: Vec<usize> = (0..k).collect();
            let ok = reachable_success(&hand, &fingers, &vec![grasp; k], 100, 11 + k as u64);
            assert!(ok >= 98, "{grasp:?} with {k} fingers: {ok}/100");
        }
    }
    let mixed = [
        GraspType::Pinch,
        GraspType::Precision,
        GraspType::Pinch,
        GraspType::Precision,
    ];
    assert!(reachable_success(&hand, &[0, 1, 2, 3], &mixed, 60, 5) >= 58);
}

#[test]
fn certified_unreachable_sets_are_never_feasible() {
    let hand = Hand::dlr_hand2();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    // Without the reach pre-check the solver itself must fail honestly.
    let options = SolveOptions {
        precheck_reach: false,
        ..SolveOptions::default().with_max_restarts(5)
    };
    let checked = SolveOptions::default();
    let grasps = [GraspType::Pinch, GraspType::Precision];
    for (i, grasp) in grasps.iter().cycle().take(40).enumerate() {
        let g = unreachable(&hand, &[0, 1, 2], &[*grasp; 3], &mut rng).unwrap();
        let problem = common::problem_of(&hand, &g);
        let sol = solve(&hand, &problem, &options, &Initial::default(), i as u64).unwrap();
        assert!(!sol.feasible);
        assert_eq!(sol.termination, Termination::RestartsExhausted);
        assert_eq!(sol.restarts, 5);
        let reason = sol.reason(&hand, &options);
        assert!(reason.contains("position error"), "{reason}");
        // The best configuration found is still reported, within limits.
        assert_eq!(sol.joints.len(), hand.joint_names().len());
        assert!(sol
            .dofs
            .iter()
            .zip(hand.dofs())
            .all(|(q, d)| *q >= d.lower && *q <= d.upper));
        // With it, the certificate answers at once and names the contacts.
        let fast = solve(&hand, &problem, &checked, &Initial::default(), i as u64).unwrap();
        assert!(!fast.feasible);
        assert_eq!(fast.termination, Termination::Unreachable);
        assert_eq!(fast.iterations, 0);
        let reason = fast.reason(&hand, &checked);
        assert!(reason.contains("contacts 0 and 2 are"), "{reason}");
    }
}

#[test]
fn same_seed_same_answer_bit_for_bit() {
    let hand = Hand::dlr_hand2();
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    for _ in 0..10 {
        let g = reachable(&hand, &[0, 1, 2, 3], &[GraspType::Pinch; 4], &mut rng).unwrap();
        let a = solve_generated(&hand, &g, 42);
        let b = solve_generated(&hand, &g, 42);
        assert_eq!(a, b);
    }
}

#[test]
fn the_generating_configuration_as_initial_verifies_at_once() {
    let hand = Hand::dlr_hand2();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..20 {
        let g = reachable(&hand, &[0, 1], &[GraspType::Pinch; 2], &mut rng).unwrap();
        let initial = Initial {
            wrist: Some(g.wrist),
            dofs: Some(g.dofs.clone()),
        };
        let sol = solve(
            &hand,
            &common::problem_of(&hand, &g),
            &SolveOptions::default(),
            &initial,
            0,
        )
        .unwrap();
        assert!(sol.feasible);
        assert_eq!(sol.restarts, 0);
        assert!(
            sol.iterations <= 5,
            "{} iterations from the answer",
            sol.iterations
        );
    }
}

#[test]
fn fixed_wrist_moves_only_the_fingers() {
    let hand = Hand::dlr_hand2();
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let mut ok = 0;
    for i in 0..40 {
        let g = reachable(&hand, &[0, 1, 2, 3], &[GraspType::Precision; 4], &mut rng).unwrap();
        let problem = common::problem_of(&hand, &g)
            .with_fixed_wrist(g.wrist)
            .unwrap();
        let sol = common::solve_default(&hand, &problem, i);
        assert_eq!(sol.wrist, g.wrist, "the wrist must not move");
        if sol.feasible {
            common::independent_check(&hand, &sol, &g.points, &g.normals, &g.grasp, 1e-3).unwrap();
            ok += 1;
        }
    }
    // Precision with a fixed wrist is plain inverse kinematics: 3 DOF per finger, 3 equations.
    assert!(ok >= 38, "{ok}/40");
}

#[test]
fn a_one_finger_problem_and_coincident_contacts() {
    let hand = Hand::dlr_hand2();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    assert_eq!(
        reachable_success(&hand, &[1], &[GraspType::Pinch], 20, 4),
        20
    );
    // Two fingers on the same point with opposite normals (a zero-thickness sheet): the
    // offset contacts are two radii apart, which the thumb and index can reach.
    let g = reachable(&hand, &[0, 1], &[GraspType::Precision; 2], &mut rng).unwrap();
    let p = g.points[0];
    let n = Vector3::from(g.normals[0]);
    let problem = GraspProblem::new(
        &hand,
        &[p, p],
        &[n.into(), (-n).into()],
        &["thumb", "index"],
        &[GraspType::Pinch],
    )
    .unwrap();
    let sol = common::solve_default(&hand, &problem, 0);
    // Measured: verified (an infeasible answer here would be a regression).
    assert!(sol.feasible, "{:?}", sol.termination);
    common::independent_check(
        &hand,
        &sol,
        &[p, p],
        &[n.into(), (-n).into()],
        &[GraspType::Pinch; 2],
        1e-3,
    )
    .unwrap();
}

#[test]
fn degenerate_hands_single_joint_locked_joint_continuous_millimetres() {
    let urdf = |scale: f64, lower: f64, upper: f64, kind: &str| {
        format!(
            r#"<robot name="t"><link name="palm"/><link name="l1"/><link name="l2"/>
            <joint name="a" type="{kind}"><parent link="palm"/><child link="l1"/><axis xyz="0 0 1"/>
              <limit lower="{lower}" upper="{upper}" effort="1" velocity="1"/></joint>
            <joint name="b" type="revolute"><parent link="l1"/><child link="l2"/>
              <origin xyz="{} 0 0"/><axis xyz="0 -1 0"/><limit lower="-1" upper="1.5" effort="1" velocity="1"/></joint>
            </robot>"#,
            0.05 * scale
        )
    };
    for (scale, lower, upper, kind) in [
        (1.0, -1.0, 1.0, "revolute"),
        (1.0, 0.3, 0.3, "revolute"),
        (1.0, 0.0, 0.0, "continuous"),
        (1000.0, -1.0, 1.0, "revolute"),
    ] {
        let spec = grasp_core::FingerSpec::new(
            "f",
            "l2",
            Vector3::zeros(),
            Vector3::new(0.03 * scale, 0.0, 0.0),
            Vector3::z(),
            0.01 * scale,
        );
        let hand = Hand::from_urdf_str(&urdf(scale, lower, upper, kind), vec![spec]).unwrap();
        let options = SolveOptions::default().with_position_tolerance(1e-3 * scale);
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut ok = 0;
        for i in 0..20 {
            let g = reachable(&hand, &[0], &[GraspType::Pinch], &mut rng).unwrap();
            let sol = solve(
                &hand,
                &common::problem_of(&hand, &g),
                &options,
                &Initial::default(),
                i,
            )
            .unwrap();
            if sol.feasible {
                common::independent_check(
                    &hand,
                    &sol,
                    &g.points,
                    &g.normals,
                    &g.grasp,
                    1e-3 * scale,
                )
                .unwrap();
                if lower == upper && kind == "revolute" {
                    assert_eq!(sol.dofs[0], lower, "a locked joint stays at its value");
                }
                ok += 1;
            }
        }
        assert!(
            ok >= 19,
            "scale {scale}, [{lower}, {upper}] {kind}: {ok}/20"
        );
    }
}

#[test]
fn third_party_hands_solve_reachable_sets() {
    for (stem, _) in common::THIRD_PARTY {
        let Some(hand) = common::third_party(stem) else {
            eprintln!("shared assets not found: skipped");
            return;
        };
        let fingers: Vec<usize> = (0..hand.fingers().len().min(4)).collect();
        for grasp in [GraspType::Pinch, GraspType::Precision] {
            let ok = reachable_success(&hand, &fingers, &vec![grasp; fingers.len()], 30, 21);
            // Ability's fingers have one DOF each (mimic): four precision contacts
            // over-determine them, so that case is held to a lower bar.
            let bar = if stem == "ability" && grasp == GraspType::Precision {
                20
            } else {
                29
            };
            assert!(ok >= bar, "{stem} {grasp:?}: {ok}/30");
        }
    }
}
