//! Turning a two-contact start away from the obstacles.
//!
//! With two contacts the rigid fit of a start ([`crate::problem::initial::rigid_fit`])
//! is nearly free to turn about the line through the two contact targets
//! `c_0`, `c_1`: the points fix only that line, and a pinch's pads face
//! nearly opposite normals, along it. The fit's own choice of that turn knows
//! nothing of the object, and a start whose palm sits in the object rarely
//! ends collision-free. An avoiding solve therefore turns such a start to the
//! best of [`SIDE_TURNS`] turns `θ_k = 2πk / SIDE_TURNS` about the axis
//! `a = (c_1 − c_0) / |c_1 − c_0|` through `m = (c_0 + c_1) / 2`:
//!
//! ```text
//! X_WH(k) = T(m) R(a, θ_k) T(−m) X_WH,   k* = argmax_k  min_l  d⁻(X_WH(k) o_l)
//! ```
//!
//! with `o_l` the origin of link `l` in the hand frame at the start's joints
//! and `d⁻` the distance grid's lower bound on the signed distance to the
//! nearest obstacle (m, negative inside; constant time per point): the turn
//! whose deepest link origin is the least deep. `k = 0` (the fit itself) wins
//! ties.
//!
//! The number of turns and the score were chosen on measurements (docs/tuning.md,
//! "`SIDE_TURNS` = 8").

use nalgebra::{Isometry3, Point3, Unit, UnitQuaternion};

use crate::collision::CollisionScene;
use crate::model::hand::Hand;
use crate::problem::grasp_problem::GraspProblem;

/// Number of turns about the contact line tried (see the module docs).
pub(crate) const SIDE_TURNS: usize = 8;

/// The wrist pose `X_WH` of a two-contact start at DOF values `q` turned
/// about the line through the contact targets to the turn that keeps the
/// hand's link origins least deep in the obstacles of `scene` (module docs).
///
/// Returns `wrist` itself when the problem does not have exactly two contacts
/// or their targets coincide, when the scene has no obstacles, or when no
/// turn does strictly better.
pub(crate) fn turn_away(
    hand: &Hand,
    problem: &GraspProblem,
    scene: &CollisionScene,
    q: &[f64],
    wrist: &Isometry3<f64>,
) -> Isometry3<f64> {
    let [first, second] = problem.contacts.as_slice() else {
        return *wrist;
    };
    let (c0, c1) = (first.target, second.target);
    let Some(axis) = Unit::try_new(c1 - c0, f64::EPSILON * c0.norm().max(c1.norm()).max(1.0))
    else {
        return *wrist;
    };
    if scene.obstacles().is_empty() {
        return *wrist;
    }
    let Ok(poses) = hand.link_poses(q) else {
        return *wrist;
    };
    // The deepest link origin's lower signed-distance bound (m) at `x_wh`.
    let depth_score = |x_wh: &Isometry3<f64>| {
        poses
            .iter()
            .map(|x_hl| (x_wh * x_hl) * Point3::origin())
            .flat_map(|p_w| {
                scene
                    .obstacles()
                    .iter()
                    .map(move |o| o.mesh.distance_bounds(&o.pose, &p_w.coords).0)
            })
            .fold(f64::INFINITY, f64::min)
    };
    let mid = Point3::from((c0 + c1) / 2.0);
    let mut best = (*wrist, depth_score(wrist));
    for k in 1..SIDE_TURNS {
        let angle = std::f64::consts::TAU * k as f64 / SIDE_TURNS as f64;
        let turn =
            Isometry3::rotation_wrt_point(UnitQuaternion::from_axis_angle(&axis, angle), mid);
        let turned = turn * wrist;
        let score = depth_score(&turned);
        if score > best.1 {
            best = (turned, score);
        }
    }
    best.0
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::collision::test_shapes::thumb_index_pinch_with_box;

    /// A reachable thumb-index pinch of the DLR Hand II, the wrist and DOF
    /// values it was read off, and a box of half size 3 cm centred 6 cm from
    /// the contacts' midpoint towards that wrist, where its palm is.
    fn pinch_with_box_at_palm(hand: &Hand) -> (GraspProblem, Isometry3<f64>, Vec<f64>) {
        let (problem, g) = thumb_index_pinch_with_box(hand, 5, 0.03, |g| {
            let mid = (Vector3::from(g.points[0]) + Vector3::from(g.points[1])) / 2.0;
            mid + (g.wrist.translation.vector - mid).normalize() * 0.06
        });
        (problem, g.wrist, g.dofs)
    }

    #[test]
    fn a_start_with_its_palm_in_the_object_is_turned_out_about_the_contact_line() {
        let hand = Hand::dlr_hand2();
        let (problem, wrist, q) = pinch_with_box_at_palm(&hand);
        let scene = problem.collision.clone().unwrap();
        let score = |w: &Isometry3<f64>| {
            hand.link_poses(&q)
                .unwrap()
                .iter()
                .map(|x| {
                    let o = &scene.obstacles()[0];
                    o.mesh
                        .distance_bounds(&o.pose, &((w * x) * Point3::origin()).coords)
                        .0
                })
                .fold(f64::INFINITY, f64::min)
        };
        assert!(score(&wrist) < 0.0, "the palm starts in the box");
        let turned = turn_away(&hand, &problem, &scene, &q, &wrist);
        assert!(
            score(&turned) > 0.0,
            "every link origin out of the box after the turn: {}",
            score(&turned)
        );
        // A turn about the line through the targets: their distances to the
        // wrist origin are kept, and the wrist did move.
        for c in &problem.contacts {
            let before = (wrist.translation.vector - c.target).norm();
            let after = (turned.translation.vector - c.target).norm();
            assert!((before - after).abs() < 1e-12, "{before} vs {after}");
        }
        assert!((turned.translation.vector - wrist.translation.vector).norm() > 1e-3);
    }

    #[test]
    fn a_start_without_exactly_two_distinct_contacts_is_kept() {
        let hand = Hand::dlr_hand2();
        let (problem, wrist, q) = pinch_with_box_at_palm(&hand);
        let scene = problem.collision.clone().unwrap();
        // It is turned with its two contacts (the test above) ...
        assert_ne!(turn_away(&hand, &problem, &scene, &q, &wrist), wrist);
        // ... but not with one (no line to turn about), three, or two at one point.
        let mut one = problem.clone();
        one.contacts.truncate(1);
        let mut three = problem.clone();
        three.contacts.push(problem.contacts[0].clone());
        let mut same = problem.clone();
        same.contacts[1].target = same.contacts[0].target;
        for p in [one, three, same] {
            assert_eq!(turn_away(&hand, &p, &scene, &q, &wrist), wrist);
        }
    }
}
