//! [`CtcQInter`]: q-relaxed intersection, for robustness to outliers.

use crate::Contractor;
use setloc_interval::{Interval, IntervalBox};

/// Keeps the points satisfying all but at most `q` of the `m` inner contractors.
///
/// Each contractor narrows its own copy of the box. A part whose copy comes out empty is
/// *violated on the whole box*: every point of the box is one of its outliers. With `v` such
/// parts,
/// * `v > q`: no point of the box can be kept — the result is empty;
/// * `v ≤ q`: a kept point satisfies some `m − q` of the other parts, so it lies in the
///   intersection of their copies, contracted once more by each of them in turn. While there
///   are few such subsets (at most [`CtcQInter::MAX_SUBSETS`], costing at most
///   [`CtcQInter::MAX_SUBSET_CONTRACTIONS`]; with `v = q` there is one) the
///   result is the hull of these contracted intersections — the exact q-intersection of the
///   copies, and tighter still; beyond, per dimension, the hull of the points covered by at
///   least `m − q` of the contracted intervals (each coordinate of a kept point lies in
///   `m − q` of them).
///
/// With `q ≥ m` the box is returned unchanged (every point may be an outlier of every part),
/// but the parts still run, so that [`CtcQInter::last_violated`] says which of them the box
/// violates. The parts run in order until more than `q` are violated.
///
/// Among many parts most are decided on a whole neighbourhood at once (a box far inside or
/// far outside a distance band): [`CtcQInter::focus`] classifies the parts on a hull once, and
/// the calls on the boxes inside it run only the undecided ones, with the same results.
pub struct CtcQInter {
    parts: Vec<Box<dyn Contractor + Send>>,
    q: usize,
    copies: Vec<IntervalBox>,
    violated: Vec<bool>,
    events: Vec<(f64, i32)>,
    ends: Vec<f64>,
    live: Vec<usize>,
    pick: Vec<usize>,
    scratch: IntervalBox,
    acc: IntervalBox,
    /// Per part, what [`CtcQInter::focus`] decided on its hull (empty: no focus).
    focus: Vec<Decided>,
    /// That hull (checked in debug builds: a box outside it would meet wrong decisions).
    focus_hull: IntervalBox,
}

/// A part's status on a focused hull.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Decided {
    /// Neither: run it on each box.
    Open,
    /// Its contraction of the hull is empty: violated on every box inside.
    Violated,
    /// Its inner test holds on the hull: satisfied at every point of every box inside.
    Holds,
}

impl CtcQInter {
    /// The q-relaxed intersection of `parts`: every point satisfying all but at most `q` of
    /// them is kept (Codac's `CtcQInter(q, …)`).
    pub fn new(parts: Vec<Box<dyn Contractor + Send>>, q: usize) -> Self {
        let m = parts.len();
        CtcQInter {
            parts,
            q,
            copies: Vec::with_capacity(m),
            violated: vec![false; m],
            events: Vec::with_capacity(2 * m),
            ends: Vec::with_capacity(m),
            live: Vec::with_capacity(m),
            pick: Vec::with_capacity(m),
            scratch: IntervalBox::default(),
            acc: IntervalBox::default(),
            focus: Vec::with_capacity(m),
            focus_hull: IntervalBox::default(),
        }
    }

    /// Decides each part once on `hull`, for the calls that follow on boxes **inside** it
    /// (until [`CtcQInter::unfocus`]): a part whose contraction of `hull` is empty is violated
    /// on each of them, one whose inner test ([`Contractor::holds_everywhere`]) passes on
    /// `hull` leaves each of them whole, and only the others run. The calls return what they
    /// would unfocused, bit for bit: a contraction is monotone, and one of a box where every
    /// point satisfies the part is the box itself. Returns false if more than `q` parts are
    /// violated on all of `hull` (every box inside it is then emptied).
    pub fn focus(&mut self, hull: &IntervalBox) -> bool {
        self.focus.clear();
        self.focus_hull.clone_from(hull);
        let mut violated = 0;
        for part in self.parts.iter_mut() {
            // The inner test first: a part holding on all of a non-empty hull leaves it whole
            // (a contraction keeps every feasible point), so its contraction would be wasted.
            let d = if !hull.is_empty() && part.holds_everywhere(hull) {
                Decided::Holds
            } else {
                self.scratch.clone_from(hull);
                part.contract(&mut self.scratch);
                if self.scratch.is_empty() {
                    violated += 1;
                    Decided::Violated
                } else {
                    Decided::Open
                }
            };
            self.focus.push(d);
        }
        violated <= self.q
    }

    /// Ends [`CtcQInter::focus`]: every part runs again on every call.
    pub fn unfocus(&mut self) {
        self.focus.clear();
    }

