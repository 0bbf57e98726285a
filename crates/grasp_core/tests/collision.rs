//! Collision checking and avoidance on simple shapes with known answers.
#![allow(clippy::unwrap_used)]

mod common;

use std::sync::{Arc, OnceLock};

use grasp_core::collision::{
    check_collisions, read_mesh_file, CollisionDepth, CollisionOther, CollisionScene,
    CollisionSettings, HandCollision, ObjectMesh, Obstacle, ShapeKind,
};
use grasp_core::{generate, solve, GraspProblem, GraspType, Hand, Initial, SolveOptions};
use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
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

/// A one-finger hand whose distal link carries a fixed fingertip link `tip`,
/// a 1 cm sphere centred at (0.04, 0, 0) m at q = 0 (as the Allegro's
/// `link_*_tip` links hang from its distal links).
fn tipped_hand() -> Hand {
    let urdf = r#"<robot name="tipped">
      <link name="palm"><collision><geometry><box size="0.01 0.01 0.01"/></geometry></collision></link>
      <link name="distal"><collision><origin xyz="0.01 0 0"/>
        <geometry><box size="0.02 0.008 0.008"/></geometry></collision></link>
      <link name="tip"><collision><geometry><sphere radius="0.01"/></geometry></collision></link>
      <joint name="j" type="revolute"><parent link="palm"/><child link="distal"/>
        <origin xyz="0.01 0 0"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="fix" type="fixed"><parent link="distal"/><child link="tip"/>
        <origin xyz="0.03 0 0"/></joint>
    </robot>"#;
    let spec = grasp_core::FingerSpec::new(
        "f",
        "distal",
        Vector3::zeros(),
        Vector3::new(0.03, 0.0, 0.0),
        Vector3::y(),
        0.01,
    );
    Hand::from_urdf_str(urdf, vec![spec]).unwrap()
}

/// A fingertip on a link of its own, fixed to the finger's distal link (as the
/// Allegro's `link_*_tip`): its contact region is the intended contact too.
#[test]
fn a_contact_on_a_fixed_fingertip_link_is_not_a_collision() {
    let hand = tipped_hand();
    let link = |name: &str| hand.links().iter().position(|l| l.name == name).unwrap();
    let (palm, distal, tip) = (link("palm"), link("distal"), link("tip"));
    let model = HandCollision::new(&hand).unwrap();
    assert!(model.same_body(distal, tip) && model.same_body(tip, distal));
    assert!(!model.same_body(palm, distal) && !model.same_body(palm, tip));
    // q = 0: the tip sphere's centre at (0.04, 0, 0), its pad side at y = 0.01.
    // A plate whose lower face (y = 0.008) is 2 mm into the sphere, touching
    // nothing else.
    let plate = Obstacle {
        mesh: Arc::new(box_mesh("plate", Vector3::new(0.01, 0.002, 0.01))),
        pose: Isometry3::translation(0.04, 0.01, 0.0),
    };
    let sc = scene(&hand, vec![plate], false);
    let problem = GraspProblem::new(
        &hand,
        &[[0.04, 0.01, 0.0]],
        &[[0.0, -1.0, 0.0]],
        &["f"],
        &[GraspType::Precision],
    )
    .unwrap();
    let wrist = Isometry3::identity();
    let with_contact = check_collisions(&hand, &sc, &wrist, &[0.0], problem.contacts()).unwrap();
    assert!(
        with_contact.collision_free(),
        "the intended contact was reported: {:?}",
        with_contact.hits
    );
    let without = check_collisions(&hand, &sc, &wrist, &[0.0], &[]).unwrap();
    let hit = without
        .hits
        .iter()
        .find(|h| h.link == tip)
        .unwrap_or_else(|| panic!("the tip's 2 mm penetration was missed: {:?}", without.hits));
    assert!((hit.depth - 0.002).abs() < 2e-4, "{}", hit.depth);
}

