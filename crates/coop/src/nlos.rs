//! [`NlosRanges`]: how many too-long inter-drone ranges a drone tolerates beyond its faulty
//! neighbours.

use crate::faulty::{Share, parse_share, percent_of};
use std::fmt;
use std::str::FromStr;

/// How many inter-drone ranges may be too long (a non-line-of-sight bias: the measured range
/// lies above the true distance) on top of the wrong neighbours [`crate::FaultyNeighbours`]
/// tolerates.
///
/// UWB ranges err long, never short: a path around an obstacle is longer than the straight
/// line. A too-long range breaks only the lower half `dist(p, B_j) ≥ lo` of its constraint
/// `dist(p, B_j) ∈ [lo, hi]`; the upper half still holds at the truth. With `t` wrong
/// neighbours and `n` NLOS ranges tolerated, a drone keeps the poses at which at most `t` of
/// the upper halves fail and at most `t + n` of the constraints in all. The truth stays inside
/// when, with `W` the neighbours whose box misses their truth or whose range is too short and
/// `L` the others whose range is too long, `|W| ≤ t` and `|W| + |L| ≤ t + n`: an upper half
/// fails at the truth only for a neighbour of `W`, a lower half only for one of `W ∪ L`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum NlosRanges {
    /// Exactly this many (0, the default: every range's lower bound counts as its upper one).
    Fixed(usize),
    /// This percentage of the drone's neighbours, rounded down: `⌊p·m/100⌋` of its `m`.
    Percent(u8),
}

/// `Fixed(0)`: no range tolerated beyond the faulty neighbours.
impl Default for NlosRanges {
    fn default() -> Self {
        NlosRanges::Fixed(0)
    }
}

impl NlosRanges {
    /// True for `Fixed(0)` or `Percent(0)`: no range tolerated at any neighbour count.
    pub fn is_none(self) -> bool {
        matches!(self, NlosRanges::Fixed(0) | NlosRanges::Percent(0))
    }

    /// The number of too-long ranges tolerated by a drone with `m` neighbours.
    pub fn tolerance(self, m: usize) -> usize {
        match self {
            NlosRanges::Fixed(n) => n,
            NlosRanges::Percent(p) => percent_of(p, m),
        }
    }
}

impl fmt::Display for NlosRanges {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NlosRanges::Fixed(n) => write!(f, "{n}"),
            NlosRanges::Percent(p) => write!(f, "{p}%"),
        }
    }
}

impl FromStr for NlosRanges {
    type Err = String;

    /// A non-negative integer, or a percentage `P%` (an integer 0 to 100).
    fn from_str(s: &str) -> Result<Self, String> {
        parse_share(
            s.trim(),
            s,
            "a non-negative integer or a percentage such as `34%`",
        )
        .map(|share| match share {
            Share::Count(n) => NlosRanges::Fixed(n),
            Share::Percent(p) => NlosRanges::Percent(p),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_display_and_tolerance() {
        for (s, n) in [
            ("0", NlosRanges::Fixed(0)),
            ("2", NlosRanges::Fixed(2)),
            ("34%", NlosRanges::Percent(34)),
            ("100%", NlosRanges::Percent(100)),
        ] {
            assert_eq!(s.parse::<NlosRanges>(), Ok(n));
            assert_eq!(n.to_string(), s);
        }
        for bad in ["-1", "1.5", "auto", "101%", "-5%", "x%", "%", ""] {
            let e = bad.parse::<NlosRanges>().unwrap_err();
            assert!(e.contains(&format!("`{bad}`")), "{e}");
        }
        let p = NlosRanges::Percent(34);
        assert_eq!(
            [p.tolerance(3), p.tolerance(2), p.tolerance(99)],
            [1, 0, 33]
        );
        assert_eq!(NlosRanges::Percent(67).tolerance(3), 2);
        assert!(NlosRanges::Percent(0).is_none() && NlosRanges::default().is_none());
        assert!(!NlosRanges::Fixed(1).is_none());
    }
}