    /// The most subsets of `m − q` parts enumerated (beyond, the per-dimension q-hull): with
    /// `m` parts and `q = 1` up to 64 parts are combined exactly, costing `m − 1` more
    /// contractions per subset.
    pub const MAX_SUBSETS: usize = 64;

    /// And the most contractions they may cost (`m − q` per subset): among 99 neighbours with
    /// 49 tolerated and 48 violated, the 51 subsets of 50 would cost 2550 contractions, 26
    /// times the parts' own, for a hull the per-dimension one nearly matches (measured on 100
    /// drones in one room: 0.04 % wider, the cooperation 4.6 times faster).
    pub const MAX_SUBSET_CONTRACTIONS: usize = 512;

    /// Number of parts `m`.
    pub fn len(&self) -> usize {
        self.parts.len()
    }

    /// True if there is no part.
    pub fn is_empty(&self) -> bool {
        self.parts.is_empty()
    }

    /// The tolerated number of violated parts.
    pub fn q(&self) -> usize {
        self.q
    }

    /// Changes the tolerated number of violated parts.
    pub fn set_q(&mut self, q: usize) {
        self.q = q;
    }

    /// Per part, whether it was violated on the whole box of the last call (its contraction of
    /// the box came out empty). All false after a call on an empty box; once more than `q`
    /// parts are found violated the box is emptied at once, and the parts not yet run then
    /// read false.
    pub fn last_violated(&self) -> &[bool] {
        &self.violated
    }

    /// How many parts the last call's box violated.
    pub fn violated_count(&self) -> usize {
        self.violated.iter().filter(|&&v| v).count()
    }

    /// The hull over the `need`-subsets of the live parts of their copies' intersection,
    /// contracted by each part of the subset; `x` becomes that hull (within `x`).
    fn subset_hull(&mut self, x: &mut IntervalBox, need: usize) {
        self.acc.clone_from(x);
        self.acc.set_empty();
        self.pick.clear();
        self.pick.extend(0..need);
        loop {
            self.scratch.clone_from(x);
            for &i in &self.pick {
                self.scratch.intersect_with(&self.copies[self.live[i]]);
            }
            for &i in &self.pick {
                if self.scratch.is_empty() {
                    break;
                }
                self.parts[self.live[i]].contract(&mut self.scratch);
            }
            if !self.scratch.is_empty() {
                self.acc.hull_with(&self.scratch);
            }
            // Next combination in lexicographic order.
            let n = self.live.len();
            let Some(k) = (0..need).rev().find(|&k| self.pick[k] < n - need + k) else {
                break;
            };
            self.pick[k] += 1;
            for j in k + 1..need {
                self.pick[j] = self.pick[j - 1] + 1;
            }
        }
        if self.acc.is_empty() {
            x.set_empty();
        } else {
            x.intersect_with(&self.acc);
            if x.is_empty() {
                x.set_empty();
            }
        }
    }

    /// Per dimension, the hull of the points covered by at least `need` of the non-empty copies.
    fn q_hull(&mut self, x: &mut IntervalBox, need: usize) {
        let slack = self.live.len() - need;
        for d in 0..x.len() {
            let h = if slack < FEW_CANDIDATES {
                self.q_hull_by_candidates(d, need, slack)
            } else {
                self.q_hull_by_sweep(d, need)
            };
            x[d] = x[d] & h;
            if x[d].is_empty() {
                x.set_empty();
                return;
            }
        }
    }

    /// The q-hull on dimension `d` by testing few candidates, in `O(n · slack)`. The hull's
    /// lower bound is the smallest lower end covered `need` times; a point covered `need`
    /// times has `need` lower ends at or below it, so it lies at or above the `need`-th
    /// smallest of them: only the `slack + 1` largest lower ends can be the bound (and the
    /// `slack + 1` smallest upper ends the upper bound).
    fn q_hull_by_candidates(&mut self, d: usize, need: usize, slack: usize) -> Interval {
        let covered = |copies: &[IntervalBox], live: &[usize], t: f64| {
            live.iter().filter(|&&i| copies[i][d].contains(t)).count() >= need
        };
        self.ends.clear();
        self.ends
            .extend(self.live.iter().map(|&i| self.copies[i][d].inf()));
        // The slack + 1 largest lower ends, ascending.
        let k = self.ends.len() - slack - 1;
        self.ends.select_nth_unstable_by(k, f64::total_cmp);
        self.ends[k..].sort_unstable_by(f64::total_cmp);
        let Some(lo) = self.ends[k..]
            .iter()
            .copied()
            .find(|&t| covered(&self.copies, &self.live, t))
        else {
            return Interval::EMPTY;
        };
        self.ends.clear();
        self.ends
            .extend(self.live.iter().map(|&i| self.copies[i][d].sup()));
        // The slack + 1 smallest upper ends, descending.
        self.ends.select_nth_unstable_by(slack, f64::total_cmp);
        self.ends[..=slack].sort_unstable_by(|a, b| b.total_cmp(a));
        let Some(hi) = self.ends[..=slack]
            .iter()
            .copied()
            .find(|&t| covered(&self.copies, &self.live, t))
        else {
            return Interval::EMPTY;
        };
        Interval::new(lo, hi)
    }

