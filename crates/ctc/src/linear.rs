//! Preconditioned interval Gauss–Seidel on a linearisation `A·d ∈ b` (`A` m×n, `m ≥ n` typical).
//!
//! The centred form gives, for every feasible `x`, `A·(x − m) ∈ b` with `A` the interval
//! Jacobian over the box and `b = Y − f(m)`. Contracting each row alone cannot see that two
//! constraints disagree about a shared variable; combining the rows with `λ = row i of
//! pinv(mid A)` makes the combined coefficient of `d_i` ≈ 1 and the others ≈ 0, so `d_i` is
//! narrowed to about the width of `λ·b` — the joint information of all constraints.
//!
//! Validity does not depend on `λ` being exact: for any real `λ`, `Σₖ λₖ (A d)ₖ ∈ Σₖ λₖ bₖ`,
//! and interval arithmetic encloses `Σⱼ (Σₖ λₖ Aₖⱼ) dⱼ`. The pseudo-inverse is computed in plain
//! `f64` for that reason.

use setloc_interval::round::{mul_down, mul_up};
use setloc_interval::{Interval, div_rev_hull};

/// Reusable scratch for [`precond_gauss_seidel`] (no allocation once sized).
#[derive(Clone, Debug, Default)]
pub struct LinearScratch {
    refine_steps: usize,
    mid: Vec<f64>,
    weights: Vec<f64>,
    rows: Vec<usize>,
    raw: Vec<f64>,
    rho: Vec<f64>,
    lam: Vec<f64>,
    mu: Vec<f64>,
    omega: Vec<f64>,
    nu: Vec<f64>,
    y: Vec<f64>,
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
    // Row radii for the refinement: `rad(bₖ)` plus what the width of A costs over the box.
    s.raw.clear();
    s.rho.clear();
    for &k in &s.rows {
        let row = &a[k * n..(k + 1) * n];
        s.raw.extend(row.iter().map(|x| x.mid()));
        let slack: f64 = row
            .iter()
            .zip(d.iter())
            .map(|(aj, dj)| aj.rad() * dj.mag())
            .sum();
        s.rho.push(b[k].rad() + slack);
    }
    // Gauss–Seidel on the preconditioned system, one variable at a time: with the weighted
    // least-squares combination, then with its refinement towards the narrowest combination
    // (each is valid on its own, so both are applied).
    for i in 0..n {
        s.lam.clear();
        s.lam.extend_from_slice(&s.pinv[i * r..(i + 1) * r]);
        if s.lam.iter().any(|l| !l.is_finite()) {
            continue;
        }
        if !gs_step(i, a, b, d, &s.rows, &s.lam) {
            return false;
        }
        if s.refine_steps > 0 && refine_l1(i, n, d, s) && !gs_step(i, a, b, d, &s.rows, &s.lam) {
            return false;
        }
    }
    true
}

/// Iteratively reweighted least squares towards the combination `λ` of least width: minimise
/// `Σₖ ρₖ|λₖ| + Σⱼ rad(dⱼ)|μⱼ|` subject to `λ·mid(A) + μ = eᵢ` (`μ`: the box rows), the width of
/// the bound on `dᵢ` that the Gauss–Seidel step gets from `λ` — the dual of the linear program
/// `min / max dᵢ`. Least squares spreads `λ` over every row; the L1 optimum keeps the few rows
/// that pin `dᵢ` best. Each step solves `N y = eᵢ`, `N = Σ ωₖ aₖaₖᵀ + diag(ν)`, with
/// `ωₖ = |λₖ|/ρₖ`, `νⱼ = |μⱼ|/rad(dⱼ)` from the previous iterate; then `λₖ = ωₖ aₖ·y`,
/// `μⱼ = νⱼ yⱼ`. Validity never depends on the result (any real `λ` gives a valid step).
/// Leaves the refined `λ` in `s.lam`; false if it is not usable.
fn refine_l1(i: usize, n: usize, d: &[Interval], s: &mut LinearScratch) -> bool {
    let r = s.rows.len();
    s.mu.clear();
    for j in 0..n {
        let c: f64 = (0..r).map(|t| s.lam[t] * s.raw[t * n + j]).sum();
        s.mu.push(if j == i { 1.0 - c } else { -c });
    }
    for _ in 0..s.refine_steps {
        let big = s
            .lam
            .iter()
            .chain(s.mu.iter())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        if !(big > 0.0 && big.is_finite()) {
            return false;
        }
        let floor = 1e-9 * big;
        s.omega.clear();
        for t in 0..r {
            s.omega
                .push(s.lam[t].abs().max(floor) / s.rho[t].max(1e-300));
        }
        s.normal.clear();
        s.normal.resize(n * n, 0.0);
        for (t, &w) in s.omega.iter().enumerate() {
            let at = &s.raw[t * n..(t + 1) * n];
            for (p, &ap) in at.iter().enumerate() {
                let wp = w * ap;
                for (q, &aq) in at.iter().enumerate() {
                    s.normal[p * n + q] += wp * aq;
                }
            }
        }
        for (j, dj) in d.iter().enumerate() {
            let rd = dj.rad();
            let nu = if rd > 0.0 && rd.is_finite() {
                s.mu[j].abs().max(floor) / rd
            } else if rd == 0.0 {
                1e300 // a point: its box row is exact, free to use
            } else {
                0.0 // unbounded: no information
            };
            s.nu_diag(j, nu);
            s.normal[j * n + j] += nu;
        }
        s.y.clear();
        s.y.resize(n, 0.0);
        s.y[i] = 1.0;
        if !solve_dense(n, &mut s.normal, &mut s.y) {
            return false;
        }
        for t in 0..r {
            let at = &s.raw[t * n..(t + 1) * n];
            s.lam[t] = s.omega[t] * (0..n).map(|q| at[q] * s.y[q]).sum::<f64>();
        }
        for j in 0..n {
            s.mu[j] = s.nu[j] * s.y[j];
        }
    }
    s.lam.iter().all(|l| l.is_finite())
}

