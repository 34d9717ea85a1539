//! The centralised cooperative EKF of the MR.CLAM replay on synthetic robots whose truth
//! follows the filter's own model with Gaussian noise: consistent (mean NEES near 2 for the
//! 2-D position over many seeded runs, with and without cooperation), a robot-to-robot
//! measurement moving and coupling the observed robot, and undisturbed by non-finite numbers.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use setloc_replay::mrclam::ekf::{self, Estimate, Start};
use setloc_replay::mrclam::ekf_noise::{EkfNoise, Gaussian};
use setloc_replay::mrclam::load::{Landmark, Measurement, Odometry, RobotSensors, Sensors, Target};
use setloc_replay::mrclam::truth::wrap;
use std::f64::consts::PI;

/// The simulation's step (s): the filter's longest prediction step, and every event on it.
const DT: f64 = 0.05;
/// Steps simulated (30 s).
const STEPS: usize = 600;
/// Commands change every this many steps (0.5 s); the robots follow them 6 steps (0.3 s) late.
const COMMAND_STEPS: usize = 10;
const DELAY_STEPS: usize = 6;

fn noise() -> EkfNoise {
    EkfNoise {
        delay: DELAY_STEPS as f64 * DT,
        speed_scale: 0.95,
        yaw_scale: 1.05,
        speed_density: 1e-3,
        yaw_density: 2e-3,
        landmark_range: Gaussian {
            mean: 0.05,
            var: 0.1f64.powi(2),
        },
        landmark_bearing: Gaussian {
            mean: -0.01,
            var: 0.02f64.powi(2),
        },
        robot_range: Gaussian {
            mean: 0.0,
            var: 0.1f64.powi(2),
        },
        robot_bearing: Gaussian {
            mean: 0.0,
            var: 0.02f64.powi(2),
        },
    }
}

fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    // Box–Muller.
    let (u, v): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
    (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
}

/// One run: the sensors, every robot's start (drawn about the truth with its covariance)
/// and its truth at every step.
struct Run {
    sensors: Sensors,
    start: Vec<Start>,
    truth: Vec<Vec<[f64; 3]>>,
}

/// Two robots among four landmarks, each seeing a landmark every 0.25 s and the other robot
/// every 0.5 s, driven by varying commands (followed late and scaled, as the filter assumes)
/// with white rate noise of the filter's densities.
fn simulate(seed: u64, n: &EkfNoise) -> Run {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let landmarks: Vec<Landmark> = [[-4.0, -4.0], [4.0, -4.0], [4.0, 4.0], [-4.0, 4.0]]
        .iter()
        .enumerate()
        .map(|(i, &p)| Landmark {
            subject: 6 + i as u32,
            position: p,
            std: [0.0, 0.0],
        })
        .collect();
    let mut pose = [[-1.0, 0.0, 0.0], [1.0, 0.5, PI / 2.0]];
    let p0 = [0.1f64.powi(2), 0.1f64.powi(2), 0.05f64.powi(2)];
    let start = pose
        .iter()
        .map(|p| Start {
            t: 0.0,
            mean: [0, 1, 2].map(|k| p[k] + p0[k].sqrt() * gauss(&mut rng)),
            cov: [[p0[0], 0.0, 0.0], [0.0, p0[1], 0.0], [0.0, 0.0, p0[2]]],
        })
        .collect();
    let mut robots = vec![RobotSensors::default(), RobotSensors::default()];
    for (i, r) in robots.iter_mut().enumerate() {
        r.odometry = (0..STEPS / COMMAND_STEPS)
            .map(|c| {
                let c = c as f64;
                Odometry {
                    t: c * COMMAND_STEPS as f64 * DT,
                    v: 0.15 + 0.05 * (c + i as f64).sin(),
                    w: 0.3 * (0.7 * c + 2.0 * i as f64).sin(),
                }
            })
            .collect();
    }
    let mut truth = vec![vec![], vec![]];
    for k in 1..=STEPS {
        for (i, p) in pose.iter_mut().enumerate() {
            // The command in force during step k − 1 → k, delayed.
            let (v, w) = match (k - 1).checked_sub(DELAY_STEPS) {
                None => (0.0, 0.0),
                Some(j) => {
                    let o = robots[i].odometry[j / COMMAND_STEPS];
                    (n.speed_scale * o.v, n.yaw_scale * o.w)
                }
            };
            let ev = (n.speed_density / DT).sqrt() * gauss(&mut rng);
            let ew = (n.yaw_density / DT).sqrt() * gauss(&mut rng);
            p[0] += (v + ev) * DT * p[2].cos();
            p[1] += (v + ev) * DT * p[2].sin();
            p[2] = wrap(p[2] + (w + ew) * DT);
            truth[i].push(*p);
        }
        let t = k as f64 * DT;
        for i in 0..2 {
            let seen = if k % 5 == 0 {
                Some((
                    Target::Landmark((k / 5 + i) % 4),
                    &n.landmark_range,
                    &n.landmark_bearing,
                ))
            } else if k % 10 == 2 + 5 * i {
                Some((Target::Robot(1 - i), &n.robot_range, &n.robot_bearing))
            } else {
                None
            };
            if let Some((target, r, b)) = seen {
                let to = match target {
                    Target::Landmark(l) => landmarks[l].position,
                    Target::Robot(j) => [pose[j][0], pose[j][1]],
                };
                let (dx, dy) = (to[0] - pose[i][0], to[1] - pose[i][1]);
                robots[i].measurements.push(Measurement {
                    t,
                    target,
                    range: dx.hypot(dy) + r.mean + r.var.sqrt() * gauss(&mut rng),
                    bearing: wrap(
                        dy.atan2(dx) - pose[i][2] + b.mean + b.var.sqrt() * gauss(&mut rng),
                    ),
                });
            }
        }
    }
    Run {
        sensors: Sensors {
            landmarks,
            robots,
            t0: 0.0,
        },
        start,
        truth,
    }
}

