//! The rigorous part: interval Gauss–Seidel steps with a given row combination `λ`, and the
//! emptiness certificate, enclosing `Σₜ λₜ xₜ` outward ([`combine`]).

use setloc_interval::internal::{down, up};
use setloc_interval::{Interval, div_rev_hull};

/// The system `A·d ∈ b` (`A` row-major m×n) as the Gauss–Seidel steps read it.
pub(super) struct System<'a> {
    pub(super) a: &'a [Interval],
    pub(super) b: &'a [Interval],
    pub(super) n: usize,
}

impl System<'_> {
    /// `Σ λₖ (column j)ₖ` over the terms `(k, λₖ)` (column `n` is b), see [`combine`].
    fn combine(&self, terms: &[(usize, f64)], j: usize) -> Interval {
        combine(terms.iter().map(|&(k, l)| {
            let x = if j < self.n {
                self.a[k * self.n + j]
            } else {
                self.b[k]
            };
            let (lo, hi) = (x.inf(), x.sup());
            (l, lo, hi, lo.abs().max(hi.abs()))
        }))
    }
}

/// True if the combination `λ` proves `A·d ∈ b` has no solution in the box:
/// `0 ∉ λ·b − Σⱼ (λA)ⱼ dⱼ` (for every solution, `Σⱼ (λA)ⱼ dⱼ = λ·(A d) ∈ λ·b`).
pub(super) fn certifies_empty(sys: &System, d: &[Interval], terms: &[(usize, f64)]) -> bool {
    let n = d.len();
    let mut lhs = Interval::ZERO;
    for (j, dj) in d.iter().enumerate() {
        lhs += sys.combine(terms, j) * *dj;
    }
    (lhs & sys.combine(terms, n)).is_empty()
}

/// The combination `λ` of the usable `rows` as terms `(row of A, λₜ)`, zeros left out; false
/// if some `λₜ` is not finite.
pub(super) fn support(lam: &[f64], rows: &[usize], terms: &mut Vec<(usize, f64)>) -> bool {
    terms.clear();
    for (&l, &k) in lam.iter().zip(rows) {
        if !l.is_finite() {
            return false;
        }
        if l != 0.0 {
            terms.push((k, l));
        }
    }
    true
}

/// One Gauss–Seidel step on `dᵢ` with the combination `λ` of the usable rows:
/// `(λA)ᵢ dᵢ ∈ λb − Σ_{j≠i} (λA)ⱼ dⱼ`. False if `dᵢ` becomes empty.
pub(super) fn gs_step(i: usize, sys: &System, d: &mut [Interval], terms: &[(usize, f64)]) -> bool {
    let n = d.len();
    let mut rhs = sys.combine(terms, n);
    let mut ci = Interval::ZERO;
    for (j, dj) in d.iter().enumerate() {
        let cj = sys.combine(terms, j);
        if j == i {
            ci = cj;
        } else {
            rhs -= cj * *dj;
        }
    }
    if ci.contains(0.0) {
        return true;
    }
    d[i] = div_rev_hull(rhs, ci, d[i]);
    !d[i].is_empty()
}

/// `Σₜ λₜ xₜ` for finite reals `λₜ` and bounded intervals `xₜ = [loₜ, hiₜ]`, given as terms
/// `(λₜ, loₜ, hiₜ, magₜ)` with `magₜ = max(|loₜ|, |hiₜ|)`, enclosed by two plain floating-point dot products and one
/// error bound instead of an outward-rounded operation per term. Each bound is `Σₜ λₜ eₜ` with
/// `eₜ` the end of `xₜ` that `λₜ`'s sign selects; recursive summation of `m` rounded products
/// errs by at most `γₘ Σ |λₜ eₜ|`, `γₘ = m·u/(1 − m·u) < (m + 1)·2⁻⁵³` for `m·u < 1/2` (Higham,
/// *Accuracy and Stability*, §3.1), plus at most `m` underflows of `2⁻¹⁰⁷⁴` each. The bound
/// used, `(m + 1)·2⁻⁵² · Σ |λₜ|·magₜ + m·2⁻¹⁰²²`, at least doubles both (`|λₜ eₜ| ≤ |λₜ|·magₜ`),
/// which also covers the rounding of that sum and of the bound's own computation (then
/// stepped up once more).
#[inline]
pub(super) fn combine(terms: impl Iterator<Item = (f64, f64, f64, f64)>) -> Interval {
    let (mut sl, mut sh, mut sm) = (0.0f64, 0.0f64, 0.0f64);
    let mut count = 0usize;
    for (l, a, b, m) in terms {
        let (ea, eb) = if l >= 0.0 { (a, b) } else { (b, a) };
        sl += l * ea;
        sh += l * eb;
        sm += l.abs() * m;
        count += 1;
    }
    let mf = count as f64;
    let err = up((mf + 1.0) * f64::EPSILON * sm + mf * f64::MIN_POSITIVE);
    if !err.is_finite() {
        return Interval::ENTIRE; // overflow somewhere: give up tightness, keep validity
    }
    Interval::new(down(sl - err), up(sh + err))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combine_encloses_the_exact_sum() {
        // λₜ = aₜ·2⁻³⁰, xₜ = bₜ·2⁻⁴⁰ with |aₜ|, |bₜ| < 2⁵²: every product is an integer at scale
        // 2⁻⁷⁰ and the exact sum fits in an i128; the enclosure must contain it.
        let mut rnd = crate::test_rng::xorshift(987654321);
        for _ in 0..20000 {
            let m = 1 + (rnd() % 12) as usize;
            let mut lam = Vec::new();
            let mut xs = Vec::new();
            let (mut lo_exact, mut hi_exact) = (0i128, 0i128);
            for _ in 0..m {
                let a = (rnd() >> 12) as i64 * if rnd() & 1 == 0 { 1 } else { -1 };
                let b1 = (rnd() >> (12 + rnd() % 40)) as i64 * if rnd() & 1 == 0 { 1 } else { -1 };
                let b2 = b1 + (rnd() >> (12 + rnd() % 45)) as i64;
                let l = a as f64 * 2f64.powi(-30);
                lam.push(l);
                xs.push(Interval::new(
                    b1 as f64 * 2f64.powi(-40),
                    b2 as f64 * 2f64.powi(-40),
                ));
                let (p1, p2) = (a as i128 * b1 as i128, a as i128 * b2 as i128);
                lo_exact += p1.min(p2);
                hi_exact += p1.max(p2);
            }
            let lo_e: Vec<f64> = xs.iter().map(|x| x.inf()).collect();
            let hi_e: Vec<f64> = xs.iter().map(|x| x.sup()).collect();
            let mag: Vec<f64> = xs.iter().map(|x| x.mag()).collect();
            let c = combine((0..m).map(|t| (lam[t], lo_e[t], hi_e[t], mag[t])));
            // Exact comparison at scale 2⁷⁰ (multiplying by a power of two is exact): for an
            // integer E, L ≤ E ⟺ ⌊L⌋ ≤ E and H ≥ E ⟺ ⌈H⌉ ≥ E; both are integral f64 far
            // below 2¹²⁷, so they convert to i128 exactly.
            let scale = 2f64.powi(70);
            let (lo, hi) = ((c.inf() * scale).floor(), (c.sup() * scale).ceil());
            assert!(lo.is_finite() && hi.is_finite(), "{c:?}");
            assert!(lo as i128 <= lo_exact && hi_exact <= hi as i128, "{c:?}");
        }
    }
}
