//! The baseline: one centralised extended Kalman filter over all drones, constant-velocity
//! model, scalar updates with the ranges (to anchors and, cooperative, between drones) and the
//! heights, Gaussian noise from the calibration statistics, and a 3σ innovation gate (the usual
//! guard against NLOS outliers).
//!
//! Here: the state's layout, the motion model and the range and height models with their
//! Jacobians; the covariance algebra, the positive-definiteness check and the gate are the
//! kernel's ([`crate::ekf`]).

use crate::ekf::{self as kernel, Jacobian, Refused, Shear};

/// Per drone: position (3) then velocity (3).
const S: usize = 6;
/// The most drones the filter holds (MILUV flies three).
pub const MAX_DRONES: usize = 3;
/// The state's dimension.
const DIM: usize = S * MAX_DRONES;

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
    /// Drone `i`'s position at `S i..S i + 3`, its velocity after it; the states of the
    /// drones past `n` stay zero.
    kf: kernel::Ekf<DIM>,
    t: f64,
    params: EkfParams,
    /// Updates rejected by the gate.
    pub rejected: usize,
    /// Updates refused for a non-finite innovation or an innovation variance not positive.
    pub refused: usize,
}

impl Ekf {
    /// `n` drones at `mean` (position, zero velocity) with standard deviations `pos_std` and
    /// `vel_std`, at time `t0`.
    ///
    /// # Panics
    /// With more than [`MAX_DRONES`] drones.
    pub fn new(
        mean: &[[f64; 3]],
        pos_std: [f64; 3],
        vel_std: f64,
        t0: f64,
        params: EkfParams,
    ) -> Self {
        let n = mean.len();
        assert!(
            n <= MAX_DRONES,
            "the MILUV EKF holds at most {MAX_DRONES} drones, not {n}"
        );
        let mut kf = kernel::Ekf::new();
        for (i, m) in mean.iter().enumerate() {
            for k in 0..3 {
                kf.x[S * i + k] = m[k];
                kf.p[S * i + k][S * i + k] = pos_std[k].powi(2);
                kf.p[S * i + 3 + k][S * i + 3 + k] = vel_std.powi(2);
            }
        }
        Ekf {
            n,
            kf,
            t: t0,
            params,
            rejected: 0,
            refused: 0,
        }
    }

    /// Propagates to `t` (constant velocity).
    pub fn predict(&mut self, t: f64) {
        let dt = t - self.t;
        if dt <= 0.0 {
            return;
        }
        let q = self.params.accel_psd;
        for i in 0..self.n {
            for k in 0..3 {
                let (pi, vi) = (S * i + k, S * i + 3 + k);
                self.kf.x[pi] += dt * self.kf.x[vi];
                // One axis after the other: F = I + dt·e_p e_vᵀ, the white acceleration's
                // noise on (p, v).
                self.kf.predict(
                    &[Shear {
                        to: pi,
                        from: vi,
                        f: dt,
                    }],
                    [pi, vi],
                    [
                        [q * dt.powi(3) / 3.0, q * dt.powi(2) / 2.0],
                        [q * dt.powi(2) / 2.0, q * dt],
                    ],
                );
            }
        }
        self.t = t;
    }

    /// Updates with `value` of `obs` (noise variance `var`, known error mean `mean`
    /// subtracted); false if the gate rejected it or it was refused.
    pub fn update(&mut self, obs: Observation, value: f64, mean: f64, var: f64) -> bool {
        let x = &self.kf.x;
        let pos = |i: usize| [x[S * i], x[S * i + 1], x[S * i + 2]];
        let range = |d: [f64; 3]| (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-6);
        // The columns in increasing order: the sums over them run as over the whole state.
        let mut h = Jacobian {
            cols: [0; 6],
            h: [[0.0; 6]],
            n: 0,
        };
        let predicted = match obs {
            Observation::Anchor { i, a } => {
                let p = pos(i);
                let d = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
                let r = range(d);
                for (k, dk) in d.iter().enumerate() {
                    h.cols[k] = S * i + k;
                    h.h[0][k] = dk / r;
                }
                h.n = 3;
                r
            }
            Observation::Inter { i, j } => {
                let (p, q) = (pos(i), pos(j));
                let d = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
                let r = range(d);
                let (first, second) = if i < j { (0, 3) } else { (3, 0) };
                for (k, dk) in d.iter().enumerate() {
                    h.cols[first + k] = S * i + k;
                    h.h[0][first + k] = dk / r;
                    h.cols[second + k] = S * j + k;
                    h.h[0][second + k] = -dk / r;
                }
                h.n = 6;
                r
            }
            Observation::Height { i } => {
                h.cols[0] = S * i + 2;
                h.h[0][0] = 1.0;
                h.n = 1;
                x[S * i + 2]
            }
        };
        let nu = value - mean - predicted;
        let gate = (self.t >= self.params.gate_from).then(|| self.params.gate_sigmas.powi(2));
        match self.kf.update_scalar(&h, var, nu, gate) {
            Ok(()) => true,
            Err(Refused::Gate) => {
                self.rejected += 1;
                false
            }
            Err(Refused::NotPositiveDefinite | Refused::NotFinite) => {
                self.refused += 1;
                false
            }
        }
    }

    /// Horizontal mean and covariance of drone `i` extrapolated to `t ≥` the filter's time
    /// (the filter itself is not moved).
    pub fn horizontal_at(&self, i: usize, t: f64) -> ([f64; 2], [[f64; 2]; 2]) {
        let dt = (t - self.t).max(0.0);
        let p = |r: usize, c: usize| self.kf.p[S * i + r][S * i + c];
        let x = &self.kf.x;
        let mut mean = [0.0; 2];
        let mut cov = [[0.0; 2]; 2];
        for a in 0..2 {
            mean[a] = x[S * i + a] + dt * x[S * i + 3 + a];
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
