//! Where each unknown of the penalty least-squares problem lives: the wrist,
//! the hand DOF, a slide per pinch contact, and the columns every residual row
//! touches, ordered so that the normal matrix is an arrowhead; and the point of
//! the search (`State`) those unknowns move.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::collision::scene::CollisionScene;
use crate::model::contact::GraspType;
use crate::model::hand::Hand;
use crate::problem::grasp_problem::GraspProblem;

/// Number of wrist unknowns (translation, rotation).
pub(crate) const WRIST_VARS: usize = 6;

/// A two-sided bound `lower <= m · x[var] + o <= upper`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BoundTerm {
    pub(crate) dof: usize,
    pub(crate) var: usize,
    pub(crate) multiplier: f64,
    pub(crate) offset: f64,
    pub(crate) lower: f64,
    pub(crate) upper: f64,
    pub(crate) inv_range: f64,
}

/// The columns one contact's residual rows touch, ascending.
#[derive(Debug, Clone)]
pub(crate) struct ContactColumns {
    /// Variable indices, ascending.
    pub(crate) vars: Vec<usize>,
    /// For each entry of the finger's DOF list, its position in `vars`.
    pub(crate) dof_slot: Vec<usize>,
    /// Position of the slide in `vars` (pinch).
    pub(crate) slide_slot: Option<usize>,
    /// Position of the first wrist column in `vars` (free wrist).
    pub(crate) wrist_slot: Option<usize>,
}

/// Where each unknown lives in `x`.
///
/// The order makes the normal matrix an *arrowhead*: first, per contact, the
/// DOF that move only that contact's finger, and its slide; then DOF that move
/// no contact; then DOF shared by several contacts' fingers; the six wrist
/// unknowns last. The Cholesky factor then stays inside the envelope
/// `first[i] ..= i` of each row (no fill-in outside it), which is the Schur
/// complement on the wrist done implicitly.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    pub(crate) n_vars: usize,
    pub(crate) wrist_free: bool,
    /// Variable index of each DOF.
    pub(crate) dof_var: Vec<usize>,
    /// Index of the first of the six wrist unknowns (translation, then rotation).
    pub(crate) wrist_var: usize,
    /// Slide variable of each contact (pinch only).
    pub(crate) slide_var: Vec<Option<usize>>,
    /// Columns of each contact's rows.
    pub(crate) contact_cols: Vec<ContactColumns>,
    /// First structurally non-zero column of each row of the normal matrix.
    pub(crate) first: Vec<usize>,
    /// The envelope as a few index ranges of `jtj` (`n × n` row-major) that
    /// [`Evaluator::evaluate`](crate::solver::evaluator::Evaluator::evaluate)
    /// zeroes: see [`zero_spans`].
    pub(crate) zero_spans: Vec<std::ops::Range<usize>>,
    /// The arrowhead blocks, when no DOF is shared between contacts' fingers.
    pub(crate) blocks: Option<crate::solver::schur::Arrowhead>,
    /// DOF held at a value (equal limits, held joints, DOF that move no contact's finger).
    pub(crate) frozen: Vec<bool>,
    /// The value of each frozen DOF (rad or m): a held joint's value; the lower
    /// limit of a DOF with (nearly) equal limits; for a DOF that moves no
    /// contact's finger, the rest posture when given, else mid range, except
    /// that a solve avoiding collisions holds it at zero clamped into its
    /// limits: the URDF's reference pose, straight fingers on every hand here,
    /// since a half-closed idle finger is what most often hits the object
    /// (evidence in docs/tuning.md).
    pub(crate) frozen_value: Vec<f64>,
    pub(crate) joint_bounds: Vec<BoundTerm>,
    /// Variables of the avoidance rows, when the problem avoids collisions.
    pub(crate) avoidance: Option<AvoidanceLayout>,
}

/// Entries outside the envelope (never read) that may sit between two rows'
/// envelopes merged into one zeroed range: rows whose envelopes nearly touch,
/// such as the full rows of the wrist that end the matrix, take one call.
const ZERO_GAP: usize = 8;

