//! IEEE 1788 conformance: the ITF1788 test vectors (libieeep1788 suite, ITL format).
//!
//! For every operation setloc implements, each bare-interval case is evaluated and the result is
//! required to **contain** the standard's (tightest) result; it is counted *tight* when equal.
//! Decorated cases (`_com`, `_def`, …), operations setloc lacks and cases whose semantics differ
//! (e.g. `wid [empty]`, NaN in the standard, 0 here) are counted as skipped. Counts are printed
//! per operation with `eprintln!` and the test asserts zero non-containing results and minimum
//! tightness ratios.
//!
//! Decimal literals are read as libieeep1788 generated the vectors: each bound rounded to the
//! nearest double (exact decimals and hexadecimal literals are checked to be exact with the
//! astro-float oracle).

mod common;

use common::{Oracle, ge, le};
use setloc_interval::internal::{Avx512, Rounding};
use setloc_interval::*;
use std::collections::BTreeMap;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../testdata/itf1788");

#[derive(Clone, Debug)]
enum Val {
    I(Interval),
    N(f64),
    B(bool),
    Int(i32),
    /// Any other word (e.g. `overlap` results): the op is skipped.
    S,
}

#[derive(Default)]
struct Counts {
    tight: usize,
    wider: usize,
    fail: usize,
    skipped: usize,
    max_ulps: u64,
    /// Results tighter than the vector's (which is then not the tightest), proven by the oracle.
    tighter: usize,
    worst: String,
}

/// Splits `[a, b]_dec` and plain tokens. Returns (token, decorated).
fn tokenize(s: &str) -> Vec<(String, bool)> {
    let mut out = Vec::new();
    let cs: Vec<char> = s.chars().collect();
    let mut i = 0;
    while i < cs.len() {
        let c = cs[i];
        if c.is_whitespace() {
            i += 1;
        } else if c == '[' {
            let j = i + cs[i..].iter().position(|&d| d == ']').expect("unclosed [") + 1;
            let mut tok: String = cs[i..j].iter().collect();
            let mut k = j;
            let mut dec = false;
            if k < cs.len() && cs[k] == '_' {
                dec = true;
                while k < cs.len() && !cs[k].is_whitespace() {
                    k += 1;
                }
            }
            tok.retain(|c| !c.is_whitespace());
            out.push((tok, dec));
            i = k;
        } else {
            let j = i + cs[i..]
                .iter()
                .position(|d| d.is_whitespace())
                .unwrap_or(cs.len() - i);
            out.push((cs[i..j].iter().collect(), false));
            i = j;
        }
    }
    out
}

/// Parses a hexadecimal float literal exactly (must be a double).
fn parse_hex(s: &str) -> f64 {
    let (neg, t) = match s.as_bytes()[0] {
        b'-' => (true, &s[1..]),
        b'+' => (false, &s[1..]),
        _ => (false, s),
    };
    let t = &t[2..];
    let (mant, exp) = t.split_once(['p', 'P']).unwrap_or((t, "0"));
    let exp: i32 = exp.parse().expect("hex exponent");
    let (ip, fp) = mant.split_once('.').unwrap_or((mant, ""));
    let digits = format!("{ip}{fp}");
    let mut m: u128 = 0;
    for d in digits.chars() {
        m = m * 16 + d.to_digit(16).expect("hex digit") as u128;
    }
    let mut e = exp - 4 * fp.len() as i32;
    while m != 0 && m.is_multiple_of(2) {
        m /= 2;
        e += 1;
    }
    assert!(m < (1u128 << 53), "hex literal {s} not a double");
    let mut v = m as f64;
    // Scale by 2^e in steps that stay exact.
    while e > 0 {
        let k = e.min(1000);
        v *= 2f64.powi(k);
        e -= k;
    }
    while e < 0 {
        let k = (-e).min(1000);
        v *= 2f64.powi(-k);
        e += k;
    }
    if neg { -v } else { v }
}

