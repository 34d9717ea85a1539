//! # setloc-testkit — what the tests of the setloc crates share (a dev-dependency only)
//!
//! * [`XorShift64`] (and the closures [`xorshift`], [`uniform`]): the one seeded generator of
//!   the unit tests, property helpers and benchmarks that draw their own numbers — the same
//!   seed gives the same sequence everywhere. (Property tests use proptest; the simulator and
//!   the fault-injecting bus use ChaCha8 from `rand_chacha`, whose streams are part of their
//!   reproducible outputs.)
//! * [`avx512_or_skip`]: a test that needs the AVX-512 back-end says `SKIPPED` where the CPU
//!   has none, and fails instead when [`EXPECT_AVX512`] says the run must exercise it.
//! * [`seeded_runner`]: a proptest runner with a fixed seed and a case count from the
//!   environment, for the property tests that report what they drew.

use std::io::Write;

/// Marsaglia's xorshift64 (shifts 13, 7, 17): tiny, fast and seeded; not for statistics.
#[derive(Clone, Debug)]
pub struct XorShift64(u64);

impl XorShift64 {
    /// The sequence from `seed` (nonzero: zero is a fixed point).
    pub fn new(seed: u64) -> Self {
        assert_ne!(seed, 0, "xorshift64 needs a nonzero seed");
        XorShift64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let mut s = self.0;
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        self.0 = s;
        s
    }

    /// A double in `[0, 1)` from the top 53 bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A double in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + self.unit() * (hi - lo)
    }
}

/// The raw 64-bit sequence from `seed` as a closure.
pub fn xorshift(seed: u64) -> impl FnMut() -> u64 {
    let mut g = XorShift64::new(seed);
    move || g.next_u64()
}

/// Doubles in `[lo, hi)` from `seed` as a closure.
pub fn uniform(seed: u64, lo: f64, hi: f64) -> impl FnMut() -> f64 {
    let mut g = XorShift64::new(seed);
    move || g.uniform(lo, hi)
}

/// The environment variable that makes the AVX-512 tests fail, instead of skip, on a CPU
/// without AVX-512F (set it to `1` where the hardware back-end must be tested).
pub const EXPECT_AVX512: &str = "SETLOC_EXPECT_AVX512";

/// `backend` (the detected AVX-512 back-end) if there is one. If not, prints
/// `SKIPPED: {test} (no AVX-512F on this CPU)` and returns `None` — or panics if
/// [`EXPECT_AVX512`] is set (to anything but empty or `0`).
///
/// The line goes straight to the process's stderr, past the test harness's capture (which
/// only takes `print!`/`eprint!`), so a plain `cargo test` shows it.
#[track_caller]
pub fn avx512_or_skip<T>(test: &str, backend: Option<T>) -> Option<T> {
    if backend.is_some() {
        return backend;
    }
    let expected = std::env::var_os(EXPECT_AVX512).is_some_and(|v| !v.is_empty() && v != "0");
    assert!(
        !expected,
        "{test}: {EXPECT_AVX512} is set but this CPU has no AVX-512F"
    );
    // One write of the whole line, so that parallel tests do not interleave inside it.
    let line = format!(
        "SKIPPED: {test} (no AVX-512F on this CPU; {EXPECT_AVX512}=1 makes this a failure)\n"
    );
    let _ = std::io::stderr().lock().write_all(line.as_bytes());
    None
}

/// A proptest runner over a fixed seed, so that CI runs the same cases every time:
/// `SETLOC_WIDE_SEED` picks another seed (default 1), `SETLOC_WIDE_CASES` another number of
/// cases (default `default_cases`). No failure persistence: a failure prints its case.
pub fn seeded_runner(default_cases: u32) -> proptest::test_runner::TestRunner {
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let env = |name: &str| std::env::var(name).ok().and_then(|s| s.parse::<u64>().ok());
    let cases = env("SETLOC_WIDE_CASES").map_or(default_cases, |c| c as u32);
    let mut seed = [0u8; 32];
    seed[..8].copy_from_slice(&env("SETLOC_WIDE_SEED").unwrap_or(1).to_le_bytes());
    TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &seed),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first values of the seeds the tests use are those of the copies this replaced
    /// (computed by hand from the three shifts).
    #[test]
    fn the_sequence_is_xorshift64() {
        let mut g = XorShift64::new(1);
        assert_eq!(g.next_u64(), 1082269761);
        assert_eq!(g.next_u64(), 1152992998833853505);
        let mut a = xorshift(0x9E37_79B9_7F4A_7C15);
        let mut b = XorShift64::new(0x9E37_79B9_7F4A_7C15);
        for _ in 0..100 {
            assert_eq!(a(), b.next_u64());
        }
        let mut u = uniform(42, -1.0, 1.0);
        for _ in 0..1000 {
            let x = u();
            assert!((-1.0..1.0).contains(&x));
        }
    }

    #[test]
    fn a_present_backend_is_passed_through() {
        assert_eq!(avx512_or_skip("t", Some(3)), Some(3));
    }
}
