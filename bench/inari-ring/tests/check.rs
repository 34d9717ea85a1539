//! The inari HC4 keeps known feasible points and matches setloc's `CtcHc4` (within an ulp).

use inari::Interval;
use inari_ring::{BOX, Box2, hc4_ring};
use setloc_ctc::{Contractor, CtcHc4, Expr};
use setloc_interval::{Interval as SInterval, IntervalBox};

fn inari_hc4(b: Box2) -> Box2 {
    let mut b = b;
    hc4_ring(&mut b);
    b
}

/// setloc's tape on the same box, as `(inf, sup)` pairs (`None` if empty).
fn setloc_hc4(b: Box2) -> Option<[(f64, f64); 2]> {
    let (x, y) = (Expr::var(0), Expr::var(1));
    let mut ctc = CtcHc4::new(&[(x.sqr() + y.sqr(), SInterval::new(1.0, 1.01))], 2);
    let mut sb = IntervalBox::new(&[
        SInterval::new(b[0].inf(), b[0].sup()),
        SInterval::new(b[1].inf(), b[1].sup()),
    ]);
    ctc.contract(&mut sb);
    (!sb.is_empty()).then(|| [(sb[0].inf(), sb[0].sup()), (sb[1].inf(), sb[1].sup())])
}

fn within_ulp(a: f64, b: f64) -> bool {
    a.next_down() <= b && b <= a.next_up()
}

fn assert_same(b: Box2) {
    let ours = inari_hc4(b);
    match setloc_hc4(b) {
        None => assert!(
            ours.iter().all(|c| c.is_empty()),
            "setloc: empty, inari: {ours:?}"
        ),
        Some(theirs) => {
            for (i, (c, (lo, hi))) in ours.iter().zip(theirs).enumerate() {
                assert!(
                    within_ulp(c.inf(), lo) && within_ulp(c.sup(), hi),
                    "component {i}: inari {c:?}, setloc [{lo:e}, {hi:e}]"
                );
            }
        }
    }
}

#[test]
fn keeps_feasible_points() {
    let out = inari_hc4(BOX);
    let [x, y] = out.map(|c| (c.inf(), c.sup()));
    println!("inari HC4 on the benchmark box: x = {x:?}, y = {y:?}");
    for (x, y) in [
        (1.002, 0.0),
        (0.98, 0.2),
        (0.99, 0.15),
        (0.955, 0.3),
        (0.98, -0.2),
        (1.0045, 0.0),
    ] {
        let s = x * x + y * y;
        assert!(
            (1.0 + 1e-9..=1.01 - 1e-9).contains(&s),
            "({x}, {y}) is not well inside"
        );
        assert!(BOX[0].contains(x) && BOX[1].contains(y));
        assert!(
            out[0].contains(x) && out[1].contains(y),
            "({x}, {y}) lost: {out:?}"
        );
    }
    // The box really contracts: x ⊆ [√0.91, √1.01] (y cannot shrink here).
    assert!(out[0].inf() > 0.95 && out[0].sup() < 1.006, "{out:?}");
}

#[test]
fn matches_setloc_on_the_benchmark_box() {
    assert_same(BOX);
}

#[test]
fn matches_setloc_elsewhere() {
    let iv = |a, b| Interval::try_from((a, b)).unwrap();
    assert_same([iv(0.5, 0.6), iv(-0.2, 0.3)]); // infeasible: empty
    assert_same([iv(-2.0, 2.0), iv(-2.0, 2.0)]);
    assert_same([iv(-1.5, -0.5), iv(0.0, 0.1)]);
    assert_same([iv(0.0, 0.05), iv(-1.2, 1.2)]);
    assert_same([Interval::EMPTY; 2]);
}
