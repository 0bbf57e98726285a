//! A distance grid of an object mesh: guaranteed bounds on the signed
//! distance at any point in O(1), so that hand shapes clearly apart from the
//! object (or clearly inside it) are decided without BVH queries, and only the
//! near-surface ones go to parry's exact queries.
//!
//! Nodes sit on a regular lattice of spacing `h` over the object's box padded
//! by [`PAD_CELLS`] cells (object frame `O`, metres). Each node stores
//!
//! * `u`: the unsigned distance to the surface, **exact** when below `h` (from
//!   every triangle whose box, grown by `h`, holds the node), otherwise a
//!   **lower bound** `max(h, e(n) − h√3/2)` with `e(n)` the Euclidean distance
//!   transform to the *seed* nodes (`u ≤ h√3/2`). Every surface point `s` has a
//!   seed within `h√3/2` (its nearest node), so `u(p) = |p − s| ≥ e(p) − h√3/2`.
//! * its side: outside, inside, or unknown. The ball of radius `u(n)` around a
//!   node holds no surface, so two neighbours with `u > h/2` each are on the
//!   same side; sides are flood-filled over those links and one exact inside
//!   test (parry's pseudo-normals) per connected component decides each.
//!   Nodes within `h/2` of the surface keep an unknown side. A mesh with a hole
//!   wider than about `h` joins inside and outside in one component: eight
//!   more tests per component (spread over it, and its deepest node) must
//!   agree with the first, or the component's side stays unknown. A mesh that
//!   is not oriented has no inside: every node is outside (as for the exact
//!   queries).
//!
//! The signed distance `sd` is 1-Lipschitz, so each corner `n` of the cell
//! holding `p`, at `δ = |p − n|`, bounds it: when `u(n) > δ`, `p` lies in the
//! node's empty ball, on its side, with `|sd(p)| ≥ u(n) − δ`; when `u(n)` is
//! exact, `|sd(p)| ≤ u(n) + δ`. [`DistanceGrid::bounds`] intersects the eight
//! corners' bounds; outside the lattice the distance to the object's box is a
//! lower bound. The bounds hold for a closed, consistently oriented mesh (for
//! which the pseudo-normal side is the true side); they are within about `2h`
//! of each other near the surface.

use nalgebra::Vector3;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::TriMesh;

use super::convert::{from_vector, to_vector};

/// Largest number of grid nodes (8 bytes of distance and 1 of side each:
/// 2.4 MB per mesh). Sets the spacing of large objects: a 12 cm mug gets about
/// 1.6 mm, against triangles of about 3 mm for 16k triangles.
pub const MAX_GRID_NODES: usize = 1 << 18;
/// Smallest grid spacing (m): finer buys little once it is below the hand's
/// collision tolerance (1 mm) and costs memory as its cube.
pub const MIN_GRID_SPACING: f64 = 0.5e-3;
/// Padding of the lattice around the object's box, in cells.
const PAD_CELLS: usize = 2;
/// Largest number of exact inside tests while building (one per connected
/// component of far nodes, a few microseconds each); later components keep an
/// unknown side, which only makes queries there fall back to exact ones.
const MAX_SIDE_QUERIES: usize = 4096;
/// Exact inside tests per connected component beyond its first (spread over
/// it, and its deepest node) that must agree with the first.
const SIDE_CHECKS: usize = 8;
/// Subtracted from lower and added to upper bounds (m), for rounding.
const ROUNDING: f64 = 1e-9;

/// The side of a node.
const OUTSIDE: i8 = 1;
const INSIDE: i8 = -1;
const UNKNOWN: i8 = 0;

/// The distance grid of one mesh (object frame, metres). See the module docs.
#[derive(Debug, Clone)]
pub(crate) struct DistanceGrid {
    origin: Vector3<f64>,
    spacing: f64,
    dims: [usize; 3],
    cells: Cells,
    /// Unsigned distance per node: exact below `spacing`, else a lower bound.
    dist: Vec<f64>,
    /// Side per node: [`OUTSIDE`], [`INSIDE`] or [`UNKNOWN`].
    side: Vec<i8>,
    box_min: Vector3<f64>,
    box_max: Vector3<f64>,
}

