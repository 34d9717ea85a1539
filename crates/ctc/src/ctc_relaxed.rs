//! [`CtcRelaxed`]: the q-relaxed intersection of groups of constraints compiled in one tape.

use crate::ctc_qinter::q_hull_sweep;
use crate::{Contractor, CtcHc4, CtcTape, Expr};
use setloc_interval::{Interval, IntervalBox};
use std::ops::Range;

/// Keeps the points that satisfy every group of constraints but at most `q` (a group is one
/// measurement: the constraints of one image point, one range); constraints in no group must
/// always hold.
///
/// Each box is contracted by every group alone (HC4 of the group's own small tape): a group that
/// empties its copy is violated by every point of the box. Then
/// * more than `q` violated groups: no point of the box satisfies all but `q`: empty;
/// * exactly `q`: every point that may be kept violates those `q`, so it satisfies all the
///   others, and the box is contracted by the full contractor (HC4, centred form, joint step:
///   whatever the caller composed) over all constraints but the violated groups' (their targets
///   set to ℝ for the call);
/// * fewer: per dimension, the hull of the points covered by at least `m − q` of the `m`
///   contracted copies (a point satisfying `m − q` groups lies in their copies).
///
/// As the paver's boxes shrink, the outliers are proved violated and the full contractor does
/// the work, as for a plain intersection; only boxes where the outliers are still undecided
/// pay for the per-group hull.
///
/// ```
/// use setloc_ctc::{Contractor, CtcHc4, CtcRelaxed, CtcTape, Expr};
/// use setloc_interval::{Interval, IntervalBox};
/// let x = Expr::var(0);
/// // Three measurements of x, one of them wrong: x ∈ [1, 1.1], x ∈ [1.05, 1.2], x ∈ [5, 6].
/// let cs = [
///     (x.clone(), Interval::new(1.0, 1.1)),
///     (x.clone(), Interval::new(1.05, 1.2)),
///     (x.clone(), Interval::new(5.0, 6.0)),
/// ];
/// let mut c = CtcRelaxed::new(&cs, vec![0..1, 1..2, 2..3], 1, 1, |cs, n| {
///     CtcTape::from(CtcHc4::new(cs, n))
/// });
/// let mut b = IntervalBox::new(&[Interval::new(0.0, 10.0)]);
/// c.contract(&mut b);
/// // All but one hold exactly on [1.05, 1.1] (the first two).
/// assert_eq!(b[0], Interval::new(1.05, 1.1));
/// ```
#[derive(Clone, Debug)]
pub struct CtcRelaxed {
    full: CtcTape,
    targets: Vec<Interval>,
    groups: Vec<Range<usize>>,
    parts: Vec<CtcHc4>,
    /// Whether each group's targets are currently set in `full` (false: set to ℝ).
    active: Vec<bool>,
    /// Whether some constraint belongs to no group.
    hard: bool,
    q: usize,
    copies: Vec<IntervalBox>,
    violated: Vec<bool>,
    events: Vec<(f64, i32)>,
}

impl CtcRelaxed {
    /// The relaxed intersection of `constraints` over `n_vars` dimensions, in `groups` (ranges
    /// of constraint indices, disjoint), tolerating `q` violated groups. `full` composes the
    /// contractor of all constraints (e.g. `|cs, n| CtcHc4::new(cs, n) & CtcCentred::new()`).
    ///
    /// # Panics
    /// If a group reaches past the constraints or two groups overlap (a programming error).
    pub fn new(
        constraints: &[(Expr, Interval)],
        groups: Vec<Range<usize>>,
        n_vars: usize,
        q: usize,
        full: impl FnOnce(&[(Expr, Interval)], usize) -> CtcTape,
    ) -> Self {
        let mut owner = vec![false; constraints.len()];
        for g in &groups {
            for i in g.clone() {
                assert!(!owner[i], "constraint {i} is in two groups");
                owner[i] = true;
            }
        }
        let parts = groups
            .iter()
            .map(|g| CtcHc4::new(&constraints[g.clone()], n_vars))
            .collect();
        let m = groups.len();
        CtcRelaxed {
            full: full(constraints, n_vars),
            targets: constraints.iter().map(|&(_, y)| y).collect(),
            active: vec![true; m],
            hard: owner.iter().any(|&o| !o),
            groups,
            parts,
            q,
            copies: Vec::new(),
            violated: vec![false; m],
            events: Vec::new(),
        }
    }

    /// The number of groups (measurements).
    pub fn n_groups(&self) -> usize {
        self.groups.len()
    }

    /// The number of violated groups tolerated.
    pub fn max_violated(&self) -> usize {
        self.q
    }

    /// Tolerates `q` violated groups from now on: a search over q (GOMNE) compiles the tapes
    /// once and clones the contractor per q.
    pub fn set_max_violated(&mut self, q: usize) {
        self.q = q;
    }

    /// The full contractor over all constraints, every group binding: the plain
    /// intersection, which is `q = 0` without the per-group tests.
    pub fn full(&self) -> CtcTape {
        let mut full = self.full.clone();
        for (g, &on) in self.active.iter().enumerate() {
            if !on {
                for i in self.groups[g].clone() {
                    full.set_target(i, self.targets[i]);
                }
            }
        }
        full
    }

    /// Sets whether group `g`'s constraints bind in the full contractor.
    fn set_active(&mut self, g: usize, on: bool) {
        if self.active[g] != on {
            for i in self.groups[g].clone() {
                self.full.set_target(
                    i,
                    if on {
                        self.targets[i]
                    } else {
                        Interval::ENTIRE
                    },
                );
            }
            self.active[g] = on;
        }
    }

    /// The full contractor over the groups not marked violated (and the hard constraints).
    fn contract_full(&mut self, x: &mut IntervalBox) {
        for g in 0..self.groups.len() {
            self.set_active(g, !self.violated[g]);
        }
        self.full.contract(x);
    }

    /// Per dimension, the hull of the points covered by at least `need` of the non-empty
    /// copies.
    fn q_hull(&mut self, x: &mut IntervalBox, need: usize) {
        for d in 0..x.len() {
            let ends = self.copies.iter().filter(|c| !c.is_empty()).map(|c| c[d]);
            x[d] = x[d] & q_hull_sweep(ends, need, &mut self.events);
            if x[d].is_empty() {
                x.set_empty();
                return;
            }
        }
    }
}

impl Contractor for CtcRelaxed {
    fn contract(&mut self, x: &mut IntervalBox) {
        if x.is_empty() {
            return;
        }
        let m = self.groups.len();
        if self.q >= m {
            // Every group may be violated: only the hard constraints bind.
            if self.hard {
                self.violated.fill(true);
                self.contract_full(x);
            }
            return;
        }
        self.copies.resize_with(m, IntervalBox::default);
        let mut violated = 0;
        for (g, part) in self.parts.iter_mut().enumerate() {
            self.copies[g].clone_from(x);
            part.contract(&mut self.copies[g]);
            self.violated[g] = self.copies[g].is_empty();
            violated += usize::from(self.violated[g]);
        }
        if violated > self.q {
            x.set_empty();
        } else if violated == self.q {
            self.contract_full(x);
        } else {
            self.q_hull(x, m - self.q);
            if self.hard && !x.is_empty() {
                self.violated.fill(true);
                self.contract_full(x);
            }
        }
    }

    fn involves(&self, dim: usize) -> bool {
        self.full.involves(dim)
    }
}
