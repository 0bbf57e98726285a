//! The collision check after a solve (paper section 3: "checked afterwards with
//! fast collision detection"): every hand shape against every obstacle (the
//! distance grid first, the mesh's BVH and exact contact queries for the parts
//! near the surface; see `query::penetration_beyond`), and non-adjacent links
//! against each other (the scene's list of link pairs; per shape pair, boxes,
//! then an overlap bound, then parry's contact query: `query::link_pair_depth`).
//!
//! Shape poses and boxes are computed once per check. The shortcuts only skip
//! exact queries on pairs they prove no deeper than the tolerance, which could
//! not be reported (or, for the deepest, no deeper than what was found): the
//! hits and their depths are those of the exact queries. A search that only
//! asks whether a configuration is collision-free (a repair's acceptance
//! test) stops at the first hit, testing first the link that collided last
//! ([`check_until_first_hit`]): its answer to that question is the full
//! check's. A link's depth against an object is its shapes' first evidence
//! beyond the tolerance, or their deepest penetration
//! ([`CollisionDepth`](super::CollisionDepth)); the solver ranks its colliding
//! answers by the first ([`find_collisions`]).

use nalgebra::{Isometry3, Vector3};

use parry3d_f64::bounding_volume::BoundingVolume;

use super::convert::to_pose;
use super::hand_shapes::HandCollision;
use super::query::{link_pair_depth, penetration_beyond, shape_frames, Exclusion};
use super::scene::{CollisionDepth, CollisionScene};
use crate::error::Result;
use crate::model::contact::Contact;
use crate::model::hand::Hand;

/// What a link collides with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CollisionOther {
    /// Obstacle index in the scene.
    Object(usize),
    /// Another link of the hand (index in [`Hand::links`]).
    Link(usize),
}

/// One colliding link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollisionHit {
    /// Link index in [`Hand::links`].
    pub link: usize,
    /// What it collides with.
    pub other: CollisionOther,
    /// Penetration depth (m), above the scene's tolerance.
    pub depth: f64,
    /// A witness point on the link, world frame (m).
    pub point: Vector3<f64>,
}

/// The collisions of one configuration: one hit per (link, other), the deepest.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CollisionReport {
    /// The hits, by link then other.
    pub hits: Vec<CollisionHit>,
}

impl CollisionReport {
    /// True when nothing collides.
    #[must_use]
    pub fn collision_free(&self) -> bool {
        self.hits.is_empty()
    }

    /// The deepest penetration (m), 0 when collision-free.
    #[must_use]
    pub fn max_depth(&self) -> f64 {
        self.hits.iter().map(|h| h.depth).fold(0.0, f64::max)
    }
}

/// The ball around link `link`'s intended contact, if a contact's finger ends
/// on it or on a link rigidly fixed to it (as the Allegro's fingertip links
/// `link_*_tip` are to its distal links).
pub(crate) fn contact_exclusion(
    hand: &Hand,
    model: &HandCollision,
    contacts: &[Contact],
    link: usize,
    region: f64,
) -> Exclusion {
    contacts
        .iter()
        .find(|c| model.same_body(hand.fingers()[c.finger].link, link))
        .map(|c| (c.point, region))
}

/// Checks the hand at wrist `X_WH` and DOF values `q` against the scene.
/// `contacts` are the intended contacts (their regions are not collisions).
/// A hit against a link has parry's contact depth of the two links' deepest
/// pair of shapes; against an object, the depth the scene's
/// [`CollisionSettings::depth`](super::CollisionSettings::depth) asks for.
///
/// # Errors
/// [`crate::Error::ShapeMismatch`] or [`crate::Error::NonFinite`] for a bad `q`.
pub fn check_collisions(
    hand: &Hand,
    scene: &CollisionScene,
    x_wh: &Isometry3<f64>,
    q: &[f64],
    contacts: &[Contact],
) -> Result<CollisionReport> {
    scan(hand, scene, x_wh, q, contacts, None, scene.settings.depth)
}

