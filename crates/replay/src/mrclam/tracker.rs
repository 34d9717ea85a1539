//! Guaranteed set-membership tracking of all robots over time: each robot's pose box is
//! propagated with its odometry (bounded errors) between measurements and contracted, at
//! each measurement, by the relaxed intersection of its last measurements ([`Window`]).
//!
//! Soundness rests on two stated assumptions: (1) the true forward speed and yaw rate lie in
//! the hull of the commands of the last [`LAG`](super::calibrate::LAG) s widened by the calibrated rate bounds; (2)
//! in every window of a robot's last `m` measurements at most `q` break their error bounds.
//! The box is then a guaranteed enclosure; when a window has no pose left satisfying all but
//! `q` (an assumption is broken), the correction is skipped and counted, and the propagated
//! box goes on.

use super::calibrate::{Bounds, ErrorBound, command_hull};
use super::load::{Odometry, Sensors, Target};
use super::model::{POSE, Slot, Window};
use setloc_interval::Interval;
use std::time::Instant;

/// The longest propagation step (s): a long gap between commands is cut into steps this
/// long, so that the heading's hull over one step stays narrow.
const MAX_STEP: f64 = 0.05;
/// Landmark survey: the position is known to ± this many standard deviations.
pub const SURVEY_SIGMAS: f64 = 3.0;

/// How the tracker runs.
#[derive(Clone, Copy, Debug)]
pub struct TrackerConfig {
    /// Measurements in each robot's window (`m`).
    pub window: usize,
    /// Outliers tolerated in each window (`q`).
    pub q: usize,
    /// Use the robot-to-robot measurements.
    pub cooperation: bool,
    /// The initial pose is known to ± this much: position (m), heading (rad).
    pub start_margin: [f64; 2],
}

/// One robot's box at one evaluation instant.
#[derive(Clone, Copy, Debug)]
pub struct Snapshot {
    /// Time (s since the start).
    pub t: f64,
    /// `[x, y, θ]`.
    pub pose: [Interval; POSE],
}

/// Counts of what happened to one robot's corrections.
#[derive(Clone, Copy, Debug, Default)]
pub struct CorrectionStats {
    /// Corrections made (own measurements and, with cooperation, the reverse constraints).
    pub corrections: usize,
    /// Corrections skipped because no pose satisfied all but `q` of the window.
    pub inconsistent: usize,
}

/// What the tracker produced.
#[derive(Clone, Debug)]
pub struct TrackerOutput {
    /// Per robot, its box at every evaluation instant.
    pub snapshots: Vec<Vec<Snapshot>>,
    /// Per robot, the wall-clock time spent on it (s).
    pub seconds: Vec<f64>,
    /// Per robot, the correction counts.
    pub stats: Vec<CorrectionStats>,
}

/// The motion bounds in force after one command: speed and yaw rate intervals.
#[derive(Clone, Copy, Debug)]
struct Motion {
    v: Interval,
    w: Interval,
}

/// One robot's tracking state.
struct Robot<'a> {
    pose: [Interval; POSE],
    t: f64,
    odometry: &'a [Odometry],
    /// `motion[i]`: the bounds while command `i` is the latest; `before`: before the first.
    motion: Vec<Motion>,
    before: Motion,
    next: usize,
    slots: Vec<Slot>,
    oldest: usize,
    window: Window,
    seconds: f64,
    stats: CorrectionStats,
}

fn widen(hull: [f64; 2], e: &ErrorBound) -> Interval {
    Interval::new(hull[0], hull[1]) + Interval::new(e.lo, e.hi)
}

impl<'a> Robot<'a> {
    fn new(
        odometry: &'a [Odometry],
        bounds: &Bounds,
        cfg: &TrackerConfig,
        start: [Interval; POSE],
    ) -> Self {
        let motion = odometry
            .iter()
            .map(|o| {
                let (v, w) = command_hull(odometry, o.t);
                Motion {
                    v: widen(v, &bounds.velocity),
                    w: widen(w, &bounds.yaw_rate),
                }
            })
            .collect();
        Robot {
            pose: start,
            t: 0.0,
            odometry,
            motion,
            before: Motion {
                v: widen([0.0, 0.0], &bounds.velocity),
                w: widen([0.0, 0.0], &bounds.yaw_rate),
            },
            next: odometry.partition_point(|o| o.t <= 0.0),
            slots: vec![Slot::VACANT; cfg.window],
            oldest: 0,
            window: Window::new(cfg.window, cfg.q),
            seconds: 0.0,
            stats: CorrectionStats::default(),
        }
    }

    /// Propagates the pose (and the window's slots) to `t`.
    fn propagate(&mut self, t: f64) {
        while self.t < t {
            let m = if self.next == 0 {
                self.before
            } else {
                self.motion[self.next - 1]
            };
            let mut end = (self.t + MAX_STEP).min(t);
            // Commands whose bounds are those in force do not end the step (the hull of the
            // last second's commands changes far less often than the commands come).
            while let Some(o) = self.odometry.get(self.next) {
                if o.t > end {
                    break;
                }
                let after = self.motion[self.next];
                if after.v == m.v && after.w == m.w {
                    self.next += 1;
                } else {
                    end = o.t;
                    break;
                }
            }
            if end > self.t {
                let dt = Interval::point(end) - Interval::point(self.t);
                let [x, y, th] = &mut self.pose;
                let next = *th + m.w * dt;
                let during = *th | next;
                let step = m.v * dt;
                *x += step * during.cos();
                *y += step * during.sin();
                *th = keep_one_turn(next);
                for s in &mut self.slots {
                    s.transport(m.v, m.w, dt);
                }
                self.t = end;
            }
            if self.odometry.get(self.next).is_some_and(|o| o.t <= self.t) {
                self.next += 1;
            }
        }
    }

