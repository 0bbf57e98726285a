//! Collision avoidance inside the solve: penalty residuals on the surface
//! probes of the hand's shapes (`probes.rs`) that come closer than the
//! clearance margin `m` to an obstacle or to a non-adjacent link.
//!
//! Against an obstacle, each probe `p` reads the object's signed distance
//! field `f` (`field.rs`: trilinear on the distance grid's lattice, object
//! frame; the margin is grown by one grid spacing, the field's accuracy):
//!
//! ```text
//! rᵢ = s (m − f(pᵢ))      when f(pᵢ) < m,   s = κ √w / tol_pos
//! ∂rᵢ/∂x = −s ∇f(pᵢ)ᵀ ∂pᵢ/∂x
//! ```
//!
//! with `p` and `∇f` in the world, and `κ` [`PROBE_WEIGHT`]. `∂p/∂x` is the
//! point Jacobian of the link carrying the shape: the wrist (`∂p/∂δt = I`,
//! `∂p/∂δω = −[p − t]×`) and the joints between the root and the link
//! (`a × (p − o)` per revolute, `a` per prismatic joint, times the mimic
//! multiplier). A cluster of probes enters as one row `r = √Σ rᵢ²`,
//! `J = Σ rᵢ Jᵢ / r`: the same cost and gradient `Jᵀr`, with a rank-one
//! `JᵀJ` instead of one per probe. Every probe of a cluster is on one link, so
//! with `nᵢ = −∇f(pᵢ)` the sum needs only the cluster's force and moment about
//! a point `c` (world),
//!
//! ```text
//! F = Σ rᵢ nᵢ,   M = Σ rᵢ (pᵢ − c) × nᵢ
//! Σ rᵢ ∂rᵢ/∂q_j = s a · (M + (c − o) × F)     revolute joint (axis a through o)
//!                 s a · F                     prismatic joint
//! Σ rᵢ ∂rᵢ/∂δt  = s F,   Σ rᵢ ∂rᵢ/∂δω = s (M + (c − t) × F)
//! ```
//!
//! (`n · (a × v) = a · (v × n)`): a probe costs a few products, and the
//! joints are visited once per cluster. A cluster the field puts deeper than its
//! radius inside is one row at its centre, weighted by the square root of its
//! probe count. Shapes and clusters the distance grid proves clear of the
//! object add nothing, and probes on a distal link within the contact region
//! of its intended contact are left out.
//!
//! Against another link `b`, each probe of link `a` gets the signed distance
//! to `b`'s shape by parry's point projection (primitives: boxes, cylinders,
//! spheres, capsules, hulls), with `b`'s outward normal as `∇f`. The row moves
//! `a` only, through the joints on `a`'s path that are not on `b`'s (the wrist
//! and shared joints move both alike); `b`'s probes against `a` give the rows
//! that move `b`. Each row leaves out the other link's motion, an
//! approximation that still points the pair apart.
//!
//! The field is an estimate (within about a grid spacing of the true
//! distance) and the self rows approximate: the check after the solve decides.
//! Rows stay inside the normal matrix's envelope: a link moved by DOF of two
//! contacts' fingers at once (which no hand here has) is left out of the
//! avoidance and only checked.

use std::ops::Range;

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::query::PointQuery;

use crate::collision::check::contact_exclusion;
use crate::collision::convert::{from_vector, to_vector};
use crate::collision::scene::{CollisionScene, Obstacle};
use crate::collision::LinkShape;
use crate::model::hand::Hand;
use crate::problem::grasp_problem::GraspProblem;
use crate::solver::layout::AvoidanceLayout;
use crate::solver::normal_equations::{add_row, NormalEquations};

/// Weight of one object probe's row relative to the contact rows': a shape
/// near the surface has tens of probes in reach (evidence in docs/tuning.md).
const PROBE_WEIGHT: f64 = 0.3;

/// The avoidance rows aim for the clearance margin plus this many grid
/// spacings: the field is within about a spacing of the true distance.
const FIELD_ALLOWANCE: f64 = 1.0;

/// Reusable buffers of the avoidance rows.
#[derive(Debug, Default)]
pub(crate) struct AvoidanceBuffers {
    /// Object probes within the margin at the last call (a deep cluster's
    /// count all; probes in a contact region do not).
    pub(crate) probes_in_reach: usize,
    x_wl: Vec<Isometry3<f64>>,
    /// Per joint: its axis and a point on it, world frame (m).
    axis_w: Vec<(Vector3<f64>, Vector3<f64>)>,
    grad: Vec<f64>,
    cols: Vec<usize>,
    vals: Vec<f64>,
}

