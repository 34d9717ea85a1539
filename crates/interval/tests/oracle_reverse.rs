//! Every reverse operation as a contractor law against the oracle, at every width: draw `x`
//! (and `y`) by width class (`common/widths.rs`), points `a ∈ x` (`b ∈ y`), the exact
//! `v = f(a, b)` enclosed by the oracle, a target `z ∋ v` of any width class (from the
//! operation's forward value at the point, itself checked to contain `v` and tightened to the
//! tightest double interval around `v`, then widened to narrow,
//! wide, huge, a half-line or the whole line), and the reverse operation must keep `a` (and
//! `b`). The same for the [`Rounding`] back-ends' operations, forward and reverse, on every
//! back-end this CPU has.

mod common;

use astro_float::RoundingMode;
use common::widths::{ALL_WIDTHS, Coverage, Rng, Width, any_interval, points, widen};
use common::{Big, Oracle, P, big, encloses, ge, le};
use setloc_interval::internal::{Avx512, Portable, Rounding, RoundingTask};
use setloc_interval::*;

/// Up to `n` of `x`'s check points.
fn few(rng: &mut Rng, x: Interval, n: usize) -> Vec<f64> {
    let mut p = points(rng, x);
    while p.len() > n {
        let i = rng.below(p.len() as u64) as usize;
        p.swap_remove(i);
    }
    p
}

/// The exact value `a`.
fn exact(a: f64) -> Big {
    Big {
        lo: big(a, P),
        hi: big(a, P),
    }
}

/// The target of one law: `z0 = f` at the point (which must contain the exact value `v`, or
/// the law would test nothing), widened to a random class. `None` where `f` is undefined.
fn target(
    rng: &mut Rng,
    cov: &mut Coverage,
    op: &str,
    z0: Interval,
    v: Option<Big>,
) -> Option<Interval> {
    let v = v?;
    assert!(
        encloses(z0, &v),
        "{op}: the forward value at the point, {z0:?}, misses the exact [{}, {}]",
        v.lo,
        v.hi
    );
    let w = rng.pick(&ALL_WIDTHS);
    cov.target(w);
    Some(widen(rng, tightest(z0, &v), w))
}

/// The tightest double interval around the exact value, from `z0 ∋ v`: a reverse operation
/// that rounds a bound the wrong way by less than an ulp is caught only on such targets.
fn tightest(z0: Interval, v: &Big) -> Interval {
    let (mut lo, mut hi) = (z0.inf(), z0.sup());
    while lo.is_finite() && lo.next_up().is_finite() && le(lo.next_up(), &v.lo) {
        lo = lo.next_up();
    }
    while hi.is_finite() && hi.next_down().is_finite() && ge(hi.next_down(), &v.hi) {
        hi = hi.next_down();
    }
    Interval::new(lo, hi)
}

/// `eᵃ` enclosed (see `oracle_widths.rs`): the oracle below `|a| = 10⁶`, else the side of
/// `MAX` or of `0` it is on.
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
            lo: big(0.0, P),
            hi: big(5e-324, P),
        }
    }
}

const POWERS: [i32; 11] = [-7, -3, -2, -1, 0, 1, 2, 3, 4, 5, 8];

/// The unary reverse operations.
#[derive(Clone, Copy, Debug)]
enum Un {
    Neg,
    Abs,
    Sqr,
    Sqrt,
    Exp,
    Ln,
    Sin,
    Cos,
    Powi(i32),
}

impl Un {
    fn rev(self, z: Interval, x: Interval) -> Interval {
        match self {
            Un::Neg => neg_rev(z, x),
            Un::Abs => abs_rev(z, x),
            Un::Sqr => sqr_rev(z, x),
            Un::Sqrt => sqrt_rev(z, x),
            Un::Exp => exp_rev(z, x),
            Un::Ln => ln_rev(z, x),
            Un::Sin => sin_rev(z, x),
            Un::Cos => cos_rev(z, x),
            Un::Powi(n) => powi_rev(z, x, n),
        }
    }

