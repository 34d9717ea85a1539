//! `run_actors` over four Zenoh peers on 127.0.0.1 reaches the in-process fixed point on
//! Codac's four-drone scenario (eps 0.05): the same boxes, bit for bit, as `solve_epoch`.

mod support;

use setloc_coop::*;
use setloc_model::Scenario;
use setloc_model::csp::SolveOptions;
use setloc_wire::{FleetId, FleetKey};
use setloc_zenoh::{PeerConfig, ZenohTransport};
use std::sync::Arc;
use std::time::Duration;

fn scenario() -> Arc<Scenario> {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/codac/coop_scenario.json");
    Arc::new(Scenario::from_path(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display())))
}

fn opts() -> CoopOptions {
    CoopOptions {
        solve: SolveOptions {
            eps: 0.05,
            yaw_eps: 0.05,
            ..Default::default()
        },
        ..Default::default()
    }
}

/// Runs the four drones as actors over Zenoh peers configured by `peers`, and checks the
/// result against the synchronous fixed point.
fn actors_match_solve_epoch(peers: Vec<PeerConfig>, what: &str) {
    let scn = scenario();
    let sync = solve_epoch(&scn, &opts()).unwrap();
    let own_only = CoopOptions {
        cooperate: false,
        ..opts()
    };
    let mut fleet = solve_epoch(&scn, &own_only).unwrap().drones;
    let ids: Vec<u32> = fleet.iter().map(|e| e.id()).collect();
    let fleet_id = FleetId::new("codac4").unwrap();
    let key = FleetKey::from_bytes(b"codac coop scenario fleet key").unwrap();
    let mut links: Vec<ZenohTransport> = fleet
        .iter()
        .zip(&peers)
        .map(|(e, p)| {
            let nbrs: Vec<u32> = e.neighbours().iter().map(|n| n.id).collect();
            ZenohTransport::open(p, fleet_id.clone(), e.id(), key.clone(), Some(&nbrs)).unwrap()
        })
        .collect();
    let out = run_actors(
        &mut fleet,
        links.iter_mut().collect(),
        opts().max_rounds,
        ids.len() as u32,
        Duration::from_secs(30),
    )
    .unwrap();
    assert_eq!(out.rounds, sync.outcome.rounds, "{what}: rounds");
    assert!(!out.truncated, "{what}");
    for (a, s) in fleet.iter().zip(&sync.drones) {
        assert_eq!(
            a.domain.paving.boxes(),
            s.domain.paving.boxes(),
            "{what}: drone {} differs from solve_epoch",
            a.id()
        );
        for (x, y) in a.domain.hull3().iter().zip(s.domain.hull3()) {
            assert!((x.inf() - y.inf()).abs() <= 1e-9 && (x.sup() - y.sup()).abs() <= 1e-9);
        }
    }
    for l in &links {
        let (n, t) = (l.rejections(), l.traffic());
        eprintln!("{what}: drone {}: {t:?}, {n:?}", l.id());
        assert_eq!(
            n.rejected(),
            0,
            "{what}: drone {}: honest frames rejected",
            l.id()
        );
        assert!(n.accepted > 0 && t.sent > 0, "{what}: drone {}", l.id());
        assert_eq!((t.overflow, t.bad_key, t.publish_errors), (0, 0, 0));
    }
    eprintln!(
        "{what}: {} rounds, {} protocol messages, {} frames / {} bytes on the wire",
        out.rounds,
        out.messages,
        links.iter().map(|l| l.traffic().sent).sum::<u64>(),
        links.iter().map(|l| l.traffic().sent_bytes).sum::<u64>()
    );
}

#[test]
fn four_zenoh_peers_in_a_full_mesh_reach_solve_epochs_boxes() {
    actors_match_solve_epoch(support::mesh(4), "mesh");
}

/// Drones 1–3 connect to drone 0 only; gossip scouting tells them about each other (Zenoh
/// peers do not relay), which is how a launcher can start a fleet knowing one endpoint.
#[test]
fn four_zenoh_peers_in_a_star_with_gossip_reach_solve_epochs_boxes() {
    let ports = support::free_ports(4);
    let ep = |p: u16| format!("tcp/127.0.0.1:{p}");
    let peers = (0..4)
        .map(|k| PeerConfig {
            listen: vec![ep(ports[k])],
            connect: if k == 0 { vec![] } else { vec![ep(ports[0])] },
            gossip: true,
            ..Default::default()
        })
        .collect();
    actors_match_solve_epoch(peers, "star + gossip");
}