/// The sums over one cluster's probe rows that its row is made of (module
/// docs): force `F = Σ rᵢ nᵢ` and moment `M = Σ rᵢ (pᵢ − c) × nᵢ` about the
/// cluster's centre `c` (world, m), and `Σ rᵢ²`.
#[derive(Debug, Clone, Copy)]
struct ClusterSums {
    centre: Vector3<f64>,
    force: Vector3<f64>,
    moment: Vector3<f64>,
    r2: f64,
}

impl ClusterSums {
    /// Empty sums about `centre` (world, m).
    fn about(centre: Vector3<f64>) -> Self {
        Self {
            centre,
            force: Vector3::zeros(),
            moment: Vector3::zeros(),
            r2: 0.0,
        }
    }

    /// Adds one probe's row.
    fn add(&mut self, row: &Row) {
        let f = row.r * row.nrm;
        self.force += f;
        self.moment += (row.p - self.centre).cross(&f);
        self.r2 += row.r * row.r;
    }
}

/// What moves the probes of the current link or pair: `joints` from the
/// root, their free DOF `vars` (DOF, variable), and the wrist `(var, t)`
/// with its position `t` (world, m) when the wrist is free and moves them
/// relative to the obstacle.
struct Motion<'a> {
    joints: &'a [usize],
    vars: &'a [(usize, usize)],
    wrist: Option<(usize, Vector3<f64>)>,
}

/// Adds the avoidance rows at wrist `X_WH` and DOF `q` into `out`, with
/// `sw = √w / tol_pos`; returns `Σ r²`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn add_avoidance_rows(
    hand: &Hand,
    problem: &GraspProblem,
    scene: &CollisionScene,
    layout: &AvoidanceLayout,
    x_wh: &Isometry3<f64>,
    q: &[f64],
    sw: f64,
    buffers: &mut AvoidanceBuffers,
    out: &mut NormalEquations,
) -> f64 {
    buffers.probes_in_reach = 0;
    link_frames(hand, x_wh, q, buffers);
    buffers.grad.resize(hand.n_dofs(), 0.0);
    let mut sink = Sink {
        hand,
        sw,
        buffers,
        out,
        cost: 0.0,
    };
    add_object_rows(problem, scene, layout, x_wh, &mut sink);
    add_self_rows(scene, layout, &mut sink);
    sink.cost
}

/// Every link's pose `X_WL` at wrist `X_WH` and DOF `q`, and every joint's
/// axis with a point on it (world), into `buffers`.
fn link_frames(hand: &Hand, x_wh: &Isometry3<f64>, q: &[f64], buffers: &mut AvoidanceBuffers) {
    buffers.x_wl.clear();
    buffers.x_wl.resize(hand.links().len(), *x_wh);
    for j in hand.joints() {
        buffers.x_wl[j.child_link] = buffers.x_wl[j.parent_link] * j.origin * j.motion(j.value(q));
    }
    buffers.axis_w.clear();
    for j in hand.joints() {
        let frame = buffers.x_wl[j.parent_link] * j.origin;
        buffers.axis_w.push((
            frame.rotation * j.axis.into_inner(),
            frame.translation.vector,
        ));
    }
}

/// Where the rows of one call go: the normal equations, through the call's
/// buffers, with the running cost `Σ r²`; `sw = √w / tol_pos`.
struct Sink<'a> {
    hand: &'a Hand,
    sw: f64,
    buffers: &'a mut AvoidanceBuffers,
    out: &'a mut NormalEquations,
    cost: f64,
}

impl Sink<'_> {
    /// Adds the cluster of `sums` as one row, its probe rows scaled by `s`
    /// (see [`flush_cluster`]).
    fn flush(&mut self, motion: &Motion<'_>, sums: &ClusterSums, s: f64) {
        self.cost += flush_cluster(self.hand, motion, sums, s, self.buffers, self.out);
    }
}

/// One link whose probes meet the obstacles: `X_WL`, what moves it, and the
/// contact region left out (world centre, radius, m).
struct LinkRows<'a> {
    link: usize,
    x_wl: Isometry3<f64>,
    motion: Motion<'a>,
    exclude: Option<(Vector3<f64>, f64)>,
}