impl DistanceGrid {
    /// Builds the grid of `mesh`; `oriented`: inside tests are meaningful.
    pub(crate) fn build(mesh: &TriMesh, oriented: bool) -> Self {
        let aabb = mesh.local_aabb();
        let (box_min, box_max) = (from_vector(aabb.mins), from_vector(aabb.maxs));
        let extent = box_max - box_min;
        let pad = PAD_CELLS as f64;
        let dims_for = |h: f64| -> [usize; 3] {
            [0, 1, 2].map(|a| ((extent[a] / h).ceil() as usize) + 2 * PAD_CELLS + 1)
        };
        let count = |d: [usize; 3]| d[0].saturating_mul(d[1]).saturating_mul(d[2]);
        let volume = (extent.x + 2.0 * pad * MIN_GRID_SPACING)
            * (extent.y + 2.0 * pad * MIN_GRID_SPACING)
            * (extent.z + 2.0 * pad * MIN_GRID_SPACING);
        let mut spacing = MIN_GRID_SPACING.max((volume / MAX_GRID_NODES as f64).cbrt());
        while count(dims_for(spacing)) > MAX_GRID_NODES {
            spacing *= 1.02;
        }
        let dims = dims_for(spacing);
        let origin = box_min - Vector3::repeat(pad * spacing);
        let mut grid = Self {
            origin,
            spacing,
            dims,
            cells: Cells::new(dims),
            dist: Vec::new(),
            side: Vec::new(),
            box_min,
            box_max,
        };
        let squared = grid.rasterise(mesh);
        grid.dist = grid.distances(&squared);
        grid.side = grid.sides(mesh, oriented);
        grid
    }

    /// Grid spacing (m).
    pub(crate) fn spacing(&self) -> f64 {
        self.spacing
    }

    /// The lattice: origin (object frame, m), spacing (m) and nodes per axis;
    /// node `(i, j, k)` sits at `origin + spacing · (i, j, k)`, index
    /// `i + nx (j + ny k)`.
    pub(crate) fn lattice(&self) -> (Vector3<f64>, f64, [usize; 3]) {
        (self.origin, self.spacing, self.dims)
    }

    /// Unsigned distance per node (m): exact below the spacing, else a lower
    /// bound (module docs).
    pub(crate) fn node_distances(&self) -> &[f64] {
        &self.dist
    }

    fn index(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.dims[0] * (j + self.dims[1] * k)
    }

    fn node(&self, i: usize, j: usize, k: usize) -> Vector3<f64> {
        self.origin + self.spacing * Vector3::new(i as f64, j as f64, k as f64)
    }

    /// Position (object frame, m) of the node with index `at`.
    pub(crate) fn node_at(&self, at: usize) -> Vector3<f64> {
        let [nx, ny, _] = self.dims;
        self.node(at % nx, (at / nx) % ny, at / (nx * ny))
    }

    /// The lattice neighbours of the node with index `at`, along −x, +x, −y,
    /// +y, −z, +z (those on the lattice), in that order.
    pub(crate) fn neighbours(&self, at: usize) -> impl Iterator<Item = usize> {
        let [nx, ny, nz] = self.dims;
        let (i, j, k) = (at % nx, (at / nx) % ny, at / (nx * ny));
        [
            (i > 0).then(|| at - 1),
            (i + 1 < nx).then_some(at + 1),
            (j > 0).then(|| at - nx),
            (j + 1 < ny).then_some(at + nx),
            (k > 0).then(|| at - nx * ny),
            (k + 1 < nz).then_some(at + nx * ny),
        ]
        .into_iter()
        .flatten()
    }

