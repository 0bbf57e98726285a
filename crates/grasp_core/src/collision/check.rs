//! The collision check after a solve (paper section 3: "checked afterwards with
//! fast collision detection"): every hand shape against every obstacle (the
//! distance grid first, the mesh's BVH and exact contact queries for the parts
//! near the surface; see `query::penetration_beyond`), and non-adjacent links
//! against each other.

use nalgebra::{Isometry3, Vector3};

use parry3d_f64::bounding_volume::BoundingVolume;

use super::convert::to_pose;
use super::query::{link_pair_depth, penetration_beyond, shape_frames, Exclusion};
use super::scene::CollisionScene;
use crate::error::Result;
use crate::hand::Hand;
use crate::problem::Contact;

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

/// The ball around link `link`'s intended contact, if a contact's finger ends on it.
pub(crate) fn contact_exclusion(
    hand: &Hand,
    contacts: &[Contact],
    link: usize,
    region: f64,
) -> Exclusion {
    contacts
        .iter()
        .find(|c| hand.fingers()[c.finger].link == link)
        .map(|c| (c.point, region))
}

/// Checks the hand at wrist `X_WH` and DOF values `q` against the scene.
/// `contacts` are the intended contacts (their regions are not collisions).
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
    let x_wl: Vec<Isometry3<f64>> = hand.link_poses(q)?.iter().map(|x| x_wh * x).collect();
    let model = &scene.model;
    let settings = &scene.settings;
    let mut hits = Vec::new();
    let object_boxes: Vec<_> = scene
        .obstacles
        .iter()
        .map(|o| o.mesh.trimesh().aabb(&to_pose(&o.pose)))
        .collect();
    let frames = settings.self_collision.then(|| shape_frames(model, &x_wl));
    for link in 0..hand.links().len() {
        let shapes = model.link_shapes(link);
        if shapes.is_empty() {
            continue;
        }
        let exclude = contact_exclusion(hand, contacts, link, settings.contact_region);
        for (oi, (obstacle, object_box)) in scene.obstacles.iter().zip(&object_boxes).enumerate() {
            let mut deepest: Option<(f64, Vector3<f64>)> = None;
            for &s in shapes {
                let shape = &model.shapes()[s];
                let x_ws = shape.world_pose(&x_wl);
                if !shape
                    .shape
                    .compute_aabb(&to_pose(&x_ws))
                    .intersects(object_box)
                {
                    continue;
                }
                let found = penetration_beyond(
                    shape,
                    &x_wl,
                    &obstacle.mesh,
                    &obstacle.pose,
                    settings.tolerance,
                    exclude,
                );
                if let Some((depth, point)) = found {
                    if deepest.is_none_or(|(d, _)| depth > d) {
                        deepest = Some((depth, point));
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
            }
        }
        if let Some(frames) = &frames {
            for other in link + 1..hand.links().len() {
                if model.is_disabled(link, other) || model.link_shapes(other).is_empty() {
                    continue;
                }
                if let Some((depth, point)) =
                    link_pair_depth(model, link, other, frames, settings.tolerance)
                {
                    hits.push(CollisionHit {
                        link,
                        other: CollisionOther::Link(other),
                        depth,
                        point,
                    });
                }
            }
        }
    }
    Ok(CollisionReport { hits })
}