    /// Adds `slot` to the window (replacing the oldest) and contracts the pose.
    fn correct(&mut self, slot: Slot) {
        self.slots[self.oldest] = slot;
        self.oldest = (self.oldest + 1) % self.slots.len();
        self.stats.corrections += 1;
        if !self.window.contract(&mut self.pose, &self.slots) {
            self.stats.inconsistent += 1;
        }
    }
}

/// A heading interval wider than one turn says nothing more than one turn: cut it to
/// `mid ± π` (every heading is equal, modulo 2π, to one in there).
fn keep_one_turn(th: Interval) -> Interval {
    if th.wid() > 2.0 * Interval::PI.inf() {
        let m = th.mid();
        Interval::point(m) + Interval::new(-Interval::PI.sup(), Interval::PI.sup())
    } else {
        th
    }
}

/// `value − error`: the true value's interval from the measured one.
fn true_value(measured: f64, e: &ErrorBound) -> Interval {
    Interval::point(measured) - Interval::new(e.lo, e.hi)
}

/// Runs the tracker over `sensors` with `bounds`, from the initial poses `start` (per robot
/// `[x, y, θ]` at time 0, known to ± `cfg.start_margin`), recording every robot's box at the
/// instants `eval` (increasing); `progress(t, end)` is called as it goes.
pub fn track(
    sensors: &Sensors,
    bounds: &Bounds,
    start: &[[f64; 3]],
    cfg: &TrackerConfig,
    eval: &[f64],
    progress: &mut dyn FnMut(f64, f64),
) -> TrackerOutput {
    let lm = &sensors.landmarks;
    let mut robots: Vec<Robot> = sensors
        .robots
        .iter()
        .zip(start)
        .map(|(s, p)| {
            let around = |c: f64, m: f64| Interval::point(c) + Interval::new(-m, m);
            let [dp, dh] = cfg.start_margin;
            let pose = [around(p[0], dp), around(p[1], dp), around(p[2], dh)];
            Robot::new(&s.odometry, bounds, cfg, pose)
        })
        .collect();
    let targets: Vec<[Interval; 2]> = lm
        .iter()
        .map(|l| {
            let at = |d: usize| {
                Interval::point(l.position[d])
                    + Interval::point(SURVEY_SIGMAS) * Interval::new(-l.std[d], l.std[d])
            };
            [at(0), at(1)]
        })
        .collect();

    let mut events: Vec<(f64, usize, usize)> = sensors
        .robots
        .iter()
        .enumerate()
        .flat_map(|(r, s)| {
            s.measurements
                .iter()
                .enumerate()
                .map(move |(i, m)| (m.t, r, i))
        })
        .collect();
    events.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));

    let end = eval.last().copied().unwrap_or(0.0);
    let mut snapshots: Vec<Vec<Snapshot>> = vec![Vec::with_capacity(eval.len()); robots.len()];
    let mut next_eval = 0;
    let mut next_progress = 0.0;
    let mut snapshot_until = |t: f64, robots: &mut [Robot], next_eval: &mut usize| {
        while *next_eval < eval.len() && eval[*next_eval] <= t {
            let te = eval[*next_eval];
            for (r, rob) in robots.iter_mut().enumerate() {
                let clock = Instant::now();
                rob.propagate(te);
                snapshots[r].push(Snapshot {
                    t: te,
                    pose: rob.pose,
                });
                rob.seconds += clock.elapsed().as_secs_f64();
            }
            *next_eval += 1;
        }
    };
    for &(t, r, i) in &events {
        if t > end {
            break;
        }
        snapshot_until(t, &mut robots, &mut next_eval);
        if t >= next_progress {
            progress(t, end);
            next_progress = t + 10.0;
        }
        let m = sensors.robots[r].measurements[i];
        match m.target {
            Target::Landmark(l) => {
                let clock = Instant::now();
                let rob = &mut robots[r];
                rob.propagate(t);
                let range = true_value(m.range, &bounds.landmark_range) & Interval::POSITIVE;
                let bearing = true_value(m.bearing, &bounds.landmark_bearing);
                rob.correct(Slot::new(range, bearing, targets[l]));
                rob.seconds += clock.elapsed().as_secs_f64();
            }
            Target::Robot(j) if cfg.cooperation => {
                let clock = Instant::now();
                robots[j].propagate(t);
                let seen = [robots[j].pose[0], robots[j].pose[1]];
                let split = clock.elapsed().as_secs_f64();
                robots[j].seconds += split;
                let clock = Instant::now();
                let rob = &mut robots[r];
                rob.propagate(t);
                let range = true_value(m.range, &bounds.robot_range) & Interval::POSITIVE;
                let bearing = true_value(m.bearing, &bounds.robot_bearing);
                rob.correct(Slot::new(range, bearing, seen));
                // Where the observer's box and the measurement put the observed robot.
                let dir = rob.pose[2] + bearing;
                let pushed = [
                    rob.pose[0] + range * dir.cos(),
                    rob.pose[1] + range * dir.sin(),
                ];
                rob.seconds += clock.elapsed().as_secs_f64();
                let clock = Instant::now();
                robots[j].correct(Slot::new(Interval::ZERO, Interval::ZERO, pushed));
                robots[j].seconds += clock.elapsed().as_secs_f64();
            }
            Target::Robot(_) => {}
        }
    }
    snapshot_until(f64::INFINITY, &mut robots, &mut next_eval);
    progress(end, end);
    TrackerOutput {
        snapshots,
        seconds: robots.iter().map(|r| r.seconds).collect(),
        stats: robots.iter().map(|r| r.stats).collect(),
    }
}
