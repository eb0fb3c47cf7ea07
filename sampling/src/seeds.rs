//! Per-run random streams.
//!
//! Run `k` of a scenario with seed `s` draws from ChaCha20 keyed by `s`
//! (its little-endian bytes, the rest of the 32-byte key zero) on stream `k`.
//! ChaCha's output is fixed by its specification, so the streams do not
//! change between crate versions or machines, and run `k` can be generated
//! alone. The run's `seed` (in runs.arrow) is the first 64-bit word of its
//! stream; its draws follow it. A design-level stream (the Latin hypercube's
//! permutations) uses stream `u64::MAX`, which no run can have.

use rand_chacha::ChaCha20Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

/// The stream reserved for design-level draws.
pub const DESIGN_STREAM: u64 = u64::MAX;

/// The generator of stream `stream` for the scenario seed `seed`, at its start.
pub fn stream(seed: u64, stream: u64) -> ChaCha20Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    let mut rng = ChaCha20Rng::from_seed(key);
    rng.set_stream(stream);
    rng
}

/// Run `run`'s generator, positioned after its seed word, and the seed word.
pub fn run_stream(seed: u64, run: u64) -> (u64, ChaCha20Rng) {
    let mut rng = stream(seed, run);
    let word = rng.next_u64();
    (word, rng)
}

/// A uniform number in [0, 1) with 53 random bits.
pub fn uniform01(rng: &mut ChaCha20Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_fixed_distinct_and_independent_of_order() {
        let (a0, _) = run_stream(2018, 0);
        let (a1, _) = run_stream(2018, 1);
        let (b0, _) = run_stream(2019, 0);
        assert_ne!(a0, a1);
        assert_ne!(a0, b0);
        assert_eq!(run_stream(2018, 1).0, a1, "a run is the same whenever it is made");
        // Pinned: ChaCha20 with this key and stream gives these words on every
        // platform and version; a change here changes every published run.
        assert_eq!(a0, PINNED_RUN0_SEED2018);
    }

    const PINNED_RUN0_SEED2018: u64 = 17_387_950_903_827_205_288;
}
