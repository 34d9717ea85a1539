//! Shared helpers for the integration tests: an arbitrary-precision oracle (astro-float, whose
//! operations and functions are correctly rounded in every rounding mode) and rigorous
//! comparisons of its results with `f64` interval bounds.

#![allow(dead_code)]

pub mod widths;

use astro_float::{BigFloat, Consts, Radix, RoundingMode};
use setloc_interval::Interval;

/// Working precision of the oracle, in bits.
pub const P: usize = 320;

/// The oracle: a constants cache plus helpers. Not `Sync`; make one per test.
pub struct Oracle {
    pub cc: Consts,
    /// Working precision in bits ([`P`] unless made [`Oracle::with_precision`]).
    pub p: usize,
}

/// An enclosure `[lo, hi]` of an exact real value, as two big floats (or a NaN marker).
#[derive(Clone)]
pub struct Big {
    pub lo: BigFloat,
    pub hi: BigFloat,
}

impl Default for Oracle {
    fn default() -> Self {
        Self::new()
    }
}

impl Oracle {
    pub fn new() -> Self {
        Self::with_precision(P)
    }

    /// An oracle computing at `p` bits: every result is still a rigorous enclosure (directed
    /// roundings), only wider; 128 bits are ample against `f64` bounds and several times
    /// faster for the transcendental functions.
    pub fn with_precision(p: usize) -> Self {
        Oracle {
            cc: Consts::new().expect("astro-float constants cache"),
            p,
        }
    }

    pub fn exact(x: f64) -> BigFloat {
        big(x, P)
    }

    /// Enclosure of `op` computed twice, rounded down and up.
    fn both(&mut self, f: impl Fn(RoundingMode, &mut Consts) -> BigFloat) -> Big {
        let lo = f(RoundingMode::Down, &mut self.cc);
        let hi = f(RoundingMode::Up, &mut self.cc);
        Big { lo, hi }
    }

    pub fn add(&mut self, a: f64, b: f64) -> Big {
        let p = self.p;
        let (a, b) = (Self::exact(a), Self::exact(b));
        self.both(|rm, _| a.add(&b, p, rm))
    }
    pub fn sub(&mut self, a: f64, b: f64) -> Big {
        let p = self.p;
        let (a, b) = (Self::exact(a), Self::exact(b));
        self.both(|rm, _| a.sub(&b, p, rm))
    }
    pub fn mul(&mut self, a: f64, b: f64) -> Big {
        let p = self.p;
        let (a, b) = (Self::exact(a), Self::exact(b));
        self.both(|rm, _| a.mul(&b, p, rm))
    }
    pub fn div(&mut self, a: f64, b: f64) -> Big {
        let p = self.p;
        let (a, b) = (Self::exact(a), Self::exact(b));
        self.both(|rm, _| a.div(&b, p, rm))
    }
    pub fn sqrt(&mut self, a: f64) -> Big {
        let p = self.p;
        let a = Self::exact(a);
        self.both(|rm, _| a.sqrt(p, rm))
    }
    pub fn powi(&mut self, a: f64, n: i32) -> Big {
        let p = self.p;
        let x = Self::exact(a);
        let m = n.unsigned_abs() as usize;
        // Precision high enough that x^m is exact for small m; else correctly rounded.
        let pos = self.both(|rm, _| x.powi(m, 4 * p, rm));
        if n >= 0 {
            return pos;
        }
        let one = BigFloat::from_f64(1.0, P);
        // 1 / s is decreasing in s on each sign, and t^m ∈ [pos.lo, pos.hi] has one sign.
        Big {
            lo: one.div(&pos.hi, p, RoundingMode::Down),
            hi: one.div(&pos.lo, p, RoundingMode::Up),
        }
    }
    pub fn exp(&mut self, a: f64) -> Big {
        let p = self.p;
        let a = Self::exact(a);
        self.both(|rm, cc| a.exp(p, rm, cc))
    }
    pub fn ln(&mut self, a: f64) -> Big {
        let p = self.p;
        let a = Self::exact(a);
        self.both(|rm, cc| a.ln(p, rm, cc))
    }
    /// sin with enough precision for huge arguments (astro-float reduces exactly given precision
    /// covering the exponent; we add the binary exponent to the precision).
    pub fn sin(&mut self, a: f64) -> Big {
        let p = trig_prec(a, self.p);
        let a = big(a, p);
        self.both(|rm, cc| a.sin(p, rm, cc))
    }
    pub fn cos(&mut self, a: f64) -> Big {
        let p = trig_prec(a, self.p);
        let a = big(a, p);
        self.both(|rm, cc| a.cos(p, rm, cc))
    }
    /// atan2(y, x) from atan and π (enclosures combined with directed roundings).
    pub fn atan2(&mut self, y: f64, x: f64) -> Big {
        let p = self.p;
        let pi_lo = self.pi(RoundingMode::Down);
        let pi_hi = self.pi(RoundingMode::Up);
        let zero = BigFloat::from_f64(0.0, P);
        if x == 0.0 {
            let half = BigFloat::from_f64(0.5, P);
            let (l, h) = (
                pi_lo.mul(&half, p, RoundingMode::Down),
                pi_hi.mul(&half, p, RoundingMode::Up),
            );
            return if y > 0.0 {
                Big { lo: l, hi: h }
            } else {
                Big {
                    lo: h.neg(),
                    hi: l.neg(),
                }
            };
        }
        if y == 0.0 {
            return if x > 0.0 {
                Big {
                    lo: zero.clone(),
                    hi: zero,
                }
            } else {
                Big {
                    lo: pi_lo,
                    hi: pi_hi,
                }
            };
        }
        // q = y / x enclosed; atan increasing.
        let (yb, xb) = (Self::exact(y), Self::exact(x));
        let ql = yb.div(&xb, p, RoundingMode::Down);
        let qh = yb.div(&xb, p, RoundingMode::Up);
        let al = ql.atan(p, RoundingMode::Down, &mut self.cc);
        let ah = qh.atan(p, RoundingMode::Up, &mut self.cc);
        if x > 0.0 {
            Big { lo: al, hi: ah }
        } else if y > 0.0 {
            Big {
                lo: al.add(&pi_lo, p, RoundingMode::Down),
                hi: ah.add(&pi_hi, p, RoundingMode::Up),
            }
        } else {
            Big {
                lo: al.sub(&pi_hi, p, RoundingMode::Down),
                hi: ah.sub(&pi_lo, p, RoundingMode::Up),
            }
        }
    }
    pub fn pi(&mut self, rm: RoundingMode) -> BigFloat {
        let p = self.p;
        self.cc.pi(p, rm)
    }

