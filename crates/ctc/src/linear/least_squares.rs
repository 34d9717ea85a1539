//! Weighted least squares: one row combination per variable, a row of the pseudo-inverse of
//! `W·mid(A)`.

use super::LinearScratch;
use super::gauss_seidel::{System, gs_step, support};
use setloc_interval::Interval;

/// [`super::precond_gauss_seidel`] with the least-squares combinations, on the usable rows
/// `s.rows` (at least one).
pub(super) fn gauss_seidel(
    a: &[Interval],
    b: &[Interval],
    d: &mut [Interval],
    s: &mut LinearScratch,
) -> bool {
    let n = d.len();
    let r = s.rows.len();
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

#[cfg(test)]
mod tests {
    use super::super::precond_gauss_seidel;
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
}
