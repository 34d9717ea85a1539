//! The motion model of a box between two instants.

use setloc_interval::Interval;

/// A bound on each velocity component: `|vx|, |vy| ≤ horizontal`, `|vz| ≤ vertical` (m/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedBound {
    /// Bound on each horizontal velocity component (m/s).
    pub horizontal: f64,
    /// Bound on the vertical velocity (m/s).
    pub vertical: f64,
}

impl SpeedBound {
    /// The interval `[−v·|dt|, v·|dt|]` a coordinate moves by in `|t_to − t_from|` at speed
    /// at most `v`, rounded outward. It holds backwards as forwards.
    pub fn reach(v: f64, t_from: f64, t_to: f64) -> Interval {
        let dt = (Interval::point(t_to) - Interval::point(t_from)).abs();
        let r = (Interval::point(v) * dt).sup();
        Interval::new(-r, r)
    }

    /// The box `b` of the position at `t_from`, carried to `t_to` (either way in time): every
    /// position the body can have at `t_to` if it was in `b` at `t_from`. A neighbour's box
    /// of age `|t_to − t_from|` is used grown so.
    pub fn grow(&self, b: &[Interval; 3], t_from: f64, t_to: f64) -> [Interval; 3] {
        let h = Self::reach(self.horizontal, t_from, t_to);
        let v = Self::reach(self.vertical, t_from, t_to);
        [b[0] + h, b[1] + h, b[2] + v]
    }
}