    /// Squared exact distances of the nodes within one spacing of a triangle
    /// (infinite elsewhere).
    fn rasterise(&self, mesh: &TriMesh) -> Vec<f64> {
        let h = self.spacing;
        let n = self.dims.iter().product();
        let mut squared = vec![f64::INFINITY; n];
        let range = |lo: f64, hi: f64, axis: usize| {
            let a = ((lo - h - self.origin[axis]) / h).ceil().max(0.0) as usize;
            let b = ((hi + h - self.origin[axis]) / h).floor().max(0.0) as usize;
            (a, b.min(self.dims[axis] - 1))
        };
        for tri in mesh.triangles() {
            let (a, b, c) = (from_vector(tri.a), from_vector(tri.b), from_vector(tri.c));
            let lo = a.inf(&b).inf(&c);
            let hi = a.sup(&b).sup(&c);
            let normal = (b - a).cross(&(c - a));
            let unit = (normal.norm() > 0.0).then(|| normal.normalize());
            let (i0, i1) = range(lo.x, hi.x, 0);
            let (j0, j1) = range(lo.y, hi.y, 1);
            let (k0, k1) = range(lo.z, hi.z, 2);
            for k in k0..=k1 {
                for j in j0..=j1 {
                    for i in i0..=i1 {
                        let p = self.node(i, j, k);
                        if unit.is_some_and(|u| u.dot(&(p - a)).abs() > h) {
                            continue;
                        }
                        let d2 = point_triangle_squared(&p, &a, &b, &c);
                        let idx = self.index(i, j, k);
                        if d2 < squared[idx] {
                            squared[idx] = d2;
                        }
                    }
                }
            }
        }
        squared
    }

    /// Per node: the exact distance below one spacing, else the lower bound
    /// from the distance transform to the seeds (module docs).
    fn distances(&self, squared: &[f64]) -> Vec<f64> {
        let h = self.spacing;
        let half_diagonal = 0.5 * 3f64.sqrt() * h;
        let seed_limit = half_diagonal * half_diagonal * (1.0 + 1e-9);
        let mut transform: Vec<f64> = squared
            .iter()
            .map(|&d2| if d2 <= seed_limit { 0.0 } else { f64::INFINITY })
            .collect();
        squared_distance_transform(&mut transform, self.dims);
        squared
            .iter()
            .zip(&transform)
            .map(|(&d2, &t)| {
                if d2 < h * h {
                    d2.sqrt()
                } else {
                    h.max(h * t.sqrt() - half_diagonal)
                }
            })
            .collect()
    }

    /// Sides of the nodes (module docs).
    fn sides(&self, mesh: &TriMesh, oriented: bool) -> Vec<i8> {
        let n = self.dist.len();
        if !oriented {
            return vec![OUTSIDE; n];
        }
        let half = 0.5 * self.spacing;
        let mut side = vec![UNKNOWN; n];
        let mut seen = vec![false; n];
        let mut queue: Vec<usize> = Vec::new();
        let mut members: Vec<usize> = Vec::new();
        let mut queries = 0;
        for start in 0..n {
            if seen[start] || self.dist[start] <= half {
                continue;
            }
            let value = if queries < MAX_SIDE_QUERIES {
                queries += 1;
                if mesh.contains_local_point(to_vector(&self.node_at(start))) {
                    INSIDE
                } else {
                    OUTSIDE
                }
            } else {
                UNKNOWN
            };
            seen[start] = true;
            queue.clear();
            queue.push(start);
            members.clear();
            while let Some(at) = queue.pop() {
                side[at] = value;
                members.push(at);
                for next in self.neighbours(at) {
                    if !seen[next] && self.dist[next] > half {
                        seen[next] = true;
                        queue.push(next);
                    }
                }
            }
            // A mesh with a hole wider than the spacing joins its inside to its
            // outside in one component, which one test would label wholesale.
            // Test a few more members, spread over the component and its
            // deepest node: any disagreement leaves the whole component unknown
            // (queries there fall back to the exact ones).
            if value != UNKNOWN && members.len() > 1 {
                let deepest = members
                    .iter()
                    .copied()
                    .max_by(|&a, &b| self.dist[a].total_cmp(&self.dist[b]))
                    .unwrap_or(start);
                let last = members.len() - 1;
                let spread = (1..SIDE_CHECKS).map(|m| members[m * last / (SIDE_CHECKS - 1)]);
                let disagree = std::iter::once(deepest).chain(spread).any(|at| {
                    queries += 1;
                    let inside = mesh.contains_local_point(to_vector(&self.node_at(at)));
                    inside != (value == INSIDE)
                });
                if disagree {
                    for &at in &members {
                        side[at] = UNKNOWN;
                    }
                }
            }
        }
        side
    }

