//! The contact-set and quality constants of `grasp_core::planning`, as module
//! attributes of `_core`, so that the Python package states each once.

use grasp_core::planning::{
    DEFAULT_CONTACT_RADIUS, DEFAULT_EDGES, DEFAULT_MIN_SEPARATION, MAX_CONTACTS, MIN_CONTACTS,
    OPPOSITION_ANGLE, OVERSAMPLE, WRENCH_DIM,
};
use pyo3::prelude::*;

/// Adds the constants to the module `m`.
pub(crate) fn add(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("MIN_CONTACTS", MIN_CONTACTS)?;
    m.add("MAX_CONTACTS", MAX_CONTACTS)?;
    m.add("OVERSAMPLE", OVERSAMPLE)?;
    m.add("DEFAULT_MIN_SEPARATION", DEFAULT_MIN_SEPARATION)?;
    m.add("OPPOSITION_ANGLE", OPPOSITION_ANGLE)?;
    m.add("DEFAULT_EDGES", DEFAULT_EDGES)?;
    m.add("DEFAULT_CONTACT_RADIUS", DEFAULT_CONTACT_RADIUS)?;
    m.add("WRENCH_DIM", WRENCH_DIM)
}
