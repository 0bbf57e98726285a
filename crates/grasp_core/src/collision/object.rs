//! Object meshes: triangles in the object frame `O` with a bounding-volume
//! hierarchy (parry's [`TriMesh`]), placed in the world by a pose `X_WO`.

use std::sync::{Arc, OnceLock};

use nalgebra::{Isometry3, Vector3};
use parry3d_f64::math::Vector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{TriMesh, TriMeshFlags, Triangle};

use super::convert::{from_vector, to_vector};
use super::field::SignedField;
use super::grid::DistanceGrid;
use crate::error::{Error, Result};

/// Largest accepted number of triangles. Building parry's mesh with its BVH
/// and pseudo-normals takes about 500 bytes per triangle (measured: 10 million
/// triangles, 4.7 GB and 49 s; the triangle balls add 32 bytes), so the limit
/// bounds one mesh near 10 GB.
pub const MAX_TRIANGLES: usize = 20_000_000;

/// A triangle mesh of an object, in its own frame `O` (metres).
///
/// The triangles should wind counter-clockwise seen from outside. When the mesh
/// is closed and consistently oriented, points inside it are recognised (a link
/// buried in the object counts as colliding even without crossing a triangle);
/// otherwise only crossings of the surface are found.
#[derive(Clone)]
pub struct ObjectMesh {
    name: String,
    mesh: TriMesh,
    /// Pseudo-normals were computed: inside tests are meaningful.
    oriented: bool,
    /// Bounds on the signed distance anywhere, for the fast decisions.
    grid: Arc<DistanceGrid>,
    /// Per triangle (parry's order): a ball holding it, centre (object frame,
    /// m) and radius (m), for rejecting triangles without reading them.
    balls: Arc<Vec<(Vector, f64)>>,
    /// The signed field of the avoidance rows, built on first use (shared by
    /// clones).
    field: Arc<OnceLock<SignedField>>,
}

impl std::fmt::Debug for ObjectMesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ObjectMesh")
            .field("name", &self.name)
            .field("triangles", &self.mesh.num_triangles())
            .field("oriented", &self.oriented)
            .field("grid_spacing", &self.grid.spacing())
            .finish_non_exhaustive()
    }
}

impl ObjectMesh {
    /// Builds a mesh from vertices (object frame, m) and triangles (vertex indices).
    ///
    /// # Errors
    /// [`Error::InvalidMesh`] for no triangle, an index out of range, more than
    /// [`MAX_TRIANGLES`] triangles, or only degenerate triangles;
    /// [`Error::NonFinite`] for a NaN or infinite coordinate.
    pub fn new(name: &str, vertices: &[Vector3<f64>], triangles: &[[u32; 3]]) -> Result<Self> {
        let invalid = |message: String| Error::InvalidMesh {
            name: name.to_owned(),
            message,
        };
        if triangles.is_empty() {
            return Err(invalid("no triangle".into()));
        }
        if triangles.len() > MAX_TRIANGLES {
            return Err(invalid(format!(
                "{} triangles exceed the limit of {MAX_TRIANGLES}",
                triangles.len()
            )));
        }
        check_mesh_arrays(name, vertices, triangles)?;
        let points: Vec<_> = vertices.iter().map(to_vector).collect();
        let oriented_flags = TriMeshFlags::ORIENTED | TriMeshFlags::MERGE_DUPLICATE_VERTICES;
        let (mesh, oriented) =
            match TriMesh::with_flags(points.clone(), triangles.to_vec(), oriented_flags) {
                Ok(m) => (m, true),
                Err(_) => (
                    TriMesh::new(points, triangles.to_vec())
                        .map_err(|e| invalid(format!("{e:?}")))?,
                    false,
                ),
            };
        let grid = Arc::new(DistanceGrid::build(&mesh, oriented));
        let balls = Arc::new(mesh.triangles().map(|t| triangle_ball(&t)).collect());
        Ok(Self {
            name: name.to_owned(),
            mesh,
            oriented,
            grid,
            balls,
            field: Arc::new(OnceLock::new()),
        })
    }

    /// The mesh's name (used in collision reports).
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of triangles.
    #[must_use]
    pub fn n_triangles(&self) -> usize {
        self.mesh.num_triangles()
    }

