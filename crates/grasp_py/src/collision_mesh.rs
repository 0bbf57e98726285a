//! `CollisionMesh`: an object's triangle mesh with its BVH and distance grid.

use std::sync::Arc;

use grasp_core::collision::ObjectMesh;
use nalgebra::{Isometry3, Vector3};
use numpy::PyReadonlyArray2;
use pyo3::prelude::*;

use crate::conv::isometry;
use crate::errors::{shape_error, PyGraspError};
use crate::run::run;

/// A triangle mesh with a bounding-volume hierarchy, in its object frame (m).
///
/// Built by ``pinchgrasp.Mesh.core``; use :class:`pinchgrasp.Mesh` instead.
///
/// Parameters
/// ----------
/// vertices : ndarray, shape (V, 3), float64
///     Vertices, object frame, metres.
/// faces : ndarray, shape (F, 3), int64
///     Triangles as vertex indices.
/// name : str
///     Label used in collision reports.
#[pyclass(name = "CollisionMesh", module = "pinchgrasp", frozen)]
#[derive(Debug, Clone)]
pub(crate) struct PyCollisionMesh {
    pub(crate) inner: Arc<ObjectMesh>,
}

#[pymethods]
impl PyCollisionMesh {
    #[new]
    #[pyo3(signature = (vertices, faces, name = String::new()))]
    #[allow(clippy::needless_pass_by_value)]
    fn new(
        py: Python<'_>,
        vertices: PyReadonlyArray2<'_, f64>,
        faces: PyReadonlyArray2<'_, i64>,
        name: String,
    ) -> PyResult<Self> {
        let v = vertices.as_array();
        let f = faces.as_array();
        if v.ncols() != 3 {
            return Err(shape_error("vertices", "(V, 3)", format!("{:?}", v.shape())).into());
        }
        if f.ncols() != 3 {
            return Err(shape_error("faces", "(F, 3)", format!("{:?}", f.shape())).into());
        }
        let verts: Vec<Vector3<f64>> = v
            .rows()
            .into_iter()
            .map(|r| Vector3::new(r[0], r[1], r[2]))
            .collect();
        let mut tris = Vec::with_capacity(f.nrows());
        for r in f.rows() {
            let idx = |i: i64| {
                u32::try_from(i).map_err(|_| {
                    PyGraspError(grasp_core::Error::InvalidMesh {
                        name: name.clone(),
                        message: format!("face index {i} out of range"),
                    })
                })
            };
            tris.push([idx(r[0])?, idx(r[1])?, idx(r[2])?]);
        }
        let mesh = run(py, move || ObjectMesh::new(&name, &verts, &tris))?;
        Ok(Self {
            inner: Arc::new(mesh),
        })
    }

    /// The mesh's name.
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// Number of triangles.
    #[getter]
    fn n_triangles(&self) -> usize {
        self.inner.n_triangles()
    }

    /// True when the mesh is closed and consistently oriented, so that points
    /// inside it are recognised.
    #[getter]
    fn is_oriented(&self) -> bool {
        self.inner.is_oriented()
    }

    /// Return the signed distance (m) of a world point to the mesh placed at
    /// ``pose`` (X_WO, (4, 4)), negative inside when oriented.
    #[pyo3(signature = (point, pose = None))]
    fn signed_distance(&self, point: [f64; 3], pose: Option<&Bound<'_, PyAny>>) -> PyResult<f64> {
        let x_wo = pose
            .map(|p| isometry(p, "pose"))
            .transpose()?
            .unwrap_or_else(Isometry3::identity);
        if !point.iter().all(|v| v.is_finite()) {
            return Err(PyGraspError(grasp_core::Error::NonFinite {
                what: "point".into(),
            })
            .into());
        }
        Ok(self.inner.signed_distance(&x_wo, &Vector3::from(point)).0)
    }

    fn __repr__(&self) -> String {
        format!(
            "CollisionMesh({:?}, {} triangles)",
            self.inner.name(),
            self.inner.n_triangles()
        )
    }
}
