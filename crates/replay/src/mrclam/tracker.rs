//! Guaranteed set-membership tracking of all robots over time: each robot's pose box is
//! propagated with its odometry (bounded errors) between measurements and contracted, at
//! each measurement, by the relaxed intersection of its last measurements ([`Window`]).
//!
//! Soundness rests on four stated assumptions: (1) the true forward speed and yaw rate lie
//! in the hull of the commands of the last [`LAG`](super::calibrate::LAG) s widened by the
//! calibrated rate bounds; (2) over any span the true heading change lies within the
//! calibrated drift of both integrated references ([`super::drift`];
//! [`TrackerConfig::heading_drift`]); (3) over any span the true displacement lies within
//! the calibrated distance error of the delayed commanded speed driven along the heading
//! ([`super::distance`]; [`TrackerConfig::distance`]); (4) in every window of a robot's last `m` measurements
//! at most `q` break their error bounds.
//! The box is then a guaranteed enclosure; when a window has no pose left satisfying all but
//! `q` (an assumption is broken), the correction is skipped and counted, and the propagated
//! box goes on.
//!
//! **Start without a pose.** Each robot starts anywhere in the arena (the landmarks' extent
//! widened by [`TrackerConfig::arena_margin`]) with its heading unknown: the domain is a union
//! of boxes, one per heading sector of `[−π, π]` ([`TrackerConfig::sectors`] of them), each
//! propagated and contracted on its own; a sector the window empties holds no pose consistent
//! with the assumptions and is dropped. When the survivors' headings (unwrapped to one turn)
//! fit in [`MERGE_BELOW`] rad, the domain becomes their hull, one box (the convergence).

use super::calibrate::{Bounds, ErrorBound, command_hull};
use super::distance::{DistanceBound, Residuals, Travelled, reference_step};
use super::drift::{HeadingDrift, Since};
use super::load::{Odometry, Sensors, Target};
use super::model::{POSE, Slot, StepMotion, Window, piece};
use super::spans::CommandIntegral;
use setloc_interval::Interval;
use setloc_track::{Correction, CorrectionStats, Inbox, StateMsg, Wait};
use std::time::Instant;

/// The longest propagation step (s): a long gap between commands is cut into steps this
/// long, so that the heading's hull over one step stays narrow.
const MAX_STEP: f64 = 0.05;
/// Landmark survey: the position is known to ± this many standard deviations.
pub const SURVEY_SIGMAS: f64 = 3.0;
/// The sectors merge into one box once their headings' hull is at most this wide (rad).
pub const MERGE_BELOW: f64 = 1.0;

/// How the tracker runs.
#[derive(Clone, Copy, Debug)]
pub struct TrackerConfig {
    /// Measurements in each robot's window (`m`).
    pub window: usize,
    /// Outliers tolerated in each window (`q`).
    pub q: usize,
    /// Use the robot-to-robot measurements.
    pub cooperation: bool,
    /// The robots start at most this far (m) outside the landmarks' bounding box.
    pub arena_margin: f64,
    /// Heading sectors the unknown initial heading is cut into.
    pub sectors: usize,
    /// Bound the heading change over a span by the calibrated drift as well as by the
    /// per-step rate bound (both assumptions; see [`super::drift`]).
    pub heading_drift: bool,
    /// Bound the displacement over a span by the calibrated distance error as well as by
    /// the per-step speed bound (an assumption; see [`super::distance`]).
    pub distance: bool,
}

/// One robot's box at one evaluation instant.
#[derive(Clone, Copy, Debug)]
pub struct Snapshot {
    /// Time (s since the start).
    pub t: f64,
    /// `[x, y, θ]`.
    pub pose: [Interval; POSE],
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
    /// Per robot, when its sectors merged into one box, and that box (`None`: never).
    pub converged: Vec<Option<(f64, [Interval; POSE])>>,
    /// The initial box (the arena, heading `[−π, π]`), the same for every robot.
    pub start: [Interval; POSE],
}

