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
//! * **linear programs** ([`Combination::LinearPrograms`]): per variable and direction, the `λ` that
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

/// How [`precond_gauss_seidel`] chooses its row combinations (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Combination {
    /// One combination per variable: a row of the weighted least-squares inverse of `mid(A)`.
    #[default]
    LeastSquares,
    /// Per variable and direction, the combination a small linear program finds optimal (the
    /// hull of the mid-point polytope, which least squares cannot follow when different rows
    /// cut the set on either side).
    LinearPrograms,
}

/// Reusable scratch for [`precond_gauss_seidel`] (no allocation once sized).
#[derive(Clone, Debug, Default)]
pub struct LinearScratch {
    combination: Combination,
    lp: Simplex,
    mid: Vec<f64>,
    weights: Vec<f64>,
    rows: Vec<usize>,
    raw: Vec<f64>,
    slack: Vec<f64>,
    lam: Vec<f64>,
    /// The combination as `(row of A, λ)` over the rows where `lam` is nonzero (an LP basis
    /// has at most n of them).
    terms: Vec<(usize, f64)>,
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
    if s.combination == Combination::LinearPrograms {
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
    let sys = System { a, b, n };
    for i in 0..n {
        let lam = &s.pinv[i * r..(i + 1) * r];
        if !support(lam, &s.rows, &mut s.terms) {
            continue;
        }
        if !gs_step(i, &sys, d, &s.terms) {
            return false;
        }
    }
    true
}

/// The Gauss–Seidel steps with the combinations the linear programs find best: for each
/// variable, the one bounding it from below and the one bounding it from above (each valid on
/// its own, as any combination is). They supersede the least-squares one (same hulls on the
/// drone problems, 6 % fewer instructions without it).
///
/// The 2n programs share one dual tableau (see [`Simplex`]): they differ only in the right-hand
/// side `sign·eᵢ` of the dual, so the optimal basis of one stays dual feasible for the next,
/// and a few dual simplex pivots re-optimise it, where a cold start walks from the box corner
/// again. The box costs are those at entry: narrowing `dᵢ` after its step would change the
/// reduced costs and void that warm start, and the stale box only makes a later combination
/// possibly less than optimal, never invalid ([`gs_step`] uses the current box).
fn lp_gauss_seidel(
    a: &[Interval],
    b: &[Interval],
    d: &mut [Interval],
    s: &mut LinearScratch,
) -> bool {
    let n = d.len();
    if d.iter().any(|dj| !dj.is_bounded()) {
        return true; // no box costs for the dual: nothing to choose with
    }
    let sys = System { a, b, n };
    // mid(A) and each row's slack: what the width of A can cost over the box. Plain f64 (the
    // rows and the box are bounded): the programs only choose the combinations. A row that
    // the whole box satisfies (its range over the box, at mid(A), inside its widened bounds)
    // cannot cut the polytope: it is left out of the programs, which then have fewer columns.
    s.raw.clear();
    s.slack.clear();
    let mut kept = 0;
    for t in 0..s.rows.len() {
        let k = s.rows[t];
        let (mut slack, mut lo_r, mut hi_r) = (0.0, 0.0, 0.0);
        for (aj, dj) in a[k * n..(k + 1) * n].iter().zip(d.iter()) {
            let (lo, hi) = (aj.inf(), aj.sup());
            let c = 0.5 * lo + 0.5 * hi;
            s.raw.push(c);
            slack += (0.5 * hi - 0.5 * lo) * dj.inf().abs().max(dj.sup().abs());
            let (p, q) = (c * dj.inf(), c * dj.sup());
            lo_r += p.min(q);
            hi_r += p.max(q);
        }
        if lo_r >= b[k].inf() - slack && hi_r <= b[k].sup() + slack {
            s.raw.truncate(kept * n);
            continue;
        }
        s.slack.push(slack);
        s.rows[kept] = k;
        kept += 1;
    }
    s.rows.truncate(kept);
    if kept == 0 {
        return true;
    }
    let mut warm = false;
    for i in 0..n {
        for sign in [1.0, -1.0] {
            let found = if warm {
                s.lp.reoptimise(i, sign)
            } else {
                s.lp.cold_start(i, sign, n, &s.rows, b, &s.raw, &s.slack, d);
                s.lp.primal()
            };
            // A warm start needs an optimal basis; anything else starts the next one cold.
            warm = matches!(found, Lp::Bound);
            match found {
                Lp::Bound => {
                    s.lp.multipliers(&mut s.lam);
                    if support(&s.lam, &s.rows, &mut s.terms)
                        && !s.terms.is_empty()
                        && !gs_step(i, &sys, d, &s.terms)
                    {
                        return false;
                    }
                }
                Lp::Infeasible(v) => {
                    s.lp.ray(v, &mut s.lam);
                    if support(&s.lam, &s.rows, &mut s.terms) && certifies_empty(&sys, d, &s.terms)
                    {
                        return false;
                    }
                }
                Lp::Nothing => {}
            }
        }
    }
    true
}

/// What a run of the [`Simplex`] found.
enum Lp {
    /// An optimal basis: the combination is [`Simplex::multipliers`].
    Bound,
    /// The dual is unbounded along entering column `v`: the linearisation (at mid(A)) looks
    /// infeasible, and [`Simplex::ray`] is a certificate candidate.
    Infeasible(usize),
    /// Nothing usable (degenerate or numerically troubled).
    Nothing,
}

/// Dense tableau of the dual of `min sign·dᵢ` s.t. `lₖ ≤ mid(Aₖ)·d ≤ uₖ`, `d ∈ [d]` (`[lₖ, uₖ]`
/// = `bₖ` widened by what the width of `Aₖ` can cost over the box):
/// `max Σ lₖpₖ − uₖqₖ + Σ inf(dⱼ)αⱼ − sup(dⱼ)βⱼ` s.t. `(p − q)·mid(A) + α − β = sign·eᵢ`,
/// all ≥ 0, with `λ = p − q` the row multipliers. The box columns `±eⱼ` give a feasible start
/// (no phase 1). Only a heuristic for choosing `λ`: [`gs_step`] makes any `λ` rigorous.
///
/// Columns: `p_k` (k < r), `q_k`, `α_j`, `β_j`; `n` rows. `tab = B⁻¹·A` (rows possibly
/// negated at the start, which cancels in `B⁻¹`), `xb` the basic values, `red` the reduced
/// costs `c − c_B·B⁻¹A` (0 on basic columns), kept up to date by every pivot.
#[derive(Clone, Debug, Default)]
struct Simplex {
    n: usize,
    r: usize,
    cols: usize,
    tab: Vec<f64>,
    cost: Vec<f64>,
    basis: Vec<usize>,
    xb: Vec<f64>,
    red: Vec<f64>,
    /// Pricing scale per column (relative reduced costs).
    cscale: Vec<f64>,
    tol: f64,
}

impl Simplex {
    /// The tableau for objective `sign·dᵢ`, on the basis `α_j` (`β_i` for sign −1 at row i;
    /// rows scaled so that the basis is the identity), which is feasible.
    #[allow(clippy::too_many_arguments)]
    fn cold_start(
        &mut self,
        i: usize,
        sign: f64,
        n: usize,
        rows: &[usize],
        b: &[Interval],
        raw: &[f64],
        slack: &[f64],
        d: &[Interval],
    ) {
        let r = rows.len();
        let cols = 2 * r + 2 * n;
        (self.n, self.r, self.cols) = (n, r, cols);
        self.tab.clear();
        self.tab.resize(n * cols, 0.0);
        self.cost.clear();
        self.cost.resize(cols, 0.0);
        for (t, &k) in rows.iter().enumerate() {
            self.cost[t] = b[k].inf() - slack[t];
            self.cost[r + t] = -(b[k].sup() + slack[t]);
            for j in 0..n {
                let v = raw[t * n + j];
                self.tab[j * cols + t] = v;
                self.tab[j * cols + r + t] = -v;
            }
        }
        for (j, dj) in d.iter().enumerate() {
            self.cost[2 * r + j] = dj.inf();
            self.cost[2 * r + n + j] = -dj.sup();
            self.tab[j * cols + 2 * r + j] = 1.0;
            self.tab[j * cols + 2 * r + n + j] = -1.0;
        }
        self.basis.clear();
        self.xb.clear();
        for j in 0..n {
            let use_beta = j == i && sign < 0.0;
            self.basis
                .push(if use_beta { 2 * r + n + j } else { 2 * r + j });
            if use_beta {
                for v in &mut self.tab[j * cols..(j + 1) * cols] {
                    *v = -*v;
                }
            }
            self.xb.push(if j == i { 1.0 } else { 0.0 });
        }
        let scale = raw.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        self.tol = 1e-12 * scale;
        self.cscale.clear();
        self.cscale
            .extend(self.cost.iter().map(|&c| 1.0 / (1.0 + c.abs())));
        self.red.clear();
        self.red.extend_from_slice(&self.cost);
        for (row, &c) in self.basis.iter().enumerate() {
            let cb = self.cost[c];
            for (rv, t) in self
                .red
                .iter_mut()
                .zip(&self.tab[row * cols..(row + 1) * cols])
            {
                *rv -= cb * t;
            }
        }
    }