    /// The forward value at the point and the exact value (`None` where undefined).
    fn at(self, o: &mut Oracle, a: f64) -> (Interval, Option<Big>) {
        let pa = Interval::point(a);
        match self {
            Un::Neg => (-pa, Some(exact(-a))),
            Un::Abs => (pa.abs(), Some(exact(a.abs()))),
            Un::Sqr => (pa.sqr(), Some(o.mul(a, a))),
            Un::Sqrt => (pa.sqrt(), (a >= 0.0).then(|| o.sqrt(a))),
            Un::Exp => (pa.exp(), Some(exp_any(o, a))),
            Un::Ln => (pa.ln(), (a > 0.0).then(|| o.ln(a))),
            Un::Sin => (pa.sin(), Some(o.sin(a))),
            Un::Cos => (pa.cos(), Some(o.cos(a))),
            Un::Powi(0) => (pa.powi(0), Some(exact(1.0))),
            Un::Powi(n) => (pa.powi(n), (a != 0.0 || n > 0).then(|| o.powi(a, n))),
        }
    }

    /// Real points `t` with `f(t) ∈ {z.inf, z.sup}` (the ends of the preimage pieces, where a
    /// reverse operation's bounds are): feasible wherever they lie in `x`, and not doubles in
    /// general, so they catch a bound rounded the wrong way (a feasible *double* survives any
    /// monotone rounding of the bound). For sin and cos, the ones in the periods next to `a`
    /// and to the ends of `x`.
    fn preimages(self, o: &mut Oracle, z: Interval, x: Interval, a: f64) -> Vec<Big> {
        let mut out = Vec::new();
        let p = o.p;
        for c in [z.inf(), z.sup()] {
            if !c.is_finite() {
                continue;
            }
            match self {
                Un::Sqr | Un::Powi(2 | 4 | 8) if c > 0.0 => {
                    let r = root(o, c, self);
                    out.push(Big {
                        lo: r.hi.neg(),
                        hi: r.lo.neg(),
                    });
                    out.push(r);
                }
                Un::Powi(3 | 5) if c != 0.0 => {
                    let r = root(o, c.abs(), self);
                    out.push(if c > 0.0 {
                        r
                    } else {
                        Big {
                            lo: r.hi.neg(),
                            hi: r.lo.neg(),
                        }
                    });
                }
                Un::Sqrt if c >= 0.0 => out.push(o.mul(c, c)),
                Un::Exp if c > 0.0 => out.push(o.ln(c)),
                Un::Ln if c.abs() < 1e6 => out.push(o.exp(c)),
                Un::Sin | Un::Cos if c.abs() <= 1.0 => {
                    let cc = &mut o.cc;
                    let b = big(c, p);
                    let (lo, hi) = if matches!(self, Un::Sin) {
                        (
                            b.asin(p, RoundingMode::Down, cc),
                            b.asin(p, RoundingMode::Up, cc),
                        )
                    } else {
                        (
                            b.acos(p, RoundingMode::Down, cc),
                            b.acos(p, RoundingMode::Up, cc),
                        )
                    };
                    let pi = (o.pi(RoundingMode::Down), o.pi(RoundingMode::Up));
                    // sin: asin c and π − asin c; cos: ± acos c; plus 2kπ.
                    let bases = if matches!(self, Un::Sin) {
                        [
                            Big {
                                lo: lo.clone(),
                                hi: hi.clone(),
                            },
                            Big {
                                lo: pi.0.sub(&hi, p, RoundingMode::Down),
                                hi: pi.1.sub(&lo, p, RoundingMode::Up),
                            },
                        ]
                    } else {
                        [
                            Big {
                                lo: hi.neg(),
                                hi: lo.neg(),
                            },
                            Big { lo, hi },
                        ]
                    };
                    let lim = 1e12; // beyond, the reverse operations keep the bound
                    for base in bases {
                        for t in [a, x.inf(), x.sup()] {
                            if !(t.is_finite() && t.abs() <= lim) {
                                continue;
                            }
                            let k0 = (t / std::f64::consts::TAU).round();
                            for k in [k0 - 1.0, k0, k0 + 1.0] {
                                // base + k·2π, with 2π enclosed and k exact.
                                let k2 = big(2.0 * k, p);
                                let (m1, m2) = (
                                    k2.mul(&pi.0, p, RoundingMode::Down),
                                    k2.mul(&pi.1, p, RoundingMode::Down),
                                );
                                let (n1, n2) = (
                                    k2.mul(&pi.0, p, RoundingMode::Up),
                                    k2.mul(&pi.1, p, RoundingMode::Up),
                                );
                                let mlo = if m1.cmp(&m2).is_some_and(|c| c <= 0) {
                                    m1
                                } else {
                                    m2
                                };
                                let mhi = if n1.cmp(&n2).is_some_and(|c| c >= 0) {
                                    n1
                                } else {
                                    n2
                                };
                                out.push(Big {
                                    lo: base.lo.add(&mlo, p, RoundingMode::Down),
                                    hi: base.hi.add(&mhi, p, RoundingMode::Up),
                                });
                            }
                        }
                    }
                }
                _ => {}
            }
        }
        out
    }
}

