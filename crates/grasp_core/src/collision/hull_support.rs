//! The support map of a convex hull by hill climbing over its vertex graph:
//! from a vertex, move to a neighbour further along the direction while there
//! is one. A linear function on a convex polytope has no local maximum over
//! vertex neighbours that is not global, so this finds parry's answer (a
//! vertex of largest `d · v`) in a few dozen steps on a hull of thousands of
//! vertices, where parry scans them all. The link-mesh hulls of URDF hands have
//! up to 6 000 vertices, and the check's overlap bounds ask for 26 support
//! points per triangle. A climb starts at the support vertex, found once, of
//! whichever of 26 fixed directions (the cube's faces, edges and corners) is
//! nearest the asked one, so that it is a few steps long.

use parry3d_f64::math::Vector;
use parry3d_f64::shape::SupportMap;

use nalgebra::Vector3;

use super::convert::to_vector;

/// Hulls with fewer vertices keep parry's scan.
const MIN_VERTICES: usize = 48;

/// A hull's vertices (shape frame, m) with their neighbours along its edges.
#[derive(Debug, Clone)]
pub(crate) struct HullSupport {
    points: Vec<Vector>,
    neighbours: Vec<Vec<u32>>,
    /// Fixed unit directions with their support vertices, where climbs start.
    starts: Vec<(Vector, usize)>,
}

impl HullSupport {
    /// The support map of the hull with `vertices` and triangles `faces`;
    /// `None` for a small hull, or when the edges do not join every vertex
    /// (duplicate vertices), where climbing could stop in the wrong part.
    pub(crate) fn new(vertices: &[Vector3<f64>], faces: &[[u32; 3]]) -> Option<Self> {
        let n = vertices.len();
        if n < MIN_VERTICES || faces.iter().flatten().any(|&i| i as usize >= n) {
            return None;
        }
        let mut neighbours = vec![Vec::new(); n];
        for f in faces {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                neighbours[a as usize].push(b);
                neighbours[b as usize].push(a);
            }
        }
        for list in &mut neighbours {
            list.sort_unstable();
            list.dedup();
        }
        // Every vertex of a face reachable from the first such (points of
        // the list on no face, which parry's hulls can keep, are never
        // visited; they are not on the surface).
        let start = neighbours.iter().position(|l| !l.is_empty())?;
        let mut seen: Vec<bool> = neighbours.iter().map(Vec::is_empty).collect();
        let mut stack = vec![u32::try_from(start).ok()?];
        seen[start] = true;
        while let Some(at) = stack.pop() {
            for &next in &neighbours[at as usize] {
                if !seen[next as usize] {
                    seen[next as usize] = true;
                    stack.push(next);
                }
            }
        }
        if seen.iter().any(|s| !s) {
            return None;
        }
        let mut hull = Self {
            points: vertices.iter().map(to_vector).collect(),
            neighbours,
            starts: Vec::new(),
        };
        // The 26 directions (x, y, z) ∈ {−1, 0, 1}³ other than zero.
        let directions = (0..27)
            .map(|c| {
                Vector::new(
                    f64::from(c % 3) - 1.0,
                    f64::from(c / 3 % 3) - 1.0,
                    f64::from(c / 9) - 1.0,
                )
            })
            .filter(|d| *d != Vector::ZERO)
            .map(Vector::normalize);
        hull.starts = directions.map(|d| (d, hull.climb(start, d))).collect();
        Some(hull)
    }

    /// The vertex where the climb along `dir` from vertex `at` ends.
    fn climb(&self, mut at: usize, dir: Vector) -> usize {
        let mut best = dir.dot(self.points[at]);
        loop {
            let mut next = None;
            for &v in &self.neighbours[at] {
                let value = dir.dot(self.points[v as usize]);
                if value > best {
                    best = value;
                    next = Some(v as usize);
                }
            }
            match next {
                Some(v) => at = v,
                None => return at,
            }
        }
    }
}

impl SupportMap for HullSupport {
    fn local_support_point(&self, dir: Vector) -> Vector {
        let mut start = (f64::NEG_INFINITY, 0);
        for &(d, v) in &self.starts {
            let along = d.dot(dir);
            if along > start.0 {
                start = (along, v);
            }
        }
        self.points[self.climb(start.1, dir)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::test_shapes::spiral_points;
    use parry3d_f64::shape::ConvexPolyhedron;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// On the hull of a random cloud, with a point on no face in its list, the
    /// climb reaches a vertex as far along every direction as parry's scan
    /// finds.
    #[test]
    fn climbing_finds_the_support_point_of_parrys_scan() {
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        let cloud: Vec<Vector> = (0..4000)
            .map(|_| {
                Vector::new(
                    rng.random_range(-0.02..0.02),
                    rng.random_range(-0.01..0.01),
                    rng.random_range(-0.005..0.005),
                )
            })
            .chain(
                spiral_points(2000, Vector3::new(0.03, 0.012, 0.01))
                    .iter()
                    .map(to_vector),
            )
            .collect();
        let hull = ConvexPolyhedron::from_convex_hull(&cloud).expect("a hull");
        let (points, faces) = hull.to_trimesh();
        // The list may hold points on no face (parry's hulls of link meshes
        // do): an interior one here, listed first.
        let vertices: Vec<Vector3<f64>> = std::iter::once(Vector3::zeros())
            .chain(points.iter().map(|p| Vector3::new(p.x, p.y, p.z)))
            .collect();
        let faces: Vec<[u32; 3]> = faces.iter().map(|f| f.map(|i| i + 1)).collect();
        let fast = HullSupport::new(&vertices, &faces).expect("a large, joined hull");
        for _ in 0..5000 {
            let d = Vector::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let ours = d.dot(fast.local_support_point(d));
            let parrys = d.dot(hull.local_support_point(d));
            assert!(
                (ours - parrys).abs() <= 1e-12,
                "{d:?}: {ours} against {parrys}"
            );
        }
    }
}
