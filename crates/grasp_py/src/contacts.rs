//! Contact-set generation and grasp quality (`grasp_core::planning`) across the boundary.

use grasp_core::planning::{
    self, ContactModel, ContactSetOptions, Wrench, DEFAULT_CONTACT_RADIUS, DEFAULT_EDGES,
    DEFAULT_MIN_SEPARATION, WRENCH_DIM,
};

// The signatures below spell the core's defaults as literals (so that Python's
// `help()` and stubtest see the values); they must stay equal to these.
const _: () = assert!(DEFAULT_EDGES == 8);
const _: () = assert!(DEFAULT_CONTACT_RADIUS.to_bits() == 0.005f64.to_bits());
const _: () = assert!(DEFAULT_MIN_SEPARATION.to_bits() == 0.01f64.to_bits());
use nalgebra::Vector3;
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;

use crate::conv::{count, non_negative, read_array, rows3, shape_str, vec3, vec_to_py};
use crate::errors::{shape_error, PyGraspError};
use crate::run::run;

/// `(K, n, 3)` points, `(K, n, 3)` normals and `(K,)` qualities.
type SetArrays<'py> = (
    Bound<'py, PyArray3<f64>>,
    Bound<'py, PyArray3<f64>>,
    Bound<'py, PyArray1<f64>>,
);

fn vectors(rows: Vec<[f64; 3]>) -> Vec<Vector3<f64>> {
    rows.into_iter().map(Vector3::from).collect()
}

/// Triangles from an `(F, 3)` array-like of integer vertex indices.
fn faces(obj: &Bound<'_, PyAny>) -> Result<Vec<[u32; 3]>, PyGraspError> {
    let (shape, values) = read_array(obj, "faces", "(F, 3)")?;
    if shape.len() != 2 || shape[1] != 3 {
        return Err(shape_error("faces", "(F, 3)", shape_str(&shape)));
    }
    let index = |x: f64| {
        if x.fract() == 0.0 && (0.0..=f64::from(u32::MAX)).contains(&x) {
            Ok(x as u32)
        } else {
            Err(shape_error(
                "faces",
                "non-negative integer vertex indices",
                format!("{x}"),
            ))
        }
    };
    values
        .chunks_exact(3)
        .map(|t| Ok([index(t[0])?, index(t[1])?, index(t[2])?]))
        .collect()
}

fn model(
    friction: f64,
    center: &Bound<'_, PyAny>,
    length: f64,
    edges: i128,
    contact_radius: f64,
) -> Result<ContactModel, PyGraspError> {
    Ok(ContactModel {
        friction,
        edges: count(edges, "edges")?,
        contact_radius,
        center: Vector3::from(vec3(center, "center")?),
        length,
    })
}

/// Checks a triangle mesh as contact-set generation does and returns the
/// torque reference and length of its grasp quality.
///
/// The surface is built (and kept for the calls that follow on the same mesh).
///
/// Parameters
/// ----------
/// vertices : array_like, shape (V, 3)
///     Mesh vertices, object frame, metres.
/// faces : array_like of int, shape (F, 3)
///     Triangles as vertex indices.
///
/// Returns
/// -------
/// centroid : ndarray, shape (3,)
///     Area-weighted centroid of the surface, object frame, metres.
/// radius : float
///     Largest distance from the centroid to a vertex, metres.
#[pyfunction]
pub(crate) fn surface_reference<'py>(
    py: Python<'py>,
    vertices: &Bound<'py, PyAny>,
    faces: &Bound<'py, PyAny>,
) -> PyResult<(Bound<'py, PyArray1<f64>>, f64)> {
    let vertices = vectors(rows3(vertices, "vertices")?);
    let triangles = self::faces(faces)?;
    let surface = run(py, move || {
        crate::surface_cache::surface(&vertices, &triangles)
    })?;
    let centroid = surface.centroid();
    Ok((vec_to_py(py, centroid.as_slice()), surface.radius()))
}

