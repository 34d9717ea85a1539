//! The box of one body over time, corrected measurement by measurement.
//!
//! Each measurement is kept, as a constraint on the position *at its own time*, in a short
//! window; at every correction the constraints of the window are carried to the present by the
//! speed bound (a position at `t_k` lies within `v · |t − t_k|` of the position at `t`, per
//! axis), and the box is the **q-relaxed intersection** (`CtcQInter`) of
//! * the previous box grown by the speed bound over the time since,
//! * the latest height, and
//! * the window's ranges (to fixed points, and to neighbours' boxes),
//!
//! within the prior box (the flight volume), which always holds. The box holds the truth as
//! long as at most `q` of these parts are wrong (outside their bounds, or, for the previous
//! box, if an earlier correction had more than `q`): that is the assumption, reported per
//! correction ([`Correction`]).

use crate::motion::SpeedBound;
use crate::stats::Correction;
use setloc_ctc::{Contractor, CtcDist, CtcQInter, Term};
use setloc_interval::{Interval, IntervalBox};
use setloc_model::csp::MaxOutliers;
use std::collections::VecDeque;

/// A tracker's fixed assumptions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackerOptions {
    /// The motion bound between measurements.
    pub speed: SpeedBound,
    /// The most ranges kept in the window.
    pub window: usize,
    /// Ranges older than this are dropped from the window (s): carried that far, they bound
    /// nothing the previous box does not.
    pub max_age: f64,
    /// The volume `(x, y, z)` the body stays in, assumed to hold at all times.
    pub prior: [Interval; 3],
}

/// One measurement as a constraint on the position at its time `t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Measurement {
    /// `|p(t) − c| ∈ rho` for some point `c` of the box `centre` (a fixed point such as an
    /// anchor, or a neighbour's box at `t`, grown by [`SpeedBound::grow`] over its age).
    Range {
        /// Time of the measurement (s).
        t: f64,
        /// Where the other end is at `t`.
        centre: [Interval; 3],
        /// The distance interval, with the error bounds and the lever arms
        /// ([`crate::ErrorBound::distance`]).
        rho: Interval,
    },
    /// `z(t) ∈ z`.
    Height {
        /// Time of the measurement (s).
        t: f64,
        /// The body's height interval.
        z: Interval,
    },
}

impl Measurement {
    /// Its time (s).
    pub fn time(&self) -> f64 {
        match *self {
            Measurement::Range { t, .. } | Measurement::Height { t, .. } => t,
        }
    }
}

/// `x ∩ b` for a constant box `b` (the grown previous box, a height).
struct Within([Interval; 3]);

impl Contractor for Within {
    fn contract(&mut self, x: &mut IntervalBox) {
        for (d, b) in self.0.iter().enumerate() {
            x[d] = x[d] & *b;
        }
        if x.is_empty() {
            x.set_empty();
        }
    }
}

/// The tracker of one body.
#[derive(Clone, Debug)]
pub struct Tracker {
    opts: TrackerOptions,
    /// The box and its time.
    state: [Interval; 3],
    t: f64,
    /// The window's ranges, oldest first.
    ranges: VecDeque<Measurement>,
    height: Option<Measurement>,
}

impl Tracker {
    /// A tracker whose box at time `t0` is the prior box.
    pub fn new(opts: TrackerOptions, t0: f64) -> Self {
        Tracker {
            opts,
            state: opts.prior,
            t: t0,
            ranges: VecDeque::with_capacity(opts.window + 1),
            height: None,
        }
    }

    /// Its assumptions.
    pub fn options(&self) -> &TrackerOptions {
        &self.opts
    }

    /// The box at `t ≥` the last correction: grown by the speed bound, within the prior.
    pub fn predict(&self, t: f64) -> [Interval; 3] {
        Self::predict_from(&self.opts, &self.state, self.t, t)
    }

    /// The box at `t` of a body whose box was `state` at `t_state` (another tracker's, as a
    /// neighbour sent it): grown by the speed bound from `t_state` to `t` (not before
    /// `t_state`), within the prior. The same as that tracker's [`Tracker::predict`].
    pub fn predict_from(
        opts: &TrackerOptions,
        state: &[Interval; 3],
        t_state: f64,
        t: f64,
    ) -> [Interval; 3] {
        let g = opts.speed.grow(state, t_state, t.max(t_state));
        [
            g[0] & opts.prior[0],
            g[1] & opts.prior[1],
            g[2] & opts.prior[2],
        ]
    }

    /// The box of the last correction.
    pub fn state(&self) -> [Interval; 3] {
        self.state
    }

    /// Time of the last correction.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Adds a measurement at its time (a time before the last correction is taken as that
    /// correction's) and corrects the box with the window, tolerating `q` wrong parts
    /// (`Auto`: the smallest `q` giving a non-empty box; the assumption is then never said
    /// to fail).
    pub fn correct(&mut self, c: Measurement, q: MaxOutliers) -> Correction {
        let now = c.time().max(self.t);
        match c {
            Measurement::Range { .. } => {
                self.ranges.push_back(c);
                if self.ranges.len() > self.opts.window {
                    self.ranges.pop_front();
                }
            }
            Measurement::Height { .. } => self.height = Some(c),
        }
        while let Some(Measurement::Range { t, .. }) = self.ranges.front() {
            if now - t > self.opts.max_age {
                self.ranges.pop_front();
            } else {
                break;
            }
        }
        let p = self.opts;
        // Built per correction (a few per measurement, not per contraction): CtcDist and the
        // boxes are small; the parts change with every measurement's age.
        let mut parts: Vec<Box<dyn Contractor + Send>> = Vec::with_capacity(self.ranges.len() + 2);
        parts.push(Box::new(Within(p.speed.grow(&self.state, self.t, now))));
        if let Some(Measurement::Height { t, z }) = self.height {
            let v = SpeedBound::reach(p.speed.vertical, t, now);
            parts.push(Box::new(Within([
                Interval::ENTIRE,
                Interval::ENTIRE,
                z + v,
            ])));
        }
        for r in &self.ranges {
            if let Measurement::Range { t, centre, rho } = *r {
                let g = p.speed.grow(&centre, t, now);
                parts.push(Box::new(CtcDist::new(
                    [Term::Dim(0), Term::Dim(1), Term::Dim(2)],
                    g.map(Term::Const),
                    Term::Const(rho),
                )));
            }
        }
        let m = parts.len();
        // Auto starts at 0; both raise q until the set is non-empty (q = m keeps the prior).
        let requested = match q {
            MaxOutliers::Fixed(q) => q,
            MaxOutliers::Auto => 0,
        };
        let mut q_now = requested;
        let mut ctc = CtcQInter::new(parts, q_now.min(m));
        let prior = IntervalBox::new(&p.prior);
        let mut b = prior.clone();
        // Contracted, not paved: paving each range correction at 0.1 m narrowed the boxes of
        // the MILUV run by under 1 % at 140 times the cost (there a fresh ring meets a wide
        // grown box, whose intersection is nearly a box).
        loop {
            b.clone_from(&prior);
            ctc.contract(&mut b);
            if !b.is_empty() || q_now >= m {
                break;
            }
            q_now += 1;
            ctc.set_q(q_now);
        }
        let failed = matches!(q, MaxOutliers::Fixed(_)) && q_now > requested;
        if b.is_empty() {
            // Unreachable with q = m (the prior alone); kept bounded all the same.
            b.clone_from(&prior);
        }
        self.state = [b[0], b[1], b[2]];
        self.t = now;
        Correction {
            parts: m,
            q: q_now,
            failed,
        }
    }
}
