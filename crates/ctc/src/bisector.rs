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

#[cfg(test)]
mod tests {
    use super::*;
    use setloc_interval::Interval;

    fn boxed(widths: &[f64]) -> IntervalBox {
        let c: Vec<Interval> = widths.iter().map(|&w| Interval::new(0.0, w)).collect();
        IntervalBox::new(&c)
    }

    /// Metres against radians: the narrower dimension in absolute terms is the one furthest
    /// from its precision, and it is the one cut.
    #[test]
    fn largest_scaled_cuts_the_widest_relative_to_its_eps() {
        let b = LargestScaled::default();
        let eps = [1.0, 0.01, 0.1];
        // widths / eps = 4, 50, 20: dimension 1, although dimension 0 is eight times wider.
        assert_eq!(b.choose(&boxed(&[4.0, 0.5, 2.0]), &eps), Some((1, 0.5)));
        // 4, 10, 30: dimension 2.
        assert_eq!(b.choose(&boxed(&[4.0, 0.1, 3.0]), &eps), Some((2, 0.5)));
        // Only dimension 0 is wider than its eps.
        assert_eq!(b.choose(&boxed(&[1.5, 0.009, 0.05]), &eps), Some((0, 0.5)));
        // Small enough everywhere.
        assert_eq!(b.choose(&boxed(&[0.9, 0.009, 0.05]), &eps), None);
        // Infinite eps: never cut, however wide.
        let eps = [f64::INFINITY, 0.01];
        assert_eq!(b.choose(&boxed(&[1e6, 0.02]), &eps), Some((1, 0.5)));
        assert_eq!(b.choose(&boxed(&[1e6, 0.009]), &eps), None);
    }

    /// Over seeded random boxes and precisions, the choice maximises `width / eps` among the
    /// dimensions wider than their eps, and is `None` exactly when there is none.
    #[test]
    fn largest_scaled_maximises_the_scaled_width() {
        let b = LargestScaled { ratio: 0.49 };
        let mut rnd = setloc_testkit::XorShift64::new(0x5eed_b15e_c70d_0001);
        for _ in 0..2000 {
            let n = 1 + (rnd.next_u64() % 5) as usize;
            let widths: Vec<f64> = (0..n).map(|_| 10f64.powf(rnd.uniform(-3.0, 1.0))).collect();
            let eps: Vec<f64> = (0..n).map(|_| 10f64.powf(rnd.uniform(-3.0, 0.0))).collect();
            let x = boxed(&widths);
            let scaled = |d: usize| x[d].wid() / eps[d];
            let wide: Vec<usize> = (0..n).filter(|&d| x[d].wid() > eps[d]).collect();
            match b.choose(&x, &eps) {
                None => assert!(wide.is_empty(), "{widths:?} / {eps:?}"),
                Some((d, r)) => {
                    assert_eq!(r, 0.49);
                    assert!(wide.contains(&d), "{d}: {widths:?} / {eps:?}");
                    assert!(
                        wide.iter().all(|&k| scaled(k) <= scaled(d)),
                        "{d} is not the widest relative to eps: {widths:?} / {eps:?}"
                    );
                }
            }
        }
    }
}
