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
//! LP by a plain simplex); only the final step (`gauss_seidel::gs_step`) is outward-rounded. Written by
//! hand: the systems are tiny (3–6 unknowns, ~10 rows) and solved millions of times, where
//! general LP crates allocate per problem and do not expose the dual solution.
//!
//! One file a job: `least_squares` and `simplex` choose the combinations, `gauss_seidel`
//! makes them rigorous (the outward-rounded steps).

mod gauss_seidel;
mod least_squares;
mod simplex;

use setloc_interval::Interval;
use simplex::Simplex;

/// How [`precond_gauss_seidel`] chooses its row combinations (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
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
        return simplex::gauss_seidel(a, b, d, s);
    }
    least_squares::gauss_seidel(a, b, d, s)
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