    /// Guaranteed bounds `(lower, upper)` on the signed distance (m, negative
    /// inside) of the object-frame point `p_o`; either may be infinite.
    pub(crate) fn bounds(&self, p_o: &Vector3<f64>) -> (f64, f64) {
        let h = self.spacing;
        let rel = (p_o - self.origin) / h;
        let [nx, ny, _] = self.dims;
        let Some(cell) = self.cells.locate(&rel) else {
            // Off the lattice: outside the object's box, at least this far.
            let below = (self.box_min - p_o).sup(&Vector3::zeros());
            let above = (p_o - self.box_max).sup(&Vector3::zeros());
            return ((below + above).norm() - ROUNDING, f64::INFINITY);
        };
        // Squared offsets (lattice units) from the cell's low and high corner
        // along each axis: `δ = h |rel − node|`.
        let squares = [0, 1, 2].map(|a| {
            let f = rel[a] - f64::from(cell[a]);
            [f * f, (1.0 - f) * (1.0 - f)]
        });
        let [ci, cj, ck] = cell.map(|c| c as usize);
        let base = self.index(ci, cj, ck);
        let (sy, sz) = (nx, nx * ny);
        let (mut lower, mut upper) = (f64::NEG_INFINITY, f64::INFINITY);
        for corner in 0..8 {
            let (bx, by, bz) = (corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
            let idx = base + bx + by * sy + bz * sz;
            let (u, side) = (self.dist[idx], self.side[idx]);
            let exact = u < h;
            if !exact && side == UNKNOWN {
                // Neither an upper bound nor a side: nothing to add.
                continue;
            }
            let delta = h * (squares[0][bx] + squares[1][by] + squares[2][bz]).sqrt();
            if exact {
                lower = lower.max(-(u + delta));
                upper = upper.min(u + delta);
            }
            if u > delta {
                match side {
                    OUTSIDE => lower = lower.max(u - delta),
                    INSIDE => upper = upper.min(delta - u),
                    _ => {}
                }
            }
        }
        (lower - ROUNDING, upper + ROUNDING)
    }
}

impl DistanceGrid {
    /// True when the grid proves the signed distance of `p_o` above
    /// `threshold` (m): the same as `bounds(p_o).0 > threshold`, stopping at
    /// the first corner that proves it.
    pub(crate) fn lower_exceeds(&self, p_o: &Vector3<f64>, threshold: f64) -> bool {
        let h = self.spacing;
        let rel = (p_o - self.origin) / h;
        let Some(cell) = self.cells.locate(&rel) else {
            return self.bounds(p_o).0 > threshold;
        };
        let cell = cell.map(|c| c as usize);
        let need = threshold + ROUNDING;
        for corner in 0..8 {
            let (i, j, k) = (
                cell[0] + (corner & 1),
                cell[1] + ((corner >> 1) & 1),
                cell[2] + ((corner >> 2) & 1),
            );
            let idx = self.index(i, j, k);
            let (u, side) = (self.dist[idx], self.side[idx]);
            if side != OUTSIDE || u <= need {
                continue;
            }
            if u - (p_o - self.node(i, j, k)).norm() > need {
                return true;
            }
        }
        false
    }
}

/// Which cell of a lattice holds a point: per axis, the largest lattice
/// coordinate (`dims − 1`) and the index of the last cell (`dims − 2`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Cells {
    top: [f64; 3],
    last: [i32; 3],
}

