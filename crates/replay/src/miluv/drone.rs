//! One drone of a MILUV run on its own, as a node of a fleet runs it: its steps of the
//! [`Schedule`] in order, the neighbours' boxes taken from messages. No I/O, no clock: the
//! runtime feeds it what arrived ([`Inbox`]) and publishes what it returns.
//!
//! The boxes are those of the replay, bit for bit: a step with a neighbour needs the
//! neighbour's box exactly as the replay has it there — after the neighbour's last step
//! before this one (the initiator), or after the initiator's correction at this step (the
//! responder). Each box is published tagged with its step (round `k + 1`; round 0 is the
//! prior, which nobody sends), and the initiator of a step waits, before going on, until the
//! responder has passed it: so a drone's latest message is always the one a neighbour still
//! needs, and re-publishing the latest recovers any loss. No cycle of waits: a drone only
//! waits for an earlier step of another drone, or, at one step, the responder for the
//! initiator.

use super::schedule::{Schedule, StepKind};
use setloc_interval::Interval;
use setloc_model::csp::MaxOutliers;
use setloc_track::{CorrectionStats, Inbox, Measurement, StateMsg, Tracker, Wait};

/// One drone's progress through the schedule.
#[derive(Debug)]
pub struct DroneRun<'a> {
    schedule: &'a Schedule,
    me: usize,
    q: MaxOutliers,
    tracker: Tracker,
    /// My steps (indices into the schedule) and, per step with a neighbour where I
    /// initiate, the neighbour's last step before it.
    steps: Vec<(usize, Option<usize>)>,
    pos: usize,
    awaiting_ack: bool,
    t_eval: f64,
    points: Vec<(f64, [Interval; 2])>,
    stats: CorrectionStats,
    latest: StateMsg,
}

impl<'a> DroneRun<'a> {
    /// Drone `me` of `schedule`, tolerating `q` wrong parts per correction.
    pub fn new(schedule: &'a Schedule, me: usize, q: MaxOutliers) -> Self {
        let mut last: Vec<Option<usize>> = Vec::new();
        let mut steps = Vec::new();
        for (k, s) in schedule.steps.iter().enumerate() {
            if let StepKind::Inter { i, j, .. } = s.kind
                && i == me
            {
                steps.push((k, last.get(j).copied().flatten()));
            } else if s.kind.involves(me) {
                steps.push((k, None));
            }
            let mut mark = |d: usize| {
                if last.len() <= d {
                    last.resize(d + 1, None);
                }
                last[d] = Some(k);
            };
            match s.kind {
                StepKind::Height { i, .. } | StepKind::Anchor { i, .. } => mark(i),
                StepKind::Inter { i, j, .. } => {
                    mark(i);
                    mark(j);
                }
            }
        }
        DroneRun {
            schedule,
            me,
            q,
            tracker: Tracker::new(schedule.params, schedule.t0),
            steps,
            pos: 0,
            awaiting_ack: false,
            t_eval: schedule.eval_start,
            points: Vec::new(),
            stats: CorrectionStats::default(),
            latest: StateMsg {
                drone: me,
                round: 0,
                t: schedule.t0,
                state: schedule.params.prior,
            },
        }
    }

    /// The neighbours this drone exchanges boxes with (ascending).
    pub fn neighbours(&self) -> Vec<usize> {
        let mut n: Vec<usize> = self
            .steps
            .iter()
            .filter_map(|&(k, _)| match self.schedule.steps[k].kind {
                StepKind::Inter { i, j, .. } => Some(if i == self.me { j } else { i }),
                _ => None,
            })
            .collect();
        n.sort_unstable();
        n.dedup();
        n
    }

    /// Steps done and in all.
    pub fn progress(&self) -> (usize, usize) {
        (self.pos, self.steps.len())
    }

    /// The box at every evaluation instant so far (time, `[x, y]`), as the replay reads it.
    pub fn points(&self) -> &[(f64, [Interval; 2])] {
        &self.points
    }

    /// The corrections' statistics.
    pub fn stats(&self) -> CorrectionStats {
        self.stats
    }

    /// The latest box published (round 0, the prior, before the first step).
    pub fn latest(&self) -> StateMsg {
        self.latest
    }

    fn read_until(&mut self, t: f64) {
        let end = self.schedule.t_end;
        while self.t_eval <= t.min(end) {
            let b = self.tracker.predict(self.t_eval);
            self.points.push((self.t_eval, [b[0], b[1]]));
            self.t_eval = Schedule::next_eval(self.t_eval);
        }
    }

    fn correct(&mut self, m: Measurement, k: usize, out: &mut Vec<StateMsg>) {
        let c = self.tracker.correct(m, self.q);
        self.stats.record(&c);
        self.latest = StateMsg {
            drone: self.me,
            round: k as u32 + 1,
            t: self.tracker.time(),
            state: self.tracker.state(),
        };
        out.push(self.latest);
    }

    /// Goes as far as `inbox` allows, appending the boxes to publish to `out`.
    pub fn poll(&mut self, inbox: &dyn Inbox, out: &mut Vec<StateMsg>) -> Wait {
        let s = self.schedule;
        while let Some(&(k, before)) = self.steps.get(self.pos) {
            let step = s.steps[k];
            let t = step.t;
            if self.awaiting_ack {
                let StepKind::Inter { j, .. } = step.kind else {
                    unreachable!("only an initiated step awaits its responder")
                };
                let round = k as u32 + 1;
                if !inbox.passed(j, round) {
                    return Wait::Passed { drone: j, round };
                }
                self.awaiting_ack = false;
                self.pos += 1;
                continue;
            }
            self.read_until(t);
            match step.kind {
                StepKind::Height { z, .. } => {
                    self.correct(Measurement::Height { t, z }, k, out);
                }
                StepKind::Anchor { a, rho, .. } => {
                    let centre = a.map(Interval::point);
                    self.correct(Measurement::Range { t, centre, rho }, k, out);
                }
                StepKind::Inter { i, j, rho, .. } => {
                    let (other, round) = if i == self.me {
                        (j, before.map_or(0, |p| p as u32 + 1))
                    } else {
                        (i, k as u32 + 1)
                    };
                    let (t_o, b_o) = if round == 0 {
                        (s.t0, s.params.prior)
                    } else {
                        match inbox.state(other, round) {
                            Some(x) => x,
                            None => {
                                return Wait::State {
                                    drone: other,
                                    round,
                                };
                            }
                        }
                    };
                    let centre = Tracker::predict_from(&s.params, &b_o, t_o, t);
                    self.correct(Measurement::Range { t, centre, rho }, k, out);
                    if i == self.me {
                        self.awaiting_ack = true;
                        continue;
                    }
                }
            }
            self.pos += 1;
        }
        self.read_until(f64::INFINITY);
        Wait::Finished
    }
}
