//! From boxes to messages: every cube contains its box exactly (in real arithmetic, checked
//! with error-free transformations), cube coordinates are `f32` numbers, the covariance
//! bounds the squared error, and what is built decodes to itself.

use astro_float::{BigFloat, RoundingMode};
use proptest::prelude::*;
use setloc_interval::Interval;
use setloc_ros2::estimate::{CubeStyle, EstimateError, PoseBox, cube_markers, enclosing_side};
use setloc_ros2::msgs::Marker;
use setloc_ros2::{Header, MarkerArray, Message, PoseWithCovarianceStamped, Time, pose_message};
use std::f64::consts::PI;

/// Whether `a − b ≤ h` holds exactly. TwoSum gives `a − b = s + e` exactly with
/// `|e| ≤ ulp(s)/2`; for `s ≥ 0` and `h ≥ 0`, `s < h` implies `s + e ≤ h` (`h − s ≥ ulp(s)`)
/// and `s > h` implies `s + e > h`, so only the tie needs the sign of `e`.
fn exactly_at_most(a: f64, b: f64, h: f64) -> bool {
    let nb = -b;
    let s = a + nb;
    let bv = s - a;
    let e = (a - (s - bv)) + (nb - bv);
    assert!(
        s >= 0.0 && h >= 0.0,
        "used for distances only: {a} − {b} vs {h}"
    );
    s < h || (s == h && e <= 0.0)
}

/// Whether `d² ≤ var` holds exactly for `d` the largest distance from `c` to `iv`, in
/// arbitrary precision: the strategy's values span 2^-120..2^40, so 1024 bits hold every
/// difference and square exactly.
fn variance_bounds_error(iv: Interval, c: f64, var: f64) -> bool {
    const P: usize = 1024;
    let rm = RoundingMode::None;
    let big = |x: f64| BigFloat::from_f64(x, P);
    let below = big(c).sub(&big(iv.inf()), P, rm);
    let above = big(iv.sup()).sub(&big(c), P, rm);
    let d = if below > above { below } else { above };
    d.mul(&d, P, rm) <= big(var)
}

fn is_f32(x: f64) -> bool {
    f64::from(x as f32) == x
}

/// Intervals over many magnitudes and widths, points and sub-ulp widths included.
fn interval() -> impl Strategy<Value = Interval> {
    (-1.0f64..1.0, -40i32..40, 0.0f64..1.0, -80i32..8).prop_map(|(a, ka, w, kw)| {
        let lo = a * 2f64.powi(ka);
        let hi = lo + w * 2f64.powi(kw);
        Interval::new(lo, hi.max(lo))
    })
}

#[test]
fn every_cube_contains_its_box_and_is_f32_exact() {
    let mut runner = setloc_testkit::seeded_runner(4000);
    runner
        .run(&interval(), |iv| {
            let (c, size) = enclosing_side(iv).expect("bounded, non-empty");
            let half = size / 2.0; // exact: size is twice an f32
            prop_assert!(is_f32(c) && is_f32(half), "{iv:?}: centre {c}, half {half}");
            // c − half ≤ lo  ⇔  c − lo ≤ half (when c ≥ lo), and hi ≤ c + half  ⇔  hi − c ≤ half.
            if c >= iv.inf() {
                prop_assert!(
                    exactly_at_most(c, iv.inf(), half),
                    "{iv:?} low side: c {c} half {half}"
                );
            }
            if iv.sup() >= c {
                prop_assert!(
                    exactly_at_most(iv.sup(), c, half),
                    "{iv:?} high side: c {c} half {half}"
                );
            }
            // Not absurdly loose: at most one f32 rounding of the centre and of the half-size.
            let slack = 2.0 * f64::from(f32::EPSILON) * (c.abs() + half) + 1e-44;
            prop_assert!(
                half <= iv.rad() + slack,
                "{iv:?}: half {half} vs rad {}",
                iv.rad()
            );
            Ok(())
        })
        .unwrap();
}

