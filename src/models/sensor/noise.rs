//! The encoder's noise: a standard normal deviate per sample index k, from a counter-based
//! generator keyed on the seed, so that sample k's noise depends on (seed, k) alone: not on the
//! master's step, not on rollbacks, not on the platform.
//!
//! The uniforms are the ChaCha20 keystream (`rand_chacha`'s `ChaCha20Rng`, the original
//! construction with a 64-bit block counter and a 64-bit stream) under the 256-bit key whose first
//! four bytes are the seed in little-endian order and whose other bytes are 0, stream 0: sample k
//! takes the keystream's 64-bit little-endian words 2k and 2k + 1 (bytes 16k..16k + 16, word
//! position 4k in 32-bit words), w1 and w2. Each gives a uniform in (0, 1),
//! u = ((w >> 11) + 1/2) 2^-53, never 0 or 1; Box-Muller gives the deviate
//! sqrt(-2 ln u1) cos(2 pi u2). `ln` and `cos` are the `libm` crate's (a port of musl's, pure
//! Rust), not the platform's libm, whose last bits differ between glibc and mingw.

use rand_chacha::ChaCha20Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};

/// 2^-53: the spacing of the uniforms.
const UNIT: f64 = 1.0 / 9_007_199_254_740_992.0;

/// A 64-bit word to a uniform in (0, 1): the top 53 bits, centred in their cell.
fn uniform(word: u64) -> f64 {
    ((word >> 11) as f64 + 0.5) * UNIT
}

/// The two uniforms of sample `index` under `seed`.
pub fn uniforms(seed: u32, index: i64) -> (f64, f64) {
    let mut key = [0u8; 32];
    key[..4].copy_from_slice(&seed.to_le_bytes());
    let mut rng = ChaCha20Rng::from_seed(key);
    // Negative indices (a negative start time) wrap to the top of the 64-bit range.
    rng.set_word_pos(4 * u128::from(index as u64));
    let (w1, w2) = (rng.next_u64(), rng.next_u64());
    (uniform(w1), uniform(w2))
}

/// The standard normal deviate of sample `index` under `seed` (Box-Muller).
pub fn gaussian(seed: u32, index: i64) -> f64 {
    let (u1, u2) = uniforms(seed, index);
    libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(std::f64::consts::TAU * u2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The keystream of ChaCha20 under the all-zero key, block 0 (RFC 7539 section 2.3.2's
    /// construction; the vector of draft-agl-tls-chacha20poly1305, test vector 1), read through
    /// the uniforms of sample 0 of seed 0.
    #[test]
    fn seed_0_reads_the_published_chacha20_keystream() {
        let keystream: [u8; 16] = [
            0x76, 0xb8, 0xe0, 0xad, 0xa0, 0xf1, 0x3d, 0x90, 0x40, 0x5d, 0x6a, 0xe5, 0x53, 0x86,
            0xbd, 0x28,
        ];
        let w1 = u64::from_le_bytes(keystream[..8].try_into().unwrap());
        let w2 = u64::from_le_bytes(keystream[8..].try_into().unwrap());
        assert_eq!(uniforms(0, 0), (uniform(w1), uniform(w2)));
    }

    #[test]
    fn uniforms_stay_inside_the_open_interval() {
        assert_eq!(uniform(0), 0.5 * UNIT);
        assert_eq!(uniform(u64::MAX), 1.0 - 0.5 * UNIT);
        assert!(gaussian(1, 0).is_finite());
    }

    #[test]
    fn the_deviate_depends_on_seed_and_index_only() {
        let a: Vec<f64> = (0..64).map(|k| gaussian(1, k)).collect();
        let b: Vec<f64> = (0..64).rev().map(|k| gaussian(1, k)).rev().collect();
        assert_eq!(a, b, "the order of evaluation changes nothing");
        let other: Vec<f64> = (0..64).map(|k| gaussian(2, k)).collect();
        assert!(a.iter().zip(&other).all(|(x, y)| x != y));
        assert_ne!(gaussian(1, -1), gaussian(1, 1));
    }

    /// 20000 deviates: mean within 4 sigma / sqrt(n) of 0, variance within 4 standard errors
    /// (sqrt(2 / n)) of 1.
    #[test]
    fn deviates_have_unit_normal_moments() {
        let n = 20_000;
        let z: Vec<f64> = (0..n).map(|k| gaussian(7, k)).collect();
        let nf = n as f64;
        let mean = z.iter().sum::<f64>() / nf;
        let var = z.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (nf - 1.0);
        assert!(mean.abs() < 4.0 / nf.sqrt(), "mean {mean}");
        assert!(
            (var - 1.0).abs() < 4.0 * (2.0 / nf).sqrt(),
            "variance {var}"
        );
    }
}
