//! The surfaces of the last few meshes, so that repeated contact-set calls on one
//! mesh (the chunks of a dataset, the calls of a plan) build its BVH once.

use std::sync::{Arc, Mutex, PoisonError};

use grasp_core::planning::Surface;
use nalgebra::Vector3;

/// Meshes whose surfaces are kept (most recent first).
const KEPT: usize = 4;

/// The kept surfaces.
static RECENT: Mutex<Vec<Arc<Surface>>> = Mutex::new(Vec::new());

/// The surface of these vertices (object frame, m) and triangles: a kept one
/// built from the same data bit for bit, else a new one (then kept).
///
/// # Errors
/// As [`Surface::new`].
pub(crate) fn surface(
    vertices: &[Vector3<f64>],
    triangles: &[[u32; 3]],
) -> grasp_core::Result<Arc<Surface>> {
    let kept = |recent: &[Arc<Surface>]| {
        recent
            .iter()
            .find(|s| s.is_built_from(vertices, triangles))
            .cloned()
    };
    if let Some(s) = kept(&RECENT.lock().unwrap_or_else(PoisonError::into_inner)) {
        return Ok(s);
    }
    let built = Arc::new(Surface::new(vertices, triangles)?);
    let mut recent = RECENT.lock().unwrap_or_else(PoisonError::into_inner);
    recent.insert(0, Arc::clone(&built));
    recent.truncate(KEPT);
    Ok(built)
}