#[test]
fn the_oracles_catch_an_inward_cube_and_a_low_variance() {
    // The property above must be able to fail: a cube one ulp too small does not pass it.
    let lo = 0.1;
    let c = 0.3;
    let half = c - lo; // rounded to nearest: 0.19999999999999998 < 0.3 − 0.1 in reals
    assert!(!exactly_at_most(c, lo, half.next_down()));
    assert!(exactly_at_most(c, lo, half.next_up()));
    // Same for the variance oracle: the error bound of [1, 3] about 2 is exactly 1.
    let iv = Interval::new(1.0, 3.0);
    assert!(variance_bounds_error(iv, 2.0, 1.0));
    assert!(!variance_bounds_error(iv, 2.0, 1.0f64.next_down()));
    assert!(!variance_bounds_error(Interval::new(0.1, 0.3), 0.2, 0.01));
}

#[test]
fn empty_unbounded_and_huge_boxes_get_no_cube() {
    assert_eq!(enclosing_side(Interval::EMPTY), None);
    assert_eq!(enclosing_side(Interval::ENTIRE), None);
    assert_eq!(enclosing_side(Interval::new(0.0, f64::INFINITY)), None);
    assert_eq!(enclosing_side(Interval::new(-1e300, 1e300)), None); // beyond f32
    let header = Header {
        stamp: Time { sec: 3, nanosec: 0 },
        frame_id: "world".into(),
    };
    let good = [
        Interval::new(0.0, 1.0),
        Interval::new(2.0, 2.5),
        Interval::point(-1.0),
    ];
    let boxes = [
        good,
        [Interval::EMPTY; 3],
        [Interval::ENTIRE, good[1], good[2]],
        good,
    ];
    let m = cube_markers(&header, &CubeStyle::default(), &boxes);
    // DELETEALL first, then the two drawable boxes under their own indices.
    assert_eq!(m.markers.len(), 3);
    assert_eq!(m.markers[0].action, Marker::DELETEALL);
    assert_eq!(m.markers[0].ns, "setloc_boxes");
    let ids: Vec<i32> = m.markers[1..].iter().map(|k| k.id).collect();
    assert_eq!(ids, [0, 3]);
    for k in &m.markers[1..] {
        assert_eq!((k.kind, k.action), (Marker::CUBE, Marker::ADD));
        assert_eq!(k.header, header);
        assert_eq!((k.pose.position.x, k.scale.x), (0.5, 1.0));
        assert_eq!((k.pose.position.y, k.scale.y), (2.25, 0.5));
        assert_eq!((k.pose.position.z, k.scale.z), (-1.0, 0.0)); // a point: a flat cube
    }
    assert_eq!(MarkerArray::from_cdr(&m.to_cdr()), Ok(m));
}

#[test]
fn covariance_bounds_the_squared_error_of_the_centre() {
    let mut runner = setloc_testkit::seeded_runner(2000);
    let strategy = (interval(), interval(), interval(), interval());
    runner
        .run(&strategy, |(x, y, z, yaw)| {
            let header = Header {
                stamp: Time { sec: 1, nanosec: 2 },
                frame_id: "map".into(),
            };
            let pose = PoseBox {
                position: [x, y, z],
                yaw,
            };
            let m = pose_message(header, &pose).unwrap();
            let p = m.pose.position;
            for (k, (iv, c)) in [(x, p.x), (y, p.y), (z, p.z)].into_iter().enumerate() {
                prop_assert!(iv.contains(c), "centre {c} outside {iv:?}");
                let var = m.covariance[7 * k];
                prop_assert!(
                    variance_bounds_error(iv, c, var),
                    "axis {k}: {var} below the squared error"
                );
                let r = iv.rad();
                prop_assert!(
                    var <= r * r * (1.0 + 1e-12) + 1e-300,
                    "axis {k}: {var} loose"
                );
            }
            // Nothing off the diagonal; roll and pitch unknown: π² (rounded up).
            for (i, v) in m.covariance.iter().enumerate() {
                if i % 7 != 0 {
                    prop_assert_eq!(*v, 0.0);
                }
            }
            // Strictly above: `PI * PI` (π rounded down, squared) is below π².
            prop_assert!(m.covariance[21] > PI * PI && m.covariance[21] == m.covariance[28]);
            let r = yaw.rad();
            prop_assert!(
                m.covariance[35] >= (r * r).min(PI * PI) && m.covariance[35] <= m.covariance[21]
            );
            // The quaternion is the yaw of the centre of the yaw interval.
            let q = m.pose.orientation;
            let psi = 2.0 * q.z.atan2(q.w);
            let turn = 2.0 * PI;
            let off = (psi - yaw.mid()).rem_euclid(turn);
            let off = off.min(turn - off);
            prop_assert!(
                off <= 1e-12 * (1.0 + yaw.mid().abs()),
                "{psi} vs {}",
                yaw.mid()
            );
            prop_assert_eq!((q.x, q.y), (0.0, 0.0));
            prop_assert_eq!(PoseWithCovarianceStamped::from_cdr(&m.to_cdr()), Ok(m));
            Ok(())
        })
        .unwrap();
}

