//! The facets of the convex hull of the wrenches, by the double-description method on the
//! cone of the hull's supporting half-spaces.
//!
//! A half-space {w : u·w ≤ t} contains W = conv{gᵢ} iff u·gᵢ ≤ t for all i, so the supporting
//! half-spaces form the polyhedral cone C = {x = (u, t) ∈ ℝ⁷ : aᵢ·x ≤ 0}, aᵢ = (gᵢ, −1), the
//! epigraph of the support function h(u) = maxᵢ u·gᵢ. When W is full-dimensional C is pointed
//! (rank \[aᵢ\] = 7) and its extreme rays are exactly (nₓ, dₓ) up to scale, one per facet
//! {w : nₓ·w = dₓ} of W (nₓ the outward unit normal). The double-description method builds
//! the extreme rays of C by adding the constraints one at a time to a simplicial start cone:
//! rays violating the new constraint are dropped, and each pair of adjacent rays on opposite
//! sides gives the ray where their 2-face crosses it. Adjacency is decided combinatorially from
//! the sets of tight constraints, which keeps degenerate input (many wrenches on one facet,
//! e.g. the coplanar edges of one friction cone) exact: no triangulation, no merging.

use nalgebra::{SMatrix, SVector};

use super::error::QualityError;
use super::grasp_matrix::{GraspMatrix, Wrench};

/// Dimension of the cone: (u, t) ∈ ℝ⁷.
const DIM: usize = 7;

/// |aᵢ·x| ≤ this (x of unit norm, G scaled to max |gᵢⱼ| = 1) makes constraint i tight at x.
const ZERO_TOL: f64 = 1e-9;

/// A pivot of the start simplex must keep a residual norm above this (rows have norm ≥ 1).
const INDEPENDENCE_TOL: f64 = 1e-12;

/// Most extreme rays the cone may have at any stage; beyond it the facet enumeration stops
/// with [`QualityError::HullTooLarge`], which bounds ε's memory and time on any input. The
/// intermediate cones run far larger than the final hull (32 contacts × 8 edges on a sphere
/// pass 40 000 rays on the way to their facets); every 256-wrench sphere grasp measured
/// (4 × 64 … 32 × 8 contacts × edges, 0.6–6.5 s) stays below this limit.
pub const MAX_HULL_RAYS: usize = 400_000;

/// A ray x = (u, t) of the cone, scaled coordinates.
type Ray = SVector<f64, DIM>;

/// One facet {w : `normal`·w = `offset`} of W, with conv{gᵢ} ⊆ {w : normal·w ≤ offset}.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Facet {
    /// Outward unit normal nₓ (dimensionless).
    pub normal: Wrench,
    /// dₓ (wrench units): the plane's signed distance from the origin, positive when the
    /// origin is on the inner side.
    pub offset: f64,
}

/// All facets of conv{gᵢ} for a G whose columns span ℝ⁶ affinely.
///
/// # Errors
/// [`QualityError::Hull`] when no 7 rows aᵢ are numerically independent (a flat set that got
/// past the rank test), or a ray ends with u ≈ 0.
pub(super) fn facets(g: &GraspMatrix) -> Result<Vec<Facet>, QualityError> {
    let scale = g.columns().amax();
    if scale == 0.0 {
        return Err(hull_error("every wrench is zero"));
    }
    let rows: Vec<Ray> = g
        .columns()
        .column_iter()
        .map(|c| Ray::from_fn(|k, _| if k < 6 { c[k] / scale } else { -1.0 }))
        .collect();
    let start =
        independent_rows(&rows).ok_or_else(|| hull_error("the wrenches are numerically flat"))?;
    let mut cone = Cone::simplicial(&rows, &start)
        .ok_or_else(|| hull_error("the start simplex is singular"))?;
    for (i, a) in rows.iter().enumerate() {
        if !start.contains(&i) && !cone.add(i, a) {
            return Err(QualityError::HullTooLarge { max: MAX_HULL_RAYS });
        }
    }
    cone.rays.iter().map(|x| facet(x, scale)).collect()
}

fn hull_error(message: &str) -> QualityError {
    QualityError::Hull {
        message: message.to_owned(),
    }
}

