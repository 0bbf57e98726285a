//! A digest of the solver's answers on a fixed set of problems, to prove that a
//! change (a refactoring, a move of code between files) leaves every answer
//! bit-identical: run it before and after and compare the printed hashes.
//!
//! The problems: the generated benchmark problems (`grasp_core::generate`,
//! seeded) for the DLR Hand II and the third-party hands of the shared assets
//! with the sidecars in `tests/data/hands` (pinch and precision, 2-4 fingers,
//! reachable and unreachable); the collision bench's thumb-index pinch across
//! each YCB scan, plainly and avoiding collisions; objective solves (joint
//! margin, finger force) with wrist limits; and a small batch. Every f64 of
//! every answer is hashed through `to_bits` (FNV-1a over 64-bit words), with the
//! integers, flags and enum variants. The third-party hands and YCB scans are
//! skipped (and say so) without `$PINCHGRASP_SHARED`.
//!
//! `cargo run --release -p grasp_core --example answer_digest [-- --verbose]`

#[path = "../tests/common/mod.rs"]
mod common;

use std::sync::Arc;

use grasp_core::batch::{solve_batch, BatchOptions, BatchProblem};
use grasp_core::collision::{
    read_mesh_file, CollisionScene, CollisionSettings, HandCollision, ObjectMesh, Obstacle,
};
use grasp_core::generate::{reachable, unreachable};
use grasp_core::{
    solve, ApproachCone, GraspProblem, GraspType, Hand, Initial, Objective, Solution, SolveOptions,
    WristBox,
};
use nalgebra::{Isometry3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// FNV-1a over 64-bit words.
struct Digest(u64);

impl Digest {
    const fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    fn word(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    fn f(&mut self, x: f64) {
        self.word(x.to_bits());
    }

    fn n(&mut self, x: usize) {
        self.word(x as u64);
    }

    fn text(&mut self, s: &str) {
        self.n(s.len());
        for b in s.bytes() {
            self.word(u64::from(b));
        }
    }

    fn opt(&mut self, x: Option<f64>) {
        match x {
            Some(v) => {
                self.word(1);
                self.f(v);
            }
            None => self.word(0),
        }
    }

    fn iso(&mut self, x: &Isometry3<f64>) {
        for v in x.translation.vector.iter() {
            self.f(*v);
        }
        for v in x.rotation.coords.iter() {
            self.f(*v);
        }
    }

    /// Every field of a solution: f64s by their bits, the rest by value (enums
    /// by their `Debug` text, whose floats print round-trip exact).
    fn solution(&mut self, s: &Solution) {
        self.word(u64::from(s.feasible));
        self.text(s.termination.as_str());
        self.iso(&s.wrist);
        s.dofs.iter().for_each(|v| self.f(*v));
        s.joints.iter().for_each(|v| self.f(*v));
        for c in &s.contacts {
            self.n(c.finger);
            self.text(c.grasp.as_str());
            self.f(c.position_error);
            self.f(c.axis_dot);
            self.f(c.pad_dot);
            self.opt(c.slide);
            for b in [c.position_ok, c.orientation_ok, c.pad_ok] {
                self.word(u64::from(b));
            }
        }
        for l in &s.limit_violations {
            self.n(l.joint);
            self.f(l.value);
            self.f(l.lower);
            self.f(l.upper);
        }
        self.f(s.wrist_box_violation);
        self.f(s.approach_violation);
        self.n(s.iterations);
        self.n(s.restarts);
        self.f(s.penalty);
        self.text(&format!("{:?}", s.unreachable));
        self.f(s.criteria.min_joint_margin);
        self.f(s.criteria.mean_joint_margin);
        s.criteria.max_normal_force.iter().for_each(|v| self.f(*v));
        match &s.collisions {
            None => self.word(0),
            Some(r) => {
                self.word(1);
                for h in &r.hits {
                    self.n(h.link);
                    self.text(&format!("{:?}", h.other));
                    self.f(h.depth);
                    h.point.iter().for_each(|v| self.f(*v));
                }
            }
        }
    }
}

/// One group of answers: its own digest and count, folded into the total.
struct Group {
    label: String,
    digest: Digest,
    count: usize,
    feasible: usize,
}

impl Group {
    fn new(label: String) -> Self {
        Self {
            label,
            digest: Digest::new(),
            count: 0,
            feasible: 0,
        }
    }

    fn add(&mut self, s: &Solution) {
        self.digest.solution(s);
        self.count += 1;
        self.feasible += usize::from(s.feasible);
    }
}

type Res<T> = Result<T, Box<dyn std::error::Error>>;

/// Generated problems for `hand`: reachable and unreachable, per grasp type and
/// finger count.
fn generated(hand: &Hand, name: &str, per_set: usize, groups: &mut Vec<Group>) -> Res<()> {
    let options = SolveOptions::default();
    let max_k = hand.fingers().len().min(4);
    for grasp in [GraspType::Pinch, GraspType::Precision] {
        for k in 2..=max_k {
            let fingers: Vec<usize> = (0..k).collect();
            let mut rng = ChaCha8Rng::seed_from_u64(2024 + k as u64);
            let mut group = Group::new(format!("{name}/{}/{k}", grasp.as_str()));
            for i in 0..per_set {
                // Every fourth problem is a certified unreachable one.
                let g = if i % 4 == 3 {
                    unreachable(hand, &fingers, &vec![grasp; k], &mut rng)?
                } else {
                    reachable(hand, &fingers, &vec![grasp; k], &mut rng)?
                };
                let problem = common::problem_of(hand, &g);
                group.add(&solve(
                    hand,
                    &problem,
                    &options,
                    &Initial::default(),
                    i as u64,
                )?);
            }
            groups.push(group);
        }
    }
    Ok(())
}

/// The collision bench's pinch across every YCB scan, plainly and avoiding.
fn ycb(hand: &Hand, groups: &mut Vec<Group>) -> Res<()> {
    let Some(shared) = common::shared_dir() else {
        eprintln!("no shared assets: YCB pinches skipped");
        return Ok(());
    };
    let model = Arc::new(HandCollision::new(hand)?);
    let mut names: Vec<String> = std::fs::read_dir(shared.join("assets/objects/ycb"))?
        .filter_map(Result::ok)
        .filter(|e| e.path().join("textured.obj").is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let options = SolveOptions::default();
    for name in names {
        let path = shared
            .join("assets/objects/ycb")
            .join(&name)
            .join("textured.obj");
        let (v, t) = read_mesh_file(&path, &Vector3::new(1.0, 1.0, 1.0))?;
        let mesh = Arc::new(ObjectMesh::new(&name, &v, &t)?);
        let mut group = Group::new(format!("ycb/{name}"));
        for avoid in [false, true] {
            let settings = CollisionSettings {
                avoid,
                ..CollisionSettings::default()
            };
            let obstacles = vec![Obstacle {
                mesh: Arc::clone(&mesh),
                pose: Isometry3::identity(),
            }];
            let scene = CollisionScene::new(hand, Arc::clone(&model), obstacles, settings)?;
            let problem = common::pinch_across(hand, &mesh).with_collision_scene(Arc::new(scene));
            for seed in 0..3 {
                group.add(&solve(hand, &problem, &options, &Initial::default(), seed)?);
            }
        }
        groups.push(group);
    }
    Ok(())
}

/// Objective solves (joint margin, finger force) on DLR pinches and
/// precision grasps, some with a wrist box and an approach cone.
fn objectives(hand: &Hand, groups: &mut Vec<Group>) -> Res<()> {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for (label, objective) in [
        (
            "margin",
            Objective {
                joint_margin: 1.0,
                force: 0.0,
            },
        ),
        (
            "force",
            Objective {
                joint_margin: 0.0,
                force: 1.0,
            },
        ),
        (
            "both",
            Objective {
                joint_margin: 0.5,
                force: 0.5,
            },
        ),
    ] {
        let options = SolveOptions {
            objective,
            ..SolveOptions::default()
        };
        let mut group = Group::new(format!("objective/{label}"));
        for i in 0..12u64 {
            let grasp = if i % 2 == 0 {
                GraspType::Pinch
            } else {
                GraspType::Precision
            };
            let k = 2 + (i as usize % 3);
            let fingers: Vec<usize> = (0..k).collect();
            let g = reachable(hand, &fingers, &vec![grasp; k], &mut rng)?;
            let mut problem: GraspProblem = common::problem_of(hand, &g);
            if i % 3 == 0 {
                let c = g.wrist.translation.vector;
                let h = Vector3::new(0.02, 0.02, 0.02);
                problem = problem.with_wrist_box(WristBox::new(c - h, c + h)?);
            }
            if i % 4 == 1 {
                let axis = g.wrist.rotation * Vector3::z();
                problem = problem.with_approach(ApproachCone::new(Vector3::z(), axis, 0.3)?);
            }
            group.add(&solve(hand, &problem, &options, &Initial::default(), i)?);
        }
        groups.push(group);
    }
    Ok(())
}

/// A batch of DLR pinches through `solve_batch`.
fn batch(hand: &Hand, groups: &mut Vec<Group>) -> Res<()> {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let names: Vec<String> = hand
        .finger_names()
        .iter()
        .map(|s| (*s).to_owned())
        .collect();
    let problems: Vec<BatchProblem> = (0..16)
        .map(|_| {
            reachable(hand, &[0, 1, 2], &[GraspType::Pinch; 3], &mut rng).map(|g| BatchProblem {
                points: g.points,
                normals: g.normals,
                fingers: names[..3].to_vec(),
                grasp: g.grasp,
                ..BatchProblem::default()
            })
        })
        .collect::<Result<_, _>>()?;
    let opts = BatchOptions {
        threads: Some(1),
        seed: 5,
        ..BatchOptions::default()
    };
    let mut group = Group::new("batch/dlr/pinch/3".into());
    for r in solve_batch(hand, &problems, &SolveOptions::default(), &opts)? {
        group.add(&r?);
    }
    groups.push(group);
    Ok(())
}

fn main() -> Res<()> {
    let verbose = std::env::args().any(|a| a == "--verbose");
    let mut groups = Vec::new();
    let dlr = Hand::dlr_hand2();
    generated(&dlr, "dlr", 16, &mut groups)?;
    if common::shared_dir().is_some() {
        for (stem, _) in common::THIRD_PARTY {
            if let Some(hand) = common::third_party(stem) {
                generated(&hand, stem, 8, &mut groups)?;
            }
        }
    } else {
        eprintln!("no shared assets: third-party hands skipped");
    }
    ycb(&dlr, &mut groups)?;
    objectives(&dlr, &mut groups)?;
    batch(&dlr, &mut groups)?;
    let mut total = Digest::new();
    let (mut count, mut feasible) = (0, 0);
    for g in &groups {
        if verbose {
            println!(
                "{:016x}  {:>3}/{:<3} {}",
                g.digest.0, g.feasible, g.count, g.label
            );
        }
        total.word(g.digest.0);
        count += g.count;
        feasible += g.feasible;
    }
    println!(
        "answers {count} (feasible {feasible}) digest {:016x}",
        total.0
    );
    Ok(())
}
