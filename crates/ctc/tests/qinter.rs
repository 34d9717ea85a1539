//! [`CtcQInter`] against brute force: small random 1-D and 2-D problems with 1 to 5 parts
//! (boxes and distances), every q from 0 to m + 1, checked on a fine grid of points.
//!
//! * Soundness: every grid point satisfying at least `m − q` parts survives.
//! * The violated flags: a part flagged violated has no satisfying grid point.
//! * Tightness where it can be exact: with interval parts in 1-D the result is the exact
//!   q-hull (the hull of the points covered by `m − q` intervals).

use setloc_ctc::{Contractor, CtcDist, CtcHc4, CtcQInter, Expr, Term};
use setloc_interval::{Interval, IntervalBox};
use setloc_testkit::XorShift64;

/// One constraint, as a contractor and as a point test.
#[derive(Clone, Debug)]
enum Part {
    /// The point lies in the box.
    InBox(Vec<Interval>),
    /// The point's distance to `centre` lies in `d`.
    Dist { centre: Vec<f64>, d: Interval },
}

impl Part {
    fn contractor(&self) -> Box<dyn Contractor + Send> {
        match self {
            Part::InBox(b) => {
                let cs: Vec<(Expr, Interval)> = b
                    .iter()
                    .enumerate()
                    .map(|(k, &i)| (Expr::var(k), i))
                    .collect();
                Box::new(CtcHc4::new(&cs, b.len()))
            }
            Part::Dist { centre, d } => {
                let d = Term::Const(*d);
                match centre.len() {
                    1 => Box::new(CtcDist::new(
                        [Term::Dim(0)],
                        [Term::Const(Interval::point(centre[0]))],
                        d,
                    )),
                    _ => Box::new(CtcDist::new(
                        [Term::Dim(0), Term::Dim(1)],
                        [
                            Term::Const(Interval::point(centre[0])),
                            Term::Const(Interval::point(centre[1])),
                        ],
                        d,
                    )),
                }
            }
        }
    }

    /// True only if `p` certainly satisfies the constraint (a point within rounding distance
    /// of a distance bound counts as not satisfying: the soundness check then asks less).
    fn holds(&self, p: &[f64]) -> bool {
        match self {
            Part::InBox(b) => b.iter().zip(p).all(|(i, &x)| i.contains(x)),
            Part::Dist { centre, d } => {
                let r = centre
                    .iter()
                    .zip(p)
                    .map(|(c, x)| (x - c) * (x - c))
                    .sum::<f64>()
                    .sqrt();
                d.inf() + 1e-9 <= r && r <= d.sup() - 1e-9
            }
        }
    }

    /// True if some point of `p`'s neighbourhood may satisfy the constraint (the violated
    /// check's conservative side).
    fn may_hold(&self, p: &[f64]) -> bool {
        match self {
            Part::InBox(b) => b.iter().zip(p).all(|(i, &x)| i.contains(x)),
            Part::Dist { centre, d } => {
                let r = centre
                    .iter()
                    .zip(p)
                    .map(|(c, x)| (x - c) * (x - c))
                    .sum::<f64>()
                    .sqrt();
                d.inf() - 1e-9 <= r && r <= d.sup() + 1e-9
            }
        }
    }
}

fn random_interval(g: &mut XorShift64, lo: f64, hi: f64) -> Interval {
    let a = g.uniform(lo, hi);
    let w = g.uniform(0.0, (hi - lo) * 0.6);
    Interval::new(a - w / 2.0, a + w / 2.0)
}

fn random_part(g: &mut XorShift64, dims: usize, intervals_only: bool) -> Part {
    if intervals_only || g.unit() < 0.5 {
        Part::InBox((0..dims).map(|_| random_interval(g, -1.5, 1.5)).collect())
    } else {
        let centre: Vec<f64> = (0..dims).map(|_| g.uniform(-2.0, 2.0)).collect();
        let r = g.uniform(0.0, 2.5);
        Part::Dist {
            centre,
            d: Interval::new(r, r + g.uniform(0.0, 0.8)),
        }
    }
}

