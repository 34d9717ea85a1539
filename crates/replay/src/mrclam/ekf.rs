//! The baseline: the standard centralised cooperative EKF (Roumeliotis & Bekey 2002) on the
//! same data and motion model — one joint state of every robot's pose `(x, y, θ)`, each
//! robot predicted on its own block by its unicycle model driven by its (delayed) commands,
//! the cross-covariances carried through the Jacobians; a landmark updates the observer's
//! block, a robot-to-robot range-bearing measurement both robots' blocks with the full joint
//! covariance, so the correlations it creates are kept (and, through them, every robot that
//! shares them gains). Without cooperation no update couples two blocks: the cross-covariances
//! stay zero and it is exactly one independent filter per robot.
//!
//! The noise is [`EkfNoise`] (from the calibration segment). Measurements whose Mahalanobis
//! distance exceeds the 99.9 % χ² gate are dropped and counted; a measurement whose
//! innovation is not finite is skipped and counted apart. A robot joins the filter at its
//! [`Start`] (when the tracker's heading sectors merged: the centre of that box, the uniform
//! distribution's variance on it), uncorrelated with the others; before, it is not in the
//! filter — nothing predicts it, and no measurement by or of it is used (a huge covariance
//! instead would make the linearisation about a meaningless mean). Never from the truth.
//!
//! Here: the state's layout, the unicycle and the range-bearing model with their Jacobians;
//! the covariance algebra, the positive-definiteness check and the gate are the kernel's
//! ([`crate::ekf`]).
// Fixed-size matrix algebra reads best written with its indices.
#![allow(clippy::needless_range_loop)]

use super::ekf_noise::{EkfNoise, Gaussian};
use super::load::{Odometry, ROBOTS, Sensors, Target};
use super::truth::wrap;
use crate::ekf::{self as kernel, Refused, Shear};
use std::time::Instant;

/// The 99.9 % quantile of χ² with 2 degrees of freedom.
pub const GATE: f64 = 13.815;
/// The longest prediction step (s).
const MAX_STEP: f64 = 0.05;
/// The joint state's dimension: `(x, y, θ)` of at most [`ROBOTS`] robots.
const D: usize = 3 * ROBOTS;

type M3 = [[f64; 3]; 3];

/// Where and when a robot joins the filter.
#[derive(Clone, Copy, Debug)]
pub struct Start {
    /// Time (s since the start).
    pub t: f64,
    /// Mean `[x, y, θ]`.
    pub mean: [f64; 3],
    /// Covariance.
    pub cov: M3,
}

impl From<Start> for Estimate {
    fn from(s: Start) -> Estimate {
        Estimate {
            t: s.t,
            mean: s.mean,
            cov: s.cov,
        }
    }
}

impl Start {
    /// The start at `t` from a box `[x, y, θ]`: its centre, and the uniform distribution's
    /// variance on each side.
    pub fn from_box(t: f64, b: &[setloc_interval::Interval; 3]) -> Start {
        let mut cov = [[0.0; 3]; 3];
        for d in 0..3 {
            cov[d][d] = b[d].wid().powi(2) / 12.0;
        }
        Start {
            t,
            mean: [b[0].mid(), b[1].mid(), wrap(b[2].mid())],
            cov,
        }
    }
}

/// One robot's estimate at one evaluation instant.
#[derive(Clone, Copy, Debug)]
pub struct Estimate {
    /// Time (s).
    pub t: f64,
    /// Mean `[x, y, θ]`.
    pub mean: [f64; 3],
    /// Covariance (the robot's block).
    pub cov: M3,
}

/// What a filter produced.
#[derive(Clone, Debug)]
pub struct EkfOutput {
    /// Per robot, the estimate at every evaluation instant (before the robot's start, its
    /// start: the caller decides what to report then).
    pub estimates: Vec<Vec<Estimate>>,
    /// Per robot, wall-clock time (s): its predictions and the updates it observed.
    pub seconds: Vec<f64>,
    /// Per robot (the observer), measurements dropped by the gate.
    pub gated: Vec<usize>,
    /// Per robot (the observer), measurements skipped for a non-finite innovation or
    /// innovation covariance (or a target closer than a millimetre).
    pub skipped: Vec<usize>,
}

/// Why the filter cannot run.
#[derive(Debug, thiserror::Error)]
#[error("the joint EKF holds at most {ROBOTS} robots, the recording has {0}")]
pub struct TooManyRobots(pub usize);

