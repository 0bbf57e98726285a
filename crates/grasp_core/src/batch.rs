//! Many problems at once, on all cores.
//!
//! Each problem is solved independently with its own seed (`seed + index`),
//! so the answers are bit-identical whatever the thread count or the order in
//! which threads pick them up. A problem with bad input reports its error in
//! its own slot; the batch goes on.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::hand::Hand;
use crate::options::SolveOptions;
use crate::problem::{GraspProblem, GraspType};
use crate::solution::Solution;
use crate::solve::{solve, Initial};

/// Largest accepted thread count of a batch.
pub const MAX_THREADS: usize = 1024;

/// One problem of a batch, as raw input (validated per slot).
#[derive(Debug, Clone, PartialEq)]
pub struct BatchProblem {
    /// Surface points, world frame (m), shape `(n, 3)`.
    pub points: Vec<[f64; 3]>,
    /// Outward unit normals, world frame, shape `(n, 3)`.
    pub normals: Vec<[f64; 3]>,
    /// Finger name per contact.
    pub fingers: Vec<String>,
    /// Grasp type per contact, or one for all.
    pub grasp: Vec<GraspType>,
}

/// Settings of a batch beyond the per-solve options.
#[derive(Debug, Clone, Copy, Default)]
pub struct BatchOptions<'a> {
    /// Worker threads; `None`: rayon's global pool (all cores).
    pub threads: Option<usize>,
    /// Problem `i` uses seed `seed + i` (wrapping).
    pub seed: u64,
    /// When set to true (e.g. by a Ctrl-C handler), problems not yet started are
    /// skipped and report [`Error::Cancelled`].
    pub cancel: Option<&'a AtomicBool>,
    /// Counts finished problems, for progress bars.
    pub done: Option<&'a AtomicUsize>,
    /// Obstacles checked (and avoided, per its settings) in every problem.
    pub scene: Option<&'a std::sync::Arc<crate::collision::CollisionScene>>,
}

/// Solves every problem of `problems`; the result `i` belongs to problem `i`.
///
/// # Errors
/// The outer error only for an unusable thread count or invalid options; each
/// problem's own misuse error is in its slot.
///
/// # Example
/// ```
/// use grasp_core::batch::{solve_batch, BatchOptions, BatchProblem};
/// use grasp_core::{GraspType, Hand, SolveOptions};
/// let hand = Hand::dlr_hand2();
/// let bad = BatchProblem { points: vec![[f64::NAN; 3]], normals: vec![[0.0, 0.0, 1.0]],
///     fingers: vec!["index".into()], grasp: vec![GraspType::Pinch] };
/// let out = solve_batch(&hand, &[bad], &SolveOptions::default(), &BatchOptions::default()).unwrap();
/// assert!(out[0].is_err());
/// ```
pub fn solve_batch(
    hand: &Hand,
    problems: &[BatchProblem],
    options: &SolveOptions,
    batch: &BatchOptions<'_>,
) -> Result<Vec<Result<Solution>>> {
    options.validate()?;
    let one = |(i, p): (usize, &BatchProblem)| -> Result<Solution> {
        if batch.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return Err(Error::Cancelled);
        }
        let names: Vec<&str> = p.fingers.iter().map(String::as_str).collect();
        let mut problem = GraspProblem::new(hand, &p.points, &p.normals, &names, &p.grasp)?;
        if let Some(scene) = batch.scene {
            problem = problem.with_collision_scene(std::sync::Arc::clone(scene));
        }
        let out = solve(
            hand,
            &problem,
            options,
            &Initial::default(),
            batch.seed.wrapping_add(i as u64),
        );
        if let Some(done) = batch.done {
            done.fetch_add(1, Ordering::Relaxed);
        }
        out
    };
    let run = || problems.par_iter().enumerate().map(one).collect::<Vec<_>>();
    match batch.threads {
        None => Ok(run()),
        Some(0) => Err(Error::InvalidOption {
            option: "threads",
            message: "must be >= 1".into(),
        }),
        Some(n) if n > MAX_THREADS => Err(Error::InvalidOption {
            option: "threads",
            message: format!("{n} exceeds the limit of {MAX_THREADS}"),
        }),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| Error::InvalidOption {
                    option: "threads",
                    message: e.to_string(),
                })?;
            Ok(pool.install(run))
        }
    }
}
