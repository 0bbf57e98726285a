//! Candidate contact sets for 2 to 5 fingers, ranked by Ferrari-Canny epsilon.
//!
//! Surface points are sampled by area ([`sample_surface`]); each of
//! [`OVERSAMPLE`] times `count` anchors drawn among them (contact 0, the
//! thumb's) gets partners: for two contacts an antipodal one found by ray
//! casts ([`super::antipodal`]; both friction cones hold for the circular
//! cone inscribed in the quality's polygonal one), for three to five the others across from it,
//! side by side ([`super::opposed`]). Repeated sets are dropped, the sets are
//! scored by [`super::ferrari_canny`] (torque reference: the surface centroid;
//! characteristic length: the object's radius) and the best `count` are kept;
//! an upper bound of each set's epsilon spares the hulls of the sets that cannot
//! be among them (`super::bound`).
//!
//! Determinism: the pool comes from stream 0 of a `ChaCha8Rng` seeded with
//! `seed`, anchor `k`'s partners from stream `k + 1`, so the answer does not
//! depend on the number of threads (anchors and scores run on rayon).

use std::collections::HashSet;

use nalgebra::Vector3;
use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::antipodal::{antipodal_partner, PairLimits};
use super::bound::epsilon_upper_bound;
use super::hull::{epsilon_unchecked, EPSILON_FLOOR};
use super::opposed::{opposed_set, OpposedLimits};
use super::sample::{sample_surface, SurfacePoint};
use super::surface::Surface;
use super::wrench::{
    wrenches_unchecked, ContactModel, Wrench, DEFAULT_CONTACT_RADIUS, DEFAULT_EDGES,
};
use crate::error::{Error, Result};

/// Fewest contacts per set.
pub const MIN_CONTACTS: usize = 2;
/// Most contacts per set.
pub const MAX_CONTACTS: usize = 5;
/// Raw sets formed per requested set; the best `count` of them are returned.
pub const OVERSAMPLE: usize = 4;
/// Default smallest distance between two contacts of a set, metres (two
/// fingers cannot touch the same spot).
pub const DEFAULT_MIN_SEPARATION: f64 = 0.01;
/// Most sets one call may ask for (bounds the memory of the anchors).
pub const MAX_SETS: usize = 1 << 24;

/// What [`contact_sets`] forms and how it scores it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactSetOptions {
    /// Contacts per set, 2 to 5 (one per finger; contact 0 is the thumb's).
    pub n_contacts: usize,
    /// Sets wanted; fewer are returned when the surface does not offer enough.
    pub count: usize,
    /// Seed of every random draw.
    pub seed: u64,
    /// Coulomb friction coefficient of the sampling and the quality, >= 0.
    pub friction: f64,
    /// Surface points sampled to form sets from, >= 1.
    pub samples: usize,
    /// Smallest distance between two contacts of a set, metres.
    pub min_separation: f64,
    /// Largest distance between the anchor and any other contact, metres
    /// (what the hand can span); `None` for no bound.
    pub max_span: Option<f64>,
    /// Three or more contacts: smallest distance between the side-by-side
    /// contacts 1..n-1, metres; `None`: `min_separation` (never less than it).
    pub side_spacing: Option<f64>,
    /// Friction-cone edges of the quality, >= 3.
    pub edges: usize,
    /// Soft-contact patch radius of the quality, metres.
    pub contact_radius: f64,
}

impl Default for ContactSetOptions {
    fn default() -> Self {
        Self {
            n_contacts: MIN_CONTACTS,
            count: 64,
            seed: 0,
            friction: 0.5,
            samples: 2000,
            min_separation: DEFAULT_MIN_SEPARATION,
            max_span: None,
            side_spacing: None,
            edges: DEFAULT_EDGES,
            contact_radius: DEFAULT_CONTACT_RADIUS,
        }
    }
}

