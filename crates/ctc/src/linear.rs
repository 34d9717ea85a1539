//! Preconditioned interval Gauss–Seidel on a linearisation `A·d ∈ b` (`A` m×n, `m ≥ n` typical).
//!
//! The centred form gives, for every feasible `x`, `A·(x − m) ∈ b` with `A` the interval
//! Jacobian over the box and `b = Y − f(m)`. Contracting each row alone cannot see that two
//! constraints disagree about a shared variable; combining the rows with a vector `λ` such that
//! the combined coefficient of `dᵢ` is ≈ 1 and the others ≈ 0 narrows `dᵢ` to about the width of
//! `λ·b` — the joint information of all constraints. Two ways to choose `λ`:
//!
//! * **weighted least squares** (default): one `λ` per variable, a row of the pseudo-inverse of
//!   `W·mid(A)` with rows weighted by 1/wid(b) and the box as prior rows;
//! * **linear programs** ([`LinearScratch::with_lp`]): per variable and direction, the `λ` that
//!   the dual of `min / max dᵢ` over the linearisation finds optimal, i.e. the hull of the
//!   (mid-point) polytope, which least squares cannot follow when different rows cut the set
//!   on either side.
//!
//! Validity does not depend on `λ` at all: for any real `λ`, `Σₖ λₖ (A d)ₖ ∈ Σₖ λₖ bₖ`, and
//! interval arithmetic encloses `Σⱼ (Σₖ λₖ Aₖⱼ) dⱼ`. So `λ` is computed in plain `f64` (and the
//! LP by a plain simplex); only the final step ([`gs_step`]) is outward-rounded. Written by
//! hand: the systems are tiny (3–6 unknowns, ~10 rows) and solved millions of times, where
//! general LP crates allocate per problem and do not expose the dual solution.

use setloc_interval::round::{down, up};
use setloc_interval::{Interval, div_rev_hull};

/// Reusable scratch for [`precond_gauss_seidel`] (no allocation once sized).
#[derive(Clone, Debug, Default)]
pub struct LinearScratch {
    lp: bool,
    tab: Vec<f64>,
    cost: Vec<f64>,
    basis: Vec<usize>,
    xb: Vec<f64>,
    red: Vec<f64>,
    cscale: Vec<f64>,
    mid: Vec<f64>,
    weights: Vec<f64>,
    rows: Vec<usize>,
    raw: Vec<f64>,
    slack: Vec<f64>,
    sys: Compact,
    lam: Vec<f64>,
    normal: Vec<f64>,
    pinv: Vec<f64>,
}

