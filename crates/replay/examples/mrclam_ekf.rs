//! What the joint state and each of the EKF's noise rules change, on one tracker run:
//! `cargo run --release -p setloc-replay --example mrclam_ekf -- DIR [--no-coop]`.
//!
//! Prints the calibration statistics behind the noise ([`mrclam::ekf_noise`]), then per
//! variant (each of the middle rows adds one change to the row above) every robot's EKF
//! RMSE, mean 2-D NEES (2 when consistent) and share of the instants with the truth within
//! 3σ per axis, from 60 s to the end; the mean NEES on the calibration segment (from the
//! robot's start to 60 s, where the rules were chosen); the gated measurements and the
//! filter's wall-clock time.
//!
//! The per-robot rows are the decentralised filter ([`decentralised`], here only): what
//! ignoring the correlations costs beside the joint filter.

use setloc_replay::ReplayOptions;
use setloc_replay::mrclam::{self, CALIBRATION_END, ekf, ekf_noise::EkfNoise};
use setloc_replay::summary::{nees, robot_summary};
use std::path::PathBuf;
use std::time::Instant;

type Filter = fn(&mrclam::load::Sensors, &EkfNoise, bool, &[ekf::Start], &[f64]) -> ekf::EkfOutput;

/// Mean 2-D NEES of robot `r`'s estimates from its start to the end of the calibration
/// segment (NaN if it starts after it).
fn calibration_nees(
    out: &ekf::EkfOutput,
    r: usize,
    start: f64,
    truth: &mrclam::load::Truth,
) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for e in out.estimates[r]
        .iter()
        .filter(|e| e.t >= start && e.t < CALIBRATION_END)
    {
        let Some(p) = truth.at(r, e.t) else { continue };
        let c = e.cov;
        sum += nees(
            [e.mean[0], e.mean[1]],
            [[c[0][0], c[0][1]], [c[1][0], c[1][1]]],
            [p.x, p.y],
        );
        n += 1;
    }
    sum / n as f64
}

fn main() {
    let mut dir = PathBuf::from("data/mrclam/MRCLAM_Dataset7");
    let mut opts = ReplayOptions::default();
    for a in std::env::args().skip(1) {
        match a.as_str() {
            "--no-coop" => opts.cooperation = false,
            _ => dir = PathBuf::from(a),
        }
    }
    let fail = |e: &dyn std::fmt::Display| -> ! {
        eprintln!("error: {e}");
        std::process::exit(2)
    };
    let run = mrclam::run(&dir, &opts, &mut |_, _| {}).unwrap_or_else(|e| fail(&e));
    // The truth of the calibration segment only (for its NEES column).
    let truth = mrclam::load::load(&dir)
        .unwrap_or_else(|e| fail(&e))
        .truth
        .before(CALIBRATION_END);
    let (noise, report) = &run.ekf_noise;
    println!(
        "commands delayed by {:.1} s, scaled by {:.4} (speed) and {:.4} (yaw rate)",
        noise.delay, noise.speed_scale, noise.yaw_scale
    );
    for (what, stats) in [("speed", &report.speed), ("yaw", &report.yaw)] {
        for (span, (mean, density)) in mrclam::spans::SPANS.iter().zip(stats.iter()) {
            println!("{what} error over {span:>4} s: mean {mean:+.4}, E[e²]/T {density:.3e}");
        }
    }
    println!(
        "lag-1 correlation of consecutive errors: landmark range {:.2}, bearing {:.2}; robot range {:.2}, bearing {:.2}",
        report.correlation[0], report.correlation[1], report.correlation[2], report.correlation[3]
    );
    let naive = EkfNoise::naive(&run.bounds);
    for (name, n) in [("naive", &naive), ("calibrated", noise)] {
        println!(
            "{name:<10} noise: delay {:.1} s, speed {:.2e} m²/s, yaw {:.2e} rad²/s, landmark σ {:.3} m {:.4} rad, robot σ {:.3} m {:.4} rad",
            n.delay,
            n.speed_density,
            n.yaw_density,
            n.landmark_range.var.sqrt(),
            n.landmark_bearing.var.sqrt(),
            n.robot_range.var.sqrt(),
            n.robot_bearing.var.sqrt()
        );
    }
    let delayed = EkfNoise {
        delay: noise.delay,
        ..naive
    };
    let rates = EkfNoise {
        speed_density: report.unscaled_density[0],
        yaw_density: report.unscaled_density[1],
        ..delayed
    };
    let scaled = EkfNoise {
        speed_scale: noise.speed_scale,
        yaw_scale: noise.yaw_scale,
        speed_density: noise.speed_density,
        yaw_density: noise.yaw_density,
        ..rates
    };
    let joint: Filter = |s, n, c, st, e| ekf::run(s, n, c, st, e).expect("at most five robots");
    let decentralised: Filter = decentralised::run;
    let variants: [(&str, Filter, &EkfNoise); 7] = [
        ("per-robot, naive noise", decentralised, &naive),
        ("joint, naive noise", joint, &naive),
        ("+ delayed commands", joint, &delayed),
        ("+ rate densities over spans", joint, &rates),
        ("+ command scales", joint, &scaled),
        ("+ measurement correlation", joint, noise),
        ("per-robot, calibrated noise", decentralised, noise),
    ];
    println!(
        "cooperation = {}; per robot: RMSE (m) / NEES / within 3σ (%) from {CALIBRATION_END} s; NEES on the calibration segment",
        opts.cooperation
    );
    for (name, filter, n) in variants {
        let clock = Instant::now();
        let out = filter(&run.sensors, n, opts.cooperation, &run.ekf_start, &run.eval);
        let secs = clock.elapsed().as_secs_f64();
        let cells: Vec<String> = run
            .with_ekf(&out)
            .iter()
            .map(|t| {
                let s = robot_summary(t);
                format!(
                    "{:.3}/{:4.1}/{:3.0}",
                    s.ekf_rmse,
                    s.ekf_nees,
                    100.0 * s.ekf_within_3sigma
                )
            })
            .collect();
        let calib: Vec<String> = (0..run.ekf_start.len())
            .map(|r| {
                format!(
                    "{:.1}",
                    calibration_nees(&out, r, run.ekf_start[r].t, &truth)
                )
            })
            .collect();
        let gated: usize = out.gated.iter().sum();
        println!(
            "{name:<28} {}  calib {}  gated {gated:>4}  {secs:.2} s",
            cells.join("  "),
            calib.join(" ")
        );
    }
}