/// `c^(1/n)` for `c > 0` and the power `n` of `op` (`exp(ln c / n)`, each step rounded in
/// the direction of the bound: all three are increasing).
fn root(o: &mut Oracle, c: f64, op: Un) -> Big {
    let n = match op {
        Un::Powi(n) => n as f64,
        _ => 2.0,
    };
    let p = o.p;
    let (b, k) = (big(c, p), big(n, p));
    let cc = &mut o.cc;
    let lo = b
        .ln(p, RoundingMode::Down, cc)
        .div(&k, p, RoundingMode::Down)
        .exp(p, RoundingMode::Down, cc);
    let hi = b
        .ln(p, RoundingMode::Up, cc)
        .div(&k, p, RoundingMode::Up)
        .exp(p, RoundingMode::Up, cc);
    Big { lo, hi }
}

/// True if the real value enclosed by `v` certainly lies in `x`.
fn inside(x: Interval, v: &Big) -> bool {
    encloses(x, v)
}

#[test]
fn unary_reverse_operations_keep_every_feasible_point_at_every_width() {
    let mut o = Oracle::with_precision(128);
    let mut rng = Rng(0x4e7e_45e0_0000_0011);
    let mut cov = Coverage::default();
    let mut ops = vec![
        Un::Neg,
        Un::Abs,
        Un::Sqr,
        Un::Sqrt,
        Un::Exp,
        Un::Ln,
        Un::Sin,
        Un::Cos,
    ];
    ops.extend(POWERS.map(Un::Powi));
    let mut boundary = 0;
    for _ in 0..500 {
        let (w, x) = any_interval(&mut rng);
        cov.case(format!("{w:?}"));
        for a in few(&mut rng, x, 3) {
            for &op in &ops {
                // sin and cos beyond 2⁶⁰ on intervals ≥ 10⁶ wide: the oracle (slow there) is
                // skipped, as the forward test does.
                if matches!(op, Un::Sin | Un::Cos) && w >= Width::Huge && a.abs() >= 2f64.powi(60) {
                    continue;
                }
                let (z0, v) = op.at(&mut o, a);
                let Some(z) = target(&mut rng, &mut cov, &format!("{op:?}"), z0, v) else {
                    continue;
                };
                let r = op.rev(z, x);
                cov.check();
                assert!(
                    r.contains(a),
                    "{op:?}_rev(z = {z:?}, x = {x:?}) = {r:?} lost the feasible {a:e}"
                );
                for t in op.preimages(&mut o, z, x, a) {
                    if inside(x, &t) {
                        boundary += 1;
                        cov.check();
                        assert!(
                            encloses(r, &t),
                            "{op:?}_rev(z = {z:?}, x = {x:?}) = {r:?} lost the feasible real \
                             point in [{}, {}] (an end of the preimage of z)",
                            t.lo,
                            t.hi
                        );
                    }
                }
            }
        }
    }
    eprintln!("unary reverse operations: {boundary} of the checks at real ends of preimages");
    cov.report("unary reverse operations", &ALL_WIDTHS);
}

