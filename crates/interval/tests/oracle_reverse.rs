//! Every reverse operation as a contractor law against the oracle, at every width: draw `x`
//! (and `y`) by width class (`common/widths.rs`), points `a ∈ x` (`b ∈ y`), the exact
//! `v = f(a, b)` enclosed by the oracle, a target `z ∋ v` of any width class (from the
//! operation's forward value at the point, itself checked to contain `v`, widened to narrow,
//! wide, huge, a half-line or the whole line), and the reverse operation must keep `a` (and
//! `b`). The same for the [`Rounding`] back-ends' operations, forward and reverse, on every
//! back-end this CPU has.

mod common;

use common::widths::{ALL_WIDTHS, Coverage, Rng, Width, any_interval, points, widen};
use common::{Big, Oracle, P, big, encloses};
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
    Some(widen(rng, z0, w))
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

#[test]
fn unary_reverse_operations_keep_every_feasible_point_at_every_width() {
    let mut o = Oracle::with_precision(128);
    let mut rng = Rng(0x4e7e_45e0_0000_0011);
    let mut cov = Coverage::default();
    for _ in 0..1000 {
        let (w, x) = any_interval(&mut rng);
        cov.case(format!("{w:?}"));
        for a in few(&mut rng, x, 6) {
            let pa = Interval::point(a);
            let at = |op: &str, z: Interval, r: Interval| {
                format!("{op}(z = {z:?}, x = {x:?}) = {r:?} lost the feasible {a:e}")
            };
            let law = |rng: &mut Rng,
                       cov: &mut Coverage,
                       op: &str,
                       z0,
                       v,
                       rev: &dyn Fn(Interval) -> Interval| {
                if let Some(z) = target(rng, cov, op, z0, v) {
                    let r = rev(z);
                    cov.check();
                    assert!(r.contains(a), "{}", at(op, z, r));
                }
            };
            law(&mut rng, &mut cov, "neg_rev", -pa, Some(exact(-a)), &|z| {
                neg_rev(z, x)
            });
            law(
                &mut rng,
                &mut cov,
                "abs_rev",
                pa.abs(),
                Some(exact(a.abs())),
                &|z| abs_rev(z, x),
            );
            law(
                &mut rng,
                &mut cov,
                "sqr_rev",
                pa.sqr(),
                Some(o.mul(a, a)),
                &|z| sqr_rev(z, x),
            );
            let v = (a >= 0.0).then(|| o.sqrt(a));
            law(&mut rng, &mut cov, "sqrt_rev", pa.sqrt(), v, &|z| {
                sqrt_rev(z, x)
            });
            let v = Some(exp_any(&mut o, a));
            law(&mut rng, &mut cov, "exp_rev", pa.exp(), v, &|z| {
                exp_rev(z, x)
            });
            let v = (a > 0.0).then(|| o.ln(a));
            law(&mut rng, &mut cov, "ln_rev", pa.ln(), v, &|z| ln_rev(z, x));
            // sin and cos beyond 2⁶⁰ on intervals ≥ 10⁶ wide: the oracle (slow there) is
            // skipped, as the forward test does.
            if w < Width::Huge || a.abs() < 2f64.powi(60) {
                let v = Some(o.sin(a));
                law(&mut rng, &mut cov, "sin_rev", pa.sin(), v, &|z| {
                    sin_rev(z, x)
                });
                let v = Some(o.cos(a));
                law(&mut rng, &mut cov, "cos_rev", pa.cos(), v, &|z| {
                    cos_rev(z, x)
                });
            }
            for n in POWERS {
                let v = match n {
                    0 => Some(exact(1.0)),
                    _ => (a != 0.0 || n > 0).then(|| o.powi(a, n)),
                };
                let op = format!("powi_rev({n})");
                law(&mut rng, &mut cov, &op, pa.powi(n), v, &|z| {
                    powi_rev(z, x, n)
                });
            }
        }
    }
    cov.report("unary reverse operations", &ALL_WIDTHS);
}

#[test]
fn binary_reverse_operations_keep_every_feasible_point_at_every_width() {
    let mut o = Oracle::with_precision(128);
    let mut rng = Rng(0x4e7e_45e0_0000_0022);
    let mut cov = Coverage::default();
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