/// How many past headings of each sector the drift bound starts from (its last corrections'):
/// the drift grows slower than the per-step bound, so an older, wider heading may still give
/// the narrower bound now.
const ANCHORS: usize = 16;

/// A sector's heading at a past correction, for the drift bound: the true heading is now
/// `theta` plus the heading change since, which the drift bounds, and its position is
/// `position` plus the displacement since, which the distance bound bounds. An unused anchor
/// has `theta = ℝ`.
#[derive(Clone, Copy, Debug)]
struct Anchor {
    theta: Interval,
    since: Since,
    position: [Interval; 2],
    /// The distance bound's residual in the world frame, from `theta` (`NONE` without it).
    residuals: Residuals,
    travelled: Travelled,
}

impl Anchor {
    const UNUSED: Anchor = Anchor {
        theta: Interval::ENTIRE,
        since: Since::start(Interval::ZERO),
        position: [Interval::ENTIRE, Interval::ENTIRE],
        residuals: Residuals::NONE,
        travelled: Travelled::START,
    };

    fn at(
        [x, y, theta]: [Interval; POSE],
        delayed_now: Interval,
        distance: Option<&DistanceBound>,
    ) -> Anchor {
        Anchor {
            theta,
            since: Since::start(delayed_now),
            position: [x, y],
            residuals: distance.map_or(Residuals::NONE, |d| {
                d.residuals(Some([theta.cos(), theta.sin()]))
            }),
            travelled: Travelled::START,
        }
    }

    /// Only `at(pose, delayed_now, distance)`: the others start from another
    /// representation of the heading (whole turns apart).
    fn only(
        pose: [Interval; POSE],
        delayed_now: Interval,
        distance: Option<&DistanceBound>,
    ) -> [Anchor; ANCHORS] {
        let mut a = [Anchor::UNUSED; ANCHORS];
        a[0] = Anchor::at(pose, delayed_now, distance);
        a
    }
}

