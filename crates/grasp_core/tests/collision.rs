//! Collision checking and avoidance on simple shapes with known answers.
#![allow(clippy::unwrap_used)]

use std::sync::Arc;

use grasp_core::collision::{
    check_collisions, CollisionOther, CollisionScene, CollisionSettings, HandCollision, ObjectMesh,
    Obstacle,
};
use grasp_core::{generate, solve, GraspProblem, GraspType, Hand, Initial, SolveOptions};
use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// An axis-aligned box mesh with half sizes `h`, centred on its frame, outward winding.
fn box_mesh(name: &str, h: Vector3<f64>) -> ObjectMesh {
    let v: Vec<Vector3<f64>> = (0..8)
        .map(|i| {
            Vector3::new(
                if i & 1 == 0 { -h.x } else { h.x },
                if i & 2 == 0 { -h.y } else { h.y },
                if i & 4 == 0 { -h.z } else { h.z },
            )
        })
        .collect();
    let t = vec![
        [0, 2, 1],
        [1, 2, 3], // z-
        [4, 5, 6],
        [5, 7, 6], // z+
        [0, 1, 4],
        [1, 5, 4], // y-
        [2, 6, 3],
        [3, 6, 7], // y+
        [0, 4, 2],
        [2, 4, 6], // x-
        [1, 3, 5],
        [3, 7, 5], // x+
    ];
    ObjectMesh::new(name, &v, &t).unwrap()
}

fn scene(hand: &Hand, obstacles: Vec<Obstacle>, avoid: bool) -> Arc<CollisionScene> {
    let model = Arc::new(HandCollision::new(hand).unwrap());
    let settings = CollisionSettings {
        avoid,
        ..CollisionSettings::default()
    };
    Arc::new(CollisionScene::new(hand, model, obstacles, settings).unwrap())
}

#[test]
fn box_mesh_is_closed_and_oriented() {
    let b = box_mesh("b", Vector3::new(0.01, 0.02, 0.03));
    assert!(b.is_oriented());
    let (d_in, _) = b.signed_distance(&Isometry3::identity(), &Vector3::zeros());
    assert!((d_in + 0.01).abs() < 1e-12, "{d_in}");
    let (d_out, _) = b.signed_distance(&Isometry3::identity(), &Vector3::new(0.05, 0.0, 0.0));
    assert!((d_out - 0.04).abs() < 1e-12, "{d_out}");
}

#[test]
fn builtin_hand_has_urdf_geometry_and_no_self_collision_at_mid_range() {
    let hand = Hand::dlr_hand2();
    let model = HandCollision::new(&hand).unwrap();
    assert!(!model.uses_fallback(), "{:?}", model.notes());
    assert!(model.shapes().len() >= 20);
    let sc = scene(&hand, Vec::new(), false);
    let report = check_collisions(
        &hand,
        &sc,
        &Isometry3::identity(),
        &hand.mid_configuration(),
        &[],
    )
    .unwrap();
    assert!(report.collision_free(), "{:?}", report.hits);
}

#[test]
fn a_box_far_away_is_no_collision_and_a_box_through_a_finger_is() {
    let hand = Hand::dlr_hand2();
    let q = hand.mid_configuration();
    let poses = hand.link_poses(&q).unwrap();
    let index = &hand.fingers()[hand.finger_index("index").unwrap()];
    let tip = poses[index.link] * Point3::from(index.spec.segment_end);
    let mesh = Arc::new(box_mesh("block", Vector3::new(0.01, 0.01, 0.01)));
    let far = Obstacle {
        mesh: Arc::clone(&mesh),
        pose: Isometry3::translation(1.0, 1.0, 1.0),
    };
    let report = check_collisions(
        &hand,
        &scene(&hand, vec![far], false),
        &Isometry3::identity(),
        &q,
        &[],
    )
    .unwrap();
    assert!(report.collision_free(), "{:?}", report.hits);

    let through = Obstacle {
        mesh,
        pose: Isometry3::from_parts(Translation3::from(tip.coords), UnitQuaternion::identity()),
    };
    let report = check_collisions(
        &hand,
        &scene(&hand, vec![through], false),
        &Isometry3::identity(),
        &q,
        &[],
    )
    .unwrap();
    let hit = report
        .hits
        .iter()
        .find(|h| h.link == index.link && h.other == CollisionOther::Object(0))
        .unwrap_or_else(|| panic!("index distal link not reported: {:?}", report.hits));
    // The tip sphere centre sits at the box centre: it is at least 1 cm deep.
    assert!(hit.depth >= 0.0099, "{}", hit.depth);
}