    /// True when inside tests are available (closed, consistently oriented mesh).
    #[must_use]
    pub fn is_oriented(&self) -> bool {
        self.oriented
    }

    /// The parry mesh (object frame).
    #[must_use]
    pub fn trimesh(&self) -> &TriMesh {
        &self.mesh
    }

    /// The distance grid (object frame).
    pub(crate) fn grid(&self) -> &DistanceGrid {
        &self.grid
    }

    /// The ball holding triangle `id`: centre (object frame, m), radius (m).
    pub(crate) fn triangle_ball(&self, id: u32) -> (Vector, f64) {
        self.balls[id as usize]
    }

    /// The signed field of the avoidance rows (object frame), built on the
    /// first call: 20-40 ms for a 16k-triangle YCB scan, on the calling
    /// thread (no rayon inside the lazy initialisation: a worker that stole
    /// work while initialising could re-enter it from another solve of a batch).
    pub(crate) fn field(&self) -> &SignedField {
        self.field
            .get_or_init(|| SignedField::build(&self.grid, &self.mesh, self.oriented))
    }

    /// Spacing of the distance grid (m), set by the object's size (see
    /// `collision::grid`): the bounds of [`Self::distance_bounds`] are within
    /// about twice this of each other near the surface.
    #[must_use]
    pub fn grid_spacing(&self) -> f64 {
        self.grid.spacing()
    }

    /// Guaranteed bounds `(lower, upper)` (m) on the signed distance of a world
    /// point to the mesh placed at `X_WO` (negative inside, when
    /// [`Self::is_oriented`]), from the distance grid in constant time; either
    /// may be infinite. [`Self::signed_distance`] lies between them for a
    /// closed, consistently oriented mesh (and for any mesh without an inside).
    #[must_use]
    pub fn distance_bounds(&self, x_wo: &Isometry3<f64>, p_w: &Vector3<f64>) -> (f64, f64) {
        let local = x_wo.inverse_transform_point(&(*p_w).into()).coords;
        self.grid.bounds(&local)
    }

    /// Signed distance of a world point to the surface of the mesh placed at
    /// `X_WO` (m): negative inside (when [`Self::is_oriented`]), with the
    /// closest surface point in the world.
    #[must_use]
    pub fn signed_distance(
        &self,
        x_wo: &Isometry3<f64>,
        p_w: &Vector3<f64>,
    ) -> (f64, Vector3<f64>) {
        let local = x_wo.inverse_transform_point(&(*p_w).into()).coords;
        let pt = to_vector(&local);
        let proj = self.mesh.project_local_point(pt, false);
        let closest = from_vector(proj.point);
        let d = (closest - local).norm();
        let world = (x_wo * nalgebra::Point3::from(closest)).coords;
        if self.oriented && self.mesh.contains_local_point(pt) {
            (-d, world)
        } else {
            (d, world)
        }
    }
}

/// A ball holding triangle `t`: its centroid, and the distance to its furthest corner.
fn triangle_ball(t: &Triangle) -> (Vector, f64) {
    let c = (t.a + t.b + t.c) / 3.0;
    let r = (t.a - c)
        .length()
        .max((t.b - c).length())
        .max((t.c - c).length());
    (c, r)
}

/// Checks the arrays of a triangle mesh named `name`: every coordinate finite, every
/// triangle index within the vertices (the checks every mesh of the core passes).
///
/// # Errors
/// [`Error::NonFinite`] for a NaN or infinite coordinate, [`Error::InvalidMesh`] for
/// an index out of range.
pub(crate) fn check_mesh_arrays(
    name: &str,
    vertices: &[Vector3<f64>],
    triangles: &[[u32; 3]],
) -> Result<()> {
    if vertices.iter().any(|v| !v.iter().all(|c| c.is_finite())) {
        return Err(Error::NonFinite {
            what: format!("vertices of mesh '{name}'"),
        });
    }
    if let Some(bad) = triangles
        .iter()
        .flatten()
        .find(|&&i| i as usize >= vertices.len())
    {
        return Err(Error::InvalidMesh {
            name: name.to_owned(),
            message: format!(
                "triangle index {bad} out of range for {} vertices",
                vertices.len()
            ),
        });
    }
    Ok(())
}