    /// Parse a decimal literal to an enclosure `[round_down, round_up]` at high precision.
    pub fn parse_dec(&mut self, s: &str) -> Big {
        let p = self.p;
        let lo = BigFloat::parse(s, Radix::Dec, 4 * p, RoundingMode::Down, &mut self.cc);
        let hi = BigFloat::parse(s, Radix::Dec, 4 * p, RoundingMode::Up, &mut self.cc);
        Big { lo, hi }
    }
}

/// Exact conversion of a double (astro-float's `from_f64` mis-converts subnormals, so those are
/// scaled into the normal range first and scaled back exactly).
pub fn big(x: f64, p: usize) -> BigFloat {
    if x != 0.0 && x.is_finite() && x.abs() < f64::MIN_POSITIVE {
        let scaled = BigFloat::from_f64(x * 2f64.powi(600), p);
        let k = BigFloat::from_f64(2f64.powi(-600), p);
        scaled.mul(&k, p, RoundingMode::None)
    } else {
        BigFloat::from_f64(x, p)
    }
}

fn trig_prec(a: f64, p: usize) -> usize {
    let e = if a == 0.0 || !a.is_finite() {
        0
    } else {
        a.abs().log2().max(0.0) as usize
    };
    p + e + 64
}

/// `x ≤ b` as reals (`x` a double).
pub fn le(x: f64, b: &BigFloat) -> bool {
    if x == f64::NEG_INFINITY {
        return true;
    }
    if x == f64::INFINITY {
        return false;
    }
    matches!(big(x, P).cmp(b), Some(c) if c <= 0)
}

/// `b ≤ x` as reals.
pub fn ge(x: f64, b: &BigFloat) -> bool {
    if x == f64::INFINITY {
        return true;
    }
    if x == f64::NEG_INFINITY {
        return false;
    }
    matches!(big(x, P).cmp(b), Some(c) if c >= 0)
}

/// True if the interval certainly contains the exact value enclosed by `v`.
pub fn encloses(i: Interval, v: &Big) -> bool {
    !i.is_empty() && !v.lo.is_nan() && !v.hi.is_nan() && le(i.inf(), &v.lo) && ge(i.sup(), &v.hi)
}

/// Number of doubles strictly between `a` and `b` plus one (ulp distance), for `a ≤ b` finite.
pub fn ulps(a: f64, b: f64) -> u64 {
    fn key(x: f64) -> i64 {
        let bits = x.to_bits() as i64;
        if bits < 0 { i64::MIN - bits } else { bits }
    }
    (key(b) - key(a)).unsigned_abs()
}
