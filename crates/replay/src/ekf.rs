//! The one extended-Kalman-filter kernel of every layout: a state's mean and covariance of a
//! fixed size `N`, carried through a motion model's Jacobian with its process noise
//! ([`Ekf::predict`]), and corrected by a scalar ([`Ekf::update_scalar`]) or a 2-vector
//! ([`Ekf::update_2d`]) measurement through its Jacobian. Nothing else: the layouts
//! ([`crate::miluv::ekf`], [`crate::mrclam::ekf`]) keep their models — the state's layout, how the mean moves,
//! what a measurement predicts and its Jacobian — and call this.
//!
//! The rules, the same for every layout:
//! * an update is applied only if its innovation covariance `S = H P Hᵀ + R` is positive
//!   definite (a scalar: `S > 0`; 2×2: the first pivot and the determinant `> 0`) and finite,
//!   and its innovation finite; otherwise it is refused and nothing changes;
//! * with a gate `γ`, an update whose squared Mahalanobis distance `νᵀ S⁻¹ ν` exceeds `γ` is
//!   refused ([`Refused::Gate`]);
//! * only the states the measurement says something about (a non-zero row of `P Hᵀ`) change:
//!   the others (a robot uncorrelated with both ends) stay to the bit; a changed angular state
//!   is wrapped ([`Ekf::with_angles`]).
//!
//! Fixed-size arrays: nothing is allocated in predict or update. Each update keeps the
//! arithmetic its layout was validated with, operation for operation: the scalar one divides
//! by `S` and writes `P − K (P Hᵀ)ᵀ` row by row; the 2-vector one multiplies by `S⁻¹` and
//! writes the symmetrised `P − ½ (K (P Hᵀ)ᵀ + (P Hᵀ) Kᵀ)` to both triangles.
// Fixed-size matrix algebra reads best written with its indices.
#![allow(clippy::needless_range_loop)]

/// One off-diagonal entry of a transition's Jacobian `F = I + Σ f eₐ e_bᵀ`: state `to` gains
/// `f` times state `from`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shear {
    /// The state that changes.
    pub to: usize,
    /// The state it depends on.
    pub from: usize,
    /// `∂to/∂from`.
    pub f: f64,
}

/// A measurement's Jacobian `H` (`M` rows) on at most `K` state columns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jacobian<const M: usize, const K: usize> {
    /// The state columns of `H`'s non-zero entries (the first [`Self::n`]), in the order the
    /// sums over them run.
    pub cols: [usize; K],
    /// `h[l][m]`: row `l`'s entry in column `cols[m]`.
    pub h: [[f64; K]; M],
    /// How many of [`Self::cols`] are used.
    pub n: usize,
}

/// Why an update was not applied (the state is then unchanged).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refused {
    /// The squared Mahalanobis distance exceeds the gate.
    Gate,
    /// The innovation covariance is not positive definite, or not finite.
    NotPositiveDefinite,
    /// The innovation (or its Mahalanobis distance) is not finite.
    NotFinite,
}

/// `s + h p hᵀ` for 2 × 2 matrices: the covariance `p` of a measured target's position carried
/// into a range-bearing innovation's `s` (`h` the measurement's Jacobian in the target).
pub fn add_target_covariance(s: &mut [[f64; 2]; 2], h: &[[f64; 2]; 2], p: &[[f64; 2]; 2]) {
    for a in 0..2 {
        for b in 0..2 {
            s[a][b] += (0..2)
                .map(|k| (0..2).map(|l| h[a][k] * p[k][l] * h[b][l]).sum::<f64>())
                .sum::<f64>();
        }
    }
}

/// The state: mean [`Self::x`] and covariance [`Self::p`] (symmetric, row-major).
#[derive(Clone, Debug)]
pub struct Ekf<const N: usize> {
    /// Mean.
    pub x: [f64; N],
    /// Covariance.
    pub p: [[f64; N]; N],
    /// Per state, whether it is an angle, wrapped by `wrap` after an update changes it.
    angle: [bool; N],
    wrap: fn(f64) -> f64,
}

impl<const N: usize> Default for Ekf<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> Ekf<N> {
    /// Mean and covariance zero, no angular state.
    pub fn new() -> Self {
        Ekf {
            x: [0.0; N],
            p: [[0.0; N]; N],
            angle: [false; N],
            wrap: |a| a,
        }
    }

    /// The states `angle` marks are angles: each update that changes one wraps it by `wrap`.
    pub fn with_angles(self, angle: [bool; N], wrap: fn(f64) -> f64) -> Self {
        Ekf {
            angle,
            wrap,
            ..self
        }
    }

