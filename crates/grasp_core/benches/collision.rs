//! Criterion benchmarks of collisions with the DLR Hand II against a
//! 16 384-triangle mesh: the full-hand check (every link against the object
//! through its BVH, and non-adjacent links against each other), and a
//! thumb-index pinch solved plainly and with avoidance. The object is the YCB
//! mug scan when `../shared` is present, else a sphere of the same triangle
//! count. `cargo bench -p grasp_core --bench collision`.

#[path = "../tests/common/mod.rs"]
mod common;

use std::path::PathBuf;
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion};
use grasp_core::collision::{
    check_collisions, read_mesh_file, CollisionScene, CollisionSettings, HandCollision, ObjectMesh,
    Obstacle,
};
use grasp_core::{solve, Hand, Initial, SolveOptions};
use nalgebra::{Isometry3, Vector3};

/// A UV sphere of radius `r` (m) with `2 · n · (n − 1)` triangles, outward winding.
fn sphere(r: f64, n: u32) -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
    let mut v = vec![Vector3::new(0.0, 0.0, r)];
    for i in 1..n {
        let theta = std::f64::consts::PI * f64::from(i) / f64::from(n);
        for j in 0..n {
            let phi = std::f64::consts::TAU * f64::from(j) / f64::from(n);
            v.push(
                r * Vector3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                ),
            );
        }
    }
    v.push(Vector3::new(0.0, 0.0, -r));
    let ring = |i: u32, j: u32| 1 + (i - 1) * n + j % n;
    let last = u32::try_from(v.len() - 1).unwrap_or(u32::MAX);
    let mut t = Vec::new();
    for j in 0..n {
        t.push([0, ring(1, j), ring(1, j + 1)]);
        t.push([last, ring(n - 1, j + 1), ring(n - 1, j)]);
    }
    for i in 1..n - 1 {
        for j in 0..n {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i, j + 1),
                ring(i + 1, j),
                ring(i + 1, j + 1),
            );
            t.push([a, c, b]);
            t.push([b, c, d]);
        }
    }
    (v, t)
}

fn object() -> ObjectMesh {
    let shared = std::env::var_os("PINCHGRASP_SHARED").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"),
        PathBuf::from,
    );
    let mug = shared.join("assets/objects/ycb/025_mug/textured.obj");
    if let Ok((v, t)) = read_mesh_file(&mug, &Vector3::new(1.0, 1.0, 1.0)) {
        return ObjectMesh::new("025_mug", &v, &t).expect("the mug loads");
    }
    let (v, t) = sphere(0.035, 91);
    ObjectMesh::new("sphere", &v, &t).expect("the sphere builds")
}

fn collisions(c: &mut Criterion) {
    let hand = Hand::dlr_hand2();
    let model = Arc::new(HandCollision::new(&hand).expect("collision model"));
    let mesh = Arc::new(object());
    let scene = |avoid: bool| {
        let settings = CollisionSettings {
            avoid,
            ..CollisionSettings::default()
        };
        let obstacles = vec![Obstacle {
            mesh: Arc::clone(&mesh),
            pose: Isometry3::identity(),
        }];
        Arc::new(
            CollisionScene::new(&hand, Arc::clone(&model), obstacles, settings).expect("scene"),
        )
    };
    let options = SolveOptions::default();
    let plain = common::pinch_across(&hand, &mesh).with_collision_scene(scene(false));
    let avoid = common::pinch_across(&hand, &mesh).with_collision_scene(scene(true));
    let solved_plain = solve(&hand, &plain, &options, &Initial::default(), 0).expect("solve");
    let solved_avoid = solve(&hand, &avoid, &options, &Initial::default(), 0).expect("solve");
    for (label, sol) in [
        ("plain_answer", &solved_plain),
        ("avoided_answer", &solved_avoid),
    ] {
        let report = sol.collisions.clone().unwrap_or_default();
        eprintln!(
            "{}: {label}: feasible {}, collision-free {}, {} hits, {} LM iterations, {} restarts",
            mesh.name(),
            sol.feasible,
            report.collision_free(),
            report.hits.len(),
            sol.iterations,
            sol.restarts
        );
        let sc = scene(false);
        c.bench_function(&format!("collision/full_hand_check_16k/{label}"), |b| {
            b.iter(|| check_collisions(&hand, &sc, &sol.wrist, &sol.dofs, plain.contacts()));
        });
    }
    c.bench_function("collision/pinch_solve_with_check", |b| {
        b.iter(|| solve(&hand, &plain, &options, &Initial::default(), 0));
    });
    c.bench_function("collision/pinch_solve_avoiding", |b| {
        b.iter(|| solve(&hand, &avoid, &options, &Initial::default(), 0));
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = collisions
}
criterion_main!(benches);
