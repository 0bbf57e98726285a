//! A signed distance field of an object mesh for the avoidance rows: one
//! signed value per node of the distance grid's lattice, interpolated
//! trilinearly, so that a probe's distance and its gradient cost eight loads
//! instead of a BVH query.
//!
//! Node values (object frame `O`, metres, negative inside):
//!
//! * within one spacing `h` of the surface (the grid's exact band): the exact
//!   unsigned distance with the side of parry's pseudo-normal test at the
//!   nearest surface point (as the exact queries decide inside);
//! * beyond: the grid's lower bound of the distance, with the side of the
//!   nearest band node more than `h/2` from the surface (a breadth-first
//!   sweep from those; band nodes within `h/2` keep their side but pass it to
//!   no one). A lattice link that crosses the surface has an end within `h/2`
//!   of it, so no side crosses the surface: on a closed mesh every node gets
//!   its true side, and on a mesh with holes the sides still come from the
//!   surface around each node, with no global inside test to be fooled by the
//!   hole.
//!
//! A mesh without pseudo-normals (not consistently oriented) has no inside:
//! every value is positive, and only the band around the surface pushes.
//!
//! The interpolated value `f(p) = Σ_c w_c(p) s_c` over the eight corners `c`
//! of the cell holding `p` (`w_c` the trilinear weights) is within about `h`
//! of the signed distance near the surface; its gradient `∇f` is the exact
//! derivative of that interpolant (constant along each cell's edges in one
//! axis, continuous in value across faces). It is an estimate, not a bound:
//! the check after the solve decides collisions with guaranteed bounds and
//! exact queries.

use std::collections::VecDeque;

use nalgebra::Vector3;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::TriMesh;

use super::convert::to_vector;
use super::grid::{Cells, DistanceGrid};

/// The signed field of one mesh on its grid's lattice (see the module docs).
#[derive(Debug, Clone)]
pub(crate) struct SignedField {
    origin: Vector3<f64>,
    /// `1 / h` for the lattice spacing `h` (1/m).
    inv_spacing: f64,
    dims: [usize; 3],
    cells: Cells,
    /// Signed value per node (m, negative inside).
    values: Vec<f32>,
}

impl SignedField {
    /// The field of `mesh` on the lattice of its `grid`; `oriented`: inside
    /// tests are meaningful.
    pub(crate) fn build(grid: &DistanceGrid, mesh: &TriMesh, oriented: bool) -> Self {
        let (origin, h, dims) = grid.lattice();
        let dist = grid.node_distances();
        let band: Vec<usize> = (0..dist.len()).filter(|&at| dist[at] < h).collect();
        let band_sides: Vec<i8> = band
            .iter()
            .map(|&at| {
                let inside = oriented
                    && mesh
                        .project_local_point_with_max_dist(
                            to_vector(&grid.node_at(at)),
                            false,
                            2.0 * h,
                        )
                        .is_some_and(|p| p.is_inside);
                if inside {
                    -1
                } else {
                    1
                }
            })
            .collect();
        let mut side = vec![0i8; dist.len()];
        let mut queue = VecDeque::with_capacity(band.len());
        for (&at, &s) in band.iter().zip(&band_sides) {
            side[at] = s;
            // Nodes within h/2 of the surface take their own side but pass it
            // on to no one: every lattice link across the surface has such an
            // end, so no side crosses the surface.
            if dist[at] > 0.5 * h {
                queue.push_back(at);
            }
        }
        while let Some(at) = queue.pop_front() {
            let s = side[at];
            for next in grid.neighbours(at) {
                if side[next] == 0 {
                    side[next] = s;
                    queue.push_back(next);
                }
            }
        }
        let values = dist
            .iter()
            .zip(&side)
            .map(|(&d, &s)| {
                // A lattice with no band (no triangle near any node) is all outside.
                let s = if s == 0 { 1.0 } else { f64::from(s) };
                (s * d) as f32
            })
            .collect();
        Self {
            origin,
            inv_spacing: 1.0 / h,
            dims,
            cells: Cells::new(dims),
            values,
        }
    }

    /// The interpolated signed distance (m) at the object-frame point `p_o`
    /// and its gradient (object frame); `None` off the lattice (at least two
    /// spacings outside the object's box).
    pub(crate) fn sample(&self, p_o: &Vector3<f64>) -> Option<(f64, Vector3<f64>)> {
        self.sample_below(p_o, f64::INFINITY)
    }