#[test]
fn covariance_of_a_known_box() {
    // x ∈ [1, 3]: centre 2, error ≤ 1; y ∈ [−2, −1]: −1.5, 0.5; z a point; yaw ∈ [0, π/2].
    let pose = PoseBox {
        position: [
            Interval::new(1.0, 3.0),
            Interval::new(-2.0, -1.0),
            Interval::point(0.5),
        ],
        yaw: Interval::new(0.0, PI / 2.0),
    };
    let m = pose_message(Header::default(), &pose).unwrap();
    assert_eq!(
        (m.pose.position.x, m.pose.position.y, m.pose.position.z),
        (2.0, -1.5, 0.5)
    );
    assert_eq!(
        (m.covariance[0], m.covariance[7], m.covariance[14]),
        (1.0, 0.25, 0.0)
    );
    let r = PI / 4.0;
    assert!(m.covariance[35] > r * r && m.covariance[35] < r * r * (1.0 + 1e-14));
    let q = m.pose.orientation;
    assert!((q.z - (PI / 8.0).sin()).abs() < 1e-16 && (q.w - (PI / 8.0).cos()).abs() < 1e-16);
    // Any heading at all: the error is still at most π.
    let lost = PoseBox {
        yaw: Interval::ENTIRE,
        ..pose
    };
    let m = pose_message(Header::default(), &lost).unwrap();
    assert_eq!(m.covariance[35], m.covariance[21]);
}

#[test]
fn tiny_boxes_whose_squared_radius_underflows_keep_a_positive_variance() {
    // r² below the smallest subnormal: rounding to nearest gives 0, an underestimate.
    for r in [1e-170, 3e-163, 1e-155] {
        let iv = Interval::new(-r, r);
        let pose = PoseBox {
            position: [iv; 3],
            yaw: Interval::point(0.0),
        };
        let m = pose_message(Header::default(), &pose).unwrap();
        let c = m.pose.position.x;
        // The big-float check takes no subnormal: scale by 2³⁰⁰ (exact for these values).
        let s = 2f64.powi(300);
        let scaled = Interval::new(iv.inf() * s, iv.sup() * s);
        assert!(
            variance_bounds_error(scaled, c * s, m.covariance[0] * s * s),
            "radius {r}: variance {} below the squared error",
            m.covariance[0]
        );
    }
}

#[test]
fn an_empty_box_is_an_error_not_a_nan_pose() {
    let mut pose = PoseBox {
        position: [Interval::point(0.0); 3],
        yaw: Interval::point(0.0),
    };
    pose.position[1] = Interval::EMPTY;
    assert_eq!(
        pose_message(Header::default(), &pose),
        Err(EstimateError::Empty("y"))
    );
    pose.position[1] = Interval::point(0.0);
    pose.yaw = Interval::EMPTY;
    assert_eq!(
        pose_message(Header::default(), &pose),
        Err(EstimateError::Empty("yaw"))
    );
}

#[test]
fn time_from_seconds() {
    assert_eq!(
        Time::from_secs_f64(3.25),
        Some(Time {
            sec: 3,
            nanosec: 250_000_000
        })
    );
    assert_eq!(
        Time::from_secs_f64(-0.5),
        Some(Time {
            sec: -1,
            nanosec: 500_000_000
        })
    );
    let t = Time::from_secs_f64(1.0f64.next_down()).unwrap();
    assert_eq!((t.sec, t.nanosec), (0, 999_999_999));
    assert_eq!(Time::from_secs_f64(f64::NAN), None);
    assert_eq!(Time::from_secs_f64(3e9), None);
}
