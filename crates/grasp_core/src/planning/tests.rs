//! Tests of sampling, antipodal pairs, contact sets and the epsilon.

// An epsilon of exactly 0 is the answer for no force closure, not a rounding.
#![allow(clippy::float_cmp)]

use nalgebra::Vector3;
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::*;

/// An axis-aligned box of half sizes `half` centred at the origin, 12
/// triangles wound outwards (or inwards when `inside_out`).
fn box_surface(half: [f64; 3], inside_out: bool) -> Surface {
    let mut vertices = Vec::new();
    for i in 0..8 {
        let s = |bit: usize| if i >> bit & 1 == 1 { 1.0 } else { -1.0 };
        vertices.push(Vector3::new(s(0) * half[0], s(1) * half[1], s(2) * half[2]));
    }
    let quads = [
        [0, 2, 6, 4], // -x
        [1, 5, 7, 3], // +x
        [0, 4, 5, 1], // -y
        [2, 3, 7, 6], // +y
        [0, 1, 3, 2], // -z
        [4, 6, 7, 5], // +z
    ];
    let mut triangles = Vec::new();
    for [a, b, c, d] in quads {
        for t in [[a, b, c], [a, c, d]] {
            triangles.push(if inside_out { [t[0], t[2], t[1]] } else { t });
        }
    }
    Surface::new(&vertices, &triangles).unwrap()
}

/// Distance from `p` to the surface of the box of half sizes `half`.
fn box_distance(p: &Vector3<f64>, half: [f64; 3]) -> f64 {
    (0..3)
        .map(|k| (p[k].abs() - half[k]).abs())
        .fold(f64::INFINITY, f64::min)
}

const HALF: [f64; 3] = [0.02, 0.03, 0.01];

#[test]
fn box_normals_point_outwards_whatever_the_winding() {
    for inside_out in [false, true] {
        let s = box_surface(HALF, inside_out);
        for i in 0..s.n_triangles() {
            let [a, b, c] = s.corners(i);
            let centre = (a + b + c) / 3.0;
            assert!(
                s.normal(i).dot(&centre) > 0.0,
                "face {i}, inside out {inside_out}"
            );
        }
        assert!((s.area() - 8.0 * (0.02 * 0.03 + 0.03 * 0.01 + 0.02 * 0.01)).abs() < 1e-15);
        assert!(s.centroid().norm() < 1e-15);
        let radius = (0.02f64.powi(2) + 0.03f64.powi(2) + 0.01f64.powi(2)).sqrt();
        assert!((s.radius() - radius).abs() < 1e-15);
    }
}

#[test]
fn surface_rejects_malformed_meshes() {
    let v = [Vector3::zeros(), Vector3::x(), Vector3::y()];
    assert!(matches!(
        Surface::new(&v, &[]),
        Err(crate::Error::InvalidMesh { .. })
    ));
    assert!(matches!(
        Surface::new(&v, &[[0, 1, 3]]),
        Err(crate::Error::InvalidMesh { .. })
    ));
    assert!(matches!(
        Surface::new(&[Vector3::zeros(); 3], &[[0, 1, 2]]),
        Err(crate::Error::InvalidMesh { .. })
    ));
    let nan = [Vector3::new(f64::NAN, 0.0, 0.0), Vector3::x(), Vector3::y()];
    assert!(matches!(
        Surface::new(&nan, &[[0, 1, 2]]),
        Err(crate::Error::NonFinite { .. })
    ));
}

#[test]
fn samples_lie_on_the_surface_with_their_face_normal() {
    let s = box_surface(HALF, false);
    let samples = sample_surface(&s, 5000, &mut ChaCha8Rng::seed_from_u64(1));
    for p in &samples {
        assert!(box_distance(&p.point, HALF) < 1e-15);
        let [a, ..] = s.corners(p.triangle);
        assert!((p.point - a).dot(&s.normal(p.triangle)).abs() < 1e-15);
        assert_eq!(p.normal, s.normal(p.triangle));
    }
}