/// One robot's tracking state.
struct Robot<'a> {
    /// The hull of `sectors`: what is reported and what others see.
    pose: [Interval; POSE],
    /// The domain: a union of boxes (one while converged).
    sectors: Vec<[Interval; POSE]>,
    /// Per sector, its headings at its last corrections (a ring, `anchor_next` the oldest).
    anchors: Vec<[Anchor; ANCHORS]>,
    anchor_next: usize,
    drift: Option<HeadingDrift>,
    /// The distance bound and its residuals in a slot's body frame.
    distance: Option<(DistanceBound, Residuals)>,
    /// The commanded yaw rate integrated, for the drift's delayed reference.
    turn: CommandIntegral<'a>,
    /// Scratch: which sectors the last correction kept.
    kept: Vec<bool>,
    converged: Option<(f64, [Interval; POSE])>,
    t: f64,
    odometry: &'a [Odometry],
    /// `motion[i]`: the bounds while command `i` is the latest; `before`: before the first.
    motion: Vec<StepMotion>,
    before: StepMotion,
    next: usize,
    slots: Vec<Slot>,
    oldest: usize,
    window: Window,
    /// Outliers tolerated in the window.
    q: usize,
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
        start: &[[Interval; POSE]],
    ) -> Self {
        let motion = odometry
            .iter()
            .map(|o| {
                let (v, w) = command_hull(odometry, o.t);
                StepMotion {
                    v: widen(v, &bounds.velocity),
                    w: widen(w, &bounds.yaw_rate),
                    commanded: Interval::new(w[0], w[1]),
                }
            })
            .collect();
        let mut rob = Robot {
            pose: start[0],
            sectors: start.to_vec(),
            anchors: start
                .iter()
                .map(|s| Anchor::only(*s, Interval::ZERO, None))
                .collect(),
            anchor_next: 1 % ANCHORS,
            drift: cfg.heading_drift.then_some(bounds.heading_drift),
            distance: cfg
                .distance
                .then(|| (bounds.distance, bounds.distance.residuals(None))),
            turn: CommandIntegral::turn(odometry),
            kept: vec![false; start.len()],
            converged: None,
            t: 0.0,
            odometry,
            motion,
            before: StepMotion {
                v: widen([0.0, 0.0], &bounds.velocity),
                w: widen([0.0, 0.0], &bounds.yaw_rate),
                commanded: Interval::ZERO,
            },
            next: odometry.partition_point(|o| o.t <= 0.0),
            slots: vec![Slot::VACANT; cfg.window],
            oldest: 0,
            window: Window::new(cfg.window, cfg.q),
            q: cfg.q,
            seconds: 0.0,
            stats: CorrectionStats::default(),
        };
        let now = rob.delayed_now();
        let distance = rob.distance.as_ref().map(|(d, _)| d);
        for (a, s) in rob.anchors.iter_mut().zip(start) {
            a[0] = Anchor::at(*s, now, distance);
        }
        rob.merge();
        rob
    }

    /// The delayed commands' integral now (zero without the drift bound: unused).
    fn delayed_now(&self) -> Interval {
        match &self.drift {
            Some(d) => self
                .turn
                .at(Interval::point(self.t) - Interval::point(d.delay)),
            None => Interval::ZERO,
        }
    }

    /// Updates the hull and, if the sectors' headings fit in [`MERGE_BELOW`], merges them.
    fn merge(&mut self) {
        // Headings are equal modulo 2π (the model reads them through cos and sin only): shift
        // every sector by whole turns next to the first one, outward-rounded.
        let turn = Interval::PI * Interval::point(2.0);
        let reference = self.sectors[0][2].mid();
        let mut hull = self.sectors[0];
        for (s, a) in self.sectors[1..].iter_mut().zip(&mut self.anchors[1..]) {
            let k = ((s[2].mid() - reference) / turn.mid()).round();
            if k != 0.0 {
                s[2] -= Interval::point(k) * turn;
                for a in a {
                    a.theta -= Interval::point(k) * turn;
                }
            }
            for d in 0..POSE {
                hull[d] = hull[d] | s[d];
            }
        }
        self.pose = hull;
        if self.sectors.len() > 1 && hull[2].wid() <= MERGE_BELOW {
            self.sectors.truncate(1);
            self.sectors[0] = hull;
            self.anchors.truncate(1);
            let distance = self.distance.as_ref().map(|(d, _)| d);
            self.anchors[0] = Anchor::only(hull, self.delayed_now(), distance);
            self.anchor_next = 1 % ANCHORS;
        }
        if self.sectors.len() == 1 && self.converged.is_none() {
            self.converged = Some((self.t, hull));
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
                let step = m.v * dt;
                // The delayed commanded speed over the step, for the distance bound.
                let speed = self
                    .distance
                    .as_ref()
                    .map(|(d, _)| d.delayed_speed(self.odometry, self.t, end));
                let bound = self.distance.as_ref().map(|(d, _)| d);
                self.t = end;
                let delayed_now = self.delayed_now();
                for (s, a) in self.sectors.iter_mut().zip(&mut self.anchors) {
                    let [x, y, th] = s;
                    let mut next = *th + m.w * dt;
                    let during = *th | next;
                    let u = [during.cos(), during.sin()];
                    *x += step * u[0];
                    *y += step * u[1];
                    let reference = speed.map(|v| reference_step(v * dt, u));
                    for a in a.iter_mut().filter(|a| a.theta != Interval::ENTIRE) {
                        if let Some(d) = &self.drift {
                            a.since.step(m.commanded, dt);
                            // Now = then + the change since, which the drift narrows.
                            let change = d.narrow(next - a.theta, &a.since, delayed_now);
                            next = next & (a.theta + change);
                        }
                        if let Some(r) = reference {
                            // Here = there + the displacement since, which the bound narrows.
                            a.travelled.step(r, dt);
                            [*x, *y] = a.residuals.narrow([*x, *y], a.position, &a.travelled);
                        }
                    }
                    *th = keep_one_turn(next);
                    if *th != next {
                        // Cut to one turn: the anchors' unwrapped headings no longer match.
                        *a = Anchor::only(*s, delayed_now, bound);
                    }
                }
                let drift = self.drift.as_ref().map(|d| (d, delayed_now));
                let distance = self.distance.as_ref().map(|(_, r)| r).zip(speed);
                for s in &mut self.slots {
                    s.transport(&m, dt, drift, distance);
                }
                self.update_hull();
            }
            if self.odometry.get(self.next).is_some_and(|o| o.t <= self.t) {
                self.next += 1;
            }
        }
    }

    /// Adds `slot` to the window (replacing the oldest) and contracts the pose.
    fn correct(&mut self, mut slot: Slot) {
        slot.since = Since::start(self.delayed_now());
        self.slots[self.oldest] = slot;
        self.oldest = (self.oldest + 1) % self.slots.len();
        let mut any = false;
        for (s, kept) in self.sectors.iter_mut().zip(&mut self.kept) {
            *kept = self.window.contract(s, &self.slots);
            any |= *kept;
        }
        // With q fixed, a window that no pose satisfies but for q skips its correction.
        self.stats.record(&Correction {
            parts: self.slots.len(),
            q: self.q,
            failed: !any,
        });
        if !any {
            // No sector has a pose consistent with the assumptions: skip the correction.
            return;
        }
        // The contracted heading starts a new drift bound, replacing the oldest.
        let now = self.delayed_now();
        let distance = self.distance.as_ref().map(|(d, _)| d);
        for (s, a) in self.sectors.iter().zip(&mut self.anchors) {
            a[self.anchor_next] = Anchor::at(*s, now, distance);
        }
        self.anchor_next = (self.anchor_next + 1) % ANCHORS;
        let mut i = 0;
        self.sectors.retain(|_| {
            i += 1;
            self.kept[i - 1]
        });
        let mut i = 0;
        self.anchors.retain(|_| {
            i += 1;
            self.kept[i - 1]
        });
        self.merge();
    }

    /// The hull of the sectors into `pose` (headings as they are: no merge).
    fn update_hull(&mut self) {
        let mut hull = self.sectors[0];
        for s in &self.sectors[1..] {
            for d in 0..POSE {
                hull[d] = hull[d] | s[d];
            }
        }
        self.pose = hull;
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

/// The initial domain: the landmarks' bounding box widened by `margin`, and the heading
/// `[−π, π]` cut into `sectors` sectors (at least one).
pub fn arena_sectors(sensors: &Sensors, margin: f64, sectors: usize) -> Vec<[Interval; POSE]> {
    let extent = |d: usize| {
        let lo = sensors
            .landmarks
            .iter()
            .map(|l| l.position[d])
            .fold(f64::INFINITY, f64::min);
        let hi = sensors
            .landmarks
            .iter()
            .map(|l| l.position[d])
            .fold(f64::NEG_INFINITY, f64::max);
        Interval::new(lo, hi) + Interval::new(-margin, margin)
    };
    let (x, y) = (extent(0), extent(1));
    let heading = Interval::new(-Interval::PI.sup(), Interval::PI.sup());
    let n = sectors.max(1);
    (0..n).map(|i| [x, y, piece(heading, n, i)]).collect()
}

/// Runs the tracker over `sensors` with `bounds`, every robot starting anywhere in the arena
/// with its heading unknown ([`arena_sectors`]), recording every robot's box at the instants
/// `eval` (increasing); `progress(t, end)` is called as it goes.
pub fn track(
    sensors: &Sensors,
    bounds: &Bounds,
    cfg: &TrackerConfig,
    eval: &[f64],
    progress: &mut dyn FnMut(f64, f64),
) -> TrackerOutput {
    let lm = &sensors.landmarks;
    let start = arena_sectors(sensors, cfg.arena_margin, cfg.sectors);
    let mut robots: Vec<Robot> = sensors
        .robots
        .iter()
        .map(|s| Robot::new(&s.odometry, bounds, cfg, &start))
        .collect();
    let start_hull = robots.first().map_or(start[0], |r| r.pose);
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

    let events = sensors.measurement_events();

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
        converged: robots.iter().map(|r| r.converged).collect(),
        start: start_hull,
    }
}

