//! Forward operations against an arbitrary-precision oracle (astro-float, correctly rounded).
//!
//! For random intervals (all scales: subnormal, tiny, unit, huge, with zero and infinite
//! bounds) and points `a ∈ x`, `b ∈ y` (endpoints and interior points), the exact `f(a, b)`,
//! enclosed by the oracle's round-down / round-up results, must lie in the interval result.
//! Plus hand-picked hard cases: huge trigonometric arguments, signed zeros, infinities,
//! subnormals, division by intervals containing zero.

mod common;

use common::{Big, Oracle, encloses};
use setloc_interval::Interval;
use setloc_testkit::XorShift64;

/// Random operands of every scale, drawn from the shared seeded generator.
struct Rng(XorShift64);
impl Rng {
    fn new(seed: u64) -> Self {
        Rng(XorShift64::new(seed))
    }
    fn next(&mut self) -> u64 {
        self.0.next_u64()
    }
    fn unit(&mut self) -> f64 {
        self.0.unit()
    }
    /// A double of random sign and magnitude `10^[-320, 308]`, or a special value.
    fn num(&mut self) -> f64 {
        let s = if self.next().is_multiple_of(2) {
            1.0
        } else {
            -1.0
        };
        match self.next() % 16 {
            0 => 0.0 * s,
            1 => f64::MIN_POSITIVE * self.unit() * s, // subnormal
            2 => f64::MAX * s,
            3 => (self.next() % 100) as f64 * s, // small integers: exact cases
            4..=9 => s * 10f64.powf(self.unit() * 8.0 - 4.0),
            _ => s * 10f64.powf(self.unit() * 600.0 - 300.0),
        }
    }
    fn interval(&mut self) -> Interval {
        let a = self.num();
        let b = match self.next() % 4 {
            0 => a,
            1 => self.num(),
            _ => a + a.abs() * self.unit() * 10f64.powi(-((self.next() % 16) as i32)),
        };
        let mut i = Interval::new(a.min(b), a.max(b));
        match self.next() % 16 {
            0 => i = Interval::new(f64::NEG_INFINITY, i.sup()),
            1 => i = Interval::new(i.inf(), f64::INFINITY),
            _ => {}
        }
        i
    }
    /// Finite points of `x`: finite endpoints and an interior point.
    fn points(&mut self, x: Interval) -> Vec<f64> {
        let mut v = Vec::new();
        for e in [x.inf(), x.sup()] {
            if e.is_finite() {
                v.push(e);
            }
        }
        let (l, h) = (x.inf().max(-f64::MAX), x.sup().min(f64::MAX));
        let t = self.unit();
        let m = l + (h - l) * t;
        if m.is_finite() {
            v.push(m.clamp(l, h));
        } else {
            v.push((l * (1.0 - t) + h * t).clamp(l, h));
        }
        v
    }
}

fn check1(
    o: &mut Oracle,
    name: &str,
    x: Interval,
    r: Interval,
    pts: &[f64],
    mut f: impl FnMut(&mut Oracle, f64) -> Option<Big>,
) {
    for &a in pts {
        if let Some(v) = f(o, a) {
            assert!(
                encloses(r, &v),
                "{name}({x:?}) = {r:?} misses f({a:e}) ∈ [{}, {}]",
                v.lo,
                v.hi
            );
        }
    }
}

#[test]
fn random_binary_ops_against_oracle() {
    let mut o = Oracle::new();
    let mut rng = Rng::new(0x1234_5678_9abc_def1);
    for _ in 0..1500 {
        let x = rng.interval();
        let y = rng.interval();
        let px = rng.points(x);
        let py = rng.points(y);
        let (s, d, p, q) = (x + y, x - y, x * y, x / y);
        for &a in &px {
            for &b in &py {
                let v = o.add(a, b);
                assert!(
                    encloses(s, &v),
                    "{x:?} + {y:?} = {s:?} misses {a:e} + {b:e}"
                );
                let v = o.sub(a, b);
                assert!(
                    encloses(d, &v),
                    "{x:?} - {y:?} = {d:?} misses {a:e} - {b:e}"
                );
                let v = o.mul(a, b);
                assert!(
                    encloses(p, &v),
                    "{x:?} * {y:?} = {p:?} misses {a:e} * {b:e}"
                );
                if b != 0.0 {
                    let v = o.div(a, b);
                    assert!(
                        encloses(q, &v),
                        "{x:?} / {y:?} = {q:?} misses {a:e} / {b:e}"
                    );
                }
                if !(a == 0.0 && b == 0.0) {
                    let t = y.atan2(x);
                    let v = o.atan2(b, a);
                    assert!(
                        encloses(t, &v),
                        "atan2({y:?}, {x:?}) = {t:?} misses ({b:e}, {a:e})"
                    );
                }
            }
        }
    }
}

