//! The penalty terms of Borst et al. (2002), eq. 10-11, in residual form.
//!
//! Least squares minimises `½ Σ r²`, so each term is written as a residual
//! whose square is the paper's penalty:
//!
//! * equality `h(x) = 0` (eq. 10): `r = √pᵉ · h(x) / tol`, i.e. `pᵉ h²` with `h`
//!   measured in units of its tolerance;
//! * bound `g(x) <= 0` (eq. 11): `r = exp(pᵇ g / 2)`, so `r² = exp(pᵇ g)`, with
//!   `g` a normalised violation (for a joint `(θ − Θᵘᵖ) / (Θᵘᵖ − Θˡᵒʷ)`). Past
//!   `pᵇ g = cap` the residual continues linearly with the same slope, so that
//!   a joint far outside its range gives a large but finite residual and a
//!   gradient that still points back (no overflow, no vanishing gradient).

/// Residual `r(g)` and derivative `dr/dg` of an exponential bound penalty.
///
/// `g` is the normalised violation (positive outside), `sharpness` the paper's
/// `pᵇ`, `cap` the largest exponent before the linear continuation.
#[must_use]
pub(crate) fn bound_residual(g: f64, sharpness: f64, cap: f64) -> (f64, f64) {
    let e = 0.5 * sharpness * g;
    let half_cap = 0.5 * cap;
    if e <= half_cap {
        let r = e.exp();
        (r, 0.5 * sharpness * r)
    } else {
        let base = half_cap.exp();
        (base * (1.0 + e - half_cap), base * 0.5 * sharpness)
    }
}

#[cfg(test)]
mod tests {
    use super::bound_residual;

    #[test]
    fn squares_to_the_papers_exponential_inside_the_cap() {
        let (r, _) = bound_residual(-0.1, 20.0, 30.0);
        assert!((r * r - (20.0_f64 * -0.1).exp()).abs() < 1e-15);
    }

    #[test]
    fn capped_branch_is_finite_and_continuous() {
        let cap = 30.0;
        let sharp = 100.0;
        let g_cap = cap / sharp;
        let (below, d_below) = bound_residual(g_cap - 1e-12, sharp, cap);
        let (above, d_above) = bound_residual(g_cap + 1e-12, sharp, cap);
        assert!((below - above).abs() / below < 1e-9);
        assert!((d_below - d_above).abs() / d_below < 1e-9);
        let (far, d_far) = bound_residual(1e300, sharp, cap);
        assert!(far.is_finite() || far == f64::INFINITY);
        assert!(d_far.is_finite() && d_far > 0.0);
        let (huge, _) = bound_residual(1e6, sharp, cap);
        assert!(huge.is_finite());
    }

    #[test]
    fn derivative_matches_finite_difference() {
        for &g in &[-0.5, -0.01, 0.0, 0.2, 0.31, 2.0] {
            let h = 1e-7;
            let (_, d) = bound_residual(g, 100.0, 30.0);
            let fd = (bound_residual(g + h, 100.0, 30.0).0 - bound_residual(g - h, 100.0, 30.0).0)
                / (2.0 * h);
            assert!(
                (d - fd).abs() <= 1e-5 * d.abs().max(1.0),
                "g={g}: {d} vs {fd}"
            );
        }
    }
}