/// [`check_collisions`] with each link shape's depth against an object taken
/// at its first evidence beyond the tolerance ([`CollisionDepth::First`],
/// whatever the scene's setting): the same hits, each no deeper than with
/// [`CollisionDepth::Deepest`]. What the solver ranks its colliding starts by.
///
/// # Errors
/// As [`check_collisions`].
pub(crate) fn find_collisions(
    hand: &Hand,
    scene: &CollisionScene,
    x_wh: &Isometry3<f64>,
    q: &[f64],
    contacts: &[Contact],
) -> Result<CollisionReport> {
    scan(hand, scene, x_wh, q, contacts, None, CollisionDepth::First)
}

/// The deepest penetration (m) into an obstacle that the distance grid alone
/// proves at wrist `X_WH` and DOF values `q` (0 when none beyond the
/// tolerance): at most the [`CollisionReport::max_depth`] of the full check,
/// at a fraction of its cost (no exact query, no self-collision pair).
///
/// # Errors
/// As [`check_collisions`].
pub(crate) fn proven_object_depth(
    hand: &Hand,
    scene: &CollisionScene,
    x_wh: &Isometry3<f64>,
    q: &[f64],
    contacts: &[Contact],
) -> Result<f64> {
    let x_wl: Vec<Isometry3<f64>> = hand.link_poses(q)?.iter().map(|x| x_wh * x).collect();
    let model = &scene.model;
    let settings = &scene.settings;
    let mut deepest: f64 = 0.0;
    for link in 0..hand.links().len() {
        let exclude = contact_exclusion(hand, model, contacts, link, settings.contact_region);
        for obstacle in &scene.obstacles {
            for &s in model.link_shapes(link) {
                deepest = deepest.max(super::query::proven_depth(
                    &model.shapes()[s],
                    &x_wl,
                    &obstacle.mesh,
                    &obstacle.pose,
                    settings.tolerance,
                    exclude,
                ));
            }
        }
    }
    Ok(deepest)
}

/// [`check_collisions`] up to its first hit, link `first` tested before the
/// others: the same report when nothing collides, else one hit (not
/// necessarily the deepest). For a search that only asks whether a
/// configuration is collision-free, and whose last colliding link is likely
/// to collide again.
///
/// # Errors
/// As [`check_collisions`].
pub(crate) fn check_until_first_hit(
    hand: &Hand,
    scene: &CollisionScene,
    x_wh: &Isometry3<f64>,
    q: &[f64],
    contacts: &[Contact],
    first: usize,
) -> Result<CollisionReport> {
    scan(
        hand,
        scene,
        x_wh,
        q,
        contacts,
        Some(first),
        CollisionDepth::First,
    )
}

