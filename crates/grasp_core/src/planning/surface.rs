//! A validated triangle mesh with what contact sampling needs: outward face
//! normals, face areas, the torque reference and size of the object, and a
//! bounding-volume hierarchy (parry's [`TriMesh`]) for ray casts.

use nalgebra::Vector3;
use parry3d_f64::math::Vector;
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::TriMesh;

use crate::collision::check_mesh_arrays;
use crate::error::{Error, Result};

/// A surface hit by a ray: where, and the outward normal of the face hit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayHit {
    /// Distance along the ray's unit direction, metres.
    pub distance: f64,
    /// Hit point, object frame, metres.
    pub point: Vector3<f64>,
    /// Outward unit normal of the face hit, object frame.
    pub normal: Vector3<f64>,
    /// Index of the triangle hit.
    pub triangle: usize,
}

/// A triangle mesh in its object frame `O` (metres), validated once.
///
/// Face normals follow the right-hand rule of each triangle's winding; a mesh
/// wound inside out (negative enclosed signed volume) has them all flipped, so
/// that they point outwards. For an open scan the sign is still a vote of the
/// winding of most faces.
#[derive(Clone)]
pub struct Surface {
    vertices: Vec<Vector3<f64>>,
    triangles: Vec<[u32; 3]>,
    normals: Vec<Vector3<f64>>,
    areas: Vec<f64>,
    /// Running sum of `areas` (square metres), for area-weighted draws.
    cumulative: Vec<f64>,
    /// The last triangle of positive area (draws at the very end land on it).
    last_positive: usize,
    centroid: Vector3<f64>,
    radius: f64,
    bvh: TriMesh,
}

impl std::fmt::Debug for Surface {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Surface")
            .field("vertices", &self.vertices.len())
            .field("triangles", &self.triangles.len())
            .field("area", &self.area())
            .field("radius", &self.radius)
            .finish_non_exhaustive()
    }
}

impl Surface {
    /// Validates a mesh and computes its face normals, areas, centroid and radius.
    ///
    /// # Errors
    /// [`Error::InvalidMesh`] for no triangle, an index out of range or no face
    /// of positive area; [`Error::NonFinite`] for a NaN or infinite coordinate.
    pub fn new(vertices: &[Vector3<f64>], triangles: &[[u32; 3]]) -> Result<Self> {
        let invalid = |message: String| Error::InvalidMesh {
            name: "surface".to_owned(),
            message,
        };
        if triangles.is_empty() {
            return Err(invalid("no triangle".into()));
        }
        check_mesh_arrays("surface", vertices, triangles)?;
        let corners = |t: &[u32; 3]| t.map(|i| vertices[i as usize]);
        let mut normals = Vec::with_capacity(triangles.len());
        let mut areas = Vec::with_capacity(triangles.len());
        let mut six_volume = 0.0;
        for t in triangles {
            let [a, b, c] = corners(t);
            let cross = (b - a).cross(&(c - a));
            let double_area = cross.norm();
            areas.push(0.5 * double_area);
            normals.push(if double_area > 0.0 {
                cross / double_area
            } else {
                Vector3::zeros()
            });
            six_volume += a.dot(&b.cross(&c));
        }
        if six_volume < 0.0 {
            for n in &mut normals {
                *n = -*n;
            }
        }
        let cumulative: Vec<f64> = areas
            .iter()
            .scan(0.0, |sum, a| {
                *sum += a;
                Some(*sum)
            })
            .collect();
        let total = cumulative.last().copied().unwrap_or(0.0);
        if total.is_nan() || total <= 0.0 {
            return Err(invalid("no face of positive area".into()));
        }
        let last_positive = areas.iter().rposition(|&a| a > 0.0).unwrap_or(0);
        let centroid = triangles
            .iter()
            .zip(&areas)
            .map(|(t, area)| {
                let [a, b, c] = corners(t);
                (a + b + c) * (area / 3.0)
            })
            .sum::<Vector3<f64>>()
            / total;
        let radius = vertices
            .iter()
            .map(|v| (v - centroid).norm())
            .fold(0.0, f64::max);
        let points = vertices
            .iter()
            .map(|v| Vector::new(v.x, v.y, v.z))
            .collect();
        let bvh =
            TriMesh::new(points, triangles.to_vec()).map_err(|e| invalid(format!("{e:?}")))?;
        Ok(Self {
            vertices: vertices.to_vec(),
            triangles: triangles.to_vec(),
            normals,
            areas,
            cumulative,
            last_positive,
            centroid,
            radius,
            bvh,
        })
    }

    /// Whether this surface was built from exactly these vertices (bit for bit)
    /// and triangles, so that a caller may reuse it instead of building again.
    #[must_use]
    pub fn is_built_from(&self, vertices: &[Vector3<f64>], triangles: &[[u32; 3]]) -> bool {
        self.triangles == triangles
            && self.vertices.len() == vertices.len()
            && self.vertices.iter().zip(vertices).all(|(a, b)| {
                a.iter()
                    .zip(b.iter())
                    .all(|(x, y)| x.to_bits() == y.to_bits())
            })
    }

    /// Number of triangles.
    #[must_use]
    pub fn n_triangles(&self) -> usize {
        self.triangles.len()
    }

    /// The three corners of triangle `i`, object frame, metres.
    #[must_use]
    pub fn corners(&self, i: usize) -> [Vector3<f64>; 3] {
        self.triangles[i].map(|k| self.vertices[k as usize])
    }

    /// Outward unit normal of triangle `i` (zero for a degenerate one).
    #[must_use]
    pub fn normal(&self, i: usize) -> Vector3<f64> {
        self.normals[i]
    }

    /// Area of triangle `i`, square metres.
    #[must_use]
    pub fn triangle_area(&self, i: usize) -> f64 {
        self.areas[i]
    }

    /// Total surface area, square metres.
    #[must_use]
    pub fn area(&self) -> f64 {
        self.cumulative.last().copied().unwrap_or(0.0)
    }

    /// The triangle whose share of the running area sum holds `a` (square
    /// metres, in `[0, area)`): a draw of `a` uniform in that range picks a
    /// triangle with probability proportional to its area.
    #[must_use]
    pub fn triangle_at_area(&self, a: f64) -> usize {
        self.cumulative
            .partition_point(|&c| c <= a)
            .min(self.last_positive)
    }

    /// Area-weighted centroid of the surface, object frame, metres: the torque
    /// reference of the grasp quality (a stand-in for the centre of mass that
    /// also works for open scans).
    #[must_use]
    pub fn centroid(&self) -> Vector3<f64> {
        self.centroid
    }

    /// Largest distance from [`Self::centroid`] to a vertex, metres: the
    /// object's size, the characteristic length of the grasp quality.
    #[must_use]
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The first surface crossing of the ray from `origin` along the unit
    /// `direction` within `max_distance` metres, with the outward normal of the
    /// face crossed.
    #[must_use]
    pub fn cast_ray(
        &self,
        origin: &Vector3<f64>,
        direction: &Vector3<f64>,
        max_distance: f64,
    ) -> Option<RayHit> {
        let ray = Ray::new(
            Vector::new(origin.x, origin.y, origin.z),
            Vector::new(direction.x, direction.y, direction.z),
        );
        let hit = self
            .bvh
            .cast_local_ray_and_get_normal(&ray, max_distance, false)?;
        let triangle = hit.subshape as usize;
        let distance = hit.time_of_impact;
        Some(RayHit {
            distance,
            point: origin + direction * distance,
            normal: *self.normals.get(triangle)?,
            triangle,
        })
    }
}