    /// Primal simplex from a feasible basis, to optimality.
    fn primal(&mut self) -> Lp {
        for _ in 0..8 * self.cols {
            // Entering column: the largest scaled reduced cost (Dantzig).
            let mut enter = None;
            let mut best = 1e-12;
            for (v, (&rc, &w)) in self.red.iter().zip(&self.cscale).enumerate() {
                let rel = rc * w;
                if rel > best {
                    best = rel;
                    enter = Some(v);
                }
            }
            let Some(v) = enter else {
                return Lp::Bound;
            };
            // Ratio test.
            let mut leave = None;
            let mut ratio = f64::INFINITY;
            for row in 0..self.n {
                let a = self.tab[row * self.cols + v];
                if a > self.tol {
                    let q = self.xb[row] / a;
                    if q < ratio {
                        ratio = q;
                        leave = Some(row);
                    }
                }
            }
            let Some(lr) = leave else {
                return Lp::Infeasible(v);
            };
            self.pivot(lr, v, true);
        }
        Lp::Nothing
    }

    /// Re-optimises an optimal basis for the right-hand side `sign·eᵢ` by the dual simplex:
    /// the reduced costs do not depend on the right-hand side, so the basis stays dual
    /// feasible, and only the basic values change, to `B⁻¹·sign·eᵢ` (column `α_i` of the
    /// tableau, the row negations of the start cancelling).
    fn reoptimise(&mut self, i: usize, sign: f64) -> Lp {
        let (cols, c) = (self.cols, 2 * self.r + i);
        for row in 0..self.n {
            self.xb[row] = sign * self.tab[row * cols + c];
        }
        for _ in 0..8 * cols {
            // Leaving row: the most negative basic value.
            let mut leave = None;
            let mut worst = -1e-12;
            for (row, &x) in self.xb.iter().enumerate() {
                if x < worst {
                    worst = x;
                    leave = Some(row);
                }
            }
            let Some(lr) = leave else {
                return Lp::Bound;
            };
            // Entering column: keeps every reduced cost ≤ 0 (the smallest ratio red / a over
            // the negative entries of the leaving row).
            let row = &self.tab[lr * cols..(lr + 1) * cols];
            let mut enter = None;
            let mut ratio = f64::INFINITY;
            for (v, (&a, &rc)) in row.iter().zip(&self.red).enumerate() {
                if a < -self.tol {
                    let q = rc.min(0.0) / a;
                    if q < ratio {
                        ratio = q;
                        enter = Some(v);
                    }
                }
            }
            let Some(v) = enter else {
                return Lp::Nothing; // dual infeasible: impossible with the box columns
            };
            self.pivot(lr, v, false);
        }
        Lp::Nothing
    }