/// Every link against the obstacles and its later pair partners, in link
/// order; with `first_hit`, that link first and only up to the first hit.
/// `reported`: how far each shape's query into an object goes.
fn scan(
    hand: &Hand,
    scene: &CollisionScene,
    x_wh: &Isometry3<f64>,
    q: &[f64],
    contacts: &[Contact],
    first_hit: Option<usize>,
    reported: CollisionDepth,
) -> Result<CollisionReport> {
    let x_wl: Vec<Isometry3<f64>> = hand.link_poses(q)?.iter().map(|x| x_wh * x).collect();
    let model = &scene.model;
    let settings = &scene.settings;
    let mut hits = Vec::new();
    let object_boxes: Vec<_> = scene
        .obstacles
        .iter()
        .map(|o| o.mesh.trimesh().aabb(&to_pose(&o.pose)))
        .collect();
    // World poses and boxes of every shape, for the obstacles and the links.
    let frames = shape_frames(model, &x_wl);
    let (_, shape_boxes) = &frames;
    let link_pairs = if settings.self_collision {
        &scene.link_pairs[..]
    } else {
        &[][..]
    };
    let n = hand.links().len();
    let order = first_hit
        .filter(|&f| f < n)
        .into_iter()
        .chain((0..n).filter(|&l| Some(l) != first_hit));
    for link in order {
        let shapes = model.link_shapes(link);
        if shapes.is_empty() {
            continue;
        }
        let exclude = contact_exclusion(hand, model, contacts, link, settings.contact_region);
        for (oi, (obstacle, object_box)) in scene.obstacles.iter().zip(&object_boxes).enumerate() {
            let mut deepest: Option<(f64, Vector3<f64>)> = None;
            for &s in shapes {
                if !shape_boxes[s].intersects(object_box) {
                    continue;
                }
                let found = penetration_beyond(
                    &model.shapes()[s],
                    &x_wl,
                    &obstacle.mesh,
                    &obstacle.pose,
                    settings.tolerance,
                    exclude,
                    reported,
                );
                if let Some((depth, point)) = found {
                    if deepest.is_none_or(|(d, _)| depth > d) {
                        deepest = Some((depth, point));
                    }
                    if first_hit.is_some() {
                        break;
                    }
                }
            }
            if let Some((depth, point)) = deepest {
                hits.push(CollisionHit {
                    link,
                    other: CollisionOther::Object(oi),
                    depth,
                    point,
                });
                if first_hit.is_some() {
                    return Ok(CollisionReport { hits });
                }
            }
        }
        // The pairs are sorted: those of `link` are one run.
        let from = link_pairs.partition_point(|&(a, _)| a < link);
        for &(_, other) in link_pairs[from..].iter().take_while(|&&(a, _)| a == link) {
            if let Some((depth, point)) =
                link_pair_depth(model, link, other, &frames, settings.tolerance)
            {
                hits.push(CollisionHit {
                    link,
                    other: CollisionOther::Link(other),
                    depth,
                    point,
                });
                if first_hit.is_some() {
                    return Ok(CollisionReport { hits });
                }
            }
        }
    }
    Ok(CollisionReport { hits })
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use parry3d_f64::query::contact;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::collision::{CollisionSettings, HandCollision};

    /// The self-collision hits of the check are those of parry's contact
    /// query on every shape pair of every pair of links the model does not
    /// disable (no boxes, no overlap bounds), with the same depths.
    #[test]
    fn self_collisions_are_those_of_every_pair_by_parry() {
        let hand = Hand::dlr_hand2();
        let model = Arc::new(HandCollision::new(&hand).expect("a model"));
        let settings = CollisionSettings::default();
        let scene =
            CollisionScene::new(&hand, Arc::clone(&model), Vec::new(), settings).expect("a scene");
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        let n = hand.links().len();
        let mut colliding = 0;
        for _ in 0..300 {
            let q: Vec<f64> = hand
                .dofs()
                .iter()
                .map(|d| rng.random_range(d.lower..=d.upper))
                .collect();
            let report =
                check_collisions(&hand, &scene, &Isometry3::identity(), &q, &[]).expect("a check");
            let x_wl = hand.link_poses(&q).expect("poses");
            let mut expected = Vec::new();
            for a in 0..n {
                for b in a + 1..n {
                    if model.is_disabled(a, b) {
                        continue;
                    }
                    let mut deepest: Option<f64> = None;
                    for &sa in model.link_shapes(a) {
                        for &sb in model.link_shapes(b) {
                            let (shape_a, shape_b) = (&model.shapes()[sa], &model.shapes()[sb]);
                            let found = contact(
                                &to_pose(&shape_a.world_pose(&x_wl)),
                                &*shape_a.shape,
                                &to_pose(&shape_b.world_pose(&x_wl)),
                                &*shape_b.shape,
                                0.0,
                            );
                            if let Ok(Some(c)) = found {
                                let depth = -c.dist;
                                if depth > settings.tolerance && deepest.is_none_or(|d| depth > d) {
                                    deepest = Some(depth);
                                }
                            }
                        }
                    }
                    expected.extend(deepest.map(|d| (a, b, d)));
                }
            }
            let found: Vec<_> = report
                .hits
                .iter()
                .filter_map(|h| match h.other {
                    CollisionOther::Link(b) => Some((h.link, b, h.depth)),
                    CollisionOther::Object(_) => None,
                })
                .collect();
            assert_eq!(found, expected, "q = {q:?}");
            colliding += usize::from(!expected.is_empty());
        }
        assert!(colliding > 20, "{colliding} configurations collide");
    }

    /// `hand` and a closed 6 cm cube centred at (0.06, 0, 0.26) m in the
    /// world, with the default collision settings.
    fn block_scene(hand: &Hand) -> CollisionScene {
        use crate::collision::{test_shapes::closed_box, ObjectMesh, Obstacle};
        use nalgebra::Vector3;
        let model = Arc::new(HandCollision::new(hand).expect("a model"));
        let (v, t) = closed_box(Vector3::new(0.03, 0.03, 0.03));
        let block = Obstacle {
            mesh: Arc::new(ObjectMesh::new("block", &v, &t).expect("a mesh")),
            pose: Isometry3::translation(0.06, 0.0, 0.26),
        };
        CollisionScene::new(hand, model, vec![block], CollisionSettings::default())
            .expect("a scene")
    }

    /// The grid's proven depth is never more than the full check's deepest
    /// hit, and it is positive where the check finds a deep obstacle hit.
    #[test]
    fn the_proven_depth_is_at_most_the_checks() {
        let hand = Hand::dlr_hand2();
        let scene = block_scene(&hand);
        let mut rng = ChaCha8Rng::seed_from_u64(31);
        let (mut proven_deep, mut deep) = (0, 0);
        for _ in 0..300 {
            let q: Vec<f64> = hand
                .dofs()
                .iter()
                .map(|d| rng.random_range(d.lower..=d.upper))
                .collect();
            let x = Isometry3::translation(
                rng.random_range(-0.02..0.02),
                rng.random_range(-0.02..0.02),
                rng.random_range(-0.02..0.02),
            );
            let full = check_collisions(&hand, &scene, &x, &q, &[]).expect("a check");
            let proven = proven_object_depth(&hand, &scene, &x, &q, &[]).expect("a bound");
            let object_depth = full
                .hits
                .iter()
                .filter(|h| matches!(h.other, CollisionOther::Object(_)))
                .map(|h| h.depth)
                .fold(0.0, f64::max);
            assert!(
                proven <= object_depth,
                "proven {proven} m, check {object_depth} m, q = {q:?}"
            );
            if object_depth > 0.01 {
                deep += 1;
                proven_deep += usize::from(proven > 0.0);
            }
        }
        assert!(deep > 20, "{deep} deep configurations");
        assert!(
            proven_deep * 2 > deep,
            "{proven_deep} of {deep} deep ones proven"
        );
    }

    /// Up to its first hit, from any first link, the check agrees with the
    /// full one: collision-free exactly when it is, else one of its hits (the
    /// same link and other, no deeper), on the first link when that collides.
    #[test]
    fn the_first_hit_is_one_of_the_full_checks_hits() {
        let hand = Hand::dlr_hand2();
        let scene = block_scene(&hand);
        let n = hand.links().len();
        let mut rng = ChaCha8Rng::seed_from_u64(29);
        let mid = hand.mid_configuration();
        let (mut free, mut colliding) = (0, 0);
        for _ in 0..200 {
            // Within 40 % of mid range, where links seldom touch each other.
            let q: Vec<f64> = hand
                .dofs()
                .iter()
                .zip(&mid)
                .map(|(d, m)| m + 0.4 * (rng.random_range(d.lower..=d.upper) - m))
                .collect();
            let x = Isometry3::identity();
            let full = check_collisions(&hand, &scene, &x, &q, &[]).expect("a check");
            if full.collision_free() {
                free += 1;
            } else {
                colliding += 1;
            }
            for first in [0, 5, 10, n - 1] {
                let found =
                    check_until_first_hit(&hand, &scene, &x, &q, &[], first).expect("a check");
                assert_eq!(found.collision_free(), full.collision_free(), "q = {q:?}");
                let Some(hit) = found.hits.first() else {
                    continue;
                };
                assert_eq!(found.hits.len(), 1);
                let same = full
                    .hits
                    .iter()
                    .find(|h| h.link == hit.link && h.other == hit.other)
                    .unwrap_or_else(|| panic!("{hit:?} is not in {:?}", full.hits));
                assert!(hit.depth <= same.depth, "{hit:?} deeper than {same:?}");
                if full.hits.iter().any(|h| h.link == first) {
                    assert_eq!(hit.link, first, "q = {q:?}");
                }
            }
        }
        assert!(
            free > 20 && colliding > 20,
            "{free} free, {colliding} colliding"
        );
    }
}
