//! The batch with wrist constraints and joint holds: each problem as a single solve.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests: unwrap is the assertion

mod common;

use grasp_core::batch::{solve_batch, solve_batch_into, BatchOptions, BatchProblem};
use grasp_core::generate::reachable;
use grasp_core::{solve, ApproachCone, Error, GraspType, Hand, Initial, SolveOptions, WristBox};
use nalgebra::{Isometry3, Translation3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// One reachable contact set moved by each offset (m), with the wrist it was read off.
fn placed(hand: &Hand, offsets: &[[f64; 3]]) -> (Vec<BatchProblem>, Vec<Isometry3<f64>>, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let g = reachable(hand, &[0, 1], &[GraspType::Pinch; 2], &mut rng).unwrap();
    let names: Vec<String> = g
        .fingers
        .iter()
        .map(|&f| hand.finger_names()[f].to_owned())
        .collect();
    let mut problems = Vec::new();
    let mut wrists = Vec::new();
    for o in offsets {
        let shift = |p: &[f64; 3]| [p[0] + o[0], p[1] + o[1], p[2] + o[2]];
        problems.push(BatchProblem {
            points: g.points.iter().map(shift).collect(),
            normals: g.normals.clone(),
            fingers: names.clone(),
            grasp: g.grasp.clone(),
            ..BatchProblem::default()
        });
        wrists.push(Translation3::new(o[0], o[1], o[2]) * g.wrist);
    }
    (problems, wrists, g.dofs[0])
}

const OFFSETS: [[f64; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [0.06, 0.0, 0.0],
    [0.0, -0.05, 0.04],
    [-0.04, 0.03, -0.06],
];

#[test]
fn per_problem_boxes_and_shared_constraints_give_the_single_solves() {
    let hand = Hand::dlr_hand2();
    let (mut problems, wrists, thumb) = placed(&hand, &OFFSETS);
    let boxes: Vec<WristBox> = wrists
        .iter()
        .map(|w| {
            let t = w.translation.vector;
            WristBox::new(t - Vector3::repeat(0.01), t + Vector3::repeat(0.01)).unwrap()
        })
        .collect();
    for (p, b) in problems.iter_mut().zip(&boxes) {
        p.wrist_box = Some(*b);
    }
    let palm_normal = Vector3::x(); // the DLR palm frame: +x is the palmar normal
    let cone = ApproachCone::new(
        palm_normal,
        wrists[0].rotation * palm_normal,
        20f64.to_radians(),
    )
    .unwrap();
    let hold = [("thumb_abduction", thumb)];
    let rest = [("ring_proximal_flexion", 1.0)];
    let options = SolveOptions::default();
    let shared = BatchOptions {
        seed: 40,
        approach: Some(cone),
        hold: &hold,
        rest: &rest,
        ..BatchOptions::default()
    };
    let runs: Vec<_> = [1, 2]
        .into_iter()
        .map(|threads| {
            let batch = BatchOptions {
                threads: Some(threads),
                ..shared
            };
            solve_batch(&hand, &problems, &options, &batch).unwrap()
        })
        .collect();
    let names = hand.joint_names();
    let thumb_col = names.iter().position(|n| *n == "thumb_abduction").unwrap();
    let ring_col = names
        .iter()
        .position(|n| *n == "ring_proximal_flexion")
        .unwrap();
    for (i, p) in problems.iter().enumerate() {
        let a = runs[0][i].as_ref().unwrap();
        let b = runs[1][i].as_ref().unwrap();
        assert_eq!(a, b, "problem {i}: 1 and 2 threads differ");
        let names: Vec<&str> = p.fingers.iter().map(String::as_str).collect();
        let single = grasp_core::GraspProblem::new(&hand, &p.points, &p.normals, &names, &p.grasp)
            .unwrap()
            .with_wrist_box(boxes[i])
            .with_approach(cone)
            .with_held_joints(&hand, &hold)
            .unwrap()
            .with_rest_posture(&hand, &rest)
            .unwrap();
        let s = solve(&hand, &single, &options, &Initial::default(), 40 + i as u64).unwrap();
        assert_eq!(&s, a, "problem {i}: batch and solve differ");
        assert!(a.feasible, "problem {i}: {}", a.reason(&hand, &options));
        assert!(boxes[i].violation(&a.wrist) <= 1e-5);
        assert!(cone.violation(&a.wrist) <= 1e-4);
        assert_eq!(a.joints[thumb_col], thumb);
        assert_eq!(a.joints[ring_col], 1.0);
    }
}

#[test]
fn own_fixed_wrist_replaces_the_shared_one_and_a_bad_one_stays_in_its_slot() {
    let hand = Hand::dlr_hand2();
    let (mut problems, wrists, _) = placed(&hand, &OFFSETS[..3]);
    problems[1].fixed_wrist = Some(wrists[1]);
    let mut nan = wrists[2];
    nan.translation.vector.x = f64::NAN;
    problems[2].fixed_wrist = Some(nan);
    let batch = BatchOptions {
        fixed_wrist: Some(wrists[0]),
        ..BatchOptions::default()
    };
    let out = solve_batch(&hand, &problems, &SolveOptions::default(), &batch).unwrap();
    assert_eq!(out[0].as_ref().unwrap().wrist, wrists[0]);
    assert_eq!(out[1].as_ref().unwrap().wrist, wrists[1]);
    assert!(
        matches!(out[2], Err(Error::NonFinite { .. })),
        "{:?}",
        out[2]
    );
}

#[test]
fn bad_shared_constraints_are_the_outer_error() {
    let hand = Hand::dlr_hand2();
    let (problems, _, _) = placed(&hand, &OFFSETS[..1]);
    let options = SolveOptions::default();
    let run = |batch: &BatchOptions<'_>| solve_batch(&hand, &problems, &options, batch);
    let unknown = [("no_such_joint", 0.0)];
    let outside = [("thumb_abduction", 3.0)];
    assert!(matches!(
        run(&BatchOptions {
            hold: &unknown,
            ..BatchOptions::default()
        }),
        Err(Error::UnknownName { .. })
    ));
    assert!(matches!(
        run(&BatchOptions {
            rest: &outside,
            ..BatchOptions::default()
        }),
        Err(Error::InvalidOption { option: "rest", .. })
    ));
    let mut nan = Isometry3::identity();
    nan.translation.vector.z = f64::NAN;
    assert!(matches!(
        run(&BatchOptions {
            fixed_wrist: Some(nan),
            ..BatchOptions::default()
        }),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        run(&BatchOptions {
            threads: Some(0),
            ..BatchOptions::default()
        }),
        Err(Error::InvalidOption {
            option: "threads",
            ..
        })
    ));
}

#[test]
fn batch_into_reuses_the_callers_buffer_and_matches_the_batch() {
    let hand = Hand::dlr_hand2();
    let (problems, _, _) = placed(&hand, &OFFSETS);
    let options = SolveOptions::default();
    let batch = BatchOptions {
        threads: Some(2),
        ..BatchOptions::default()
    };
    let expected = solve_batch(&hand, &problems, &options, &batch).unwrap();
    // A stale result in the buffer is cleared, and the reserved buffer is the one filled.
    let mut out = Vec::with_capacity(problems.len());
    out.push(Err(Error::Cancelled));
    let buffer = out.as_ptr();
    solve_batch_into(&hand, &problems, &options, &batch, &mut out).unwrap();
    assert_eq!(out.as_ptr(), buffer);
    assert_eq!(out.len(), problems.len());
    for (a, b) in out.iter().zip(&expected) {
        let (a, b) = (a.as_ref().unwrap(), b.as_ref().unwrap());
        assert_eq!(a.wrist, b.wrist);
        assert_eq!(a.dofs, b.dofs);
    }
}
