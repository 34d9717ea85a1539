//! The guaranteed tracker on synthetic flights where the truth is known exactly: every box
//! holds the truth whenever at most q parts are wrong; with more, the check can bite.

mod common;

use common::{ANCHORS, ERR, Rng, V, dist, params};
use setloc_interval::Interval;
use setloc_model::csp::MaxOutliers;
use setloc_track::{Measurement, Tracker};

const LEVER: f64 = 0.2;

/// Flies a random bounded-speed path for `steps` measurements; every `outlier_every`-th range
/// gets +3 m (none if 0). Returns (instants checked, misses).
fn fly(seed: u64, steps: usize, q: MaxOutliers, outlier_every: usize) -> (usize, usize) {
    let mut rng = Rng(seed);
    let mut p = [0.0, 0.0, 1.0];
    let mut vel = [0.0; 3];
    let mut t = 0.0;
    let mut tr = Tracker::new(params(), t);
    let (mut checked, mut misses) = (0, 0);
    for k in 0..steps {
        let dt = rng.range(0.05, 0.6);
        // New velocity within the bound (per axis), held over dt: the speed bound holds.
        for (i, v) in vel.iter_mut().enumerate() {
            *v = (*v + rng.range(-0.5, 0.5)).clamp(-V, V);
            let lim = params().prior[i];
            if p[i] + *v * dt < lim.inf() + 0.3 || p[i] + *v * dt > lim.sup() - 0.3 {
                *v = 0.0;
            }
        }
        let mid = t + dt / 2.0;
        let pm = [
            p[0] + vel[0] * dt / 2.0,
            p[1] + vel[1] * dt / 2.0,
            p[2] + vel[2] * dt / 2.0,
        ];
        // Halfway, the predicted box must hold the truth.
        let b = tr.predict(mid);
        checked += 1;
        misses += usize::from(!(0..3).all(|i| b[i].contains(pm[i])));
        for (pi, vi) in p.iter_mut().zip(vel) {
            *pi += vi * dt;
        }
        t += dt;
        let c = if k % 3 == 2 {
            let z = p[2] + rng.range(ERR.0, ERR.1);
            Measurement::Height {
                t,
                z: Interval::point(z) - Interval::new(ERR.0, ERR.1),
            }
        } else {
            let a = ANCHORS[rng.next().mul_add(4.0, 0.0) as usize % 4];
            // The tag at a random yaw around the body point.
            let yaw = rng.range(0.0, std::f64::consts::TAU);
            let tag = [p[0] + LEVER * yaw.cos(), p[1] + LEVER * yaw.sin(), p[2]];
            let mut r = dist(tag, a) + rng.range(ERR.0, ERR.1);
            if outlier_every > 0 && k % outlier_every == 0 {
                r += 3.0;
            }
            let rho = (Interval::point(r) - Interval::new(ERR.0, ERR.1)
                + Interval::new(-LEVER, LEVER))
                & Interval::POSITIVE;
            Measurement::Range {
                t,
                centre: a.map(Interval::point),
                rho,
            }
        };
        tr.correct(c, q);
        let b = tr.predict(t);
        checked += 1;
        misses += usize::from(!(0..3).all(|i| b[i].contains(p[i])));
    }
    (checked, misses)
}

#[test]
fn tracker_holds_the_truth_when_every_measurement_is_within_its_bounds() {
    for seed in 1..=20 {
        for q in [
            MaxOutliers::Fixed(0),
            MaxOutliers::Fixed(1),
            MaxOutliers::Auto,
        ] {
            let (n, miss) = fly(seed, 300, q, 0);
            assert_eq!(
                miss, 0,
                "seed {seed}, q {q}: {miss} of {n} boxes miss the truth"
            );
        }
    }
}

#[test]
fn tracker_with_q_1_survives_one_gross_outlier_per_window() {
    // One range in 16 measurements is 3 m long: at most one wrong part in each window of 8.
    for seed in 1..=20 {
        let (n, miss) = fly(seed, 300, MaxOutliers::Fixed(1), 16);
        assert_eq!(miss, 0, "seed {seed}: {miss} of {n} boxes miss the truth");
    }
}