/// The envelope `first[i] ..= i` of each row of an `n × n` row-major matrix as
/// ascending index ranges, a row's range joined to the previous one when at
/// most [`ZERO_GAP`] entries lie between them (zeroing those too costs less
/// than a call per row).
fn zero_spans(first: &[usize]) -> Vec<std::ops::Range<usize>> {
    let n = first.len();
    let mut spans: Vec<std::ops::Range<usize>> = Vec::with_capacity(n);
    for (i, &f) in first.iter().enumerate() {
        let row = i * n + f..i * n + i + 1;
        match spans.last_mut() {
            Some(last) if row.start - last.end <= ZERO_GAP => last.end = row.end,
            _ => spans.push(row),
        }
    }
    spans
}

/// Range below which a DOF counts as fixed (rad or m).
const FROZEN_RANGE: f64 = 1e-12;

impl Layout {
    pub(crate) fn new(hand: &Hand, problem: &GraspProblem) -> Self {
        let users = contact_users(hand, problem);
        let (dof_var, slide_var, wrist_var) = order_variables(hand, problem, &users);
        let n_shared = users.iter().filter(|&&u| u > 1).count();
        let n_vars = wrist_var + WRIST_VARS;
        let wrist_free = problem.fixed_wrist.is_none();
        let contact_cols = contact_columns(
            hand,
            problem,
            &dof_var,
            &slide_var,
            wrist_free.then_some(wrist_var),
        );
        let first = envelope_first(n_vars, &contact_cols);
        let (frozen, frozen_value) = frozen_dofs(hand, problem, &users);
        let joint_bounds = joint_bounds(hand, &dof_var, &frozen);
        let avoidance = problem
            .collision
            .as_deref()
            .filter(|scene| scene.settings().avoid)
            .map(|scene| {
                AvoidanceLayout::new(
                    hand,
                    scene,
                    &dof_var,
                    &frozen,
                    &first,
                    wrist_free.then_some(wrist_var),
                )
            });
        Self {
            avoidance,
            n_vars,
            wrist_free,
            dof_var,
            wrist_var,
            slide_var,
            contact_cols,
            blocks: crate::solver::schur::Arrowhead::from_envelope(&first, wrist_var - n_shared),
            zero_spans: zero_spans(&first),
            first,
            frozen,
            frozen_value,
            joint_bounds,
        }
    }
}

/// How many contacts' fingers each DOF moves.
fn contact_users(hand: &Hand, problem: &GraspProblem) -> Vec<usize> {
    let mut users = vec![0usize; hand.n_dofs()];
    for c in &problem.contacts {
        for &d in &hand.fingers[c.finger].dofs {
            users[d] += 1;
        }
    }
    users
}

/// The arrowhead order of the DOF and slides (see [`Layout`]): per contact the
/// DOF only its finger moves, then its slide (pinch); then the DOF no contact
/// moves; then the shared DOF. Returns the variable of each DOF, the slide
/// variable of each contact, and the number of these variables, which is the
/// index of the first wrist unknown.
fn order_variables(
    hand: &Hand,
    problem: &GraspProblem,
    users: &[usize],
) -> (Vec<usize>, Vec<Option<usize>>, usize) {
    let n_dofs = hand.n_dofs();
    let mut dof_var = vec![usize::MAX; n_dofs];
    let mut slide_var = vec![None; problem.contacts.len()];
    let mut next = 0;
    for (ci, c) in problem.contacts.iter().enumerate() {
        for &d in &hand.fingers[c.finger].dofs {
            if users[d] == 1 {
                dof_var[d] = next;
                next += 1;
            }
        }
        if c.grasp == GraspType::Pinch {
            slide_var[ci] = Some(next);
            next += 1;
        }
    }
    for pass_shared in [false, true] {
        for d in 0..n_dofs {
            let take = if pass_shared {
                users[d] > 1
            } else {
                users[d] == 0
            };
            if take {
                dof_var[d] = next;
                next += 1;
            }
        }
    }
    (dof_var, slide_var, next)
}

