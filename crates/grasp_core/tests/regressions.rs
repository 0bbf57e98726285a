//! Regression tests, one per bug found by fuzzing and property testing (issue
//! "Reliability"). Each test is named after the bug it guards and holds its
//! minimal reproducer; it fails (panics) until the bug is fixed.
#![allow(clippy::unwrap_used)]

use grasp_core::generate::reachable;
use grasp_core::{Error, FingerSpec, GraspProblem, GraspType, Hand, Initial, SolveOptions};
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// One revolute joint `j` from `palm` to `tip` with the given limits.
fn one_joint(lower: f64, upper: f64) -> String {
    format!(
        r#"<robot name="wide"><link name="palm"/><link name="tip"/>
<joint name="j" type="revolute"><parent link="palm"/><child link="tip"/><axis xyz="0 1 0"/>
<limit lower="{lower:e}" upper="{upper:e}" effort="1" velocity="1"/></joint></robot>"#
    )
}

fn tip_finger() -> FingerSpec {
    FingerSpec::new(
        "f",
        "tip",
        Vector3::zeros(),
        Vector3::new(0.0, 0.0, 0.03),
        Vector3::x(),
        0.01,
    )
}

/// Bug: `generate::reachable` panicked with "index out of bounds: the len is 0
/// but the index is 1" for a hand whose joint range is finite but wider than
/// `f64::MAX` (`upper - lower` overflows to inf): the random DOF values became
/// inf/NaN, `link_poses` refused them and `unwrap_or_default()` left an empty
/// pose list that was then indexed. Reached from Python as `InternalError` by
/// `generate_problem`. The hand loads, so either loading must refuse such
/// limits or generating must work.
#[test]
fn generate_reachable_overflowing_joint_range_index_out_of_bounds() {
    let hand = match Hand::from_urdf_str(&one_joint(-1e308, 1e308), vec![tip_finger()]) {
        Ok(hand) => hand,
        Err(Error::InvalidJointLimits { .. }) => return, // refusing at load is a fix too
        Err(other) => panic!("unexpected error {other}"),
    };
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for grasp in [GraspType::Pinch, GraspType::Precision] {
        let g = reachable(&hand, &[0], &[grasp], &mut rng).unwrap();
        assert!(g.dofs.iter().all(|q| q.is_finite()), "{:?}", g.dofs);
        assert!(g.points.iter().flatten().all(|v| v.is_finite()));
        let problem = GraspProblem::new(&hand, &g.points, &g.normals, &["f"], &[grasp]).unwrap();
        let sol = grasp_core::solve(
            &hand,
            &problem,
            &SolveOptions::default(),
            &Initial::default(),
            0,
        )
        .unwrap();
        assert!(
            sol.feasible,
            "{}",
            sol.reason(&hand, &SolveOptions::default())
        );
    }
}

/// Bug: `Hand::mid_configuration` computed `0.5 * (lower + upper)`, which
/// overflows to inf for limits such as `[1e308, 1.7e308]`; `link_poses` of the
/// mid configuration (Python `hand.link_poses()` with no arguments) then raised
/// `NonFinite` for a hand that loaded, and the solver's first start began at inf.
#[test]
fn mid_configuration_overflows_for_huge_limits() {
    let hand = match Hand::from_urdf_str(&one_joint(1e308, 1.7e308), vec![tip_finger()]) {
        Ok(hand) => hand,
        Err(Error::InvalidJointLimits { .. }) => return, // refusing at load is a fix too
        Err(other) => panic!("unexpected error {other}"),
    };
    let q = hand.mid_configuration();
    let d = &hand.dofs()[0];
    assert!(
        q[0].is_finite() && d.lower <= q[0] && q[0] <= d.upper,
        "mid {:e} outside [{:e}, {:e}]",
        q[0],
        d.lower,
        d.upper
    );
    hand.link_poses(&q).unwrap();
}

/// Bug: `solve` discarded a start that verified and returned an earlier,
/// unverified candidate labelled `Termination::Verified` (so
/// `feasible == false` while `termination.was_successful()`; Python:
/// `sol.termination == "verified"`, `sol.feasible == False`, reason "... stopped:
/// verified"). The best candidate is replaced only when `found.violation <
/// best.violation`, and `Verification::violation` is 0 for some infeasible
/// configurations: here `pad · n == pad_max_dot` exactly (the pad check is
/// strict, `pad_dot < pad_max_dot`), likewise a NaN error, which `f64::max`
/// drops. A later start that verifies also has violation 0, is "not better",
/// and is thrown away. Found by the `solve` fuzz target with `pad_max_dot = -1`,
/// which [`SolveOptions::validate`] now refuses (`pad · n < −1` never holds in
/// exact arithmetic); this reproducer keeps the bound as tight as it may be.
#[test]
fn solve_discards_verified_start_and_reports_infeasible_as_verified() {
    let hand = Hand::dlr_hand2();
    let index = hand.finger_index("index").unwrap();
    let refused = SolveOptions {
        pad_max_dot: -1.0,
        ..SolveOptions::default()
    };
    assert!(refused.validate().is_err());
    let options = SolveOptions {
        pad_max_dot: -0.9999,
        max_restarts: 2,
        ..SolveOptions::default()
    };
    for seed in [76, 81, 134, 230] {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let g = reachable(&hand, &[index], &[GraspType::Pinch], &mut rng).unwrap();
        let problem = GraspProblem::new(
            &hand,
            &g.points,
            &g.normals,
            &["index"],
            &[GraspType::Pinch],
        )
        .unwrap();
        let sol = grasp_core::solve(&hand, &problem, &options, &Initial::default(), seed).unwrap();
        let reason = sol.reason(&hand, &options);
        assert_eq!(
            sol.feasible,
            sol.termination.was_successful(),
            "seed {seed}: feasible {} but termination {:?}: {reason}",
            sol.feasible,
            sol.termination
        );
        // The pad must face the surface within 0.8° of straight on: whether a start
        // gets there varies; what must hold either way is the consistency above
        // and, when infeasible, a reason that names the pad.
        assert!(
            sol.feasible || reason.contains("pad.n"),
            "seed {seed}: {reason}"
        );
    }
}