/// The facet of ray x = (u, t) in scaled coordinates: nₓ = u/‖u‖, dₓ = scale · t/‖u‖.
fn facet(x: &Ray, scale: f64) -> Result<Facet, QualityError> {
    let u = Wrench::from_fn(|k, _| x[k]);
    let norm = u.norm();
    if norm <= ZERO_TOL {
        return Err(hull_error("an extreme ray has no wrench part"));
    }
    Ok(Facet {
        normal: u / norm,
        offset: scale * x[6] / norm,
    })
}

/// Seven linearly independent rows by Gram–Schmidt with pivoting (the largest residual
/// first), so the start simplex is well conditioned; `None` when fewer than seven exist.
fn independent_rows(rows: &[Ray]) -> Option<[usize; DIM]> {
    let mut residual = rows.to_vec();
    let mut picked = [0; DIM];
    for slot in &mut picked {
        let (best, norm) = residual
            .iter()
            .map(Ray::norm)
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(&b.1))?;
        if norm <= INDEPENDENCE_TOL {
            return None;
        }
        *slot = best;
        let q = residual[best] / norm;
        residual.iter_mut().for_each(|r| *r -= q * q.dot(r));
    }
    Some(picked)
}

/// The extreme rays of the cone so far, each of unit norm, with the set of tight
/// constraints of each as a bit set (`words` u64 per ray, bit i for constraint i).
struct Cone {
    words: usize,
    rays: Vec<Ray>,
    incidence: Vec<u64>,
}

impl Cone {
    /// The simplicial cone {x : aᵢ·x ≤ 0, i ∈ `start`}: with A the 7 × 7 matrix of those
    /// rows, its extreme rays are the columns of −A⁻¹, ray j tight on every row but j.
    fn simplicial(rows: &[Ray], start: &[usize; DIM]) -> Option<Self> {
        let a = SMatrix::<f64, DIM, DIM>::from_fn(|r, c| rows[start[r]][c]);
        let inverse = a.try_inverse()?;
        let words = rows.len().div_ceil(64);
        let mut cone = Self {
            words,
            rays: Vec::with_capacity(DIM),
            incidence: Vec::with_capacity(DIM * words),
        };
        for j in 0..DIM {
            let ray = -inverse.column(j);
            let mut bits = vec![0u64; words];
            start
                .iter()
                .filter(|&&i| i != start[j])
                .for_each(|&i| set_bit(&mut bits, i));
            cone.push(ray.normalize(), &bits);
        }
        Some(cone)
    }

    fn push(&mut self, ray: Ray, bits: &[u64]) {
        self.rays.push(ray);
        self.incidence.extend_from_slice(bits);
    }

    fn bits(&self, k: usize) -> &[u64] {
        &self.incidence[k * self.words..(k + 1) * self.words]
    }

    /// Intersects the cone with {x : a·x ≤ 0}, constraint `index`: rays with a·x > 0 are
    /// dropped, rays with a·x = 0 (within [`ZERO_TOL`]) become tight on it, and every
    /// adjacent pair (p, q) with a·p > 0 > a·q adds the crossing of its 2-face. Returns
    /// `false`, leaving the cone unusable, when it would have more than [`MAX_HULL_RAYS`].
    fn add(&mut self, index: usize, a: &Ray) -> bool {
        let values: Vec<f64> = self.rays.iter().map(|x| a.dot(x)).collect();
        let mut next = Self {
            words: self.words,
            rays: Vec::with_capacity(self.rays.len()),
            incidence: Vec::with_capacity(self.incidence.len()),
        };
        if !self.push_crossings(index, &values, &mut next) {
            return false;
        }
        let mut bits = vec![0u64; self.words];
        for (k, &value) in values.iter().enumerate() {
            if value <= ZERO_TOL {
                bits.copy_from_slice(self.bits(k));
                if value >= -ZERO_TOL {
                    set_bit(&mut bits, index);
                }
                next.push(self.rays[k], &bits);
            }
        }
        *self = next;
        self.rays.len() <= MAX_HULL_RAYS
    }

