//! The normal equations solved by eliminating the per-contact blocks (the
//! Schur complement on the wrist), for the common layout without DOF shared
//! between contacts' fingers.
//!
//! With the unknowns ordered as blocks `B_1 … B_k` (a contact's own DOF and
//! slide, or a lone DOF) followed by the six wrist unknowns `G`, the damped
//! normal matrix is an arrowhead
//!
//! ```text
//! [ A_1            C_1ᵀ ] [δ_1]   [g_1]
//! [      ⋱         ⋮    ] [ ⋮ ] = [ ⋮ ]
//! [          A_k   C_kᵀ ] [δ_k]   [g_k]
//! [ C_1  …  C_k    A_G  ] [δ_G]   [g_G]
//! ```
//!
//! With `A_i = L_i L_iᵀ`, `Y_i = L_i⁻¹ C_iᵀ` and `y_i = L_i⁻¹ g_i`:
//! `(A_G − Σ Y_iᵀ Y_i) δ_G = g_G − Σ Y_iᵀ y_i`, then `δ_i = L_i⁻ᵀ (y_i − Y_i δ_G)`.
//! The arithmetic is that of the envelope Cholesky in [`crate::solver::lm`], in short
//! fixed-size loops.

// Dense kernels over several arrays at once: index loops are the clear form.
#![allow(clippy::needless_range_loop)]

use crate::solver::normal_equations::NormalEquations;

/// Largest block handled here (a finger's own DOF plus its slide); larger ones
/// take the envelope path.
pub(crate) const MAX_BLOCK: usize = 12;
/// Largest global part (the six wrist unknowns plus DOF shared between contacts'
/// fingers, such as a URDF's own wrist joints).
pub(crate) const MAX_GLOBAL: usize = 16;

/// The block structure of a layout: `(start, len)` of each block before the
/// global part `[global, n)`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Arrowhead {
    pub(crate) blocks: Vec<(usize, usize)>,
    /// Index of the first global unknown.
    pub(crate) global: usize,
    /// Number of unknowns.
    pub(crate) n: usize,
}

impl Arrowhead {
    /// The blocks from the envelope `first` (row `i` is zero left of `first[i]`)
    /// with the global part starting at `global`, or `None` when some row before
    /// it reaches outside its block, or a block or the global part is too large.
    pub(crate) fn from_envelope(first: &[usize], global: usize) -> Option<Self> {
        let mut blocks: Vec<(usize, usize)> = Vec::with_capacity(global);
        for (i, &f) in first.iter().enumerate().take(global) {
            if f == i {
                blocks.push((i, 1));
            } else {
                let last = blocks.last_mut()?;
                if f != last.0 || last.0 + last.1 != i {
                    return None;
                }
                last.1 += 1;
            }
        }
        let n = first.len();
        if blocks.iter().any(|b| b.1 > MAX_BLOCK) || n < global || n - global > MAX_GLOBAL {
            return None;
        }
        Some(Self { blocks, global, n })
    }
}

/// Global parts up to this size (the six wrist unknowns alone) take the kernel
/// sized exactly for them; larger ones are padded to [`MAX_GLOBAL`].
const WRIST_GLOBAL: usize = 6;

/// Scratch values kept per block for a global part padded to `G`: `Y`
/// (len × G, row-major), `y` (len), `L` (len × len, row-major lower triangle).
fn block_storage<const G: usize>(len: usize) -> usize {
    len * (G + 1) + len * len
}

impl Arrowhead {
    /// Size of the scratch buffer `ys` of [`arrowhead_solve`]: the values kept
    /// per block ([`block_storage`]) for the global part as it is padded there.
    pub(crate) fn scratch_len(&self) -> usize {
        let per_block: fn(usize) -> usize = if self.n - self.global <= WRIST_GLOBAL {
            block_storage::<WRIST_GLOBAL>
        } else {
            block_storage::<MAX_GLOBAL>
        };
        self.blocks.iter().map(|&(_, len)| per_block(len)).sum()
    }
}

/// Solves `(JᵀJ + λD) δ = −Jᵀr` as in `lm::damped_solve`; false when not positive definite.
///
/// `ys` has at least [`Arrowhead::scratch_len`] values; `step` has `n`.
pub(crate) fn arrowhead_solve(
    eq: &NormalEquations,
    layout: &Arrowhead,
    lambda: f64,
    floor: f64,
    ys: &mut [f64],
    step: &mut [f64],
) -> bool {
    let system = Damped {
        eq,
        n: layout.n,
        lambda,
        floor,
    };
    if layout.n - layout.global <= WRIST_GLOBAL {
        solve_padded::<WRIST_GLOBAL>(&system, layout, ys, step)
    } else {
        solve_padded::<MAX_GLOBAL>(&system, layout, ys, step)
    }
}