/// Candidate contact sets on a triangle mesh, ranked by Ferrari-Canny epsilon.
///
/// Parameters
/// ----------
/// vertices : array_like, shape (V, 3)
///     Mesh vertices, object frame, metres.
/// faces : array_like of int, shape (F, 3)
///     Triangles as vertex indices (a mesh wound inside out is flipped).
/// n_contacts : int
///     Contacts per set, 2 to 5 (contact 0 is the anchor, the thumb's).
/// count : int
///     Sets wanted; fewer when the surface does not offer enough.
/// seed : int
///     Seed of every random draw (the answer does not depend on the thread count).
/// friction : float
///     Coulomb friction coefficient of the sampling and the quality.
/// samples : int
///     Surface points sampled by area to form sets from.
/// min_separation : float
///     Smallest distance between two contacts of a set, metres.
/// max_span : float, optional
///     Largest distance between the anchor and any other contact, metres.
/// side_spacing : float, optional
///     Smallest distance between the side-by-side contacts 1..n-1, metres.
/// edges : int
///     Friction-cone edges of the quality.
/// contact_radius : float
///     Soft-contact patch radius of the quality, metres.
///
/// Returns
/// -------
/// points, normals : ndarray, shape (K, n, 3)
///     Contact points (metres) and outward unit normals, object frame, best first.
/// quality : ndarray, shape (K,)
///     Epsilon of each set (0 when not force closure), non-increasing.
#[pyfunction]
#[pyo3(signature = (
    vertices, faces, n_contacts, count, *, seed=0, friction=0.5, samples=2000,
    min_separation=0.01, max_span=None, side_spacing=None,
    edges=8, contact_radius=0.005
))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn contact_sets<'py>(
    py: Python<'py>,
    vertices: &Bound<'py, PyAny>,
    faces: &Bound<'py, PyAny>,
    n_contacts: i128,
    count: i128,
    seed: i128,
    friction: f64,
    samples: i128,
    min_separation: f64,
    max_span: Option<f64>,
    side_spacing: Option<f64>,
    edges: i128,
    contact_radius: f64,
) -> PyResult<SetArrays<'py>> {
    let vertices = vectors(rows3(vertices, "vertices")?);
    let triangles = self::faces(faces)?;
    let options = ContactSetOptions {
        n_contacts: self::count(n_contacts, "n_contacts")?,
        count: self::count(count, "count")?,
        seed: non_negative(seed, "seed")?,
        friction,
        samples: self::count(samples, "samples")?,
        min_separation,
        max_span,
        side_spacing,
        edges: self::count(edges, "edges")?,
        contact_radius,
    };
    let sets = run(py, move || {
        options.validate()?;
        let surface = crate::surface_cache::surface(&vertices, &triangles)?;
        planning::contact_sets(&surface, &options)
    })?;
    let (k, n) = (sets.len(), sets.n_contacts);
    let array = |v: &[Vector3<f64>]| Array3::from_shape_fn((k, n, 3), |(s, i, j)| v[s * n + i][j]);
    Ok((
        array(&sets.points).into_pyarray(py),
        array(&sets.normals).into_pyarray(py),
        vec_to_py(py, &sets.quality),
    ))
}

/// Primitive wrenches of soft-finger contacts with linearised friction cones.
///
/// Parameters
/// ----------
/// points, normals : array_like, shape (n, 3)
///     Contact points (object frame, metres) and outward normals (normalised here).
/// friction : float
///     Coulomb friction coefficient, >= 0.
/// center : array_like, shape (3,)
///     Torque reference point, object frame, metres.
/// length : float
///     Characteristic length dividing the torques, metres, > 0.
/// edges : int
///     Friction-cone edges per contact, >= 3.
/// contact_radius : float
///     Soft-contact patch radius, metres, >= 0.
///
/// Returns
/// -------
/// ndarray, shape (n * m, 6)
///     Rows (f, tau / L) contact by contact, m = edges + 2 (torsion generators)
///     or edges when friction * contact_radius is 0.
#[pyfunction]
#[pyo3(signature = (
    points, normals, *, friction, center, length, edges=8,
    contact_radius=0.005
))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn contact_wrenches<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    normals: &Bound<'py, PyAny>,
    friction: f64,
    center: &Bound<'py, PyAny>,
    length: f64,
    edges: i128,
    contact_radius: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let p = vectors(rows3(points, "points")?);
    let n = vectors(rows3(normals, "normals")?);
    let model = model(friction, center, length, edges, contact_radius)?;
    let w = run(py, move || planning::contact_wrenches(&p, &n, &model))?;
    Ok(Array2::from_shape_fn((w.len(), WRENCH_DIM), |(i, j)| w[i][j]).into_pyarray(py))
}

/// Distance from the origin to the boundary of the convex hull of the wrenches.
///
/// Parameters
/// ----------
/// wrenches : array_like, shape (k, 6)
///     Primitive wrenches.
///
/// Returns
/// -------
/// float
///     The Ferrari-Canny epsilon: > 0 when the origin is strictly inside the hull
///     (force closure), 0 otherwise or when the wrenches do not span 6-D.
#[pyfunction]
pub(crate) fn hull_epsilon(py: Python<'_>, wrenches: &Bound<'_, PyAny>) -> PyResult<f64> {
    let (shape, values) = read_array(wrenches, "wrenches", "(k, 6)")?;
    if shape.len() != 2 || shape[1] != WRENCH_DIM {
        return Err(shape_error("wrenches", "(k, 6)", shape_str(&shape)).into());
    }
    let w: Vec<Wrench> = values
        .chunks_exact(WRENCH_DIM)
        .map(|r| [r[0], r[1], r[2], r[3], r[4], r[5]])
        .collect();
    run(py, move || planning::hull_epsilon(&w))
}

/// Ferrari-Canny epsilon of one contact set (0 when not force closure).
///
/// Parameters
/// ----------
/// points, normals, friction, center, length, edges, contact_radius
///     As in :func:`contact_wrenches`.
///
/// Returns
/// -------
/// float
///     Epsilon, dimensionless (unit total normal force, torques divided by length).
#[pyfunction]
#[pyo3(signature = (
    points, normals, *, friction, center, length, edges=8,
    contact_radius=0.005
))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn ferrari_canny(
    py: Python<'_>,
    points: &Bound<'_, PyAny>,
    normals: &Bound<'_, PyAny>,
    friction: f64,
    center: &Bound<'_, PyAny>,
    length: f64,
    edges: i128,
    contact_radius: f64,
) -> PyResult<f64> {
    let p = vectors(rows3(points, "points")?);
    let n = vectors(rows3(normals, "normals")?);
    let model = model(friction, center, length, edges, contact_radius)?;
    run(py, move || planning::ferrari_canny(&p, &n, &model))
}
