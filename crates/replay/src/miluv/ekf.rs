//! The baseline: one centralised extended Kalman filter over all drones, constant-velocity
//! model, scalar updates with the ranges (to anchors and, cooperative, between drones) and the
//! heights, Gaussian noise from the calibration statistics, and a 3σ innovation gate (the usual
//! guard against NLOS outliers).

/// Per drone: position (3) then velocity (3).
const S: usize = 6;

/// The filter's fixed parameters.
#[derive(Clone, Copy, Debug)]
pub struct EkfParams {
    /// White-acceleration spectral density per axis (m²/s³).
    pub accel_psd: f64,
    /// Innovations beyond this many standard deviations are rejected.
    pub gate_sigmas: f64,
    /// No gate before this time (s): while the filter converges from its wide start, a gate
    /// would reject the very ranges that correct it.
    pub gate_from: f64,
}

/// A scalar measurement for [`Ekf::update`].
#[derive(Clone, Copy, Debug)]
pub enum Observation {
    /// `|p_i − a| + mean = range`.
    Anchor {
        /// Drone index.
        i: usize,
        /// Anchor position.
        a: [f64; 3],
    },
    /// `|p_i − p_j| + mean = range`.
    Inter {
        /// Drone index of one end.
        i: usize,
        /// Drone index of the other end.
        j: usize,
    },
    /// `z_i = value`.
    Height {
        /// Drone index.
        i: usize,
    },
}

/// The filter.
#[derive(Clone, Debug)]
pub struct Ekf {
    n: usize,
    x: Vec<f64>,
    p: Vec<f64>,
    t: f64,
    params: EkfParams,
    // Scratch, so that an update allocates nothing.
    h: Vec<f64>,
    ph: Vec<f64>,
    /// Updates rejected by the gate.
    pub rejected: usize,
}

impl Ekf {
    /// `n` drones at `mean` (position, zero velocity) with standard deviations `pos_std` and
    /// `vel_std`, at time `t0`.
    pub fn new(
        mean: &[[f64; 3]],
        pos_std: [f64; 3],
        vel_std: f64,
        t0: f64,
        params: EkfParams,
    ) -> Self {
        let n = mean.len();
        let dim = S * n;
        let mut x = vec![0.0; dim];
        let mut p = vec![0.0; dim * dim];
        for (i, m) in mean.iter().enumerate() {
            for k in 0..3 {
                x[S * i + k] = m[k];
                p[(S * i + k) * dim + S * i + k] = pos_std[k].powi(2);
                p[(S * i + 3 + k) * dim + S * i + 3 + k] = vel_std.powi(2);
            }
        }
        Ekf {
            n,
            x,
            p,
            t: t0,
            params,
            h: vec![0.0; dim],
            ph: vec![0.0; dim],
            rejected: 0,
        }
    }

    fn dim(&self) -> usize {
        S * self.n
    }

    /// Propagates to `t` (constant velocity).
    pub fn predict(&mut self, t: f64) {
        let dt = t - self.t;
        if dt <= 0.0 {
            return;
        }
        let dim = self.dim();
        let q = self.params.accel_psd;
        for i in 0..self.n {
            for k in 0..3 {
                let (pi, vi) = (S * i + k, S * i + 3 + k);
                self.x[pi] += dt * self.x[vi];
                // P ← F P Fᵀ for the pair (pi, vi): row pi += dt·row vi, then column pi += dt·column vi.
                for c in 0..dim {
                    self.p[pi * dim + c] += dt * self.p[vi * dim + c];
                }
                for r in 0..dim {
                    self.p[r * dim + pi] += dt * self.p[r * dim + vi];
                }
                self.p[pi * dim + pi] += q * dt.powi(3) / 3.0;
                self.p[pi * dim + vi] += q * dt.powi(2) / 2.0;
                self.p[vi * dim + pi] += q * dt.powi(2) / 2.0;
                self.p[vi * dim + vi] += q * dt;
            }
        }
        self.t = t;
    }

    /// Updates with `value` of `obs` (noise variance `var`, known error mean `mean`
    /// subtracted); false if the gate rejected it.
    pub fn update(&mut self, obs: Observation, value: f64, mean: f64, var: f64) -> bool {
        let dim = self.dim();
        self.h.iter_mut().for_each(|v| *v = 0.0);
        let pos = |x: &[f64], i: usize| [x[S * i], x[S * i + 1], x[S * i + 2]];
        let predicted = match obs {
            Observation::Anchor { i, a } => {
                let p = pos(&self.x, i);
                let d = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
                let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-6);
                for (k, dk) in d.iter().enumerate() {
                    self.h[S * i + k] = dk / r;
                }
                r
            }
            Observation::Inter { i, j } => {
                let (p, q) = (pos(&self.x, i), pos(&self.x, j));
                let d = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
                let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-6);
                for (k, dk) in d.iter().enumerate() {
                    self.h[S * i + k] = dk / r;
                    self.h[S * j + k] = -dk / r;
                }
                r
            }
            Observation::Height { i } => {
                self.h[S * i + 2] = 1.0;
                self.x[S * i + 2]
            }
        };
        let nu = value - mean - predicted;
        for r in 0..dim {
            self.ph[r] = (0..dim).map(|c| self.p[r * dim + c] * self.h[c]).sum();
        }
        let s = (0..dim).map(|r| self.h[r] * self.ph[r]).sum::<f64>() + var;
        if self.t >= self.params.gate_from && nu * nu > self.params.gate_sigmas.powi(2) * s {
            self.rejected += 1;
            return false;
        }
        // K = P Hᵀ / s; x += K ν; P ← P − K (P Hᵀ)ᵀ (symmetric by construction).
        for r in 0..dim {
            self.x[r] += self.ph[r] / s * nu;
        }
        for r in 0..dim {
            let kr = self.ph[r] / s;
            for c in 0..dim {
                self.p[r * dim + c] -= kr * self.ph[c];
            }
        }
        true
    }

    /// Horizontal mean and covariance of drone `i` extrapolated to `t ≥` the filter's time
    /// (the filter itself is not moved).
    pub fn horizontal_at(&self, i: usize, t: f64) -> ([f64; 2], [[f64; 2]; 2]) {
        let dt = (t - self.t).max(0.0);
        let dim = self.dim();
        let p = |r: usize, c: usize| self.p[(S * i + r) * dim + S * i + c];
        let mut mean = [0.0; 2];
        let mut cov = [[0.0; 2]; 2];
        for a in 0..2 {
            mean[a] = self.x[S * i + a] + dt * self.x[S * i + 3 + a];
            for (b, cab) in cov[a].iter_mut().enumerate() {
                *cab = p(a, b)
                    + dt * (p(a, 3 + b) + p(3 + a, b))
                    + dt * dt * p(3 + a, 3 + b)
                    + if a == b {
                        self.params.accel_psd * dt.powi(3) / 3.0
                    } else {
                        0.0
                    };
            }
        }
        (mean, cov)
    }
}