impl ContactSetOptions {
    /// Checks every field.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] naming the field that is out of range or NaN.
    pub fn validate(&self) -> Result<()> {
        let bad =
            |option: &'static str, message: String| Err(Error::InvalidOption { option, message });
        if !(MIN_CONTACTS..=MAX_CONTACTS).contains(&self.n_contacts) {
            return bad(
                "n_contacts",
                format!(
                    "must be between {MIN_CONTACTS} and {MAX_CONTACTS}, got {}",
                    self.n_contacts
                ),
            );
        }
        if !(1..=MAX_SETS).contains(&self.count) {
            return bad(
                "count",
                format!("must be in 1..={MAX_SETS}, got {}", self.count),
            );
        }
        if self.samples < 1 {
            return bad(
                "samples",
                format!("must be at least 1, got {}", self.samples),
            );
        }
        if !(self.friction >= 0.0 && self.friction.is_finite()) {
            return bad(
                "friction",
                format!("must be finite and >= 0, got {}", self.friction),
            );
        }
        if !(self.min_separation >= 0.0 && self.min_separation.is_finite()) {
            return bad(
                "min_separation",
                format!("must be finite and >= 0 m, got {}", self.min_separation),
            );
        }
        if let Some(span) = self.max_span {
            if span.is_nan() || span <= 0.0 {
                return bad("max_span", format!("must be > 0 m, got {span}"));
            }
        }
        if let Some(spacing) = self.side_spacing {
            if !(spacing >= 0.0 && spacing.is_finite()) {
                return bad(
                    "side_spacing",
                    format!("must be finite and >= 0 m, got {spacing}"),
                );
            }
        }
        Ok(())
    }
}

/// Contact sets, best first: set `k`'s contact `i` is entry `k * n_contacts + i`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ContactSets {
    /// Contacts per set.
    pub n_contacts: usize,
    /// Contact points on the surface, object frame, metres.
    pub points: Vec<Vector3<f64>>,
    /// Outward unit surface normals at the points, object frame.
    pub normals: Vec<Vector3<f64>>,
    /// Ferrari-Canny epsilon of each set, 0 when not force closure; non-increasing.
    pub quality: Vec<f64>,
}

impl ContactSets {
    /// Number of sets.
    #[must_use]
    pub fn len(&self) -> usize {
        self.quality.len()
    }

    /// Whether there is no set.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.quality.is_empty()
    }
}

/// One candidate set: its contacts, anchor first.
pub(super) type RawSet = Vec<SurfacePoint>;

/// Samples contact sets on `surface` and ranks them by grasp quality.
///
/// # Errors
/// As [`ContactSetOptions::validate`] and [`ContactModel::validate`].
pub fn contact_sets(surface: &Surface, options: &ContactSetOptions) -> Result<ContactSets> {
    options.validate()?;
    let model = ContactModel {
        friction: options.friction,
        edges: options.edges,
        contact_radius: options.contact_radius,
        center: surface.centroid(),
        length: surface.radius(),
    };
    model.validate()?;
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let pool = sample_surface(surface, options.samples, &mut rng);
    let anchors = draw_anchors(options.samples, OVERSAMPLE * options.count, &mut rng);
    let raw: Vec<Option<RawSet>> = anchors
        .par_iter()
        .enumerate()
        .map(|(k, &anchor)| {
            let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
            rng.set_stream(k as u64 + 1);
            form_set(surface, &pool, anchor, options, &mut rng)
        })
        .collect();
    let sets = unique(raw.into_iter().flatten());
    let quality = best_qualities(&sets, &model, options.count);
    let mut order: Vec<usize> = (0..sets.len()).collect();
    order.sort_by(|&a, &b| quality[b].total_cmp(&quality[a]));
    order.truncate(options.count);
    let mut out = ContactSets {
        n_contacts: options.n_contacts,
        ..ContactSets::default()
    };
    for k in order {
        out.points.extend(sets[k].iter().map(|c| c.point));
        out.normals.extend(sets[k].iter().map(|c| c.normal));
        out.quality.push(quality[k]);
    }
    Ok(out)
}

/// Sets scored per thread between two looks at the pruning threshold, once the
/// best `count` by bound are scored: small enough that scoring stops soon after
/// the threshold passes the next bound.
const SCORE_BATCH_PER_THREAD: usize = 2;

