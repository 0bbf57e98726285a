//! From an object mesh to candidate contact sets and their grasp quality.
//!
//! * [`Surface`]: a validated triangle mesh (outward normals, areas, centroid,
//!   radius, a BVH for ray casts).
//! * [`sample_surface`]: area-weighted surface points.
//! * [`contact_sets`]: 2 to 5 finger sets (antipodal pairs by ray casts;
//!   opposed, side-by-side sets for 3 to 5), ranked by quality, on rayon.
//! * [`contact_wrenches`], [`hull_epsilon`], [`ferrari_canny`],
//!   [`is_force_closure`]: soft-finger contacts with linearised friction cones,
//!   the Ferrari-Canny epsilon from the 6-D convex hull of their wrenches.
//!
//! Frame: the object's own frame `O`; lengths in metres.

mod antipodal;
mod bound;
mod hull;
mod opposed;
mod sample;
mod sets;
mod surface;
mod wrench;

#[cfg(test)]
mod tests;

pub use antipodal::{MAX_CROSSINGS, RAY_TRIES};
pub use hull::{ferrari_canny, hull_epsilon, is_force_closure};
pub use opposed::OPPOSITION_ANGLE;
pub use sample::{sample_surface, SurfacePoint};
pub use sets::{
    contact_sets, ContactSetOptions, ContactSets, DEFAULT_MIN_SEPARATION, MAX_CONTACTS, MAX_SETS,
    MIN_CONTACTS, OVERSAMPLE,
};
pub use surface::{RayHit, Surface};
pub use wrench::{
    contact_wrenches, unit_normals, ContactModel, Wrench, DEFAULT_CONTACT_RADIUS, DEFAULT_EDGES,
    WRENCH_DIM,
};
