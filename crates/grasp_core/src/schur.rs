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
//! The arithmetic is that of the envelope Cholesky in [`crate::lm`], in short
//! fixed-size loops.

// Dense kernels over several arrays at once: index loops are the clear form.
#![allow(clippy::needless_range_loop)]

use crate::residuals::NormalEquations;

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
        let mut blocks: Vec<(usize, usize)> = Vec::new();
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

/// Scratch values kept per block: `Y` (len × g), `y` (len), `L` (len × len).
fn block_storage(len: usize) -> usize {
    len * (MAX_GLOBAL + 1) + len * len
}

/// Size of the scratch buffer `ys` for `n` unknowns.
pub(crate) fn scratch_len(n: usize) -> usize {
    n * (MAX_GLOBAL + 1 + MAX_BLOCK)
}

/// Solves `(JᵀJ + λD) δ = −Jᵀr` as in `lm::damped_solve`; false when not positive definite.
pub(crate) fn arrowhead_solve(
    eq: &NormalEquations,
    layout: &Arrowhead,
    lambda: f64,
    floor: f64,
    ys: &mut [f64],
    step: &mut [f64],
) -> bool {
    let n = layout.n;
    let w = layout.global;
    let g = n - w;
    let damped = |i: usize| {
        let d = eq.jtj[i * n + i];
        d + lambda * d.max(floor)
    };
    // S (lower triangle) and its right-hand side in fixed arrays.
    let mut s = [[0.0; MAX_GLOBAL]; MAX_GLOBAL];
    let mut rhs = [0.0; MAX_GLOBAL];
    for r in 0..g {
        rhs[r] = -eq.jtr[w + r];
        for c in 0..r {
            s[r][c] = eq.jtj[(w + r) * n + w + c];
        }
        s[r][r] = damped(w + r);
    }
    let mut l = [0.0; MAX_BLOCK * MAX_BLOCK];
    let mut base = 0;
    for &(start, len) in &layout.blocks {
        // Cholesky of the block, L in `l` (row-major, lower).
        for i in 0..len {
            for j in 0..=i {
                let mut v = if i == j {
                    damped(start + i)
                } else {
                    eq.jtj[(start + i) * n + start + j]
                };
                for k in 0..j {
                    v -= l[i * MAX_BLOCK + k] * l[j * MAX_BLOCK + k];
                }
                if i == j {
                    if !(v > 0.0 && v.is_finite()) {
                        return false;
                    }
                    l[i * MAX_BLOCK + i] = v.sqrt();
                } else {
                    l[i * MAX_BLOCK + j] = v / l[j * MAX_BLOCK + j];
                }
            }
        }
        let (y_mat, rest) = ys[base..].split_at_mut(len * MAX_GLOBAL);
        let (y_vec, tail) = rest.split_at_mut(len);
        // Y = L⁻¹ Cᵀ with C[r][i] = jtj[(w + r), start + i]; y = L⁻¹ g. Row i of
        // Y is the column of C minus multiples of the rows above it: contiguous
        // axpys over the global unknowns.
        for i in 0..len {
            let (above, from_i) = y_mat.split_at_mut(i * MAX_GLOBAL);
            let row = &mut from_i[..g];
            for (r, v) in row.iter_mut().enumerate() {
                *v = eq.jtj[(w + r) * n + start + i];
            }
            let mut v = -eq.jtr[start + i];
            for k in 0..i {
                let lik = l[i * MAX_BLOCK + k];
                for (a, &b) in row
                    .iter_mut()
                    .zip(&above[k * MAX_GLOBAL..k * MAX_GLOBAL + g])
                {
                    *a -= lik * b;
                }
                v -= lik * y_vec[k];
            }
            let lii = l[i * MAX_BLOCK + i];
            for a in row.iter_mut() {
                *a /= lii;
            }
            y_vec[i] = v / lii;
        }
        // S −= Yᵀ Y, rhs −= Yᵀ y: one rank-one update per row of Y.
        for (i, &yi) in y_vec.iter().enumerate() {
            let row = &y_mat[i * MAX_GLOBAL..i * MAX_GLOBAL + g];
            for (r, &yr) in row.iter().enumerate() {
                rhs[r] -= yr * yi;
                for (sc, &yc) in s[r][..=r].iter_mut().zip(row) {
                    *sc -= yr * yc;
                }
            }
        }
        // Keep L for the back substitution (lower triangle, row-major).
        for i in 0..len {
            tail[i * len..=i * len + i].copy_from_slice(&l[i * MAX_BLOCK..=i * MAX_BLOCK + i]);
        }
        base += block_storage(len);
    }
    // S = M Mᵀ in place, then M z = rhs, Mᵀ δ_G = z.
    for i in 0..g {
        for j in 0..=i {
            let mut v = s[i][j];
            for k in 0..j {
                v -= s[i][k] * s[j][k];
            }
            if i == j {
                if !(v > 0.0 && v.is_finite()) {
                    return false;
                }
                s[i][i] = v.sqrt();
            } else {
                s[i][j] = v / s[j][j];
            }
        }
    }
    let mut dg = [0.0; MAX_GLOBAL];
    for i in 0..g {
        let mut v = rhs[i];
        for k in 0..i {
            v -= s[i][k] * dg[k];
        }
        dg[i] = v / s[i][i];
    }
    for i in (0..g).rev() {
        let mut v = dg[i];
        for k in (i + 1)..g {
            v -= s[k][i] * dg[k];
        }
        dg[i] = v / s[i][i];
    }
    step[w..n].copy_from_slice(&dg[..g]);
    let mut base = 0;
    for &(start, len) in &layout.blocks {
        let y_mat = &ys[base..base + len * MAX_GLOBAL];
        let y_vec = &ys[base + len * MAX_GLOBAL..base + len * (MAX_GLOBAL + 1)];
        let lt = &ys[base + len * (MAX_GLOBAL + 1)..base + block_storage(len)];
        // Lᵀ δ = y − Y δ_G, backwards.
        for i in (0..len).rev() {
            let mut v = y_vec[i];
            for r in 0..g {
                v -= y_mat[i * MAX_GLOBAL + r] * dg[r];
            }
            for k in (i + 1)..len {
                v -= lt[k * len + i] * step[start + k];
            }
            step[start + i] = v / lt[i * len + i];
        }
        base += block_storage(len);
    }
    step.iter().all(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::reachable;
    use crate::lm::damped_solve;
    use crate::problem::{GraspProblem, GraspType};
    use crate::residuals::{Evaluator, Layout, State, Weights};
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
        Evaluator::new(hand).evaluate(
            hand,
            &problem,
            &SolveOptions::default(),
            &layout,
            &state,
            weights,
            &mut eq,
        );
        let n = layout.n_vars;
        for lambda in [1e-6, 1e-2, 10.0] {
            let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
            let mut factor = vec![0.0; n * n];
            let mut ys = vec![0.0; scratch_len(n)];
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
