//! The ground truth at any instant: linear interpolation between Vicon samples, the heading
//! interpolated along the shorter arc.

use super::load::{Pose, Truth};
use std::f64::consts::PI;

/// `a` wrapped into (−π, π].
pub fn wrap(a: f64) -> f64 {
    let w = a - 2.0 * PI * ((a + PI) / (2.0 * PI)).floor();
    if w <= -PI { w + 2.0 * PI } else { w }
}

impl Truth {
    /// Robot `robot`'s pose at `t`, or `None` outside its samples' span.
    pub fn at(&self, robot: usize, t: f64) -> Option<Pose> {
        let poses = &self.robots[robot];
        let i = poses.partition_point(|p| p.t <= t);
        if i == 0 || (i == poses.len() && poses[i - 1].t < t) {
            return None;
        }
        if i == poses.len() {
            return Some(poses[i - 1]);
        }
        let (a, b) = (poses[i - 1], poses[i]);
        let s = if b.t > a.t {
            (t - a.t) / (b.t - a.t)
        } else {
            0.0
        };
        Some(Pose {
            t,
            x: a.x + s * (b.x - a.x),
            y: a.y + s * (b.y - a.y),
            theta: wrap(a.theta + s * wrap(b.theta - a.theta)),
        })
    }

    /// The samples strictly before `end`.
    pub fn before(&self, end: f64) -> Truth {
        Truth {
            robots: self
                .robots
                .iter()
                .map(|p| p.iter().copied().take_while(|p| p.t < end).collect())
                .collect(),
        }
    }

    /// The last instant at which every robot's truth is known.
    pub fn end(&self) -> f64 {
        self.robots
            .iter()
            .map(|p| p.last().map_or(f64::NEG_INFINITY, |p| p.t))
            .fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heading_is_interpolated_across_the_wrap() {
        let truth = Truth {
            robots: vec![vec![
                Pose {
                    t: 0.0,
                    x: 0.0,
                    y: 0.0,
                    theta: PI - 0.1,
                },
                Pose {
                    t: 1.0,
                    x: 1.0,
                    y: 2.0,
                    theta: -PI + 0.1,
                },
            ]],
        };
        let p = truth.at(0, 0.5).unwrap();
        assert!((p.x - 0.5).abs() < 1e-12 && (p.y - 1.0).abs() < 1e-12);
        assert!(wrap(p.theta - PI).abs() < 1e-9, "{}", p.theta);
        assert!(truth.at(0, -0.1).is_none() && truth.at(0, 1.1).is_none());
    }
}
