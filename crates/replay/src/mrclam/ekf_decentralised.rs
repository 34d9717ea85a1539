//! The second baseline: one extended Kalman filter per robot, cooperative in the usual
//! decentralised way — a robot-to-robot measurement updates the observer with the observed
//! robot's estimate (its covariance added to the measurement noise) and the observed robot
//! with the observer's; the cross-correlations this creates are ignored, so the same
//! information is counted again at every meeting. Beside the joint filter ([`super::ekf`]) it
//! shows what ignoring them costs. Same motion model, noise ([`EkfNoise`]), gate and start;
//! without cooperation it is the joint filter (up to where the prediction steps fall).
// Fixed-size matrix algebra (2×2, 3×3) reads best written with its indices.
#![allow(clippy::needless_range_loop)]

use super::ekf::{EkfOutput, Estimate, GATE, Start};
use super::ekf_noise::EkfNoise;
use super::load::{Odometry, Sensors, Target};
use super::truth::wrap;
use std::time::Instant;

/// The longest prediction step (s).
const MAX_STEP: f64 = 0.05;

type M3 = [[f64; 3]; 3];

struct Filter<'a> {
    x: [f64; 3],
    p: M3,
    t: f64,
    odometry: &'a [Odometry],
    next: usize,
    seconds: f64,
    gated: usize,
    skipped: usize,
}

fn mul(a: &M3, b: &M3) -> M3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn transpose(a: &M3) -> M3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = a[j][i];
        }
    }
    c
}

/// `H P Hᵀ` for a 2×3 `H`.
fn project(h: &[[f64; 3]; 2], p: &M3) -> [[f64; 2]; 2] {
    let mut s = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            s[i][j] = (0..3)
                .map(|k| (0..3).map(|l| h[i][k] * p[k][l] * h[j][l]).sum::<f64>())
                .sum();
        }
    }
    s
}

fn inv2(s: &[[f64; 2]; 2]) -> Option<[[f64; 2]; 2]> {
    let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
    // only a positive definite innovation covariance (as the joint filter requires): an
    // indefinite one would pass any gate
    if !(s[0][0] > 0.0 && det > 1e-300 && det.is_finite()) {
        return None;
    }
    Some([
        [s[1][1] / det, -s[0][1] / det],
        [-s[1][0] / det, s[0][0] / det],
    ])
}

impl Filter<'_> {
    fn predict_to(&mut self, t: f64, noise: &EkfNoise) {
        let (sv, sw, delay) = (noise.speed_density, noise.yaw_density, noise.delay);
        while self.t < t {
            let (v, w) = match self.next {
                0 => (0.0, 0.0),
                i => (
                    noise.speed_scale * self.odometry[i - 1].v,
                    noise.yaw_scale * self.odometry[i - 1].w,
                ),
            };
            let mut end = (self.t + MAX_STEP).min(t);
            if let Some(o) = self.odometry.get(self.next) {
                end = end.min(o.t + delay);
            }
            let dt = end - self.t;
            if dt > 0.0 {
                let (c, s) = (self.x[2].cos(), self.x[2].sin());
                self.x[0] += v * dt * c;
                self.x[1] += v * dt * s;
                self.x[2] = wrap(self.x[2] + w * dt);
                let f = [
                    [1.0, 0.0, -v * dt * s],
                    [0.0, 1.0, v * dt * c],
                    [0.0, 0.0, 1.0],
                ];
                let mut p = mul(&mul(&f, &self.p), &transpose(&f));
                // G diag(sv·dt, sw·dt) Gᵀ with G = [[c, 0], [s, 0], [0, 1]]·dt / dt.
                let (qv, qw) = (sv * dt, sw * dt);
                p[0][0] += c * c * qv;
                p[0][1] += c * s * qv;
                p[1][0] += c * s * qv;
                p[1][1] += s * s * qv;
                p[2][2] += qw;
                self.p = p;
                self.t = end;
            }
            if self
                .odometry
                .get(self.next)
                .is_some_and(|o| o.t + delay <= self.t)
            {
                self.next += 1;
            }
        }
    }

    /// Updates with range `z[0]` and bearing `z[1]` to a target at `target` whose own
    /// position covariance is `target_cov` (2×2, zero for a landmark).
    fn update(
        &mut self,
        z: [f64; 2],
        noise: [f64; 2],
        target: [f64; 2],
        target_cov: [[f64; 2]; 2],
    ) {
        let (dx, dy) = (target[0] - self.x[0], target[1] - self.x[1]);
        let q = dx * dx + dy * dy;
        if q < 1e-6 {
            self.gated += 1;
            return;
        }
        let r = q.sqrt();
        let h = [[-dx / r, -dy / r, 0.0], [dy / q, -dx / q, -1.0]];
        // The target's part of the Jacobian is minus the position part.
        let ht = [[dx / r, dy / r], [-dy / q, dx / q]];
        let mut s = project(&h, &self.p);
        for i in 0..2 {
            s[i][i] += noise[i];
            for j in 0..2 {
                s[i][j] += (0..2)
                    .map(|k| {
                        (0..2)
                            .map(|l| ht[i][k] * target_cov[k][l] * ht[j][l])
                            .sum::<f64>()
                    })
                    .sum::<f64>();
            }
        }
        let nu = [z[0] - r, wrap(z[1] - wrap(dy.atan2(dx) - self.x[2]))];
        let Some(si) = inv2(&s) else {
            self.gated += 1;
            return;
        };
        // P Hᵀ (3×2).
        let mut pht = [[0.0; 2]; 3];
        for i in 0..3 {
            for j in 0..2 {
                pht[i][j] = (0..3).map(|k| self.p[i][k] * h[j][k]).sum();
            }
        }
        self.gated_step(&pht, &s, &si, nu);
    }
}

