//! Trial seeds: each trial's seed is a hash of (base seed, algorithm, scenario, trial index),
//! so adding, removing or reordering algorithms and scenarios changes no other trial's seed.
//!
//! The seed is the first 8 bytes, read little-endian, of the SHA-256 of the UTF-8 string
//! `"bha-trial-seed/v1\n{base_seed}\n{algorithm}\n{scenario}\n{trial}"` (decimal numbers,
//! names as in the spec), with the top bit cleared (a run's `config.toml` holds the seed as a
//! TOML integer, which is signed 64-bit). In Python:
//!
//! ```text
//! int.from_bytes(hashlib.sha256(f"bha-trial-seed/v1\n{b}\n{a}\n{s}\n{t}".encode()).digest()[:8], "little") & (2**63 - 1)
//! ```

use bha_eval::sha256_hex;

/// The seed of trial `trial` (from 0) of `algorithm` on `scenario`.
pub fn trial_seed(base_seed: u64, algorithm: &str, scenario: &str, trial: u32) -> u64 {
    let text = format!("bha-trial-seed/v1\n{base_seed}\n{algorithm}\n{scenario}\n{trial}");
    let hex = sha256_hex(text.as_bytes());
    let mut bytes = [0u8; 8];
    for (i, b) in bytes.iter_mut().enumerate() {
        *b = u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).expect("sha256_hex is hex");
    }
    u64::from_le_bytes(bytes) & (u64::MAX >> 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_follow_the_documented_hash() {
        // Python: int.from_bytes(hashlib.sha256(b"bha-trial-seed/v1\n0\nneat\nbha2\n3").digest()[:8], "little") & (2**63 - 1)
        assert_eq!(trial_seed(0, "neat", "bha2", 3), PYTHON_NEAT_BHA2_3);
    }

    #[test]
    fn every_part_of_the_key_changes_the_seed() {
        let s = trial_seed(0, "neat", "bha2", 3);
        assert_ne!(s, trial_seed(1, "neat", "bha2", 3));
        assert_ne!(s, trial_seed(0, "ga", "bha2", 3));
        assert_ne!(s, trial_seed(0, "neat", "bha1", 3));
        assert_ne!(s, trial_seed(0, "neat", "bha2", 4));
    }

    /// Computed with Python's hashlib (see the module docs), not with this code.
    const PYTHON_NEAT_BHA2_3: u64 = 4_635_987_456_159_333_284;
}
