//! A measurement's error bound.

use setloc_interval::Interval;

/// An error interval `[lo, hi]` (measured − true) with the Gaussian statistics of the
/// calibration errors it was chosen from (a filter beside the tracker uses those).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorBound {
    /// Lower end of the error: `true = measured − error`, error ∈ [lo, hi].
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// Mean of the calibration errors.
    pub mean: f64,
    /// Standard deviation of the calibration errors.
    pub std: f64,
    /// How many calibration errors the bound was chosen from.
    pub samples: usize,
}

impl ErrorBound {
    /// The true value's interval for a `measured` value: `measured − [lo, hi]`, rounded
    /// outward.
    pub fn truth_of(&self, measured: f64) -> Interval {
        Interval::point(measured) - Interval::new(self.lo, self.hi)
    }

    /// The distance interval of a measured range: `range − [lo, hi] ± slack`, cut at 0;
    /// `slack` (e.g. the lever arms' reach) is widened to its upper bound.
    pub fn distance(&self, range: f64, slack: Interval) -> Interval {
        let s = slack.sup();
        let r = self.truth_of(range) + Interval::new(-s, s);
        r & Interval::POSITIVE
    }
}

/// An upper bound of `|l|` as an interval rounded outward (it widens an enclosure, so it must
/// not be short): the slack a tag at lever arm `l` adds to a range whatever the attitude.
pub fn lever_reach(l: [f64; 3]) -> Interval {
    let [x, y, z] = l.map(|c| Interval::point(c).sqr());
    (x + y + z).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_true_distance_is_inside_whenever_the_error_is_within_its_bound() {
        let b = ErrorBound {
            lo: -0.05,
            hi: 0.1,
            mean: 0.0,
            std: 0.03,
            samples: 10,
        };
        for &(truth, err) in &[(2.0, -0.05), (2.0, 0.1), (0.01, 0.1), (7.3, 0.0)] {
            let d = b.distance(truth + err, Interval::ZERO);
            assert!(d.contains(truth), "{truth} + {err}: {d:?}");
        }
        // One error beyond the bound is not enclosed (the bound is not arbitrarily wide).
        assert!(!b.distance(2.0 + 0.2, Interval::ZERO).contains(2.0));
        // A lever slack widens both ways; the interval never goes below 0.
        let d = b.distance(0.02, lever_reach([0.1, 0.0, 0.0]));
        assert!(d.inf() >= 0.0 && d.contains(0.0) && d.sup() >= 0.17);
    }
}