/// Runs the filters over `sensors`, robot `r`'s from `start[r]` (the measurements before its
/// start are ignored, by it and about it), recording the estimates at the instants `eval`.
pub fn run(
    sensors: &Sensors,
    noise: &EkfNoise,
    cooperation: bool,
    start: &[Start],
    eval: &[f64],
) -> EkfOutput {
    let mut filters: Vec<Filter> = sensors
        .robots
        .iter()
        .zip(start)
        .map(|(s, st)| Filter {
            x: st.mean,
            p: st.cov,
            t: st.t,
            odometry: &s.odometry,
            next: s.odometry.partition_point(|o| o.t + noise.delay <= st.t),
            seconds: 0.0,
            gated: 0,
            skipped: 0,
        })
        .collect();
    let events = sensors.measurement_events();
    let n_eval = eval.len();
    let mut estimates: Vec<Vec<Estimate>> = vec![Vec::with_capacity(n_eval); filters.len()];
    let mut next_eval = 0;
    let mut ev = events.iter().peekable();
    while next_eval < n_eval {
        let te = eval[next_eval];
        while let Some(&&(t, r, i)) = ev.peek() {
            if t > te {
                break;
            }
            ev.next();
            let m = sensors.robots[r].measurements[i];
            let started = |k: usize| filters[k].t <= t;
            if !started(r) || matches!(m.target, Target::Robot(j) if !started(j)) {
                continue;
            }
            let clock = Instant::now();
            match m.target {
                Target::Landmark(l) => {
                    let f = &mut filters[r];
                    f.predict_to(t, noise);
                    {
                        let lm = &sensors.landmarks[l];
                        let z = [
                            m.range - noise.landmark_range.mean,
                            m.bearing - noise.landmark_bearing.mean,
                        ];
                        let n = [noise.landmark_range.var, noise.landmark_bearing.var];
                        let cov = [[lm.std[0].powi(2), 0.0], [0.0, lm.std[1].powi(2)]];
                        f.update(z, n, lm.position, cov);
                    }
                }
                Target::Robot(j) if cooperation => {
                    filters[r].predict_to(t, noise);
                    filters[j].predict_to(t, noise);
                    {
                        let z = [
                            m.range - noise.robot_range.mean,
                            m.bearing - noise.robot_bearing.mean,
                        ];
                        let n = [noise.robot_range.var, noise.robot_bearing.var];
                        let (xj, pj) = (filters[j].x, filters[j].p);
                        let cov_j = [[pj[0][0], pj[0][1]], [pj[1][0], pj[1][1]]];
                        let (xi, pi) = (filters[r].x, filters[r].p);
                        filters[r].update(z, n, [xj[0], xj[1]], cov_j);
                        // The observed robot: where the observer's estimate and the
                        // measurement put it, with the observer's covariance carried through.
                        let dir = xi[2] + z[1];
                        let (c, s) = (dir.cos(), dir.sin());
                        let seen = [xi[0] + z[0] * c, xi[1] + z[0] * s];
                        let jac = [
                            [1.0, 0.0, -z[0] * s, c, -z[0] * s],
                            [0.0, 1.0, z[0] * c, s, z[0] * c],
                        ];
                        let mut full = [[0.0f64; 5]; 5];
                        for a in 0..3 {
                            for b in 0..3 {
                                full[a][b] = pi[a][b];
                            }
                        }
                        full[3][3] = n[0];
                        full[4][4] = n[1];
                        let mut cov = [[0.0; 2]; 2];
                        for a in 0..2 {
                            for b in 0..2 {
                                cov[a][b] = (0..5)
                                    .map(|k| {
                                        (0..5)
                                            .map(|l| jac[a][k] * full[k][l] * jac[b][l])
                                            .sum::<f64>()
                                    })
                                    .sum();
                            }
                        }
                        filters[j].update_position(seen, cov);
                    }
                }
                Target::Robot(_) => {}
            }
            filters[r].seconds += clock.elapsed().as_secs_f64();
        }
        for (r, f) in filters.iter_mut().enumerate() {
            let clock = Instant::now();
            f.predict_to(te, noise);
            let est = Estimate {
                t: te,
                mean: f.x,
                cov: f.p,
            };
            estimates[r].push(est);
            f.seconds += clock.elapsed().as_secs_f64();
        }
        next_eval += 1;
    }
    EkfOutput {
        estimates,
        seconds: filters.iter().map(|f| f.seconds).collect(),
        gated: filters.iter().map(|f| f.gated).collect(),
        skipped: filters.iter().map(|f| f.skipped).collect(),
    }
}

