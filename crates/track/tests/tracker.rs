//! The tracker keeps the truth whenever its assumptions hold: speed within the bound, every
//! measurement within its error bound, neighbours' boxes holding their truth at their time.

use proptest::prelude::*;
use setloc_interval::Interval;
use setloc_model::csp::MaxOutliers;
use setloc_track::{ErrorBound, Measurement, SpeedBound, Tracker, TrackerOptions};

const SPEED: SpeedBound = SpeedBound {
    horizontal: 1.0,
    vertical: 0.3,
};
const RANGE: ErrorBound = ErrorBound {
    lo: -0.1,
    hi: 0.1,
    mean: 0.0,
    std: 0.05,
    samples: 100,
};

fn options() -> TrackerOptions {
    TrackerOptions {
        speed: SPEED,
        window: 8,
        max_age: 2.0,
        prior: [
            Interval::new(-10.0, 10.0),
            Interval::new(-10.0, 10.0),
            Interval::new(0.0, 3.0),
        ],
    }
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn inside(b: &[Interval; 3], p: [f64; 3]) -> bool {
    b.iter().zip(p).all(|(i, x)| i.contains(x))
}

/// One step of the flight: a duration, a velocity (as fractions of the bound), what is
/// measured at its end (0: an anchor range, 1: a height, 2: a neighbour's range), the
/// measurement's error (fraction of its bound), which anchor.
type Step = (f64, [f64; 3], u8, f64, usize);

fn steps() -> impl Strategy<Value = Vec<Step>> {
    prop::collection::vec(
        (
            0.0..0.5f64,
            [-1.0..=1.0f64, -1.0..=1.0f64, -1.0..=1.0f64],
            0u8..3,
            -1.0..=1.0f64,
            0usize..4,
        ),
        1..60,
    )
}

const ANCHORS: [[f64; 3]; 4] = [
    [-8.0, -8.0, 0.5],
    [8.0, -8.0, 2.5],
    [8.0, 8.0, 0.2],
    [-8.0, 8.0, 2.8],
];

proptest! {
    #[test]
    fn the_truth_stays_inside_when_every_bound_holds(
        start in [-5.0..5.0f64, -5.0..5.0f64, 0.5..2.5f64],
        flight in steps(),
        late in 0.0..1.0f64,
    ) {
        let mut tr = Tracker::new(options(), 0.0);
        let (mut p, mut t) = (start, 0.0);
        // A neighbour standing at a fixed point, whose box is known exactly at its time.
        let nb = [1.0, 2.0, 1.5];
        for (dt, v, kind, e, a) in flight {
            let next = [
                p[0] + v[0] * SPEED.horizontal * 0.999 * dt,
                p[1] + v[1] * SPEED.horizontal * 0.999 * dt,
                (p[2] + v[2] * SPEED.vertical * 0.999 * dt).clamp(0.0, 3.0),
            ];
            // Before the measurement, the prediction at the new time holds the new position.
            prop_assert!(inside(&tr.predict(t + dt), next), "predict at {}: {:?}", t + dt, next);
            p = next;
            t += dt;
            let m = match kind {
                0 => Measurement::Range {
                    t,
                    centre: ANCHORS[a].map(Interval::point),
                    rho: RANGE.distance(dist(p, ANCHORS[a]) + e * RANGE.hi, Interval::ZERO),
                },
                1 => Measurement::Height { t, z: Interval::point(p[2] + 0.02 * e) + Interval::new(-0.02, 0.02) },
                _ => {
                    // The neighbour's box stamped `late` s ago, used grown over its age.
                    let stamped = nb.map(Interval::point);
                    Measurement::Range {
                        t,
                        centre: SPEED.grow(&stamped, t - late, t),
                        rho: RANGE.distance(dist(p, nb) + e * RANGE.hi, Interval::ZERO),
                    }
                }
            };
            let c = tr.correct(m, MaxOutliers::Fixed(0));
            prop_assert!(!c.failed, "the assumption held, yet q was raised at t = {}", t);
            prop_assert!(inside(&tr.state(), p), "t = {}: {:?} outside {:?}", t, p, tr.state());
        }
    }
}

#[test]
fn ranges_to_three_anchors_narrow_the_prior_to_the_truth() {
    let mut tr = Tracker::new(options(), 0.0);
    let p = [1.0, -2.0, 1.0];
    for (k, a) in ANCHORS.iter().cycle().take(12).enumerate() {
        let t = 0.01 * k as f64;
        tr.correct(
            Measurement::Range {
                t,
                centre: a.map(Interval::point),
                rho: RANGE.distance(dist(p, *a), Interval::ZERO),
            },
            MaxOutliers::Fixed(0),
        );
    }
    let b = tr.state();
    assert!(inside(&b, p), "{b:?}");
    // Contracted, not paved, with z unknown in [0, 3]: within 2 m of a 20 m prior.
    assert!(b[0].wid() < 2.0 && b[1].wid() < 2.0, "not narrowed: {b:?}");
}

#[test]
fn a_range_far_outside_its_bound_fails_the_assumption_and_q_is_raised() {
    let mut tr = Tracker::new(options(), 0.0);
    let p = [1.0, -2.0, 1.0];
    for (k, a) in ANCHORS.iter().enumerate() {
        tr.correct(
            Measurement::Range {
                t: 0.01 * k as f64,
                centre: a.map(Interval::point),
                rho: RANGE.distance(dist(p, *a), Interval::ZERO),
            },
            MaxOutliers::Fixed(0),
        );
    }
    // 5 m too long: no point is within every bound, so the requested q = 0 fails.
    let c = tr.correct(
        Measurement::Range {
            t: 0.05,
            centre: ANCHORS[0].map(Interval::point),
            rho: RANGE.distance(dist(p, ANCHORS[0]) + 5.0, Interval::ZERO),
        },
        MaxOutliers::Fixed(0),
    );
    assert!(c.failed && c.q >= 1, "{c:?}");
    assert!(inside(&tr.state(), p), "{:?}", tr.state());
}