/// The surveyed landmarks as boxes (± [`SURVEY_SIGMAS`] standard deviations).
fn landmark_boxes(sensors: &Sensors) -> Vec<[Interval; 2]> {
    sensors
        .landmarks
        .iter()
        .map(|l| {
            let at = |d: usize| {
                Interval::point(l.position[d])
                    + Interval::point(SURVEY_SIGMAS) * Interval::new(-l.std[d], l.std[d])
            };
            [at(0), at(1)]
        })
        .collect()
}

/// Where a robot-to-robot step is for one of its two robots.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Await {
    /// Ready for the next step.
    No,
    /// The observer: for the observed robot to have taken the pushed box.
    Ack,
    /// The observed: for the observer's pushed box.
    Pushed,
}

/// One robot of the recording on its own, as a node of a fleet runs it: the same steps,
/// propagations and corrections as [`track`] (so the same boxes, bit for bit), with the other
/// robots' boxes taken from messages. A robot-to-robot measurement `k` (robot `r` sees `j`)
/// costs two messages: `j` sends its box propagated to that instant (round `2k + 1`), `r`
/// corrects with it and sends where its own box and the measurement put `j` (round
/// `2k + 2`), `j` corrects with that and answers (round `2k + 2`), which lets `r` go on. A
/// robot's latest message is thus always the one another still needs (see
/// [`setloc_track::Inbox`]).
pub struct RobotRun<'a> {
    robot: Robot<'a>,
    me: usize,
    sensors: &'a Sensors,
    bounds: &'a Bounds,
    targets: Vec<[Interval; 2]>,
    /// The global events this robot takes part in: (index, t, observer, measurement).
    steps: Vec<(usize, f64, usize, usize)>,
    pos: usize,
    waiting: Await,
    eval: &'a [f64],
    next_eval: usize,
    snapshots: Vec<Snapshot>,
    latest: StateMsg,
}

