//! Mesh files read by the core (STL, OBJ, PLY) into NumPy arrays.

use std::path::PathBuf;

use grasp_core::collision::read_mesh_file;
use nalgebra::Vector3;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;

use crate::errors::option_error;
use crate::run::run;

/// Vertices `(V, 3)` and faces `(F, 3)` as NumPy arrays.
type MeshArrays<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>);

/// Read a triangle mesh file (STL, OBJ or PLY, by extension) in the Rust core.
///
/// Parameters
/// ----------
/// path : str or os.PathLike
///     The mesh file.
/// scale : float
///     Factor applied to every coordinate (e.g. 0.001 for millimetres); > 0.
///
/// Returns
/// -------
/// vertices : ndarray, shape (V, 3), float64
///     Scaled vertex positions, the file's frame, metres.
/// faces : ndarray, shape (F, 3), int64
///     Triangles as vertex indices (polygons triangulated; OBJ objects merged).
///
/// Raises
/// ------
/// HandFileError
///     The file cannot be opened.
/// MeshError
///     Another extension, malformed contents, or no triangle.
#[pyfunction]
#[pyo3(signature = (path, scale=1.0))]
pub(crate) fn read_mesh(py: Python<'_>, path: PathBuf, scale: f64) -> PyResult<MeshArrays<'_>> {
    if !(scale > 0.0 && scale.is_finite()) {
        return Err(
            option_error("scale", format!("must be positive and finite, got {scale}")).into(),
        );
    }
    let (vertices, triangles) = run(py, move || read_mesh_file(&path, &Vector3::repeat(scale)))?;
    let v = Array2::from_shape_fn((vertices.len(), 3), |(i, j)| vertices[i][j]);
    let f = Array2::from_shape_fn((triangles.len(), 3), |(i, j)| i64::from(triangles[i][j]));
    Ok((v.into_pyarray(py), f.into_pyarray(py)))
}