/// The columns each contact's rows touch: its finger's DOF, its slide, and the
/// six wrist unknowns from `wrist` when the wrist is free.
fn contact_columns(
    hand: &Hand,
    problem: &GraspProblem,
    dof_var: &[usize],
    slide_var: &[Option<usize>],
    wrist: Option<usize>,
) -> Vec<ContactColumns> {
    problem
        .contacts
        .iter()
        .enumerate()
        .map(|(ci, c)| {
            let finger = &hand.fingers[c.finger];
            // Sized once: the DOF, the slide and the wrist.
            let mut vars = Vec::with_capacity(finger.dofs.len() + 1 + WRIST_VARS);
            vars.extend(finger.dofs.iter().map(|&d| dof_var[d]));
            vars.extend(slide_var[ci]);
            if let Some(w) = wrist {
                vars.extend(w..w + WRIST_VARS);
            }
            vars.sort_unstable();
            let slot = |v: usize| vars.binary_search(&v).unwrap_or(0);
            ContactColumns {
                dof_slot: finger.dofs.iter().map(|&d| slot(dof_var[d])).collect(),
                slide_slot: slide_var[ci].map(slot),
                wrist_slot: wrist.map(slot),
                vars,
            }
        })
        .collect()
}

/// First structurally non-zero column of each of the `n_vars` rows of the
/// normal matrix: a row reaches down to the lowest column of every contact
/// whose rows touch it.
fn envelope_first(n_vars: usize, contact_cols: &[ContactColumns]) -> Vec<usize> {
    let mut first: Vec<usize> = (0..n_vars).collect();
    for cols in contact_cols {
        let lowest = cols.vars.first().copied().unwrap_or(0);
        for &v in &cols.vars {
            first[v] = first[v].min(lowest);
        }
    }
    first
}

/// Which DOF are held, and at what value (see [`Layout::frozen_value`]): DOF
/// with (nearly) equal limits, DOF no contact moves (`users[d] == 0`), and the
/// problem's held joints, whose given value wins over the other two.
fn frozen_dofs(hand: &Hand, problem: &GraspProblem, users: &[usize]) -> (Vec<bool>, Vec<f64>) {
    let mut frozen = vec![false; hand.n_dofs()];
    // See `frozen_value`: an avoiding solve without a rest posture holds
    // the fingers no contact moves at their zero pose, out of the way.
    let idle_at_zero = problem.rest.is_none()
        && problem
            .collision
            .as_deref()
            .is_some_and(|scene| scene.settings().avoid);
    let mut frozen_value = problem
        .rest
        .clone()
        .unwrap_or_else(|| hand.mid_configuration());
    for (d, dof) in hand.dofs.iter().enumerate() {
        if dof.upper - dof.lower < FROZEN_RANGE {
            frozen[d] = true;
            frozen_value[d] = dof.lower;
        } else if users[d] == 0 {
            frozen[d] = true;
            if idle_at_zero {
                frozen_value[d] = 0.0_f64.clamp(dof.lower, dof.upper);
            }
        }
    }
    for &(d, v) in &problem.held {
        frozen[d] = true;
        frozen_value[d] = v;
    }
    (frozen, frozen_value)
}

/// The limit of every joint with finite limits driven by a free DOF with a
/// non-zero multiplier, as a bound on that DOF's variable.
fn joint_bounds(hand: &Hand, dof_var: &[usize], frozen: &[bool]) -> Vec<BoundTerm> {
    let mut joint_bounds = Vec::with_capacity(hand.joints.len());
    for j in &hand.joints {
        let Some(c) = j.coupling else { continue };
        let finite = j.lower.is_finite() && j.upper.is_finite();
        if !finite || frozen[c.dof] || c.multiplier == 0.0 {
            continue;
        }
        joint_bounds.push(BoundTerm {
            dof: c.dof,
            var: dof_var[c.dof],
            multiplier: c.multiplier,
            offset: c.offset,
            lower: j.lower,
            upper: j.upper,
            inv_range: 1.0 / (j.upper - j.lower).max(1e-9),
        });
    }
    joint_bounds
}