impl<'a> RobotRun<'a> {
    /// Robot `me` of `sensors`, evaluated at the instants `eval` (increasing).
    pub fn new(
        sensors: &'a Sensors,
        bounds: &'a Bounds,
        cfg: &TrackerConfig,
        eval: &'a [f64],
        me: usize,
    ) -> Self {
        let start = arena_sectors(sensors, cfg.arena_margin, cfg.sectors);
        let robot = Robot::new(&sensors.robots[me].odometry, bounds, cfg, &start);
        let end = eval.last().copied().unwrap_or(0.0);
        let steps = sensors
            .measurement_events()
            .into_iter()
            .take_while(|e| e.0 <= end)
            .enumerate()
            .filter(
                |&(_, (_, r, i))| match sensors.robots[r].measurements[i].target {
                    Target::Landmark(_) => r == me,
                    Target::Robot(j) => cfg.cooperation && (r == me || j == me),
                },
            )
            .map(|(k, (t, r, i))| (k, t, r, i))
            .collect();
        let latest = StateMsg {
            drone: me,
            round: 0,
            t: 0.0,
            state: [robot.pose[0], robot.pose[1], Interval::ZERO],
        };
        RobotRun {
            robot,
            me,
            sensors,
            bounds,
            targets: landmark_boxes(sensors),
            steps,
            pos: 0,
            waiting: Await::No,
            eval,
            next_eval: 0,
            snapshots: Vec::with_capacity(eval.len()),
            latest,
        }
    }

    /// The robots this one exchanges boxes with (ascending).
    pub fn neighbours(&self) -> Vec<usize> {
        let mut n: Vec<usize> = self
            .steps
            .iter()
            .filter_map(
                |&(_, _, r, i)| match self.sensors.robots[r].measurements[i].target {
                    Target::Robot(j) => Some(if r == self.me { j } else { r }),
                    Target::Landmark(_) => None,
                },
            )
            .collect();
        n.sort_unstable();
        n.dedup();
        n
    }

    /// The box at every evaluation instant so far.
    pub fn snapshots(&self) -> &[Snapshot] {
        &self.snapshots
    }