/// The damped normal matrix `JᵀJ + λD` (lower triangle of `eq.jtj`, `n × n`
/// row-major) and its right-hand side `−Jᵀr`.
struct Damped<'a> {
    eq: &'a NormalEquations,
    n: usize,
    lambda: f64,
    floor: f64,
}

impl Damped<'_> {
    /// Entry `(i, j)`, `j < i`, of the damped matrix (off the diagonal: undamped).
    fn below(&self, i: usize, j: usize) -> f64 {
        self.eq.jtj[i * self.n + j]
    }

    /// Diagonal entry `(i, i)` of the damped matrix.
    fn diagonal(&self, i: usize) -> f64 {
        let a = self.eq.jtj[i * self.n + i];
        a + self.lambda * a.max(self.floor)
    }

    /// Entry `i` of the right-hand side `−Jᵀr`.
    fn rhs(&self, i: usize) -> f64 {
        -self.eq.jtr[i]
    }
}

/// Blocks up to this size (a finger's own DOF and its slide, on the built-in
/// hands) are factored in a [`BlockFactor`] of this size, cheaper to set up
/// for every solve than one of [`MAX_BLOCK`].
const SMALL_BLOCK: usize = 5;

/// One block's part of the elimination, for blocks of up to `B` unknowns: its
/// factor `L`, `Y = L⁻¹ Cᵀ` (rows of the global part padded to `G`) and
/// `y = L⁻¹ g`; only the first `len` rows are used.
struct BlockFactor<const G: usize, const B: usize> {
    l: [[f64; B]; B],
    y_mat: [[f64; G]; B],
    y_vec: [f64; B],
}

/// The block elimination with the global part padded to `G >= g` unknowns.
///
/// The padding rows and columns of `S` are those of the identity and those of
/// `C` and of the right-hand side zero, and they come after the real ones: the
/// real entries see the same operations in the same order as without padding
/// (the padded terms add exact zeros last), so the step is bit-identical to the
/// unpadded elimination.
fn solve_padded<const G: usize>(
    system: &Damped<'_>,
    layout: &Arrowhead,
    ys: &mut [f64],
    step: &mut [f64],
) -> bool {
    let (w, n) = (layout.global, layout.n);
    let g = n - w;
    // S (lower triangle) and its right-hand side.
    let mut s = [[0.0; G]; G];
    let mut rhs = [0.0; G];
    for r in 0..g {
        rhs[r] = system.rhs(w + r);
        for c in 0..r {
            s[r][c] = system.below(w + r, w + c);
        }
        s[r][r] = system.diagonal(w + r);
    }
    for r in g..G {
        s[r][r] = 1.0;
    }
    // Made on the first block of their size (the same arithmetic in either).
    let mut small: Option<BlockFactor<G, SMALL_BLOCK>> = None;
    let mut large: Option<BlockFactor<G, MAX_BLOCK>> = None;
    let mut rest = &mut ys[..];
    for &(start, len) in &layout.blocks {
        let (kept, tail) = rest.split_at_mut(block_storage::<G>(len));
        let ok = if len == 1 {
            eliminate_single(system, start, w, g, &mut s, &mut rhs, kept)
        } else if len <= SMALL_BLOCK {
            let block = small.get_or_insert_with(BlockFactor::new);
            block.eliminate_block(system, start, len, w, g, &mut s, &mut rhs, kept)
        } else {
            let block = large.get_or_insert_with(BlockFactor::new);
            block.eliminate_block(system, start, len, w, g, &mut s, &mut rhs, kept)
        };
        if !ok {
            return false;
        }
        rest = tail;
    }
    let Some(dg) = solve_global(&mut s, &rhs) else {
        return false;
    };
    step[w..n].copy_from_slice(&dg[..g]);
    let mut kept = &ys[..];
    for &(start, len) in &layout.blocks {
        let (this, tail) = kept.split_at(block_storage::<G>(len));
        back_substitute(this, &dg, &mut step[start..start + len]);
        kept = tail;
    }
    step.iter().all(|v| v.is_finite())
}

impl<const G: usize, const B: usize> BlockFactor<G, B> {
    fn new() -> Self {
        Self {
            l: [[0.0; B]; B],
            y_mat: [[0.0; G]; B],
            y_vec: [0.0; B],
        }
    }