impl Cells {
    /// The cells of a lattice of `dims` nodes per axis (each at least 2 and
    /// below 2³¹; [`MAX_GRID_NODES`] keeps them far below).
    pub(crate) fn new(dims: [usize; 3]) -> Self {
        Self {
            top: dims.map(|n| (n - 1) as f64),
            // Saturating: no lattice comes near (at most MAX_GRID_NODES nodes).
            last: dims.map(|n| i32::try_from(n - 2).unwrap_or(i32::MAX)),
        }
    }

    /// The low corner of the cell holding `rel` (lattice units from the
    /// origin); `None` off the lattice or for NaN. A point on the far face is
    /// in the last cell.
    #[inline]
    pub(crate) fn locate(&self, rel: &Vector3<f64>) -> Option<[i32; 3]> {
        let mut cell = [0; 3];
        for a in 0..3 {
            if !(rel[a] >= 0.0 && rel[a] <= self.top[a]) {
                return None;
            }
            // In `[0, top]`, far below 2³¹: truncation is the floor (no libm
            // call, and no unsigned conversion).
            cell[a] = (rel[a] as i32).min(self.last[a]);
        }
        Some(cell)
    }
}

/// Squared distance from `p` to the triangle `abc` (Ericson, Real-Time
/// Collision Detection, 5.1.5).
fn point_triangle_squared(
    p: &Vector3<f64>,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    c: &Vector3<f64>,
) -> f64 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.norm_squared();
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.norm_squared();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (p - (a + ab * v)).norm_squared();
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.norm_squared();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (p - (a + ac * w)).norm_squared();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (p - (b + (c - b) * w)).norm_squared();
    }
    let denom = va + vb + vc;
    if denom.abs() < f64::MIN_POSITIVE {
        // Degenerate triangle: the nearest of its edges' ends.
        return ap
            .norm_squared()
            .min(bp.norm_squared())
            .min(cp.norm_squared());
    }
    let (v, w) = (vb / denom, vc / denom);
    (p - (a + ab * v + ac * w)).norm_squared()
}

/// In place: `f` (0 at seeds, infinite elsewhere, on a lattice of `dims`)
/// becomes the squared Euclidean distance to the nearest seed, in lattice
/// units (Felzenszwalb and Huttenlocher, one separable pass per axis).
fn squared_distance_transform(f: &mut [f64], dims: [usize; 3]) {
    let longest = dims.iter().copied().max().unwrap_or(0);
    let mut line = vec![0.0; longest];
    let mut out = vec![0.0; longest];
    let mut hull = vec![0usize; longest];
    let mut bounds = vec![0.0; longest + 1];
    let strides = [1, dims[0], dims[0] * dims[1]];
    for axis in 0..3 {
        let (n, stride) = (dims[axis], strides[axis]);
        let others: Vec<usize> = (0..3).filter(|&a| a != axis).collect();
        for u in 0..dims[others[0]] {
            for v in 0..dims[others[1]] {
                let base = u * strides[others[0]] + v * strides[others[1]];
                for (q, slot) in line[..n].iter_mut().enumerate() {
                    *slot = f[base + q * stride];
                }
                transform_line(&line[..n], &mut out[..n], &mut hull, &mut bounds);
                for (q, &value) in out[..n].iter().enumerate() {
                    f[base + q * stride] = value;
                }
            }
        }
    }
}

