//! Secondary objectives and wrist constraints (paper sections 3.2, 4, 5).
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests: unwrap is the assertion

mod common;

use grasp_core::generate::reachable;
use grasp_core::{
    solve, ApproachCone, GraspType, Hand, Initial, Objective, SolveOptions, WristBox,
};
use nalgebra::{Point3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn margin_options() -> SolveOptions {
    SolveOptions {
        objective: Objective {
            joint_margin: 1.0,
            force: 0.0,
        },
        ..SolveOptions::default()
    }
}

/// On 20 reachable DLR pinch problems, solves from five nearby starts (seeds 0-4)
/// with `options`: every answer verifies (and passes the independent check),
/// and its smallest margin is at least that of the same call without the
/// objective. Returns on how many problems the five agree within 1e-3 rad.
fn starts_agreeing(options: &SolveOptions) -> usize {
    let hand = Hand::dlr_hand2();
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut agreeing = 0;
    for _ in 0..20 {
        let g = reachable(&hand, &[0, 1], &[GraspType::Pinch; 2], &mut rng).unwrap();
        let problem = common::problem_of(&hand, &g);
        let mut plains = Vec::new();
        let sols: Vec<_> = (0..5u64)
            .map(|seed| {
                // Slightly different starting postures around a known answer, as in the
                // paper's observation (section 4).
                let q: Vec<f64> = g
                    .dofs
                    .iter()
                    .zip(hand.dofs())
                    .enumerate()
                    .map(|(i, (v, d))| {
                        let wiggle = 0.05 * (((i as u64 * 7 + seed * 13) % 11) as f64 / 5.0 - 1.0);
                        (v + wiggle).clamp(d.lower, d.upper)
                    })
                    .collect();
                let initial = Initial {
                    wrist: Some(g.wrist),
                    dofs: Some(q),
                };
                // The same call without the objective.
                plains.push(
                    solve(&hand, &problem, &SolveOptions::default(), &initial, seed).unwrap(),
                );
                solve(&hand, &problem, options, &initial, seed).unwrap()
            })
            .collect();
        assert!(
            sols.iter().all(|s| s.feasible),
            "objective solves must verify"
        );
        for (s, plain) in sols.iter().zip(&plains) {
            common::independent_check(&hand, s, &g.points, &g.normals, &g.grasp, 1e-3).unwrap();
            assert!(
                s.criteria.min_joint_margin >= plain.criteria.min_joint_margin - 1e-9,
                "margin {} below the plain solve's {}",
                s.criteria.min_joint_margin,
                plain.criteria.min_joint_margin
            );
        }
        let spread = sols
            .iter()
            .flat_map(|s| s.dofs.iter().zip(&sols[0].dofs).map(|(a, b)| (a - b).abs()))
            .fold(0.0, f64::max);
        if spread <= 1e-3 {
            agreeing += 1;
        }
    }
    agreeing
}

#[test]
fn joint_margin_makes_nearby_starts_agree() {
    // Measured: 16/20 (18/20 with the LM damping of 1e-3 before the default
    // became 0.3: the plain answers the refinement starts from moved). In each
    // of the others, the starts reach two local optima of the objective
    // (different objective values and smallest margins).
    let agreeing = starts_agreeing(&margin_options());
    assert!(
        agreeing >= 16,
        "{agreeing}/20 problems agree within 1e-3 rad"
    );
}

#[test]
fn joint_margin_with_six_objective_starts_makes_every_start_agree() {
    // The further starts do not depend on the caller's: all five calls compare
    // their own optimum with the same five others, and agree whenever the best
    // of the six is one of those five. Measured: 19/20 (20/20 with the LM damping
    // of 1e-3 before the default became 0.3), against 16/20 with one start.
    let options = SolveOptions {
        objective_starts: 6,
        ..margin_options()
    };
    let agreeing = starts_agreeing(&options);
    assert!(
        agreeing >= 19,
        "{agreeing}/20 problems agree within 1e-3 rad"
    );
}

#[test]
fn more_objective_starts_never_give_a_worse_objective() {
    let hand = Hand::dlr_hand2();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let one = margin_options();
    let three = SolveOptions {
        objective_starts: 3,
        ..margin_options()
    };
    let mut better = 0;
    for seed in 0..24u64 {
        let g = reachable(&hand, &[0, 1], &[GraspType::Pinch; 2], &mut rng).unwrap();
        let problem = common::problem_of(&hand, &g);
        let a = solve(&hand, &problem, &one, &Initial::default(), seed).unwrap();
        let b = solve(&hand, &problem, &three, &Initial::default(), seed).unwrap();
        assert!(a.feasible && b.feasible);
        common::independent_check(&hand, &b, &g.points, &g.normals, &g.grasp, 1e-3).unwrap();
        // Σ d⁸ over the joints: what the refinement minimises (weight 1).
        let cost = |s: &grasp_core::Solution| -> f64 {
            hand.joints()
                .iter()
                .filter(|j| j.coupling.is_some() && j.upper > j.lower)
                .map(|j| {
                    let d = (j.value(&s.dofs) - 0.5 * (j.upper + j.lower))
                        / (0.5 * (j.upper - j.lower));
                    d.powi(8)
                })
                .sum()
        };
        assert!(cost(&b) <= cost(&a) + 1e-12, "{} > {}", cost(&b), cost(&a));
        if cost(&b) < cost(&a) - 1e-9 {
            better += 1;
        }
    }
    // Measured: a better optimum in 6 of the 24.
    assert!(better >= 1, "three starts never found a better optimum");
}

#[test]
fn force_objective_reports_the_jacobian_transpose_bound() {
    let hand = Hand::dlr_hand2();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let options = SolveOptions {
        objective: Objective {
            joint_margin: 0.0,
            force: 1.0,
        },
        ..SolveOptions::default()
    };
    let mut better = 0;
    for i in 0..10 {
        let g = reachable(&hand, &[0, 1, 2], &[GraspType::Precision; 3], &mut rng).unwrap();
        let problem = common::problem_of(&hand, &g);
        let plain = common::solve_default(&hand, &problem, i);
        let sol = solve(&hand, &problem, &options, &Initial::default(), i).unwrap();
        assert!(sol.feasible);
        // Independent: finite-difference Jacobian of the tip, torque limits from the URDF.
        let poses = |q: &[f64]| hand.link_poses(q).unwrap();
        for (c, &force) in problem
            .contacts()
            .iter()
            .zip(&sol.criteria.max_normal_force)
        {
            let f = &hand.fingers()[c.finger];
            let n_h = sol.wrist.rotation.inverse() * c.normal.into_inner();
            let tip = |q: &[f64]| (poses(q)[f.link] * Point3::from(f.spec.segment_end)).coords;
            let mut expected = f64::INFINITY;
            for &d in &f.dofs {
                let (mut qp, mut qm) = (sol.dofs.clone(), sol.dofs.clone());
                qp[d] += 1e-6;
                qm[d] -= 1e-6;
                let col: Vector3<f64> = (tip(&qp) - tip(&qm)) / 2e-6;
                let effort = hand.joints()[hand.dofs()[d].joint].effort;
                expected = expected.min(effort / col.dot(&n_h).abs());
            }
            assert!(
                (force - expected).abs() <= 1e-4 * expected,
                "{force} vs {expected}"
            );
        }
        let weakest = |s: &grasp_core::Solution| {
            s.criteria
                .max_normal_force
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
        };
        if weakest(&sol) >= weakest(&plain) {
            better += 1;
        }
    }
    assert!(
        better >= 8,
        "force objective raised the weakest finger's force in {better}/10"
    );
}

#[test]
fn wrist_box_cone_held_joints_and_rest_posture() {
    let hand = Hand::dlr_hand2();
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let (mut ok_plain, mut ok_box) = (0, 0);
    let palm_normal = Vector3::x(); // the DLR palm frame: +x is the palmar normal
    for i in 0..40 {
        let g = reachable(&hand, &[0, 1], &[GraspType::Pinch; 2], &mut rng).unwrap();
        let t = g.wrist.translation.vector;
        let boxed = WristBox::new(t - Vector3::repeat(0.01), t + Vector3::repeat(0.01)).unwrap();
        let axis_w = g.wrist.rotation * palm_normal;
        let cone = ApproachCone::new(palm_normal, axis_w, 20f64.to_radians()).unwrap();
        let plain = common::problem_of(&hand, &g);
        let constrained = common::problem_of(&hand, &g)
            .with_wrist_box(boxed)
            .with_approach(cone);
        let a = common::solve_default(&hand, &plain, i);
        let b = common::solve_default(&hand, &constrained, i);
        ok_plain += usize::from(a.feasible);
        if b.feasible {
            ok_box += 1;
            assert!(boxed.violation(&b.wrist) <= 1e-5);
            assert!(cone.violation(&b.wrist) <= 1e-4);
        }
    }
    assert!(
        ok_box + 1 >= ok_plain,
        "constrained {ok_box}/40 against plain {ok_plain}/40"
    );

    let g = reachable(&hand, &[0, 1], &[GraspType::Pinch; 2], &mut rng).unwrap();
    let hold = [("thumb_abduction", g.dofs[0])];
    let problem = common::problem_of(&hand, &g)
        .with_held_joints(&hand, &hold)
        .unwrap()
        .with_rest_posture(&hand, &[("ring_proximal_flexion", 1.2)])
        .unwrap();
    let sol = common::solve_default(&hand, &problem, 0);
    let names = hand.joint_names();
    let at = |n: &str| sol.joints[names.iter().position(|x| *x == n).unwrap()];
    assert_eq!(at("thumb_abduction"), g.dofs[0]);
    assert_eq!(at("ring_proximal_flexion"), 1.2);
    assert!(
        sol.feasible,
        "{}",
        sol.reason(&hand, &SolveOptions::default())
    );
    assert!(common::problem_of(&hand, &g)
        .with_held_joints(&hand, &[("thumb_abduction", 3.0)])
        .is_err());
}
