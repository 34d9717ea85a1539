//! The protocol over Zenoh with two attackers on loopback: one holds the fleet key and
//! publishes on drone 1's key claiming to be drone 2, one lacks the key and forges drone 1's
//! frames. Their (narrow, wrong) boxes change nothing — the fleet ends with `solve_epoch`'s
//! boxes — and every forged frame that arrives is rejected and counted.

mod support;

use setloc_coop::*;
use setloc_interval::Interval;
use setloc_model::Scenario;
use setloc_model::csp::SolveOptions;
use setloc_wire::{FleetId, FleetKey, Sealer};
use setloc_zenoh::{PeerConfig, ZenohTransport, to_report};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

const TIME: f64 = 0.0;

fn opts(cooperate: bool) -> CoopOptions {
    CoopOptions {
        solve: SolveOptions {
            eps: 0.05,
            yaw_eps: 0.05,
            ..Default::default()
        },
        cooperate,
        ..Default::default()
    }
}

#[test]
fn spoofed_and_unkeyed_boxes_change_nothing_and_are_counted() {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/codac/coop_scenario.json");
    let scn = Arc::new(Scenario::from_path(&p).unwrap());
    let sync = solve_epoch(&scn, &opts(true)).unwrap();
    let mut fleet = solve_epoch(&scn, &opts(false)).unwrap().drones;
    let fleet_id = FleetId::new("spoof").unwrap();
    let key = FleetKey::from_bytes(b"the fleet key of the spoof test").unwrap();
    let peers: Vec<PeerConfig> = support::mesh(6);
    let mut links: Vec<ZenohTransport> = fleet
        .iter()
        .zip(&peers)
        .map(|(e, p)| {
            let nbrs: Vec<u32> = e.neighbours().iter().map(|n| n.id).collect();
            ZenohTransport::open(p, fleet_id.clone(), e.id(), key.clone(), Some(&nbrs)).unwrap()
        })
        .collect();
    for l in &mut links {
        l.set_time(TIME);
    }
    // Both attackers publish on drone 1's key (the others subscribe to it).
    let liar =
        ZenohTransport::open(&peers[4], fleet_id.clone(), 1, key.clone(), Some(&[])).unwrap();
    let stranger_key = FleetKey::from_bytes(b"not the key of the spoofed fleet").unwrap();
    let stranger = ZenohTransport::open(
        &peers[5],
        fleet_id.clone(),
        1,
        stranger_key.clone(),
        Some(&[]),
    )
    .unwrap();
    let wrong = PositionMsg {
        from: 2,
        time: TIME,
        round: 0,
        pos: [
            Interval::point(3.9),
            Interval::point(0.1),
            Interval::point(1.0),
        ],
        changed: true,
        last_change: 0,
        latest_change: 0,
        done: true,
    };
    let stop = AtomicBool::new(false);
    let cfg = ProtocolConfig {
        diameter: 4,
        ..Default::default()
    };
    let reports = std::thread::scope(|s| {
        let stop = &stop;
        let (mut liar, mut stranger) = (liar, stranger);
        let attack = s.spawn(move || {
            let mut as_two = Sealer::new(key, fleet_id.clone(), 2);
            let mut as_one = Sealer::new(stranger_key, fleet_id, 1);
            let mut sent = 0u32;
            while !stop.load(Ordering::Relaxed) {
                for r in 0..4 {
                    let m = to_report(&PositionMsg { round: r, ..wrong });
                    liar.publish_raw(&as_two.seal(TIME, &m)).unwrap();
                    stranger.publish_raw(&as_one.seal(TIME, &m)).unwrap();
                }
                sent += 1;
                std::thread::sleep(Duration::from_micros(200));
            }
            sent
        });
        // Let the attackers' sessions join before the drones start.
        std::thread::sleep(Duration::from_millis(300));
        let r = run_protocol(&mut fleet, links.iter_mut().collect(), TIME, &cfg).unwrap();
        stop.store(true, Ordering::Relaxed);
        assert!(attack.join().unwrap() > 0);
        r
    });
    for (a, s) in fleet.iter().zip(&sync.drones) {
        assert_eq!(
            a.domain.paving.boxes(),
            s.domain.paving.boxes(),
            "drone {}: the forged boxes changed the domain",
            a.id()
        );
    }
    let (mut spoofed, mut bad_mac) = (0, 0);
    for (l, r) in links.iter().zip(&reports) {
        let c = l.rejections();
        eprintln!("drone {}: {c:?}, {r:?}", l.id());
        assert_eq!(c.accepted, r.received as u64, "drone {}", l.id());
        if l.id() != 1 {
            spoofed += c.spoofed;
            bad_mac += c.bad_mac;
        }
        assert!(r.silent.is_empty() && !r.deadline_hit);
    }
    assert!(
        spoofed > 0 && bad_mac > 0,
        "spoofed {spoofed}, bad mac {bad_mac}"
    );
}