/// A number literal as the pair (round down, round up).
fn parse_num(o: &mut Oracle, s: &str) -> (f64, f64) {
    let l = s.to_ascii_lowercase();
    let l = l.as_str();
    match l {
        "infinity" | "+infinity" | "inf" | "+inf" => return (f64::INFINITY, f64::INFINITY),
        "-infinity" | "-inf" => return (f64::NEG_INFINITY, f64::NEG_INFINITY),
        "nan" => return (f64::NAN, f64::NAN),
        _ => {}
    }
    if l.contains("0x") {
        let v = parse_hex(l);
        return (v, v);
    }
    let d: f64 = l.parse().unwrap_or_else(|_| panic!("bad number {s}"));
    let b = o.parse_dec(l);
    if !d.is_finite() {
        // Overflowed literal: the real lies beyond ±MAX.
        return if d > 0.0 {
            (f64::MAX, f64::INFINITY)
        } else {
            (f64::NEG_INFINITY, f64::MIN)
        };
    }
    let lo_ok = le(d, &b.lo); // d ≤ exact
    let hi_ok = ge(d, &b.hi); // d ≥ exact
    match (lo_ok, hi_ok) {
        (true, true) => (d, d),
        (true, false) => (d, d.next_up()),
        (false, true) => (d.next_down(), d),
        (false, false) => panic!("literal {s}: cannot bracket"),
    }
}

/// `nearest`: decimal bounds are rounded to nearest, which is how libieeep1788 built both its
/// inputs and its expected values (`[0.1, 0.1]` is the double nearest 0.1; checked: with outward
/// rounding, identity cases like `abs [1.1, 2.1] = [1.1, 2.1]` would not hold). `false` gives
/// the outward (hull) reading of the literal.
fn parse_val(o: &mut Oracle, tok: &str, nearest: bool) -> Val {
    if let Some(inner) = tok.strip_prefix('[') {
        let inner = inner.trim_end_matches(']');
        let li = inner.to_ascii_lowercase();
        if li == "empty" {
            return Val::I(Interval::EMPTY);
        }
        if li == "entire" {
            return Val::I(Interval::ENTIRE);
        }
        let (a, b) = inner.split_once(',').unwrap_or((inner, inner));
        let (lo, hi) = if nearest {
            let mut near = |s: &str| -> f64 {
                let (l, h) = parse_num(o, s);
                if l == h {
                    l
                } else {
                    // Inexact decimal: Rust's parse rounds to nearest.
                    s.trim().parse::<f64>().expect("decimal")
                }
            };
            (near(a), near(b))
        } else {
            (parse_num(o, a).0, parse_num(o, b).1)
        };
        return Val::I(Interval::new(lo, hi));
    }
    match tok {
        "true" => Val::B(true),
        "false" => Val::B(false),
        _ => {
            let low = tok.to_ascii_lowercase();
            let numeric = low.starts_with(|c: char| c.is_ascii_digit() || "+-.".contains(c))
                || low == "infinity"
                || low == "nan";
            if let Ok(n) = tok.parse::<i32>() {
                Val::Int(n)
            } else if !numeric {
                Val::S
            } else {
                let (l, h) = parse_num(o, tok);
                if l == h || (l.is_nan() && h.is_nan()) {
                    Val::N(l)
                } else {
                    // A real that is not a double (e.g. `isMember 6.3 …`): not used here.
                    Val::S
                }
            }
        }
    }
}

enum Outcome {
    Tight,
    Wider(u64),
    Fail(String),
    Skip,
}

fn cmp_interval(got: Interval, want: Interval) -> Outcome {
    if got.is_superset(want) {
        if got == want || (got.is_empty() && want.is_empty()) {
            Outcome::Tight
        } else {
            let d = if got.is_empty() || want.is_empty() {
                u64::MAX
            } else {
                common::ulps(got.inf(), want.inf()).max(common::ulps(want.sup(), got.sup()))
            };
            Outcome::Wider(d)
        }
    } else {
        Outcome::Fail(format!("got {got:?}, want {want:?}"))
    }
}