    /// The elimination of the block `start..start + len` (`len <= B`):
    /// [`BlockFactor::factor`], [`BlockFactor::eliminate`],
    /// [`BlockFactor::update_schur`] and [`BlockFactor::store`] into `kept`;
    /// false when the block is not positive definite.
    #[allow(clippy::too_many_arguments)]
    fn eliminate_block(
        &mut self,
        system: &Damped<'_>,
        start: usize,
        len: usize,
        w: usize,
        g: usize,
        s: &mut [[f64; G]; G],
        rhs: &mut [f64; G],
        kept: &mut [f64],
    ) -> bool {
        if !self.factor(system, start, len) {
            return false;
        }
        self.eliminate(system, start, len, w, g);
        self.update_schur(len, s, rhs);
        self.store(len, kept);
        true
    }

    /// Cholesky `A = L Lᵀ` of the block's damped diagonal block (rows
    /// `start..start + len`); false when not positive definite.
    fn factor(&mut self, system: &Damped<'_>, start: usize, len: usize) -> bool {
        let l = &mut self.l;
        for i in 0..len {
            for j in 0..i {
                let v = dot_from(system.below(start + i, start + j), &l[i][..j], &l[j][..j]);
                l[i][j] = v / l[j][j];
            }
            let v = dot_from(system.diagonal(start + i), &l[i][..i], &l[i][..i]);
            if !is_pivot(v) {
                return false;
            }
            l[i][i] = v.sqrt();
        }
        true
    }

    /// `Y = L⁻¹ Cᵀ` with `C[r][i] = jtj[w + r, start + i]` (`g` real columns,
    /// the padding zero) and `y = L⁻¹ g`. Row `i` of `Y` is the column of `C`
    /// minus multiples of the rows above it: axpys over the global unknowns.
    fn eliminate(&mut self, system: &Damped<'_>, start: usize, len: usize, w: usize, g: usize) {
        for i in 0..len {
            let mut row = [0.0; G];
            for (r, v) in row[..g].iter_mut().enumerate() {
                *v = system.below(w + r, start + i);
            }
            let mut v = system.rhs(start + i);
            for k in 0..i {
                let lik = self.l[i][k];
                for (a, &b) in row.iter_mut().zip(&self.y_mat[k]) {
                    *a -= lik * b;
                }
                v -= lik * self.y_vec[k];
            }
            let lii = self.l[i][i];
            for a in &mut row {
                *a /= lii;
            }
            self.y_mat[i] = row;
            self.y_vec[i] = v / lii;
        }
    }

    /// `S −= Yᵀ Y`, `rhs −= Yᵀ y`: one rank-one update per row of `Y`.
    fn update_schur(&self, len: usize, s: &mut [[f64; G]; G], rhs: &mut [f64; G]) {
        for (row, &yi) in self.y_mat[..len].iter().zip(&self.y_vec[..len]) {
            for r in 0..G {
                let yr = row[r];
                rhs[r] -= yr * yi;
                for (sc, &yc) in s[r][..=r].iter_mut().zip(row) {
                    *sc -= yr * yc;
                }
            }
        }
    }

    /// Writes `Y`, `y` and `L` (see [`block_storage`]) into `out`.
    fn store(&self, len: usize, out: &mut [f64]) {
        let (y_mat, rest) = out.split_at_mut(len * G);
        let (y_vec, lt) = rest.split_at_mut(len);
        for (dst, src) in y_mat.chunks_exact_mut(G).zip(&self.y_mat[..len]) {
            dst.copy_from_slice(src);
        }
        y_vec.copy_from_slice(&self.y_vec[..len]);
        for (dst, src) in lt.chunks_exact_mut(len).zip(&self.l[..len]) {
            dst.copy_from_slice(&src[..len]);
        }
    }
}

