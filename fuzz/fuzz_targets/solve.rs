//! Structured grasp problems on the DLR Hand II: finger subsets and orders
//! (with unknown and repeated names), arbitrary points and normals (NaN, inf,
//! huge, tiny), either raw or a generated reachable problem perturbed, grasp
//! types, fixed wrists, initial guesses and options with a small budget.
//! `GraspProblem::new` and `solve` must return `Ok` or an `Error`, never panic;
//! a feasible `Solution` must re-verify with `grasp_core::verify` and have
//! every DOF and joint inside its limits.
#![no_main]

use std::sync::OnceLock;

use arbitrary::Arbitrary;
use grasp_core::generate::reachable;
use grasp_core::{
    solve, verify, GraspProblem, GraspType, Hand, Initial, SolveOptions, Termination,
};
use libfuzzer_sys::fuzz_target;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Slack on mimic-joint limits, as in `verify` (rad or m).
const LIMIT_SLACK: f64 = 1e-9;

const SPECIALS: [f64; 14] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    1.0,
    -1.0,
    1e308,
    -1e308,
    f64::MAX,
    f64::MIN_POSITIVE,
    5e-324,
    1e-12,
    1e12,
];

/// A number: raw bits, a special value, or a small decimal (metres, unit range).
#[derive(Arbitrary, Debug, Clone, Copy)]
enum Num {
    Raw(f64),
    Special(u8),
    Milli(i16),
    Unit(i8),
}

impl Num {
    fn get(self) -> f64 {
        match self {
            Self::Raw(v) => v,
            Self::Special(k) => SPECIALS[usize::from(k) % SPECIALS.len()],
            Self::Milli(m) => f64::from(m) * 1e-3,
            Self::Unit(u) => f64::from(u) / 127.0,
        }
    }
}

#[derive(Arbitrary, Debug)]
struct RawContact {
    /// 0..=3: thumb, index, middle, ring; 4: an unknown name.
    finger: u8,
    point: [Num; 3],
    normal: [Num; 3],
    /// Normalise the normal first (so that it passes validation when finite and non-zero).
    normalise: bool,
    precision: bool,
}

#[derive(Arbitrary, Debug)]
struct Perturbation {
    contact: u8,
    /// 0..=2: point x, y, z; 3..=5: normal x, y, z.
    component: u8,
    delta: Num,
}

#[derive(Arbitrary, Debug)]
enum Scene {
    Raw(Vec<RawContact>),
    Generated {
        seed: u64,
        /// Finger indices (mod 4), in contact order; repeats allowed.
        fingers: Vec<u8>,
        precision: Vec<bool>,
        perturb: Vec<Perturbation>,
        renormalise: bool,
        /// Start at the configuration the problem was read off.
        start_at_answer: bool,
        /// Hold the wrist where the problem was read off.
        fix_at_answer: bool,
        /// Replace this contact's finger name by an unknown one.
        unknown: Option<u8>,
    },
}

#[derive(Arbitrary, Debug)]
struct Pose {
    translation: [Num; 3],
    rotation: [Num; 4],
}

impl Pose {
    fn isometry(&self) -> Isometry3<f64> {
        let [x, y, z] = self.translation.map(Num::get);
        let [w, i, j, k] = self.rotation.map(Num::get);
        Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_quaternion(Quaternion::new(w, i, j, k)),
        )
    }
}

#[derive(Arbitrary, Debug)]
struct Options {
    position_tolerance: Option<Num>,
    orientation_tolerance: Option<Num>,
    precision_max_axis_dot: Option<Num>,
    pad_max_dot: Option<Num>,
    direction_margin: Option<Num>,
    abandon_error: Option<Num>,
    penalty_initial: Option<Num>,
    penalty_growth: Option<Num>,
    sharpness_initial: Option<Num>,
    sharpness_growth: Option<Num>,
    exponent_cap: Option<Num>,
    lambda_initial: Option<Num>,
    /// Skip the reach certificate.
    no_precheck: bool,
    max_restarts: u8,
    max_iterations: u8,
    stage_iterations: u8,
    max_stages: u8,
}

