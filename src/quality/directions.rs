//! Deterministic sets of unit directions in wrench space.

use super::error::QualityError;
use super::grasp_matrix::Wrench;

/// Default number K of Q− directions.
pub const DEFAULT_DIRECTIONS: usize = 20;

/// Smallest K: the 12 directions ±eᵢ, i = 0..5, which alone positively span ℝ⁶.
pub const MIN_DIRECTIONS: usize = 12;

/// Largest K accepted by [`DirectionSet::new`] (each direction costs one LP).
pub const MAX_DIRECTIONS: usize = 10_000;

/// The first primes, the bases of the 6-D Halton sequence.
const HALTON_BASES: [u64; 6] = [2, 3, 5, 7, 11, 13];

/// The K unit wrench directions d₀..d_{K−1} over which Q− is taken.
///
/// d₀..d₁₁ are +e₀, −e₀, +e₁, −e₁, …, −e₅, so the set positively spans ℝ⁶ (every wrench is
/// a non-negative combination of them); the remaining K − 12 follow
/// [`sphere_directions`], in antipodal pairs. The set is the same on every run.
#[derive(Debug, Clone, PartialEq)]
pub struct DirectionSet {
    directions: Vec<Wrench>,
}

impl DirectionSet {
    /// The set of `k` directions described on [`DirectionSet`].
    ///
    /// # Errors
    /// [`QualityError::TooFewDirections`] when k < [`MIN_DIRECTIONS`],
    /// [`QualityError::TooManyDirections`] when k > [`MAX_DIRECTIONS`].
    pub fn new(k: usize) -> Result<Self, QualityError> {
        if k < MIN_DIRECTIONS {
            return Err(QualityError::TooFewDirections {
                k,
                min: MIN_DIRECTIONS,
            });
        }
        if k > MAX_DIRECTIONS {
            return Err(QualityError::TooManyDirections {
                k,
                max: MAX_DIRECTIONS,
            });
        }
        Ok(Self::build(k))
    }

    /// The 12 axes ±eᵢ followed by k − 12 sphere directions; needs k ≥ 12.
    fn build(k: usize) -> Self {
        let axes = (0..MIN_DIRECTIONS).map(|j| {
            let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
            sign * Wrench::ith(j / 2, 1.0)
        });
        let directions = axes.chain(sphere_directions(k - MIN_DIRECTIONS)).collect();
        Self { directions }
    }

    /// The directions, each of unit Euclidean norm.
    pub fn as_slice(&self) -> &[Wrench] {
        &self.directions
    }

    /// K, the number of directions.
    pub fn len(&self) -> usize {
        self.directions.len()
    }

    /// Always false: a set holds at least [`MIN_DIRECTIONS`].
    pub fn is_empty(&self) -> bool {
        self.directions.is_empty()
    }
}

impl Default for DirectionSet {
    /// K = [`DEFAULT_DIRECTIONS`].
    fn default() -> Self {
        Self::build(DEFAULT_DIRECTIONS)
    }
}

/// `count` unit directions spread over the sphere S⁵ ⊂ ℝ⁶, in antipodal pairs
/// u₁, −u₁, u₂, −u₂, … (the last one unpaired when `count` is odd).
///
/// uⱼ = hⱼ/‖hⱼ‖ with hⱼ = (2φ₂(j) − 1, 2φ₃(j) − 1, …, 2φ₁₃(j) − 1), where φ_b(j) is the
/// base-b radical inverse of j = 1, 2, … (the Halton sequence, mapped to the cube \[−1, 1\]⁶).
/// hⱼ ≠ 0 because φ₃(j) ≠ ½. Deterministic, and a prefix of a longer list.
pub fn sphere_directions(count: usize) -> impl Iterator<Item = Wrench> {
    (0..count).map(|i| {
        let j = (i / 2 + 1) as u64;
        let h = Wrench::from_fn(|row, _| 2.0 * radical_inverse(j, HALTON_BASES[row]) - 1.0);
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        sign * h.normalize()
    })
}

/// φ_b(j): the digits of j in base b mirrored about the radix point, in \[0, 1).
fn radical_inverse(mut j: u64, base: u64) -> f64 {
    let inv = 1.0 / base as f64;
    let (mut value, mut weight) = (0.0, inv);
    while j > 0 {
        value += weight * (j % base) as f64;
        j /= base;
        weight *= inv;
    }
    value
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radical_inverse_mirrors_digits() {
        // 6 = 110₂ → 0.011₂ = 3/8; 5 = 12₃ → 0.21₃ = 2/3 + 1/9 = 7/9.
        assert_eq!(radical_inverse(6, 2), 0.375);
        assert!((radical_inverse(5, 3) - 7.0 / 9.0).abs() < 1e-15);
    }

    #[test]
    fn default_set_is_axes_then_unit_antipodal_pairs() {
        let set = DirectionSet::default();
        assert_eq!(set, DirectionSet::new(DEFAULT_DIRECTIONS).unwrap());
        let d = set.as_slice();
        assert_eq!(d.len(), 20);
        for i in 0..6 {
            assert_eq!(d[2 * i], Wrench::ith(i, 1.0));
            assert_eq!(d[2 * i + 1], Wrench::ith(i, -1.0));
        }
        for pair in d[12..].chunks(2) {
            assert!((pair[0].norm() - 1.0).abs() < 1e-15);
            assert_eq!(pair[0], -pair[1]);
        }
        // Distinct directions, and a prefix property: K = 14 is the first 14 of K = 20.
        assert_ne!(d[12], d[14]);
        assert_eq!(DirectionSet::new(14).unwrap().as_slice(), &d[..14]);
    }

    #[test]
    fn too_few_directions_are_rejected() {
        assert_eq!(
            DirectionSet::new(11),
            Err(QualityError::TooFewDirections { k: 11, min: 12 })
        );
        assert_eq!(
            DirectionSet::new(10_001),
            Err(QualityError::TooManyDirections {
                k: 10_001,
                max: 10_000
            })
        );
    }
}