/// Contracts `d` (length n) with `A·d ∈ b`, `A` row-major m×n. Rows with an unbounded entry are
/// ignored. Returns false if the system has no solution in `d`.
pub fn precond_gauss_seidel(
    a: &[Interval],
    b: &[Interval],
    d: &mut [Interval],
    s: &mut LinearScratch,
) -> bool {
    let n = d.len();
    let m = b.len();
    debug_assert_eq!(a.len(), m * n);
    s.rows.clear();
    for k in 0..m {
        if b[k].is_bounded() && a[k * n..(k + 1) * n].iter().all(|x| x.is_bounded()) {
            s.rows.push(k);
        }
    }
    let r = s.rows.len();
    if r == 0 || n == 0 {
        return true;
    }
    if s.lp {
        return lp_gauss_seidel(a, b, d, s);
    }
    // M = W·mid(A) on the usable rows (r×n), N = MᵀM + δI (n×n). The weights W = 1/wid(bₖ)
    // make P = N⁻¹Mᵀ·W a weighted least-squares inverse: rows known precisely count more, so
    // the combined right-hand side λ·b is narrow (unweighted, one loose row — a ±5 cm range
    // among sub-pixel image rows — widens every combination).
    s.weights.clear();
    let wmax = s.rows.iter().map(|&k| b[k].wid()).fold(0.0, f64::max);
    for &k in &s.rows {
        let w = b[k].wid().max(1e-9 * wmax);
        s.weights.push(if w > 0.0 { 1.0 / w } else { 1.0 });
    }
    s.mid.clear();
    for (t, &k) in s.rows.iter().enumerate() {
        let w = s.weights[t];
        s.mid
            .extend(a[k * n..(k + 1) * n].iter().map(|x| w * x.mid()));
    }
    s.normal.clear();
    s.normal.resize(n * n, 0.0);
    for i in 0..n {
        for j in 0..n {
            s.normal[i * n + j] = (0..r).map(|k| s.mid[k * n + i] * s.mid[k * n + j]).sum();
        }
    }
    let trace: f64 = (0..n).map(|i| s.normal[i * n + i]).sum();
    if !(trace > 0.0 && trace.is_finite()) {
        return true;
    }
    // The box is information too: `dⱼ ∈ [dⱼ]` as a row of weight 1/wid(dⱼ). In the normal
    // matrix it adds 1/wid(dⱼ)² to the diagonal; the combination λ then no longer cancels
    // every other coefficient exactly, but leaves small multiples of the narrow variables (a
    // measured attitude) that the Gauss–Seidel step below bounds by their widths.
    for (i, di) in d.iter().enumerate() {
        let w = di.wid();
        let prior = if w > 0.0 && w.is_finite() {
            1.0 / (w * w)
        } else {
            0.0
        };
        s.normal[i * n + i] += 1e-12 * trace + prior.min(1e12 * trace);
    }
    // P = N⁻¹ Mᵀ (n×r) by Gauss–Jordan with partial pivoting on [N | Mᵀ].
    s.pinv.clear();
    s.pinv.resize(n * r, 0.0);
    for i in 0..n {
        for k in 0..r {
            s.pinv[i * r + k] = s.mid[k * n + i];
        }
    }
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&p, &q| {
                s.normal[p * n + col]
                    .abs()
                    .total_cmp(&s.normal[q * n + col].abs())
            })
            .unwrap();
        let pv = s.normal[piv * n + col];
        if pv.abs() <= 1e-300 {
            return true; // numerically singular: no preconditioner, nothing lost
        }
        if piv != col {
            for j in 0..n {
                s.normal.swap(piv * n + j, col * n + j);
            }
            for k in 0..r {
                s.pinv.swap(piv * r + k, col * r + k);
            }
        }
        for row in 0..n {
            if row == col {
                continue;
            }
            let f = s.normal[row * n + col] / pv;
            if f == 0.0 {
                continue;
            }
            for j in 0..n {
                s.normal[row * n + j] -= f * s.normal[col * n + j];
            }
            for k in 0..r {
                s.pinv[row * r + k] -= f * s.pinv[col * r + k];
            }
        }
    }
    for i in 0..n {
        let pv = s.normal[i * n + i];
        for k in 0..r {
            s.pinv[i * r + k] *= s.weights[k] / pv;
        }
    }
    // Gauss–Seidel on the preconditioned system, one variable at a time.
    s.sys.build(a, b, n, &s.rows);
    for i in 0..n {
        let lam = &s.pinv[i * r..(i + 1) * r];
        if lam.iter().any(|l| !l.is_finite()) {
            continue;
        }
        if !gs_step(i, &s.sys, d, lam) {
            return false;
        }
    }
    true
}

/// The Gauss–Seidel steps with the combinations the linear programs find best: for each
/// variable, the one bounding it from below and the one bounding it from above
/// ([`lp_combination`]; each valid on its own, as any combination is). They supersede the
/// least-squares one (same hulls on the drone problems, 6 % fewer instructions without it).
fn lp_gauss_seidel(
    a: &[Interval],
    b: &[Interval],
    d: &mut [Interval],
    s: &mut LinearScratch,
) -> bool {
    let n = d.len();
    s.sys.build(a, b, n, &s.rows);
    // mid(A) and each row's slack: what the width of A can cost over the box.
    s.raw.clear();
    s.slack.clear();
    for &k in &s.rows {
        let row = &a[k * n..(k + 1) * n];
        s.raw.extend(row.iter().map(|x| x.mid()));
        let slack: f64 = row
            .iter()
            .zip(d.iter())
            .map(|(aj, dj)| aj.rad() * dj.mag())
            .sum();
        s.slack.push(slack);
    }
    for i in 0..n {
        for sign in [1.0, -1.0] {
            match lp_combination(i, sign, n, b, d, s) {
                Lp::Bound => {
                    if !gs_step(i, &s.sys, d, &s.lam) {
                        return false;
                    }
                }
                Lp::Infeasible => {
                    if certifies_empty(&s.sys, d, &s.lam) {
                        return false;
                    }
                }
                Lp::Nothing => {}
            }
        }
    }
    true
}