impl Layout {
    /// The box `[lower, upper]` of every unknown, in its own units (rad or m for
    /// a DOF, m for a slide; unbounded for the wrist and frozen DOF): the
    /// intersection of the limits of every joint a DOF drives (a mimic joint
    /// `v = m q + o` in `[lo, hi]` bounds `q` by `(lo − o)/m` and `(hi − o)/m`),
    /// and `[0, L]` for the slide along a pad of length `L`. Each joint's range
    /// is shrunk by `keep` (a normalised margin in `[0, ½)`) at both ends: the
    /// joint stays at least `keep` of its range away from either limit.
    pub(crate) fn variable_boxes(
        &self,
        hand: &Hand,
        problem: &GraspProblem,
        keep: f64,
    ) -> Vec<(f64, f64)> {
        let mut boxes = vec![(f64::NEG_INFINITY, f64::INFINITY); self.n_vars];
        for b in &self.joint_bounds {
            let inset = keep * (b.upper - b.lower);
            let (a, c) = (
                (b.lower + inset - b.offset) / b.multiplier,
                (b.upper - inset - b.offset) / b.multiplier,
            );
            let slot = &mut boxes[b.var];
            slot.0 = slot.0.max(a.min(c));
            slot.1 = slot.1.min(a.max(c));
        }
        for (ci, contact) in problem.contacts.iter().enumerate() {
            if let Some(var) = self.slide_var[ci] {
                boxes[var] = (0.0, hand.fingers[contact.finger].geometry.length);
            }
        }
        boxes
    }
}

/// A point of the search: wrist pose, DOF values, slides (one per contact; unused for precision).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct State {
    pub(crate) wrist: Isometry3<f64>,
    pub(crate) q: Vec<f64>,
    pub(crate) slides: Vec<f64>,
}

impl State {
    /// `self = other.clone()`, in `self`'s buffers.
    pub(crate) fn copy_from(&mut self, other: &Self) {
        self.wrist = other.wrist;
        self.q.clone_from(&other.q);
        self.slides.clone_from(&other.slides);
    }

    /// `out = self ⊞ delta` (left rotation increment on the wrist).
    pub(crate) fn retract(&self, delta: &[f64], layout: &Layout, out: &mut State) {
        let (t, rotation) = if layout.wrist_free {
            let w = layout.wrist_var;
            let dt = Vector3::new(delta[w], delta[w + 1], delta[w + 2]);
            let dw = Vector3::new(delta[w + 3], delta[w + 4], delta[w + 5]);
            (
                self.wrist.translation.vector + dt,
                UnitQuaternion::from_scaled_axis(dw) * self.wrist.rotation,
            )
        } else {
            (self.wrist.translation.vector, self.wrist.rotation)
        };
        out.wrist = Isometry3::from_parts(Translation3::from(t), rotation);
        for (i, (o, s)) in out.q.iter_mut().zip(&self.q).enumerate() {
            *o = if layout.frozen[i] {
                *s
            } else {
                s + delta[layout.dof_var[i]]
            };
        }
        for (i, (o, s)) in out.slides.iter_mut().zip(&self.slides).enumerate() {
            *o = layout.slide_var[i].map_or(*s, |v| s + delta[v]);
        }
    }
}

/// Which variables move each link, for the avoidance rows of one solve.
#[derive(Debug, Clone)]
pub(crate) struct AvoidanceLayout {
    /// Per link: the movable joints between the root and it.
    pub(crate) link_joints: Vec<Vec<usize>>,
    /// Per link: its free DOF with their variables, or `None` when its rows
    /// would leave the envelope (or it has no shape).
    pub(crate) link_vars: Vec<Option<Vec<(usize, usize)>>>,
    pub(crate) wrist_var: Option<usize>,
    /// Ordered pairs of links tested against each other, with what moves the
    /// first relative to the second.
    pub(crate) self_pairs: Vec<SelfPair>,
}

