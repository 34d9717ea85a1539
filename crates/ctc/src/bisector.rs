//! Precision per dimension ([`Eps`]) and bisection strategies ([`Bisector`]).

use setloc_interval::IntervalBox;

/// The paver's precision: a box is small enough when every dimension is at most its eps wide.
/// Per dimension, because metres and radians are not commensurable; `f64::INFINITY` means
/// "never bisect this dimension".
#[derive(Clone, Debug, PartialEq)]
pub struct Eps(Vec<f64>);

impl Eps {
    /// The same precision on `n` dimensions.
    pub fn uniform(eps: f64, n: usize) -> Self {
        Eps(vec![eps; n])
    }

    /// One precision per dimension.
    ///
    /// ```
    /// use setloc_ctc::Eps;
    /// let eps = Eps::per_dim(&[0.01, 0.01, 0.002]); // metres, metres, radians
    /// assert_eq!(eps.get(2), 0.002);
    /// ```
    pub fn per_dim(eps: &[f64]) -> Self {
        Eps(eps.to_vec())
    }

    /// Precision of dimension `d` (infinite beyond the given dimensions).
    pub fn get(&self, d: usize) -> f64 {
        self.0.get(d).copied().unwrap_or(f64::INFINITY)
    }

    /// All precisions.
    pub fn as_slice(&self) -> &[f64] {
        &self.0
    }
}

/// Chooses where to cut a box that is still too large.
pub trait Bisector: Send + Sync {
    /// `Some((dimension, ratio))` to cut `x` there, or `None` if `x` is small enough.
    /// `eps[d]` is the precision of dimension `d` (infinite: never cut).
    fn choose(&self, x: &IntervalBox, eps: &[f64]) -> Option<(usize, f64)>;
}

/// Default strategy: cut the dimension with the largest `width / eps` among those wider than
/// their eps, at `ratio` of its width (0.5 by default).
#[derive(Clone, Copy, Debug)]
pub struct LargestScaled {
    /// Where to cut, as a fraction of the width.
    pub ratio: f64,
}

impl Default for LargestScaled {
    fn default() -> Self {
        LargestScaled { ratio: 0.5 }
    }
}

impl Bisector for LargestScaled {
    fn choose(&self, x: &IntervalBox, eps: &[f64]) -> Option<(usize, f64)> {
        let mut best: Option<(usize, f64)> = None;
        for (d, i) in x.iter().enumerate() {
            let e = eps.get(d).copied().unwrap_or(f64::INFINITY);
            let w = i.wid();
            if e.is_finite() && w > e {
                let score = w / e;
                if best.is_none_or(|(_, s)| score > s) {
                    best = Some((d, score));
                }
            }
        }
        best.map(|(d, _)| (d, self.ratio))
    }
}

/// Cuts the widest dimension in absolute terms (Codac's `bisect_largest`), ignoring dimensions
/// with infinite eps, while some dimension is wider than its eps.
#[derive(Clone, Copy, Debug)]
pub struct LargestFirst {
    /// Where to cut, as a fraction of the width (Codac: 0.49).
    pub ratio: f64,
}

impl Bisector for LargestFirst {
    fn choose(&self, x: &IntervalBox, eps: &[f64]) -> Option<(usize, f64)> {
        let too_wide = x
            .iter()
            .enumerate()
            .any(|(d, i)| eps.get(d).is_some_and(|&e| i.wid() > e));
        if !too_wide {
            return None;
        }
        x.iter()
            .enumerate()
            .filter(|(d, _)| eps.get(*d).is_some_and(|e| e.is_finite()))
            .max_by(|a, b| a.1.wid().total_cmp(&b.1.wid()))
            .map(|(d, _)| (d, self.ratio))
    }
}