impl Filter<'_> {
    /// Updates with a direct measurement `z` of the position, of covariance `cov`.
    fn update_position(&mut self, z: [f64; 2], cov: [[f64; 2]; 2]) {
        let h = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let mut s = project(&h, &self.p);
        for i in 0..2 {
            for j in 0..2 {
                s[i][j] += cov[i][j];
            }
        }
        let Some(si) = inv2(&s) else {
            self.gated += 1;
            return;
        };
        let nu = [z[0] - self.x[0], z[1] - self.x[1]];
        // H selects the position: P Hᵀ is P's first two columns.
        let pht = self.p.map(|row| [row[0], row[1]]);
        self.gated_step(&pht, &s, &si, nu);
    }

    /// The gated Kalman step of both updates, from `pht` = P Hᵀ, the innovation `nu`, its
    /// covariance `s` and `si` = S⁻¹: a measurement past [`GATE`] is counted and dropped;
    /// otherwise K = P Hᵀ S⁻¹, x ← x + K ν and P ← P − K S Kᵀ (symmetrised).
    fn gated_step(
        &mut self,
        pht: &[[f64; 2]; 3],
        s: &[[f64; 2]; 2],
        si: &[[f64; 2]; 2],
        nu: [f64; 2],
    ) {
        let d2 = (0..2)
            .map(|i| (0..2).map(|j| nu[i] * si[i][j] * nu[j]).sum::<f64>())
            .sum::<f64>();
        if !d2.is_finite() {
            self.skipped += 1;
            return;
        }
        if d2 > GATE {
            self.gated += 1;
            return;
        }
        let mut k = [[0.0; 2]; 3];
        for i in 0..3 {
            for j in 0..2 {
                k[i][j] = (0..2).map(|l| pht[i][l] * si[l][j]).sum();
            }
        }
        for i in 0..3 {
            self.x[i] += k[i][0] * nu[0] + k[i][1] * nu[1];
        }
        self.x[2] = wrap(self.x[2]);
        let mut p = self.p;
        for i in 0..3 {
            for j in 0..3 {
                p[i][j] -= (0..2)
                    .map(|a| (0..2).map(|b| k[i][a] * s[a][b] * k[j][b]).sum::<f64>())
                    .sum::<f64>();
            }
        }
        for i in 0..3 {
            for j in 0..i {
                let m = 0.5 * (p[i][j] + p[j][i]);
                p[i][j] = m;
                p[j][i] = m;
            }
        }
        self.p = p;
    }
}