    /// [`Self::sample`] where the value is below `limit` (m), else `None`
    /// (the gradient is then not computed).
    pub(crate) fn sample_below(
        &self,
        p_o: &Vector3<f64>,
        limit: f64,
    ) -> Option<(f64, Vector3<f64>)> {
        let inv = self.inv_spacing;
        let rel = (p_o - self.origin) * inv;
        let cell = self.cells.locate(&rel)?;
        let t = [0, 1, 2].map(|a| rel[a] - f64::from(cell[a]));
        let [ci, cj, ck] = cell.map(|c| c as usize);
        let (nx, nxy) = (self.dims[0], self.dims[0] * self.dims[1]);
        let base = ci + nx * cj + nxy * ck;
        let v = |di: usize, dj: usize, dk: usize| {
            f64::from(self.values[base + di + nx * dj + nxy * dk])
        };
        let (c000, c100, c010, c110) = (v(0, 0, 0), v(1, 0, 0), v(0, 1, 0), v(1, 1, 0));
        let (c001, c101, c011, c111) = (v(0, 0, 1), v(1, 0, 1), v(0, 1, 1), v(1, 1, 1));
        let [x, y, z] = t;
        let lerp = |a: f64, b: f64, s: f64| a + (b - a) * s;
        // Along x first, then y, then z.
        let (c00, c10) = (lerp(c000, c100, x), lerp(c010, c110, x));
        let (c01, c11) = (lerp(c001, c101, x), lerp(c011, c111, x));
        let (c0, c1) = (lerp(c00, c10, y), lerp(c01, c11, y));
        let value = lerp(c0, c1, z);
        if value >= limit || value.is_nan() {
            return None;
        }
        let dx0 = lerp(c100 - c000, c110 - c010, y);
        let dx1 = lerp(c101 - c001, c111 - c011, y);
        let gx = lerp(dx0, dx1, z);
        let gy = lerp(c10 - c00, c11 - c01, z);
        let gz = c1 - c0;
        Some((value, Vector3::new(gx, gy, gz) * inv))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::convert::from_vector;

    /// A closed box of half sizes `half`, outward winding, as a parry mesh.
    fn box_mesh(half: Vector3<f64>) -> TriMesh {
        let (v, t) = crate::collision::test_shapes::closed_box(half);
        let v = v.iter().map(to_vector).collect();
        TriMesh::with_flags(v, t, parry3d_f64::shape::TriMeshFlags::ORIENTED).expect("box mesh")
    }

    #[test]
    fn field_matches_the_signed_distance_of_a_box_and_its_gradient_points_outward() {
        let half = Vector3::new(0.03, 0.02, 0.05);
        let mesh = box_mesh(half);
        let grid = DistanceGrid::build(&mesh, true);
        let field = SignedField::build(&grid, &mesh, true);
        let h = grid.spacing();
        let mut worst: f64 = 0.0;
        for k in 0..2000 {
            let u = |m: u32| f64::from((k * m + 7) % 1000) / 1000.0 - 0.5;
            let p = Vector3::new(0.08 * u(37), 0.06 * u(91), 0.12 * u(53));
            let exact = {
                let proj = mesh.project_local_point(to_vector(&p), false);
                let d = (from_vector(proj.point) - p).norm();
                if proj.is_inside {
                    -d
                } else {
                    d
                }
            };
            let Some((f, g)) = field.sample(&p) else {
                continue;
            };
            if exact.abs() < 0.5 * h {
                worst = worst.max((f - exact).abs());
                // Near a face (not an edge), the gradient is along that face's normal.
                let inner = half - p.abs();
                let face = inner.imin();
                let second = (0..3)
                    .filter(|&a| a != face)
                    .map(|a| inner[a])
                    .fold(f64::INFINITY, f64::min);
                if second > 3.0 * h {
                    let mut n = Vector3::zeros();
                    n[face] = p[face].signum();
                    // Its length is below 1 where a corner holds a lower bound.
                    assert!(
                        g.dot(&n) > 0.99 * g.norm() && g.norm() > 0.5,
                        "{p:?}: gradient {g:?}, normal {n:?}"
                    );
                }
            }
        }
        assert!(
            worst < 0.5 * h,
            "largest error within h/2 of the surface {worst} m (h = {h} m)"
        );
    }

    #[test]
    fn deep_inside_is_negative_and_far_outside_positive() {
        let mesh = box_mesh(Vector3::new(0.05, 0.05, 0.05));
        let grid = DistanceGrid::build(&mesh, true);
        let field = SignedField::build(&grid, &mesh, true);
        let (centre, _) = field.sample(&Vector3::zeros()).expect("on the lattice");
        assert!(centre < -0.03, "centre {centre}");
        let corner = Vector3::new(0.05, 0.05, 0.05) + Vector3::repeat(grid.spacing());
        let (outside, _) = field.sample(&corner).expect("on the lattice");
        assert!(outside > 0.0, "outside {outside}");
        // Not oriented: no inside.
        let unsigned = SignedField::build(&grid, &mesh, false);
        assert!(unsigned.sample(&Vector3::zeros()).expect("on").0 > 0.0);
    }
}
