//! [`CtcRelaxed`] against brute force: on a grid of points, every point that satisfies all
//! groups but at most `q` must survive the contraction and the paving, for every composition
//! of the full contractor, including `q = 1` with one or two groups and `q ≥ m`.

use proptest::prelude::*;
use setloc_ctc::*;
use setloc_interval::{Interval, IntervalBox};

/// A range measurement in the plane: `(x − a)² + (y − b)² ∈ [lo², hi²]` as one group, or a
/// bearing-like pair (two constraints in one group: a half-plane and a range).
#[derive(Clone, Debug)]
struct Group {
    a: f64,
    b: f64,
    lo: f64,
    hi: f64,
    /// Second constraint of the group: `x + y ≥ c` (None: a single range).
    half_plane: Option<f64>,
}

impl Group {
    fn constraints(&self) -> Vec<(Expr, Interval)> {
        let (x, y) = (Expr::var(0), Expr::var(1));
        let mut v = vec![(
            (&x - self.a).sqr() + (&y - self.b).sqr(),
            Interval::new(self.lo * self.lo, self.hi * self.hi),
        )];
        if let Some(c) = self.half_plane {
            v.push((&x + &y, Interval::new(c, f64::INFINITY)));
        }
        v
    }

    /// Whether `(px, py)` satisfies the group with a margin (points within the margin of a
    /// boundary are not counted either way: f64 evaluation cannot decide them).
    fn holds(&self, px: f64, py: f64) -> Option<bool> {
        let r2 = (px - self.a).powi(2) + (py - self.b).powi(2);
        let m = 1e-9;
        let (l2, h2) = (self.lo * self.lo, self.hi * self.hi);
        let mut ok = if r2 > l2 + m && r2 < h2 - m {
            Some(true)
        } else if r2 < l2 - m || r2 > h2 + m {
            Some(false)
        } else {
            None
        };
        if let Some(c) = self.half_plane {
            let s = px + py;
            let h = if s > c + m {
                Some(true)
            } else if s < c - m {
                Some(false)
            } else {
                None
            };
            ok = match (ok, h) {
                (Some(false), _) | (_, Some(false)) => Some(false),
                (Some(true), Some(true)) => Some(true),
                _ => None,
            };
        }
        ok
    }
}

fn group() -> impl Strategy<Value = Group> {
    (
        -3.0f64..3.0,
        -3.0f64..3.0,
        0.0f64..3.0,
        0.05f64..1.5,
        prop::option::weighted(0.3, -2.0f64..2.0),
    )
        .prop_map(|(a, b, lo, w, half_plane)| Group {
            a,
            b,
            lo,
            hi: lo + w,
            half_plane,
        })
}

/// The relaxed contractor of `groups` with the full contractor composed as `form` says.
fn relaxed(groups: &[Group], q: usize, form: usize) -> CtcRelaxed {
    let mut cs = Vec::new();
    let mut ranges = Vec::new();
    for g in groups {
        let start = cs.len();
        cs.extend(g.constraints());
        ranges.push(start..cs.len());
    }
    CtcRelaxed::new(&cs, ranges, 2, q, |cs, n| match form {
        0 => CtcTape::from(CtcHc4::new(cs, n)),
        1 => CtcHc4::new(cs, n) & CtcCentred::new(),
        _ => CtcHc4::new(cs, n) & CtcJoint::new(Combination::LinearPrograms),
    })
}

/// Grid points of `[-4, 4]²` that satisfy all groups but at most `q` (undecided ones left out).
fn feasible_points(groups: &[Group], q: usize, n: usize) -> Vec<[f64; 2]> {
    let m = groups.len();
    let mut out = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            let p = [
                -4.0 + 8.0 * i as f64 / n as f64,
                -4.0 + 8.0 * j as f64 / n as f64,
            ];
            let verdicts: Vec<Option<bool>> = groups.iter().map(|g| g.holds(p[0], p[1])).collect();
            if verdicts.iter().any(Option::is_none) {
                continue;
            }
            let satisfied = verdicts.iter().filter(|v| **v == Some(true)).count();
            if satisfied + q >= m {
                out.push(p);
            }
        }
    }
    out
}