#[test]
fn random_unary_ops_against_oracle() {
    let mut o = Oracle::new();
    let mut rng = Rng::new(0xdead_beef_1234_5677);
    for _ in 0..1500 {
        let x = rng.interval();
        let pts = rng.points(x);
        check1(&mut o, "sqr", x, x.sqr(), &pts, |o, a| Some(o.mul(a, a)));
        check1(&mut o, "sqrt", x, x.sqrt(), &pts, |o, a| {
            (a >= 0.0).then(|| o.sqrt(a))
        });
        check1(&mut o, "exp", x, x.exp(), &pts, |o, a| {
            (a.abs() < 1e6).then(|| o.exp(a))
        });
        check1(&mut o, "ln", x, x.ln(), &pts, |o, a| {
            (a > 0.0).then(|| o.ln(a))
        });
        for n in [-7, -3, -2, 3, 4, 5, 8] {
            let r = x.powi(n);
            check1(&mut o, "powi", x, r, &pts, |o, a| {
                (a != 0.0 || n > 0).then(|| o.powi(a, n))
            });
        }
        // Trigonometric functions on random intervals of moderate width.
        let c = rng.num();
        let w = rng.unit()
            * 7.0
            * if rng.next().is_multiple_of(3) {
                1e-9
            } else {
                1.0
            };
        let t = Interval::new(c, c + w);
        if !t.is_empty() {
            let pts = rng.points(t);
            check1(&mut o, "sin", t, t.sin(), &pts, |o, a| Some(o.sin(a)));
            check1(&mut o, "cos", t, t.cos(), &pts, |o, a| Some(o.cos(a)));
        }
    }
}

/// Huge arguments: the derivative-sign path. Intervals of width up to 6 around 1e6 … 1e300,
/// sampled densely so that interior extrema are exercised.
#[test]
fn trig_huge_arguments() {
    let mut o = Oracle::new();
    let mut rng = Rng::new(0x0bad_cafe_f00d_0001);
    for &c in &[
        1e6,
        1e10,
        1e15,
        1e17,
        1e22,
        1e100,
        1e300,
        -1e15,
        2f64.powi(60),
    ] {
        for _ in 0..16 {
            let lo = c * (1.0 + rng.unit() * 1e-3);
            let w = rng.unit() * 5.9;
            let x = Interval::new(lo, lo + w);
            let (s, k) = (x.sin(), x.cos());
            assert!(s.wid() < 2.0 + 1e-9 && k.wid() < 2.0 + 1e-9);
            let mut pts = vec![x.inf(), x.sup()];
            let mut t = x.inf();
            for _ in 0..24 {
                t = (t + w / 24.0).min(x.sup());
                pts.push(t);
            }
            check1(&mut o, "sin", x, s, &pts, |o, a| Some(o.sin(a)));
            check1(&mut o, "cos", x, k, &pts, |o, a| Some(o.cos(a)));
        }
        // Point intervals are tight (a few ulps), not [-1, 1].
        let p = Interval::point(c);
        assert!(p.sin().wid() < 1e-15 && p.cos().wid() < 1e-15, "{c:e}");
        check1(&mut o, "sin", p, p.sin(), &[c], |o, a| Some(o.sin(a)));
        check1(&mut o, "cos", p, p.cos(), &[c], |o, a| Some(o.cos(a)));
    }
}

