//! Every forward operation against the arbitrary-precision oracle at every width: points,
//! narrow, unit, wide (1–10, with π, 2π, 6 and 3 exactly and their neighbouring doubles),
//! huge (10⁶ … `[−MAX, MAX]`), half-lines and the whole line, starting at small values, next
//! to multiples of π/2, and at 10⁶ … `MAX` (see `common/widths.rs`). At each point `a ∈ x`
//! (endpoints, interior points, the doubles at and around k·π/2), the exact `f(a)` must lie
//! in the interval result. `oracle.rs` covers the scales of the arithmetic; this file the
//! widths, where a shortcut for wide arguments (`[-1, 1]` for sin of a wide interval) would
//! hide a lost feasible value.

mod common;

use astro_float::BigFloat;
use common::widths::{ALL_WIDTHS, Coverage, Rng, Width, any_interval, points};
use common::{Big, Oracle, P, big, encloses};
use setloc_interval::Interval;

/// The exact value `a` (for the exact operations: negation, |·|, min, max).
fn exact(a: f64) -> Big {
    Big {
        lo: big(a, P),
        hi: big(a, P),
    }
}

/// `eᵃ` enclosed for any double: the oracle below `|a| = 10⁶`; beyond, `eᵃ > MAX` or
/// `0 < eᵃ < 2⁻¹⁰⁷⁵` (the bounds an enclosure must then contain: `+∞` above, `0` below).
fn exp_any(o: &mut Oracle, a: f64) -> Big {
    if a.abs() < 1e6 {
        o.exp(a)
    } else if a > 0.0 {
        Big {
            lo: big(f64::MAX, P),
            hi: astro_float::INF_POS,
        }
    } else {
        Big {
            lo: BigFloat::from_f64(0.0, P),
            hi: big(5e-324, P).mul(
                &BigFloat::from_f64(0.5, P),
                P,
                astro_float::RoundingMode::None,
            ),
        }
    }
}

/// Asserts `r ∋ v` for the exact value of `op` at `pts`.
fn check(op: &str, r: Interval, arg: &str, v: Option<Big>, cov: &mut Coverage) {
    if let Some(v) = v {
        cov.check();
        assert!(
            encloses(r, &v),
            "{op}: result {r:?} misses the exact value at {arg}, in [{}, {}]",
            v.lo,
            v.hi
        );
    }
}

const POWERS: [i32; 12] = [-7, -3, -2, -1, 0, 1, 2, 3, 4, 5, 8, 13];

#[test]
fn unary_operations_contain_the_exact_values_at_every_width() {
    let mut o = Oracle::with_precision(128);
    let mut rng = Rng(0x0005_eed0_f1de_0001);
    let mut cov = Coverage::default();
    for _ in 0..700 {
        let (w, x) = any_interval(&mut rng);
        cov.case(format!("{w:?}"));
        // Beyond 2⁶⁰ on intervals at least 10⁶ wide sin and cos are [-1, 1] whatever the
        // point: the oracle (slow there) checks their points of moderate size only.
        let trig_at = |a: f64| w < Width::Huge || a.abs() < 2f64.powi(60);
        let pts = points(&mut rng, x);
        let (sin, cos, exp, ln) = (x.sin(), x.cos(), x.exp(), x.ln());
        let (neg, abs, sqr, sqrt, recip) = (-x, x.abs(), x.sqr(), x.sqrt(), x.recip());
        let pows: Vec<Interval> = POWERS.iter().map(|&n| x.powi(n)).collect();
        for &a in &pts {
            let at = format!("{a:e} in {x:?}");
            check("sin", sin, &at, trig_at(a).then(|| o.sin(a)), &mut cov);
            check("cos", cos, &at, trig_at(a).then(|| o.cos(a)), &mut cov);
            check("exp", exp, &at, Some(exp_any(&mut o, a)), &mut cov);
            check("ln", ln, &at, (a > 0.0).then(|| o.ln(a)), &mut cov);
            check("neg", neg, &at, Some(exact(-a)), &mut cov);
            check("abs", abs, &at, Some(exact(a.abs())), &mut cov);
            check("sqr", sqr, &at, Some(o.mul(a, a)), &mut cov);
            check("sqrt", sqrt, &at, (a >= 0.0).then(|| o.sqrt(a)), &mut cov);
            check(
                "recip",
                recip,
                &at,
                (a != 0.0).then(|| o.div(1.0, a)),
                &mut cov,
            );
            for (&n, &r) in POWERS.iter().zip(&pows) {
                let v = match n {
                    0 => Some(exact(1.0)),
                    _ => (a != 0.0 || n > 0).then(|| o.powi(a, n)),
                };
                check(&format!("powi({n})"), r, &at, v, &mut cov);
            }
        }
    }
    cov.report("unary operations", &ALL_WIDTHS);
}