impl Options {
    fn build(&self) -> SolveOptions {
        let mut o = SolveOptions {
            // Small budget: at most 3 starts of at most 40 iterations.
            max_restarts: usize::from(self.max_restarts % 3),
            max_iterations: usize::from(self.max_iterations % 41),
            stage_iterations: usize::from(self.stage_iterations % 21),
            max_stages: usize::from(self.max_stages % 5),
            precheck_reach: !self.no_precheck,
            ..SolveOptions::default()
        };
        let set = |field: &mut f64, v: Option<Num>| {
            if let Some(v) = v {
                *field = v.get();
            }
        };
        set(&mut o.position_tolerance, self.position_tolerance);
        set(&mut o.orientation_tolerance, self.orientation_tolerance);
        set(&mut o.precision_max_axis_dot, self.precision_max_axis_dot);
        set(&mut o.pad_max_dot, self.pad_max_dot);
        set(&mut o.direction_margin, self.direction_margin);
        set(&mut o.abandon_error, self.abandon_error);
        set(&mut o.penalty_initial, self.penalty_initial);
        set(&mut o.penalty_growth, self.penalty_growth);
        set(&mut o.sharpness_initial, self.sharpness_initial);
        set(&mut o.sharpness_growth, self.sharpness_growth);
        set(&mut o.exponent_cap, self.exponent_cap);
        set(&mut o.lambda_initial, self.lambda_initial);
        o
    }
}

#[derive(Arbitrary, Debug)]
struct Input {
    scene: Scene,
    /// One grasp type for all contacts instead of one per contact.
    single_grasp: Option<bool>,
    options: Options,
    fixed_wrist: Option<Pose>,
    initial_wrist: Option<Pose>,
    initial_dofs: Option<Vec<Num>>,
    seed: u64,
}

/// `FUZZ_STATS=1` prints one line per solve that ran, to see how often inputs
/// get past validation and how often they verify.
fn stats() -> bool {
    static STATS: OnceLock<bool> = OnceLock::new();
    *STATS.get_or_init(|| std::env::var_os("FUZZ_STATS").is_some())
}

const NAMES: [&str; 5] = ["thumb", "index", "middle", "ring", "pinky"];

fn hand() -> &'static Hand {
    static HAND: OnceLock<Hand> = OnceLock::new();
    HAND.get_or_init(Hand::dlr_hand2)
}

struct Built {
    points: Vec<[f64; 3]>,
    normals: Vec<[f64; 3]>,
    fingers: Vec<&'static str>,
    grasp: Vec<GraspType>,
    initial: Initial,
    /// The wrist pose to hold, if any.
    fixed_wrist: Option<Isometry3<f64>>,
    /// A generated problem left as generated (not perturbed, names kept): it
    /// is reachable by construction, so no certificate may call it unreachable.
    pristine: bool,
}

fn grasp_of(precision: bool) -> GraspType {
    if precision {
        GraspType::Precision
    } else {
        GraspType::Pinch
    }
}

fn normalised(v: [f64; 3]) -> [f64; 3] {
    let n = Vector3::from(v);
    (n / n.norm()).into()
}

fn build(hand: &Hand, scene: &Scene) -> Option<Built> {
    match scene {
        Scene::Raw(contacts) => {
            let contacts = &contacts[..contacts.len().min(6)];
            Some(Built {
                points: contacts.iter().map(|c| c.point.map(Num::get)).collect(),
                normals: contacts
                    .iter()
                    .map(|c| {
                        let n = c.normal.map(Num::get);
                        if c.normalise {
                            normalised(n)
                        } else {
                            n
                        }
                    })
                    .collect(),
                fingers: contacts
                    .iter()
                    .map(|c| NAMES[usize::from(c.finger % 5)])
                    .collect(),
                grasp: contacts.iter().map(|c| grasp_of(c.precision)).collect(),
                initial: Initial::default(),
                fixed_wrist: None,
                pristine: false,
            })
        }
        Scene::Generated {
            seed,
            fingers,
            precision,
            perturb,
            renormalise,
            start_at_answer,
            fix_at_answer,
            unknown,
        } => {
            let fingers: Vec<usize> = fingers
                .iter()
                .take(5)
                .map(|&f| usize::from(f % 4))
                .collect();
            let grasp: Vec<GraspType> = (0..fingers.len())
                .map(|i| grasp_of(precision.get(i).copied().unwrap_or(false)))
                .collect();
            let mut rng = ChaCha8Rng::seed_from_u64(*seed);
            // An empty finger list is refused (an error, not a panic).
            let g = reachable(hand, &fingers, &grasp, &mut rng).ok()?;
            let (mut points, mut normals) = (g.points, g.normals);
            let n = points.len();
            for p in perturb.iter().take(8) {
                if n == 0 {
                    break;
                }
                let i = usize::from(p.contact) % n;
                let k = usize::from(p.component % 6);
                if k < 3 {
                    points[i][k] += p.delta.get();
                } else {
                    normals[i][k - 3] += p.delta.get();
                }
            }
            if *renormalise {
                normals = normals.into_iter().map(normalised).collect();
            }
            let mut pristine = perturb.is_empty();
            let mut names: Vec<&'static str> = fingers.iter().map(|&f| NAMES[f]).collect();
            if let (Some(u), false) = (unknown, names.is_empty()) {
                pristine = false;
                let i = usize::from(*u) % names.len();
                names[i] = NAMES[4];
            }
            let fixed_wrist = fix_at_answer.then_some(g.wrist);
            let initial = if *start_at_answer {
                Initial {
                    wrist: Some(g.wrist),
                    dofs: Some(g.dofs),
                }
            } else {
                Initial::default()
            };
            Some(Built {
                points,
                normals,
                fingers: names,
                grasp,
                initial,
                fixed_wrist,
                pristine,
            })
        }
    }
}

