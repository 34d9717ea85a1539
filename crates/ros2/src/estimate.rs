//! From setloc's guaranteed boxes to the two ROS messages, without losing the guarantee.
//!
//! **Pose and covariance.** The position is the box's centre, the heading the centre of the
//! yaw interval. ROS wants a covariance; a box is not a distribution, so each variance is the
//! square of the *largest possible error* of that coordinate, `σ² = r²` with `r` the box's
//! radius about the published centre (rounded up): a bound, never an underestimate, whatever
//! the true error distribution inside the box (for a uniform one the variance would be
//! `w²/12 = r²/3`). Consumers that fuse it as a Gaussian are conservative; rviz's 1σ
//! ellipsoid touches the box's faces. Off-diagonal terms are 0 (a box says nothing about
//! correlation). Roll and pitch are not estimated: their error is at most π (any angle is
//! within π of 0), so their variance is π²; the yaw variance is capped at π² likewise.
//!
//! **Cubes.** Each box of the subpaving becomes a `CUBE` marker whose centre and half-size
//! are `f32` numbers (rviz renders in `float`, so converting them loses nothing) chosen so
//! that the exact cube `[c − s/2, c + s/2]` contains the box: the centre is rounded to `f32`,
//! the half-size is the distance to the farther bound computed with outward rounding, then
//! rounded up to `f32`.

use crate::msgs::{
    ColorRgba, Header, Marker, MarkerArray, Point, Pose, PoseWithCovarianceStamped, Quaternion,
    Vector3,
};
use setloc_interval::Interval;
// Exact upward roundings (not the hot loops' one-ulp steps): the published bounds stay round
// numbers where they are exact, which the golden messages rely on.
use setloc_interval::internal::{
    add_up_exact as add_up, sqr_up_exact as sqr_up, sub_up_exact as sub_up,
};
use std::f64::consts::PI;

/// A drone's estimate: its position box and its heading interval (radians, about world z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseBox {
    /// x, y, z in the frame of the header.
    pub position: [Interval; 3],
    /// Yaw, radians.
    pub yaw: Interval,
}

/// A box that cannot be published as a pose.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum EstimateError {
    /// The box is empty (the drone's constraints are inconsistent): there is no centre.
    #[error("the {0} interval is empty: no pose to publish")]
    Empty(&'static str),
}

/// The largest distance from `c` to a point of the non-empty `iv`, rounded up.
fn reach(iv: Interval, c: f64) -> f64 {
    sub_up(c, iv.inf()).max(sub_up(iv.sup(), c))
}

/// Covers the rounding of `sin`/`cos` when the yaw becomes a quaternion (a few ulps of an
/// angle at most π).
const QUATERNION_ROUNDING: f64 = 1e-15;

/// The pose message of `pose`, with covariance bounds as the module says.
pub fn pose_message(
    header: Header,
    pose: &PoseBox,
) -> Result<PoseWithCovarianceStamped, EstimateError> {
    const AXES: [&str; 3] = ["x", "y", "z"];
    for (iv, name) in pose.position.iter().zip(AXES) {
        if iv.is_empty() {
            return Err(EstimateError::Empty(name));
        }
    }
    if pose.yaw.is_empty() {
        return Err(EstimateError::Empty("yaw"));
    }
    let [x, y, z] = pose.position;
    // `PI` is π rounded down: its successor bounds π from above.
    let pi_sq = sqr_up(PI.next_up());
    let yaw = pose.yaw.mid();
    let yaw_var = sqr_up(add_up(reach(pose.yaw, yaw), QUATERNION_ROUNDING)).min(pi_sq);
    let centre = Point {
        x: x.mid(),
        y: y.mid(),
        z: z.mid(),
    };
    let mut covariance = [0.0; 36];
    let diagonal = [
        sqr_up(reach(x, centre.x)),
        sqr_up(reach(y, centre.y)),
        sqr_up(reach(z, centre.z)),
        pi_sq,
        pi_sq,
        yaw_var,
    ];
    for (k, v) in diagonal.into_iter().enumerate() {
        covariance[7 * k] = v;
    }
    let half = 0.5 * yaw;
    Ok(PoseWithCovarianceStamped {
        header,
        pose: Pose {
            position: centre,
            orientation: Quaternion {
                x: 0.0,
                y: 0.0,
                z: half.sin(),
                w: half.cos(),
            },
        },
        covariance,
    })
}

/// The smallest `f32` ≥ `d`.
fn f32_up(d: f64) -> f32 {
    let f = d as f32;
    if f64::from(f) < d { f.next_up() } else { f }
}

/// Centre and full size of a cube side that contains `iv`, both `f32` values; `None` if `iv`
/// is empty or too large for `f32`.
pub fn enclosing_side(iv: Interval) -> Option<(f64, f64)> {
    if iv.is_empty() || !iv.is_bounded() {
        return None;
    }
    let c = f64::from(iv.mid() as f32);
    let half = f32_up(reach(iv, c));
    // Doubling an f32 is exact unless it overflows.
    let size = 2.0 * half;
    (c.is_finite() && size.is_finite()).then_some((c, f64::from(size)))
}

/// How the cubes look.
#[derive(Clone, Debug, PartialEq)]
pub struct CubeStyle {
    /// Marker namespace (cleared and refilled on each publication).
    pub ns: String,
    /// Colour (translucent by default, so that inner boxes stay visible).
    pub color: ColorRgba,
}

impl Default for CubeStyle {
    fn default() -> Self {
        CubeStyle {
            ns: "setloc_boxes".to_owned(),
            color: ColorRgba {
                r: 0.1,
                g: 0.6,
                b: 1.0,
                a: 0.35,
            },
        }
    }
}

/// The markers of a subpaving: first a `DELETEALL` of the namespace (so boxes of the previous
/// publication that are gone disappear), then one `CUBE` per box that can be drawn, its id the
/// box's index in `boxes`. Empty or unbounded boxes are left out.
pub fn cube_markers(header: &Header, style: &CubeStyle, boxes: &[[Interval; 3]]) -> MarkerArray {
    let clear = Marker {
        header: header.clone(),
        ns: style.ns.clone(),
        action: Marker::DELETEALL,
        ..Marker::default()
    };
    let mut markers = Vec::with_capacity(boxes.len() + 1);
    markers.push(clear);
    for (id, b) in boxes.iter().enumerate() {
        let (Some((cx, sx)), Some((cy, sy)), Some((cz, sz))) = (
            enclosing_side(b[0]),
            enclosing_side(b[1]),
            enclosing_side(b[2]),
        ) else {
            continue;
        };
        let Ok(id) = i32::try_from(id) else { break };
        markers.push(Marker {
            header: header.clone(),
            ns: style.ns.clone(),
            id,
            kind: Marker::CUBE,
            action: Marker::ADD,
            pose: Pose {
                position: Point {
                    x: cx,
                    y: cy,
                    z: cz,
                },
                orientation: Quaternion::default(),
            },
            scale: Vector3 {
                x: sx,
                y: sy,
                z: sz,
            },
            color: style.color,
            ..Marker::default()
        });
    }
    MarkerArray { markers }
}
