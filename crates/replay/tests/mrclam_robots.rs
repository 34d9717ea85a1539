//! The MR.CLAM tracker split into one `RobotRun` per robot, exchanging only boxes, gives the
//! joint tracker's boxes bit for bit at every evaluation instant, whatever order the robots
//! are polled in and when a message is lost (the latest is re-sent).

use setloc_replay::ReplayOptions;
use setloc_replay::mrclam::tracker::{RobotRun, track};
use setloc_replay::mrclam::{config, prepare};
use setloc_track::{Mailbox, StateMsg, Wait};
use std::path::{Path, PathBuf};

fn slice() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/replay/mrclam")
}

#[test]
fn robots_on_their_own_give_the_joint_trackers_boxes_bit_for_bit() {
    let p = prepare(&slice()).unwrap();
    let cfg = config(&ReplayOptions {
        max_outliers: setloc_model::csp::MaxOutliers::Fixed(1),
        ..Default::default()
    });
    assert!(cfg.cooperation);
    let joint = track(&p.rec.sensors, &p.bounds, &cfg, &p.eval, &mut |_, _| {});
    let n = p.rec.sensors.robots.len();
    for (o, lose_every) in [(1usize, usize::MAX), (3, 7)] {
        let mut robots: Vec<RobotRun> = (0..n)
            .map(|r| RobotRun::new(&p.rec.sensors, &p.bounds, &cfg, &p.eval, r))
            .collect();
        let mut boxes: Vec<Mailbox> = (0..n).map(|_| Mailbox::default()).collect();
        let mut done = vec![false; n];
        let (mut sent, mut idle, mut turn) = (0usize, 0usize, 0usize);
        let mut out: Vec<StateMsg> = Vec::new();
        while !done.iter().all(|&d| d) {
            let r = (turn * o + turn / 5) % n;
            turn += 1;
            if done[r] {
                continue;
            }
            out.clear();
            let w = robots[r].poll(&boxes[r], &mut out);
            for m in &out {
                sent += 1;
                if sent.is_multiple_of(lose_every) {
                    continue;
                }
                for (e, b) in boxes.iter_mut().enumerate() {
                    if e != m.drone {
                        b.insert(m);
                    }
                }
            }
            if let Wait::State { drone, .. } | Wait::Passed { drone, .. } = w {
                let m = robots[drone].latest();
                if m.round > 0 {
                    boxes[r].insert(&m);
                }
            }
            done[r] = w == Wait::Finished;
            idle = if !out.is_empty() || done[r] {
                0
            } else {
                idle + 1
            };
            assert!(idle < 1000, "no robot can go on: a cycle of waits");
        }
        assert!(sent > 0, "no robot saw another");
        for (r, rob) in robots.iter().enumerate() {
            let (a, b) = (rob.snapshots(), &joint.snapshots[r]);
            assert_eq!(a.len(), b.len(), "robot {r}");
            for (x, y) in a.iter().zip(b) {
                assert_eq!(x.t, y.t);
                for d in 0..3 {
                    assert_eq!(
                        (x.pose[d].inf().to_bits(), x.pose[d].sup().to_bits()),
                        (y.pose[d].inf().to_bits(), y.pose[d].sup().to_bits()),
                        "robot {r} at t = {} (order {o})",
                        x.t
                    );
                }
            }
            assert_eq!(rob.stats(), joint.stats[r], "robot {r}");
        }
    }
}
