//! The inner test [`Contractor::holds_everywhere`] of [`CtcDist`], and [`CtcQInter::focus`]
//! which relies on it.
//!
//! * Soundness of the inner test: where it says the constraint holds on a whole box, every
//!   sampled point of the box (corners included) has some value of the constants (a neighbour
//!   box, a height interval) at a distance inside the band.
//! * It is not vacuous: a box well inside a thick band passes, a box across an edge does not.
//! * A focused relaxed intersection gives the unfocused result bit for bit, on random boxes
//!   inside the focus hull.

use setloc_ctc::{Contractor, CtcDist, CtcQInter, Term};
use setloc_interval::{Interval, IntervalBox};
use setloc_testkit::XorShift64;

/// `‖(x, y, z) − b‖ ∈ d` with `(x, y)` the box dimensions, `z` and `b` constants.
fn dist3(z: Interval, b: [Interval; 3], d: Interval) -> CtcDist<3> {
    CtcDist::new(
        [Term::Dim(0), Term::Dim(1), Term::Const(z)],
        [Term::Const(b[0]), Term::Const(b[1]), Term::Const(b[2])],
        Term::Const(d),
    )
}

fn random_interval(g: &mut XorShift64, lo: f64, hi: f64, wmax: f64) -> Interval {
    let a = g.uniform(lo, hi);
    let w = g.uniform(0.0, wmax);
    Interval::new(a - w / 2.0, a + w / 2.0)
}

/// The nearest and farthest distance from `(px, py, z)`, `z ∈ zs`, to a point of `b`.
fn reach(px: f64, py: f64, zs: Interval, b: &[Interval; 3]) -> (f64, f64) {
    let gap = |v: f64, i: Interval| (i.inf() - v).max(v - i.sup()).max(0.0);
    let far = |v: f64, i: Interval| (v - i.inf()).abs().max((v - i.sup()).abs());
    // z is free in zs: nearest over the two intervals, farthest over the ends of zs.
    let gz = (b[2].inf() - zs.sup()).max(zs.inf() - b[2].sup()).max(0.0);
    let fz = far(zs.inf(), b[2]).max(far(zs.sup(), b[2]));
    let near = (gap(px, b[0]).powi(2) + gap(py, b[1]).powi(2) + gz * gz).sqrt();
    let farthest = (far(px, b[0]).powi(2) + far(py, b[1]).powi(2) + fz * fz).sqrt();
    (near, farthest)
}

#[test]
fn where_the_inner_test_holds_every_point_of_the_box_satisfies_the_constraint() {
    let mut g = XorShift64::new(7);
    let (mut passed, mut cases) = (0, 0);
    for _ in 0..20_000 {
        let x = IntervalBox::new(&[
            random_interval(&mut g, -1.0, 1.0, 0.3),
            random_interval(&mut g, -1.0, 1.0, 0.3),
        ]);
        let z = random_interval(&mut g, 0.5, 1.5, 0.2);
        let b = [
            random_interval(&mut g, -3.0, 3.0, 0.5),
            random_interval(&mut g, -3.0, 3.0, 0.5),
            random_interval(&mut g, 0.5, 1.5, 0.2),
        ];
        // A band around the distance of the box's centre, of random thickness.
        let (c, _) = reach(x[0].mid(), x[1].mid(), z, &b);
        let d = Interval::new(
            c - g.uniform(0.0, 1.0),
            c + g.uniform(0.0, 1.0) + g.uniform(0.0, 0.5),
        );
        let ctc = dist3(z, b, d);
        cases += 1;
        if !ctc.holds_everywhere(&x) {
            continue;
        }
        passed += 1;
        for k in 0..25 {
            let (px, py) = if k < 4 {
                let (i, j) = (k & 1, k >> 1);
                ([x[0].inf(), x[0].sup()][i], [x[1].inf(), x[1].sup()][j])
            } else {
                (
                    g.uniform(x[0].inf(), x[0].sup()),
                    g.uniform(x[1].inf(), x[1].sup()),
                )
            };
            let (near, far) = reach(px, py, z, &b);
            assert!(
                near <= d.sup() + 1e-12 && far >= d.inf() - 1e-12,
                "inner test passed on {x:?} but ({px}, {py}) reaches [{near}, {far}], band {d:?}"
            );
        }
    }
    // Not vacuous: a good share of the random cases are decided inside.
    assert!(passed * 10 > cases, "{passed} of {cases} passed");
}