fn whole() -> IntervalBox {
    IntervalBox::new(&[Interval::new(-4.0, 4.0), Interval::new(-4.0, 4.0)])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// One contraction of the whole box, and of small boxes around feasible points, keeps every
    /// feasible grid point.
    #[test]
    fn contraction_keeps_every_point_within_q_violations(
        groups in prop::collection::vec(group(), 1..=5),
        q_extra in 0usize..=6,
        form in 0usize..3,
    ) {
        let m = groups.len();
        let q = q_extra.min(m + 1);
        let pts = feasible_points(&groups, q, 40);
        let mut c = relaxed(&groups, q, form);
        let mut x = whole();
        c.contract(&mut x);
        for p in &pts {
            prop_assert!(x.contains(p), "q = {q} of m = {m}: {p:?} removed, box {x:?}");
            let mut small = IntervalBox::new(&[
                Interval::new(p[0] - 0.01, p[0] + 0.01),
                Interval::new(p[1] - 0.01, p[1] + 0.01),
            ]);
            c.contract(&mut small);
            prop_assert!(small.contains(p), "q = {q} of m = {m}: {p:?} removed from its own small box");
        }
        if q >= m {
            prop_assert_eq!(x, whole(), "q ≥ m: every point is kept");
        }
    }

    /// The paving keeps every feasible grid point.
    #[test]
    fn paving_keeps_every_point_within_q_violations(
        groups in prop::collection::vec(group(), 1..=4),
        q in 0usize..=2,
        form in 0usize..3,
    ) {
        let pts = feasible_points(&groups, q, 24);
        let mut c = relaxed(&groups, q, form);
        let sp = Paver::new(Eps::uniform(0.1, 2)).pave(&whole(), &mut c).unwrap();
        for p in &pts {
            prop_assert!(sp.contains(p), "q = {q}: {p:?} not in the paving ({} boxes)", sp.len());
        }
    }
}

/// `q = 1` with a single group keeps the whole box, and with two contradicting groups keeps
/// both (a published q-intersection returned the empty set here).
#[test]
fn q_one_with_few_groups() {
    let near = Group {
        a: -2.0,
        b: 0.0,
        lo: 0.0,
        hi: 0.5,
        half_plane: None,
    };
    let far = Group {
        a: 2.0,
        b: 0.0,
        lo: 0.0,
        hi: 0.5,
        half_plane: None,
    };
    let mut one = relaxed(std::slice::from_ref(&near), 1, 2);
    let mut x = whole();
    one.contract(&mut x);
    assert_eq!(x, whole());
    let pair = [near, far];
    let mut two = relaxed(&pair, 1, 2);
    let sp = Paver::new(Eps::uniform(0.05, 2))
        .pave(&whole(), &mut two)
        .unwrap();
    assert!(sp.contains(&[-2.0, 0.0]) && sp.contains(&[2.0, 0.0]));
    let h = sp.hull();
    assert!(h[0].inf() <= -2.49 && h[0].sup() >= 2.49, "{h:?}");
    // And q = 0: nothing satisfies both.
    let mut strict = relaxed(&pair, 0, 2);
    assert!(
        Paver::new(Eps::uniform(0.05, 2))
            .pave(&whole(), &mut strict)
            .unwrap()
            .is_empty()
    );
}

/// One outlier among four ranges: the q = 1 paving is the set of the three consistent ones
/// (same hull, to the paving's precision, as the intersection of those three alone), not the
/// union of every subset of three.
#[test]
fn one_outlier_costs_no_width() {
    let truth: [f64; 2] = [0.5, -0.3];
    let anchors: [[f64; 2]; 3] = [[-3.0, -3.0], [3.0, -3.0], [0.0, 3.0]];
    let mut groups: Vec<Group> = anchors
        .iter()
        .map(|&[a, b]| {
            let r = ((truth[0] - a).powi(2) + (truth[1] - b).powi(2)).sqrt();
            Group {
                a,
                b,
                lo: r - 0.05,
                hi: r + 0.05,
                half_plane: None,
            }
        })
        .collect();
    let honest = relaxed(&groups, 0, 2);
    // The outlier: a range to (-3, 3) of 1 m, far from the truth's 4.3 m.
    groups.push(Group {
        a: -3.0,
        b: 3.0,
        lo: 0.95,
        hi: 1.05,
        half_plane: None,
    });
    let robust = relaxed(&groups, 1, 2);
    let pave = |mut c: CtcRelaxed| {
        Paver::new(Eps::uniform(0.02, 2))
            .pave(&whole(), &mut c)
            .unwrap()
    };
    let (h, r) = (pave(honest), pave(robust));
    assert!(r.contains(&truth));
    let (hh, rh) = (h.hull(), r.hull());
    for d in 0..2 {
        assert!(
            rh[d].wid() <= hh[d].wid() + 0.05,
            "dimension {d}: robust {:?} against honest {:?}",
            rh[d],
            hh[d]
        );
    }
}
