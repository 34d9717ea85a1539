//! Intervals drawn by width class (a point up to the whole line) and the points to check in
//! them, for the oracle tests of every operation at every width: soundness bugs hide at wide
//! widths (an enclosure switching to a shortcut at 2π, a reduction that loses a period), so the
//! draws cover them as densely as the narrow ones.

use setloc_interval::Interval;
use std::collections::BTreeMap;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// xorshift64 (Marsaglia): reproducible draws, no dependency.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    pub fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[self.below(xs.len() as u64) as usize]
    }
    pub fn sign(&mut self) -> f64 {
        if self.next().is_multiple_of(2) {
            1.0
        } else {
            -1.0
        }
    }
}

/// How wide a drawn interval is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Width {
    /// `[a, a]`.
    Point,
    /// Width `10⁻¹⁵ … 10⁻³` (relative to 1, absolute at large magnitudes).
    Narrow,
    /// Width `0.01 … 1`.
    Unit,
    /// Width `1 … 10`, with the trigonometric thresholds exactly: `π`, `2π`, `6`, `3`, `10`
    /// and their neighbouring doubles.
    Wide,
    /// Width `10⁶ … 10³⁰⁸` (up to `[−MAX, MAX]`).
    Huge,
    /// `[a, +∞]` or `[−∞, a]`.
    HalfLine,
    /// `[−∞, +∞]`.
    Entire,
}

pub const ALL_WIDTHS: [Width; 7] = [
    Width::Point,
    Width::Narrow,
    Width::Unit,
    Width::Wide,
    Width::Huge,
    Width::HalfLine,
    Width::Entire,
];

/// The widths of [`Width::Wide`] where trigonometric enclosures change method.
pub fn special_wide_widths() -> [f64; 15] {
    [
        6.0,
        6.0f64.next_down(),
        6.0f64.next_up(),
        TAU,
        TAU.next_down(),
        TAU.next_up(),
        PI,
        PI.next_down(),
        PI.next_up(),
        3.0,
        3.0f64.next_down(),
        3.0f64.next_up(),
        10.0,
        2.0 * PI + 1e-9,
        1.5 * PI,
    ]
}

/// A lower endpoint: small, next to a multiple of π/2, around 10⁶, 2⁵³, 10¹⁵, 10³⁰⁰, or `MAX`.
pub fn start(rng: &mut Rng) -> f64 {
    let s = rng.sign();
    match rng.below(10) {
        0..=2 => s * rng.unit() * 10.0,
        3 | 4 => {
            // k·π/2 and its neighbours (where sin, cos have extrema and zeros).
            let k = (rng.below(33) as f64 - 16.0) * FRAC_PI_2;
            match rng.below(4) {
                0 => k,
                1 => k.next_up(),
                2 => k.next_down(),
                _ => k + s * 1e-9 * rng.unit(),
            }
        }
        5 => 0.0,
        6 => s * 1e6 * (1.0 + rng.unit()),
        7 => s * 2f64.powi(53) * (1.0 + rng.unit()),
        8 => s * 10f64.powf(15.0 + rng.unit() * 285.0),
        _ => s * f64::MAX * (0.5 + 0.5 * rng.unit()),
    }
}

/// An interval of class `w` starting near [`start`] (going up or down from it).
pub fn interval(rng: &mut Rng, w: Width) -> Interval {
    let a = start(rng);
    let width = match w {
        Width::Point => 0.0,
        Width::Narrow => 10f64.powf(-15.0 + 12.0 * rng.unit()) * a.abs().max(1.0),
        Width::Unit => 10f64.powf(-2.0 + 2.0 * rng.unit()),
        Width::Wide => {
            if rng.next().is_multiple_of(2) {
                rng.pick(&special_wide_widths())
            } else {
                1.0 + 9.0 * rng.unit()
            }
        }
        Width::Huge => match rng.below(4) {
            0 => 1e6 * (1.0 + rng.unit()),
            1 => 1e15,
            2 => 10f64.powf(6.0 + 302.0 * rng.unit()),
            _ => return Interval::new(-f64::MAX, f64::MAX),
        },
        Width::HalfLine => {
            let a = a.clamp(-f64::MAX, f64::MAX);
            return if rng.next().is_multiple_of(2) {
                Interval::new(a, f64::INFINITY)
            } else {
                Interval::new(f64::NEG_INFINITY, a)
            };
        }
        Width::Entire => return Interval::ENTIRE,
    };
    // Up or down from `a`; a bound past MAX is clamped (a finite interval stays finite).
    let (lo, hi) = if rng.next().is_multiple_of(2) {
        (a, (a + width).min(f64::MAX))
    } else {
        ((a - width).max(-f64::MAX), a)
    };
    Interval::new(lo, hi)
}

/// An interval of a random class (each class equally often).
pub fn any_interval(rng: &mut Rng) -> (Width, Interval) {
    let w = rng.pick(&ALL_WIDTHS);
    (w, interval(rng, w))
}