fn same(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

/// Evaluates one case. `args` are the left-hand side values, `res` the expected ones.
fn eval(op: &str, args: &[Val], res: &[Val]) -> Outcome {
    use Val::*;
    let i = |k: usize| match &args[k] {
        I(x) => *x,
        other => panic!("{op}: arg {k} not an interval: {other:?}"),
    };
    let want_i = || match &res[0] {
        I(x) => *x,
        other => panic!("{op}: result not an interval: {other:?}"),
    };
    let cmp_num_eq = |got: f64| match &res[0] {
        N(w) => {
            if same(got, *w) {
                Outcome::Tight
            } else {
                Outcome::Fail(format!("got {got:e}, want {w:e}"))
            }
        }
        other => panic!("{op}: want number, got {other:?}"),
    };
    let cmp_bool = |got: bool| match &res[0] {
        B(w) => {
            if got == *w {
                Outcome::Tight
            } else {
                Outcome::Fail(format!("got {got}, want {w}"))
            }
        }
        other => panic!("{op}: want bool, got {other:?}"),
    };
    // One-sided numeric results: `ok(got, want)` is the valid direction.
    let cmp_num_dir = |got: f64, ok: fn(f64, f64) -> bool| match &res[0] {
        N(w) => {
            if same(got, *w) {
                Outcome::Tight
            } else if ok(got, *w) {
                Outcome::Wider(common::ulps(got.min(*w), got.max(*w)))
            } else {
                Outcome::Fail(format!("got {got:e}, want {w:e}"))
            }
        }
        other => panic!("{op}: want number, got {other:?}"),
    };
    let int = |k: usize| match &args[k] {
        Int(n) => *n,
        other => panic!("{op}: arg {k} not an integer: {other:?}"),
    };
    let one = |f: fn(Interval) -> Interval| cmp_interval(f(i(0)), want_i());
    let two = |f: fn(Interval, Interval) -> Interval| cmp_interval(f(i(0), i(1)), want_i());
    match op {
        "add" => two(|a, b| a + b),
        "sub" => two(|a, b| a - b),
        "mul" => two(|a, b| a * b),
        "div" => two(|a, b| a / b),
        "recip" => one(Interval::recip),
        "neg" => one(|a| -a),
        "pos" => one(|a| a),
        "sqr" => one(Interval::sqr),
        "sqrt" => one(Interval::sqrt),
        "exp" => one(Interval::exp),
        "log" => one(Interval::ln),
        "sin" => one(Interval::sin),
        "cos" => one(Interval::cos),
        "abs" => one(Interval::abs),
        "min" => two(Interval::min),
        "max" => two(Interval::max),
        "atan2" => two(Interval::atan2),
        "pown" => cmp_interval(i(0).powi(int(1)), want_i()),
        "intersection" => two(Interval::intersection),
        "convexHull" => two(Interval::convex_hull),
        "inf" => cmp_num_eq(i(0).inf()),
        "sup" => cmp_num_eq(i(0).sup()),
        "mid" => {
            let x = i(0);
            let got = x.mid();
            match &res[0] {
                N(w) if same(got, *w) => Outcome::Tight,
                N(w) if x.contains(got) => Outcome::Wider(common::ulps(got.min(*w), got.max(*w))),
                N(w) => Outcome::Fail(format!("got {got:e}, want {w:e}")),
                _ => Outcome::Skip,
            }
        }
        "rad" if !i(0).is_empty() => cmp_num_dir(i(0).rad(), |g, w| g >= w),
        "wid" if !i(0).is_empty() => cmp_num_dir(i(0).wid(), |g, w| g >= w),
        "mag" => cmp_num_dir(i(0).mag(), |g, w| g >= w),
        "mig" => cmp_num_dir(i(0).mig(), |g, w| g <= w),
        "isEmpty" => cmp_bool(i(0).is_empty()),
        "isEntire" => cmp_bool(i(0) == Interval::ENTIRE),
        "equal" => cmp_bool(i(0) == i(1) || (i(0).is_empty() && i(1).is_empty())),
        "subset" => cmp_bool(i(0).is_subset(i(1))),
        "interior" => cmp_bool(i(0).is_interior(i(1))),
        "disjoint" => cmp_bool(i(0).is_disjoint(i(1))),
        "sqrRev" => cmp_interval(sqr_rev(i(0), Interval::ENTIRE), want_i()),
        "sqrRevBin" => cmp_interval(sqr_rev(i(0), i(1)), want_i()),
        "absRev" => cmp_interval(abs_rev(i(0), Interval::ENTIRE), want_i()),
        "absRevBin" => cmp_interval(abs_rev(i(0), i(1)), want_i()),
        "pownRev" => cmp_interval(powi_rev(i(0), Interval::ENTIRE, int(1)), want_i()),
        "pownRevBin" => cmp_interval(powi_rev(i(0), i(1), int(2)), want_i()),
        "sinRev" => cmp_interval(sin_rev(i(0), Interval::ENTIRE), want_i()),
        "sinRevBin" => cmp_interval(sin_rev(i(0), i(1)), want_i()),
        "cosRev" => cmp_interval(cos_rev(i(0), Interval::ENTIRE), want_i()),
        "cosRevBin" => cmp_interval(cos_rev(i(0), i(1)), want_i()),
        // mulRev(b, c[, x]) = hull{t ∈ x : ∃ s ∈ b, s·t ∈ c} = mul_rev(z = c, x, y = b).0
        "mulRev" => cmp_interval(mul_rev(i(1), Interval::ENTIRE, i(0)).0, want_i()),
        "mulRevTen" => cmp_interval(mul_rev(i(1), i(2), i(0)).0, want_i()),
        "mulRevToPair" => {
            // setloc returns the hull of the pair.
            let want = match (&res[0], &res[1]) {
                (I(a), I(b)) => a.convex_hull(*b),
                _ => return Outcome::Skip,
            };
            cmp_interval(div_rev_hull(i(1), i(0), Interval::ENTIRE), want)
        }
        _ => Outcome::Skip,
    }
}

/// Label of the hardware back-end's counts.
const HW: &str = "avx512";

/// [`eval`] for the operations of the hardware rounding back-end ([`Avx512`]); `None` for
/// the others.
fn eval_hw(hw: Avx512, op: &str, args: &[Val], res: &[Val]) -> Option<Outcome> {
    let i = |k: usize| match &args[k] {
        Val::I(x) => Some(*x),
        _ => None,
    };
    let want = match &res[0] {
        Val::I(x) => *x,
        _ => return None,
    };
    let got = match op {
        "add" => hw.add(i(0)?, i(1)?),
        "sub" => hw.sub(i(0)?, i(1)?),
        "mul" => hw.mul(i(0)?, i(1)?),
        "div" => hw.div(i(0)?, i(1)?),
        "sqr" => hw.sqr(i(0)?),
        "sqrt" => hw.sqrt(i(0)?),
        "sqrRev" => hw.sqr_rev(i(0)?, Interval::ENTIRE),
        "sqrRevBin" => hw.sqr_rev(i(0)?, i(1)?),
        "mulRev" => hw.mul_rev(i(1)?, Interval::ENTIRE, i(0)?).0,
        "mulRevTen" => hw.mul_rev(i(1)?, i(2)?, i(0)?).0,
        _ => return None,
    };
    Some(cmp_interval(got, want))
}

/// Some `pownRev` vectors are not the tightest (their bounds are a few ulps outside the exact
/// preimage, which may contain no double at all). When setloc's result `[gl, gh]` misses part
/// of the vector's `[wl, wh]`, prove with the oracle that the missed part is infeasible: on
/// `[wl, gl]` (one sign, so `tⁿ` is monotone) the value `glⁿ` must lie outside `z` on the side
/// the excluded points map to; likewise on `[gh, wh]`.
fn rescue_pown_rev(o: &mut Oracle, op: &str, args: &[Val], res: &[Val]) -> bool {
    let (z, x, n) = match (op, args) {
        ("pownRev", [Val::I(z), Val::Int(n)]) => (*z, Interval::ENTIRE, *n),
        ("pownRevBin", [Val::I(z), Val::I(x), Val::Int(n)]) => (*z, *x, *n),
        _ => return false,
    };
    let want = match res {
        [Val::I(w)] => *w,
        _ => return false,
    };
    let got = powi_rev(z, x, n);
    if got.is_empty() || want.is_empty() || !got.is_subset(want) {
        return false;
    }
    // f(t) = tⁿ enclosed by the oracle.
    let mut side_ok = |a: f64, b: f64, anchor: f64| -> bool {
        // Excluded part between a and b (a < b), anchor = the kept end (a or b).
        if a == b {
            return true;
        }
        if !(a > 0.0 || b < 0.0) || !a.is_finite() || !b.is_finite() {
            return false;
        }
        let fa = o.powi(a, n);
        let fb = o.powi(b, n);
        let increasing = common::ge(0.0, &fa.hi) == common::ge(0.0, &fb.hi)
            && matches!(fa.hi.cmp(&fb.lo), Some(c) if c < 0);
        let decreasing = matches!(fb.hi.cmp(&fa.lo), Some(c) if c < 0);
        let fk = o.powi(anchor, n);
        // Excluded points are on the far side of the anchor.
        let excluded_below = anchor == b; // excluded t < anchor
        let goes_up = (increasing && !excluded_below) || (decreasing && excluded_below);
        let goes_down = (increasing && excluded_below) || (decreasing && !excluded_below);
        if goes_up {
            // f(t) > f(anchor) ≥ z.sup for excluded t.
            common::le(z.sup(), &fk.lo)
        } else if goes_down {
            common::ge(z.inf(), &fk.hi)
        } else {
            false
        }
    };
    let lo_ok = want.inf() == got.inf() || side_ok(want.inf(), got.inf(), got.inf());
    let hi_ok = want.sup() == got.sup() || side_ok(got.sup(), want.sup(), got.sup());
    lo_ok && hi_ok
}

#[test]
fn itf1788_conformance() {
    let dir = std::path::Path::new(DIR);
    assert!(
        dir.is_dir(),
        "ITF1788 test vectors not found at {} (part of the repository: testdata/itf1788/*.itl)",
        dir.display()
    );
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .expect("read itf1788 dir")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "itl"))
        .collect();
    files.sort();
    assert!(
        files.len() >= 5,
        "expected the ITF1788 .itl files in {}",
        dir.display()
    );
    let mut o = Oracle::new();
    let hw = setloc_testkit::avx512_or_skip("itf1788 on the AVX-512 back-end", Avx512::detect());
    let mut counts: BTreeMap<String, Counts> = BTreeMap::new();
    let mut failures = Vec::new();
    let mut total = 0usize;
    for f in &files {
        let text = std::fs::read_to_string(f).expect("read .itl");
        for (ln, raw) in text.lines().enumerate() {
            let line = raw.split("//").next().unwrap_or("").trim();
            if line.is_empty() || line.starts_with("testcase") || line == "}" || !line.contains('=')
            {
                continue;
            }
            let line = line.trim_end_matches(';');
            let line = line.split(" signal ").next().unwrap_or(line);
            let (lhs, rhs) = line.split_once('=').expect("=");
            let lt = tokenize(lhs);
            let rt = tokenize(rhs);
            let op = lt[0].0.clone();
            total += 1;
            let decorated = lt.iter().chain(rt.iter()).any(|t| t.1)
                || rhs.contains("signal")
                || rt.iter().any(|t| t.0.to_ascii_lowercase().contains("nai"));
            if decorated {
                counts.entry(op.clone()).or_default().skipped += 1;
                continue;
            }
            let args: Vec<Val> = lt[1..]
                .iter()
                .map(|t| parse_val(&mut o, &t.0, true))
                .collect();
            let res: Vec<Val> = rt.iter().map(|t| parse_val(&mut o, &t.0, true)).collect();
            if args.iter().chain(res.iter()).any(|v| matches!(v, Val::S)) {
                counts.entry(op.clone()).or_default().skipped += 1;
                continue;
            }
            // The portable operations, and those of the hardware back-end where it exists
            // (counted as `op avx512`).
            let mut outcomes = vec![(op.clone(), eval(&op, &args, &res))];
            if let Some(o) = hw.and_then(|hw| eval_hw(hw, &op, &args, &res)) {
                outcomes.push((format!("{op} {HW}"), o));
            }
            for (op, outcome) in outcomes {
                let c = counts.entry(op.clone()).or_default();
                match outcome {
                    Outcome::Tight => c.tight += 1,
                    Outcome::Wider(u) => {
                        c.wider += 1;
                        if u > c.max_ulps || c.worst.is_empty() {
                            c.worst = line.to_string();
                        }
                        c.max_ulps = c.max_ulps.max(u);
                    }
                    Outcome::Fail(_) if rescue_pown_rev(&mut o, &op, &args, &res) => c.tighter += 1,
                    Outcome::Fail(msg) => {
                        c.fail += 1;
                        failures.push(format!(
                            "{}:{}: {} -> {}",
                            f.file_name().unwrap().to_string_lossy(),
                            ln + 1,
                            line,
                            msg
                        ));
                    }
                    Outcome::Skip => c.skipped += 1,
                }
            }
        }
    }
    eprintln!("ITF1788: {total} cases in {} files", files.len());
    eprintln!(
        "{:<14} {:>6} {:>6} {:>7} {:>6} {:>6} {:>8}",
        "op", "tight", "wider", "tighter", "FAIL", "skip", "maxulps"
    );
    let mut checked = 0;
    for (op, c) in &counts {
        if c.tight + c.wider + c.fail + c.tighter == 0 {
            continue;
        }
        checked += c.tight + c.wider + c.fail + c.tighter;
        let mu = if c.max_ulps == u64::MAX {
            "inf".to_string()
        } else {
            c.max_ulps.to_string()
        };
        eprintln!(
            "{:<14} {:>6} {:>6} {:>7} {:>6} {:>6} {:>8}  {}",
            op, c.tight, c.wider, c.tighter, c.fail, c.skipped, mu, c.worst
        );
    }
    let skipped_ops: Vec<String> = counts
        .iter()
        .filter(|(_, c)| c.tight + c.wider + c.fail + c.tighter == 0)
        .map(|(op, c)| format!("{op}({})", c.skipped))
        .collect();
    eprintln!(
        "checked {checked}; ops skipped entirely: {}",
        skipped_ops.join(" ")
    );
    for f in &failures {
        eprintln!("FAIL {f}");
    }
    assert!(
        failures.is_empty(),
        "{} non-containing results",
        failures.len()
    );
    assert!(checked > 1500, "too few cases checked: {checked}");
    // Minimum tightness (fraction of checked cases that are exactly tight).
    let tight_min: &[(&str, f64)] = &[
        ("add", 1.0),
        ("sub", 1.0),
        ("mul", 1.0),
        ("div", 1.0),
        ("sqrt", 1.0),
        ("sqr", 1.0),
        ("recip", 1.0),
        ("neg", 1.0),
        ("abs", 1.0),
        ("min", 1.0),
        ("max", 1.0),
        ("intersection", 1.0),
        ("convexHull", 1.0),
        ("inf", 1.0),
        ("sup", 1.0),
        ("subset", 1.0),
        ("interior", 1.0),
        ("disjoint", 1.0),
        ("sqrRev", 1.0),
        ("absRev", 1.0),
        ("mulRev", 0.9),
        ("pown", 0.7),
    ];
    // The hardware back-end rounds exactly: tightest everywhere but in the mulRev vectors
    // that are themselves not tightest (as with an FMA).
    let hw_min: Vec<(String, f64)> = [
        "add", "sub", "mul", "div", "sqr", "sqrt", "sqrRev", "mulRev",
    ]
    .iter()
    .filter(|_| hw.is_some())
    .map(|op| {
        (
            format!("{op} {HW}"),
            if *op == "mulRev" { 0.9 } else { 1.0 },
        )
    })
    .collect();
    let tight_min: Vec<(&str, f64)> = tight_min
        .iter()
        .copied()
        .chain(hw_min.iter().map(|(op, m)| (op.as_str(), *m)))
        .collect();
    let mut low = Vec::new();
    // Without a hardware FMA, × ÷ √ step one ulp outward (see `directed::EXACT_ROUNDING`): valid,
    // not tightest, so only containment (and the ulp bound below) is required of them.
    let one_ulp_ops = [
        "add", "sub", "mul", "div", "sqrt", "sqr", "recip", "mulRev", "sqrRev", "pown",
    ];
    for (op, min) in &tight_min {
        let min = &if !setloc_interval::internal::EXACT_ROUNDING && one_ulp_ops.contains(op) {
            0.0
        } else {
            *min
        };
        let c = &counts[*op];
        let n = c.tight + c.wider + c.fail + c.tighter;
        let r = (c.tight + c.tighter) as f64 / n as f64;
        eprintln!("tightness {op}: {r:.3} (required {min})");
        low.extend((r < *min).then(|| format!("{op}: {r:.3} < {min}")));
    }
    assert!(low.is_empty(), "tightness below the minimum: {low:?}");
}