/// The second baseline: one extended Kalman filter per robot (on the kernel,
/// [`setloc_replay::ekf`]), cooperative in the usual decentralised way — a robot-to-robot
/// measurement updates the observer with the observed robot's estimate (its covariance added
/// to the measurement noise) and the observed robot with the observer's; the
/// cross-correlations this creates are ignored, so the same information is counted again at
/// every meeting. Same motion model, noise ([`EkfNoise`]), gate and start as the joint filter
/// ([`ekf`]); without cooperation it is the joint filter (up to where the prediction steps
/// fall).
mod decentralised {
    use setloc_replay::ekf::{self as kernel, Jacobian, Refused, Shear};
    use setloc_replay::mrclam::ekf::{EkfOutput, Estimate, GATE, Start};
    use setloc_replay::mrclam::ekf_noise::EkfNoise;
    use setloc_replay::mrclam::load::{Odometry, Sensors, Target};
    use setloc_replay::mrclam::truth::wrap;
    use std::time::Instant;

    /// The longest prediction step (s).
    const MAX_STEP: f64 = 0.05;

    /// One robot's filter: its pose `(x, y, θ)`.
    struct Filter<'a> {
        kf: kernel::Ekf<3>,
        t: f64,
        odometry: &'a [Odometry],
        next: usize,
        seconds: f64,
        gated: usize,
        skipped: usize,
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
                    let x = &mut self.kf.x;
                    let (c, s) = (x[2].cos(), x[2].sin());
                    x[0] += v * dt * c;
                    x[1] += v * dt * s;
                    x[2] = wrap(x[2] + w * dt);
                    // G diag(sv·dt, sw·dt) Gᵀ with G = [[c, 0], [s, 0], [0, 1]].
                    let (qv, qw) = (sv * dt, sw * dt);
                    let shear = |to, f| Shear { to, from: 2, f };
                    self.kf.predict(
                        &[shear(0, -v * dt * s), shear(1, v * dt * c)],
                        [0, 1],
                        [[c * c * qv, c * s * qv], [c * s * qv, s * s * qv]],
                    );
                    self.kf.add_noise([2], [[qw]]);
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
        /// position covariance is `target_cov` (zero for a landmark).
        fn update(
            &mut self,
            z: [f64; 2],
            noise: [f64; 2],
            target: [f64; 2],
            target_cov: [[f64; 2]; 2],
        ) {
            let x = &self.kf.x;
            let (dx, dy) = (target[0] - x[0], target[1] - x[1]);
            let q = dx * dx + dy * dy;
            if q < 1e-6 {
                self.gated += 1;
                return;
            }
            let r = q.sqrt();
            let h = Jacobian {
                cols: [0, 1, 2],
                h: [[-dx / r, -dy / r, 0.0], [dy / q, -dx / q, -1.0]],
                n: 3,
            };
            // The target's part of the Jacobian is minus the position part.
            let ht = [[dx / r, dy / r], [-dy / q, dx / q]];
            let mut cov = [[noise[0], 0.0], [0.0, noise[1]]];
            kernel::add_target_covariance(&mut cov, &ht, &target_cov);
            let nu = [z[0] - r, wrap(z[1] - wrap(dy.atan2(dx) - x[2]))];
            let outcome = self.kf.update_2d(&h, cov, nu, Some(GATE));
            self.count(outcome);
        }

