//! Criterion benchmarks of the DLR Hand II: kinematics, one LM iteration,
//! single solves and a batch. Problems come from a seeded generator, so runs
//! are comparable. `cargo bench -p grasp_core`.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use grasp_core::batch::{solve_batch, BatchOptions, BatchProblem};
use grasp_core::generate::{reachable, GeneratedProblem};
use grasp_core::{solve, GraspProblem, GraspType, Hand, Initial, SolveOptions};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn problems(hand: &Hand, grasp: GraspType, count: usize) -> Vec<GeneratedProblem> {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    (0..count)
        .map(|_| reachable(hand, &[0, 1, 2, 3], &[grasp; 4], &mut rng).expect("four fingers"))
        .collect()
}

fn to_problem(hand: &Hand, g: &GeneratedProblem) -> GraspProblem {
    let names: Vec<&str> = g.fingers.iter().map(|&f| hand.finger_names()[f]).collect();
    GraspProblem::new(hand, &g.points, &g.normals, &names, &g.grasp).expect("valid problem")
}

fn kinematics(c: &mut Criterion) {
    let hand = Hand::dlr_hand2();
    let q = hand.mid_configuration();
    c.bench_function("dlr/forward_kinematics_all_links", |b| {
        b.iter(|| hand.link_poses(&q));
    });
    c.bench_function("dlr/point_jacobian_4_fingers", |b| {
        b.iter(|| {
            (0..4)
                .map(|f| hand.point_jacobian(f, &q, &hand.fingers()[f].spec.segment_end))
                .collect::<Vec<_>>()
        });
    });
}

fn solves(c: &mut Criterion) {
    let hand = Hand::dlr_hand2();
    for grasp in [GraspType::Pinch, GraspType::Precision] {
        let set: Vec<GraspProblem> = problems(&hand, grasp, 64)
            .iter()
            .map(|g| to_problem(&hand, g))
            .collect();
        let options = SolveOptions::default();
        let mut i = 0;
        c.bench_function(&format!("dlr/solve_4_finger_{}", grasp.as_str()), |b| {
            b.iter_batched(
                || {
                    i = (i + 1) % set.len();
                    &set[i]
                },
                |p| solve(&hand, p, &options, &Initial::default(), 0),
                BatchSize::SmallInput,
            );
        });
        // Setup plus exactly one LM iteration (one start, one iteration).
        let one = SolveOptions {
            max_iterations: 1,
            max_restarts: 0,
            ..options
        };
        c.bench_function(&format!("dlr/one_lm_iteration_{}", grasp.as_str()), |b| {
            b.iter(|| solve(&hand, &set[0], &one, &Initial::default(), 0));
        });
    }
}

fn batch(c: &mut Criterion) {
    let hand = Hand::dlr_hand2();
    let names: Vec<String> = hand
        .finger_names()
        .iter()
        .map(|s| (*s).to_owned())
        .collect();
    let batch: Vec<BatchProblem> = problems(&hand, GraspType::Pinch, 1000)
        .into_iter()
        .map(|g| BatchProblem {
            points: g.points,
            normals: g.normals,
            fingers: names.clone(),
            grasp: g.grasp,
            ..BatchProblem::default()
        })
        .collect();
    let mut group = c.benchmark_group("dlr/batch_1000_pinch");
    group.sample_size(10);
    for threads in [1, 2] {
        let opts = BatchOptions {
            threads: Some(threads),
            ..BatchOptions::default()
        };
        group.bench_function(format!("{threads}_threads"), |b| {
            b.iter(|| solve_batch(&hand, &batch, &SolveOptions::default(), &opts));
        });
    }
    group.finish();
}

criterion_group!(benches, kinematics, solves, batch);
criterion_main!(benches);
