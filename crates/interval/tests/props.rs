//! Property tests.
//!
//! * Forward ops: for random intervals and random points inside, `f(points)` lies in the
//!   result. The exact value is taken from the astro-float oracle (correctly rounded), so the
//!   check is rigorous.
//! * Reverse ops: for random boxes and a random feasible point `(a, b)` with `z ∋ f(a, b)` (the
//!   forward interval evaluation at the point — rigorous by the forward tests — hulled with a
//!   random interval), the point survives the reverse operation.

mod common;

use common::{Oracle, encloses};
use proptest::prelude::*;
use setloc_interval::*;

/// A finite double of moderate or wide range.
fn num() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -100.0f64..100.0,
        2 => -1e6f64..1e6,
        1 => (-300i32..300, -1.0f64..1.0).prop_map(|(e, m)| m * 10f64.powi(e)),
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => (-20i32..20).prop_map(|k| k as f64),
    ]
}

/// An interval and a point inside it.
fn ipt() -> impl Strategy<Value = (Interval, f64)> {
    (num(), num(), 0.0f64..=1.0, 0u8..12).prop_map(|(a, b, t, k)| {
        let (l, h) = (a.min(b), a.max(b));
        let p = (l + (h - l) * t).clamp(l, h);
        let p = if p.is_finite() { p } else { l };
        let i = match k {
            0 => Interval::new(f64::NEG_INFINITY, h),
            1 => Interval::new(l, f64::INFINITY),
            2 => Interval::point(p),
            _ => Interval::new(l, h),
        };
        (i, p)
    })
}

/// A trigonometric-friendly interval (yaw-like angles and beyond) and a point inside.
fn angle() -> impl Strategy<Value = (Interval, f64)> {
    (-10.0f64..10.0, 0.0f64..7.0, 0.0f64..=1.0, 0u8..4).prop_map(|(c, w, t, k)| {
        let w = if k == 0 { w * 1e-6 } else { w };
        let i = Interval::new(c, c + w);
        (i, (c + w * t).clamp(i.inf(), i.sup()))
    })
}

