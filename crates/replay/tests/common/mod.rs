//! Shared pieces of the synthetic-flight tests: a deterministic generator, the anchors, the
//! bounds and the tracker parameters.

use setloc_interval::Interval;
use setloc_track::{SpeedBound, TrackerOptions};

/// A small deterministic generator (xorshift), uniform in [0, 1).
pub struct Rng(pub u64);
impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

pub const ANCHORS: [[f64; 3]; 4] = [
    [3.0, 3.0, 1.8],
    [3.0, -3.0, 1.6],
    [-3.0, -3.0, 1.9],
    [-3.0, 3.0, 1.7],
];
pub const V: f64 = 1.0;
pub const ERR: (f64, f64) = (-0.1, 0.3);

pub fn params() -> TrackerOptions {
    TrackerOptions {
        speed: SpeedBound {
            horizontal: V,
            vertical: V,
        },
        window: 8,
        max_age: 4.0,
        prior: [
            Interval::new(-3.0, 3.0),
            Interval::new(-3.0, 3.0),
            Interval::new(0.0, 2.0),
        ],
    }
}

pub fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}