#[test]
fn binary_reverse_operations_keep_every_feasible_point_at_every_width() {
    let mut o = Oracle::with_precision(128);
    let mut rng = Rng(0x4e7e_45e0_0000_0022);
    let mut cov = Coverage::default();
    let mut boundary = 0;
    type Rev = fn(Interval, Interval, Interval) -> (Interval, Interval);
    for _ in 0..2500 {
        let (wx, x) = any_interval(&mut rng);
        let (wy, y) = any_interval(&mut rng);
        cov.case(format!("{wx:?} × {wy:?}"));
        for a in few(&mut rng, x, 3) {
            for b in few(&mut rng, y, 3) {
                let (pa, pb) = (Interval::point(a), Interval::point(b));
                let cases: [(&str, Interval, Option<Big>, Rev); 7] = [
                    ("add_rev", pa + pb, Some(o.add(a, b)), add_rev),
                    ("sub_rev", pa - pb, Some(o.sub(a, b)), sub_rev),
                    ("mul_rev", pa * pb, Some(o.mul(a, b)), mul_rev),
                    ("div_rev", pa / pb, (b != 0.0).then(|| o.div(a, b)), div_rev),
                    ("min_rev", pa.min(pb), Some(exact(a.min(b))), min_rev),
                    ("max_rev", pa.max(pb), Some(exact(a.max(b))), max_rev),
                    // atan2(y = b, x = a); returns (y, x): swapped below.
                    (
                        "atan2_rev",
                        pb.atan2(pa),
                        (a != 0.0 || b != 0.0).then(|| o.atan2(b, a)),
                        |z, x, y| {
                            let (y2, x2) = atan2_rev(z, y, x);
                            (x2, y2)
                        },
                    ),
                ];
                for (op, z0, v, rev) in cases {
                    if let Some(z) = target(&mut rng, &mut cov, op, z0, v) {
                        let (x2, y2) = rev(z, x, y);
                        cov.check();
                        assert!(
                            x2.contains(a) && y2.contains(b),
                            "{op}(z = {z:?}, x = {x:?}, y = {y:?}) = ({x2:?}, {y2:?}) lost the \
                             feasible ({a:e}, {b:e})"
                        );
                        // Real feasible points at the ends of the preimage: (a*, b) and
                        // (a, b*) with f = z.inf or z.sup (see `Un::preimages`).
                        for c in [z.inf(), z.sup()].into_iter().filter(|c| c.is_finite()) {
                            let (xs, ys) = match op {
                                "add_rev" => (Some(o.sub(c, b)), Some(o.sub(c, a))),
                                "sub_rev" => (Some(o.add(c, b)), Some(o.sub(a, c))),
                                "mul_rev" => (
                                    (b != 0.0).then(|| o.div(c, b)),
                                    (a != 0.0).then(|| o.div(c, a)),
                                ),
                                "div_rev" => (
                                    (b != 0.0).then(|| o.mul(c, b)),
                                    (a != 0.0 && c != 0.0).then(|| o.div(a, c)),
                                ),
                                _ => (None, None),
                            };
                            for (t, other, on_x) in [(xs, b, true), (ys, a, false)] {
                                let Some(t) = t else { continue };
                                let (own, r) = if on_x { (x, x2) } else { (y, y2) };
                                if encloses(own, &t) {
                                    boundary += 1;
                                    cov.check();
                                    let kept = encloses(r, &t)
                                        && if on_x {
                                            y2.contains(other)
                                        } else {
                                            x2.contains(other)
                                        };
                                    assert!(
                                        kept,
                                        "{op}(z = {z:?}, x = {x:?}, y = {y:?}) = ({x2:?}, {y2:?}) \
                                         lost the feasible real point with {} in [{}, {}] and \
                                         {} = {other:e}",
                                        if on_x { "x" } else { "y" },
                                        t.lo,
                                        t.hi,
                                        if on_x { "y" } else { "x" },
                                    );
                                }
                            }
                        }
                    }
                }
                // div_rev_hull(c, b, r): keeps t = a ∈ r with a·s ∈ c for s = b ∈ y.
                if let Some(c) = target(
                    &mut rng,
                    &mut cov,
                    "div_rev_hull",
                    pa * pb,
                    Some(o.mul(a, b)),
                ) {
                    let r = div_rev_hull(c, y, x);
                    cov.check();
                    assert!(
                        r.contains(a),
                        "div_rev_hull(c = {c:?}, b = {y:?}, r = {x:?}) = {r:?} lost {a:e} (× {b:e})"
                    );
                }
            }
        }
    }
    eprintln!("binary reverse operations: {boundary} of the checks at real ends of preimages");
    cov.report("binary reverse operations", &ALL_WIDTHS);
}

/// One law of a back-end: operands, the feasible point, the targets of `+ − × ÷ sqr` at it
/// with their exact values (for the forward checks), and the target of `√a` (if `a ≥ 0`).
struct Law {
    x: Interval,
    y: Interval,
    a: f64,
    b: f64,
    z: [Interval; 5],
    exact: [Option<Big>; 5],
    z_sqrt: Option<Interval>,
}