fn cfg() -> ProptestConfig {
    ProptestConfig {
        cases: 256,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(cfg())]

    #[test]
    fn forward_binary((x, a) in ipt(), (y, b) in ipt()) {
        let mut o = Oracle::new();
        prop_assert!(encloses(x + y, &o.add(a, b)));
        prop_assert!(encloses(x - y, &o.sub(a, b)));
        prop_assert!(encloses(x * y, &o.mul(a, b)));
        if b != 0.0 {
            prop_assert!(encloses(x / y, &o.div(a, b)), "{:?}/{:?} at {}/{}", x, y, a, b);
        }
        if !(a == 0.0 && b == 0.0) {
            prop_assert!(encloses(x.atan2(y), &o.atan2(a, b)));
        }
        let (mn, mx) = (x.min(y), x.max(y));
        prop_assert!(mn.contains(a.min(b)) && mx.contains(a.max(b)));
    }

    #[test]
    fn forward_unary((x, a) in ipt(), n in -9i32..10) {
        let mut o = Oracle::new();
        prop_assert!(encloses(x.sqr(), &o.mul(a, a)));
        prop_assert!((-x).contains(-a) && x.abs().contains(a.abs()));
        if a >= 0.0 {
            prop_assert!(encloses(x.sqrt(), &o.sqrt(a)));
        }
        if a > 0.0 {
            prop_assert!(encloses(x.ln(), &o.ln(a)));
        }
        if a.abs() < 1e5 {
            prop_assert!(encloses(x.exp(), &o.exp(a)));
        }
        if a != 0.0 || n > 0 {
            prop_assert!(encloses(x.powi(n), &o.powi(a, n)), "{:?}^{} at {}", x, n, a);
        }
        if a != 0.0 {
            prop_assert!(encloses(x.recip(), &o.div(1.0, a)));
        }
    }

    #[test]
    fn forward_trig((x, a) in angle(), big in prop_oneof![Just(0.0), Just(1e7), Just(1e12)]) {
        let mut o = Oracle::new();
        let (x, a) = (x + big, a + big);
        if x.contains(a) {
            prop_assert!(encloses(x.sin(), &o.sin(a)));
            prop_assert!(encloses(x.cos(), &o.cos(a)));
        }
    }

    #[test]
    fn reverse_binary((x, a) in ipt(), (y, b) in ipt(), (w, _) in ipt(), widen in any::<bool>()) {
        let pa = Interval::point(a);
        let pb = Interval::point(b);
        let hull = |z: Interval| if widen { z | w } else { z };
        let z = hull(pa + pb);
        let (x2, y2) = add_rev(z, x, y);
        prop_assert!(x2.contains(a) && y2.contains(b), "add_rev");
        let z = hull(pa - pb);
        let (x2, y2) = sub_rev(z, x, y);
        prop_assert!(x2.contains(a) && y2.contains(b), "sub_rev");
        let z = hull(pa * pb);
        let (x2, y2) = mul_rev(z, x, y);
        prop_assert!(x2.contains(a) && y2.contains(b), "mul_rev {:?} {:?} {:?} -> {:?} {:?}", z, x, y, x2, y2);
        if b != 0.0 {
            let z = hull(pa / pb);
            let (x2, y2) = div_rev(z, x, y);
            prop_assert!(x2.contains(a) && y2.contains(b), "div_rev {:?} {:?} {:?}", z, x, y);
        }
        let z = hull(pa.min(pb));
        let (x2, y2) = min_rev(z, x, y);
        prop_assert!(x2.contains(a) && y2.contains(b), "min_rev");
        let z = hull(pa.max(pb));
        let (x2, y2) = max_rev(z, x, y);
        prop_assert!(x2.contains(a) && y2.contains(b), "max_rev");
        if !(a == 0.0 && b == 0.0) {
            let z = hull(pb.atan2(pa));
            let (y2, x2) = atan2_rev(z, y, x);
            prop_assert!(x2.contains(a) && y2.contains(b), "atan2_rev {:?} {:?} {:?} -> {:?} {:?}", z, y, x, y2, x2);
        }
    }

    #[test]
    fn reverse_unary((x, a) in ipt(), (w, _) in ipt(), widen in any::<bool>(), n in -9i32..10) {
        let pa = Interval::point(a);
        let hull = |z: Interval| if widen { z | w } else { z };
        prop_assert!(sqr_rev(hull(pa.sqr()), x).contains(a), "sqr_rev");
        prop_assert!(abs_rev(hull(pa.abs()), x).contains(a), "abs_rev");
        prop_assert!(neg_rev(hull(-pa), x).contains(a), "neg_rev");
        if a >= 0.0 {
            prop_assert!(sqrt_rev(hull(pa.sqrt()), x).contains(a), "sqrt_rev");
        }
        if a > 0.0 {
            prop_assert!(ln_rev(hull(pa.ln()), x).contains(a), "ln_rev");
        }
        if a.abs() < 700.0 {
            prop_assert!(exp_rev(hull(pa.exp()), x).contains(a), "exp_rev");
        }
        if a != 0.0 || n > 0 {
            let z = hull(pa.powi(n));
            prop_assert!(powi_rev(z, x, n).contains(a), "powi_rev {:?} {:?} {}", z, x, n);
        }
    }

    #[test]
    fn reverse_trig((x, a) in angle(), (w, _) in angle(), widen in any::<bool>(), big in prop_oneof![Just(0.0), Just(1e6), Just(1e11)]) {
        let (x, a) = (x + big, a + big);
        if x.contains(a) {
            let pa = Interval::point(a);
            let s = if widen { pa.sin() | w.sin() } else { pa.sin() };
            let c = if widen { pa.cos() | w.cos() } else { pa.cos() };
            prop_assert!(sin_rev(s, x).contains(a), "sin_rev {:?} {:?} {}", s, x, a);
            prop_assert!(cos_rev(c, x).contains(a), "cos_rev {:?} {:?} {}", c, x, a);
            prop_assert!(sin_rev(s, Interval::ENTIRE).contains(a));
            prop_assert!(cos_rev(c, Interval::new(f64::NEG_INFINITY, x.sup())).contains(a));
        }
    }
}

/// Reverse trig on the typical HC4 use: a narrow yaw box, tight result.
#[test]
fn sin_cos_rev_are_tight_on_yaw_boxes() {
    let yaw = Interval::new(-3.2, 3.2);
    for k in 0..200 {
        let t = -3.1 + 6.2 * (k as f64) / 200.0;
        let z = Interval::new(t.sin() - 1e-3, t.sin() + 1e-3);
        let r = sin_rev(z, Interval::new(t - 0.01, t + 0.01));
        assert!(
            r.contains(t) && r.is_subset(Interval::new(t - 0.01, t + 0.01)) && r.wid() > 0.0,
            "{z:?} -> {r:?}"
        );
        // Away from the extrema, the contraction is strong: |Δt| ≈ 1e-3 / |cos t|.
        if t.cos().abs() > 0.5 {
            assert!(r.wid() < 4.1e-3 / t.cos().abs() + 1e-9, "{z:?} -> {r:?}");
        }
        let zc = Interval::new(t.cos() - 1e-3, t.cos() + 1e-3);
        let r = cos_rev(zc, yaw);
        assert!(r.contains(t));
        // cos is even: the hull covers ±t, and nothing much wider (away from ±π, where the
        // preimage also reaches the ends of the yaw box).
        assert!(
            t.abs() > 2.9 || r.sup() <= t.abs() + 0.05 && r.inf() >= -t.abs() - 0.05,
            "{zc:?} -> {r:?}"
        );
    }
}