/// `actual` must contain `expected`; where exact directed rounding is compiled in
/// (`directed::EXACT_ROUNDING`) it must equal it, elsewhere be at most one ulp wider per bound.
#[track_caller]
fn assert_close(actual: Interval, expected: Interval) {
    if setloc_interval::internal::EXACT_ROUNDING || expected.is_empty() {
        assert_eq!(actual, expected);
        return;
    }
    assert!(
        actual.is_within_ulp_of(expected),
        "{actual:?} is not within one ulp of {expected:?}"
    );
}

#[test]
fn hard_cases() {
    let mut o = Oracle::new();
    let inf = f64::INFINITY;
    let sub = 5e-324;
    // Signed zeros are the same point.
    let z = Interval::new(-0.0, 0.0);
    assert_close(z + z, Interval::ZERO);
    assert_close(z * Interval::ENTIRE, Interval::ZERO);
    assert_close(Interval::new(-0.0, -0.0).sqrt(), Interval::ZERO);
    assert_close(
        Interval::point(-0.0).atan2(Interval::new(-2.0, -1.0)),
        Interval::PI,
    );
    assert_close(Interval::point(-0.0).exp(), Interval::point(1.0));
    // Division by intervals containing zero.
    let one = Interval::point(1.0);
    assert_close(one / Interval::new(-0.0, 2.0), Interval::new(0.5, inf));
    assert_close(one / Interval::new(-2.0, -0.0), Interval::new(-inf, -0.5));
    assert_close(one / Interval::new(-1.0, 1.0), Interval::ENTIRE);
    assert!((one / Interval::new(-0.0, 0.0)).is_empty());
    assert_close(
        Interval::new(0.0, 1.0) / Interval::new(0.0, 1.0),
        Interval::POSITIVE,
    );
    // Infinities.
    let e = Interval::ENTIRE;
    assert_close(e + e, e);
    assert_close(e * e, e);
    assert_close(
        Interval::new(1.0, inf) * Interval::new(-inf, -1.0),
        Interval::new(-inf, -1.0),
    );
    assert_close(e.sin(), Interval::new(-1.0, 1.0));
    assert_close(Interval::new(-inf, 0.0).exp(), Interval::new(0.0, 1.0));
    assert_close(Interval::new(0.0, inf).ln(), e);
    // Overflow: MAX + MAX encloses the real 2·MAX.
    let m = Interval::point(f64::MAX);
    assert_close(m + m, Interval::new(f64::MAX, inf));
    assert_close(m * m, Interval::new(f64::MAX, inf));
    // Subnormals: products and quotients that underflow.
    let s = Interval::point(sub);
    for r in [
        s * s,
        s * Interval::point(0.5),
        s / Interval::point(3.0),
        s.sqr(),
    ] {
        assert!(r.contains(0.0) || r.inf() >= 0.0);
    }
    check1(
        &mut o,
        "mul",
        s,
        s * Interval::point(0.3),
        &[sub],
        |o, a| Some(o.mul(a, 0.3)),
    );
    check1(
        &mut o,
        "div",
        s,
        s / Interval::point(3.0),
        &[sub],
        |o, a| Some(o.div(a, 3.0)),
    );
    check1(&mut o, "sqrt", s, s.sqrt(), &[sub], |o, a| Some(o.sqrt(a)));
    let tiny = Interval::new(1e-310, 3e-308);
    check1(
        &mut o,
        "sqr",
        tiny,
        tiny.sqr(),
        &[1e-310, 3e-308],
        |o, a| Some(o.mul(a, a)),
    );
    check1(
        &mut o,
        "div",
        tiny,
        tiny / Interval::point(7.0),
        &[1e-310, 3e-308],
        |o, a| Some(o.div(a, 7.0)),
    );
    // NaN inputs make empty intervals, which propagate.
    let nan = Interval::new(f64::NAN, 1.0);
    assert!(nan.is_empty() && (nan + one).is_empty() && nan.sin().is_empty());
    assert!(one.contains(1.0) && !one.contains(f64::NAN));
    // Exact results are tight.
    assert!(Interval::point(2.0).sqrt().sqr().contains(2.0));
    assert_close(Interval::point(0.1) + Interval::point(0.2), {
        let s: f64 = 0.1 + 0.2; // 0.30000000000000004, exact sum is just below
        Interval::new(s.next_down(), s)
    });
}