/// What [`lp_combination`] found.
enum Lp {
    /// An optimal combination, in `s.lam`.
    Bound,
    /// The linearisation (at mid(A)) looks infeasible: a certificate candidate in `s.lam`.
    Infeasible,
    /// Nothing usable (degenerate or numerically troubled).
    Nothing,
}

/// The combination of rows that bounds `sign·dᵢ` from below best, by the simplex method on the
/// dual of `min sign·dᵢ` s.t. `lₖ ≤ mid(Aₖ)·d ≤ uₖ`, `d ∈ [d]` (`[lₖ, uₖ]` = `bₖ` widened by
/// what the width of `Aₖ` can cost over the box):
/// `max Σ lₖpₖ − uₖqₖ + Σ inf(dⱼ)αⱼ − sup(dⱼ)βⱼ` s.t. `(p − q)·mid(A) + α − β = sign·eᵢ`,
/// all ≥ 0. The box columns `±eⱼ` give a feasible start (no phase 1). On return `s.lam` holds
/// `λ = p − q`. Only a heuristic for choosing `λ`: [`gs_step`] makes any `λ` rigorous.
fn lp_combination(
    i: usize,
    sign: f64,
    n: usize,
    b: &[Interval],
    d: &[Interval],
    s: &mut LinearScratch,
) -> Lp {
    let r = s.rows.len();
    // Columns: p_k (k < r), q_k, α_j, β_j.
    let cols = 2 * r + 2 * n;
    s.tab.clear();
    s.tab.resize(n * cols, 0.0);
    s.cost.clear();
    s.cost.resize(cols, f64::NEG_INFINITY);
    for t in 0..r {
        let k = s.rows[t];
        let (lo, hi) = (b[k].inf() - s.slack[t], b[k].sup() + s.slack[t]);
        s.cost[t] = lo;
        s.cost[r + t] = -hi;
        for j in 0..n {
            let v = s.raw[t * n + j];
            s.tab[j * cols + t] = v;
            s.tab[j * cols + r + t] = -v;
        }
    }
    for (j, dj) in d.iter().enumerate() {
        if !dj.is_bounded() {
            return Lp::Nothing;
        }
        s.cost[2 * r + j] = dj.inf();
        s.cost[2 * r + n + j] = -dj.sup();
        s.tab[j * cols + 2 * r + j] = 1.0;
        s.tab[j * cols + 2 * r + n + j] = -1.0;
    }
    // Start: basis α_j (β_i for sign −1 at row i); scale rows so the basis is the identity.
    s.basis.clear();
    s.xb.clear();
    for j in 0..n {
        let use_beta = j == i && sign < 0.0;
        let c = if use_beta { 2 * r + n + j } else { 2 * r + j };
        s.basis.push(c);
        if use_beta {
            for v in &mut s.tab[j * cols..(j + 1) * cols] {
                *v = -*v;
            }
        }
        s.xb.push(if j == i { 1.0 } else { 0.0 });
    }
    let scale = s.raw.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let tol = 1e-12 * scale;
    // Pricing scale per column (relative reduced costs), 0 for a column that may not enter.
    s.cscale.clear();
    s.cscale.extend(s.cost.iter().map(|&c| {
        if c == f64::NEG_INFINITY {
            0.0
        } else {
            1.0 / (1.0 + c.abs())
        }
    }));
    // Reduced costs c − c_B·B⁻¹A, kept up to date by the pivots; basic columns are at 0.
    s.red.clear();
    s.red.extend_from_slice(&s.cost);
    for (row, &c) in s.basis.iter().enumerate() {
        let cb = s.cost[c];
        for (rv, t) in s.red.iter_mut().zip(&s.tab[row * cols..(row + 1) * cols]) {
            *rv -= cb * t;
        }
    }
    for _ in 0..8 * cols {
        // Entering column: the largest scaled reduced cost (Dantzig).
        let mut enter = None;
        let mut best = 1e-12;
        for (v, (&rc, &w)) in s.red.iter().zip(&s.cscale).enumerate() {
            let rel = rc * w;
            if rel > best {
                best = rel;
                enter = Some(v);
            }
        }
        let Some(v) = enter else {
            // Optimal. The dual variables are the multipliers: λ = p − q, from the basis.
            s.lam.clear();
            s.lam.resize(r, 0.0);
            for (&c, &x) in s.basis.iter().zip(&s.xb) {
                add_multiplier(&mut s.lam, c, x);
            }
            return if s.lam.iter().all(|l| l.is_finite()) {
                Lp::Bound
            } else {
                Lp::Nothing
            };
        };
        // Ratio test.
        let mut leave = None;
        let mut ratio = f64::INFINITY;
        for row in 0..n {
            let a = s.tab[row * cols + v];
            if a > tol {
                let q = s.xb[row] / a;
                if q < ratio {
                    ratio = q;
                    leave = Some(row);
                }
            }
        }
        let Some(lr) = leave else {
            // Unbounded dual: the primal looks infeasible. The ray (column v up, the basis
            // along −B⁻¹a_v) is the certificate candidate.
            s.lam.clear();
            s.lam.resize(r, 0.0);
            add_multiplier(&mut s.lam, v, 1.0);
            for row in 0..n {
                add_multiplier(&mut s.lam, s.basis[row], -s.tab[row * cols + v]);
            }
            return if s.lam.iter().all(|l| l.is_finite()) {
                Lp::Infeasible
            } else {
                Lp::Nothing
            };
        };
        // Pivot on (lr, v): normalise the pivot row, eliminate v from the others and from the
        // reduced costs.
        let (before, rest) = s.tab.split_at_mut(lr * cols);
        let (prow, after) = rest.split_at_mut(cols);
        let pv = prow[v];
        for t in prow.iter_mut() {
            *t /= pv;
        }
        s.xb[lr] /= pv;
        let xl = s.xb[lr];
        let eliminate = |row: &mut [f64], x: &mut f64| {
            let f = row[v];
            if f != 0.0 {
                for (t, p) in row.iter_mut().zip(prow.iter()) {
                    *t -= f * p;
                }
                // Round-off could push a basic value below 0: keep the iterate feasible.
                *x = (*x - f * xl).max(0.0);
            }
        };
        for (row, chunk) in before.chunks_exact_mut(cols).enumerate() {
            eliminate(chunk, &mut s.xb[row]);
        }
        for (k, chunk) in after.chunks_exact_mut(cols).enumerate() {
            eliminate(chunk, &mut s.xb[lr + 1 + k]);
        }
        let f = s.red[v];
        for (rv, p) in s.red.iter_mut().zip(prow.iter()) {
            *rv -= f * p;
        }
        s.red[v] = 0.0;
        s.basis[lr] = v;
    }
    Lp::Nothing
}