    /// Pushes onto `next` the ray x = (a·p) q − (a·q) p, where a·x = 0, for every adjacent
    /// pair with a·p > [`ZERO_TOL`] and a·q < −[`ZERO_TOL`] (`values` holds a·x per ray); it
    /// is tight on the constraints p and q share and on `index`. Returns `false` as soon as
    /// the new rays and the kept ones would exceed [`MAX_HULL_RAYS`].
    fn push_crossings(&self, index: usize, values: &[f64], next: &mut Self) -> bool {
        let plus: Vec<usize> = (0..values.len())
            .filter(|&k| values[k] > ZERO_TOL)
            .collect();
        if plus.is_empty() {
            return true;
        }
        let kept = values.len() - plus.len();
        let tight = TightRays::new(self);
        let mut minus = vec![0u64; tight.words];
        (0..values.len())
            .filter(|&k| values[k] < -ZERO_TOL)
            .for_each(|k| set_bit(&mut minus, k));
        let (mut candidates, mut scratch) = (vec![0u64; tight.words], vec![0u64; tight.words]);
        let (mut rows, mut bits) = (Vec::with_capacity(DIM), vec![0u64; self.words]);
        for &p in &plus {
            rows.clear();
            rows.extend(ones(self.bits(p)));
            tight.sharing(&rows, &minus, &mut candidates);
            for q in ones(&candidates) {
                if self.adjacent(p, q, &tight, &mut bits, &mut scratch) {
                    let ray = values[p] * self.rays[q] - values[q] * self.rays[p];
                    set_bit(&mut bits, index);
                    next.push(ray.normalize(), &bits);
                    if kept + next.rays.len() > MAX_HULL_RAYS {
                        return false;
                    }
                }
            }
        }
        true
    }

    /// Whether rays p and q, which share at least DIM − 2 tight constraints, span a 2-face:
    /// no other ray is tight on all the constraints they share (the combinatorial adjacency
    /// test). Leaves the shared constraints in `common`; `rays` is work space.
    fn adjacent(
        &self,
        p: usize,
        q: usize,
        tight: &TightRays,
        common: &mut [u64],
        rays: &mut [u64],
    ) -> bool {
        common
            .iter_mut()
            .zip(self.bits(p).iter().zip(self.bits(q)))
            .for_each(|(c, (x, y))| *c = x & y);
        rays.fill(u64::MAX);
        for i in ones(common) {
            rays.iter_mut().zip(tight.of(i)).for_each(|(r, t)| *r &= t);
        }
        clear_bit(rays, p);
        clear_bit(rays, q);
        rays.iter().all(|&r| r == 0)
    }
}

/// For each constraint i, the bit set of the rays tight on it (the transpose of the
/// incidence), so "which rays are tight on all of S" is an AND of |S| rows.
struct TightRays {
    words: usize,
    sets: Vec<u64>,
}

impl TightRays {
    fn new(cone: &Cone) -> Self {
        let words = cone.rays.len().div_ceil(64);
        let constraints = cone.words * 64;
        let mut sets = vec![0u64; constraints * words];
        for k in 0..cone.rays.len() {
            for i in ones(cone.bits(k)) {
                set_bit(&mut sets[i * words..(i + 1) * words], k);
            }
        }
        Self { words, sets }
    }

    fn of(&self, i: usize) -> &[u64] {
        &self.sets[i * self.words..(i + 1) * self.words]
    }

    /// Writes to `out` the rays of `among` that are tight on at least DIM − 2 of the
    /// constraints `rows`: per ray, a bit-sliced counter over those rows of the table (bits
    /// c₀, c₁, c₂ and a sticky c₃ for counts ≥ 8), tested for a count ≥ 5.
    fn sharing(&self, rows: &[usize], among: &[u64], out: &mut [u64]) {
        const _: () = assert!(DIM - 2 == 5, "the counter below tests for a count of 5");
        for (w, (o, &m)) in out.iter_mut().zip(among).enumerate() {
            let (mut c0, mut c1, mut c2, mut c3) = (0u64, 0u64, 0u64, 0u64);
            for &i in rows {
                let x = self.sets[i * self.words + w];
                let k0 = c0 & x;
                c0 ^= x;
                let k1 = c1 & k0;
                c1 ^= k0;
                c3 |= c2 & k1;
                c2 ^= k1;
            }
            *o = (c3 | (c2 & (c1 | c0))) & m;
        }
    }
}