/// The other two kinds of axis: `x0 − x2` (a box dimension on both sides) and `c − x1` (a
/// constant minus a dimension). Where the inner test passes, every sampled point of the box
/// has some value of the constant at a distance inside the band.
#[test]
fn the_inner_test_holds_with_dimensions_on_either_side_of_an_axis() {
    let mut g = XorShift64::new(13);
    let (mut passed, mut cases) = (0, 0);
    for _ in 0..20_000 {
        let x = IntervalBox::new(&[
            random_interval(&mut g, -1.0, 1.0, 0.3),
            random_interval(&mut g, -1.0, 1.0, 0.3),
            random_interval(&mut g, -3.0, 3.0, 0.3),
        ]);
        let c = random_interval(&mut g, -3.0, 3.0, 0.5);
        // The nearest and farthest distance at a point, over the values of c.
        let reach = |p: [f64; 3]| {
            let v0 = p[0] - p[2];
            let (lo, hi) = (c.inf() - p[1], c.sup() - p[1]);
            let gap = lo.max(-hi).max(0.0);
            let far = lo.abs().max(hi.abs());
            ((v0 * v0 + gap * gap).sqrt(), (v0 * v0 + far * far).sqrt())
        };
        let (centre, _) = reach([x[0].mid(), x[1].mid(), x[2].mid()]);
        let d = Interval::new(
            centre - g.uniform(0.0, 1.0),
            centre + g.uniform(0.0, 1.0) + g.uniform(0.0, 0.5),
        );
        let ctc = CtcDist::new(
            [Term::Dim(0), Term::Const(c)],
            [Term::Dim(2), Term::Dim(1)],
            Term::Const(d),
        );
        cases += 1;
        if !ctc.holds_everywhere(&x) {
            continue;
        }
        passed += 1;
        for k in 0..33 {
            let p: [f64; 3] = std::array::from_fn(|i| {
                if k < 8 {
                    [x[i].inf(), x[i].sup()][(k >> i) & 1]
                } else {
                    g.uniform(x[i].inf(), x[i].sup())
                }
            });
            let (near, far) = reach(p);
            assert!(
                near <= d.sup() + 1e-12 && far >= d.inf() - 1e-12,
                "inner test passed on {x:?} but {p:?} reaches [{near}, {far}], band {d:?}"
            );
        }
    }
    assert!(passed * 10 > cases, "{passed} of {cases} passed");
}