    /// `P ← F P Fᵀ + Q` for the transition's Jacobian `F = I + Σ f eₐ e_bᵀ` of `shears`, then
    /// `q` added on the states `states` (`P[states[i]][states[j]] += q[i][j]`). The mean is
    /// the caller's (its motion model moves it). Each shear's `to` is no other shear's `to`
    /// nor any shear's `from`: `F P Fᵀ` is then the rows `to += f·from`, then the columns.
    pub fn predict<const K: usize>(
        &mut self,
        shears: &[Shear],
        states: [usize; K],
        q: [[f64; K]; K],
    ) {
        debug_assert!(shears.iter().enumerate().all(|(i, a)| {
            shears
                .iter()
                .enumerate()
                .all(|(j, b)| b.from != a.to && (i == j || b.to != a.to))
        }));
        for s in shears {
            for c in 0..N {
                self.p[s.to][c] += s.f * self.p[s.from][c];
            }
        }
        for s in shears {
            for r in 0..N {
                self.p[r][s.to] += s.f * self.p[r][s.from];
            }
        }
        self.add_noise(states, q);
    }

    /// `P[states[i]][states[j]] += q[i][j]`: process noise on a block of states.
    pub fn add_noise<const K: usize>(&mut self, states: [usize; K], q: [[f64; K]; K]) {
        for (i, &a) in states.iter().enumerate() {
            for (j, &b) in states.iter().enumerate() {
                self.p[a][b] += q[i][j];
            }
        }
    }

    /// Corrects with a scalar measurement: innovation `nu` (measured − predicted), Jacobian
    /// `h`, noise variance `r`, gate `γ` (reject `ν² > γ S`; `None`: no gate). On success
    /// `K = P Hᵀ / S`, `x ← x + K ν`, `P ← P − K (P Hᵀ)ᵀ`.
    pub fn update_scalar<const K: usize>(
        &mut self,
        h: &Jacobian<1, K>,
        r: f64,
        nu: f64,
        gate: Option<f64>,
    ) -> Result<(), Refused> {
        let (cols, h) = (&h.cols[..h.n], &h.h[0][..h.n]);
        let mut ph = [0.0; N];
        for a in 0..N {
            ph[a] = cols.iter().zip(h).map(|(&c, hc)| self.p[a][c] * hc).sum();
        }
        let s = cols.iter().zip(h).map(|(&c, hc)| hc * ph[c]).sum::<f64>() + r;
        if !(s > 0.0 && s.is_finite()) {
            return Err(Refused::NotPositiveDefinite);
        }
        if !nu.is_finite() {
            return Err(Refused::NotFinite);
        }
        if gate.is_some_and(|g| nu * nu > g * s) {
            return Err(Refused::Gate);
        }
        for a in (0..N).filter(|&a| ph[a] != 0.0) {
            self.x[a] += ph[a] / s * nu;
            if self.angle[a] {
                self.x[a] = (self.wrap)(self.x[a]);
            }
            let ka = ph[a] / s;
            for c in 0..N {
                self.p[a][c] -= ka * ph[c];
            }
        }
        Ok(())
    }