/// The measurement's Jacobian: two rows over at most five state columns (the observer's pose,
/// the observed robot's position).
type Jacobian = kernel::Jacobian<2, 5>;

/// Why an update was not applied.
enum Rejected {
    Gate,
    NotFinite,
}

impl From<Refused> for Rejected {
    fn from(r: Refused) -> Rejected {
        match r {
            Refused::Gate => Rejected::Gate,
            Refused::NotPositiveDefinite | Refused::NotFinite => Rejected::NotFinite,
        }
    }
}

/// The joint filter.
struct JointFilter<'a> {
    /// The joint state: robot `r`'s pose `(x, y, θ)` at `3r..3r + 3`.
    kf: kernel::Ekf<D>,
    t: f64,
    active: [bool; ROBOTS],
    odometry: Vec<&'a [Odometry]>,
    /// Per robot, the first command not yet in force (delayed) at `t`.
    next: [usize; ROBOTS],
    noise: EkfNoise,
    seconds: [f64; ROBOTS],
}

impl<'a> JointFilter<'a> {
    fn new(odometry: Vec<&'a [Odometry]>, noise: EkfNoise) -> Self {
        JointFilter {
            kf: kernel::Ekf::new().with_angles(std::array::from_fn(|a| a % 3 == 2), wrap),
            t: f64::NEG_INFINITY,
            active: [false; ROBOTS],
            odometry,
            next: [0; ROBOTS],
            noise,
            seconds: [0.0; ROBOTS],
        }
    }

    /// Robot `r` joins at `s` (the filter is at `s.t`), uncorrelated with the others.
    fn join(&mut self, r: usize, s: &Start) {
        let (b, kf) = (3 * r, &mut self.kf);
        for a in 0..D {
            for k in 0..3 {
                kf.p[a][b + k] = 0.0;
                kf.p[b + k][a] = 0.0;
            }
        }
        for i in 0..3 {
            kf.x[b + i] = s.mean[i];
            for j in 0..3 {
                kf.p[b + i][b + j] = s.cov[i][j];
            }
        }
        let delay = self.noise.delay;
        self.next[r] = self.odometry[r].partition_point(|o| o.t + delay <= s.t);
        self.active[r] = true;
    }

    /// Moves every robot in the filter to `t` (each on its own block: the joint transition
    /// is block-diagonal, so one robot after the other is exact).
    fn predict_to(&mut self, t: f64) {
        if t <= self.t {
            return;
        }
        for r in 0..ROBOTS {
            if self.active[r] {
                let clock = Instant::now();
                self.predict_robot(r, self.t, t);
                self.seconds[r] += clock.elapsed().as_secs_f64();
            }
        }
        self.t = t;
    }

    /// Robot `r`'s block from `from` to `to`, in steps of at most [`MAX_STEP`] that never
    /// straddle a (delayed) command change.
    fn predict_robot(&mut self, r: usize, from: f64, to: f64) {
        let (odometry, delay) = (self.odometry[r], self.noise.delay);
        let (qv, qw) = (self.noise.speed_density, self.noise.yaw_density);
        let (bx, by, bt) = (3 * r, 3 * r + 1, 3 * r + 2);
        let mut t = from;
        while t < to {
            let (v, w) = match self.next[r] {
                0 => (0.0, 0.0),
                i => (
                    self.noise.speed_scale * odometry[i - 1].v,
                    self.noise.yaw_scale * odometry[i - 1].w,
                ),
            };
            let mut end = (t + MAX_STEP).min(to);
            if let Some(o) = odometry.get(self.next[r]) {
                end = end.min(o.t + delay);
            }
            let dt = end - t;
            if dt > 0.0 {
                let x = &mut self.kf.x;
                let (c, s) = (x[bt].cos(), x[bt].sin());
                x[bx] += v * dt * c;
                x[by] += v * dt * s;
                x[bt] = wrap(x[bt] + w * dt);
                // F = I but for the position's dependence on the heading; the noise
                // G diag(qv, qw)·dt Gᵀ, G = [[c, 0], [s, 0], [0, 1]].
                let (fx, fy) = (-v * dt * s, v * dt * c);
                let (sv, sw) = (qv * dt, qw * dt);
                let shear = |to, f| Shear { to, from: bt, f };
                self.kf.predict(
                    &[shear(bx, fx), shear(by, fy)],
                    [bx, by],
                    [[c * c * sv, c * s * sv], [c * s * sv, s * s * sv]],
                );
                self.kf.add_noise([bt], [[sw]]);
                t = end;
            }
            if odometry.get(self.next[r]).is_some_and(|o| o.t + delay <= t) {
                self.next[r] += 1;
            }
        }
    }