    /// The q-hull on dimension `d` by a sweep over the sorted ends, in `O(n log n)`.
    fn q_hull_by_sweep(&mut self, d: usize, need: usize) -> Interval {
        let ends = self.live.iter().map(|&i| self.copies[i][d]);
        q_hull_sweep(ends, need, &mut self.events)
    }
}

/// The hull of the points covered by at least `need` of the closed intervals `ends` (empty if
/// none is), by a sweep over their sorted ends; `events` is scratch.
pub(crate) fn q_hull_sweep(
    ends: impl Iterator<Item = Interval>,
    need: usize,
    events: &mut Vec<(f64, i32)>,
) -> Interval {
    let need = need as i32;
    events.clear();
    for i in ends {
        // Closed intervals: at equal abscissa, openings (+1) sort before closings.
        events.push((i.inf(), 1));
        events.push((i.sup(), -1));
    }
    events.sort_unstable_by(|p, q| p.0.total_cmp(&q.0).then(q.1.cmp(&p.1)));
    let (mut depth, mut lo, mut hi) = (0, f64::INFINITY, f64::NEG_INFINITY);
    for &(v, e) in events.iter() {
        if e > 0 {
            depth += 1;
            if depth >= need {
                lo = lo.min(v);
            }
        } else {
            if depth >= need {
                hi = hi.max(v);
            }
            depth -= 1;
        }
    }
    Interval::new(lo, hi)
}

impl Contractor for CtcQInter {
    fn contract(&mut self, x: &mut IntervalBox) {
        let m = self.parts.len();
        self.violated.iter_mut().for_each(|v| *v = false);
        if x.is_empty() {
            return;
        }
        debug_assert!(
            self.focus.is_empty() || x.is_subset(&self.focus_hull),
            "a focused CtcQInter called on a box outside its hull"
        );
        if self.copies.len() != m {
            self.copies.resize(m, x.clone());
        }
        let (mut v, mut whole) = (0, 0);
        for (k, ((c, part), bad)) in self
            .copies
            .iter_mut()
            .zip(self.parts.iter_mut())
            .zip(self.violated.iter_mut())
            .enumerate()
        {
            match self.focus.get(k) {
                // Its copy would be `x` itself: written below only if the subsets read it.
                Some(Decided::Holds) => {
                    whole += 1;
                    *bad = false;
                }
                Some(Decided::Violated) => *bad = true,
                _ => {
                    c.clone_from(x);
                    part.contract(c);
                    *bad = c.is_empty();
                }
            }
            v += usize::from(*bad);
            if v > self.q {
                // Too many violated: the box goes, whatever the parts not yet run say.
                x.set_empty();
                return;
            }
        }
        if self.q >= m {
            return; // every point may be an outlier of every part
        }
        let need = m - self.q;
        if whole >= need {
            return; // every point satisfies `need` parts: all of `x` is kept, as the hulls say
        }
        self.live.clear();
        self.live.extend((0..m).filter(|&i| !self.violated[i]));
        let subsets = Self::MAX_SUBSETS.min(Self::MAX_SUBSET_CONTRACTIONS / need);
        if binomial_at_most(self.live.len(), need, subsets) {
            for (k, _) in self
                .focus
                .iter()
                .enumerate()
                .filter(|(_, d)| **d == Decided::Holds)
            {
                self.copies[k].clone_from(x);
            }
            self.subset_hull(x, need);
        } else {
            // The parts holding on all of `x` cover each of its points: the others need
            // `whole` fewer (the same hull, from fewer ends).
            let focus = &self.focus;
            self.live
                .retain(|&i| focus.get(i).is_none_or(|d| *d != Decided::Holds));
            self.q_hull(x, need - whole);
        }
    }

    fn involves(&self, dim: usize) -> bool {
        self.parts.iter().any(|p| p.involves(dim))
    }
}

/// Below this slack (tolerated violations left, `q − v`) the per-dimension q-hull tests
/// candidates (`O(n · slack)`) instead of sorting all `2n` ends (`O(n log n)`).
const FEW_CANDIDATES: usize = 8;

/// True if `C(n, k) ≤ cap` (computed without overflow).
fn binomial_at_most(n: usize, k: usize, cap: usize) -> bool {
    let k = k.min(n - k);
    let mut c: usize = 1;
    for i in 0..k {
        // C(n, i + 1) = C(n, i) · (n − i) / (i + 1), exact at every step.
        c = c * (n - i) / (i + 1);
        if c > cap {
            return false;
        }
    }
    true
}