/// The indices of the set bits, in increasing order.
fn ones(bits: &[u64]) -> impl Iterator<Item = usize> + '_ {
    bits.iter().enumerate().flat_map(|(w, &word)| {
        let mut rest = word;
        std::iter::from_fn(move || {
            (rest != 0).then(|| {
                let bit = rest.trailing_zeros() as usize;
                rest &= rest - 1;
                w * 64 + bit
            })
        })
    })
}

fn clear_bit(bits: &mut [u64], i: usize) {
    bits[i / 64] &= !(1 << (i % 64));
}

fn set_bit(bits: &mut [u64], i: usize) {
    bits[i / 64] |= 1 << (i % 64);
}

#[cfg(test)]
mod tests {
    use nalgebra::Matrix6xX;

    use super::super::support::support;
    use super::*;

    fn from_columns(cols: &[Wrench]) -> GraspMatrix {
        GraspMatrix::from_wrenches(Matrix6xX::from_columns(cols)).unwrap()
    }

    /// Each facet supports the hull (h(nₓ) = dₓ) and holds at least six wrenches.
    fn assert_facets_support(g: &GraspMatrix, facets: &[Facet]) {
        for f in facets {
            assert!((support(g, &f.normal) - f.offset).abs() < 1e-12, "{f:?}");
            let on_facet = g
                .columns()
                .column_iter()
                .filter(|c| (f.normal.dot(c) - f.offset).abs() < 1e-12)
                .count();
            assert!(on_facet >= 6, "{f:?} holds {on_facet} wrenches");
        }
    }

    #[test]
    fn hypercube_has_twelve_facets_at_distance_one() {
        // conv{(±1, …, ±1)}: facets ±eᵢ·w = 1, each holding 32 vertices (very degenerate).
        let cols: Vec<Wrench> = (0..64u32)
            .map(|bits| Wrench::from_fn(|i, _| if bits >> i & 1 == 1 { 1.0 } else { -1.0 }))
            .collect();
        let g = from_columns(&cols);
        let facets = facets(&g).unwrap();
        assert_eq!(facets.len(), 12);
        assert!(facets.iter().all(|f| (f.offset - 1.0).abs() < 1e-12));
        assert_facets_support(&g, &facets);
    }

    #[test]
    fn cross_polytope_has_sixty_four_facets() {
        let cols: Vec<Wrench> = (0..12)
            .map(|j| if j % 2 == 0 { 3.0 } else { -3.0 } * Wrench::ith(j / 2, 1.0))
            .collect();
        let g = from_columns(&cols);
        let facets = facets(&g).unwrap();
        assert_eq!(facets.len(), 64);
        assert!(
            facets
                .iter()
                .all(|f| (f.offset - 3.0 / 6f64.sqrt()).abs() < 1e-12)
        );
        assert_facets_support(&g, &facets);
    }

    #[test]
    fn simplex_with_the_origin_outside() {
        // Vertices eᵢ and 2·1: seven facets; the one opposite 2·1 is Σwᵢ = 1, n = −1/√6
        // outward, at signed distance −1/√6 (the origin is beyond it).
        let mut cols: Vec<Wrench> = (0..6).map(|i| Wrench::ith(i, 1.0)).collect();
        cols.push(Wrench::repeat(2.0));
        let g = from_columns(&cols);
        let facets = facets(&g).unwrap();
        assert_eq!(facets.len(), 7);
        let nearest = facets
            .iter()
            .map(|f| f.offset)
            .fold(f64::INFINITY, f64::min);
        assert!((nearest + 1.0 / 6f64.sqrt()).abs() < 1e-12, "{nearest}");
        assert_facets_support(&g, &facets);
    }

    #[test]
    fn flat_sets_are_refused() {
        let cols: Vec<Wrench> = (0..8).map(|i| Wrench::ith(i % 5, 1.0)).collect();
        assert!(matches!(
            facets(&from_columns(&cols)),
            Err(QualityError::Hull { .. })
        ));
        let zero = from_columns(&[Wrench::zeros()]);
        assert!(matches!(facets(&zero), Err(QualityError::Hull { .. })));
    }
}
