//! Collision avoidance inside the solve: a penalty residual per hand shape and
//! obstacle on the signed distance `d` from parry's contact query,
//!
//! ```text
//! r = √w (m − d) / tol_pos      when d < m   (m: the clearance margin)
//! ∂r/∂x = √w nᵀ ∂p/∂x / tol_pos
//! ```
//!
//! where `p` is the witness point on the hand shape and `n` the unit normal
//! from the shape towards the object (moving `p` along `n` shrinks `d` by as
//! much). `∂p/∂x` is the point Jacobian of the link carrying the shape: the
//! wrist (`∂p/∂δt = I`, `∂p/∂δω = −[p − t]×`) and the joints between the root
//! and the link (`a × (p − o)` per revolute, `a` per prismatic joint, times the
//! mimic multiplier). Rows stay inside the normal matrix's envelope: a link
//! moved by DOF of two contacts' fingers at once (which no hand here has) is
//! left out of the avoidance and only checked.

use nalgebra::{Isometry3, Vector3};

use super::check::contact_exclusion;
use super::query::{penetration_witnesses, MeshHit};
use super::scene::CollisionScene;
use crate::hand::Hand;
use crate::problem::GraspProblem;
use crate::residuals::{add_row, NormalEquations, WRIST_VARS};

/// Whether the avoidance rows also push out object vertices inside hand
/// shapes (the check always looks at them). Without them an evaluation costs
/// about a third, but on YCB mug pinches no colliding answer was repaired
/// (0 of 8, against 3 of 8 with them).
const AVOID_WITH_VERTICES: bool = true;

/// Which variables move each link, for the avoidance rows of one solve.
#[derive(Debug, Clone)]
pub(crate) struct AvoidanceLayout {
    /// Per link: the movable joints between the root and it.
    link_joints: Vec<Vec<usize>>,
    /// Per link: its free DOF with their variables, or `None` when its rows
    /// would leave the envelope (or it has no shape).
    link_vars: Vec<Option<Vec<(usize, usize)>>>,
    wrist_var: Option<usize>,
}

impl AvoidanceLayout {
    /// `dof_var`, `frozen` and `first` as in [`crate::residuals::Layout`].
    pub(crate) fn new(
        hand: &Hand,
        scene: &CollisionScene,
        dof_var: &[usize],
        frozen: &[bool],
        first: &[usize],
        wrist_var: Option<usize>,
    ) -> Self {
        let n_links = hand.links().len();
        let mut link_joints = vec![Vec::new(); n_links];
        let mut link_vars = vec![None; n_links];
        for link in 0..n_links {
            let mut joints = Vec::new();
            let mut at = link;
            while let Some(j) = hand.links()[at].parent_joint {
                if hand.joints()[j].coupling.is_some() {
                    joints.push(j);
                }
                at = hand.joints()[j].parent_link;
            }
            let mut vars: Vec<(usize, usize)> = joints
                .iter()
                .filter_map(|&j| hand.joints()[j].coupling.map(|c| c.dof))
                .filter(|&d| !frozen[d])
                .map(|d| (d, dof_var[d]))
                .collect();
            vars.sort_unstable_by_key(|&(_, v)| v);
            vars.dedup();
            let mut cols: Vec<usize> = vars.iter().map(|&(_, v)| v).collect();
            if let Some(w) = wrist_var {
                cols.extend(w..w + WRIST_VARS);
            }
            let inside = cols
                .iter()
                .enumerate()
                .all(|(i, &b)| cols[..i].iter().all(|&a| first[b] <= a));
            if inside && !scene.model.link_shapes(link).is_empty() {
                link_vars[link] = Some(vars);
            }
            link_joints[link] = joints;
        }
        Self {
            link_joints,
            link_vars,
            wrist_var,
        }
    }
}

/// Reusable buffers of the avoidance rows.
#[derive(Debug, Default)]
pub(crate) struct AvoidanceBuffers {
    x_wl: Vec<Isometry3<f64>>,
    grad: Vec<f64>,
    cols: Vec<usize>,
    vals: Vec<f64>,
    hits: Vec<MeshHit>,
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
    let n = out.jtr.len();
    let settings = scene.settings;
    let model = &scene.model;
    buffers.x_wl.clear();
    buffers.x_wl.resize(hand.links().len(), *x_wh);
    for j in hand.joints() {
        buffers.x_wl[j.child_link] = buffers.x_wl[j.parent_link] * j.origin * j.motion(j.value(q));
    }
    buffers.grad.resize(hand.n_dofs(), 0.0);
    let t_w = x_wh.translation.vector;
    let mut cost = 0.0;
    for (link, vars) in layout.link_vars.iter().enumerate() {
        let Some(vars) = vars else { continue };
        let exclude = contact_exclusion(hand, &problem.contacts, link, settings.contact_region);
        for obstacle in &scene.obstacles {
            for &s in model.link_shapes(link) {
                let shape = &model.shapes()[s];
                buffers.hits.clear();
                penetration_witnesses(
                    shape,
                    &buffers.x_wl,
                    &obstacle.mesh,
                    &obstacle.pose,
                    settings.margin,
                    exclude,
                    AVOID_WITH_VERTICES,
                    &mut buffers.hits,
                );
                for hi in 0..buffers.hits.len() {
                    let hit = buffers.hits[hi];
                    let r = sw * (settings.margin - hit.dist);
                    let (p, nrm) = (hit.point, hit.normal);
                    for &(d, _) in vars {
                        buffers.grad[d] = 0.0;
                    }
                    for &j in &layout.link_joints[link] {
                        let joint = &hand.joints()[j];
                        let Some(c) = joint.coupling else { continue };
                        let frame = buffers.x_wl[joint.parent_link] * joint.origin;
                        let axis = frame.rotation * joint.axis.into_inner();
                        let dp: Vector3<f64> = if joint.is_rotational() {
                            axis.cross(&(p - frame.translation.vector))
                        } else {
                            axis
                        };
                        buffers.grad[c.dof] += c.multiplier * nrm.dot(&dp);
                    }
                    buffers.cols.clear();
                    buffers.vals.clear();
                    for &(d, v) in vars {
                        buffers.cols.push(v);
                        buffers.vals.push(sw * buffers.grad[d]);
                    }
                    if let Some(w) = layout.wrist_var {
                        let rot = (p - t_w).cross(&nrm);
                        for k in 0..3 {
                            buffers.cols.push(w + k);
                            buffers.vals.push(sw * nrm[k]);
                        }
                        for k in 0..3 {
                            buffers.cols.push(w + 3 + k);
                            buffers.vals.push(sw * rot[k]);
                        }
                    }
                    cost += add_row(out, n, &buffers.cols, &buffers.vals, r);
                }
            }
        }
    }
    cost
}