    /// Pivot on (lr, v): normalise the pivot row, eliminate v from the others and from the
    /// reduced costs. `clamp` keeps the basic values ≥ 0 against round-off (primal simplex).
    fn pivot(&mut self, lr: usize, v: usize, clamp: bool) {
        let cols = self.cols;
        let (before, rest) = self.tab.split_at_mut(lr * cols);
        let (prow, after) = rest.split_at_mut(cols);
        let pv = prow[v];
        for t in prow.iter_mut() {
            *t /= pv;
        }
        self.xb[lr] /= pv;
        let xl = self.xb[lr];
        let eliminate = |row: &mut [f64], x: &mut f64| {
            let f = row[v];
            if f != 0.0 {
                for (t, p) in row.iter_mut().zip(prow.iter()) {
                    *t -= f * p;
                }
                *x -= f * xl;
                if clamp {
                    *x = x.max(0.0);
                }
            }
        };
        for (row, chunk) in before.chunks_exact_mut(cols).enumerate() {
            eliminate(chunk, &mut self.xb[row]);
        }
        for (k, chunk) in after.chunks_exact_mut(cols).enumerate() {
            eliminate(chunk, &mut self.xb[lr + 1 + k]);
        }
        let f = self.red[v];
        for (rv, p) in self.red.iter_mut().zip(prow.iter()) {
            *rv -= f * p;
        }
        self.red[v] = 0.0;
        self.basis[lr] = v;
    }

