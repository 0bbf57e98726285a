//! A cheap upper bound of the Ferrari-Canny epsilon, so that only the sets that can
//! rank among the best `count` need their 6-D hull.
//!
//! For a wrench set `W` with the origin inside its hull and any unit direction
//! `u`, the hull lies in the half-space `w . u <= h(u)` with the support value
//! `h(u) = max_i w_i . u`; the origin is at distance `h(u)` from that plane, so
//! the largest ball about the origin inside the hull (radius epsilon) has
//! `epsilon <= h(u)` for every `u`. The bound is `h` minimised over the unit
//! sphere by projected subgradient descent from a few fixed starts, each
//! finished by facet steps (the normal of the hyperplane through the six
//! wrenches highest along the current `u`): any `u` gives a valid bound, the
//! steps only tighten it. When the bound is at
//! most the epsilon floor, the set is not force closure and its epsilon is 0.

use nalgebra::{SMatrix, SVector};

use super::wrench::{dot, Wrench, WRENCH_DIM};

/// Descent steps per start.
const STEPS: usize = 24;

/// First step length on the sphere (radians, roughly); it shrinks as `1/sqrt(k)`.
const FIRST_STEP: f64 = 0.5;

/// An upper bound of the epsilon of `wrenches` (`+inf` for an empty set).
pub(crate) fn epsilon_upper_bound(wrenches: &[Wrench]) -> f64 {
    let mut best = f64::INFINITY;
    for start in starts() {
        let (value, u) = descend(wrenches, start);
        best = best.min(value).min(facet_steps(wrenches, u));
    }
    best
}

/// Facet steps per start.
const FACET_STEPS: usize = 8;

/// A wrench whose distance from the affine span of those chosen before it is at
/// most this share of its distance from the first is taken as in that span.
const INDEPENDENCE: f64 = 1e-9;

/// `h` after facet steps from `u`: the hyperplane through the six wrenches
/// highest along `u` (the first affinely independent six) gives the next
/// direction, while `h` falls. Near a facet, those six lie on it and one step
/// lands on the facet's normal, where the descent only creeps.
fn facet_steps(wrenches: &[Wrench], mut u: Wrench) -> f64 {
    let Some((mut best, _)) = support(wrenches, &u) else {
        return f64::INFINITY;
    };
    for _ in 0..FACET_STEPS {
        let Some(next) = facet_normal(wrenches, &u) else {
            break;
        };
        match support(wrenches, &next) {
            Some((value, _)) if value < best => {
                best = value;
                u = next;
            }
            _ => break,
        }
    }
    best
}

/// The unit normal, oriented along `u`, of the hyperplane through the first six
/// affinely independent wrenches in the order of `w . u`, highest first; None
/// when there are not six or the hyperplane passes through the origin.
fn facet_normal(wrenches: &[Wrench], u: &Wrench) -> Option<Wrench> {
    let mut order: Vec<(f64, &Wrench)> = wrenches.iter().map(|w| (dot(w, u), w)).collect();
    order.sort_by(|a, b| b.0.total_cmp(&a.0));
    let first = order.first()?.1;
    let mut chosen = vec![*first];
    let mut span: Vec<SVector<f64, WRENCH_DIM>> = Vec::with_capacity(WRENCH_DIM - 1);
    for &(_, w) in &order[1..] {
        let mut d = SVector::<f64, WRENCH_DIM>::from_fn(|k, _| w[k] - first[k]);
        let length = d.norm();
        for b in &span {
            d -= b * b.dot(&d);
        }
        if d.norm() > INDEPENDENCE * length {
            span.push(d.normalize());
            chosen.push(*w);
            if chosen.len() == WRENCH_DIM {
                break;
            }
        }
    }
    if chosen.len() < WRENCH_DIM {
        return None;
    }
    // The hyperplane x . w = 1 through the six; its unit normal is x / |x|.
    let m = SMatrix::<f64, WRENCH_DIM, WRENCH_DIM>::from_fn(|r, c| chosen[r][c]);
    let x = m.lu().solve(&SVector::repeat(1.0))?;
    let norm = x.norm();
    if !(norm.is_finite() && norm > 0.0) {
        return None;
    }
    let x: Wrench = std::array::from_fn(|k| x[k] / norm);
    let sign = if dot(&x, u) < 0.0 { -1.0 } else { 1.0 };
    Some(x.map(|c| sign * c))
}

/// The 12 axis directions `+-e_k` and the 2 diagonals `+-(1, ..., 1) / sqrt 6`.
fn starts() -> impl Iterator<Item = Wrench> {
    let axes = (0..2 * WRENCH_DIM).map(|k| {
        let mut u = [0.0; WRENCH_DIM];
        u[k / 2] = if k % 2 == 0 { 1.0 } else { -1.0 };
        u
    });
    let d = 1.0 / (WRENCH_DIM as f64).sqrt();
    axes.chain([[d; WRENCH_DIM], [-d; WRENCH_DIM]])
}

/// `min h(u)` along a projected subgradient descent from `u` (the smallest seen)
/// and the direction where it was seen.
fn descend(wrenches: &[Wrench], mut u: Wrench) -> (f64, Wrench) {
    let mut best = (f64::INFINITY, u);
    for k in 0..STEPS {
        let Some((value, top)) = support(wrenches, &u) else {
            return best;
        };
        if value < best.0 {
            best = (value, u);
        }
        // The subgradient of h at u is the top wrench; its part along the sphere.
        let along = dot(top, &u);
        let mut g = [0.0; WRENCH_DIM];
        for (gi, (ti, ui)) in g.iter_mut().zip(top.iter().zip(&u)) {
            *gi = ti - along * ui;
        }
        let norm = g.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm <= f64::EPSILON {
            return best;
        }
        let step = FIRST_STEP / ((k + 1) as f64).sqrt() / norm;
        for (ui, gi) in u.iter_mut().zip(&g) {
            *ui -= step * gi;
        }
        let length = u.iter().map(|v| v * v).sum::<f64>().sqrt();
        for ui in &mut u {
            *ui /= length;
        }
    }
    best
}

/// `h(u)` and the wrench that attains it; None for an empty set.
fn support<'a>(wrenches: &'a [Wrench], u: &Wrench) -> Option<(f64, &'a Wrench)> {
    wrenches
        .iter()
        .map(|w| (dot(w, u), w))
        .max_by(|a, b| a.0.total_cmp(&b.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::hull::epsilon_unchecked;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn bounds_the_hull_epsilon_from_above() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut positive = 0;
        for _ in 0..200 {
            let wrenches: Vec<Wrench> = (0..20)
                .map(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0) + 0.05))
                .collect();
            let exact = epsilon_unchecked(&wrenches);
            let bound = epsilon_upper_bound(&wrenches);
            // Not force closure (epsilon 0): the bound may be anything, even negative.
            assert!(
                exact == 0.0 || bound >= exact - 1e-12,
                "bound {bound} < epsilon {exact}"
            );
            positive += usize::from(exact > 0.0);
        }
        assert!(
            positive > 20,
            "too few force-closure sets ({positive}) to test the bound"
        );
    }

    #[test]
    fn a_set_on_one_side_has_a_non_positive_bound() {
        let wrenches: Vec<Wrench> = (0..10)
            .map(|k| {
                let mut w = [0.1 * f64::from(k); WRENCH_DIM];
                w[0] = 1.0 + f64::from(k);
                w
            })
            .collect();
        assert!(epsilon_upper_bound(&wrenches) <= 0.0);
    }
}
