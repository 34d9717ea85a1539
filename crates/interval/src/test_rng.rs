//! Reproducible random bits for the unit tests: xorshift64 (Marsaglia), no dependency.

/// The 64-bit xorshift sequence from `seed` (nonzero).
pub(crate) fn xorshift(mut seed: u64) -> impl FnMut() -> u64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    }
}