/// Solves `m x = rhs` in place (`m` n×n row-major, destroyed; `rhs` becomes `x`) by Gaussian
/// elimination with partial pivoting; false if numerically singular.
fn solve_dense(n: usize, m: &mut [f64], rhs: &mut [f64]) -> bool {
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&p, &q| m[p * n + col].abs().total_cmp(&m[q * n + col].abs()))
            .unwrap();
        let pv = m[piv * n + col];
        if !(pv.abs() > 1e-300 && pv.is_finite()) {
            return false;
        }
        if piv != col {
            for j in 0..n {
                m.swap(piv * n + j, col * n + j);
            }
            rhs.swap(piv, col);
        }
        for row in col + 1..n {
            let f = m[row * n + col] / pv;
            if f != 0.0 {
                for j in col..n {
                    m[row * n + j] -= f * m[col * n + j];
                }
                rhs[row] -= f * rhs[col];
            }
        }
    }
    for col in (0..n).rev() {
        let mut v = rhs[col];
        for j in col + 1..n {
            v -= m[col * n + j] * rhs[j];
        }
        rhs[col] = v / m[col * n + col];
    }
    rhs.iter().all(|v| v.is_finite())
}

/// One Gauss–Seidel step on `dᵢ` with the combination `λ` of the usable rows:
/// `(λA)ᵢ dᵢ ∈ λb − Σ_{j≠i} (λA)ⱼ dⱼ`. False if `dᵢ` becomes empty.
fn gs_step(
    i: usize,
    a: &[Interval],
    b: &[Interval],
    d: &mut [Interval],
    rows: &[usize],
    lam: &[f64],
) -> bool {
    let n = d.len();
    let mut rhs = Interval::ZERO;
    for (t, &k) in rows.iter().enumerate() {
        rhs += scale(lam[t], b[k]);
    }
    let mut ci = Interval::ZERO;
    for j in 0..n {
        let mut cj = Interval::ZERO;
        for (t, &k) in rows.iter().enumerate() {
            cj += scale(lam[t], a[k * n + j]);
        }
        if j == i {
            ci = cj;
        } else {
            rhs -= cj * d[j];
        }
    }
    if ci.contains(0.0) {
        return true;
    }
    d[i] = div_rev_hull(rhs, ci, d[i]);
    !d[i].is_empty()
}

impl LinearScratch {
    /// Scratch whose Gauss–Seidel step also refines each combination by `steps` iterations of
    /// reweighted least squares towards the narrowest one (see `refine_l1`; 0, the default,
    /// disables it). On Codac's drone in tight mode (6 variables, 10 rows) 6 steps take the hull
    /// from 0.056 / 0.049 / 0.029 to 0.047 / 0.042 / 0.026 with 16 instead of 28 boxes; with 3
    /// variables the least-squares combination is already about as good.
    pub fn with_refinement(steps: usize) -> Self {
        LinearScratch {
            refine_steps: steps,
            ..Default::default()
        }
    }

    fn nu_diag(&mut self, j: usize, v: f64) {
        if self.nu.len() <= j {
            self.nu.resize(j + 1, 0.0);
        }
        self.nu[j] = v;
    }
}

/// `l · x` for a finite real `l` and a bounded `x` (the usable rows): two directed products
/// instead of the four of an interval product.
#[inline(always)]
fn scale(l: f64, x: Interval) -> Interval {
    if l == 0.0 || x.is_empty() {
        return if x.is_empty() { x } else { Interval::ZERO };
    }
    let (p, q) = if l > 0.0 {
        (x.inf(), x.sup())
    } else {
        (x.sup(), x.inf())
    };
    Interval::new(mul_down(l, p), mul_up(l, q))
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
            for steps in [0, 6] {
                let mut d = [Interval::new(-1.0, 1.0); 3];
                assert!(precond_gauss_seidel(
                    &a,
                    &b,
                    &mut d,
                    &mut LinearScratch::with_refinement(steps)
                ));
                for (di, s) in d.iter().zip(sol) {
                    assert!(di.contains(s), "{d:?} lost {sol:?} (refinement {steps})");
                }
            }
        }
    }

    #[test]
    fn refinement_drops_the_rows_that_only_blur() {
        // d1 is pinned by row 1 alone (±0.001); rows 2–4 see d1 mixed with d2, each ±0.01,
        // d2 ∈ [-1, 1]. Least squares blends all rows into d1's combination; the L1 refinement
        // keeps (about) row 1 alone.
        let p = Interval::point;
        let a = [
            p(1.0),
            p(0.0),
            p(1.0),
            p(0.3),
            p(1.0),
            p(-0.2),
            p(0.5),
            p(1.0),
        ];
        let b = [
            Interval::new(-0.001, 0.001),
            Interval::new(-0.01, 0.01),
            Interval::new(-0.01, 0.01),
            Interval::new(-0.01, 0.01),
        ];
        let solve = |steps| {
            let mut d = [Interval::new(-1.0, 1.0); 2];
            assert!(precond_gauss_seidel(
                &a,
                &b,
                &mut d,
                &mut LinearScratch::with_refinement(steps)
            ));
            d
        };
        let (ls, l1) = (solve(0), solve(6));
        assert!(
            l1[0].wid() <= ls[0].wid() && l1[1].wid() <= ls[1].wid(),
            "{ls:?} {l1:?}"
        );
        assert!(l1[0].wid() <= 0.00201, "{l1:?}");
        assert!(l1[0].contains(0.0) && l1[1].contains(0.0));
    }
}