/// The usable rows of `A·d ∈ b`, column by column, as plain bound arrays: column `j` of A is
/// `lo[j·r..(j+1)·r]`, `hi[…]`, and b is column `n`. `mag` holds `max(|lo|, |hi|)` for the
/// error bound of [`combine`]. Built once per joint step, read by every Gauss–Seidel step.
#[derive(Clone, Debug, Default)]
struct Compact {
    r: usize,
    lo: Vec<f64>,
    hi: Vec<f64>,
    mag: Vec<f64>,
}

impl Compact {
    fn build(&mut self, a: &[Interval], b: &[Interval], n: usize, rows: &[usize]) {
        self.r = rows.len();
        self.lo.clear();
        self.hi.clear();
        for j in 0..=n {
            for &k in rows {
                let x = if j < n { a[k * n + j] } else { b[k] };
                self.lo.push(x.inf());
                self.hi.push(x.sup());
            }
        }
        self.mag.clear();
        self.mag.extend(
            self.lo
                .iter()
                .zip(&self.hi)
                .map(|(l, h)| l.abs().max(h.abs())),
        );
    }

    /// `Σₜ λₜ (column j)ₜ`, see [`combine`].
    fn combine(&self, lam: &[f64], j: usize) -> Interval {
        let span = j * self.r..(j + 1) * self.r;
        combine(
            lam,
            &self.lo[span.clone()],
            &self.hi[span.clone()],
            &self.mag[span],
        )
    }
}

/// Adds `w` units of dual column `c` to the row multipliers `λ` (`r = λ.len()`): column `c < r`
/// is `pₖ` (+λₖ), `r ≤ c < 2r` is `qₖ` (−λₖ), the box columns `αⱼ, βⱼ` carry no row multiplier.
fn add_multiplier(lam: &mut [f64], c: usize, w: f64) {
    let r = lam.len();
    if c < r {
        lam[c] += w;
    } else if c < 2 * r {
        lam[c - r] -= w;
    }
}

