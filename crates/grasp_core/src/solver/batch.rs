//! Many problems at once, on all cores.
//!
//! Each problem is solved independently with its own seed (`seed + index`),
//! so the answers are bit-identical whatever the thread count or the order in
//! which threads pick them up. A problem with bad input reports its error in
//! its own slot; the batch goes on.
//!
//! The wrist and joint constraints of [`GraspProblem`] (fixed wrist, wrist box,
//! approach cone, held joints, rest posture) are set for every problem in
//! [`BatchOptions`]; a fixed wrist or a wrist box of one [`BatchProblem`]
//! replaces the shared one for that problem (objects placed at different poses).
//! Each problem is built exactly as a single [`solve()`] would build it, so
//! problem `i` of a batch gives the answer of `solve` with seed `seed + i`.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use nalgebra::Isometry3;
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::model::contact::GraspType;
use crate::model::hand::Hand;
use crate::options::SolveOptions;
use crate::problem::grasp_problem::{check_fixed_wrist, dofs_within_limits, GraspProblem};
use crate::problem::initial::Initial;
use crate::problem::wrist_limits::{ApproachCone, WristBox};
use crate::report::solution::Solution;
use crate::solver::solve::solve;

/// Largest accepted thread count of a batch.
pub const MAX_THREADS: usize = 1024;

/// One problem of a batch, as raw input (validated per slot).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BatchProblem {
    /// Surface points, world frame (m), shape `(n, 3)`.
    pub points: Vec<[f64; 3]>,
    /// Outward unit normals, world frame, shape `(n, 3)`.
    pub normals: Vec<[f64; 3]>,
    /// Finger name per contact.
    pub fingers: Vec<String>,
    /// Grasp type per contact, or one for all.
    pub grasp: Vec<GraspType>,
    /// Hold the wrist of this problem at `X_WH` (world <- URDF root link,
    /// translation in m), as [`GraspProblem::with_fixed_wrist`]; replaces
    /// [`BatchOptions::fixed_wrist`]. A non-finite pose is this slot's error.
    pub fixed_wrist: Option<Isometry3<f64>>,
    /// Keep the wrist origin of this problem in this box (world frame, m), as
    /// [`GraspProblem::with_wrist_box`]; replaces [`BatchOptions::wrist_box`].
    pub wrist_box: Option<WristBox>,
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
    /// Hold the wrist at `X_WH` (world <- URDF root link, translation in m) in
    /// every problem without its own [`BatchProblem::fixed_wrist`].
    pub fixed_wrist: Option<Isometry3<f64>>,
    /// Keep the wrist origin in this box (world frame, m) in every problem
    /// without its own [`BatchProblem::wrist_box`].
    pub wrist_box: Option<WristBox>,
    /// Keep a hand axis (URDF root frame) within a cone around a world
    /// direction, in every problem ([`GraspProblem::with_approach`]).
    pub approach: Option<ApproachCone>,
    /// Joints held at these values (rad or m) in every problem
    /// ([`GraspProblem::with_held_joints`]); empty: none.
    pub hold: &'a [(&'a str, f64)],
    /// Posture (rad or m) of the joints that move no contact's finger, in every
    /// problem ([`GraspProblem::with_rest_posture`]); empty: mid range.
    pub rest: &'a [(&'a str, f64)],
}

