//! [`FaultyNeighbours`]: how many wrong neighbours a drone tolerates in cooperation.

use std::fmt;
use std::str::FromStr;

/// How many of a drone's neighbours may be wrong (a box that misses the neighbour's true
/// position, or a range beyond its bound) without costing the drone its guarantee.
///
/// With `q` tolerated, a drone keeps the poses consistent with all but at most `q` of its
/// neighbours (their distance constraints combined by a q-relaxed intersection), so up to `q`
/// wrong neighbours can neither empty nor corrupt its domain — the price is a wider domain
/// where the neighbours disagree. `Fixed(0)` is the paper's method, unchanged.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum FaultyNeighbours {
    /// Exactly this many tolerated (0: the plain intersection of every neighbour, the default).
    Fixed(usize),
    /// This percentage of the drone's neighbours (those with a measured distance), rounded
    /// down: `⌊p·m/100⌋` of its `m` neighbours. A large fleet, where every drone ranges to
    /// dozens of others, meets wrong neighbours in proportion to their number; a fixed count
    /// is then either too small or, for a small fleet, all of them.
    Percent(u8),
    /// Per refinement, the smallest q for which the domain stays non-empty (GOMNE-style). A
    /// drone whose own domain came from its image tries q up to half its neighbours; if more
    /// than half disagree with it, it suspects its own tracker (see
    /// [`crate::Estimator::suspects_own_tracker`]) and then tries every q. This adapts to the
    /// data but guarantees nothing: a wrong box consistent with the domain is used at q = 0.
    Auto,
}

/// `Fixed(0)`: the paper's method.
impl Default for FaultyNeighbours {
    fn default() -> Self {
        FaultyNeighbours::Fixed(0)
    }
}

impl FaultyNeighbours {
    /// True for the paper's plain method (`Fixed(0)`): no relaxation, no detection.
    pub fn is_plain(self) -> bool {
        self == FaultyNeighbours::Fixed(0)
    }

    /// The number of wrong neighbours tolerated by a drone with `m` neighbours: `q`, or
    /// `⌊p·m/100⌋`; `None` for `Auto` (searched per refinement).
    pub fn tolerance(self, m: usize) -> Option<usize> {
        match self {
            FaultyNeighbours::Fixed(q) => Some(q),
            FaultyNeighbours::Percent(p) => Some(percent_of(p, m)),
            FaultyNeighbours::Auto => None,
        }
    }

    /// The number of wrong neighbours under which a drone with `m` neighbours is guaranteed
    /// to keep its truth (its own domain holding it): the tolerance, and 0 for `Auto` (with
    /// no wrong neighbour `Auto` keeps q = 0; with one, a lie consistent with the domain is
    /// used at q = 0).
    pub fn guaranteed(self, m: usize) -> usize {
        self.tolerance(m).unwrap_or(0)
    }
}

impl fmt::Display for FaultyNeighbours {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FaultyNeighbours::Fixed(q) => write!(f, "{q}"),
            FaultyNeighbours::Percent(p) => write!(f, "{p}%"),
            FaultyNeighbours::Auto => f.write_str("auto"),
        }
    }
}

impl FromStr for FaultyNeighbours {
    type Err = String;

    /// `auto`, a non-negative integer, or a percentage `P%` (an integer 0 to 100).
    fn from_str(s: &str) -> Result<Self, String> {
        let t = s.trim();
        if t.eq_ignore_ascii_case("auto") {
            return Ok(FaultyNeighbours::Auto);
        }
        parse_share(
            t,
            s,
            "`auto`, a non-negative integer or a percentage such as `30%`",
        )
        .map(|share| match share {
            Share::Count(q) => FaultyNeighbours::Fixed(q),
            Share::Percent(p) => FaultyNeighbours::Percent(p),
        })
    }
}

/// A number of a drone's neighbours as an option gives it: a count, or a percentage.
pub(crate) enum Share {
    Count(usize),
    Percent(u8),
}

/// `⌊p·m/100⌋`: `p` percent of `m` neighbours, rounded down.
pub(crate) fn percent_of(p: u8, m: usize) -> usize {
    usize::from(p) * m / 100
}

/// Parses `t` (the trimmed `s`) as a non-negative integer or a percentage `P%` (an integer 0
/// to 100); the error names `s` and what was `expected`.
pub(crate) fn parse_share(t: &str, s: &str, expected: &str) -> Result<Share, String> {
    if let Some(p) = t.strip_suffix('%') {
        return match p.trim().parse::<u8>() {
            Ok(p) if p <= 100 => Ok(Share::Percent(p)),
            _ => Err(format!(
                "`{s}`: a percentage of the neighbours must be an integer from 0% to 100%"
            )),
        };
    }
    t.parse::<usize>()
        .map(Share::Count)
        .map_err(|_| format!("`{s}`: expected {expected}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_display_and_tolerance() {
        for (s, f) in [
            ("0", FaultyNeighbours::Fixed(0)),
            ("3", FaultyNeighbours::Fixed(3)),
            ("auto", FaultyNeighbours::Auto),
            ("40%", FaultyNeighbours::Percent(40)),
            ("100%", FaultyNeighbours::Percent(100)),
        ] {
            assert_eq!(s.parse::<FaultyNeighbours>(), Ok(f));
            assert_eq!(f.to_string(), s);
        }
        for bad in ["-1", "1.5", "101%", "-5%", "x%", "%", ""] {
            let e = bad.parse::<FaultyNeighbours>().unwrap_err();
            assert!(e.contains(&format!("`{bad}`")), "{e}");
        }
        let p = FaultyNeighbours::Percent(40);
        assert_eq!([p.tolerance(3), p.tolerance(99)], [Some(1), Some(39)]);
        assert_eq!(p.tolerance(2), Some(0));
        assert_eq!(FaultyNeighbours::Auto.tolerance(9), None);
        assert_eq!(FaultyNeighbours::Auto.guaranteed(9), 0);
        assert_eq!(FaultyNeighbours::Fixed(2).guaranteed(1), 2);
    }
}