/// On back-end `r`: `+ − × ÷ sqr` must contain the exact values at the point, and `add_rev
/// sub_rev mul_rev div_rev sqr_rev sqr_rev_nonneg sqrt_rev` keep the point. Returns the
/// number of containments checked.
struct BackEndLaws<'a>(&'a [Law]);

impl RoundingTask for BackEndLaws<'_> {
    type Output = usize;
    fn run<R: Rounding>(self, r: R) -> usize {
        let mut n = 0;
        for l in self.0 {
            let (x, y, a, b) = (l.x, l.y, l.a, l.b);
            let fwd = [r.add(x, y), r.sub(x, y), r.mul(x, y), r.div(x, y), r.sqr(x)];
            for (k, (f, v)) in fwd.iter().zip(&l.exact).enumerate() {
                if let Some(v) = v {
                    n += 1;
                    assert!(
                        encloses(*f, v),
                        "{r:?}: forward op {k} of {x:?}, {y:?} = {f:?} misses ({a:e}, {b:e})"
                    );
                }
            }
            let revs = [
                r.add_rev(l.z[0], x, y),
                r.sub_rev(l.z[1], x, y),
                r.mul_rev(l.z[2], x, y),
                r.div_rev(l.z[3], x, y),
            ];
            for (k, (x2, y2)) in revs.into_iter().enumerate() {
                if l.exact[k].is_some() {
                    n += 1;
                    assert!(
                        x2.contains(a) && y2.contains(b),
                        "{r:?}: reverse op {k} (z = {:?}, {x:?}, {y:?}) = ({x2:?}, {y2:?}) lost \
                         ({a:e}, {b:e})",
                        l.z[k]
                    );
                }
            }
            // a² ≥ 0, so the square's target may be cut to [0, +∞] for sqr_rev_nonneg.
            let zs = l.z[4];
            let zn = zs & Interval::POSITIVE;
            for (op, x2) in [
                ("sqr_rev", r.sqr_rev(zs, x)),
                ("sqr_rev_nonneg", r.sqr_rev_nonneg(zn, x)),
            ] {
                n += 1;
                assert!(
                    x2.contains(a),
                    "{r:?}: {op}({zs:?}, {x:?}) = {x2:?} lost {a:e}"
                );
            }
            if let Some(z) = l.z_sqrt {
                n += 1;
                let x2 = r.sqrt_rev(z, x);
                assert!(
                    x2.contains(a),
                    "{r:?}: sqrt_rev({z:?}, {x:?}) = {x2:?} lost {a:e}"
                );
            }
        }
        n
    }
}

#[test]
fn rounding_back_ends_obey_the_laws_at_every_width() {
    let mut o = Oracle::with_precision(128);
    let mut rng = Rng(0x4e7e_45e0_0000_0033);
    let mut cov = Coverage::default();
    let mut laws = Vec::new();
    for _ in 0..3000 {
        let (wx, x) = any_interval(&mut rng);
        let (wy, y) = any_interval(&mut rng);
        cov.case(format!("{wx:?} × {wy:?}"));
        let (px, py) = (points(&mut rng, x), points(&mut rng, y));
        let a = rng.pick(&px);
        let b = rng.pick(&py);
        let (pa, pb) = (Interval::point(a), Interval::point(b));
        let exact = [
            Some(o.add(a, b)),
            Some(o.sub(a, b)),
            Some(o.mul(a, b)),
            (b != 0.0).then(|| o.div(a, b)),
            Some(o.mul(a, a)),
        ];
        let z0 = [pa + pb, pa - pb, pa * pb, pa / pb, pa.sqr()];
        let z = std::array::from_fn(|k| {
            target(&mut rng, &mut cov, "back-end", z0[k], exact[k].clone())
                .unwrap_or(Interval::EMPTY)
        });
        let v = (a >= 0.0).then(|| o.sqrt(a));
        let z_sqrt = target(&mut rng, &mut cov, "back-end sqrt", pa.sqrt(), v);
        laws.push(Law {
            x,
            y,
            a,
            b,
            z,
            exact,
            z_sqrt,
        });
    }
    let mut checked = BackEndLaws(&laws).run(Portable);
    let mut backends = vec!["Portable"];
    if let Some(hw) = Avx512::detect() {
        checked += hw.run(BackEndLaws(&laws));
        backends.push("Avx512");
    }
    eprintln!("back-ends checked: {backends:?}");
    cov.checked(checked);
    cov.report("rounding back-ends", &ALL_WIDTHS);
}