/// [`BlockFactor::factor`], [`BlockFactor::eliminate`],
/// [`BlockFactor::update_schur`] and [`BlockFactor::store`] of the
/// single-unknown block `start`, with the same operations in the same order
/// (the most common block: a lone DOF, or a finger's only DOF), without the
/// general loops; false when not positive definite. When the block's column of
/// `C` is exactly `+0` (bitwise; a DOF that no residual touches) its row of `Y`
/// is `+0 / l = +0`: the update `S −= 0 · 0` would leave `S` unchanged and is
/// skipped, and only `rhs −= 0 · y` is kept (it turns a `−0` into `+0`).
#[allow(clippy::too_many_arguments)]
fn eliminate_single<const G: usize>(
    system: &Damped<'_>,
    start: usize,
    w: usize,
    g: usize,
    s: &mut [[f64; G]; G],
    rhs: &mut [f64; G],
    kept: &mut [f64],
) -> bool {
    let d = system.diagonal(start);
    if !is_pivot(d) {
        return false;
    }
    let l = d.sqrt();
    let mut row = [0.0; G];
    let mut coupled = false;
    for (r, v) in row[..g].iter_mut().enumerate() {
        *v = system.below(w + r, start);
        coupled |= v.to_bits() != 0;
    }
    let y = system.rhs(start) / l;
    if coupled {
        for a in &mut row {
            *a /= l;
        }
        for r in 0..G {
            let yr = row[r];
            rhs[r] -= yr * y;
            for (sc, &yc) in s[r][..=r].iter_mut().zip(&row) {
                *sc -= yr * yc;
            }
        }
    } else {
        for v in rhs.iter_mut() {
            *v -= 0.0 * y;
        }
    }
    // The layout of `store`: Y (1 × G), y, L (1 × 1).
    kept[..G].copy_from_slice(&row);
    kept[G] = y;
    kept[G + 1] = l;
    true
}

/// A usable Cholesky pivot: positive and finite (false for NaN). The same
/// test as `v > 0.0 && v.is_finite()`, in two comparisons.
pub(crate) fn is_pivot(v: f64) -> bool {
    v > 0.0 && v < f64::INFINITY
}

/// `a − Σ_k x_k y_k`, subtracting in order of `k`.
fn dot_from(a: f64, x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).fold(a, |v, (p, q)| v - p * q)
}

/// Solves `S δ_G = rhs` by `S = M Mᵀ` in place (lower triangle), then
/// `M z = rhs`, `Mᵀ δ_G = z`; `None` when `S` is not positive definite.
fn solve_global<const G: usize>(s: &mut [[f64; G]; G], rhs: &[f64; G]) -> Option<[f64; G]> {
    for i in 0..G {
        for j in 0..i {
            let v = dot_from(s[i][j], &s[i][..j], &s[j][..j]);
            s[i][j] = v / s[j][j];
        }
        let v = dot_from(s[i][i], &s[i][..i], &s[i][..i]);
        if !is_pivot(v) {
            return None;
        }
        s[i][i] = v.sqrt();
    }
    let mut dg = [0.0; G];
    for i in 0..G {
        dg[i] = dot_from(rhs[i], &s[i][..i], &dg[..i]) / s[i][i];
    }
    for i in (0..G).rev() {
        let mut v = dg[i];
        for k in (i + 1)..G {
            v -= s[k][i] * dg[k];
        }
        dg[i] = v / s[i][i];
    }
    Some(dg)
}

