//! ROS 2 behind a router: a Zenoh router configured as rmw_zenohd runs (gossip on, failover
//! brokering, multicast scouting off, 127.0.0.1 only) and a separate subscribing peer connected
//! to the router alone, as an rmw_zenoh node is; `setloc fleet --ros2 0 --connect ROUTER`. Every
//! drone's pose and cubes and its liveliness tokens must reach the peer (with the nodes' gossip
//! off, the router relayed nothing: 0 samples, 0 tokens, in 3 of 3 runs).

mod common;
use common::*;

use setloc_zenoh::zenoh::Wait;
use setloc_zenoh::{free_ports, zenoh};
use std::collections::BTreeSet;
use std::time::{Duration, Instant};

fn config(pairs: &[(&str, String)]) -> zenoh::Config {
    let mut c = zenoh::Config::default();
    for (k, v) in pairs {
        c.insert_json5(k, v)
            .unwrap_or_else(|e| panic!("{k} = {v}: {e}"));
    }
    c
}

#[test]
fn a_ros2_peer_behind_a_router_receives_every_drones_topics_and_tokens() {
    let port = free_ports(1).unwrap()[0];
    let router_ep = format!("tcp/127.0.0.1:{port}");
    let _router = zenoh::open(config(&[
        ("mode", "\"router\"".into()),
        ("listen/endpoints", format!("[\"{router_ep}\"]")),
        ("scouting/multicast/enabled", "false".into()),
        ("scouting/gossip/enabled", "true".into()),
        ("routing/router/peers_failover_brokering", "true".into()),
    ]))
    .wait()
    .unwrap();
    let peer = zenoh::open(config(&[
        ("mode", "\"peer\"".into()),
        ("connect/endpoints", format!("[\"{router_ep}\"]")),
        ("listen/endpoints", "[\"tcp/127.0.0.1:0\"]".into()),
        ("scouting/multicast/enabled", "false".into()),
    ]))
    .wait()
    .unwrap();
    let data = peer.declare_subscriber("0/setloc/**").wait().unwrap();
    let tokens = peer
        .liveliness()
        .declare_subscriber("@ros2_lv/0/**")
        .wait()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let dir = temp_dir("ros2-router");
    let o = setloc(&[
        "fleet",
        "--scenario",
        s(&testdata("codac/coop_scenario.json")),
        "--eps",
        "0.05",
        "--ros2",
        "0",
        "--connect",
        &router_ep,
        "--out",
        s(&dir.join("r.json")),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (mut keys, mut nodes) = (BTreeSet::new(), BTreeSet::new());
    let until = Instant::now() + Duration::from_secs(5);
    while Instant::now() < until && (keys.len() < 8 || nodes.len() < 4) {
        while let Ok(Some(s)) = data.try_recv() {
            // <domain>/setloc/drone_K/<topic>/<type>/<hash>
            let k = s.key_expr().as_str().to_string();
            let parts: Vec<&str> = k.split('/').collect();
            keys.insert(format!("{}/{}", parts[2], parts[3]));
        }
        while let Ok(Some(s)) = tokens.try_recv() {
            let k = s.key_expr().as_str().to_string();
            if let Some(n) = k.split('/').find(|p| p.starts_with("drone_")) {
                nodes.insert(n.to_string());
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let want: BTreeSet<String> = (0..4)
        .flat_map(|d| [format!("drone_{d}/pose"), format!("drone_{d}/boxes")])
        .collect();
    assert_eq!(keys, want, "topics that reached the peer behind the router");
    assert_eq!(
        nodes.len(),
        4,
        "nodes whose liveliness tokens reached it: {nodes:?}"
    );
}
