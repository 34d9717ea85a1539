//! Linear programs: per variable and direction, the row combination the dual of `min / max dᵢ`
//! over the linearisation finds optimal, by a dense dual simplex warm-started between them.

use super::LinearScratch;
use super::gauss_seidel::{System, certifies_empty, gs_step, support};
use setloc_interval::Interval;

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
#[inline]
pub(super) fn gauss_seidel(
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
pub(super) struct Simplex {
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

#[cfg(test)]
mod tests {
    use super::super::{Combination, precond_gauss_seidel};
    use super::*;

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
}