#[test]
fn a_box_deep_in_a_thick_band_passes_and_one_across_its_edge_does_not() {
    let z = Interval::new(0.9, 1.1);
    let b = [
        Interval::new(2.9, 3.1),
        Interval::new(-0.1, 0.1),
        Interval::new(0.95, 1.05),
    ];
    let inside = IntervalBox::new(&[Interval::new(-0.05, 0.05), Interval::new(-0.05, 0.05)]);
    // Distances from the box to the neighbour's box: about 2.8 to 3.2.
    assert!(dist3(z, b, Interval::new(2.5, 3.5)).holds_everywhere(&inside));
    // A band that the side of the box away from the neighbour reaches (3.16 m at most from
    // x = -0.05) but the near side does not (3.06 m at most from x = 0.05).
    assert!(!dist3(z, b, Interval::new(3.13, 3.5)).holds_everywhere(&inside));
    assert!(dist3(z, b, Interval::new(3.0, 3.5)).holds_everywhere(&inside));
    // With a neighbour box thicker than the band, every point still reaches the band.
    let wide = [Interval::new(2.0, 4.0), b[1], b[2]];
    assert!(dist3(z, wide, Interval::new(2.95, 3.0)).holds_everywhere(&inside));
    // An unbounded band (only a lower or an upper bound) and an empty one.
    assert!(dist3(z, b, Interval::new(1.0, f64::INFINITY)).holds_everywhere(&inside));
    assert!(!dist3(z, b, Interval::new(3.3, f64::INFINITY)).holds_everywhere(&inside));
    assert!(!dist3(z, b, Interval::EMPTY).holds_everywhere(&inside));
    // A distance that is itself a box dimension is not decided.
    let d_dim = CtcDist::new(
        [Term::Dim(0), Term::Dim(1)],
        [Term::Const(b[0]), Term::Const(b[1])],
        Term::Dim(2),
    );
    let x3 = IntervalBox::new(&[inside[0], inside[1], Interval::new(0.0, 10.0)]);
    assert!(!d_dim.holds_everywhere(&x3));
}

#[test]
fn a_focused_relaxed_intersection_gives_the_unfocused_result() {
    let mut g = XorShift64::new(11);
    let (mut decided, mut with_holds) = (0, 0);
    for case in 0..1200 {
        // Up to 22 parts and 11 tolerated: the subset hulls, and both per-dimension q-hulls
        // (few candidates, and the sweep).
        let m = 3 + case % 20;
        let q = case % 12;
        let z = Interval::new(0.95, 1.05);
        let dists: Vec<CtcDist<3>> = (0..m)
            .map(|_| {
                let b = [
                    random_interval(&mut g, -3.0, 3.0, 0.3),
                    random_interval(&mut g, -3.0, 3.0, 0.3),
                    Interval::new(0.9, 1.1),
                ];
                let r = g.uniform(0.5, 4.0);
                dist3(z, b, Interval::new(r, r + g.uniform(0.05, 1.0)))
            })
            .collect();
        let parts: Vec<Box<dyn Contractor + Send>> = dists
            .iter()
            .map(|d| Box::new(d.clone()) as Box<dyn Contractor + Send>)
            .collect();
        let mut focused = CtcQInter::new(parts, q);
        let hull = IntervalBox::new(&[
            random_interval(&mut g, -1.0, 1.0, 0.4),
            random_interval(&mut g, -1.0, 1.0, 0.4),
        ]);
        let open = focused.focus(&hull);
        // The focused paths run only where a part holds on the hull and q < m (with q >= m
        // the box is returned whole before any part is asked).
        if q < m && dists.iter().any(|d| d.holds_everywhere(&hull)) {
            with_holds += 1;
        }
        for _ in 0..20 {
            let inner = |g: &mut XorShift64, i: Interval| {
                let (a, b) = (g.uniform(i.inf(), i.sup()), g.uniform(i.inf(), i.sup()));
                Interval::new(a.min(b), a.max(b))
            };
            let x = IntervalBox::new(&[inner(&mut g, hull[0]), inner(&mut g, hull[1])]);
            let mut a = x.clone();
            focused.contract(&mut a);
            let flags_focused = focused.last_violated().to_vec();
            focused.unfocus();
            let mut b = x.clone();
            focused.contract(&mut b);
            assert_eq!(a, b, "case {case}: focused {a:?}, unfocused {b:?}");
            if !b.is_empty() {
                assert_eq!(flags_focused, focused.last_violated(), "case {case}");
            }
            if !open {
                assert!(a.is_empty(), "case {case}: focus said every box goes");
            }
            decided += usize::from(a == x && !x.is_empty());
            focused.focus(&hull);
        }
    }
    assert!(decided > 0, "no box was kept whole");
    assert!(
        with_holds > 300,
        "only {with_holds} cases decide a part as holding with q < m"
    );
}