/// The evaluation instants: every 0.1 s (every other step).
fn eval() -> Vec<f64> {
    (1..=STEPS / 2).map(|j| (2 * j) as f64 * DT).collect()
}

fn nees(e: &Estimate, truth: &[f64; 3]) -> f64 {
    let c = e.cov;
    setloc_replay::summary::nees(
        [e.mean[0], e.mean[1]],
        [[c[0][0], c[0][1]], [c[1][0], c[1][1]]],
        [truth[0], truth[1]],
    )
}

/// Mean 2-D NEES over every robot, instant and run of `runs` seeded runs.
fn mean_nees(runs: u64, filter: impl Fn(&Run, &EkfNoise) -> ekf::EkfOutput) -> f64 {
    let n = noise();
    let (mut sum, mut count) = (0.0, 0usize);
    for seed in 1..=runs {
        let run = simulate(seed, &n);
        let out = filter(&run, &n);
        for (r, estimates) in out.estimates.iter().enumerate() {
            for e in estimates {
                let k = (e.t / DT).round() as usize;
                sum += nees(e, &run.truth[r][k - 1]);
                count += 1;
            }
        }
    }
    sum / count as f64
}

#[test]
fn the_joint_filter_is_consistent_on_its_own_model() {
    for cooperation in [true, false] {
        let m = mean_nees(200, |run, n| {
            ekf::run(&run.sensors, n, cooperation, &run.start, &eval()).unwrap()
        });
        eprintln!("mean NEES over 200 runs, cooperation {cooperation}: {m:.6}");
        assert!(
            (1.5..=2.7).contains(&m),
            "mean NEES {m} over 200 runs (cooperation {cooperation})"
        );
    }
}

#[test]
fn a_robot_to_robot_measurement_moves_the_observed_robot_and_couples_them() {
    let n = noise();
    let mut run = simulate(7, &n);
    // Robot 1 blind to landmarks: all it learns comes from the other robot.
    run.sensors.robots[1]
        .measurements
        .retain(|m| matches!(m.target, Target::Robot(_)));
    run.sensors.robots[0]
        .measurements
        .retain(|m| matches!(m.target, Target::Landmark(_)) || m.t < 1.0);
    let on = ekf::run(&run.sensors, &n, true, &run.start, &eval()).unwrap();
    let off = ekf::run(&run.sensors, &n, false, &run.start, &eval()).unwrap();
    // After robot 0's one sighting of robot 1 (at 0.1 s) and robot 1's of robot 0 (at 0.35 s):
    let k = eval().iter().position(|&t| t >= 0.5).unwrap();
    let (a, b) = (&on.estimates[1][k], &off.estimates[1][k]);
    assert!(
        a.cov[0][0] + a.cov[1][1] < b.cov[0][0] + b.cov[1][1],
        "{a:?} vs {b:?}"
    );
    assert_ne!(a.mean, b.mean);
    // After the meetings stop (1 s), robot 0's landmark update at 2.25 s moves robot 1 —
    // only through the cross-covariance: without that one measurement of robot 0, robot 1's
    // estimate at 2.3 s differs with cooperation, and is the same to the bit without.
    let mut fewer = run.sensors.clone();
    let before = fewer.robots[0].measurements.len();
    fewer.robots[0]
        .measurements
        .retain(|m| (m.t - 2.25).abs() > 1e-9);
    assert_eq!(fewer.robots[0].measurements.len() + 1, before);
    let k = eval().iter().position(|&t| t >= 2.3 - 1e-9).unwrap();
    for (cooperation, full) in [(true, &on), (false, &off)] {
        let without = ekf::run(&fewer, &n, cooperation, &run.start, &eval()).unwrap();
        let (a, b) = (&full.estimates[1][k], &without.estimates[1][k]);
        let moved = (a.mean[0] - b.mean[0]).hypot(a.mean[1] - b.mean[1]);
        if cooperation {
            assert!(
                moved > 1e-4,
                "robot 1 moved {moved} m by robot 0's landmark"
            );
            assert!(a.cov[0][0] < b.cov[0][0] || a.cov[1][1] < b.cov[1][1]);
        } else {
            assert_eq!((a.mean, a.cov), (b.mean, b.cov));
        }
    }
}

#[test]
fn non_finite_measurements_are_skipped_and_counted() {
    let n = noise();
    let mut run = simulate(3, &n);
    let clean = ekf::run(&run.sensors, &n, true, &run.start, &eval()).unwrap();
    let ms = &mut run.sensors.robots[0].measurements;
    ms[3].range = f64::NAN;
    ms[5].bearing = f64::INFINITY;
    ms[8].range = f64::NEG_INFINITY;
    let out = ekf::run(&run.sensors, &n, true, &run.start, &eval()).unwrap();
    assert_eq!(out.skipped[0], clean.skipped[0] + 3);
    for e in out.estimates.iter().flatten() {
        assert!(
            e.mean
                .iter()
                .chain(e.cov.iter().flatten())
                .all(|v| v.is_finite()),
            "{e:?}"
        );
    }
}
