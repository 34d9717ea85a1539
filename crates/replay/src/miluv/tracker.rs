//! Guaranteed set-membership tracking of one drone's position box `(x, y, z)` over time.
//!
//! Measurements arrive one at a time. Each one is kept, as a constraint on the position *at its
//! own time*, in a short window; at every correction the constraints of the window are carried to
//! the present by the speed bound (a position at `t_k` lies within `v · (t − t_k)` of the position
//! at `t`, per axis), and the box is the **q-relaxed intersection** (`CtcQInter`) of
//! * the previous box grown by the speed bound over the time since,
//! * the latest height, and
//! * the window's ranges (to anchors, and to neighbours' boxes with cooperation),
//!
//! within the prior box (the flight volume), which always holds. The box holds the truth as long
//! as at most `q` of these parts are wrong (outside their bounds, or, for the previous box, if an
//! earlier correction had more than `q`): that is the assumption, reported per correction.
//!
//! Unknown yaw (and attitude) is handled by the triangle inequality: a tag at lever arm `l` from
//! the body point `p` satisfies `| |tag − a| − |p − a| | ≤ |l|` for any point `a`, so a range
//! bounds `|p − a|` within `range − error ± |l|` whatever the attitude (`± (|lᵢ| + |lⱼ|)` between
//! two drones' tags).

use setloc_ctc::{Contractor, CtcDist, CtcQInter, MaxOutliers as Q, Term};
use setloc_interval::{Interval, IntervalBox};
use setloc_model::csp::MaxOutliers;

/// The tracker's fixed assumptions.
#[derive(Clone, Copy, Debug)]
pub struct TrackerParams {
    /// Bound on each horizontal velocity component (m/s).
    pub v_horizontal: f64,
    /// Bound on the vertical velocity (m/s).
    pub v_vertical: f64,
    /// The most ranges kept in the window.
    pub window: usize,
    /// Ranges older than this are dropped from the window (s): carried that far, they bound
    /// nothing the previous box does not.
    pub max_age: f64,
    /// The flight volume `(x, y, z)`, assumed to hold at all times.
    pub prior: [Interval; 3],
}

/// One measurement as a constraint on the position at its time `t`.
#[derive(Clone, Copy, Debug)]
pub enum Constraint {
    /// `|p(t) − c| ∈ rho` for some point `c` of the box `centre` (an anchor, or a neighbour's
    /// box).
    Range {
        /// Time of the measurement (s).
        t: f64,
        /// Where the other end is.
        centre: [Interval; 3],
        /// The distance interval, with the error bounds and the lever arms.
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

/// The interval `[−v·|dt|, v·|dt|]`, rounded outward. The speed bound holds backwards as
/// forwards (`|p(s) − p(t)| ≤ v · |s − t|` per axis), which the smoother uses.
fn reach(v: f64, t_from: f64, t_to: f64) -> Interval {
    let dt = (Interval::point(t_to) - Interval::point(t_from)).abs();
    let r = (Interval::point(v) * dt).sup();
    Interval::new(-r, r)
}

/// The box grown by the speed bound from `t_from` to `t_to` (either way in time).
pub(crate) fn grow(b: &[Interval; 3], p: &TrackerParams, t_from: f64, t_to: f64) -> [Interval; 3] {
    let h = reach(p.v_horizontal, t_from, t_to);
    let v = reach(p.v_vertical, t_from, t_to);
    [b[0] + h, b[1] + h, b[2] + v]
}

/// What one correction found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CorrectionStats {
    /// The number of parts of the relaxed intersection.
    pub parts: usize,
    /// The `q` used.
    pub q: usize,
    /// Whether the requested `q` gave an empty box, so that `q` had to be raised (the
    /// assumption failed at this correction).
    pub raised: bool,
}

/// The tracker of one drone.
#[derive(Clone, Debug)]
pub struct Tracker {
    params: TrackerParams,
    /// The box and its time.
    state: [Interval; 3],
    t: f64,
    /// The window's ranges, oldest first.
    ranges: std::collections::VecDeque<Constraint>,
    height: Option<Constraint>,
}

impl Tracker {
    /// A tracker whose box at time `t0` is the prior box.
    pub fn new(params: TrackerParams, t0: f64) -> Self {
        Tracker {
            params,
            state: params.prior,
            t: t0,
            ranges: std::collections::VecDeque::with_capacity(params.window + 1),
            height: None,
        }
    }

    /// The box at `t ≥` the last correction: grown by the speed bound, within the prior.
    pub fn predict(&self, t: f64) -> [Interval; 3] {
        let g = grow(&self.state, &self.params, self.t, t.max(self.t));
        [
            g[0] & self.params.prior[0],
            g[1] & self.params.prior[1],
            g[2] & self.params.prior[2],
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

    /// Adds a measurement at its time `c.t ≥` the last correction and corrects the box with the
    /// window, tolerating `q` wrong parts (`Auto`: the smallest `q` giving a non-empty box).
    pub fn correct(&mut self, c: Constraint, q: MaxOutliers) -> CorrectionStats {
        let now = match c {
            Constraint::Range { t, .. } | Constraint::Height { t, .. } => t.max(self.t),
        };
        match c {
            Constraint::Range { .. } => {
                self.ranges.push_back(c);
                if self.ranges.len() > self.params.window {
                    self.ranges.pop_front();
                }
            }
            Constraint::Height { .. } => self.height = Some(c),
        }
        while let Some(Constraint::Range { t, .. }) = self.ranges.front() {
            if now - t > self.params.max_age {
                self.ranges.pop_front();
            } else {
                break;
            }
        }
        let p = self.params;
        // Built per correction (a few per measurement, not per contraction): CtcDist and the
        // boxes are small; the parts change with every measurement's age.
        let mut parts: Vec<Box<dyn Contractor + Send>> = Vec::with_capacity(self.ranges.len() + 2);
        parts.push(Box::new(Within(grow(&self.state, &p, self.t, now))));
        if let Some(Constraint::Height { t, z }) = self.height {
            let v = reach(p.v_vertical, t, now);
            parts.push(Box::new(Within([
                Interval::ENTIRE,
                Interval::ENTIRE,
                z + v,
            ])));
        }
        for r in &self.ranges {
            if let Constraint::Range { t, centre, rho } = *r {
                let g = grow(&centre, &p, t, now);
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
        let mut ctc = CtcQInter::new(parts, Q(q_now.min(m)));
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
            ctc.set_q(Q(q_now));
        }
        let raised = matches!(q, MaxOutliers::Fixed(_)) && q_now > requested;
        if b.is_empty() {
            // Unreachable with q = m (the prior alone); kept bounded all the same.
            b.clone_from(&prior);
        }
        self.state = [b[0], b[1], b[2]];
        self.t = now;
        CorrectionStats {
            parts: m,
            q: q_now,
            raised,
        }
    }
}