/// The rows of every link the layout frees against every obstacle.
fn add_object_rows(
    problem: &GraspProblem,
    scene: &CollisionScene,
    layout: &AvoidanceLayout,
    x_wh: &Isometry3<f64>,
    sink: &mut Sink<'_>,
) {
    let t_w = x_wh.translation.vector;
    for (link, vars) in layout.link_vars.iter().enumerate() {
        let Some(vars) = vars else { continue };
        let rows = LinkRows {
            link,
            x_wl: sink.buffers.x_wl[link],
            motion: Motion {
                joints: &layout.link_joints[link],
                vars,
                wrist: layout.wrist_var.map(|w| (w, t_w)),
            },
            exclude: contact_exclusion(
                sink.hand,
                &scene.model,
                &problem.contacts,
                link,
                scene.settings.contact_region,
            ),
        };
        for obstacle in &scene.obstacles {
            add_obstacle_rows(scene, obstacle, &rows, sink);
        }
    }
}

/// The rows of one link's probes against one obstacle: a row per cluster in
/// reach, at its centre when the cluster is deep inside.
fn add_obstacle_rows(
    scene: &CollisionScene,
    obstacle: &Obstacle,
    link: &LinkRows<'_>,
    sink: &mut Sink<'_>,
) {
    let model = &scene.model;
    let x_ow = obstacle.pose.inverse();
    let x_ol = x_ow * link.x_wl;
    let (r_ol, t_ol) = (x_ol.rotation.to_rotation_matrix(), x_ol.translation.vector);
    let exclude_o = link
        .exclude
        .map(|(c, r)| ((x_ow * Point3::from(c)).coords, r * r));
    let (grid, field) = (obstacle.mesh.grid(), obstacle.mesh.field());
    let margin = scene.settings.margin + FIELD_ALLOWANCE * grid.spacing();
    let sw = sink.sw;
    for &s in model.link_shapes(link.link) {
        let shape = &model.shapes()[s];
        let (centre, radius) = shape.ball;
        let centre_o = r_ol * centre + t_ol;
        // Clear of the object, or wholly in the contact region (every probe left out).
        if grid.lower_exceeds(&centre_o, radius + margin)
            || exclude_o.is_some_and(|(c, r2)| (centre_o - c).norm() + radius < r2.sqrt())
        {
            continue;
        }
        let probes = &shape.probes;
        for (centre, radius, range) in &probes.clusters {
            let centre_o = r_ol * centre + t_ol;
            if grid.lower_exceeds(&centre_o, radius + margin) {
                continue;
            }
            let mut sums = ClusterSums::about((link.x_wl * Point3::from(*centre)).coords);
            let deep = field
                .sample(&centre_o)
                .filter(|&(f, _)| f + radius < margin)
                .filter(|_| {
                    exclude_o.is_none_or(|(c, r2)| (centre_o - c).norm() > r2.sqrt() + radius)
                });
            if let Some((f, grad_o)) = deep {
                // Every probe is within the margin (the cluster is deep in
                // the object, by the field, which changes by about the
                // distance at most): its centre stands for them all.
                sink.buffers.probes_in_reach += range.len();
                let weight = sw * PROBE_WEIGHT * (range.len() as f64).sqrt();
                sums.add(&Row {
                    p: sums.centre,
                    nrm: -(obstacle.pose.rotation * grad_o),
                    r: weight * (margin - f),
                });
                sink.flush(&link.motion, &sums, weight);
                continue;
            }
            for probe in &probes.points[range.clone()] {
                let p_o = r_ol * probe + t_ol;
                if exclude_o.is_some_and(|(c, r2)| (p_o - c).norm_squared() < r2) {
                    continue;
                }
                let Some((f, grad_o)) = field.sample_below(&p_o, margin) else {
                    continue;
                };
                sink.buffers.probes_in_reach += 1;
                // Moving p along nrm = −∇f lowers f: r grows by sw·nrm·dp.
                let nrm = -(obstacle.pose.rotation * grad_o);
                let p = (obstacle.pose * Point3::from(p_o)).coords;
                sums.add(&Row {
                    p,
                    nrm,
                    r: sw * PROBE_WEIGHT * (margin - f),
                });
            }
            sink.flush(&link.motion, &sums, sw * PROBE_WEIGHT);
        }
    }
}

/// Link `b`'s shape as the probes of link `a` meet it: the shape, its parry
/// frame in the world, and its bounding ball (world centre, radius; m).
struct SelfTarget<'a> {
    shape: &'a LinkShape,
    x_ws: Isometry3<f64>,
    centre: Vector3<f64>,
    radius: f64,
}