/// Finite points of `x` to check: its finite endpoints, random interior points (uniform and,
/// on long intervals, log-uniform in magnitude), and the doubles at and next to the multiples
/// of π/2 inside (the extrema and zeros of sin and cos), a few from each end.
pub fn points(rng: &mut Rng, x: Interval) -> Vec<f64> {
    let mut v = Vec::new();
    let (l, h) = (x.inf(), x.sup());
    for e in [l, h] {
        if e.is_finite() {
            v.push(e);
        }
    }
    let (fl, fh) = (l.max(-f64::MAX), h.min(f64::MAX));
    for _ in 0..2 {
        let t = rng.unit();
        let m = fl + (fh - fl) * t;
        let m = if m.is_finite() {
            m
        } else {
            fl * (1.0 - t) + fh * t
        };
        v.push(m.clamp(fl, fh));
        // Log-uniform magnitude, either sign, clamped inside.
        let g = rng.sign() * 10f64.powf(rng.unit() * 616.0 - 308.0);
        v.push(g.clamp(fl, fh));
    }
    // Multiples of π/2 inside x, within ±2⁵⁰ (beyond, k·π/2 in f64 is no nearer an extremum
    // than any other double).
    let lim = 2f64.powi(50);
    let (ql, qh) = (fl.max(-lim), fh.min(lim));
    if ql <= qh {
        let k0 = (ql / FRAC_PI_2).ceil() - 1.0;
        let k1 = (qh / FRAC_PI_2).floor() + 1.0;
        let mut ks = Vec::new();
        for d in 0..3 {
            ks.push(k0 + d as f64);
            ks.push(k1 - d as f64);
        }
        if k1 - k0 > 6.0 {
            ks.push((k0 + (k1 - k0) * rng.unit()).round());
        }
        for k in ks {
            let p = k * FRAC_PI_2;
            for q in [p, p.next_up(), p.next_down()] {
                if x.contains(q) {
                    v.push(q);
                }
            }
        }
    }
    v
}

/// `z0` (a target containing the exact value) widened to width class `w`.
pub fn widen(rng: &mut Rng, z0: Interval, w: Width) -> Interval {
    let d = match w {
        Width::Point => return z0,
        Width::Narrow => 10f64.powf(-15.0 + 12.0 * rng.unit()) * z0.mag().clamp(1.0, f64::MAX),
        Width::Unit => 10f64.powf(-2.0 + 2.0 * rng.unit()),
        Width::Wide => 1.0 + 9.0 * rng.unit(),
        Width::Huge => 10f64.powf(6.0 + 302.0 * rng.unit()),
        Width::HalfLine => {
            return if rng.next().is_multiple_of(2) {
                Interval::new(z0.inf(), f64::INFINITY)
            } else {
                Interval::new(f64::NEG_INFINITY, z0.sup())
            };
        }
        Width::Entire => return Interval::ENTIRE,
    };
    // The extra width below and above (rounded outward: still ⊇ z0): all on one side a
    // third of the time each, so that the other bound stays as tight as z0's.
    let t = match rng.below(3) {
        0 => 0.0,
        1 => 1.0,
        _ => rng.unit(),
    };
    z0 | Interval::new(
        setloc_interval::internal::down(z0.inf() - d * t),
        setloc_interval::internal::up(z0.sup() + d * (1.0 - t)),
    )
}

/// Cases drawn per width class, printed at the end of a test.
#[derive(Default)]
pub struct Coverage {
    cases: BTreeMap<String, usize>,
    targets: BTreeMap<String, usize>,
    checks: usize,
}

impl Coverage {
    /// One case (an interval, or a pair) of the classes named by `label`.
    pub fn case(&mut self, label: impl Into<String>) {
        *self.cases.entry(label.into()).or_default() += 1;
    }
    /// One target (of a reverse operation) of class `w`.
    pub fn target(&mut self, w: Width) {
        *self.targets.entry(format!("{w:?}")).or_default() += 1;
    }
    /// One containment checked.
    pub fn check(&mut self) {
        self.checks += 1;
    }
    /// `n` containments checked.
    pub fn checked(&mut self, n: usize) {
        self.checks += n;
    }
    pub fn checks(&self) -> usize {
        self.checks
    }
    /// Prints the counts and asserts that every class in `required` was drawn.
    pub fn report(&self, test: &str, required: &[Width]) {
        let total: usize = self.cases.values().sum();
        eprintln!(
            "{test}: {total} cases, {} containments checked; cases by width class: {:?}",
            self.checks, self.cases
        );
        if !self.targets.is_empty() {
            eprintln!("  targets z by width class: {:?}", self.targets);
            for w in required {
                assert!(
                    self.targets.contains_key(&format!("{w:?}")),
                    "{test}: no target of width class {w:?}"
                );
            }
        }
        for w in required {
            let name = format!("{w:?}");
            assert!(
                self.cases.keys().any(|k| k.contains(&name)),
                "{test}: no case of width class {name}"
            );
        }
    }
}
