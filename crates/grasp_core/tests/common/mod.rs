//! Shared helpers of the integration tests (also included by the collision
//! bench and the `check_cost` example, through `#[path]`).
#![allow(dead_code, unreachable_pub, clippy::unwrap_used)]

use std::path::PathBuf;

use grasp_core::collision::ObjectMesh;
use grasp_core::generate::GeneratedProblem;
use grasp_core::{
    solve, ContactReport, GraspProblem, GraspType, Hand, Initial, Solution, SolveOptions,
};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, RngExt};

/// The project's shared assets: `$PINCHGRASP_SHARED` or `<repo>/../shared`.
///
/// `None` when the folder is missing, so that the tests needing it return early;
/// with `PINCHGRASP_REQUIRE_SHARED=1` (CI) a missing folder panics instead, and
/// those tests fail rather than pass having checked nothing.
pub fn shared_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("PINCHGRASP_SHARED").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"),
        PathBuf::from,
    );
    let required = std::env::var_os("PINCHGRASP_REQUIRE_SHARED").is_some_and(|v| v == "1");
    shared_dir_at(dir, required)
}

/// `Some(dir)` when `dir/assets` exists; else `None`, or a panic when `required`.
pub fn shared_dir_at(dir: PathBuf, required: bool) -> Option<PathBuf> {
    if dir.join("assets").is_dir() {
        return Some(dir);
    }
    assert!(
        !required,
        "PINCHGRASP_REQUIRE_SHARED=1 but the shared assets are missing: {}",
        dir.join("assets").display()
    );
    None
}

/// The five third-party hands: (sidecar stem, URDF path under assets/hands).
pub const THIRD_PARTY: [(&str, &str); 5] = [
    ("allegro", "allegro_hand/urdf/allegro_hand_right.urdf"),
    ("leap", "leap_hand/urdf/leap_hand_right.urdf"),
    ("ability", "ability_hand/urdf/ability_hand_right_large.urdf"),
    ("shadow", "shadow_hand/urdf/shadow_hand_right.urdf"),
    ("barrett", "barrett_hand/urdf/bhand_model.urdf"),
];

/// Loads a third-party hand with its test sidecar, or `None` without the assets.
pub fn third_party(stem: &str) -> Option<Hand> {
    let shared = shared_dir()?;
    let (_, urdf) = THIRD_PARTY.iter().find(|(s, _)| *s == stem)?;
    let sidecar = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/hands")
        .join(format!("{stem}.hand.toml"));
    let urdf = shared.join("assets/hands").join(urdf);
    Some(Hand::from_sidecar_file(&sidecar, Some(&urdf)).expect("third-party hand loads"))
}

/// Re-checks a feasible solution from scratch with `link_poses`, not the solver's
/// code: each contact within `tol` of its finger's segment (pinch) or tip
/// (precision), the orientation and pad conditions, every DOF within limits.
pub fn independent_check(
    hand: &Hand,
    sol: &Solution,
    points: &[[f64; 3]],
    normals: &[[f64; 3]],
    grasp: &[GraspType],
    tol: f64,
) -> Result<(), String> {
    for (q, d) in sol.dofs.iter().zip(hand.dofs()) {
        if *q < d.lower || *q > d.upper {
            return Err(format!("DOF {q} outside [{}, {}]", d.lower, d.upper));
        }
    }
    let poses = hand.link_poses(&sol.dofs).map_err(|e| e.to_string())?;
    for (i, c) in sol.contacts.iter().enumerate() {
        let f = &hand.fingers()[c.finger];
        let x = sol.wrist * poses[f.link];
        let a = x * Point3::from(f.spec.segment_start);
        let b = x * Point3::from(f.spec.segment_end);
        let n = Vector3::from(normals[i]);
        let target = Vector3::from(points[i]) + n * f.spec.radius;
        let axis = (b - a).normalize();
        let pad_raw = x.rotation * f.spec.pad;
        let pad = (pad_raw - axis * axis.dot(&pad_raw)).normalize();
        let err = match grasp[i] {
            GraspType::Pinch => {
                let s = (target - a.coords).dot(&axis).clamp(0.0, (b - a).norm());
                if axis.dot(&n).abs() > 0.02 + 1e-9 {
                    return Err(format!("contact {i}: |axis.n| = {}", axis.dot(&n).abs()));
                }
                if pad.dot(&n) >= 0.0 {
                    return Err(format!("contact {i}: pad.n = {}", pad.dot(&n)));
                }
                (a.coords + axis * s - target).norm()
            }
            GraspType::Precision => {
                if axis.dot(&n) > 1e-9 {
                    return Err(format!("contact {i}: axis.n = {}", axis.dot(&n)));
                }
                (b.coords - target).norm()
            }
        };
        if err > tol * (1.0 + 1e-9) {
            return Err(format!("contact {i}: position error {err}"));
        }
        let _: &ContactReport = c;
    }
    Ok(())
}

/// The validated problem of a generated one.
pub fn problem_of(hand: &Hand, g: &GeneratedProblem) -> GraspProblem {
    let names: Vec<&str> = g.fingers.iter().map(|&f| hand.finger_names()[f]).collect();
    GraspProblem::new(hand, &g.points, &g.normals, &names, &g.grasp).unwrap()
}

/// Solves with default options and no initial configuration.
pub fn solve_default(hand: &Hand, problem: &GraspProblem, seed: u64) -> Solution {
    solve(
        hand,
        problem,
        &SolveOptions::default(),
        &Initial::default(),
        seed,
    )
    .unwrap()
}

/// The collision bench's thumb-index pinch across `mesh`: its extreme vertices
/// along x, with normals ±x (object frame = world).
pub fn pinch_across(hand: &Hand, mesh: &ObjectMesh) -> GraspProblem {
    let v = mesh.trimesh().vertices();
    let (lo, hi) = v.iter().fold((v[0], v[0]), |(lo, hi), p| {
        (
            if p.x < lo.x { *p } else { lo },
            if p.x > hi.x { *p } else { hi },
        )
    });
    GraspProblem::new(
        hand,
        &[[hi.x, hi.y, hi.z], [lo.x, lo.y, lo.z]],
        &[[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]],
        &["thumb", "index"],
        &[GraspType::Pinch, GraspType::Pinch],
    )
    .expect("valid pinch")
}

/// A random hand placement near `centre` (world, m): DOF values anywhere in
/// their limits, and a wrist pose `X_WH` within 12 cm of `centre` per axis,
/// turned about a random axis by up to 3√3 rad.
pub fn random_placement(
    rng: &mut impl Rng,
    hand: &Hand,
    centre: &Vector3<f64>,
) -> (Vec<f64>, Isometry3<f64>) {
    let q: Vec<f64> = hand
        .dofs()
        .iter()
        .map(|d| rng.random_range(d.lower..=d.upper))
        .collect();
    let axis = Vector3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    );
    let offset = Vector3::new(
        rng.random_range(-0.12..0.12),
        rng.random_range(-0.12..0.12),
        rng.random_range(-0.12..0.12),
    );
    let x_wh = Isometry3::from_parts(
        Translation3::from(centre + offset),
        UnitQuaternion::from_scaled_axis(axis * 3.0),
    );
    (q, x_wh)
}