/// The DOF of the fingers that carry no contact: at mid range in a plain
/// solve, at zero clamped into their limits in one that avoids collisions
/// (straight fingers), at the rest posture when one is given, in either.
#[test]
fn unused_fingers_are_straight_when_avoiding_collisions() {
    let hand = Hand::dlr_hand2();
    let thumb = hand.finger_index("thumb").unwrap();
    let index = hand.finger_index("index").unwrap();
    let grasps = [GraspType::Pinch, GraspType::Pinch];
    let g = generate::reachable(
        &hand,
        &[thumb, index],
        &grasps,
        &mut ChaCha8Rng::seed_from_u64(5),
    )
    .unwrap();
    // A box far from the hand: nothing to avoid, so only the posture differs.
    let far = Obstacle {
        mesh: Arc::new(box_mesh("far", Vector3::new(0.01, 0.01, 0.01))),
        pose: Isometry3::translation(5.0, 0.0, 0.0),
    };
    let idle: Vec<usize> = hand
        .dof_names()
        .iter()
        .enumerate()
        .filter(|(_, n)| n.starts_with("middle") || n.starts_with("ring"))
        .map(|(d, _)| d)
        .collect();
    assert_eq!(idle.len(), 6);
    let rest = [("middle_proximal_flexion", 0.3), ("ring_abduction", -0.1)];
    let mid = hand.mid_configuration();
    for (avoid, with_rest) in [(false, false), (true, false), (false, true), (true, true)] {
        let mut problem =
            GraspProblem::new(&hand, &g.points, &g.normals, &["thumb", "index"], &grasps)
                .unwrap()
                .with_collision_scene(scene(&hand, vec![far.clone()], avoid));
        if with_rest {
            problem = problem.with_rest_posture(&hand, &rest).unwrap();
        }
        let sol = solve(
            &hand,
            &problem,
            &SolveOptions::default(),
            &Initial::default(),
            0,
        )
        .unwrap();
        assert!(sol.feasible, "avoid {avoid}, rest {with_rest}");
        for &d in &idle {
            let name = hand.dof_names()[d];
            let named = rest.iter().find(|(n, _)| *n == name).map(|&(_, v)| v);
            let expected = match (with_rest, named) {
                (true, Some(v)) => v,
                (false, _) if avoid => {
                    let dof = &hand.dofs()[d];
                    0.0_f64.clamp(dof.lower, dof.upper)
                }
                _ => mid[d],
            };
            // Held, not solved for: the very value.
            assert_eq!(
                sol.dofs[d].to_bits(),
                expected.to_bits(),
                "{name} = {}, not {expected}: avoid {avoid}, rest {with_rest}",
                sol.dofs[d]
            );
        }
    }
}

#[test]
fn starts_colliding_deeply_are_not_repaired_and_end_the_solve() {
    // A reachable pinch inside a 30 cm box: every verified start has the hand
    // deep in it (far beyond the 12 mm below which starts are repaired).
    let hand = Hand::dlr_hand2();
    let grasps = [GraspType::Pinch, GraspType::Pinch];
    let g =
        generate::reachable(&hand, &[0, 1], &grasps, &mut ChaCha8Rng::seed_from_u64(3)).unwrap();
    let centre = (Vector3::from(g.points[0]) + Vector3::from(g.points[1])) / 2.0;
    let engulfing = Obstacle {
        mesh: Arc::new(box_mesh("engulfing", Vector3::repeat(0.15))),
        pose: Isometry3::translation(centre.x, centre.y, centre.z),
    };
    let names: Vec<&str> = g.fingers.iter().map(|&f| hand.finger_names()[f]).collect();
    let problem = GraspProblem::new(&hand, &g.points, &g.normals, &names, &grasps)
        .unwrap()
        .with_collision_scene(scene(&hand, vec![engulfing], true));
    let options = SolveOptions {
        max_restarts: 200,
        ..SolveOptions::default()
    };
    let sol = solve(&hand, &problem, &options, &Initial::default(), 0).unwrap();
    assert!(sol.feasible, "{}", sol.reason(&hand, &options));
    let report = sol.collisions.as_ref().unwrap();
    assert!(report.max_depth() > 0.012, "{}", report.max_depth());
    // It ends once 32 verified starts collided (not after all 201), and no
    // repair ended it sooner: each of those starts was too deep to repair.
    let starts = sol.restarts + 1;
    assert!((32..=64).contains(&starts), "{starts} starts");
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
        // The answer's report is that of a fresh check of the answer (the
        // solve hands on the report of a check it made while searching).
        let fresh = check_collisions(
            &hand,
            problem.collision_scene().unwrap(),
            &sol.wrist,
            &sol.dofs,
            problem.contacts(),
        )
        .unwrap();
        assert_eq!(sol.collisions.as_ref(), Some(&fresh), "seed {seed}");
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

// The distance grid ---------------------------------------------------------------------------

/// YCB scans the grid is tested on (16k triangles each).
const YCB: [&str; 3] = ["025_mug", "040_large_marker", "026_sponge"];

/// The YCB meshes, loaded once; empty without the shared assets.
fn ycb_meshes() -> &'static [Arc<ObjectMesh>] {
    static MESHES: OnceLock<Vec<Arc<ObjectMesh>>> = OnceLock::new();
    MESHES.get_or_init(|| {
        let Some(shared) = common::shared_dir() else {
            return Vec::new();
        };
        YCB.iter()
            .map(|name| {
                let path = shared
                    .join("assets/objects/ycb")
                    .join(name)
                    .join("textured.obj");
                let (v, t) = read_mesh_file(&path, &Vector3::new(1.0, 1.0, 1.0)).unwrap();
                Arc::new(ObjectMesh::new(name, &v, &t).unwrap())
            })
            .collect()
    })
}

