//! A collision scene: the hand's collision model, the obstacles placed in the
//! world, and how collisions are judged and avoided.

use std::sync::Arc;

use nalgebra::Isometry3;

use super::hand_shapes::HandCollision;
use super::object::ObjectMesh;
use crate::error::{Error, Result};
use crate::model::hand::Hand;

/// An object mesh placed in the world by `X_WO` (world ← object).
#[derive(Debug, Clone)]
pub struct Obstacle {
    /// The mesh (object frame).
    pub mesh: Arc<ObjectMesh>,
    /// `X_WO`.
    pub pose: Isometry3<f64>,
}

/// What depth a collision report gives each colliding link against an object.
///
/// Which links collide is the same either way; only the depths differ.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum CollisionDepth {
    /// The depth of the first penetration beyond the tolerance that the check
    /// finds for each of the link's shapes (the distance grid's bound of a
    /// sample sphere's depth, a sample sphere's exact depth, or one
    /// triangle's): at most the deepest, often well below it when a link is
    /// deep in the object, at the cost of the verdict alone. On check-only
    /// thumb-index pinches of the YCB marker, mug and sponge (32 each), the
    /// first depths of the links hitting the object were a median 0.6-0.8 of
    /// the deepest (DLR Hand II 0.79, Allegro 0.59, Shadow 0.72), a tenth of
    /// them under 0.23-0.25 of it, and 27-37 % under half. The default.
    #[default]
    First,
    /// The deepest penetration of each of the link's shapes: the exact depth
    /// of every sample sphere and every triangle (parry's contact depth of the
    /// shape and the triangle: the translation that separates them) that the
    /// bounds leave open, each bound tested against the deepest so far. On
    /// the same pinches the check-only solves took 4.0-6.6 times as long on
    /// the DLR Hand II (median 0.18-0.24 ms to 0.97-1.18 ms), 1.0-3.3 times on
    /// the Allegro and Shadow hands.
    Deepest,
}

/// How collisions are judged and avoided (metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollisionSettings {
    /// Push the hand out of the obstacles (and, with `self_collision`, its
    /// links apart) during the solve: penalty rows on probes of the links
    /// (`collision::avoid`), repairs of colliding answers (none deeper than
    /// 12 mm), and a colliding answer only when no collision-free one is found.
    pub avoid: bool,
    /// Test the hand's links against each other (non-adjacent pairs).
    pub self_collision: bool,
    /// Penetration up to this depth is contact, not collision (m).
    pub tolerance: f64,
    /// On a finger's distal link and the links fixed to it (a fingertip link),
    /// triangles within this distance of its contact point are the intended
    /// contact and never a collision (m).
    pub contact_region: f64,
    /// During avoidance, clearance the penalty aims for (m): it acts on shapes
    /// closer than this to the object.
    pub margin: f64,
    /// The depth a report gives each link colliding with an object. Default
    /// [`CollisionDepth::First`]. The solver ranks colliding starts by the
    /// first depths either way: this changes the reports, never the answers.
    pub depth: CollisionDepth,
}

impl Default for CollisionSettings {
    fn default() -> Self {
        Self {
            avoid: false,
            self_collision: true,
            tolerance: 1e-3,
            contact_region: 0.015,
            margin: 1e-3,
            depth: CollisionDepth::First,
        }
    }
}

impl CollisionSettings {
    /// Checks that every distance is finite and non-negative.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] naming the bad setting.
    pub fn validate(&self) -> Result<()> {
        for (option, v) in [
            ("collision_tolerance", self.tolerance),
            ("contact_region", self.contact_region),
            ("collision_margin", self.margin),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::InvalidOption {
                    option,
                    message: format!("must be finite and >= 0 (m), got {v}"),
                });
            }
        }
        Ok(())
    }
}

/// The hand's collision model, the obstacles and the settings of one solve.
#[derive(Debug, Clone)]
pub struct CollisionScene {
    pub(crate) model: Arc<HandCollision>,
    pub(crate) obstacles: Vec<Obstacle>,
    pub(crate) settings: CollisionSettings,
    /// The link pairs `(a, b)`, `a < b`, tested against each other: both
    /// have shapes and the model does not disable them; sorted.
    pub(crate) link_pairs: Vec<(usize, usize)>,
}

impl CollisionScene {
    /// A scene for `hand`, whose collision model is `model`.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] for bad settings or a model built for another
    /// hand; [`Error::InvalidTransform`] for an obstacle pose that is not finite.
    pub fn new(
        hand: &Hand,
        model: Arc<HandCollision>,
        obstacles: Vec<Obstacle>,
        settings: CollisionSettings,
    ) -> Result<Self> {
        settings.validate()?;
        if !model.fits(hand) {
            return Err(Error::InvalidOption {
                option: "collision model",
                message: format!("built for another hand than '{}'", hand.name()),
            });
        }
        for (i, o) in obstacles.iter().enumerate() {
            if !o.pose.to_homogeneous().iter().all(|v| v.is_finite()) {
                return Err(Error::InvalidTransform {
                    what: format!("pose of obstacle {i} ('{}')", o.mesh.name()),
                    message: "not finite".into(),
                });
            }
        }
        let n = hand.links().len();
        let link_pairs = (0..n)
            .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
            .filter(|&(a, b)| {
                !model.is_disabled(a, b)
                    && !model.link_shapes(a).is_empty()
                    && !model.link_shapes(b).is_empty()
            })
            .collect();
        Ok(Self {
            model,
            obstacles,
            settings,
            link_pairs,
        })
    }

    /// The obstacles.
    #[must_use]
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The settings.
    #[must_use]
    pub fn settings(&self) -> &CollisionSettings {
        &self.settings
    }

    /// The hand's collision model.
    #[must_use]
    pub fn model(&self) -> &HandCollision {
        &self.model
    }
}

impl PartialEq for CollisionScene {
    /// Scenes are equal when they share the model and meshes and agree on poses and settings.
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.model, &other.model)
            && self.settings == other.settings
            && self.obstacles.len() == other.obstacles.len()
            && self
                .obstacles
                .iter()
                .zip(&other.obstacles)
                .all(|(a, b)| Arc::ptr_eq(&a.mesh, &b.mesh) && a.pose == b.pose)
    }
}
