//! The kinds of collision shape a link carries, as the URDF states them.

use nalgebra::Vector3;

/// What a collision shape is, for drawing and reports (link frame `L` via `origin`).
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeKind {
    /// Box with full side lengths along its x, y, z (m).
    Box {
        /// Full sizes (m).
        size: Vector3<f64>,
    },
    /// Cylinder along its local z, centred (m).
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Full length (m).
        length: f64,
    },
    /// Sphere at its origin (m).
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// Capsule between two points of the shape frame (m).
    Capsule {
        /// First end (m).
        a: Vector3<f64>,
        /// Second end (m).
        b: Vector3<f64>,
        /// Radius (m).
        radius: f64,
    },
    /// Convex hull of a mesh, as triangles (shape frame, m).
    Convex {
        /// Hull vertices (m).
        vertices: Vec<Vector3<f64>>,
        /// Hull triangles (indices into `vertices`).
        faces: Vec<[u32; 3]>,
    },
}
