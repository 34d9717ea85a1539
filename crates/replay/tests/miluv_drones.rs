//! The MILUV replay split into one `DroneRun` per drone, exchanging only their boxes, gives
//! the replay's boxes bit for bit, whatever order the drones are polled in and when a box
//! message is lost (the latest is re-sent).

use setloc_interval::Interval;
use setloc_model::csp::MaxOutliers;
use setloc_replay::ReplayOptions;
use setloc_replay::miluv::bounds::Bounds;
use setloc_replay::miluv::drone::DroneRun;
use setloc_replay::miluv::load::Run;
use setloc_replay::miluv::replay_run;
use setloc_replay::miluv::schedule::Schedule;
use setloc_track::{Mailbox, StateMsg, Wait};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

fn slice() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/replay/miluv/cirObstacles_3_random_0")
}

/// Runs every drone on its own; `lose(n)` says whether the n-th message is lost (then its
/// sender's latest is re-sent when someone waits).
fn fleet(
    schedule: &Schedule,
    q: MaxOutliers,
    order: &dyn Fn(usize) -> usize,
    lose: &dyn Fn(usize) -> bool,
) -> Vec<Vec<(f64, [Interval; 2])>> {
    let n = 3;
    let mut drones: Vec<DroneRun> = (0..n).map(|d| DroneRun::new(schedule, d, q)).collect();
    let mut boxes: Vec<Mailbox> = (0..n).map(|_| Mailbox::default()).collect();
    let mut done = vec![false; n];
    let (mut sent, mut idle) = (0usize, 0usize);
    let mut out: Vec<StateMsg> = Vec::new();
    let mut turn = 0;
    while !done.iter().all(|&d| d) {
        let d = order(turn) % n;
        turn += 1;
        if done[d] {
            continue;
        }
        out.clear();
        let w = drones[d].poll(&boxes[d], &mut out);
        let progressed = !out.is_empty();
        for m in &out {
            sent += 1;
            if lose(sent) {
                continue;
            }
            for (e, b) in boxes.iter_mut().enumerate() {
                if e != m.drone {
                    b.insert(m);
                }
            }
        }
        if let Wait::State { drone, .. } | Wait::Passed { drone, .. } = w {
            // Re-publication of the awaited drone's latest box.
            let m = drones[drone].latest();
            if m.round > 0 {
                boxes[d].insert(&m);
            }
        }
        done[d] = w == Wait::Finished;
        idle = if progressed || done[d] { 0 } else { idle + 1 };
        assert!(idle < 1000, "no drone can go on: a cycle of waits");
    }
    drones.iter().map(|d| d.points().to_vec()).collect()
}

#[test]
fn drones_on_their_own_give_the_replays_boxes_bit_for_bit() {
    let run = Run::read(&slice()).unwrap();
    let bounds = Bounds::from_calibration(&run).unwrap();
    for q in [MaxOutliers::Fixed(0), MaxOutliers::Auto] {
        let opts = ReplayOptions {
            cooperation: true,
            max_outliers: q,
            lag: None,
        };
        let replay = replay_run(&run, &bounds, &opts, &mut |_, _| {});
        let schedule = Schedule::of(&run, &bounds, true);
        let orders: [&dyn Fn(usize) -> usize; 2] = [&|t| t, &|t| (t * 7 + t / 3) % 5];
        for (o, order) in orders.iter().enumerate() {
            let lose = |n: usize| o == 1 && n.is_multiple_of(11);
            let points = fleet(&schedule, q, order, &lose);
            for (r, robot) in replay.robots.iter().enumerate() {
                assert!(!robot.points.is_empty());
                let by_t: HashMap<u64, [Interval; 2]> =
                    points[r].iter().map(|(t, b)| (t.to_bits(), *b)).collect();
                for p in &robot.points {
                    let b = by_t
                        .get(&p.t.to_bits())
                        .unwrap_or_else(|| panic!("{} has no box at {}", robot.robot, p.t));
                    assert_eq!(
                        (b[0].inf().to_bits(), b[0].sup().to_bits()),
                        (p.position[0].inf().to_bits(), p.position[0].sup().to_bits()),
                        "{} x at t = {} (order {o}, q {q:?})",
                        robot.robot,
                        p.t
                    );
                    assert_eq!(b[1], p.position[1], "{} y at t = {}", robot.robot, p.t);
                }
            }
        }
    }
}
