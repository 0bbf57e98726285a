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

use nalgebra::{Cholesky, Matrix6, Vector6};

use crate::residuals::{NormalEquations, WRIST_VARS};

/// Largest block handled here (a finger's own DOF plus its slide); larger ones
/// take the envelope path.
pub(crate) const MAX_BLOCK: usize = 12;

/// The block structure of a layout: `(start, len)` of each block before the wrist.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Blocks {
    pub(crate) blocks: Vec<(usize, usize)>,
    /// Index of the first wrist unknown (`n − 6`).
    pub(crate) wrist: usize,
}

impl Blocks {
    /// The blocks from the envelope `first` (row `i` is zero left of `first[i]`),
    /// or `None` when some row before the wrist reaches outside its block
    /// (DOF shared between contacts) or a block is too large.
    pub(crate) fn from_envelope(first: &[usize], wrist: usize) -> Option<Self> {
        let mut blocks: Vec<(usize, usize)> = Vec::new();
        for (i, &f) in first.iter().enumerate().take(wrist) {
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
        if blocks.iter().any(|b| b.1 > MAX_BLOCK) || first.len() != wrist + WRIST_VARS {
            return None;
        }
        Some(Self { blocks, wrist })
    }
}

/// Scratch values kept per block: `Y` (len × 6), `y` (len), `L` (len × len).
fn block_storage(len: usize) -> usize {
    len * (WRIST_VARS + 1) + len * len
}

/// Size of the scratch buffer `ys` for `n` unknowns.
pub(crate) fn scratch_len(n: usize) -> usize {
    n * (WRIST_VARS + 1 + MAX_BLOCK)
}

/// Solves `(JᵀJ + λD) δ = −Jᵀr` as in `lm::damped_solve`; false when not positive definite.
pub(crate) fn arrowhead_solve(
    eq: &NormalEquations,
    layout: &Blocks,
    lambda: f64,
    floor: f64,
    ys: &mut [f64],
    step: &mut [f64],
) -> bool {
    let n = layout.wrist + WRIST_VARS;
    let w = layout.wrist;
    let damped = |i: usize| {
        let d = eq.jtj[i * n + i];
        d + lambda * d.max(floor)
    };
    // S and its right-hand side as fixed arrays (lower triangle of S), so that the
    // 6-wide loops below are unrolled without bounds checks.
    let mut s = [[0.0; WRIST_VARS]; WRIST_VARS];
    let mut rhs = [0.0; WRIST_VARS];
    for r in 0..WRIST_VARS {
        rhs[r] = -eq.jtr[w + r];
        for c in 0..r {
            s[r][c] = eq.jtj[(w + r) * n + w + c];
        }
        s[r][r] = damped(w + r);
    }
    // `ys` holds, per block, Y (len × 6, row-major) then y (len).
    let mut l = [0.0; MAX_BLOCK * MAX_BLOCK];
    let mut base = 0;
    for &(start, len) in &layout.blocks {
        // Cholesky of the block, L in `l` (row-major len × len, lower).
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
        let (y_mat, rest) = ys[base..].split_at_mut(len * WRIST_VARS);
        let y_vec = &mut rest[..len];
        // Y = L⁻¹ Cᵀ with C[r][i] = jtj[(w + r), start + i]; y = L⁻¹ g.
        for i in 0..len {
            for r in 0..WRIST_VARS {
                let mut v = eq.jtj[(w + r) * n + start + i];
                for k in 0..i {
                    v -= l[i * MAX_BLOCK + k] * y_mat[k * WRIST_VARS + r];
                }
                y_mat[i * WRIST_VARS + r] = v / l[i * MAX_BLOCK + i];
            }
            let mut v = -eq.jtr[start + i];
            for k in 0..i {
                v -= l[i * MAX_BLOCK + k] * y_vec[k];
            }
            y_vec[i] = v / l[i * MAX_BLOCK + i];
        }
        for (i, &yi) in y_vec.iter().enumerate() {
            let row = <[f64; WRIST_VARS]>::try_from(&y_mat[i * WRIST_VARS..(i + 1) * WRIST_VARS])
                .unwrap_or([0.0; WRIST_VARS]);
            for r in 0..WRIST_VARS {
                rhs[r] -= row[r] * yi;
                for c in 0..=r {
                    s[r][c] -= row[r] * row[c];
                }
            }
        }
        // Keep L for the back substitution (len² values after y).
        let tail = &mut ys[base + len * (WRIST_VARS + 1)..base + block_storage(len)];
        for i in 0..len {
            for j in 0..len {
                tail[i * len + j] = if j <= i { l[i * MAX_BLOCK + j] } else { 0.0 };
            }
        }
        base += block_storage(len);
    }
    let full = Matrix6::from_fn(|r, c| if c <= r { s[r][c] } else { s[c][r] });
    let Some(chol) = Cholesky::new(full) else {
        return false;
    };
    let dg = chol.solve(&Vector6::from(rhs));
    for r in 0..WRIST_VARS {
        step[w + r] = dg[r];
    }
    let mut base = 0;
    for &(start, len) in &layout.blocks {
        let y_mat = &ys[base..base + len * WRIST_VARS];
        let y_vec = &ys[base + len * WRIST_VARS..base + len * (WRIST_VARS + 1)];
        let lt = &ys[base + len * (WRIST_VARS + 1)..base + len * (WRIST_VARS + 1) + len * len];
        // Lᵀ δ = y − Y δ_G, backwards.
        for i in (0..len).rev() {
            let mut v = y_vec[i];
            for r in 0..WRIST_VARS {
                v -= y_mat[i * WRIST_VARS + r] * dg[r];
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

    #[test]
    fn block_elimination_matches_the_envelope_cholesky() {
        let hand = Hand::dlr_hand2();
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for (k, grasp) in [
            (2, GraspType::Pinch),
            (3, GraspType::Precision),
            (4, GraspType::Pinch),
        ] {
            let fingers: Vec<usize> = (0..k).collect();
            let g = reachable(&hand, &fingers, &vec![grasp; k], &mut rng).unwrap();
            let names: Vec<&str> = fingers.iter().map(|&f| hand.finger_names()[f]).collect();
            let problem =
                GraspProblem::new(&hand, &g.points, &g.normals, &names, &g.grasp).unwrap();
            let layout = Layout::new(&hand, &problem);
            let blocks = layout
                .blocks
                .clone()
                .expect("the DLR layout is an arrowhead");
            let state = State {
                wrist: g.wrist,
                q: hand.mid_configuration(),
                slides: vec![0.01; k],
            };
            let mut eq = NormalEquations::new(layout.n_vars);
            let weights = Weights {
                equality: 10.0,
                sharpness: 50.0,
                objective: Objective::default(),
            };
            Evaluator::new(&hand).evaluate(
                &hand,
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
                        (x - y).abs() <= 1e-9 * scale.max(1e-12),
                        "{x} vs {y} (lambda {lambda})"
                    );
                }
            }
        }
    }

    #[test]
    fn shared_dof_layouts_are_not_arrowheads() {
        // Row 3 reaches back to column 0 across the block [2, 3): a shared DOF.
        assert!(Blocks::from_envelope(&[0, 0, 2, 0, 0, 0, 0, 0, 0, 0], 4).is_none());
        let b = Blocks::from_envelope(&[0, 0, 2, 2, 0, 0, 0, 0, 0, 0], 4).unwrap();
        assert_eq!(b.blocks, vec![(0, 2), (2, 2)]);
    }
}
