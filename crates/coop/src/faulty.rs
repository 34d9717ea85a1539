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
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaultyNeighbours {
    /// Exactly this many tolerated (0: the plain intersection of every neighbour, the default).
    Fixed(usize),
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
}

impl fmt::Display for FaultyNeighbours {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FaultyNeighbours::Fixed(q) => write!(f, "{q}"),
            FaultyNeighbours::Auto => f.write_str("auto"),
        }
    }
}

impl FromStr for FaultyNeighbours {
    type Err = String;

    /// `auto`, or a non-negative integer.
    fn from_str(s: &str) -> Result<Self, String> {
        let t = s.trim();
        if t.eq_ignore_ascii_case("auto") {
            return Ok(FaultyNeighbours::Auto);
        }
        t.parse::<usize>()
            .map(FaultyNeighbours::Fixed)
            .map_err(|_| format!("`{s}`: expected `auto` or a non-negative integer"))
    }
}