/// The rows of every self pair of the layout: link `a`'s probes against
/// link `b`'s shapes.
fn add_self_rows(scene: &CollisionScene, layout: &AvoidanceLayout, sink: &mut Sink<'_>) {
    let model = &scene.model;
    let margin = scene.settings.margin;
    for pair in &layout.self_pairs {
        let (xa, xb) = (sink.buffers.x_wl[pair.a], sink.buffers.x_wl[pair.b]);
        let motion = Motion {
            joints: &pair.joints,
            vars: &pair.vars,
            wrist: None,
        };
        for &sb in model.link_shapes(pair.b) {
            let shape = &model.shapes()[sb];
            let (centre_b, radius) = shape.ball;
            let target = SelfTarget {
                shape,
                x_ws: xb * shape.parry_origin,
                centre: (xb * Point3::from(centre_b)).coords,
                radius,
            };
            for &sa in model.link_shapes(pair.a) {
                let shape_a = &model.shapes()[sa];
                let (centre_a, radius_a) = shape_a.ball;
                let reach = target.radius + margin;
                if ((xa * Point3::from(centre_a)).coords - target.centre).norm() > radius_a + reach
                {
                    continue;
                }
                for cluster in &shape_a.probes.clusters {
                    let Some(sums) = self_cluster_sums(
                        &shape_a.probes.points,
                        cluster,
                        &xa,
                        &target,
                        margin,
                        sink.sw,
                    ) else {
                        continue;
                    };
                    sink.flush(&motion, &sums, sink.sw);
                }
            }
        }
    }
}

/// The sums of one cluster of link `a`'s probes (`points`, link frame, at
/// `X_WA`) within `margin` of `b`; `None` when the cluster is out of reach.
fn self_cluster_sums(
    points: &[Vector3<f64>],
    (centre, radius, range): &(Vector3<f64>, f64, Range<usize>),
    xa: &Isometry3<f64>,
    b: &SelfTarget<'_>,
    margin: f64,
    sw: f64,
) -> Option<ClusterSums> {
    let c_w = (xa * Point3::from(*centre)).coords;
    let reach = b.radius + margin;
    if (c_w - b.centre).norm() > radius + reach {
        return None;
    }
    // No probe of a cluster further than its radius beyond the margin from
    // b can be within it; nor, inside the cluster, a probe nearer its centre
    // than the centre's distance beyond the margin (`clear`, from the
    // distance's 1-Lipschitz bound). b's box, which holds b, tells the first
    // for many clusters without projecting on b.
    let box_b = &b.shape.local_box;
    let c_b = b.x_ws.inverse_transform_point(&Point3::from(c_w)).coords;
    if box_b.distance_to_local_point(to_vector(&c_b), true) > radius + margin {
        return None;
    }
    let at_centre = b.shape.project_local_point(to_vector(&c_b), false);
    let clear = if at_centre.is_inside {
        0.0
    } else {
        (c_b - from_vector(at_centre.point)).norm() - margin
    };
    if clear > *radius {
        return None;
    }
    let mut sums = ClusterSums::about(c_w);
    for probe in &points[range.clone()] {
        if clear > 0.0 && (probe - centre).norm_squared() < clear * clear {
            continue;
        }
        let p = (xa * Point3::from(*probe)).coords;
        let local = b.x_ws.inverse_transform_point(&Point3::from(p)).coords;
        // At least the margin from b's box: outside b, as far.
        if box_b.distance_to_local_point(to_vector(&local), true) >= margin {
            continue;
        }
        let proj = b.shape.project_local_point(to_vector(&local), false);
        let offset = local - from_vector(proj.point);
        let d = offset.norm();
        if d < 1e-12 || (!proj.is_inside && d >= margin) {
            continue;
        }
        // Outward normal of b at the probe; the signed distance grows along it.
        let outward = if proj.is_inside {
            -offset / d
        } else {
            offset / d
        };
        let f = if proj.is_inside { -d } else { d };
        sums.add(&Row {
            p,
            nrm: -(b.x_ws.rotation * outward),
            r: sw * (margin - f),
        });
    }
    Some(sums)
}

/// One avoidance row: probe `p` (world, m), `nrm` the world direction in
/// which moving `p` lowers its signed distance (`−∇f`), residual `r`.
struct Row {
    p: Vector3<f64>,
    nrm: Vector3<f64>,
    r: f64,
}