/// The grid of `n` points per dimension over `x`, bounds included.
fn grid(x: &IntervalBox, n: usize) -> Vec<Vec<f64>> {
    let axis = |i: Interval| -> Vec<f64> {
        (0..n)
            .map(|k| i.inf() + (i.sup() - i.inf()) * k as f64 / (n - 1) as f64)
            .map(|v| v.clamp(i.inf(), i.sup()))
            .collect()
    };
    match x.len() {
        1 => axis(x[0]).into_iter().map(|a| vec![a]).collect(),
        _ => {
            let (ax, ay) = (axis(x[0]), axis(x[1]));
            ax.iter()
                .flat_map(|&a| ay.iter().map(move |&b| vec![a, b]))
                .collect()
        }
    }
}

/// Runs every q from 0 to m + 1 on one problem; checks soundness and the flags. Returns the
/// number of (q, point) pairs where a kept point was actually checked.
fn check_case(parts: &[Part], x: &IntervalBox, n: usize, what: &str) -> usize {
    let m = parts.len();
    let points = grid(x, n);
    let holds: Vec<usize> = points
        .iter()
        .map(|p| parts.iter().filter(|c| c.holds(p)).count())
        .collect();
    let mut checked = 0;
    for q in 0..=m + 1 {
        let mut c = CtcQInter::new(parts.iter().map(Part::contractor).collect(), q);
        let mut y = x.clone();
        c.contract(&mut y);
        if q >= m {
            assert_eq!(y, *x, "{what}, q = {q} >= m = {m}: the box must not change");
        }
        for (p, &h) in points.iter().zip(&holds) {
            if h + q >= m {
                checked += 1;
                assert!(
                    y.contains(p),
                    "{what}, q = {q}: {p:?} satisfies {h} of {m} parts but was removed: {x:?} -> {y:?}"
                );
            }
        }
        assert_eq!(c.last_violated().len(), m);
        assert_eq!(
            c.violated_count(),
            c.last_violated().iter().filter(|&&v| v).count()
        );
        for (k, _) in c.last_violated().iter().enumerate().filter(|(_, v)| **v) {
            assert!(
                !points.iter().any(|p| parts[k].may_hold(p)),
                "{what}, q = {q}: part {k} ({:?}) flagged violated but holds on the grid",
                parts[k]
            );
        }
    }
    checked
}

#[test]
fn one_dimensional_cases_keep_every_point_of_enough_parts() {
    let mut g = XorShift64::new(0x9e37_79b9_7f4a_7c15);
    let mut checked = 0;
    for case in 0..400 {
        let m = 1 + case % 5;
        let parts: Vec<Part> = (0..m).map(|_| random_part(&mut g, 1, false)).collect();
        let x = IntervalBox::new(&[random_interval(&mut g, -1.0, 1.0) + Interval::new(-0.5, 0.5)]);
        checked += check_case(&parts, &x, 2001, &format!("1-D case {case} {parts:?}"));
    }
    assert!(checked > 100_000, "too few kept points checked: {checked}");
}

#[test]
fn two_dimensional_cases_keep_every_point_of_enough_parts() {
    let mut g = XorShift64::new(0x2545_f491_4f6c_dd1d);
    let mut checked = 0;
    for case in 0..180 {
        // Mostly 1 to 5 parts; a few of 10 for the per-dimension path.
        let m = if case % 6 == 5 { 10 } else { 1 + case % 5 };
        let parts: Vec<Part> = (0..m).map(|_| random_part(&mut g, 2, false)).collect();
        let x = IntervalBox::new(&[
            random_interval(&mut g, -1.0, 1.0) + Interval::new(-0.5, 0.5),
            random_interval(&mut g, -1.0, 1.0) + Interval::new(-0.5, 0.5),
        ]);
        checked += check_case(&parts, &x, 121, &format!("2-D case {case} {parts:?}"));
    }
    assert!(checked > 100_000, "too few kept points checked: {checked}");
}

