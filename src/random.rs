//! Deterministic randomness: the project's rule.
//!
//! Every random draw that a result depends on comes from [`seeded_rng`]:
//! ChaCha8 keyed by the user's seed (expanded to 256 bits by
//! [`SeedableRng::seed_from_u64`]), on the stream named by a list of keys:
//! first a constant naming what draws ([`TRIALS`], …; a new purpose takes a
//! new constant), then the indices within it (trial i, sample j, …). ChaCha's
//! streams under one key are independent by construction, so draw k of trial i
//! depends only on (seed, keys, k): never on the thread, the order of the
//! trials, or how many other trials there are, and nearby seeds or indices
//! give unrelated draws (no arithmetic on the seed, such as seed ⊕ i·φ, that
//! could line streams up).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Stream key of the randomised grasp trials (`bench grasp`): b"trials" as a
/// little-endian number.
pub const TRIALS: u64 = u64::from_le_bytes(*b"trials\0\0");

/// The generator for `seed` on the stream named by `keys`: ChaCha8 with the
/// key expanded from `seed` and the 64-bit stream
/// s = m(… m(m(0 ⊕ k₁) ⊕ k₂) … ⊕ kₙ), m the SplitMix64 finaliser
/// ([`splitmix64`], a bijection, so one key maps to distinct streams for
/// distinct values). With no keys it is `ChaCha8Rng::seed_from_u64(seed)`.
pub fn seeded_rng(seed: u64, keys: &[u64]) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(keys.iter().fold(0, |s, &k| splitmix64(s ^ k)));
    rng
}

/// SplitMix64's output function of `x` (Steele, Lea and Flood 2014; the
/// finaliser of Java's `SplittableRandom`): z = x + 0x9E3779B97F4A7C15, then
/// z ← (z ⊕ z≫30)·0xBF58476D1CE4E5B9, z ← (z ⊕ z≫27)·0x94D049BB133111EB,
/// z ⊕ z≫31 (wrapping). A bijection on u64 that flips about half the output
/// bits for any one flipped input bit.
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    fn first(mut rng: ChaCha8Rng) -> [u64; 4] {
        std::array::from_fn(|_| rng.random())
    }

    #[test]
    fn the_same_seed_and_keys_give_the_same_draws() {
        assert_eq!(
            first(seeded_rng(3, &[TRIALS, 7])),
            first(seeded_rng(3, &[TRIALS, 7]))
        );
        assert_eq!(
            first(seeded_rng(3, &[])),
            first(ChaCha8Rng::seed_from_u64(3))
        );
    }

    #[test]
    fn other_seeds_keys_orders_or_lengths_give_other_draws() {
        let base = first(seeded_rng(3, &[TRIALS, 7]));
        for other in [
            seeded_rng(4, &[TRIALS, 7]),
            seeded_rng(3, &[TRIALS, 8]),
            seeded_rng(3, &[7, TRIALS]),
            seeded_rng(3, &[TRIALS, 7, 0]),
            seeded_rng(3, &[TRIALS]),
        ] {
            assert_ne!(first(other), base);
        }
    }

    #[test]
    fn splitmix64_known_values() {
        // The first outputs of SplitMix64 seeded with 0 (state 0, then + γ each
        // call): the reference implementation's.
        assert_eq!(splitmix64(0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(splitmix64(0x9E37_79B9_7F4A_7C15), 0x6E78_9E6A_A1B9_65F4);
    }
}