#[test]
fn samples_are_area_weighted() {
    // Faces of the box normal to x, y, z hold 3/11, 2/11 and 6/11 of the area.
    let s = box_surface(HALF, false);
    let n = 40_000;
    let samples = sample_surface(&s, n, &mut ChaCha8Rng::seed_from_u64(2));
    let total = s.area();
    for axis in 0..3 {
        let share = (0..s.n_triangles())
            .filter(|&i| s.normal(i)[axis].abs() > 0.5)
            .map(|i| s.triangle_area(i))
            .sum::<f64>()
            / total;
        let hits = samples
            .iter()
            .filter(|p| p.normal[axis].abs() > 0.5)
            .count() as f64;
        let sigma = (n as f64 * share * (1.0 - share)).sqrt();
        assert!(
            (hits - n as f64 * share).abs() < 5.0 * sigma,
            "axis {axis}: {hits} samples, expected {}",
            n as f64 * share
        );
    }
    // Uniform within a face too: the +z face's samples split evenly by x sign.
    let top: Vec<_> = samples.iter().filter(|p| p.normal.z > 0.5).collect();
    let left = top.iter().filter(|p| p.point.x < 0.0).count() as f64;
    let m = top.len() as f64;
    assert!((left - m / 2.0).abs() < 5.0 * (m / 4.0).sqrt());
}

fn options(n_contacts: usize, count: usize, seed: u64) -> ContactSetOptions {
    ContactSetOptions {
        n_contacts,
        count,
        seed,
        samples: 600,
        min_separation: 0.005,
        ..ContactSetOptions::default()
    }
}

fn check_antipodal(s: &Surface, sets: &ContactSets, friction: f64, min_separation: f64) {
    let cone_cos = 1.0 / (1.0 + friction * friction).sqrt();
    assert!(!sets.is_empty());
    for k in 0..sets.len() {
        let (a, b) = (sets.points[2 * k], sets.points[2 * k + 1]);
        let (na, nb) = (sets.normals[2 * k], sets.normals[2 * k + 1]);
        assert!(box_distance(&a, HALF) < 1e-12 && box_distance(&b, HALF) < 1e-12);
        assert!((a - b).norm() >= min_separation);
        let u = (b - a).normalize();
        assert!(-na.dot(&u) >= cone_cos - 1e-12, "set {k}: anchor cone");
        assert!(nb.dot(&u) >= cone_cos - 1e-12, "set {k}: partner cone");
        assert!(
            sets.quality[k] > 0.0,
            "set {k}: an antipodal pair is force closure"
        );
    }
    let _ = s;
}

#[test]
fn antipodal_pairs_lie_in_both_friction_cones() {
    let s = box_surface(HALF, false);
    let opts = options(2, 16, 5);
    let sets = contact_sets(&s, &opts).unwrap();
    assert_eq!(sets.len(), 16);
    check_antipodal(&s, &sets, opts.friction, opts.min_separation);
    assert!(sets.quality.windows(2).all(|w| w[0] >= w[1]));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]
    #[test]
    fn antipodal_pairs_hold_for_any_seed_and_friction(seed in 0u64..1000, friction in 0.2f64..1.0) {
        let s = box_surface(HALF, seed % 2 == 0);
        let opts = ContactSetOptions { friction, ..options(2, 4, seed) };
        let sets = contact_sets(&s, &opts).unwrap();
        check_antipodal(&s, &sets, friction, opts.min_separation);
    }
}

#[test]
fn opposed_sets_face_the_anchor_and_keep_their_spacing() {
    let s = box_surface(HALF, false);
    for n in 3..=MAX_CONTACTS {
        let opts = ContactSetOptions {
            side_spacing: Some(0.008),
            ..options(n, 6, 3)
        };
        let sets = contact_sets(&s, &opts).unwrap();
        assert!(!sets.is_empty());
        assert!(sets.quality.iter().any(|&q| q > 0.0));
        for k in 0..sets.len() {
            let p = &sets.points[k * n..(k + 1) * n];
            let nn = &sets.normals[k * n..(k + 1) * n];
            for j in 1..n {
                let d = p[0] - p[j];
                assert!(d.norm() >= opts.min_separation);
                assert!(-nn[j].dot(&d) / d.norm() >= OPPOSITION_ANGLE.cos() - 1e-12);
                assert!(nn[j].dot(&nn[0]) < 0.0);
                for i in 1..j {
                    assert!((p[i] - p[j]).norm() >= 0.008);
                }
            }
        }
    }
}