/// The exact q-hull of interval parts over `x`: the hull of the points covered by at least
/// `m − q` of them. The covered set is a union of closed intervals whose ends are ends of the
/// parts or of `x`, so its hull is found among those ends.
fn exact_q_hull(parts: &[Interval], x: Interval, q: usize) -> Interval {
    let need = parts.len().saturating_sub(q);
    let ends = parts
        .iter()
        .flat_map(|i| [i.inf(), i.sup()])
        .chain([x.inf(), x.sup()])
        .filter(|&v| x.contains(v));
    let covered: Vec<f64> = ends
        .filter(|&v| parts.iter().filter(|i| i.contains(v)).count() >= need)
        .collect();
    let lo = covered.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = covered.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Interval::new(lo, hi)
}

#[test]
fn interval_parts_give_the_exact_q_hull() {
    let mut g = XorShift64::new(0x0123_4567_89ab_cdef);
    let mut nonempty = 0;
    // Up to 12 parts: the many-subset cases (C(m, m − q) > MAX_SUBSETS) take the
    // per-dimension path, exact too in 1-D.
    let mut per_dimension = 0;
    for case in 0..2000 {
        let m = 1 + case % 12;
        let parts: Vec<Interval> = (0..m).map(|_| random_interval(&mut g, -1.5, 1.5)).collect();
        let x = random_interval(&mut g, -1.0, 1.0) + Interval::new(-0.5, 0.5);
        for q in 0..=m + 1 {
            let mut c = CtcQInter::new(
                parts
                    .iter()
                    .map(|&i| Part::InBox(vec![i]).contractor())
                    .collect(),
                q,
            );
            let mut y = IntervalBox::new(&[x]);
            c.contract(&mut y);
            let want = exact_q_hull(&parts, x, q);
            per_dimension += usize::from(q < m && binomial(m, m - q) > CtcQInter::MAX_SUBSETS);
            nonempty += usize::from(!want.is_empty());
            assert!(
                y[0] == want || (y.is_empty() && want.is_empty()),
                "case {case}, q = {q}, parts {parts:?}, x {x:?}: {:?}, exact q-hull {want:?}",
                y[0]
            );
        }
    }
    assert!(nonempty > 1000, "too few non-empty q-hulls: {nonempty}");
    assert!(
        per_dimension > 100,
        "per-dimension path too rare: {per_dimension}"
    );
}

fn binomial(n: usize, k: usize) -> usize {
    (0..k).fold(1, |c, i| c * (n - i) / (i + 1))
}

/// q = 1 with one or two constraints (a published q-intersection once returned empty there):
/// one part violated is tolerated, two disjoint parts give the hull of both.
#[test]
fn q_one_with_few_constraints() {
    let b = |lo: f64, hi: f64| Part::InBox(vec![Interval::new(lo, hi), Interval::new(lo, hi)]);
    let x = IntervalBox::new(&[Interval::new(0.0, 10.0), Interval::new(0.0, 10.0)]);

    // m = 1, violated: the box stays (q >= m), and the flag says it.
    let mut one = CtcQInter::new(vec![b(20.0, 21.0).contractor()], 1);
    let mut y = x.clone();
    one.contract(&mut y);
    assert_eq!(y, x);
    assert_eq!(one.last_violated(), &[true]);

    // m = 2, disjoint: each point of either part satisfies one of two.
    let mut two = CtcQInter::new(vec![b(1.0, 2.0).contractor(), b(5.0, 6.0).contractor()], 1);
    let mut y = x.clone();
    two.contract(&mut y);
    assert_eq!(y, IntervalBox::new(&[Interval::new(1.0, 6.0); 2]));
    assert_eq!(two.violated_count(), 0);

    // m = 2, one violated: exactly q, so the result is the other part.
    let mut two = CtcQInter::new(
        vec![b(1.0, 2.0).contractor(), b(50.0, 60.0).contractor()],
        1,
    );
    let mut y = x.clone();
    two.contract(&mut y);
    assert_eq!(y, IntervalBox::new(&[Interval::new(1.0, 2.0); 2]));
    assert_eq!(two.last_violated(), &[false, true]);

    // Both violated: more than q, empty.
    let mut two = CtcQInter::new(
        vec![b(-5.0, -4.0).contractor(), b(50.0, 60.0).contractor()],
        1,
    );
    let mut y = x.clone();
    two.contract(&mut y);
    assert!(y.is_empty());
    assert_eq!(two.violated_count(), 2);
}