/// One line of [`squared_distance_transform`]: the lower envelope of the
/// parabolas `(q − p)² + f(p)` over the finite `f(p)`.
fn transform_line(f: &[f64], out: &mut [f64], hull: &mut [usize], bounds: &mut [f64]) {
    let Some(first) = f.iter().position(|v| v.is_finite()) else {
        out.fill(f64::INFINITY);
        return;
    };
    let meet = |f: &[f64], p: usize, q: usize| {
        let (pf, qf) = (p as f64, q as f64);
        ((f[q] + qf * qf) - (f[p] + pf * pf)) / (2.0 * (qf - pf))
    };
    let mut k = 0;
    hull[0] = first;
    bounds[0] = f64::NEG_INFINITY;
    bounds[1] = f64::INFINITY;
    for q in first + 1..f.len() {
        if !f[q].is_finite() {
            continue;
        }
        let mut s = meet(f, hull[k], q);
        while s <= bounds[k] {
            k -= 1;
            s = meet(f, hull[k], q);
        }
        k += 1;
        hull[k] = q;
        bounds[k] = s;
        bounds[k + 1] = f64::INFINITY;
    }
    k = 0;
    for (q, slot) in out.iter_mut().enumerate() {
        while bounds[k + 1] < q as f64 {
            k += 1;
        }
        let d = q as f64 - hull[k] as f64;
        *slot = d * d + f[hull[k]];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_is_located_in_the_cell_below_it_and_the_far_face_in_the_last() {
        let cells = Cells::new([4, 3, 7]);
        let cases = [
            ([0.0, 0.0, 0.0], Some([0, 0, 0])),
            ([0.5, 1.999, 5.25], Some([0, 1, 5])),
            ([1.0, 1.0, 1.0], Some([1, 1, 1])),
            ([3.0, 2.0, 6.0], Some([2, 1, 5])), // the far corner: the last cell
            ([2.9999, 0.1, 6.0], Some([2, 0, 5])),
            ([-1e-12, 0.0, 0.0], None),
            ([0.0, 2.0 + 1e-12, 0.0], None),
            ([0.0, 0.0, f64::NAN], None),
            ([f64::INFINITY, 0.0, 0.0], None),
        ];
        for (rel, want) in cases {
            assert_eq!(cells.locate(&Vector3::from(rel)), want, "{rel:?}");
        }
    }

    #[test]
    fn distance_transform_matches_brute_force() {
        let dims = [7, 5, 6];
        let n = dims.iter().product();
        let seeds = [(1usize, 1usize, 1usize), (5, 3, 4), (0, 4, 5)];
        let mut f = vec![f64::INFINITY; n];
        for &(i, j, k) in &seeds {
            f[i + 7 * (j + 5 * k)] = 0.0;
        }
        squared_distance_transform(&mut f, dims);
        for k in 0..6 {
            for j in 0..5 {
                for i in 0..7 {
                    let brute = seeds
                        .iter()
                        .map(|&(a, b, c)| {
                            let d = |x: usize, y: usize| (x as f64 - y as f64).powi(2);
                            d(i, a) + d(j, b) + d(k, c)
                        })
                        .fold(f64::INFINITY, f64::min);
                    assert!(
                        (f[i + 7 * (j + 5 * k)] - brute).abs() < 1e-12,
                        "{i} {j} {k}"
                    );
                }
            }
        }
    }

    #[test]
    fn point_triangle_distance_matches_parry() {
        use parry3d_f64::shape::Triangle;
        let (a, b, c) = (
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.2, 0.0),
            Vector3::new(0.3, 0.9, 0.4),
        );
        let tri = Triangle::new(to_vector(&a), to_vector(&b), to_vector(&c));
        for i in 0..20 {
            for j in 0..20 {
                let p = Vector3::new(
                    -1.0 + 0.15 * f64::from(i),
                    -1.0 + 0.15 * f64::from(j),
                    0.5 - 0.07 * f64::from(i + j),
                );
                let proj = tri.project_local_point(to_vector(&p), true);
                let exact = (from_vector(proj.point) - p).norm_squared();
                let ours = point_triangle_squared(&p, &a, &b, &c);
                assert!((exact - ours).abs() < 1e-12, "{p:?}: {exact} {ours}");
            }
        }
    }
}