        /// Updates with a direct measurement `z` of the position, of covariance `cov`.
        fn update_position(&mut self, z: [f64; 2], cov: [[f64; 2]; 2]) {
            let h = Jacobian {
                cols: [0, 1],
                h: [[1.0, 0.0], [0.0, 1.0]],
                n: 2,
            };
            let nu = [z[0] - self.kf.x[0], z[1] - self.kf.x[1]];
            let outcome = self.kf.update_2d(&h, cov, nu, Some(GATE));
            self.count(outcome);
        }

        /// A measurement past the gate, or whose innovation covariance is not positive
        /// definite, is counted as gated; one with a non-finite innovation as skipped.
        fn count(&mut self, outcome: Result<(), Refused>) {
            match outcome {
                Ok(()) => {}
                Err(Refused::Gate | Refused::NotPositiveDefinite) => self.gated += 1,
                Err(Refused::NotFinite) => self.skipped += 1,
            }
        }
    }

    /// Runs the filters over `sensors`, robot `r`'s from `start[r]` (the measurements before
    /// its start are ignored, by it and about it), recording the estimates at the instants
    /// `eval`.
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
            .map(|(s, st)| {
                let mut kf = kernel::Ekf::new().with_angles([false, false, true], wrap);
                (kf.x, kf.p) = (st.mean, st.cov);
                Filter {
                    kf,
                    t: st.t,
                    odometry: &s.odometry,
                    next: s.odometry.partition_point(|o| o.t + noise.delay <= st.t),
                    seconds: 0.0,
                    gated: 0,
                    skipped: 0,
                }
            })
            .collect();
        let events = sensors.measurement_events();
        let mut estimates: Vec<Vec<Estimate>> = vec![Vec::with_capacity(eval.len()); filters.len()];
        let mut ev = events.iter().peekable();
        for &te in eval {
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
                        let lm = &sensors.landmarks[l];
                        let z = [
                            m.range - noise.landmark_range.mean,
                            m.bearing - noise.landmark_bearing.mean,
                        ];
                        let n = [noise.landmark_range.var, noise.landmark_bearing.var];
                        let cov = [[lm.std[0].powi(2), 0.0], [0.0, lm.std[1].powi(2)]];
                        f.update(z, n, lm.position, cov);
                    }
                    Target::Robot(j) if cooperation => {
                        filters[r].predict_to(t, noise);
                        filters[j].predict_to(t, noise);
                        let z = [
                            m.range - noise.robot_range.mean,
                            m.bearing - noise.robot_bearing.mean,
                        ];
                        let n = [noise.robot_range.var, noise.robot_bearing.var];
                        let (xj, pj) = (filters[j].kf.x, filters[j].kf.p);
                        let cov_j = [[pj[0][0], pj[0][1]], [pj[1][0], pj[1][1]]];
                        let (xi, pi) = (filters[r].kf.x, filters[r].kf.p);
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
                            full[a][..3].copy_from_slice(&pi[a]);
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
                    Target::Robot(_) => {}
                }
                filters[r].seconds += clock.elapsed().as_secs_f64();
            }
            for (r, f) in filters.iter_mut().enumerate() {
                let clock = Instant::now();
                f.predict_to(te, noise);
                estimates[r].push(Estimate {
                    t: te,
                    mean: f.kf.x,
                    cov: f.kf.p,
                });
                f.seconds += clock.elapsed().as_secs_f64();
            }
        }
        EkfOutput {
            estimates,
            seconds: filters.iter().map(|f| f.seconds).collect(),
            gated: filters.iter().map(|f| f.gated).collect(),
            skipped: filters.iter().map(|f| f.skipped).collect(),
        }
    }
}