#[test]
fn tracker_with_q_0_can_lose_the_truth_to_an_outlier() {
    // The check bites: without relaxation, some 3 m outliers push the box off the truth.
    let misses: usize = (1..=20)
        .map(|seed| fly(seed, 300, MaxOutliers::Fixed(0), 16).1)
        .sum();
    assert!(misses > 0);
}

#[test]
fn tracker_boxes_shrink_with_measurements_and_stay_bounded_without() {
    let p = params();
    let mut tr = Tracker::new(p, 0.0);
    let truth = [0.5, -0.5, 1.0];
    let mut t = 0.0;
    for k in 0..40 {
        t += 0.1;
        let a = ANCHORS[k % 4];
        let r = dist(truth, a);
        let rho = Interval::point(r) + Interval::new(-0.05, 0.05);
        tr.correct(
            Measurement::Range {
                t,
                centre: a.map(Interval::point),
                rho,
            },
            MaxOutliers::Fixed(0),
        );
        let z = Interval::point(truth[2]) + Interval::new(-0.05, 0.05);
        tr.correct(Measurement::Height { t, z }, MaxOutliers::Fixed(0));
    }
    let b = tr.predict(t);
    // From the 6 x 6 m flight volume to about 1.3 x 1.4 m (the box of eight rings carried by
    // the speed bound, contracted without paving).
    assert!(b[0].wid() < 1.5 && b[1].wid() < 1.5, "{b:?}");
    assert!((0..3).all(|i| b[i].contains(truth[i])));
    // A minute without measurements: the box grows back to the flight volume, never beyond.
    let late = tr.predict(t + 60.0);
    assert_eq!(late, p.prior);
}

/// Cooperation narrows a box when the neighbour is known much better than the drone itself:
/// two static drones 1.5 m apart: `a` ranges an anchor every 0.1 s, `b` only every second, and
/// (with `coop`) the two range each other every 0.2 s, `b` corrected around `a`'s box then.
/// Returns `b`'s mean `(x, y)` width after the first 5 s and its misses of the truth.
fn pair(seed: u64, coop: bool) -> (f64, usize) {
    let mut rng = Rng(seed);
    let (pa, pb) = ([0.5, 0.5, 1.0], [-1.0, 0.5, 1.0]);
    let (mut a, mut b) = (Tracker::new(params(), 0.0), Tracker::new(params(), 0.0));
    let ring = |rng: &mut Rng, p: [f64; 3], c: [f64; 3]| {
        let r = dist(p, c) + rng.range(ERR.0, ERR.1);
        (Interval::point(r) - Interval::new(ERR.0, ERR.1)) & Interval::POSITIVE
    };
    let (mut width, mut n, mut misses) = (0.0, 0, 0);
    for k in 1..=300 {
        let t = k as f64 * 0.1;
        let anchor = ANCHORS[k % 4];
        let rho = ring(&mut rng, pa, anchor);
        let centre = anchor.map(Interval::point);
        a.correct(Measurement::Range { t, centre, rho }, MaxOutliers::Auto);
        if k % 10 == 0 {
            let anchor = ANCHORS[(k / 10) % 4];
            let rho = ring(&mut rng, pb, anchor);
            let centre = anchor.map(Interval::point);
            b.correct(Measurement::Range { t, centre, rho }, MaxOutliers::Auto);
        }
        if coop && k % 2 == 0 {
            let rho = ring(&mut rng, pb, pa);
            let centre = a.predict(t);
            b.correct(Measurement::Range { t, centre, rho }, MaxOutliers::Auto);
        }
        let bb = b.predict(t);
        misses += usize::from(!(0..3).all(|i| bb[i].contains(pb[i])));
        if t > 5.0 {
            width += (bb[0].wid() + bb[1].wid()) / 2.0;
            n += 1;
        }
    }
    (width / n as f64, misses)
}

#[test]
fn cooperation_with_a_well_known_neighbour_narrows_the_box() {
    for seed in 1..=10 {
        let (alone, miss_alone) = pair(seed, false);
        let (coop, miss_coop) = pair(seed, true);
        assert_eq!((miss_alone, miss_coop), (0, 0), "seed {seed}");
        // Measured: 0.89-0.92 of the width alone over these seeds (b's window of 8 holds the
        // inter-drone rings of the last 1.6 s, evicting its older anchor rings).
        assert!(
            coop < 0.95 * alone,
            "seed {seed}: {coop:.2} m with cooperation, {alone:.2} m alone"
        );
    }
}
