//! What a correction assumed, and how often the assumption failed.

/// One correction: the relaxed intersection's size, the `q` it used, and whether the
/// assumption "at most the requested `q` parts wrong" failed there (no point satisfied all
/// but `q`, so `q` was raised or the correction skipped).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Correction {
    /// Parts of the relaxed intersection.
    pub parts: usize,
    /// The `q` used.
    pub q: usize,
    /// The requested `q` left no point: the assumption failed at this correction.
    pub failed: bool,
}

/// Counts over the corrections of one track.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CorrectionStats {
    /// Corrections made.
    pub corrections: usize,
    /// Of these, where the assumption failed ([`Correction::failed`]).
    pub failed: usize,
    /// The largest `q` used.
    pub q_max: usize,
    /// Sum of the `q` used (for the mean).
    pub q_sum: usize,
}

impl CorrectionStats {
    /// Counts one correction.
    pub fn record(&mut self, c: &Correction) {
        self.corrections += 1;
        self.failed += usize::from(c.failed);
        self.q_max = self.q_max.max(c.q);
        self.q_sum += c.q;
    }

    /// The mean `q` (0 without corrections).
    pub fn q_mean(&self) -> f64 {
        self.q_sum as f64 / self.corrections.max(1) as f64
    }
}
