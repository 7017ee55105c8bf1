//! Portable sampling from a ChaCha stream.
//!
//! Generation draws raw `u64`s from [`ChaCha8Rng`] (whose output stream
//! `rand_chacha` keeps stable) and maps them with the two fixed formulas below,
//! rather than through `rand`'s distributions, whose algorithms may change between
//! versions. So a seed gives the same scenario on every machine and every version
//! of this crate; the golden test pins it.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};

/// The generator of scenario `seed`.
pub(crate) fn seeded(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// Uniform in `[0, 1)`: the top 53 bits of one `u64`, times `2^-53`.
pub(crate) fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Uniform integer in `0..n` (`n >= 1`) by rejection, without modulo bias.
pub(crate) fn below(rng: &mut ChaCha8Rng, n: u64) -> u64 {
    debug_assert!(n >= 1);
    // Largest multiple of n that fits; values at or above it are redrawn.
    let zone = u64::MAX - (u64::MAX - n + 1) % n;
    loop {
        let v = rng.next_u64();
        if v <= zone {
            return v % n;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_is_in_range_and_below_covers_all_values() {
        let mut rng = seeded(3);
        let mut seen = [0u32; 7];
        for _ in 0..7_000 {
            let u = unit(&mut rng);
            assert!((0.0..1.0).contains(&u));
            seen[below(&mut rng, 7) as usize] += 1;
        }
        // Each of 7 values ~1000 times; a biased or broken sampler misses this.
        assert!(seen.iter().all(|&c| (850..1150).contains(&c)), "{seen:?}");
        assert_eq!(below(&mut rng, 1), 0);
    }
}
