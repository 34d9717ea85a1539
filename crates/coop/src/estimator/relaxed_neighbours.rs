//! [`RelaxedNeighbours`]: the neighbours' distance constraints combined by q-relaxed
//! intersections — whole, or also by their upper halves alone when too-long
//! (non-line-of-sight) ranges are tolerated ([`crate::NlosRanges`]).

use setloc_ctc::{Contractor, CtcQInter};
use setloc_interval::{Interval, IntervalBox};

/// The upper half `dist ≤ hi` of a range `d = [lo, hi]` (the pose lies in the disc), which a
/// too-long range does not break; empty when `d` is.
pub(super) fn upper_half(d: Interval) -> Interval {
    if d.is_empty() {
        return Interval::EMPTY;
    }
    Interval::new(f64::NEG_INFINITY, d.sup())
}

/// The neighbours' constraints, `t` of them tolerated wrong and `n` more too long.
///
/// At a point `p`, let `O` be the neighbours whose upper half `dist ≤ hi` fails and `I` those
/// whose lower half `dist ≥ lo` fails (disjoint: `lo ≤ hi`). At the truth `O ⊆ W` and
/// `I ⊆ W ∪ L` ([`crate::NlosRanges`]), so under the assumption `|O| ≤ t` and
/// `|O| + |I| ≤ t + n`; `|O| + |I|` is the number of whole constraints failing. The points
/// kept are those meeting both counts: at most `t` upper halves and at most `t + n` whole
/// constraints violated. This is tighter than bounding the lower halves alone by `t + n` (a
/// point failing `t` upper halves and `t + n` lower ones is dropped), and with `n = 0` it is
/// the q-relaxed intersection of the whole constraints.
pub(super) struct RelaxedNeighbours {
    /// The whole constraints, at most `t + n` violated (with `n = 0`: the q-relaxed
    /// intersection, alone).
    whole: CtcQInter,
    /// `n > 0`: the upper halves, at most `t` violated (in the neighbours' order, as `whole`).
    upper: Option<CtcQInter>,
    /// Per neighbour, either part violated on the last box (with `upper` only).
    violated: Vec<bool>,
}

impl RelaxedNeighbours {
    /// Whole constraints, `t` tolerated.
    pub(super) fn whole(parts: Vec<Box<dyn Contractor + Send>>, t: usize) -> Self {
        RelaxedNeighbours {
            whole: CtcQInter::new(parts, t),
            upper: None,
            violated: Vec::new(),
        }
    }

    /// `upper[j]` and `whole[j]` the upper half and the whole of neighbour `j`'s constraint:
    /// `t` upper halves and `t + n` whole constraints tolerated.
    pub(super) fn split(
        upper: Vec<Box<dyn Contractor + Send>>,
        whole: Vec<Box<dyn Contractor + Send>>,
        t: usize,
        n: usize,
    ) -> Self {
        debug_assert_eq!(upper.len(), whole.len());
        let m = upper.len();
        RelaxedNeighbours {
            whole: CtcQInter::new(whole, t + n),
            upper: Some(CtcQInter::new(upper, t)),
            violated: vec![false; m],
        }
    }

    /// Decides each part once on `hull` for the calls that follow on boxes inside it
    /// (`CtcQInter::focus`, results bit for bit the unfocused ones); false if the relaxed
    /// intersection empties every such box (too many parts violated on all of `hull`).
    pub(super) fn focus(&mut self, hull: &IntervalBox) -> bool {
        let whole = self.whole.focus(hull);
        match self.upper.as_mut() {
            Some(upper) => upper.focus(hull) && whole,
            None => whole,
        }
    }

    /// Ends [`RelaxedNeighbours::focus`].
    pub(super) fn unfocus(&mut self) {
        self.whole.unfocus();
        if let Some(upper) = self.upper.as_mut() {
            upper.unfocus();
        }
    }

    /// Per neighbour, whether its constraint was violated on the whole box of the last call
    /// (its whole constraint, or its upper half, which implies it); parts not run once the box
    /// was emptied read false.
    pub(super) fn last_violated(&self) -> &[bool] {
        match self.upper {
            None => self.whole.last_violated(),
            Some(_) => &self.violated,
        }
    }
}

impl Contractor for RelaxedNeighbours {
    fn contract(&mut self, x: &mut IntervalBox) {
        let Some(upper) = self.upper.as_mut() else {
            self.whole.contract(x);
            return;
        };
        // Each relaxed intersection keeps every point meeting its own count, so their
        // composition keeps every point meeting both.
        upper.contract(x);
        self.whole.contract(x);
        for ((v, u), w) in self
            .violated
            .iter_mut()
            .zip(upper.last_violated())
            .zip(self.whole.last_violated())
        {
            *v = *u || *w;
        }
    }