    /// The corrections' statistics.
    pub fn stats(&self) -> CorrectionStats {
        self.robot.stats
    }

    /// When the heading sectors merged into one box, and that box.
    pub fn converged(&self) -> Option<(f64, [Interval; POSE])> {
        self.robot.converged
    }

    /// The latest message published (round 0 before the first).
    pub fn latest(&self) -> StateMsg {
        self.latest
    }

    fn snapshot_until(&mut self, t: f64) {
        while self.next_eval < self.eval.len() && self.eval[self.next_eval] <= t {
            let te = self.eval[self.next_eval];
            self.robot.propagate(te);
            self.snapshots.push(Snapshot {
                t: te,
                pose: self.robot.pose,
            });
            self.next_eval += 1;
        }
    }

    fn publish(&mut self, round: u32, b: [Interval; 2], out: &mut Vec<StateMsg>) {
        self.latest = StateMsg {
            drone: self.me,
            round,
            t: self.robot.t,
            state: [b[0], b[1], Interval::ZERO],
        };
        out.push(self.latest);
    }

    /// Goes as far as `inbox` allows, appending the messages to publish to `out`.
    pub fn poll(&mut self, inbox: &dyn Inbox, out: &mut Vec<StateMsg>) -> Wait {
        while let Some(&(k, t, r, i)) = self.steps.get(self.pos) {
            let m = self.sensors.robots[r].measurements[i];
            let (seen_round, pushed_round) = (2 * k as u32 + 1, 2 * k as u32 + 2);
            match (m.target, self.waiting) {
                (Target::Landmark(l), _) => {
                    self.snapshot_until(t);
                    self.robot.propagate(t);
                    let range =
                        true_value(m.range, &self.bounds.landmark_range) & Interval::POSITIVE;
                    let bearing = true_value(m.bearing, &self.bounds.landmark_bearing);
                    self.robot
                        .correct(Slot::new(range, bearing, self.targets[l]));
                }
                (Target::Robot(j), Await::No) if r == self.me => {
                    self.snapshot_until(t);
                    let Some((_, b)) = inbox.state(j, seen_round) else {
                        return Wait::State {
                            drone: j,
                            round: seen_round,
                        };
                    };
                    let rob = &mut self.robot;
                    rob.propagate(t);
                    let range = true_value(m.range, &self.bounds.robot_range) & Interval::POSITIVE;
                    let bearing = true_value(m.bearing, &self.bounds.robot_bearing);
                    rob.correct(Slot::new(range, bearing, [b[0], b[1]]));
                    let dir = rob.pose[2] + bearing;
                    let pushed = [
                        rob.pose[0] + range * dir.cos(),
                        rob.pose[1] + range * dir.sin(),
                    ];
                    self.publish(pushed_round, pushed, out);
                    self.waiting = Await::Ack;
                    continue;
                }
                (Target::Robot(j), Await::Ack) => {
                    if !inbox.passed(j, pushed_round) {
                        return Wait::Passed {
                            drone: j,
                            round: pushed_round,
                        };
                    }
                }
                (Target::Robot(_), Await::No) => {
                    // Seen by `r`: the box propagated to this instant, then the pushed one.
                    self.snapshot_until(t);
                    self.robot.propagate(t);
                    let seen = [self.robot.pose[0], self.robot.pose[1]];
                    self.publish(seen_round, seen, out);
                    self.waiting = Await::Pushed;
                    continue;
                }
                (Target::Robot(_), Await::Pushed) => {
                    let Some((_, b)) = inbox.state(r, pushed_round) else {
                        return Wait::State {
                            drone: r,
                            round: pushed_round,
                        };
                    };
                    self.robot
                        .correct(Slot::new(Interval::ZERO, Interval::ZERO, [b[0], b[1]]));
                    let now = [self.robot.pose[0], self.robot.pose[1]];
                    self.publish(pushed_round, now, out);
                }
            }
            self.waiting = Await::No;
            self.pos += 1;
        }
        self.snapshot_until(f64::INFINITY);
        Wait::Finished
    }
}