/// Adds the cluster of `sums` as one row, `r = √Σ rᵢ²` with
/// `J = Σ rᵢ Jᵢ / r` (its cost and gradient `Jᵀr` are the probes' own; its
/// `JᵀJ` is their rank-one summary), where the probe rows `Jᵢ` are `s` times
/// `nᵢ · ∂pᵢ/∂x` through `motion` (module docs); returns `r²`.
fn flush_cluster(
    hand: &Hand,
    motion: &Motion<'_>,
    sums: &ClusterSums,
    s: f64,
    buffers: &mut AvoidanceBuffers,
    out: &mut NormalEquations,
) -> f64 {
    if sums.r2 <= 0.0 {
        return 0.0;
    }
    let r = sums.r2.sqrt();
    let (force, moment, centre) = (sums.force, sums.moment, sums.centre);
    for &(d, _) in motion.vars {
        buffers.grad[d] = 0.0;
    }
    for &j in motion.joints {
        let joint = &hand.joints()[j];
        let Some(c) = joint.coupling else { continue };
        let (axis, at) = buffers.axis_w[j];
        let along = if joint.is_rotational() {
            axis.dot(&(moment + (centre - at).cross(&force)))
        } else {
            axis.dot(&force)
        };
        buffers.grad[c.dof] += c.multiplier * along;
    }
    let scale = s / r;
    buffers.cols.clear();
    buffers.vals.clear();
    for &(d, v) in motion.vars {
        buffers.cols.push(v);
        buffers.vals.push(scale * buffers.grad[d]);
    }
    if let Some((w, t_w)) = motion.wrist {
        let rot = moment + (centre - t_w).cross(&force);
        for k in 0..3 {
            buffers.cols.push(w + k);
            buffers.vals.push(scale * force[k]);
        }
        for k in 0..3 {
            buffers.cols.push(w + 3 + k);
            buffers.vals.push(scale * rot[k]);
        }
    }
    let n = out.jtr.len();
    add_row(out, n, &buffers.cols, &buffers.vals, r)
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::collision::{CollisionSettings, HandCollision, ObjectMesh, Obstacle};
    use crate::solver::layout::{Layout, State};
    use crate::GraspType;

    /// A closed box mesh of half sizes `half` centred at the origin.
    fn box_mesh(half: Vector3<f64>) -> ObjectMesh {
        let (v, t) = crate::collision::test_shapes::closed_box(half);
        ObjectMesh::new("box", &v, &t).expect("box mesh")
    }

    /// The avoidance rows of a problem with an avoiding scene.
    struct Rows<'a> {
        hand: &'a Hand,
        problem: GraspProblem,
        layout: Layout,
        buffers: AvoidanceBuffers,
    }

    impl<'a> Rows<'a> {
        fn new(hand: &'a Hand, problem: GraspProblem) -> Self {
            let layout = Layout::new(hand, &problem);
            Self {
                hand,
                problem,
                layout,
                buffers: AvoidanceBuffers::default(),
            }
        }

        /// `Σ r²` at `x`, with `JᵀJ` and `Jᵀr` added into `out`.
        fn cost(&mut self, x: &State, out: &mut NormalEquations) -> f64 {
            let scene = self.problem.collision.as_deref().expect("a scene");
            let avoidance = self.layout.avoidance.as_ref().expect("avoidance layout");
            add_avoidance_rows(
                self.hand,
                &self.problem,
                scene,
                avoidance,
                &x.wrist,
                &x.q,
                1.0,
                &mut self.buffers,
                out,
            )
        }
    }

    /// `Σ r²` of the object rows and its gradient `2 Jᵀr` match central
    /// differences along every unknown, at generated thumb-index pinches with
    /// a box through the hand (self-collision rows off: they leave out cross
    /// terms by design).
    #[test]
    fn object_rows_gradient_matches_finite_differences() {
        let hand = Hand::dlr_hand2();
        let model = Arc::new(HandCollision::new(&hand).expect("collision model"));
        let fingers = [
            hand.finger_index("thumb").expect("thumb"),
            hand.finger_index("index").expect("index"),
        ];
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let mut checked = 0;
        for _ in 0..6 {
            let g = crate::problem::generate::reachable(
                &hand,
                &fingers,
                &[GraspType::Pinch, GraspType::Pinch],
                &mut rng,
            )
            .expect("a pinch");
            let (a, b) = (Vector3::from(g.points[0]), Vector3::from(g.points[1]));
            // A box between the contacts, reaching past them: the fingers' links cross it.
            let mesh = Arc::new(box_mesh(Vector3::repeat(0.6 * (a - b).norm().max(0.02))));
            let pose =
                Isometry3::translation(0.5 * (a.x + b.x), 0.5 * (a.y + b.y), 0.5 * (a.z + b.z));
            let settings = CollisionSettings {
                avoid: true,
                self_collision: false,
                ..CollisionSettings::default()
            };
            let scene = Arc::new(
                CollisionScene::new(
                    &hand,
                    Arc::clone(&model),
                    vec![Obstacle { mesh, pose }],
                    settings,
                )
                .expect("scene"),
            );
            let problem = GraspProblem::new(
                &hand,
                &g.points,
                &g.normals,
                &["thumb", "index"],
                &[GraspType::Pinch, GraspType::Pinch],
            )
            .expect("problem")
            .with_collision_scene(Arc::clone(&scene));
            let mut rows = Rows::new(&hand, problem);
            let n = rows.layout.n_vars;
            let x = State {
                wrist: g.wrist,
                q: g.dofs.clone(),
                slides: vec![0.0; 2],
            };
            let mut eq = NormalEquations::new(n);
            let c0 = rows.cost(&x, &mut eq);
            if c0 <= 0.0 {
                continue;
            }
            checked += 1;
            let eps = 1e-7;
            let (mut plus, mut minus) = (x.clone(), x.clone());
            for var in 0..n {
                let mut delta = vec![0.0; n];
                delta[var] = eps;
                x.retract(&delta, &rows.layout, &mut plus);
                delta[var] = -eps;
                x.retract(&delta, &rows.layout, &mut minus);
                let mut scratch = NormalEquations::new(n);
                let fd = (rows.cost(&plus, &mut scratch) - rows.cost(&minus, &mut scratch))
                    / (2.0 * eps);
                let analytic = 2.0 * eq.jtr[var];
                assert!(
                    (fd - analytic).abs() <= 1e-4 * analytic.abs().max(fd.abs()).max(1.0),
                    "unknown {var}: finite difference {fd}, rows {analytic} (cost {c0})"
                );
            }
        }
        assert!(checked >= 3, "only {checked} pinches had the box in reach");
    }

    /// At random self-colliding configurations of a four-finger problem (no
    /// obstacle), a short step against the rows' gradient `Jᵀr` lowers their
    /// cost: the rows push the links apart although each leaves out the other
    /// link's motion.
    #[test]
    fn self_rows_push_colliding_links_apart() {
        use rand::RngExt;
        let hand = Hand::dlr_hand2();
        let model = Arc::new(HandCollision::new(&hand).expect("collision model"));
        let names = ["thumb", "index", "middle", "ring"];
        let fingers = hand.finger_indices(&names);
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let g =
            crate::problem::generate::reachable(&hand, &fingers, &[GraspType::Pinch; 4], &mut rng)
                .expect("a pinch");
        let settings = CollisionSettings {
            avoid: true,
            ..CollisionSettings::default()
        };
        let scene =
            Arc::new(CollisionScene::new(&hand, model, Vec::new(), settings).expect("scene"));
        let problem =
            GraspProblem::new(&hand, &g.points, &g.normals, &names, &[GraspType::Pinch; 4])
                .expect("problem")
                .with_collision_scene(Arc::clone(&scene));
        let mut rows = Rows::new(&hand, problem);
        let n = rows.layout.n_vars;
        let (mut colliding, mut lowered) = (0, 0);
        for _ in 0..200 {
            let q: Vec<f64> = hand
                .dofs()
                .iter()
                .map(|d| rng.random_range(d.lower..=d.upper))
                .collect();
            let x = State {
                wrist: g.wrist,
                q,
                slides: vec![0.0; 4],
            };
            let mut eq = NormalEquations::new(n);
            let c0 = rows.cost(&x, &mut eq);
            if c0 <= 0.0 {
                continue;
            }
            colliding += 1;
            let norm = eq.jtr.iter().map(|v| v * v).sum::<f64>().sqrt();
            let step: Vec<f64> = eq.jtr.iter().map(|v| -1e-4 * v / norm).collect();
            let mut next = x.clone();
            x.retract(&step, &rows.layout, &mut next);
            lowered += usize::from(rows.cost(&next, &mut NormalEquations::new(n)) < c0);
        }
        assert!(
            colliding >= 20,
            "only {colliding} of 200 configurations collide"
        );
        assert!(
            lowered * 10 >= colliding * 9,
            "a step against the gradient lowered the cost at {lowered} of {colliding}"
        );
    }
}