#[test]
fn contact_sets_do_not_depend_on_the_thread_count() {
    let s = box_surface(HALF, false);
    for n in [2, 4] {
        let opts = options(n, 8, 11);
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| contact_sets(&s, &opts).unwrap())
        };
        let one = run(1);
        assert!(!one.is_empty());
        assert_eq!(one, run(2));
        assert_eq!(one, run(5));
        let other = contact_sets(&s, &ContactSetOptions { seed: 12, ..opts }).unwrap();
        assert_ne!(one.points, other.points);
    }
}

#[test]
fn contact_sets_reject_bad_options() {
    let s = box_surface(HALF, false);
    for bad in [
        ContactSetOptions {
            n_contacts: 1,
            ..options(2, 5, 0)
        },
        ContactSetOptions {
            n_contacts: 6,
            ..options(2, 5, 0)
        },
        ContactSetOptions {
            count: 0,
            ..options(2, 5, 0)
        },
        ContactSetOptions {
            samples: 0,
            ..options(2, 5, 0)
        },
        ContactSetOptions {
            friction: f64::NAN,
            ..options(2, 5, 0)
        },
        ContactSetOptions {
            friction: -0.1,
            ..options(2, 5, 0)
        },
        ContactSetOptions {
            max_span: Some(f64::NAN),
            ..options(2, 5, 0)
        },
        ContactSetOptions {
            side_spacing: Some(-1.0),
            ..options(3, 5, 0)
        },
        ContactSetOptions {
            edges: 2,
            ..options(2, 5, 0)
        },
        ContactSetOptions {
            contact_radius: f64::INFINITY,
            ..options(2, 5, 0)
        },
    ] {
        assert!(
            matches!(
                contact_sets(&s, &bad),
                Err(crate::Error::InvalidOption { .. })
            ),
            "{bad:?}"
        );
    }
}

fn model(friction: f64, contact_radius: f64) -> ContactModel {
    ContactModel {
        friction,
        edges: DEFAULT_EDGES,
        contact_radius,
        center: Vector3::zeros(),
        length: 0.03,
    }
}

#[test]
fn epsilon_of_the_cross_polytope_is_one_over_sqrt6() {
    let mut w = Vec::new();
    for k in 0..WRENCH_DIM {
        for sign in [1.0, -1.0] {
            let mut e = [0.0; WRENCH_DIM];
            e[k] = sign;
            w.push(e);
        }
    }
    let eps = hull_epsilon(&w).unwrap();
    assert!((eps - 1.0 / 6f64.sqrt()).abs() < 1e-12, "{eps}");
    // Moved off the origin: not force closure.
    let shifted: Vec<_> = w
        .iter()
        .map(|e| {
            let mut e = *e;
            e[0] += 2.0;
            e
        })
        .collect();
    assert_eq!(hull_epsilon(&shifted).unwrap(), 0.0);
    // Flat (spans 5-D only), or too few points: 0.
    let flat: Vec<_> = w
        .iter()
        .map(|e| {
            let mut e = *e;
            e[5] = 0.0;
            e
        })
        .collect();
    assert_eq!(hull_epsilon(&flat).unwrap(), 0.0);
    assert_eq!(hull_epsilon(&w[..6]).unwrap(), 0.0);
    let mut nan = w.clone();
    nan[3][2] = f64::NAN;
    assert!(matches!(
        hull_epsilon(&nan),
        Err(crate::Error::NonFinite { .. })
    ));
}

#[test]
fn epsilon_of_a_symmetric_pinch_is_positive_and_of_a_one_sided_pair_zero() {
    let r = 0.03;
    let points = [Vector3::new(r, 0.0, 0.0), Vector3::new(-r, 0.0, 0.0)];
    let normals = [Vector3::x(), -Vector3::x()];
    let soft = ferrari_canny(&points, &normals, &model(0.5, 0.005)).unwrap();
    assert!(soft > 0.0);
    assert!(is_force_closure(&points, &normals, &model(0.5, 0.005)).unwrap());
    // Without torsional friction, or frictionless, two contacts are never closure.
    assert_eq!(
        ferrari_canny(&points, &normals, &model(0.5, 0.0)).unwrap(),
        0.0
    );
    assert_eq!(
        ferrari_canny(&points, &normals, &model(0.0, 0.005)).unwrap(),
        0.0
    );
    // More friction, better.
    assert!(ferrari_canny(&points, &normals, &model(1.0, 0.005)).unwrap() > soft);
    // Both on one side: never.
    let same = [Vector3::new(r, 0.0, 0.01), Vector3::new(r, 0.0, -0.01)];
    let out = [Vector3::x(), Vector3::x()];
    assert_eq!(ferrari_canny(&same, &out, &model(0.5, 0.005)).unwrap(), 0.0);
    assert!(!is_force_closure(&same, &out, &model(0.5, 0.005)).unwrap());
}