    /// The row multipliers `λ = p − q` of the current basis.
    fn multipliers(&self, lam: &mut Vec<f64>) {
        lam.clear();
        lam.resize(self.r, 0.0);
        for (&c, &x) in self.basis.iter().zip(&self.xb) {
            add_multiplier(lam, c, x);
        }
    }

    /// The multipliers of the unbounded ray: column `v` up, the basis along `−B⁻¹a_v`.
    fn ray(&self, v: usize, lam: &mut Vec<f64>) {
        lam.clear();
        lam.resize(self.r, 0.0);
        add_multiplier(lam, v, 1.0);
        for row in 0..self.n {
            add_multiplier(lam, self.basis[row], -self.tab[row * self.cols + v]);
        }
    }
}

/// The system `A·d ∈ b` (`A` row-major m×n) as the Gauss–Seidel steps read it.
struct System<'a> {
    a: &'a [Interval],
    b: &'a [Interval],
    n: usize,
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
fn certifies_empty(sys: &System, d: &[Interval], terms: &[(usize, f64)]) -> bool {
    let n = d.len();
    let mut lhs = Interval::ZERO;
    for (j, dj) in d.iter().enumerate() {
        lhs += sys.combine(terms, j) * *dj;
    }
    (lhs & sys.combine(terms, n)).is_empty()
}

/// The combination `λ` of the usable `rows` as terms `(row of A, λₜ)`, zeros left out; false
/// if some `λₜ` is not finite.
fn support(lam: &[f64], rows: &[usize], terms: &mut Vec<(usize, f64)>) -> bool {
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
fn gs_step(i: usize, sys: &System, d: &mut [Interval], terms: &[(usize, f64)]) -> bool {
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

impl LinearScratch {
    /// Scratch for steps whose row combinations are chosen by `combination`.
    pub fn new(combination: Combination) -> Self {
        LinearScratch {
            combination,
            ..Default::default()
        }
    }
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
fn combine(terms: impl Iterator<Item = (f64, f64, f64, f64)>) -> Interval {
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
        let mut rnd = crate::test_rng::uniform(12345, -1.0, 1.0);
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
            for lp in [Combination::LeastSquares, Combination::LinearPrograms] {
                let mut d = [Interval::new(-1.0, 1.0); 3];
                assert!(precond_gauss_seidel(
                    &a,
                    &b,
                    &mut d,
                    &mut LinearScratch::new(lp)
                ));
                for (di, s) in d.iter().zip(sol) {
                    assert!(di.contains(s), "{d:?} lost {sol:?} ({lp:?})");
                }
            }
        }
    }

    /// The warm-started programs reach the hull of random 2-D polytopes: with point rows
    /// (no linearisation slack) the steps must give the exact hull, found here by enumerating
    /// the vertices (every pair of bounding lines), to within rounding.
    #[test]
    fn warm_started_programs_reach_the_hull_of_random_polytopes() {
        let mut rnd = crate::test_rng::uniform(2024, -1.0, 1.0);
        let mut checked = 0;
        for _ in 0..3000 {
            // Rows around a feasible point, so that the polytope is not empty.
            let p = [0.5 * rnd(), 0.5 * rnd()];
            let m = 2 + (rnd().abs() * 4.0) as usize;
            let mut a = Vec::new();
            let mut b = Vec::new();
            // Lines c·d = v as (c0, c1, v): the box sides, then both sides of every row.
            let mut lines = vec![
                (1.0, 0.0, -1.0),
                (1.0, 0.0, 1.0),
                (0.0, 1.0, -1.0),
                (0.0, 1.0, 1.0),
            ];
            for _ in 0..m {
                let c = [rnd(), rnd()];
                let v = c[0] * p[0] + c[1] * p[1];
                let (lo, hi) = (v - 0.3 * rnd().abs(), v + 0.3 * rnd().abs());
                a.extend([Interval::point(c[0]), Interval::point(c[1])]);
                b.push(Interval::new(lo, hi));
                lines.push((c[0], c[1], lo));
                lines.push((c[0], c[1], hi));
            }
            let feasible = |d: [f64; 2]| {
                d.iter().all(|x| x.abs() <= 1.0 + 1e-9)
                    && (0..m).all(|k| {
                        let v = a[2 * k].inf() * d[0] + a[2 * k + 1].inf() * d[1];
                        v >= b[k].inf() - 1e-9 && v <= b[k].sup() + 1e-9
                    })
            };
            let mut hull = [Interval::EMPTY; 2];
            for (i, &(a0, a1, v)) in lines.iter().enumerate() {
                for &(c0, c1, w) in &lines[i + 1..] {
                    let det = a0 * c1 - a1 * c0;
                    if det.abs() < 1e-6 {
                        continue;
                    }
                    let d = [(v * c1 - a1 * w) / det, (a0 * w - v * c0) / det];
                    if feasible(d) {
                        hull[0] = hull[0] | Interval::point(d[0]);
                        hull[1] = hull[1] | Interval::point(d[1]);
                    }
                }
            }
            let mut d = [Interval::new(-1.0, 1.0); 2];
            let mut s = LinearScratch::new(Combination::LinearPrograms);
            assert!(precond_gauss_seidel(&a, &b, &mut d, &mut s), "{a:?} {b:?}");
            for (di, hi) in d.iter().zip(&hull) {
                // Valid (the hull is inside) and tight (nothing more than rounding outside).
                assert!(
                    di.inf() <= hi.inf() + 1e-9 && di.sup() >= hi.sup() - 1e-9,
                    "lost part of {hull:?}: {d:?}"
                );
                assert!(
                    di.inf() >= hi.inf() - 1e-6 && di.sup() <= hi.sup() + 1e-6,
                    "not the hull {hull:?}: {d:?} ({a:?} {b:?})"
                );
            }
            checked += 1;
        }
        assert_eq!(checked, 3000);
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
            &mut LinearScratch::new(Combination::LinearPrograms)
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
            &mut LinearScratch::new(Combination::LinearPrograms)
        ));
    }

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