/// With exactly q parts violated, the others are all satisfied: the result is their
/// intersection contracted again by each, much tighter than the per-dimension q-hull. Two
/// rings crossing near (1, 0) and a violated box: q = 1 keeps only the crossing, while the
/// per-dimension 2-of-3 hull of the copies would be the hull of both rings' contractions.
#[test]
fn exactly_q_violated_intersects_the_others() {
    let ring = |cx: f64, r: f64| Part::Dist {
        centre: vec![cx, 0.0],
        d: Interval::new(r, r + 0.01),
    };
    let parts = [
        ring(0.0, 1.0),
        ring(2.0, 1.0),
        Part::InBox(vec![Interval::new(30.0, 31.0); 2]),
    ];
    let x = IntervalBox::new(&[Interval::new(-3.0, 3.0), Interval::new(-0.2, 0.2)]);
    let mut c = CtcQInter::new(parts.iter().map(Part::contractor).collect(), 1);
    let mut y = x.clone();
    c.contract(&mut y);
    assert_eq!(c.last_violated(), &[false, false, true]);
    assert!(y.contains(&[1.0, 0.0]), "{y:?}");
    assert!(
        y[0].wid() < 0.1,
        "x should be pinned near 1 by both rings: {y:?}"
    );
    // With q = 2 one ring suffices: the hull of both rings, wider.
    c.set_q(2);
    let mut z = x.clone();
    c.contract(&mut z);
    assert!(z.contains(&[1.0, 0.0]) && y.is_subset(&z));
}

/// Box parts in 2-D: the result is the exact q-intersection of the boxes (the hull of the
/// intersections of `m − q` of them), not the per-dimension hull. Three boxes overlapping two
/// by two in x or in y, but no two of them anywhere: keeping 2 of 3 leaves nothing, while the
/// per-dimension hull would keep the unit square.
#[test]
fn box_parts_give_the_exact_q_intersection() {
    let b = |x: (f64, f64), y: (f64, f64)| {
        Part::InBox(vec![Interval::new(x.0, x.1), Interval::new(y.0, y.1)]).contractor()
    };
    let x = IntervalBox::new(&[Interval::new(-10.0, 10.0); 2]);
    let mut c = CtcQInter::new(
        vec![
            b((0.0, 1.0), (0.0, 1.0)),
            b((0.0, 1.0), (5.0, 6.0)),
            b((5.0, 6.0), (0.0, 1.0)),
        ],
        1,
    );
    let mut y = x.clone();
    c.contract(&mut y);
    assert!(
        y.is_empty(),
        "no point lies in two of the three boxes: {y:?}"
    );

    // Random boxes: the result equals the hull of the (m − q)-wise intersections.
    let mut g = XorShift64::new(0x5851_f42d_4c95_7f2d);
    for case in 0..500 {
        let m = 1 + case % 5;
        let boxes: Vec<[Interval; 2]> = (0..m)
            .map(|_| {
                [
                    random_interval(&mut g, -1.5, 1.5),
                    random_interval(&mut g, -1.5, 1.5),
                ]
            })
            .collect();
        for q in 0..m {
            let mut c = CtcQInter::new(
                boxes
                    .iter()
                    .map(|b| Part::InBox(b.to_vec()).contractor())
                    .collect(),
                q,
            );
            let mut y = x.clone();
            c.contract(&mut y);
            let mut want = x.clone();
            want.set_empty();
            for mask in 0u32..1 << m {
                if mask.count_ones() as usize != m - q {
                    continue;
                }
                let mut i = x.clone();
                for (_, b) in boxes.iter().enumerate().filter(|(k, _)| mask >> k & 1 == 1) {
                    i.intersect_with(&IntervalBox::new(b));
                }
                if !i.is_empty() {
                    want.hull_with(&i);
                }
            }
            assert!(
                y == want || (y.is_empty() && want.is_empty()),
                "case {case}, q = {q}, {boxes:?}: {y:?}, exact {want:?}"
            );
        }
    }
}
