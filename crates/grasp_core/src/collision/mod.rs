//! Hand–object and hand–self collisions with parry3d (f64).
//!
//! * [`ObjectMesh`]: an object's triangles in its frame `O` with a BVH and a
//!   distance grid (`grid.rs`: guaranteed bounds on the signed distance
//!   anywhere in constant time); placed in the world by `X_WO` as an
//!   [`Obstacle`].
//! * [`HandCollision`]: the URDF `<collision>` shapes of every link (boxes,
//!   cylinders, spheres, meshes as convex hulls), or fallback capsules.
//! * [`check_collisions`]: after a solve, each link against each obstacle and
//!   non-adjacent links against each other; penetration up to a tolerance, and
//!   any touch of a finger's distal link near its intended contact, is
//!   contact, not collision. The grid decides the shapes clearly apart from
//!   (or clearly deep in) the object; parry's exact queries (BVH, contact
//!   queries on triangles) run only on the parts of shapes near the surface,
//!   and contact queries (on triangles and between links) only where an
//!   overlap bound along separating directions leaves a penetration deeper
//!   than the tolerance possible (`query.rs`).
//! * Avoidance: probes on the hand's shapes closer than a
//!   clearance margin to an obstacle (by a signed field on the grid's
//!   lattice, `field.rs`) or to a non-adjacent link (by parry's point
//!   projections) become penalty residuals in the same Levenberg-Marquardt
//!   problem (the solver's `terms/avoidance.rs` states the rows and their
//!   Jacobian). A start whose
//!   verified answer collides, no deeper than 12 mm, is repaired with them;
//!   the answer is returned once it verifies and the check finds it
//!   collision-free.
//!
//! Frames: world `W`, hand root `H` (`X_WH` is the wrist pose), link `L`,
//! shape `S`, object `O`. Lengths in metres.

pub(crate) mod check;
pub(crate) mod convert;
mod field;
mod grid;
mod hand_model;
mod hand_shapes;
mod hull_support;
pub mod infer;
mod mesh_file;
mod object;
mod probes;
mod query;
pub(crate) mod scene;
mod shape;

pub use check::{check_collisions, CollisionHit, CollisionOther, CollisionReport};
pub(crate) use check::{check_until_first_hit, find_collisions, proven_object_depth};
pub use grid::{MAX_GRID_NODES, MIN_GRID_SPACING};
pub(crate) use hand_model::urdf_shape;
pub use hand_shapes::{HandCollision, LinkShape};
pub use mesh_file::{parse_mesh, read_mesh_file, MeshData, MeshFormat};
pub(crate) use object::check_mesh_arrays;
pub use object::{ObjectMesh, MAX_TRIANGLES};
pub use scene::{CollisionDepth, CollisionScene, CollisionSettings, Obstacle};
pub use shape::ShapeKind;

#[cfg(test)]
pub(crate) mod test_shapes {
    //! Shapes and scenes for the collision tests.

    use std::sync::Arc;

    use nalgebra::{Isometry3, Vector3};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use super::{CollisionScene, CollisionSettings, HandCollision, ObjectMesh, Obstacle};
    use crate::model::contact::GraspType;
    use crate::problem::generate::{reachable, GeneratedProblem};
    use crate::problem::grasp_problem::GraspProblem;
    use crate::Hand;

    /// A reachable thumb-index pinch of `hand` drawn from `seed`, with one box
    /// of half size `half` (m) centred at `centre(&generated)` (world frame)
    /// in an avoiding scene that checks the object only (the random fingers a
    /// problem is read off may touch each other): the problem, with the
    /// scene, and what it was generated from.
    pub(crate) fn thumb_index_pinch_with_box(
        hand: &Hand,
        seed: u64,
        half: f64,
        centre: impl Fn(&GeneratedProblem) -> Vector3<f64>,
    ) -> (GraspProblem, GeneratedProblem) {
        let fingers = [
            hand.finger_index("thumb").unwrap(),
            hand.finger_index("index").unwrap(),
        ];
        let grasp = [GraspType::Pinch; 2];
        let g = reachable(hand, &fingers, &grasp, &mut ChaCha8Rng::seed_from_u64(seed)).unwrap();
        let (v, t) = closed_box(Vector3::repeat(half));
        let c = centre(&g);
        let obstacle = Obstacle {
            mesh: Arc::new(ObjectMesh::new("box", &v, &t).unwrap()),
            pose: Isometry3::translation(c.x, c.y, c.z),
        };
        let settings = CollisionSettings {
            avoid: true,
            self_collision: false,
            ..CollisionSettings::default()
        };
        let model = Arc::new(HandCollision::new(hand).unwrap());
        let scene = CollisionScene::new(hand, model, vec![obstacle], settings).unwrap();
        let problem = GraspProblem::new(hand, &g.points, &g.normals, &["thumb", "index"], &grasp)
            .unwrap()
            .with_collision_scene(Arc::new(scene));
        (problem, g)
    }

    /// A closed box of half sizes `half` (m) centred at the origin: its corners
    /// and 12 triangles wound counter-clockwise seen from outside.
    pub(crate) fn closed_box(half: Vector3<f64>) -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
        let corners = (0..8)
            .map(|i| {
                let s = |b: usize| if i & b == 0 { -1.0 } else { 1.0 };
                Vector3::new(s(1) * half.x, s(2) * half.y, s(4) * half.z)
            })
            .collect();
        let quads = [
            [0, 4, 6, 2],
            [1, 3, 7, 5],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 2, 3, 1],
            [4, 5, 7, 6],
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        (corners, triangles)
    }

    /// `n` points spread evenly over the ellipsoid of semi-axes `half` (m)
    /// centred at the origin, along a Fibonacci spiral (the unit sphere for
    /// `half = (1, 1, 1)`).
    pub(crate) fn spiral_points(n: u32, half: Vector3<f64>) -> Vec<Vector3<f64>> {
        (0..n)
            .map(|k| {
                let a = f64::from(k) * 2.4;
                let z = 1.0 - 2.0 * (f64::from(k) + 0.5) / f64::from(n);
                let r = (1.0 - z * z).sqrt();
                Vector3::new(half.x * r * a.cos(), half.y * r * a.sin(), half.z * z)
            })
            .collect()
    }
}
