//! How a horizontal box compares with the truth: the figures of merit every evaluation of
//! setloc reports (the epoch evaluation's Table 1 and Table 2, a replay's summary), computed
//! once here.
//!
//! **Width**: the box's widths `w_x`, `w_y` (Table 1's width is `max(w_x, w_y)`, the box width
//! of the paper's SIVIA). **Error**: the horizontal distance from the box's centre to the truth
//! (the paper's point estimate). **Inside**: the truth lies in the box, bounds included.

use setloc_interval::Interval;

/// One horizontal box against the truth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxVsTruth {
    /// Width of the x side (m).
    pub wx: f64,
    /// Width of the y side (m).
    pub wy: f64,
    /// Distance from the box's centre to the truth (m).
    pub err: f64,
    /// The truth is in the box (on a bound counts as inside).
    pub inside: bool,
}

impl BoxVsTruth {
    /// The box `b = [x, y]` against the truth `(x, y)`.
    pub fn of(b: [Interval; 2], truth: [f64; 2]) -> BoxVsTruth {
        BoxVsTruth {
            wx: b[0].wid(),
            wy: b[1].wid(),
            err: (b[0].mid() - truth[0]).hypot(b[1].mid() - truth[1]),
            inside: b[0].contains(truth[0]) && b[1].contains(truth[1]),
        }
    }

    /// `max(w_x, w_y)`.
    pub fn width(&self) -> f64 {
        self.wx.max(self.wy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_truth_on_a_bound_is_inside_and_one_ulp_out_is_not() {
        let b = [Interval::new(1.0, 2.0), Interval::new(-1.0, 3.0)];
        for t in [[1.0, -1.0], [2.0, 3.0], [1.5, 0.0]] {
            assert!(BoxVsTruth::of(b, t).inside, "{t:?}");
        }
        for t in [[2f64.next_up(), 0.0], [1.5, (-1f64).next_down()]] {
            assert!(!BoxVsTruth::of(b, t).inside, "{t:?}");
        }
        // Widths are rounded up (an upper bound of the true width), by at most an ulp or so.
        let m = BoxVsTruth::of(b, [1.5, 1.0]);
        assert!(m.wx >= 1.0 && m.wx - 1.0 < 1e-15, "{m:?}");
        assert!(
            m.wy >= 4.0 && m.wy - 4.0 < 1e-14 && m.width() == m.wy,
            "{m:?}"
        );
        assert_eq!(m.err, 0.0);
    }
}