#[test]
fn wrenches_have_the_cone_and_torsion_rows() {
    let points = [Vector3::new(0.03, 0.0, 0.0)];
    let normals = [Vector3::new(2.0, 0.0, 0.0)]; // normalised here
    let w = contact_wrenches(&points, &normals, &model(0.5, 0.005)).unwrap();
    assert_eq!(w.len(), DEFAULT_EDGES + 2);
    for row in &w[..DEFAULT_EDGES] {
        assert!((row[0] + 1.0).abs() < 1e-15);
        assert!(((row[1].powi(2) + row[2].powi(2)).sqrt() - 0.5).abs() < 1e-15);
    }
    let torsion = 0.5 * 0.005 / 0.03;
    assert!((w[DEFAULT_EDGES][3] - torsion).abs() < 1e-15);
    assert!((w[DEFAULT_EDGES + 1][3] + torsion).abs() < 1e-15);
    assert_eq!(
        contact_wrenches(&points, &normals, &model(0.5, 0.0))
            .unwrap()
            .len(),
        DEFAULT_EDGES
    );
    assert!(matches!(
        contact_wrenches(&points, &[Vector3::zeros()], &model(0.5, 0.0)),
        Err(crate::Error::InvalidNormal { .. })
    ));
    assert!(matches!(
        contact_wrenches(&points, &[], &model(0.5, 0.0)),
        Err(crate::Error::ShapeMismatch { .. })
    ));
    assert!(matches!(
        contact_wrenches(
            &points,
            &normals,
            &ContactModel {
                length: 0.0,
                ..model(0.5, 0.0)
            }
        ),
        Err(crate::Error::InvalidOption { .. })
    ));
}

/// The epsilon by brute force, independent of Qhull: every hyperplane through six
/// affinely independent wrenches that has all wrenches on its origin side is a
/// supporting hyperplane; the nearest of them lies on the nearest facet. One with
/// every wrench on its far side puts the origin outside the hull: 0.
fn brute_force_epsilon(w: &[Wrench]) -> f64 {
    use nalgebra::{SMatrix, SVector};
    let n = w.len();
    let mut best = f64::INFINITY;
    let mut idx = [0, 1, 2, 3, 4, 5];
    loop {
        let m = SMatrix::<f64, 6, 6>::from_fn(|r, c| w[idx[r]][c]);
        if m.determinant().abs() > 1e-14 {
            if let Some(x) = m.lu().solve(&SVector::<f64, 6>::repeat(1.0)) {
                let along: Vec<f64> = w
                    .iter()
                    .map(|p| p.iter().zip(x.iter()).map(|(a, b)| a * b).sum::<f64>())
                    .collect();
                if along.iter().all(|&s| s <= 1.0 + 1e-9) {
                    best = best.min(1.0 / x.norm());
                } else if along.iter().all(|&s| s >= 1.0 - 1e-9) {
                    // A facet with the origin on its outer side: not force closure.
                    return 0.0;
                }
            }
        }
        // Next 6-subset in lexicographic order.
        let Some(i) = (0..6).rev().find(|&i| idx[i] < n - 6 + i) else {
            return best;
        };
        idx[i] += 1;
        for j in i + 1..6 {
            idx[j] = idx[j - 1] + 1;
        }
    }
}

