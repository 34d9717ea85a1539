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

use setloc_interval::{Interval, div_rev_hull};

/// Reusable scratch for [`precond_gauss_seidel`] (no allocation once sized).
#[derive(Clone, Debug, Default)]
pub struct LinearScratch {
    mid: Vec<f64>,
    weights: Vec<f64>,
    rows: Vec<usize>,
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
    for i in 0..n {
        let w = d[i].wid();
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
    for i in 0..n {
        let lam = &s.pinv[i * r..(i + 1) * r];
        if lam.iter().any(|l| !l.is_finite()) {
            continue;
        }
        let mut rhs = Interval::ZERO;
        for (t, &k) in s.rows.iter().enumerate() {
            rhs += lam[t] * b[k];
        }
        let mut ci = Interval::ZERO;
        for j in 0..n {
            let mut cj = Interval::ZERO;
            for (t, &k) in s.rows.iter().enumerate() {
                cj += lam[t] * a[k * n + j];
            }
            if j == i {
                ci = cj;
            } else {
                rhs -= cj * d[j];
            }
        }
        if ci.contains(0.0) {
            continue;
        }
        d[i] = div_rev_hull(rhs, ci, d[i]);
        if d[i].is_empty() {
            return false;
        }
    }
    true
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
            let mut d = [Interval::new(-1.0, 1.0); 3];
            assert!(precond_gauss_seidel(
                &a,
                &b,
                &mut d,
                &mut LinearScratch::default()
            ));
            for (di, s) in d.iter().zip(sol) {
                assert!(di.contains(s), "{d:?} lost {sol:?}");
            }
        }
    }
}