fn check_feasible(
    hand: &Hand,
    problem: &GraspProblem,
    options: &SolveOptions,
    sol: &grasp_core::Solution,
) {
    let v = verify(hand, problem, &sol.wrist, &sol.dofs, options);
    assert!(
        v.feasible(),
        "a feasible Solution does not re-verify: {v:?}"
    );
    assert!(sol.limit_violations.is_empty());
    for (x, d) in sol.dofs.iter().zip(hand.dofs()) {
        assert!(
            d.lower <= *x && *x <= d.upper,
            "DOF value {x} outside [{}, {}]",
            d.lower,
            d.upper
        );
    }
    for (j, value) in hand.movable_joints().zip(&sol.joints) {
        let joint = &hand.joints()[j];
        assert!(
            joint.lower - LIMIT_SLACK <= *value && *value <= joint.upper + LIMIT_SLACK,
            "joint {} = {value} outside [{}, {}]",
            joint.name,
            joint.lower,
            joint.upper
        );
    }
    assert!(sol.wrist.to_homogeneous().iter().all(|x| x.is_finite()));
}

fuzz_target!(|input: Input| {
    let hand = hand();
    let Some(built) = build(hand, &input.scene) else {
        return;
    };
    let grasp = match input.single_grasp {
        Some(p) => vec![grasp_of(p)],
        None => built.grasp.clone(),
    };
    let Ok(mut problem) =
        GraspProblem::new(hand, &built.points, &built.normals, &built.fingers, &grasp)
    else {
        return;
    };
    let mut pristine = built.pristine;
    let fixed = match (&input.fixed_wrist, built.fixed_wrist) {
        (Some(w), _) => {
            pristine = false;
            Some(w.isometry())
        }
        (None, answer) => answer,
    };
    if let Some(w) = fixed {
        match problem.clone().with_fixed_wrist(w) {
            Ok(p) => problem = p,
            Err(_) => return,
        }
    }
    let mut initial = built.initial;
    if let Some(w) = &input.initial_wrist {
        initial.wrist = Some(w.isometry());
    }
    if let Some(q) = &input.initial_dofs {
        initial.dofs = Some(q.iter().take(16).map(|v| v.get()).collect());
    }
    let options = input.options.build();
    let Ok(sol) = solve(hand, &problem, &options, &initial, input.seed) else {
        return;
    };
    assert_eq!(sol.dofs.len(), hand.n_dofs());
    assert_eq!(sol.contacts.len(), problem.contacts().len());
    assert_eq!(
        sol.feasible,
        sol.termination.was_successful(),
        "termination {:?} with feasible = {}: {}",
        sol.termination,
        sol.feasible,
        sol.reason(hand, &options)
    );
    if sol.termination == Termination::Unreachable {
        // The certificate must be sound: without it, the solve cannot verify.
        let unchecked = SolveOptions {
            precheck_reach: false,
            ..options
        };
        if let Ok(again) = solve(hand, &problem, &unchecked, &initial, input.seed) {
            assert!(
                !again.feasible,
                "certified unreachable ({}), yet a solve without the check verifies",
                sol.reason(hand, &options)
            );
        }
    }
    if pristine {
        assert_ne!(
            sol.termination,
            Termination::Unreachable,
            "a generated (reachable) problem was certified unreachable: {}",
            sol.reason(hand, &options)
        );
    }
    if stats() {
        eprintln!("STAT solved feasible={}", sol.feasible);
    }
    if sol.feasible {
        check_feasible(hand, &problem, &options, &sol);
    } else {
        let reason = sol.reason(hand, &options);
        assert!(!reason.is_empty() && reason != "verified", "{reason}");
    }
});
