//! Success rate and time per problem on generated problems.
//!
//! `cargo run --release --example success_rate -- [N] [pinch|precision] [k fingers] [sidecar.toml urdf]`

use std::time::Instant;

use grasp_core::generate::{reachable, unreachable};
use grasp_core::{solve, GraspProblem, GraspType, Hand, Initial, SolveOptions};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(Ok(200), |s| s.parse())?;
    let grasp: GraspType = args.get(2).map_or("pinch", String::as_str).parse()?;
    let hand = match (args.get(4), args.get(5)) {
        (Some(sidecar), Some(urdf)) => {
            Hand::from_sidecar_file(sidecar.as_ref(), Some(urdf.as_ref()))?
        }
        _ => Hand::dlr_hand2(),
    };
    let k: usize = args
        .get(3)
        .map_or(Ok(hand.fingers().len()), |s| s.parse())?;
    let fingers: Vec<usize> = (0..k).collect();
    let names: Vec<&str> = fingers.iter().map(|&f| hand.finger_names()[f]).collect();
    let mut options = SolveOptions::default();
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
    if let Some(v) = env("PE0") {
        options.penalty_initial = v;
    }
    if let Some(v) = env("PB0") {
        options.sharpness_initial = v;
    }
    if let Some(v) = env("GE") {
        options.penalty_growth = v;
    }
    if let Some(v) = env("GB") {
        options.sharpness_growth = v;
    }
    if let Some(v) = env("SIT") {
        options.stage_iterations = v as usize;
    }
    if let Some(v) = env("MIT") {
        options.max_iterations = v as usize;
    }
    if let Some(v) = env("AB") {
        options.abandon_error = v;
    }
    if let Some(v) = env("MR") {
        options.max_restarts = v as usize;
    }
    if let Some(v) = env("MARGIN") {
        options.direction_margin = v;
    }
    if let Some(v) = env("LAM") {
        options.lambda_initial = v;
    }
    let only_reachable = std::env::var("ONLY_REACHABLE").is_ok();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for (label, make) in [("reachable", true), ("unreachable", false)] {
        if only_reachable && !make {
            continue;
        }
        let mut times = Vec::new();
        let (mut ok, mut iters, mut starts) = (0, 0, 0);
        for i in 0..n {
            let gen = if make {
                reachable(&hand, &fingers, &vec![grasp; k], &mut rng)?
            } else {
                unreachable(&hand, &fingers, &vec![grasp; k], &mut rng)?
            };
            let problem = GraspProblem::new(&hand, &gen.points, &gen.normals, &names, &[grasp])?;
            let t = Instant::now();
            let sol = solve(&hand, &problem, &options, &Initial::default(), i as u64)?;
            times.push(t.elapsed().as_secs_f64() * 1e3);
            ok += usize::from(sol.feasible);
            if std::env::var("VERBOSE").is_ok() {
                println!(
                    "{i} feasible={} restarts={} iters={} t={:.3}ms",
                    sol.feasible,
                    sol.restarts,
                    sol.iterations,
                    times[times.len() - 1]
                );
            }
            iters += sol.iterations;
            starts += sol.restarts + 1;
            if make && !sol.feasible && (n <= 50 || std::env::var("REASONS").is_ok()) {
                println!("  fail {i}: {}", sol.reason(&hand, &options));
            }
        }
        let mean = times.iter().sum::<f64>() / n as f64;
        times.sort_by(f64::total_cmp);
        println!(
            "{label} {grasp:?} {k} fingers: {ok}/{n} feasible, median {:.4} ms, p90 {:.4} ms, mean {mean:.4} ms, mean iterations {:.1}, mean starts {:.2}",
            times[n / 2],
            times[n * 9 / 10],
            iters as f64 / n as f64,
            starts as f64 / n as f64
        );
    }
    Ok(())
}
