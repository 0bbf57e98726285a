//! Arbitrary bytes as URDF text: building a hand must return `Ok` or an
//! `Error`, never panic, hang or exhaust memory. Three builds per input: with no
//! finger, with a fixed finger spec on a link named `tip`, and with a finger on
//! the file's last link; a hand that builds is then exercised (forward
//! kinematics, a generated problem, a tiny solve whose feasible answer must
//! re-verify with every joint inside its limits).
#![no_main]

use grasp_core::generate::reachable;
use grasp_core::urdf::parse_urdf;
use grasp_core::{solve, verify, FingerSpec, GraspProblem, GraspType, Hand, Initial, SolveOptions};
use libfuzzer_sys::fuzz_target;
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn spec(link: &str) -> FingerSpec {
    FingerSpec::new(
        "f",
        link,
        Vector3::zeros(),
        Vector3::new(0.0, 0.0, 0.03),
        Vector3::x(),
        0.01,
    )
}

/// Exercises a hand that built: FK at mid range, a generated reachable
/// problem for finger 0 and a small solve.
fn exercise(hand: &Hand, seed: u64) {
    let q = hand.mid_configuration();
    let _ = hand.link_poses(&q);
    let _ = hand.joint_values(&q);
    if hand.fingers().is_empty() {
        return;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for grasp in [GraspType::Pinch, GraspType::Precision] {
        let Ok(g) = reachable(hand, &[0], &[grasp], &mut rng) else {
            continue;
        };
        let Ok(problem) = GraspProblem::new(hand, &g.points, &g.normals, &["f"], &[grasp]) else {
            continue;
        };
        let options = SolveOptions {
            max_restarts: 1,
            max_iterations: 20,
            stage_iterations: 10,
            max_stages: 2,
            ..SolveOptions::default()
        };
        let Ok(sol) = solve(hand, &problem, &options, &Initial::default(), seed) else {
            continue;
        };
        assert_eq!(sol.dofs.len(), hand.n_dofs());
        if sol.feasible {
            let v = verify(hand, &problem, &sol.wrist, &sol.dofs, &options);
            assert!(v.feasible(), "feasible solution does not re-verify: {v:?}");
            for (x, d) in sol.dofs.iter().zip(hand.dofs()) {
                assert!(
                    d.lower <= *x && *x <= d.upper,
                    "DOF {x} outside [{}, {}]",
                    d.lower,
                    d.upper
                );
            }
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let _ = Hand::from_urdf_str(&text, Vec::new());
    let _ = Hand::from_urdf_str(&text, vec![spec("tip")]);
    let Ok(robot) = parse_urdf(&text) else {
        return;
    };
    let Some(last) = robot.links.last() else {
        return;
    };
    if let Ok(hand) = Hand::from_urdf_str(&text, vec![spec(&last.name)]) {
        exercise(&hand, data.len() as u64);
    }
});
