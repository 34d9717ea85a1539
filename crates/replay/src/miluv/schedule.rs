//! A run's measurements as one schedule of tracker steps, in one global order: what the
//! replay applies in turn to all drones, and what a node of a fleet applies to its own drone
//! (the same steps, so the same boxes).
//!
//! A range between a tag and an anchor is a step of the tag's drone; a range between two
//! drones' tags is a step of both (the initiating drone corrects first with the other's box,
//! then the responder with the initiator's new box; ignored without cooperation); a height is
//! a step of its drone. Ranges naming an unknown tag, and ranges between two tags of one
//! drone, are no step.

use super::bounds::{Bounds, anchor_position, tag_owner};
use super::load::Run;
use super::{EVAL_HZ, MAX_AGE, V_HORIZONTAL, V_VERTICAL, WINDOW, prior_box};
use setloc_interval::Interval;
use setloc_track::{SpeedBound, TrackerOptions, lever_reach};

/// What one step measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepKind {
    /// Drone `i`'s height: the body's height interval `z`; `value` the measured height above
    /// the floor (for a filter).
    Height {
        /// The drone.
        i: usize,
        /// The body's height interval.
        z: Interval,
        /// Range to the floor minus the floor bias (m).
        value: f64,
    },
    /// A range from drone `i`'s tag at lever arm `lever` to the anchor at `a`.
    Anchor {
        /// The drone.
        i: usize,
        /// The anchor's position.
        a: [f64; 3],
        /// The distance interval of the body point (errors and lever arm).
        rho: Interval,
        /// The measured range (m).
        range: f64,
        /// The tag's lever arm.
        lever: [f64; 3],
    },
    /// A range from drone `i`'s tag (lever `li`) to drone `j`'s (lever `lj`).
    Inter {
        /// The initiating drone (corrected first).
        i: usize,
        /// The responding drone.
        j: usize,
        /// The distance interval between the body points.
        rho: Interval,
        /// The measured range (m).
        range: f64,
        /// The initiating tag's lever arm.
        li: [f64; 3],
        /// The responding tag's lever arm.
        lj: [f64; 3],
    },
}

impl StepKind {
    /// Whether drone `d` takes part.
    pub fn involves(&self, d: usize) -> bool {
        match *self {
            StepKind::Height { i, .. } | StepKind::Anchor { i, .. } => i == d,
            StepKind::Inter { i, j, .. } => i == d || j == d,
        }
    }
}

/// One step at its time (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// Time of the measurement (s).
    pub t: f64,
    /// What it measures.
    pub kind: StepKind,
}

/// Every step of a run, and the tracker's settings.
#[derive(Clone, Debug)]
pub struct Schedule {
    /// The tracker's assumptions (speed bound, window, flight volume).
    pub params: TrackerOptions,
    /// The steps, in time order (ties in the order of the run's ranges, then heights per
    /// drone).
    pub steps: Vec<Step>,
    /// First and last measurement time of the run (steps or not).
    pub t0: f64,
    /// See `t0`.
    pub t_end: f64,
    /// The first evaluation instant (after the calibration segment).
    pub eval_start: f64,
}

impl Schedule {
    /// The schedule of `run` with `bounds`; inter-drone ranges only with `cooperation`.
    pub fn of(run: &Run, bounds: &Bounds, cooperation: bool) -> Schedule {
        let params = TrackerOptions {
            speed: SpeedBound {
                horizontal: V_HORIZONTAL,
                vertical: V_VERTICAL,
            },
            window: WINDOW,
            max_age: MAX_AGE,
            prior: prior_box(run),
        };
        #[derive(Clone, Copy)]
        enum Event {
            Range(usize),
            Height(usize, usize),
        }
        let mut events: Vec<(f64, Event)> = run
            .ranges
            .iter()
            .enumerate()
            .map(|(k, r)| (r.t, Event::Range(k)))
            .collect();
        for (i, d) in run.drones.iter().enumerate() {
            events.extend(
                d.heights
                    .iter()
                    .enumerate()
                    .map(|(k, h)| (h.t, Event::Height(i, k))),
            );
        }
        events.sort_by(|a, b| a.0.total_cmp(&b.0));
        let t0 = events.first().map_or(0.0, |e| e.0);
        let t_end = events.last().map_or(0.0, |e| e.0);
        let steps = events
            .iter()
            .filter_map(|&(t, ev)| {
                let kind = match ev {
                    Event::Height(i, k) => {
                        let d = &run.drones[i];
                        let h = d.heights[k];
                        StepKind::Height {
                            i,
                            z: Interval::point(h.range)
                                - Interval::point(d.height_bias)
                                - Interval::new(bounds.height.lo, bounds.height.hi),
                            value: h.range - d.height_bias,
                        }
                    }
                    Event::Range(k) => {
                        let r = run.ranges[k];
                        let (i, li) = tag_owner(run, r.from)?;
                        if let Some(a) = anchor_position(run, r.to) {
                            StepKind::Anchor {
                                i,
                                a,
                                rho: bounds.anchor.distance(r.range, lever_reach(li)),
                                range: r.range,
                                lever: li,
                            }
                        } else {
                            let (j, lj) = tag_owner(run, r.to)?;
                            if !cooperation || i == j {
                                return None;
                            }
                            StepKind::Inter {
                                i,
                                j,
                                rho: bounds
                                    .inter
                                    .distance(r.range, lever_reach(li) + lever_reach(lj)),
                                range: r.range,
                                li,
                                lj,
                            }
                        }
                    }
                };
                Some(Step { t, kind })
            })
            .collect();
        Schedule {
            params,
            steps,
            t0,
            t_end,
            eval_start: (bounds.calibration_end * EVAL_HZ).ceil() / EVAL_HZ,
        }
    }

    /// The evaluation instant after `t_eval` (every 1 / [`EVAL_HZ`] s, on the rate's grid).
    pub fn next_eval(t_eval: f64) -> f64 {
        ((t_eval * EVAL_HZ).round() + 1.0) / EVAL_HZ
    }
}
