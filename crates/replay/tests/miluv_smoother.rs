//! The fixed-lag smoother on synthetic flights where the truth is known exactly: every
//! smoothed box holds the truth, lies within the causal box, and is narrower on average.

mod common;

use common::{ANCHORS, ERR, Rng, V, dist, params};
use setloc_interval::Interval;
use setloc_model::csp::MaxOutliers;
use setloc_replay::miluv::smoother::{Node, RingEnd, Smoother};
use setloc_track::{Measurement, Tracker};

/// One drone's causal corrections over a bounded-speed flight, and the truth at instants
/// halfway between them: (nodes, [(t, truth, causal box)]).
type Flight = (Vec<Node>, Vec<(f64, [f64; 3], [Interval; 3])>);

fn fly(seed: u64, steps: usize) -> Flight {
    let mut rng = Rng(seed);
    let (mut p, mut vel, mut t) = ([0.0, 0.0, 1.0], [0.0; 3], 0.0);
    let mut tr = Tracker::new(params(), t);
    let (mut nodes, mut probes) = (Vec::new(), Vec::new());
    for k in 0..steps {
        let dt = rng.range(0.2, 1.5);
        for (i, v) in vel.iter_mut().enumerate() {
            *v = (*v + rng.range(-0.5, 0.5)).clamp(-V, V);
            let lim = params().prior[i];
            if p[i] + *v * dt < lim.inf() + 0.3 || p[i] + *v * dt > lim.sup() - 0.3 {
                *v = 0.0;
            }
        }
        let mid = t + dt / 2.0;
        let pm: [f64; 3] = std::array::from_fn(|i| p[i] + vel[i] * dt / 2.0);
        probes.push((mid, pm, tr.predict(mid)));
        for (pi, vi) in p.iter_mut().zip(vel) {
            *pi += vi * dt;
        }
        t += dt;
        let (c, ring) = if k % 3 == 2 {
            let z = Interval::point(p[2] + rng.range(ERR.0, ERR.1)) - Interval::new(ERR.0, ERR.1);
            (Measurement::Height { t, z }, None)
        } else {
            let a = ANCHORS[(rng.next() * 4.0) as usize % 4];
            let r = dist(p, a) + rng.range(ERR.0, ERR.1);
            let rho = (Interval::point(r) - Interval::new(ERR.0, ERR.1)) & Interval::POSITIVE;
            let centre = a.map(Interval::point);
            (
                Measurement::Range { t, centre, rho },
                Some((RingEnd::Anchor(a), rho)),
            )
        };
        tr.correct(c, MaxOutliers::Fixed(0));
        nodes.push(Node {
            t: tr.time(),
            state: tr.state(),
            ring,
        });
    }
    (nodes, probes)
}

#[test]
fn smoothed_boxes_hold_the_truth_within_the_causal_box_and_are_narrower() {
    let mut smoother = Smoother::default();
    let mut out = Vec::new();
    let (mut causal_width, mut smoothed_width, mut n) = (0.0, 0.0, 0);
    for seed in 1..=20 {
        let (nodes, probes) = fly(seed, 200);
        let all = [nodes];
        for &(t, truth, causal) in &probes {
            smoother.boxes_at(&all, &params(), t, 2.0, false, &mut out);
            let b = out[0];
            for d in 0..3 {
                assert!(
                    b[d].contains(truth[d]),
                    "seed {seed}, t {t}: smoothed {b:?} misses the truth {truth:?}"
                );
                assert!(
                    b[d].is_subset(causal[d]),
                    "seed {seed}, t {t}: smoothed {b:?} not within causal {causal:?}"
                );
            }
            causal_width += causal[0].wid() + causal[1].wid();
            smoothed_width += b[0].wid() + b[1].wid();
            n += 1;
        }
    }
    let (c, s) = (causal_width / n as f64, smoothed_width / n as f64);
    // Halfway through gaps of up to 1.5 s the next correction carried back cuts the growth.
    assert!(
        s < 0.9 * c,
        "mean x+y width: smoothed {s:.3} m, causal {c:.3} m"
    );
}

#[test]
fn smoother_with_no_later_correction_gives_the_causal_box() {
    let (nodes, probes) = fly(7, 50);
    let mut smoother = Smoother::default();
    let mut out = Vec::new();
    let all = [nodes];
    let &(t, _, causal) = probes.last().unwrap();
    // Lag 0: only the correction before `t` is known, its box carried forward.
    smoother.boxes_at(&all, &params(), t, 0.0, false, &mut out);
    for d in 0..3 {
        assert!(out[0][d].is_subset(causal[d]));
        assert!(
            out[0][d].wid() >= causal[d].wid() - 1e-9,
            "{:?} vs {causal:?}",
            out[0]
        );
    }
}