/// Sine and cosine alone, many more intervals of the wide classes and around the method
/// thresholds (width 3 for the piece cuts beyond 2²⁰, width 6 for `[-1, 1]`), where every
/// interior extremum must be found.
#[test]
fn sin_cos_contain_the_exact_values_on_wide_intervals() {
    let mut o = Oracle::with_precision(128);
    let mut rng = Rng(0x7219_0000_2b1d_0003);
    let mut cov = Coverage::default();
    let classes = [Width::Unit, Width::Wide, Width::Wide, Width::Wide];
    for _ in 0..1000 {
        let w = rng.pick(&classes);
        let x = common::widths::interval(&mut rng, w);
        // The wide class by the thresholds of the trigonometric code (3: piece cuts beyond
        // 2²⁰; 6: [-1, 1]; 2π: a whole period).
        let d = x.sup() - x.inf();
        let band = match d {
            _ if w != Width::Wide => "",
            _ if d < 3.0 => " (width < 3)",
            _ if d < 6.0 => " (width 3 … 6)",
            _ if d < std::f64::consts::TAU => " (width 6 … 2π)",
            _ => " (width ≥ 2π)",
        };
        cov.case(format!("{w:?}{band}"));
        let (s, c) = (x.sin(), x.cos());
        for a in points(&mut rng, x) {
            let at = format!("{a:e} in {x:?} (width {:e})", x.sup() - x.inf());
            check("sin", s, &at, Some(o.sin(a)), &mut cov);
            check("cos", c, &at, Some(o.cos(a)), &mut cov);
        }
    }
    cov.report("sin, cos on wide intervals", &[Width::Unit, Width::Wide]);
}

#[test]
fn binary_operations_contain_the_exact_values_at_every_width() {
    let mut o = Oracle::with_precision(128);
    let mut rng = Rng(0x00b1_0a2b_0c3d_0e4f);
    let mut cov = Coverage::default();
    // Up to four points of each operand (every pair is checked).
    let few = |rng: &mut Rng, x: Interval| {
        let mut p = points(rng, x);
        while p.len() > 4 {
            let i = rng.below(p.len() as u64) as usize;
            p.swap_remove(i);
        }
        p
    };
    for _ in 0..2500 {
        let (wx, x) = any_interval(&mut rng);
        let (wy, y) = any_interval(&mut rng);
        cov.case(format!("{wx:?} × {wy:?}"));
        let (px, py) = (few(&mut rng, x), few(&mut rng, y));
        let (s, d, p, q) = (x + y, x - y, x * y, x / y);
        let (t, mn, mx) = (y.atan2(x), x.min(y), x.max(y));
        for &a in &px {
            for &b in &py {
                let at = format!("({a:e}, {b:e}) in {x:?} × {y:?}");
                check("add", s, &at, Some(o.add(a, b)), &mut cov);
                check("sub", d, &at, Some(o.sub(a, b)), &mut cov);
                check("mul", p, &at, Some(o.mul(a, b)), &mut cov);
                check("div", q, &at, (b != 0.0).then(|| o.div(a, b)), &mut cov);
                let defined = !(a == 0.0 && b == 0.0);
                check(
                    "atan2(y, x)",
                    t,
                    &at,
                    defined.then(|| o.atan2(b, a)),
                    &mut cov,
                );
                check("min", mn, &at, Some(exact(a.min(b))), &mut cov);
                check("max", mx, &at, Some(exact(a.max(b))), &mut cov);
            }
        }
    }
    cov.report("binary operations", &ALL_WIDTHS);
}

/// The constants the trigonometric code relies on enclose π and π/2.
#[test]
fn pi_constants_enclose_pi() {
    let mut o = Oracle::with_precision(128);
    let lo = o.pi(astro_float::RoundingMode::Down);
    let hi = o.pi(astro_float::RoundingMode::Up);
    assert!(
        encloses(Interval::PI, &Big { lo, hi }),
        "{:?}",
        Interval::PI
    );
    let half = BigFloat::from_f64(0.5, P);
    let rm = astro_float::RoundingMode::None; // halving is exact
    let lo = o.pi(astro_float::RoundingMode::Down).mul(&half, P, rm);
    let hi = o.pi(astro_float::RoundingMode::Up).mul(&half, P, rm);
    assert!(
        encloses(Interval::HALF_PI, &Big { lo, hi }),
        "{:?}",
        Interval::HALF_PI
    );
}
