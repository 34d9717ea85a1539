//! Which measurements hold their bounds: the ground truth of a fault, read off the truth a
//! scenario carries, for evaluation only (a solver never calls this).
//!
//! A measurement *holds its bound* when its interval contains the true value. The truths are
//! the scenario's own: `true_pose` for the altimeter, the IMU, the compass prior and the room
//! prior; the `true` pixel of an image point (its landmark's true projection, also for a
//! wrong association); the `true` distance of an inter-drone range; and for the range to the
//! base, the distance from `true_pose` to its base station computed as the simulator computes
//! it (same formula, same bits, so the test is exact). An image point's `u` and `v` are one
//! measurement, held when both are.

use crate::scenario::Scenario;
use crate::sim::dist3;

/// One measurement of a drone, as named in the scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Measurement {
    /// The altimeter, `meas.z`.
    Z,
    /// `meas.roll`.
    Roll,
    /// `meas.pitch`.
    Pitch,
    /// The compass prior, `prior.yaw`.
    Yaw,
    /// `prior.x`.
    PriorX,
    /// `prior.y`.
    PriorY,
    /// A range to a base station, `meas.base_ranges[n]` (`meas.base_dist` in revision 1.0).
    BaseRange(usize),
    /// `meas.image[n]` (u and v together).
    Image(usize),
    /// `inter_dist[n]`, a range this drone takes part in.
    InterDist(usize),
}

/// The measurements of drone number `index` of `scn` that do not hold their bounds, counting
/// every inter-drone range it takes part in (a range is a measurement of both ends); `None` if
/// some truth is missing (no `true_pose`, an image point or a range without its truth).
pub fn violated_bounds(scn: &Scenario, index: usize) -> Option<Vec<Measurement>> {
    let d = scn.drones.get(index)?;
    let p = d.true_pose.as_ref()?;
    let mut bad = Vec::new();
    let mut check = |holds: bool, m: Measurement| {
        if !holds {
            bad.push(m);
        }
    };
    let yaw_held = [
        p.yaw,
        p.yaw - std::f64::consts::TAU,
        p.yaw + std::f64::consts::TAU,
    ]
    .iter()
    .any(|&y| d.prior.yaw.contains(y));
    check(d.z.contains(p.z), Measurement::Z);
    check(d.roll.contains(p.roll), Measurement::Roll);
    check(d.pitch.contains(p.pitch), Measurement::Pitch);
    check(yaw_held, Measurement::Yaw);
    check(d.prior.x.contains(p.x), Measurement::PriorX);
    check(d.prior.y.contains(p.y), Measurement::PriorY);
    for (n, r) in d.base_ranges.iter().enumerate() {
        let truth = dist3(p.position(), scn.station_pos(r));
        check(r.d.contains(truth), Measurement::BaseRange(n));
    }
    for (n, o) in d.image.iter().enumerate() {
        let (tu, tv) = o.true_uv?;
        check(o.u.contains(tu) && o.v.contains(tv), Measurement::Image(n));
    }
    for (n, m) in scn.inter_dist.iter().enumerate() {
        if m.i == d.id || m.j == d.id {
            check(m.d.contains(m.truth?), Measurement::InterDist(n));
        }
    }
    Some(bad)
}
