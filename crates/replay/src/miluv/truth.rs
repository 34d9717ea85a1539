//! The motion capture at any instant (linear interpolation), for calibration and evaluation
//! only.

use super::load::Pose;

/// Position and orientation of a drone at `t`, interpolated between the two poses around it
/// (`None` outside the recorded span or across a gap longer than `max_gap` s).
pub fn pose_at(poses: &[Pose], t: f64, max_gap: f64) -> Option<Pose> {
    let i = poses.partition_point(|p| p.t <= t);
    if i == 0 || i == poses.len() {
        return (poses.last().is_some_and(|p| p.t == t)).then(|| poses[poses.len() - 1]);
    }
    let (a, b) = (&poses[i - 1], &poses[i]);
    if b.t - a.t > max_gap {
        return None;
    }
    let s = if b.t > a.t {
        (t - a.t) / (b.t - a.t)
    } else {
        0.0
    };
    let lerp = |x: f64, y: f64| x + s * (y - x);
    let p = [
        lerp(a.p[0], b.p[0]),
        lerp(a.p[1], b.p[1]),
        lerp(a.p[2], b.p[2]),
    ];
    // Normalised lerp on the same hemisphere: enough between poses 10 ms apart.
    let sign = if a.q.iter().zip(&b.q).map(|(x, y)| x * y).sum::<f64>() < 0.0 {
        -1.0
    } else {
        1.0
    };
    let mut q: [f64; 4] = std::array::from_fn(|k| lerp(a.q[k], sign * b.q[k]));
    let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    q.iter_mut().for_each(|v| *v /= n);
    Some(Pose { t, p, q })
}

/// `R(q) · v` for the unit quaternion `q = (x, y, z, w)`.
pub fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let [x, y, z, w] = q;
    let u = [x, y, z];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let t = cross(u, v).map(|c| 2.0 * c);
    let ut = cross(u, t);
    [
        v[0] + w * t[0] + ut[0],
        v[1] + w * t[1] + ut[1],
        v[2] + w * t[2] + ut[2],
    ]
}

/// Where a tag with lever arm `lever` is at pose `pose`.
pub fn tag_position(pose: &Pose, lever: [f64; 3]) -> [f64; 3] {
    let r = rotate(pose.q, lever);
    [pose.p[0] + r[0], pose.p[1] + r[1], pose.p[2] + r[2]]
}