    fn involves(&self, dim: usize) -> bool {
        self.whole.involves(dim)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use setloc_ctc::{CtcDist, Term};

    /// A neighbour: its box `[cx ± r] × [cy ± r]` and its range `[lo, hi]`.
    #[derive(Clone, Copy, Debug)]
    struct Nbr {
        cx: f64,
        cy: f64,
        r: f64,
        lo: f64,
        hi: f64,
    }

    fn dist(n: &Nbr, d: Interval) -> Box<dyn Contractor + Send> {
        Box::new(CtcDist::new(
            [Term::Dim(0), Term::Dim(1)],
            [
                Term::Const(Interval::new(n.cx - n.r, n.cx + n.r)),
                Term::Const(Interval::new(n.cy - n.r, n.cy + n.r)),
            ],
            Term::Const(d),
        ))
    }

    fn split(nbrs: &[Nbr], t: usize, n: usize) -> RelaxedNeighbours {
        let (upper, whole) = nbrs
            .iter()
            .map(|b| {
                let d = Interval::new(b.lo, b.hi);
                (dist(b, upper_half(d)), dist(b, d))
            })
            .unzip();
        RelaxedNeighbours::split(upper, whole, t, n)
    }

    /// The smallest and largest distance from `(x, y)` to neighbour `b`'s box.
    fn dist_range(b: &Nbr, x: f64, y: f64) -> (f64, f64) {
        let near = |p: f64, c: f64| (p - c).abs().max(b.r) - b.r;
        let far = |p: f64, c: f64| (p - c).abs() + b.r;
        (
            near(x, b.cx).hypot(near(y, b.cy)),
            far(x, b.cx).hypot(far(y, b.cy)),
        )
    }

    fn keeps(c: &mut RelaxedNeighbours, x: f64, y: f64) -> bool {
        let mut p = IntervalBox::new(&[Interval::point(x), Interval::point(y)]);
        c.contract(&mut p);
        !p.is_empty()
    }

    fn nbr() -> impl Strategy<Value = Nbr> {
        (
            -3.0..3.0f64,
            -3.0..3.0f64,
            0.0..0.3f64,
            0.3..4.0f64,
            0.0..0.5f64,
        )
            .prop_map(|(cx, cy, r, lo, w)| Nbr {
                cx,
                cy,
                r,
                lo,
                hi: lo + w,
            })
    }

    proptest! {
        /// On a grid, the split relaxed intersection keeps a point exactly when at most `t`
        /// upper halves fail there and at most `t + n` upper or lower ones (points within 1e-6 m of a
        /// half's boundary skipped: rounding may decide them either way).
        #[test]
        fn split_keeps_exactly_the_points_of_the_definition(
            nbrs in prop::collection::vec(nbr(), 1..6),
            t in 0usize..3,
            n in 0usize..3,
        ) {
            let mut c = split(&nbrs, t, n);
            for i in 0..41 {
                for j in 0..41 {
                    let (x, y) = (-4.0 + 0.2 * i as f64, -4.0 + 0.2 * j as f64);
                    let mut outer_fail = 0;
                    let mut inner_fail = 0;
                    let mut near_edge = false;
                    for b in &nbrs {
                        let (dmin, dmax) = dist_range(b, x, y);
                        near_edge |= (dmin - b.hi).abs() < 1e-6 || (dmax - b.lo).abs() < 1e-6;
                        outer_fail += usize::from(dmin > b.hi);
                        inner_fail += usize::from(dmax < b.lo);
                    }
                    if near_edge {
                        continue;
                    }
                    let want = outer_fail <= t && outer_fail + inner_fail <= t + n;
                    prop_assert_eq!(keeps(&mut c, x, y), want, "at ({}, {})", x, y);
                }
            }
        }

        /// Faults injected within the assumption (`|W| ≤ t` neighbours with a wrong box or a
        /// too-short range, `|L| ≤ t + n − |W|` others with a too-long range): a box around
        /// the truth keeps the truth.
        #[test]
        fn the_truth_survives_faults_within_the_assumption(
            truth in (-2.0..2.0f64, -2.0..2.0f64),
            nbrs in prop::collection::vec((-3.0..3.0f64, -3.0..3.0f64, 0.0..0.3f64), 2..8),
            t in 0usize..3,
            n in 0usize..3,
            kinds in prop::collection::vec(0u8..4, 8),
            bias in prop::collection::vec(0.05..2.0f64, 8),
        ) {
            let (tx, ty) = truth;
            let mut w = 0;
            let mut l = 0;
            let built: Vec<Nbr> = nbrs
                .iter()
                .enumerate()
                .map(|(j, &(px, py, r))| {
                    let d = (tx - px).hypot(ty - py);
                    let band = (d - 0.05).max(0.0)..d + 0.05;
                    // The box holds the neighbour's truth (px, py) unless moved.
                    let mut b = Nbr { cx: px, cy: py, r, lo: band.start, hi: band.end };
                    match kinds[j] {
                        1 if w < t && w + l < t + n => {
                            w += 1; // a wrong box, far from its truth
                            b.cx += 5.0 + bias[j];
                        }
                        2 if w < t && w + l < t + n => {
                            w += 1; // too short
                            b.lo = (d - 0.05 - bias[j]).max(0.0) - 0.1;
                            b.hi = (d - 0.06 - bias[j]).max(-0.05);
                        }
                        3 if w + l < t + n => {
                            l += 1; // too long (NLOS)
                            b.lo = d + r * 2.0 + bias[j];
                            b.hi = b.lo + 0.1;
                        }
                        _ => {}
                    }
                    b
                })
                .collect();
            let mut c = split(&built, t, n);
            let mut b = IntervalBox::new(&[
                Interval::new(tx - 1.0, tx + 1.0),
                Interval::new(ty - 1.0, ty + 1.0),
            ]);
            c.contract(&mut b);
            prop_assert!(b[0].contains(tx) && b[1].contains(ty), "lost ({}, {}) in {:?}", tx, ty, b);
        }
    }

    /// Two too-long ranges, one wrong neighbour tolerated: the whole constraints lose the
    /// truth (two of three violated), the split ones with one range tolerated keep it.
    #[test]
    fn one_nlos_range_keeps_the_truth_two_long_ranges_cost() {
        let truth = (0.0, 0.0);
        let nbrs = [
            Nbr {
                cx: 2.0,
                cy: 0.0,
                r: 0.05,
                lo: 1.9,
                hi: 2.1,
            }, // right
            Nbr {
                cx: 0.0,
                cy: 2.0,
                r: 0.05,
                lo: 2.5,
                hi: 2.6,
            }, // +0.5 m long
            Nbr {
                cx: -2.0,
                cy: 0.0,
                r: 0.05,
                lo: 2.7,
                hi: 2.8,
            }, // +0.7 m long
        ];
        let parts = || {
            nbrs.iter()
                .map(|b| dist(b, Interval::new(b.lo, b.hi)))
                .collect()
        };
        let mut whole = RelaxedNeighbours::whole(parts(), 1);
        assert!(!keeps(&mut whole, truth.0, truth.1));
        assert!(!keeps(&mut split(&nbrs, 1, 0), truth.0, truth.1));
        let mut nlos = split(&nbrs, 1, 1);
        assert!(keeps(&mut nlos, truth.0, truth.1));
        // Violated on the point: both long ranges (their lower halves), not the right one.
        assert_eq!(nlos.last_violated(), &[false, true, true]);
        // The same two ranges too short instead: a too-short range counts against `t` (its
        // upper half fails), so one NLOS range tolerated does not help.
        let mut short = nbrs;
        short[1].lo = 1.4;
        short[1].hi = 1.5;
        short[2].lo = 1.2;
        short[2].hi = 1.3;
        assert!(!keeps(&mut split(&short, 1, 1), truth.0, truth.1));
        assert!(keeps(&mut split(&short, 2, 0), truth.0, truth.1));
    }

    /// With `n = 0` the split form keeps the same points as the whole constraints.
    #[test]
    fn split_with_no_nlos_range_is_the_whole_relaxed_intersection() {
        let nbrs = [
            Nbr {
                cx: 2.0,
                cy: 0.0,
                r: 0.1,
                lo: 1.9,
                hi: 2.1,
            },
            Nbr {
                cx: 0.0,
                cy: 2.0,
                r: 0.1,
                lo: 1.5,
                hi: 1.6,
            },
            Nbr {
                cx: -2.0,
                cy: 0.0,
                r: 0.1,
                lo: 2.7,
                hi: 2.8,
            },
        ];
        for t in 0..3 {
            let parts = nbrs
                .iter()
                .map(|b| dist(b, Interval::new(b.lo, b.hi)))
                .collect();
            let mut whole = RelaxedNeighbours::whole(parts, t);
            let mut s = split(&nbrs, t, 0);
            for i in 0..61 {
                for j in 0..61 {
                    let (x, y) = (-3.0 + 0.1 * i as f64 + 0.013, -3.0 + 0.1 * j as f64 + 0.007);
                    assert_eq!(
                        keeps(&mut whole, x, y),
                        keeps(&mut s, x, y),
                        "t {t} at ({x}, {y})"
                    );
                }
            }
        }
    }
}