    /// Corrects with a 2-vector measurement: innovation `nu`, Jacobian `h`, noise covariance
    /// `r`, gate `γ` on `νᵀ S⁻¹ ν` (`None`: no gate). On success `K = P Hᵀ S⁻¹`,
    /// `x ← x + K ν`, `P ← P − ½ (K (P Hᵀ)ᵀ + (P Hᵀ) Kᵀ)` (symmetric by construction).
    pub fn update_2d<const K: usize>(
        &mut self,
        h: &Jacobian<2, K>,
        r: [[f64; 2]; 2],
        nu: [f64; 2],
        gate: Option<f64>,
    ) -> Result<(), Refused> {
        let mut pht = [[0.0; 2]; N];
        for a in 0..N {
            for l in 0..2 {
                pht[a][l] = (0..h.n).map(|m| self.p[a][h.cols[m]] * h.h[l][m]).sum();
            }
        }
        let mut s = r;
        for a in 0..2 {
            for b in 0..2 {
                s[a][b] += (0..h.n).map(|m| h.h[a][m] * pht[h.cols[m]][b]).sum::<f64>();
            }
        }
        let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
        // Positive definite: the first pivot and the determinant positive (an indefinite S
        // would pass any gate, and its gain would mean nothing).
        if !(s[0][0] > 0.0 && det > 0.0 && det.is_finite()) {
            return Err(Refused::NotPositiveDefinite);
        }
        if !(nu[0].is_finite() && nu[1].is_finite()) {
            return Err(Refused::NotFinite);
        }
        let si = [
            [s[1][1] / det, -s[0][1] / det],
            [-s[1][0] / det, s[0][0] / det],
        ];
        let d2 = (0..2)
            .map(|a| (0..2).map(|b| nu[a] * si[a][b] * nu[b]).sum::<f64>())
            .sum::<f64>();
        if !d2.is_finite() {
            return Err(Refused::NotFinite);
        }
        if gate.is_some_and(|g| d2 > g) {
            return Err(Refused::Gate);
        }
        let involved = pht.map(|row| row[0] != 0.0 || row[1] != 0.0);
        let mut k = [[0.0; 2]; N];
        for a in (0..N).filter(|&a| involved[a]) {
            for l in 0..2 {
                k[a][l] = pht[a][0] * si[0][l] + pht[a][1] * si[1][l];
            }
            self.x[a] += k[a][0] * nu[0] + k[a][1] * nu[1];
            if self.angle[a] {
                self.x[a] = (self.wrap)(self.x[a]);
            }
        }
        for a in 0..N {
            for b in (0..=a).filter(|&b| involved[a] || involved[b]) {
                let m = self.p[a][b]
                    - 0.5
                        * (k[a][0] * pht[b][0]
                            + k[a][1] * pht[b][1]
                            + k[b][0] * pht[a][0]
                            + k[b][1] * pht[a][1]);
                self.p[a][b] = m;
                self.p[b][a] = m;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `a` and `b` agree to a few ulps.
    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs())
    }

    fn position() -> Jacobian<1, 1> {
        Jacobian {
            cols: [0],
            h: [[1.0]],
            n: 1,
        }
    }

    #[test]
    fn a_constant_position_filter_is_the_scalar_kalman_filter() {
        // Prior N(1, 4), process noise 0.5 per step, measurements of variance 2.
        let mut f = Ekf::<1>::new();
        (f.x, f.p) = ([1.0], [[4.0]]);
        let (mut m, mut v) = (1.0, 4.0);
        for z in [3.0, 2.5, -1.0, 0.25] {
            f.predict(&[], [0], [[0.5]]);
            v += 0.5;
            assert_eq!(f.update_scalar(&position(), 2.0, z - f.x[0], None), Ok(()));
            // The closed form: gain v / (v + r).
            let k = v / (v + 2.0);
            (m, v) = (m + k * (z - m), v * 2.0 / (v + 2.0));
            assert!(close(f.x[0], m), "mean {} against {m}", f.x[0]);
            assert!(close(f.p[0][0], v), "variance {} against {v}", f.p[0][0]);
        }
        // Three σ of S = v + r away, the gate γ = 9 refuses; just inside it accepts.
        let s = f.p[0][0] + 2.0;
        let before = (f.x, f.p);
        let far = 3.0 * s.sqrt() * 1.001;
        assert_eq!(
            f.update_scalar(&position(), 2.0, far, Some(9.0)),
            Err(Refused::Gate)
        );
        assert_eq!((f.x, f.p), before);
        assert_eq!(
            f.update_scalar(&position(), 2.0, far / 1.002, Some(9.0)),
            Ok(())
        );
    }

    #[test]
    fn the_2d_update_of_independent_states_is_two_scalar_updates() {
        // Two uncorrelated positions measured at once (R diagonal): each is its own scalar
        // Kalman update.
        let mut f = Ekf::<2>::new();
        (f.x, f.p) = ([1.0, -2.0], [[4.0, 0.0], [0.0, 1.0]]);
        let h = Jacobian {
            cols: [0, 1],
            h: [[1.0, 0.0], [0.0, 1.0]],
            n: 2,
        };
        let (z, r) = ([2.0, -1.0], [0.5, 3.0]);
        let nu = [z[0] - f.x[0], z[1] - f.x[1]];
        assert_eq!(
            f.update_2d(&h, [[r[0], 0.0], [0.0, r[1]]], nu, Some(13.8)),
            Ok(())
        );
        for (i, (p0, x0)) in [(4.0, 1.0), (1.0, -2.0)].into_iter().enumerate() {
            let k = p0 / (p0 + r[i]);
            assert!(close(f.x[i], x0 + k * (z[i] - x0)), "{:?}", f.x);
            assert!(close(f.p[i][i], p0 * r[i] / (p0 + r[i])), "{:?}", f.p);
        }
        assert_eq!(f.p[0][1], 0.0);
        assert_eq!(f.p[1][0], 0.0);
    }

    #[test]
    fn an_innovation_covariance_not_positive_definite_is_refused() {
        let mut f = Ekf::<2>::new();
        (f.x, f.p) = ([1.0, 2.0], [[1.0, 0.0], [0.0, 1.0]]);
        let before = (f.x, f.p);
        // Scalar: S = 1 − 2 < 0.
        assert_eq!(
            f.update_scalar(&position(), -2.0, 0.1, None),
            Err(Refused::NotPositiveDefinite)
        );
        // 2×2: positive diagonal, negative determinant (S = I + [[0, 2], [2, 0]]): a gate on
        // νᵀ S⁻¹ ν alone would pass it (negative), the pivots alone too.
        let h = Jacobian {
            cols: [0, 1],
            h: [[1.0, 0.0], [0.0, 1.0]],
            n: 2,
        };
        assert_eq!(
            f.update_2d(&h, [[0.0, 2.0], [2.0, 0.0]], [0.1, -0.1], Some(13.8)),
            Err(Refused::NotPositiveDefinite)
        );
        // Negative first pivot, positive determinant.
        assert_eq!(
            f.update_2d(&h, [[-3.0, 0.0], [0.0, -3.0]], [0.1, 0.1], None),
            Err(Refused::NotPositiveDefinite)
        );
        assert_eq!(
            f.update_scalar(&position(), f64::NAN, 0.1, None),
            Err(Refused::NotPositiveDefinite)
        );
        assert_eq!(
            f.update_scalar(&position(), 1.0, f64::INFINITY, None),
            Err(Refused::NotFinite)
        );
        assert_eq!(
            f.update_2d(&h, [[1.0, 0.0], [0.0, 1.0]], [f64::NAN, 0.0], None),
            Err(Refused::NotFinite)
        );
        assert_eq!((f.x, f.p), before);
    }

    #[test]
    fn predict_is_f_p_ft_plus_q() {
        // Constant velocity on (p, v): F = [[1, dt], [0, 1]]; a third state correlated with both.
        let mut f = Ekf::<3>::new();
        let p = [[2.0, 0.3, 0.1], [0.3, 1.0, -0.2], [0.1, -0.2, 0.5]];
        f.p = p;
        let dt = 0.25;
        let q = [[0.01, 0.02], [0.02, 0.04]];
        f.predict(
            &[Shear {
                to: 0,
                from: 1,
                f: dt,
            }],
            [0, 1],
            q,
        );
        let fm = [[1.0, dt, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        for i in 0..3 {
            for j in 0..3 {
                let fpf: f64 = (0..3)
                    .map(|k| (0..3).map(|l| fm[i][k] * p[k][l] * fm[j][l]).sum::<f64>())
                    .sum();
                let qij = if i < 2 && j < 2 { q[i][j] } else { 0.0 };
                assert!(close(f.p[i][j], fpf + qij), "P[{i}][{j}] = {}", f.p[i][j]);
            }
        }
        assert_eq!(f.x, [0.0; 3], "the mean is the caller's");
    }

    #[test]
    fn uncorrelated_states_stay_to_the_bit_and_angles_are_wrapped() {
        let wrap = |a: f64| {
            (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
        };
        let mut f = Ekf::<4>::new().with_angles([false, true, false, false], wrap);
        f.x = [0.0, 3.1, 5.0, 0.1];
        f.p = [
            [1.0, 0.5, 0.0, 0.0],
            [0.5, 1.0, 0.0, 0.0],
            [0.0, 0.0, 2.0, 0.0],
            [0.0, 0.0, 0.0, 0.3],
        ];
        let (x, p) = (f.x, f.p);
        // Measure state 0 far above: state 1 (correlated) moves past π and is wrapped.
        assert_eq!(f.update_scalar(&position(), 0.01, 1.0, None), Ok(()));
        assert!(f.x[1] < 0.0 && f.x[1] > -std::f64::consts::PI, "{:?}", f.x);
        assert_eq!((&f.x[2..], &f.p[2..]), (&x[2..], &p[2..]));
        let h = Jacobian {
            cols: [0, 1],
            h: [[1.0, 0.0], [0.0, 1.0]],
            n: 2,
        };
        assert_eq!(
            f.update_2d(&h, [[0.1, 0.0], [0.0, 0.1]], [0.2, -0.1], None),
            Ok(())
        );
        assert_eq!((&f.x[2..], &f.p[2..]), (&x[2..], &p[2..]));
        assert!((0..4).all(|i| (0..4).all(|j| f.p[i][j] == f.p[j][i])));
    }
}