/// `Lᵀ δ = y − Y δ_G`, backwards, for one block stored as by
/// [`BlockFactor::store`]; `delta` is the block's part of the step.
fn back_substitute<const G: usize>(kept: &[f64], dg: &[f64; G], delta: &mut [f64]) {
    let len = delta.len();
    let (y_mat, rest) = kept.split_at(len * G);
    let (y_vec, lt) = rest.split_at(len);
    for i in (0..len).rev() {
        let mut v = dot_from(y_vec[i], &y_mat[i * G..(i + 1) * G], dg);
        for k in (i + 1)..len {
            v -= lt[k * len + i] * delta[k];
        }
        delta[i] = v / lt[i * len + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::contact::GraspType;
    use crate::problem::generate::reachable;
    use crate::problem::grasp_problem::GraspProblem;
    use crate::solver::context::Context;
    use crate::solver::evaluator::Evaluator;
    use crate::solver::layout::{Layout, State};
    use crate::solver::lm::damped_solve;
    use crate::solver::normal_equations::Weights;
    use crate::{Hand, Objective, SolveOptions};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Solves the normal equations of a reachable problem of `fingers` at mid-range
    /// joints both ways; returns the size of the global part.
    fn assert_same_step(hand: &Hand, fingers: &[usize], grasp: GraspType, seed: u64) -> usize {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let g = reachable(hand, fingers, &vec![grasp; fingers.len()], &mut rng).unwrap();
        let names: Vec<&str> = fingers.iter().map(|&f| hand.finger_names()[f]).collect();
        let problem = GraspProblem::new(hand, &g.points, &g.normals, &names, &g.grasp).unwrap();
        let layout = Layout::new(hand, &problem);
        let blocks = layout.blocks.clone().expect("an arrowhead layout");
        let state = State {
            wrist: g.wrist,
            q: hand.mid_configuration(),
            slides: vec![0.01; fingers.len()],
        };
        let mut eq = NormalEquations::new(layout.n_vars);
        let weights = Weights {
            equality: 10.0,
            sharpness: 50.0,
            objective: Objective::default(),
            collision: 0.0,
            variable_bounds: true,
        };
        let options = SolveOptions::default();
        let ctx = Context::untimed(hand, &problem, &options, &layout);
        Evaluator::new(hand).evaluate(&ctx, &state, weights, &mut eq);
        let n = layout.n_vars;
        for lambda in [1e-6, 1e-2, 10.0] {
            let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
            let mut factor = vec![0.0; n * n];
            let mut ys = vec![0.0; blocks.scratch_len()];
            assert!(damped_solve(
                &eq,
                &layout.first,
                lambda,
                &mut factor,
                &mut a
            ));
            assert!(arrowhead_solve(&eq, &blocks, lambda, 1e-9, &mut ys, &mut b));
            let scale = a.iter().map(|v| v.abs()).fold(0.0, f64::max);
            for (x, y) in a.iter().zip(&b) {
                assert!(
                    (x - y).abs() <= 1e-8 * scale.max(1e-12),
                    "{x} vs {y} (lambda {lambda})"
                );
            }
        }
        n - blocks.global
    }

    #[test]
    fn block_elimination_matches_the_envelope_cholesky() {
        let hand = Hand::dlr_hand2();
        for (k, grasp) in [
            (2, GraspType::Pinch),
            (3, GraspType::Precision),
            (4, GraspType::Pinch),
        ] {
            let fingers: Vec<usize> = (0..k).collect();
            assert_eq!(assert_same_step(&hand, &fingers, grasp, 9 + k as u64), 6);
        }
    }

    /// A hand whose own wrist joint moves both fingers: a DOF shared between contacts.
    const SHARED_WRIST: &str = r#"<robot name="shared">
      <link name="palm"/><link name="hub"/><link name="a1"/><link name="a2"/><link name="b1"/><link name="b2"/>
      <joint name="wrist" type="revolute"><parent link="palm"/><child link="hub"/><axis xyz="1 0 0"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="a_base" type="revolute"><parent link="hub"/><child link="a1"/><origin xyz="0 0.02 0.05"/>
        <axis xyz="0 -1 0"/><limit lower="-0.5" upper="1.5" effort="1" velocity="1"/></joint>
      <joint name="a_tip" type="revolute"><parent link="a1"/><child link="a2"/><origin xyz="0 0 0.04"/>
        <axis xyz="0 -1 0"/><limit lower="0" upper="1.5" effort="1" velocity="1"/></joint>
      <joint name="b_base" type="revolute"><parent link="hub"/><child link="b1"/><origin xyz="0 -0.02 0.05"/>
        <axis xyz="0 1 0"/><limit lower="-0.5" upper="1.5" effort="1" velocity="1"/></joint>
      <joint name="b_tip" type="revolute"><parent link="b1"/><child link="b2"/><origin xyz="0 0 0.04"/>
        <axis xyz="0 1 0"/><limit lower="0" upper="1.5" effort="1" velocity="1"/></joint>
    </robot>"#;

    #[test]
    fn shared_dof_go_into_the_global_part() {
        let spec = |name: &str, link: &str, pad: f64| {
            crate::FingerSpec::new(
                name,
                link,
                nalgebra::Vector3::zeros(),
                nalgebra::Vector3::new(0.0, 0.0, 0.03),
                nalgebra::Vector3::new(pad, 0.0, 0.0),
                0.008,
            )
        };
        let hand = Hand::from_urdf_str(
            SHARED_WRIST,
            vec![spec("a", "a2", 1.0), spec("b", "b2", -1.0)],
        )
        .unwrap();
        // Six wrist unknowns and the shared wrist joint.
        assert_eq!(assert_same_step(&hand, &[0, 1], GraspType::Pinch, 3), 7);
    }

    #[test]
    fn rows_reaching_outside_their_block_are_not_arrowheads() {
        // Row 3 reaches back to column 0 across the block [2, 3): a shared DOF left before the global part.
        assert!(Arrowhead::from_envelope(&[0, 0, 2, 0, 0, 0, 0, 0, 0, 0], 4).is_none());
        let b = Arrowhead::from_envelope(&[0, 0, 2, 2, 0, 0, 0, 0, 0, 0], 4).unwrap();
        assert_eq!(b.global, 4);
        assert_eq!(b.blocks, vec![(0, 2), (2, 2)]);
    }
}