impl BatchOptions<'_> {
    /// Checks what is shared by every problem: the thread count, the shared
    /// fixed wrist, and the joint names and values of `hold` and `rest`.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] for a thread count of 0 or above
    /// [`MAX_THREADS`], or a held or rest value outside its joint's limits;
    /// [`Error::NonFinite`] for a non-finite shared fixed wrist;
    /// [`Error::UnknownName`] (and the other errors of
    /// [`GraspProblem::with_held_joints`]) for the joint values.
    pub fn validate(&self, hand: &Hand) -> Result<()> {
        self.check_threads()?;
        if let Some(w) = &self.fixed_wrist {
            check_fixed_wrist(w)?;
        }
        if !self.hold.is_empty() {
            dofs_within_limits(hand, self.hold, "hold")?;
        }
        if !self.rest.is_empty() {
            dofs_within_limits(hand, self.rest, "rest")?;
        }
        Ok(())
    }

    /// The thread count: at least 1, at most [`MAX_THREADS`].
    fn check_threads(&self) -> Result<()> {
        match self.threads {
            Some(0) => Err(Error::InvalidOption {
                option: "threads",
                message: "must be >= 1".into(),
            }),
            Some(n) if n > MAX_THREADS => Err(Error::InvalidOption {
                option: "threads",
                message: format!("{n} exceeds the limit of {MAX_THREADS}"),
            }),
            _ => Ok(()),
        }
    }

    /// The worker pool of [`threads`](Self::threads): a pool of that many
    /// threads, or `None` for rayon's global pool. A caller that runs the
    /// batch as a job of the pool (to keep its own thread free) builds it here
    /// and sets `threads` to `None` in the options it passes on.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] for the thread counts [`validate`](Self::validate)
    /// refuses, or when the threads cannot be started.
    pub fn thread_pool(&self) -> Result<Option<rayon::ThreadPool>> {
        self.check_threads()?;
        self.threads
            .map(|n| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| Error::InvalidOption {
                        option: "threads",
                        message: e.to_string(),
                    })
            })
            .transpose()
    }

    /// Problem `p` as [`solve()`] receives it: the contacts, then the fixed wrist,
    /// wrist box, approach cone, held joints, rest posture and obstacles. The
    /// one builder of a problem from raw input, also for a single solve (the
    /// Python bindings' `solve`).
    ///
    /// # Errors
    /// The errors of [`GraspProblem::new`], [`GraspProblem::with_fixed_wrist`],
    /// [`GraspProblem::with_held_joints`] and [`GraspProblem::with_rest_posture`].
    pub fn problem(&self, hand: &Hand, p: &BatchProblem) -> Result<GraspProblem> {
        let names: Vec<&str> = p.fingers.iter().map(String::as_str).collect();
        let mut problem = GraspProblem::new(hand, &p.points, &p.normals, &names, &p.grasp)?;
        if let Some(w) = p.fixed_wrist.or(self.fixed_wrist) {
            problem = problem.with_fixed_wrist(w)?;
        }
        if let Some(b) = p.wrist_box.or(self.wrist_box) {
            problem = problem.with_wrist_box(b);
        }
        if let Some(c) = self.approach {
            problem = problem.with_approach(c);
        }
        if !self.hold.is_empty() {
            problem = problem.with_held_joints(hand, self.hold)?;
        }
        if !self.rest.is_empty() {
            problem = problem.with_rest_posture(hand, self.rest)?;
        }
        if let Some(scene) = self.scene {
            problem = problem.with_collision_scene(std::sync::Arc::clone(scene));
        }
        Ok(problem)
    }
}

/// Solves every problem of `problems`; the result `i` belongs to problem `i`.
///
/// # Errors
/// The outer error only for invalid options: `options`, or what
/// [`BatchOptions::validate`] checks (shared by every problem); each problem's
/// own misuse error (its contacts, its own fixed wrist) is in its slot.
///
/// # Example
/// ```
/// use grasp_core::batch::{solve_batch, BatchOptions, BatchProblem};
/// use grasp_core::{GraspType, Hand, SolveOptions, WristBox};
/// use nalgebra::Vector3;
/// let hand = Hand::dlr_hand2();
/// let bad = BatchProblem { points: vec![[f64::NAN; 3]], normals: vec![[0.0, 0.0, 1.0]],
///     fingers: vec!["index".into()], grasp: vec![GraspType::Pinch], ..BatchProblem::default() };
/// // Every problem: the wrist origin within 0.5 m of the world origin (world frame, m),
/// // the thumb's abduction held at 0 rad.
/// let batch = BatchOptions {
///     wrist_box: Some(WristBox::new(Vector3::repeat(-0.5), Vector3::repeat(0.5)).unwrap()),
///     hold: &[("thumb_abduction", 0.0)],
///     ..BatchOptions::default()
/// };
/// let out = solve_batch(&hand, &[bad], &SolveOptions::default(), &batch).unwrap();
/// assert!(out[0].is_err());
/// ```
pub fn solve_batch(
    hand: &Hand,
    problems: &[BatchProblem],
    options: &SolveOptions,
    batch: &BatchOptions<'_>,
) -> Result<Vec<Result<Solution>>> {
    let mut out = Vec::new();
    solve_batch_into(hand, problems, options, batch, &mut out)?;
    Ok(out)
}

/// [`solve_batch`] into `out`: cleared first, then result `i` belongs to
/// problem `i`. Its buffer is reused when its capacity holds
/// `problems.len()` results: a caller that reserves it on its own thread
/// keeps that allocation (of a few hundred bytes per problem) out of the
/// worker threads' heaps, where a buffer freed later by another thread can
/// stay resident.
///
/// # Errors
/// As for [`solve_batch`]; `out` is then left empty.
pub fn solve_batch_into(
    hand: &Hand,
    problems: &[BatchProblem],
    options: &SolveOptions,
    batch: &BatchOptions<'_>,
    out: &mut Vec<Result<Solution>>,
) -> Result<()> {
    out.clear();
    options.validate()?;
    batch.validate(hand)?;
    let one = |(i, p): (usize, &BatchProblem)| -> Result<Solution> {
        if batch.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return Err(Error::Cancelled);
        }
        let answer = batch.problem(hand, p).and_then(|problem| {
            solve(
                hand,
                &problem,
                options,
                &Initial::default(),
                batch.seed.wrapping_add(i as u64),
            )
        });
        if let Some(done) = batch.done {
            done.fetch_add(1, Ordering::Relaxed);
        }
        answer
    };
    let mut run = || {
        problems
            .par_iter()
            .enumerate()
            .map(one)
            .collect_into_vec(out);
    };
    match batch.thread_pool()? {
        None => run(),
        Some(pool) => pool.install(run),
    }
    Ok(())
}