    /// Robot `r`'s range `z[0]` and bearing `z[1]` (error means already removed, variances
    /// `var`) to a landmark at `target` with position covariance `target_cov`, or to robot
    /// `j`'s position.
    fn update(
        &mut self,
        r: usize,
        j: Option<usize>,
        z: [f64; 2],
        var: [f64; 2],
        target: [f64; 2],
        target_cov: [[f64; 2]; 2],
    ) -> Result<(), Rejected> {
        let (bx, by, bt) = (3 * r, 3 * r + 1, 3 * r + 2);
        let x = &self.kf.x;
        let target = j.map_or(target, |j| [x[3 * j], x[3 * j + 1]]);
        let (dx, dy) = (target[0] - x[bx], target[1] - x[by]);
        let q = dx * dx + dy * dy;
        // Closer than a millimetre the bearing is meaningless (NaN: a non-finite state).
        if q.is_nan() || q < 1e-6 {
            return Err(Rejected::NotFinite);
        }
        let d = q.sqrt();
        let mut jac = Jacobian {
            cols: [bx, by, bt, 0, 0],
            h: [
                [-dx / d, -dy / d, 0.0, 0.0, 0.0],
                [dy / q, -dx / q, -1.0, 0.0, 0.0],
            ],
            n: 3,
        };
        // The target's part of the Jacobian is minus the observer's position part.
        let ht = [[dx / d, dy / d], [-dy / q, dx / q]];
        let mut s = [[var[0], 0.0], [0.0, var[1]]];
        match j {
            Some(j) => {
                jac.cols[3] = 3 * j;
                jac.cols[4] = 3 * j + 1;
                for row in 0..2 {
                    jac.h[row][3] = ht[row][0];
                    jac.h[row][4] = ht[row][1];
                }
                jac.n = 5;
            }
            None => kernel::add_target_covariance(&mut s, &ht, &target_cov),
        }
        let nu = [z[0] - d, wrap(z[1] - wrap(dy.atan2(dx) - x[bt]))];
        Ok(self.kf.update_2d(&jac, s, nu, Some(GATE))?)
    }

    fn estimate(&self, r: usize, t: f64) -> Estimate {
        let (b, kf) = (3 * r, &self.kf);
        let mut cov = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                cov[i][j] = kf.p[b + i][b + j];
            }
        }
        Estimate {
            t,
            mean: [kf.x[b], kf.x[b + 1], kf.x[b + 2]],
            cov,
        }
    }
}

/// The measurement `m` with its error's mean removed, and the error variances.
fn corrected(range: f64, bearing: f64, r: &Gaussian, b: &Gaussian) -> ([f64; 2], [f64; 2]) {
    ([range - r.mean, bearing - b.mean], [r.var, b.var])
}