/// Link `a`'s probes against link `b`'s shapes: the rows move `a` by the
/// joints on its path from the root that are not on `b`'s (the wrist and
/// shared joints move both alike), and `b`'s rows of the reversed pair move
/// `b`; the cross terms are left out of each row's Jacobian.
#[derive(Debug, Clone)]
pub(crate) struct SelfPair {
    pub(crate) a: usize,
    pub(crate) b: usize,
    pub(crate) joints: Vec<usize>,
    pub(crate) vars: Vec<(usize, usize)>,
}

impl AvoidanceLayout {
    /// `dof_var`, `frozen` and `first` as in [`Layout`].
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
            let vars = free_vars(hand, &joints, dof_var, frozen);
            let mut cols: Vec<usize> = vars.iter().map(|&(_, v)| v).collect();
            if let Some(w) = wrist_var {
                cols.extend(w..w + WRIST_VARS);
            }
            if in_envelope(&cols, first) && !scene.model.link_shapes(link).is_empty() {
                link_vars[link] = Some(vars);
            }
            link_joints[link] = joints;
        }
        // The scene's pairs in both orders, by first then second link.
        let mut ordered: Vec<(usize, usize)> = if scene.settings.self_collision {
            scene
                .link_pairs
                .iter()
                .flat_map(|&(a, b)| [(a, b), (b, a)])
                .collect()
        } else {
            Vec::new()
        };
        ordered.sort_unstable();
        let mut self_pairs = Vec::new();
        // Buffers reused across the pairs (a hand has hundreds).
        let (mut joints, mut vars, mut cols) = (Vec::new(), Vec::new(), Vec::new());
        for (a, b) in ordered {
            joints.clear();
            joints.extend(
                link_joints[a]
                    .iter()
                    .copied()
                    .filter(|j| !link_joints[b].contains(j)),
            );
            free_vars_into(hand, &joints, dof_var, frozen, &mut vars);
            cols.clear();
            cols.extend(vars.iter().map(|&(_, v)| v));
            if !vars.is_empty() && in_envelope(&cols, first) {
                self_pairs.push(SelfPair {
                    a,
                    b,
                    joints: joints.clone(),
                    vars: vars.clone(),
                });
            }
        }
        Self {
            link_joints,
            link_vars,
            wrist_var,
            self_pairs,
        }
    }
}

/// The free DOF that `joints` move, with their variables, by variable.
fn free_vars(
    hand: &Hand,
    joints: &[usize],
    dof_var: &[usize],
    frozen: &[bool],
) -> Vec<(usize, usize)> {
    let mut vars = Vec::new();
    free_vars_into(hand, joints, dof_var, frozen, &mut vars);
    vars
}

/// [`free_vars`] into `vars` (cleared first).
fn free_vars_into(
    hand: &Hand,
    joints: &[usize],
    dof_var: &[usize],
    frozen: &[bool],
    vars: &mut Vec<(usize, usize)>,
) {
    vars.clear();
    vars.extend(
        joints
            .iter()
            .filter_map(|&j| hand.joints()[j].coupling.map(|c| c.dof))
            .filter(|&d| !frozen[d])
            .map(|d| (d, dof_var[d])),
    );
    vars.sort_unstable_by_key(|&(_, v)| v);
    vars.dedup();
}

/// True when a row over the ascending columns `cols` stays inside the normal
/// matrix's envelope (`first[b] ≤ a` for every pair of its columns `a < b`).
fn in_envelope(cols: &[usize], first: &[usize]) -> bool {
    cols.iter()
        .enumerate()
        .all(|(i, &b)| cols[..i].iter().all(|&a| first[b] <= a))
}