#[test]
fn joggled_epsilon_equals_facet_enumeration_on_degenerate_contact_wrenches() {
    // Two and three soft contacts: coplanar cone edges, collinear torsion pairs.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut checked = 0;
    for _ in 0..6 {
        for n_contacts in [2_u8, 3] {
            // Nearly opposed contacts on a sphere of 3 cm: contact k at an angle of
            // about 2 pi k / n about a random axis, jittered.
            let mut jitter = || {
                use rand::RngExt;
                Vector3::from_fn(|_, _| rng.random_range(-0.006..0.006))
            };
            let axis = (Vector3::z() + jitter() * 50.0).normalize();
            let (t1, t2) = super::wrench::tangent_basis(&axis);
            let points: Vec<Vector3<f64>> = (0..n_contacts)
                .map(|k| {
                    let a = std::f64::consts::TAU * f64::from(k) / f64::from(n_contacts);
                    ((t1 * a.cos() + t2 * a.sin()) * 0.03 + jitter()).normalize() * 0.03
                })
                .collect();
            let normals: Vec<Vector3<f64>> = points.iter().map(Vector3::normalize).collect();
            let m = ContactModel {
                edges: if n_contacts == 2 { 8 } else { 4 },
                ..model(0.6, 0.005)
            };
            let w = contact_wrenches(&points, &normals, &m).unwrap();
            let exact = brute_force_epsilon(&w);
            let eps = hull_epsilon(&w).unwrap();
            if exact.is_finite() && exact > 1e-9 {
                checked += 1;
                assert!(
                    (eps - exact).abs() <= 1e-12 * exact.max(1e-3),
                    "{n_contacts} contacts: {eps} against {exact}"
                );
            } else {
                assert_eq!(eps, 0.0, "{n_contacts} contacts: not force closure");
            }
        }
    }
    assert!(
        checked >= 4,
        "only {checked} force-closure sets were compared"
    );
}

#[test]
fn an_origin_just_outside_a_ridge_is_not_force_closure() {
    // The cross-polytope conv(+-e_k) moved so that the origin lies 4e-10 outside the
    // facet x1 + ... + x6 <= 1 and 4e-10 inside its neighbour across the ridge: both
    // within the refit window of the nearest facet.
    let t = 1e-9;
    let origin = [0.2, 0.2, 0.2, 0.2, 0.2, t];
    let mut w = Vec::new();
    for k in 0..WRENCH_DIM {
        for sign in [1.0, -1.0] {
            let mut e = [0.0; WRENCH_DIM];
            e[k] = sign;
            w.push(std::array::from_fn(|i| e[i] - origin[i]));
        }
    }
    assert_eq!(hull_epsilon(&w).unwrap(), 0.0);
}

/// The sets' epsilons, each from its own hull (no pruning).
fn every_epsilon(sets: &[sets::RawSet], model: &ContactModel) -> Vec<f64> {
    sets.iter()
        .map(|set| {
            let points: Vec<_> = set.iter().map(|c| c.point).collect();
            let normals: Vec<_> = set.iter().map(|c| c.normal).collect();
            ferrari_canny(&points, &normals, model).unwrap()
        })
        .collect()
}

#[test]
fn pruned_scoring_returns_the_best_sets_of_scoring_every_set() {
    let s = box_surface(HALF, false);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let pool = sample_surface(&s, 400, &mut rng);
    // Each anchor with the point across the box nearest its normal's line (force
    // closure mostly), and with a random point (mostly not).
    let across = |a: &SurfacePoint| {
        let off_line = |b: &SurfacePoint| (b.point - a.point).cross(&a.normal).norm();
        *pool
            .iter()
            .filter(|b| b.normal.dot(&a.normal) < -0.99)
            .min_by(|b, c| off_line(b).total_cmp(&off_line(c)))
            .unwrap()
    };
    let sets: Vec<sets::RawSet> = (0..60)
        .flat_map(|k| {
            let a = pool[k];
            [
                vec![a, across(&a)],
                vec![a, pool[(k * 131 + 17) % pool.len()]],
            ]
        })
        .collect();
    let model = model(0.5, DEFAULT_CONTACT_RADIUS);
    let every = every_epsilon(&sets, &model);
    assert!(every.iter().filter(|&&e| e > 0.0).count() > 20);
    let best = |q: &[f64], count: usize| {
        let mut order: Vec<usize> = (0..q.len()).collect();
        order.sort_by(|&a, &b| q[b].total_cmp(&q[a]));
        order.truncate(count);
        order.iter().map(|&k| (k, q[k])).collect::<Vec<_>>()
    };
    for threads in [1, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        for count in [1, 5, 17, 64, 120] {
            let pruned = pool.install(|| sets::best_qualities(&sets, &model, count));
            assert_eq!(
                best(&pruned, count),
                best(&every, count),
                "{threads} {count}"
            );
        }
    }
}