/// Runs the joint filter over `sensors`, robot `r` from `start[r]` (the measurements before
/// its start are ignored, by it and about it), recording the estimates at the instants `eval`.
pub fn run(
    sensors: &Sensors,
    noise: &EkfNoise,
    cooperation: bool,
    start: &[Start],
    eval: &[f64],
) -> Result<EkfOutput, TooManyRobots> {
    let n = sensors.robots.len();
    if n > ROBOTS {
        return Err(TooManyRobots(n));
    }
    let mut f = JointFilter::new(
        sensors
            .robots
            .iter()
            .map(|r| r.odometry.as_slice())
            .collect(),
        *noise,
    );
    // The robots in the order they join.
    let mut joining: Vec<usize> = (0..n).collect();
    joining.sort_by(|&a, &b| start[a].t.total_cmp(&start[b].t));
    let mut joined = 0;
    let mut advance = |f: &mut JointFilter, t: f64| {
        while let Some(&r) = joining.get(joined).filter(|&&r| start[r].t <= t) {
            f.predict_to(start[r].t);
            f.join(r, &start[r]);
            joined += 1;
        }
        f.predict_to(t);
    };
    let events = sensors.measurement_events();
    let mut estimates: Vec<Vec<Estimate>> = vec![Vec::with_capacity(eval.len()); n];
    let (mut gated, mut skipped) = (vec![0; n], vec![0; n]);
    let mut ev = events.iter().peekable();
    for &te in eval {
        while let Some(&&(t, r, i)) = ev.peek() {
            if t > te {
                break;
            }
            ev.next();
            advance(&mut f, t);
            let m = sensors.robots[r].measurements[i];
            let clock = Instant::now();
            let outcome = match m.target {
                _ if !f.active[r] => Ok(()),
                Target::Landmark(l) => {
                    let lm = &sensors.landmarks[l];
                    let (z, var) = corrected(
                        m.range,
                        m.bearing,
                        &noise.landmark_range,
                        &noise.landmark_bearing,
                    );
                    let cov = [[lm.std[0].powi(2), 0.0], [0.0, lm.std[1].powi(2)]];
                    f.update(r, None, z, var, lm.position, cov)
                }
                Target::Robot(j) if cooperation && f.active[j] => {
                    let (z, var) =
                        corrected(m.range, m.bearing, &noise.robot_range, &noise.robot_bearing);
                    f.update(r, Some(j), z, var, [0.0; 2], [[0.0; 2]; 2])
                }
                Target::Robot(_) => Ok(()),
            };
            match outcome {
                Ok(()) => {}
                Err(Rejected::Gate) => gated[r] += 1,
                Err(Rejected::NotFinite) => skipped[r] += 1,
            }
            f.seconds[r] += clock.elapsed().as_secs_f64();
        }
        advance(&mut f, te);
        for r in 0..n {
            estimates[r].push(if f.active[r] {
                f.estimate(r, te)
            } else {
                // the start prior, dated at the instant so that estimates[r][k].t == eval[k]
                Estimate {
                    t: te,
                    ..Estimate::from(start[r])
                }
            });
        }
    }
    Ok(EkfOutput {
        estimates,
        seconds: f.seconds[..n].to_vec(),
        gated,
        skipped,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn start(mean: [f64; 3], var: f64) -> Start {
        Start {
            t: 0.0,
            mean,
            cov: [[var, 0.0, 0.0], [0.0, var, 0.0], [0.0, 0.0, 0.01]],
        }
    }

    fn filter(odometry: &[Odometry]) -> JointFilter<'_> {
        let noise = EkfNoise {
            delay: 0.0,
            speed_scale: 1.0,
            yaw_scale: 1.0,
            speed_density: 1e-3,
            yaw_density: 1e-3,
            landmark_range: Gaussian {
                mean: 0.0,
                var: 0.01,
            },
            landmark_bearing: Gaussian {
                mean: 0.0,
                var: 1e-4,
            },
            robot_range: Gaussian {
                mean: 0.0,
                var: 0.01,
            },
            robot_bearing: Gaussian {
                mean: 0.0,
                var: 1e-4,
            },
        };
        let mut f = JointFilter::new(vec![odometry; 2], noise);
        f.t = 0.0;
        f.join(0, &start([0.0, 0.0, 0.0], 0.01));
        f.join(1, &start([2.0, 0.0, 0.0], 1.0));
        f
    }

    #[test]
    fn a_robot_to_robot_update_fills_the_cross_covariance_and_the_observed_block() {
        let odometry = [Odometry {
            t: 0.0,
            v: 0.1,
            w: 0.0,
        }];
        let mut f = filter(&odometry);
        f.predict_to(0.5);
        let cross = |f: &JointFilter| {
            (0..3)
                .flat_map(|i| (3..6).map(move |j| (i, j)))
                .map(|(i, j)| f.kf.p[i][j].abs())
                .fold(0.0, f64::max)
        };
        assert_eq!(cross(&f), 0.0, "prediction alone couples nobody");
        let before = f.kf.p[3][3] + f.kf.p[4][4];
        // Robot 0 sees robot 1 at 2.1 m, 0.05 rad to its left.
        let (v, b) = (f.noise.robot_range.var, f.noise.robot_bearing.var);
        assert!(
            f.update(0, Some(1), [2.1, 0.05], [v, b], [0.0; 2], [[0.0; 2]; 2])
                .is_ok()
        );
        assert!(
            f.kf.p[3][3] + f.kf.p[4][4] < 0.5 * before,
            "the observed robot's block shrinks"
        );
        assert!(cross(&f) > 1e-4, "the robots are now correlated");
        assert!((0..D).all(|i| (0..D).all(|j| f.kf.p[i][j] == f.kf.p[j][i])));
        // A robot not in the filter is not touched: rows 6.. stay zero.
        assert!(f.kf.p[6..].iter().flatten().all(|&v| v == 0.0));
    }
}