#[test]
fn a_touching_contact_is_not_a_collision() {
    // A precision contact on a plate's top face: the fingertip touches it.
    let hand = Hand::dlr_hand2();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let index = hand.finger_index("index").unwrap();
    let generated =
        generate::reachable(&hand, &[index], &[GraspType::Precision], &mut rng).unwrap();
    let p = Vector3::from(generated.points[0]);
    let n = Vector3::from(generated.normals[0]);
    let problem = GraspProblem::new(
        &hand,
        &[generated.points[0]],
        &[generated.normals[0]],
        &["index"],
        &[GraspType::Precision],
    )
    .unwrap();
    // A 4 mm plate below the surface point, its top face through p, normal n.
    let rot = Rotation3::rotation_between(&Vector3::z(), &n).unwrap_or_else(Rotation3::identity);
    let pose = Isometry3::from_parts(
        Translation3::from(p - n * 0.002),
        UnitQuaternion::from_rotation_matrix(&rot),
    );
    let plate = Obstacle {
        mesh: Arc::new(box_mesh("plate", Vector3::new(0.01, 0.01, 0.002))),
        pose,
    };
    let sc = scene(&hand, vec![plate], false);
    let report = check_collisions(
        &hand,
        &sc,
        &generated.wrist,
        &generated.dofs,
        problem.contacts(),
    )
    .unwrap();
    let tip_link = hand.fingers()[index].link;
    assert!(
        report.hits.iter().all(|h| h.link != tip_link),
        "the intended contact was reported: {:?}",
        report.hits
    );
    let sol = solve(
        &hand,
        &problem.with_collision_scene(sc),
        &SolveOptions::default(),
        &Initial::default(),
        0,
    )
    .unwrap();
    assert!(sol.collisions.is_some());
}

/// Counts, over seeds, verified answers that are also collision-free, with and
/// without avoidance, for a precision contact on a large plate.
fn plate_rates(avoid: bool, count: u64) -> (usize, usize) {
    let hand = Hand::dlr_hand2();
    let index = hand.finger_index("index").unwrap();
    let thumb = hand.finger_index("thumb").unwrap();
    let (mut verified, mut free) = (0, 0);
    for seed in 0..count {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let g = generate::reachable(
            &hand,
            &[thumb, index],
            &[GraspType::Precision, GraspType::Precision],
            &mut rng,
        )
        .unwrap();
        let p = Vector3::from(g.points[1]);
        let n = Vector3::from(g.normals[1]);
        let rot =
            Rotation3::rotation_between(&Vector3::z(), &n).unwrap_or_else(Rotation3::identity);
        // A plate under the index contact, 6 cm wide.
        let plate = Obstacle {
            mesh: Arc::new(box_mesh("plate", Vector3::new(0.03, 0.03, 0.002))),
            pose: Isometry3::from_parts(
                Translation3::from(p - n * 0.002),
                UnitQuaternion::from_rotation_matrix(&rot),
            ),
        };
        let problem = GraspProblem::new(
            &hand,
            &g.points,
            &g.normals,
            &["thumb", "index"],
            &[GraspType::Precision, GraspType::Precision],
        )
        .unwrap()
        .with_collision_scene(scene(&hand, vec![plate], avoid));
        let sol = solve(
            &hand,
            &problem,
            &SolveOptions::default(),
            &Initial::default(),
            seed,
        )
        .unwrap();
        if sol.feasible {
            verified += 1;
            if sol.collisions.as_ref().unwrap().collision_free() {
                free += 1;
            }
        }
    }
    (verified, free)
}

#[test]
fn avoidance_finds_collision_free_answers_more_often() {
    let (v_plain, f_plain) = plate_rates(false, 30);
    let (v_avoid, f_avoid) = plate_rates(true, 30);
    eprintln!("plain: {f_plain}/{v_plain} free; avoid: {f_avoid}/{v_avoid} free");
    assert!(
        v_avoid >= 27,
        "avoidance lost verified answers: {v_avoid}/30"
    );
    assert!(f_avoid >= f_plain, "avoid {f_avoid} < plain {f_plain}");
    assert!(
        f_avoid * 10 >= v_avoid * 8,
        "avoid: only {f_avoid}/{v_avoid} collision-free"
    );
}