#[test]
fn grid_bounds_are_exact_enough_on_a_box() {
    let b = box_mesh("b", Vector3::new(0.02, 0.03, 0.04));
    let h = b.grid_spacing();
    let x = Isometry3::translation(0.1, -0.2, 0.3);
    for p in [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.019, 0.0, 0.0),
        Vector3::new(0.0, 0.0305, 0.0),
        Vector3::new(0.025, 0.01, -0.01),
        Vector3::new(0.2, 0.0, 0.0),
    ] {
        let p_w = x * Point3::from(p);
        let (sd, _) = b.signed_distance(&x, &p_w.coords);
        let (lo, hi) = b.distance_bounds(&x, &p_w.coords);
        assert!(lo <= sd && sd <= hi, "{p:?}: {lo} <= {sd} <= {hi}");
        if sd.abs() < 0.1 * h {
            assert!(hi - lo <= 2.0 * 3f64.sqrt() * h, "{p:?}: {lo}..{hi}, h {h}");
        }
    }
}

/// A box with one face missing joins its inside to its outside: the grid must
/// not label the inside by a test made outside. Inside the box its bounds hold
/// what the exact query says (parry's pseudo-normals call it inside; above the
/// open face they do too, which no grid label could follow).
#[test]
fn grid_bounds_hold_in_a_box_with_an_open_face() {
    let closed = box_mesh("b", Vector3::new(0.05, 0.05, 0.05));
    let v: Vec<Vector3<f64>> = closed
        .trimesh()
        .vertices()
        .iter()
        .map(|p| Vector3::new(p.x, p.y, p.z))
        .collect();
    // Drop the two z+ triangles.
    let t: Vec<[u32; 3]> = closed
        .trimesh()
        .indices()
        .iter()
        .copied()
        .filter(|tri| !tri.iter().all(|&i| v[i as usize].z > 0.0))
        .collect();
    assert_eq!(t.len(), 10);
    let open = ObjectMesh::new("open", &v, &t).unwrap();
    let x = Isometry3::identity();
    for p in [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.01, -0.02, -0.03),
        Vector3::new(0.0, 0.0, 0.04),
    ] {
        let (sd, _) = open.signed_distance(&x, &p);
        let (lo, hi) = open.distance_bounds(&x, &p);
        assert!(lo <= sd && sd <= hi, "{p:?}: {lo} <= {sd} <= {hi}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// Anywhere around a YCB scan, and near its surface in particular, the
    /// grid's bounds hold parry's exact signed distance; within a tenth of a
    /// spacing of the surface they are at most 2√3 spacings apart.
    #[test]
    fn grid_bounds_hold_the_exact_signed_distance_on_ycb_scans(
        which in 0usize..3,
        vertex in 0usize..100_000,
        offset in prop::array::uniform3(-0.01f64..0.01),
        scale in prop_oneof![Just(0.02), Just(0.2), Just(1.0)],
        far in prop::array::uniform3(0.0f64..1.0),
    ) {
        let meshes = ycb_meshes();
        if meshes.is_empty() {
            // Without the shared assets there is nothing to test, as in the
            // tests above (a rejected case would abort the run instead).
            return Ok(());
        }
        let mesh = &meshes[which];
        let x_wo = Isometry3::from_parts(
            Translation3::new(0.3, -0.1, 0.05),
            UnitQuaternion::from_euler_angles(0.3, -0.7, 1.1),
        );
        let vertices = mesh.trimesh().vertices();
        let v = vertices[vertex % vertices.len()];
        let near = Vector3::new(v.x, v.y, v.z) + Vector3::from(offset) * scale;
        let bb = mesh.trimesh().local_aabb();
        let (lo, hi) = (Vector3::new(bb.mins.x, bb.mins.y, bb.mins.z), Vector3::new(bb.maxs.x, bb.maxs.y, bb.maxs.z));
        let across = lo - Vector3::repeat(0.02) + (hi - lo + Vector3::repeat(0.04)).component_mul(&Vector3::from(far));
        let h = mesh.grid_spacing();
        for p_o in [near, across] {
            let p_w = (x_wo * Point3::from(p_o)).coords;
            let (sd, _) = mesh.signed_distance(&x_wo, &p_w);
            let (lower, upper) = mesh.distance_bounds(&x_wo, &p_w);
            prop_assert!(lower <= sd && sd <= upper, "{}: {lower} <= {sd} <= {upper}", mesh.name());
            if sd.abs() < 0.1 * h {
                prop_assert!(upper - lower <= 2.0 * 3f64.sqrt() * h, "{}: {lower}..{upper}", mesh.name());
            }
        }
    }
}

/// Points of a hand shape's volume in its frame (m): a lattice through a box,
/// a cylinder, a sphere or a capsule, with the surface (shrunk by 0.1 %) and
/// the centre; for a convex hull, points between its vertices and centroid.
fn volume_points(kind: &ShapeKind) -> Vec<Vector3<f64>> {
    let steps = [-1.0, -0.5, 0.0, 0.5, 1.0].map(|t: f64| 0.999 * t);
    let mut out = Vec::new();
    for &a in &steps {
        for &b in &steps {
            for &c in &steps {
                match kind {
                    ShapeKind::Box { size } => {
                        out.push(Vector3::new(a, b, c).component_mul(&(size * 0.5)));
                    }
                    ShapeKind::Sphere { radius } if a * a + b * b + c * c <= 1.0 => {
                        out.push(Vector3::new(a, b, c) * *radius);
                    }
                    ShapeKind::Cylinder { radius, length } if a * a + b * b <= 1.0 => {
                        out.push(Vector3::new(a * radius, b * radius, c * 0.5 * length));
                    }
                    ShapeKind::Capsule { a: p, b: q, radius } if a * a + b * b + c * c <= 1.0 => {
                        for t in [0.0, 0.5, 1.0] {
                            out.push(p + (q - p) * t + Vector3::new(a, b, c) * *radius);
                        }
                    }
                    _ => {}
                }
            }
        }
    }
    if let ShapeKind::Convex { vertices, .. } = kind {
        // Hull vertices (at most 64, evenly picked), each shrunk 0.1 % and 50 %
        // towards the centroid, and the centroid: all inside the convex hull.
        let centroid = vertices.iter().sum::<Vector3<f64>>() / vertices.len().max(1) as f64;
        let step = vertices.len().div_ceil(64).max(1);
        for v in vertices.iter().step_by(step) {
            out.push(centroid + (v - centroid) * 0.999);
            out.push(centroid + (v - centroid) * 0.5);
        }
        out.push(centroid);
    }
    out
}

/// An independent re-check of the fast check on the YCB scans: hands placed at
/// random across each object (itself placed off the world origin); wherever a point of a link's volume is deeper
/// in the object than the tolerance (by parry's exact signed distance), the
/// check must report that link; and a configuration it calls collision-free
/// has no such point.
#[test]
fn the_grid_check_misses_no_penetration_deeper_than_the_tolerance() {
    let meshes = ycb_meshes();
    if meshes.is_empty() {
        eprintln!("skipped: no shared assets");
        return;
    }
    let (colliding, free, missed) = lattice_recheck(&Hand::dlr_hand2(), meshes, 60, 7, 0.0);
    eprintln!(
        "random placements: {colliding} colliding, {free} free; deepest unreported {:.3} mm",
        missed * 1e3
    );
    assert!(
        colliding > 10 && free > 10,
        "{colliding} colliding, {free} free"
    );
}

/// How much deeper than the tolerance a convex-hull penetration may go unreported
/// (m): the check misses some slightly deeper ones (measured, seed 9: a LEAP
/// fingertip hull 1.12 mm deep in the marker, unreported; the Ability's deepest
/// unreported point 0.004 mm); this is that excess, rounded up, so growth shows.
const HULL_SLACK: f64 = 0.15e-3;

/// The same re-check on the hands whose links are convex hulls of their URDF
/// meshes (LEAP: boxes and fingertip hulls; Ability: hulls only), with
/// `HULL_SLACK`.
#[test]
fn the_grid_check_misses_no_penetration_of_hull_based_hands() {
    let meshes = ycb_meshes();
    if meshes.is_empty() {
        eprintln!("skipped: no shared assets");
        return;
    }
    for stem in ["leap", "ability"] {
        let hand = common::third_party(stem).unwrap();
        let (colliding, free, missed) = lattice_recheck(&hand, meshes, 30, 9, HULL_SLACK);
        eprintln!(
            "{stem} random placements: {colliding} colliding, {free} free; deepest unreported {:.3} mm",
            missed * 1e3
        );
        assert!(
            colliding > 5 && free > 5,
            "{stem}: {colliding} colliding, {free} free"
        );
    }
}

/// Places `hand` at `count` random configurations across each of `meshes` and
/// asserts that every link with a volume point deeper than the tolerance plus
/// `slack` is reported; returns (colliding, collision-free) placements and the
/// deepest volume point of a link not reported (m).
fn lattice_recheck(
    hand: &Hand,
    meshes: &[Arc<ObjectMesh>],
    count: usize,
    seed: u64,
    slack: f64,
) -> (usize, usize, f64) {
    let model = Arc::new(HandCollision::new(hand).unwrap());
    let settings = CollisionSettings {
        self_collision: false,
        ..CollisionSettings::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut colliding, mut free) = (0, 0);
    let mut worst_missed = f64::NEG_INFINITY;
    for mesh in meshes {
        // A placed object, so that a frame mix-up in the check shows.
        let x_wo = Isometry3::from_parts(
            Translation3::new(0.3, -0.2, 0.1),
            UnitQuaternion::from_scaled_axis(Vector3::new(0.4, -1.1, 0.7)),
        );
        let scene = CollisionScene::new(
            hand,
            Arc::clone(&model),
            vec![Obstacle {
                mesh: Arc::clone(mesh),
                pose: x_wo,
            }],
            settings,
        )
        .unwrap();
        let bb = mesh.trimesh().local_aabb();
        let centre = (x_wo * Point3::new(bb.center().x, bb.center().y, bb.center().z)).coords;
        for _ in 0..count {
            let (q, x_wh) = common::random_placement(&mut rng, hand, &centre);
            let report = check_collisions(hand, &scene, &x_wh, &q, &[]).unwrap();
            let poses = hand.link_poses(&q).unwrap();
            for shape in model.shapes() {
                let x_ws = x_wh * poses[shape.link] * shape.origin;
                let deepest = volume_points(&shape.kind)
                    .iter()
                    .map(|p| {
                        mesh.signed_distance(&x_wo, &(x_ws * Point3::from(*p)).coords)
                            .0
                    })
                    .fold(f64::INFINITY, f64::min);
                if deepest < -settings.tolerance - slack {
                    assert!(
                        report.hits.iter().any(|h| h.link == shape.link),
                        "{}: link {} is {:.2} mm deep, not reported: {:?}",
                        mesh.name(),
                        hand.links()[shape.link].name,
                        -deepest * 1e3,
                        report.hits
                    );
                }
                if !report.hits.iter().any(|h| h.link == shape.link) {
                    worst_missed = worst_missed.max(-deepest);
                }
            }
            if report.collision_free() {
                free += 1;
            } else {
                colliding += 1;
            }
        }
    }
    (colliding, free, worst_missed)
}

/// The scene of `hand` against `obstacles` (no avoidance, no self-collision)
/// reporting `depth`.
fn depth_scene(hand: &Hand, obstacles: Vec<Obstacle>, depth: CollisionDepth) -> CollisionScene {
    let model = Arc::new(HandCollision::new(hand).unwrap());
    let settings = CollisionSettings {
        self_collision: false,
        depth,
        ..CollisionSettings::default()
    };
    CollisionScene::new(hand, model, obstacles, settings).unwrap()
}

/// The tipped hand's palm (a 1 cm cube about the origin) with its corner
/// (-5, -5, -5) mm dipping 3-6 mm into a large tilted face: the deepest depth
/// is the dip (the box-triangle overlap along the face normal), while the
/// first is that of the sample sphere inscribed at the corner, which the
/// check finds before any triangle, well short of it; one hit either way.
#[test]
fn the_deepest_depth_of_a_corner_in_a_face_is_how_far_it_dips() {
    let hand = tipped_hand();
    let n = Vector3::new(1.0, 1.0, 1.0).normalize();
    let corner = 0.005 * 3f64.sqrt();
    for d in [0.003, 0.004, 0.005, 0.006] {
        // The slab's local +x face has outward normal n and its centre at the
        // foot of the plane n·x = −(corner − d); the rest of the hand lies at
        // n·x > 0.
        let rotation = UnitQuaternion::rotation_between(&Vector3::x(), &n).unwrap();
        let face = -(corner - d) * n;
        let slab = Obstacle {
            mesh: Arc::new(box_mesh("slab", Vector3::new(0.01, 0.05, 0.05))),
            pose: Isometry3::from_parts(Translation3::from(face - 0.01 * n), rotation),
        };
        let report = |depth| {
            let sc = depth_scene(&hand, vec![slab.clone()], depth);
            check_collisions(&hand, &sc, &Isometry3::identity(), &[0.0], &[]).unwrap()
        };
        let hit = |r: &grasp_core::collision::CollisionReport| {
            assert_eq!(r.hits.len(), 1, "{:?}", r.hits);
            assert_eq!(r.hits[0].link, 0, "the palm");
            r.hits[0].depth
        };
        let first = hit(&report(CollisionDepth::First));
        let deepest = hit(&report(CollisionDepth::Deepest));
        assert!(
            (deepest - d).abs() < 1e-9,
            "deepest {deepest} for a {d} m dip"
        );
        // The corner's inscribed sample sphere dips about 1.4 mm less.
        assert!(
            first > 1e-3 && first < d - 1e-3,
            "first {first} for a {d} m dip"
        );
    }
}

/// On the YCB scans, hands placed at random across each object: the deepest
/// depths name the same colliding links as the first ones, each at least as
/// deep, and some much deeper (why the option exists).
#[test]
fn deepest_depths_name_the_same_hits_and_are_no_shallower() {
    let meshes = ycb_meshes();
    if meshes.is_empty() {
        eprintln!("skipped: no shared assets");
        return;
    }
    let hand = Hand::dlr_hand2();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (mut hits, mut under_half) = (0, 0);
    for mesh in meshes {
        let obstacles = vec![Obstacle {
            mesh: Arc::clone(mesh),
            pose: Isometry3::identity(),
        }];
        let first = depth_scene(&hand, obstacles.clone(), CollisionDepth::First);
        let deepest = depth_scene(&hand, obstacles, CollisionDepth::Deepest);
        let bb = mesh.trimesh().local_aabb();
        let centre = Vector3::new(bb.center().x, bb.center().y, bb.center().z);
        for _ in 0..40 {
            let (q, x_wh) = common::random_placement(&mut rng, &hand, &centre);
            let a = check_collisions(&hand, &first, &x_wh, &q, &[]).unwrap();
            let b = check_collisions(&hand, &deepest, &x_wh, &q, &[]).unwrap();
            let names = |r: &grasp_core::collision::CollisionReport| {
                r.hits.iter().map(|h| (h.link, h.other)).collect::<Vec<_>>()
            };
            assert_eq!(names(&a), names(&b), "{}", mesh.name());
            for (x, y) in a.hits.iter().zip(&b.hits) {
                assert!(
                    y.depth >= x.depth,
                    "{}: {} < {}",
                    mesh.name(),
                    y.depth,
                    x.depth
                );
                hits += 1;
                under_half += usize::from(x.depth < 0.5 * y.depth);
            }
        }
    }
    eprintln!("{hits} hits, {under_half} with the first depth under half the deepest");
    assert!(
        hits > 50 && under_half > 0,
        "{hits} hits, {under_half} under half"
    );
}