/// True if the combination `λ` proves `A·d ∈ b` has no solution in the box:
/// `0 ∉ λ·b − Σⱼ (λA)ⱼ dⱼ` (for every solution, `Σⱼ (λA)ⱼ dⱼ = λ·(A d) ∈ λ·b`).
fn certifies_empty(sys: &Compact, d: &[Interval], lam: &[f64]) -> bool {
    let n = d.len();
    let mut lhs = Interval::ZERO;
    for (j, dj) in d.iter().enumerate() {
        lhs += sys.combine(lam, j) * *dj;
    }
    (lhs & sys.combine(lam, n)).is_empty()
}

/// One Gauss–Seidel step on `dᵢ` with the combination `λ` of the usable rows:
/// `(λA)ᵢ dᵢ ∈ λb − Σ_{j≠i} (λA)ⱼ dⱼ`. False if `dᵢ` becomes empty.
fn gs_step(i: usize, sys: &Compact, d: &mut [Interval], lam: &[f64]) -> bool {
    let n = d.len();
    let mut rhs = sys.combine(lam, n);
    let mut ci = Interval::ZERO;
    for (j, dj) in d.iter().enumerate() {
        let cj = sys.combine(lam, j);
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

impl LinearScratch {
    /// Scratch whose Gauss–Seidel step also bounds each variable, both ways, with the
    /// combination a small linear program finds optimal (see `lp_combination`).
    ///
    /// On Codac's drone in tight mode (six variables, ten image rows) it takes the hull from
    /// 0.050 / 0.053 / 0.029 to 0.023 / 0.021 / 0.013, within 1.15× of the true set's lower
    /// bound: least squares, one combination per variable, cannot follow a set whose faces are
    /// cut by different rows on either side.
    pub fn with_lp(mut self, on: bool) -> Self {
        self.lp = on;
        self
    }

    /// True if the linear programs are on.
    pub fn lp(&self) -> bool {
        self.lp
    }
}

/// `Σₜ λₜ xₜ` for finite reals `λₜ` and bounded intervals `xₜ = [loₜ, hiₜ]` (the usable
/// rows; `magₜ = max(|loₜ|, |hiₜ|)`), enclosed by two plain floating-point dot products and one
/// error bound instead of an outward-rounded operation per term. Each bound is `Σₜ λₜ eₜ` with
/// `eₜ` the end of `xₜ` that `λₜ`'s sign selects; recursive summation of `m` rounded products
/// errs by at most `γₘ Σ |λₜ eₜ|`, `γₘ = m·u/(1 − m·u) < (m + 1)·2⁻⁵³` for `m·u < 1/2` (Higham,
/// *Accuracy and Stability*, §3.1), plus at most `m` underflows of `2⁻¹⁰⁷⁴` each. The bound
/// used, `(m + 1)·2⁻⁵² · Σ |λₜ|·magₜ + m·2⁻¹⁰²²`, at least doubles both (`|λₜ eₜ| ≤ |λₜ|·magₜ`),
/// which also covers the rounding of that sum and of the bound's own computation (then
/// stepped up once more).
#[inline]
fn combine(lam: &[f64], lo: &[f64], hi: &[f64], mag: &[f64]) -> Interval {
    let (mut sl, mut sh, mut sm) = (0.0f64, 0.0f64, 0.0f64);
    for (((&l, &a), &b), &m) in lam.iter().zip(lo).zip(hi).zip(mag) {
        let (ea, eb) = if l >= 0.0 { (a, b) } else { (b, a) };
        sl += l * ea;
        sh += l * eb;
        sm += l.abs() * m;
    }
    let mf = lam.len().min(lo.len()) as f64;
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
    fn joint_rows_pin_a_point_that_single_rows_cannot() {
        // d1 + d2 ∈ [-0.01, 0.01], d1 − d2 ∈ [-0.01, 0.01] on d ∈ [-1, 1]²: each row alone
        // leaves d1, d2 ∈ [-1, 1]; together they pin |d1|, |d2| ≤ 0.01.
        let one = Interval::point(1.0);
        let a = [one, one, one, -one];
        let b = [Interval::new(-0.01, 0.01); 2];
        let mut d = [Interval::new(-1.0, 1.0); 2];
        assert!(precond_gauss_seidel(
            &a,
            &b,
            &mut d,
            &mut LinearScratch::default()
        ));
        assert!(d[0].mag() <= 0.0101 && d[1].mag() <= 0.0101, "{d:?}");
        assert!(d[0].contains(0.0) && d[1].contains(0.0));
    }

    #[test]
    fn keeps_every_solution_of_random_systems() {
        // Random 5×3 interval systems built around a known solution.
        let mut seed = 12345u64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..2000 {
            let sol = [rnd(), rnd(), rnd()];
            let mut a = Vec::new();
            let mut b = Vec::new();
            for _ in 0..5 {
                let mut row = 0.0;
                for s in sol {
                    let c = rnd();
                    let w = rnd().abs() * 0.1;
                    // The true coefficient c lies in the interval entry.
                    a.push(Interval::new(c - w, c + w));
                    row += c * s;
                }
                b.push(Interval::new(
                    row - 1e-9 - rnd().abs() * 0.05,
                    row + 1e-9 + rnd().abs() * 0.05,
                ));
            }
            for lp in [false, true] {
                let mut d = [Interval::new(-1.0, 1.0); 3];
                assert!(precond_gauss_seidel(
                    &a,
                    &b,
                    &mut d,
                    &mut LinearScratch::default().with_lp(lp)
                ));
                for (di, s) in d.iter().zip(sol) {
                    assert!(di.contains(s), "{d:?} lost {sol:?} (lp {lp})");
                }
            }
        }
    }

    #[test]
    fn lp_finds_the_polytope_hull() {
        // d1 ∈ [-1, 1], d2 ∈ [-1, 1] with d1 + d2 ∈ [0, 0.1] and d1 − d2 ∈ [0, 0.1]: the
        // feasible set is the square with corners (0, 0), (0.05, ±0.05), (0.1, 0); its hull is
        // d1 ∈ [0, 0.1], d2 ∈ [-0.05, 0.05].
        let p = Interval::point;
        let a = [p(1.0), p(1.0), p(1.0), p(-1.0)];
        let b = [Interval::new(0.0, 0.1); 2];
        let mut d = [Interval::new(-1.0, 1.0); 2];
        assert!(precond_gauss_seidel(
            &a,
            &b,
            &mut d,
            &mut LinearScratch::default().with_lp(true)
        ));
        assert!(d[0].inf() > -1e-9 && d[0].sup() < 0.1 + 1e-9, "{d:?}");
        assert!(
            d[1].inf() > -0.05 - 1e-9 && d[1].sup() < 0.05 + 1e-9,
            "{d:?}"
        );
        assert!(d[0].contains(0.05) && d[1].contains(0.0));
        // An empty system is detected: d1 + d2 ∈ [0, 0.1] and d1 + d2 ∈ [0.2, 0.3].
        let a = [p(1.0), p(1.0), p(1.0), p(1.0)];
        let b = [Interval::new(0.0, 0.1), Interval::new(0.2, 0.3)];
        let mut d = [Interval::new(-1.0, 1.0); 2];
        assert!(!precond_gauss_seidel(
            &a,
            &b,
            &mut d,
            &mut LinearScratch::default().with_lp(true)
        ));
    }

    #[test]
    fn combine_encloses_the_exact_sum() {
        // λₜ = aₜ·2⁻³⁰, xₜ = bₜ·2⁻⁴⁰ with |aₜ|, |bₜ| < 2⁵²: every product is an integer at scale
        // 2⁻⁷⁰ and the exact sum fits in an i128; the enclosure must contain it.
        let mut seed = 987654321u64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for _ in 0..20000 {
            let m = 1 + (rnd() % 12) as usize;
            let mut lam = Vec::new();
            let mut xs = Vec::new();
            let (mut lo_exact, mut hi_exact) = (0i128, 0i128);
            for _ in 0..m {
                let a = (rnd() >> 12) as i64 * if rnd() % 2 == 0 { 1 } else { -1 };
                let b1 = (rnd() >> (12 + rnd() % 40)) as i64 * if rnd() % 2 == 0 { 1 } else { -1 };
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
            let c = combine(&lam, &lo_e, &hi_e, &mag);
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
