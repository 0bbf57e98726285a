//! The full-hand collision check of the collision bench, for profilers and
//! for comparing reports between versions.
//!
//! * `check_cost run N [0|1]`: the check of the bench's plain (0) and avoided
//!   (1) answers, `N` times each (for `valgrind --tool=callgrind`, which counts
//!   instructions where wall time on a shared machine is noisy).
//! * `check_cost dump`: every hit (link, other, depth, point) of those two
//!   answers and of random hand placements across three YCB scans, with self
//!   collision and the pinch's contacts, one line per report.
//!
//! Needs the shared assets (`PINCHGRASP_SHARED`, default `../shared`).

#[path = "../tests/common/mod.rs"]
mod common;

use std::path::PathBuf;
use std::sync::Arc;

use grasp_core::collision::{
    check_collisions, read_mesh_file, CollisionReport, CollisionScene, CollisionSettings,
    HandCollision, ObjectMesh, Obstacle,
};
use grasp_core::{solve, Hand, Initial, SolveOptions};
use nalgebra::{Isometry3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn mesh(name: &str) -> ObjectMesh {
    let shared = std::env::var_os("PINCHGRASP_SHARED").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"),
        PathBuf::from,
    );
    let path = shared
        .join("assets/objects/ycb")
        .join(name)
        .join("textured.obj");
    let (v, t) = read_mesh_file(&path, &Vector3::new(1.0, 1.0, 1.0)).unwrap_or_else(|e| {
        eprintln!(
            "check_cost needs the shared assets (PINCHGRASP_SHARED): {}: {e}",
            path.display()
        );
        std::process::exit(2)
    });
    ObjectMesh::new(name, &v, &t).expect("the mesh loads")
}

fn scene(
    hand: &Hand,
    model: &Arc<HandCollision>,
    mesh: &Arc<ObjectMesh>,
    avoid: bool,
) -> Arc<CollisionScene> {
    let settings = CollisionSettings {
        avoid,
        ..CollisionSettings::default()
    };
    let obstacles = vec![Obstacle {
        mesh: Arc::clone(mesh),
        pose: Isometry3::identity(),
    }];
    Arc::new(CollisionScene::new(hand, Arc::clone(model), obstacles, settings).expect("scene"))
}

fn line(report: &CollisionReport) -> String {
    let hits: Vec<String> = report
        .hits
        .iter()
        .map(|h| {
            format!(
                "{}:{:?}:{:.12e}@{:.9},{:.9},{:.9}",
                h.link, h.other, h.depth, h.point.x, h.point.y, h.point.z
            )
        })
        .collect();
    if hits.is_empty() {
        "free".into()
    } else {
        hits.join(" ")
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let hand = Hand::dlr_hand2();
    let model = Arc::new(HandCollision::new(&hand).expect("collision model"));
    let mug = Arc::new(mesh("025_mug"));
    let options = SolveOptions::default();
    let plain =
        common::pinch_across(&hand, &mug).with_collision_scene(scene(&hand, &model, &mug, false));
    let avoid =
        common::pinch_across(&hand, &mug).with_collision_scene(scene(&hand, &model, &mug, true));
    let answers = [
        solve(&hand, &plain, &options, &Initial::default(), 0).expect("solve"),
        solve(&hand, &avoid, &options, &Initial::default(), 0).expect("solve"),
    ];
    let checked = scene(&hand, &model, &mug, false);
    match args.get(1).map(String::as_str) {
        Some("run") => {
            let n: usize = args.get(2).map_or(1000, |s| s.parse().expect("a count"));
            let only: Option<usize> = args.get(3).map(|s| s.parse().expect("0 or 1"));
            for (i, sol) in answers.iter().enumerate() {
                if only.is_some_and(|o| o != i) {
                    continue;
                }
                let mut hits = 0;
                for _ in 0..n {
                    let report =
                        check_collisions(&hand, &checked, &sol.wrist, &sol.dofs, plain.contacts())
                            .expect("check");
                    hits += report.hits.len();
                }
                println!("{} hits", hits / n.max(1));
            }
        }
        Some("dump") => {
            for sol in &answers {
                let report =
                    check_collisions(&hand, &checked, &sol.wrist, &sol.dofs, plain.contacts())
                        .expect("check");
                println!("answer {}", line(&report));
            }
            let mut rng = ChaCha8Rng::seed_from_u64(11);
            for name in ["025_mug", "040_large_marker", "026_sponge"] {
                let object = Arc::new(mesh(name));
                let sc = scene(&hand, &model, &object, false);
                let bb = object.trimesh().local_aabb();
                let centre = Vector3::new(bb.center().x, bb.center().y, bb.center().z);
                for i in 0..400 {
                    let (q, x_wh) = common::random_placement(&mut rng, &hand, &centre);
                    let report =
                        check_collisions(&hand, &sc, &x_wh, &q, plain.contacts()).expect("check");
                    println!("{name} {i} {}", line(&report));
                }
            }
        }
        _ => eprintln!("usage: check_cost run N | check_cost dump"),
    }
}