/// The epsilon of every set that can rank among the best `count`; the others get
/// `-inf` (their epsilon is below the `count`-th best, so they are never returned).
///
/// Sets are scored in the order of their upper bounds ([`epsilon_upper_bound`]),
/// in parallel batches; once the next bound is below the `count`-th best epsilon
/// found, no later set can enter the best `count`. A set whose bound is at most the
/// epsilon floor is not force closure: its epsilon is 0 without a hull. The best
/// `count` and their order are those of scoring every set.
pub(super) fn best_qualities(sets: &[RawSet], model: &ContactModel, count: usize) -> Vec<f64> {
    let wrenches: Vec<Vec<Wrench>> = sets
        .par_iter()
        .map(|set| {
            let points: Vec<_> = set.iter().map(|c| c.point).collect();
            let normals: Vec<_> = set.iter().map(|c| c.normal).collect();
            wrenches_unchecked(&points, &normals, model)
        })
        .collect();
    let bounds: Vec<f64> = wrenches
        .par_iter()
        .map(|w| epsilon_upper_bound(w))
        .collect();
    let mut by_bound: Vec<usize> = (0..sets.len()).collect();
    by_bound.sort_by(|&a, &b| bounds[b].total_cmp(&bounds[a]));
    let mut quality = vec![f64::NEG_INFINITY; sets.len()];
    let mut found: Vec<f64> = Vec::new();
    let threads = rayon::current_num_threads().max(1);
    let mut next = 0;
    while next < by_bound.len() {
        if found.len() >= count {
            let threshold = found[count - 1];
            if threshold > 0.0 && bounds[by_bound[next]] < threshold {
                break;
            }
        }
        // The best `count` by bound all need their hull (each bound is at least the
        // `count`-th best epsilon); after them, small batches stop soon after the
        // threshold passes the next bound.
        let batch = if next == 0 {
            count.max(threads)
        } else {
            SCORE_BATCH_PER_THREAD * threads
        };
        let chunk = &by_bound[next..(next + batch).min(by_bound.len())];
        let scored: Vec<f64> = chunk
            .par_iter()
            .map(|&k| {
                if bounds[k] <= EPSILON_FLOOR {
                    0.0
                } else {
                    epsilon_unchecked(&wrenches[k])
                }
            })
            .collect();
        for (&k, &q) in chunk.iter().zip(&scored) {
            quality[k] = q;
        }
        // Only the best `count` found set the threshold.
        found.extend(scored);
        found.sort_by(|a, b| b.total_cmp(a));
        found.truncate(count);
        next += chunk.len();
    }
    quality
}

/// `n` indices into a pool of `pool` samples: without repeats when the pool
/// is large enough, with repeats otherwise.
fn draw_anchors(pool: usize, n: usize, rng: &mut ChaCha8Rng) -> Vec<usize> {
    if n > pool {
        return (0..n).map(|_| rng.random_range(0..pool)).collect();
    }
    let mut all: Vec<usize> = (0..pool).collect();
    let (picked, _) = all.partial_shuffle(rng, n);
    picked.to_vec()
}

/// The set formed around `anchor` (an index into `pool`), if any.
fn form_set(
    surface: &Surface,
    pool: &[SurfacePoint],
    anchor: usize,
    options: &ContactSetOptions,
    rng: &mut ChaCha8Rng,
) -> Option<RawSet> {
    let max_span = options.max_span.unwrap_or(f64::INFINITY);
    if options.n_contacts == MIN_CONTACTS {
        let limits = PairLimits {
            cone_cos: inscribed_cone_cos(options.friction, options.edges),
            min_separation: options.min_separation,
            max_span,
        };
        let partner = antipodal_partner(surface, &pool[anchor], &limits, rng)?;
        return Some(vec![pool[anchor], partner]);
    }
    let limits = OpposedLimits {
        n_contacts: options.n_contacts,
        min_separation: options.min_separation,
        spacing: options
            .side_spacing
            .map_or(options.min_separation, |s| s.max(options.min_separation)),
        max_span,
    };
    let indices = opposed_set(pool, anchor, &limits, rng)?;
    Some(indices.into_iter().map(|i| pool[i]).collect())
}

/// Cosine of the half-angle of the circular cone inscribed in the linearised
/// friction cone (`edges` edges, coefficient `friction`): `atan(mu cos(pi /
/// edges))`. A pair whose connecting line lies in both inscribed cones is force
/// closure with the quality's own polygonal cones, not only with the circular
/// ones.
fn inscribed_cone_cos(friction: f64, edges: usize) -> f64 {
    let inscribed = friction * (std::f64::consts::PI / edges.max(3) as f64).cos();
    1.0 / inscribed.mul_add(inscribed, 1.0).sqrt()
}

/// `sets` without repeats (the same points in the same order), first
/// occurrences kept in their order.
fn unique(sets: impl Iterator<Item = RawSet>) -> Vec<RawSet> {
    let mut seen = HashSet::new();
    sets.filter(|set| {
        let key: Vec<u64> = set
            .iter()
            .flat_map(|c| c.point.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
            .collect();
        seen.insert(key)
    })
    .collect()
}
