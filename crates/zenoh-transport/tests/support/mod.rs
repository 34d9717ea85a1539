//! Loopback fleets for the integration tests: free ports on 127.0.0.1, a full mesh of peers.

#![allow(dead_code)] // each test binary uses part of it

use setloc_zenoh::PeerConfig;
use std::net::TcpListener;
use std::time::{Duration, Instant};

/// `n` TCP ports free on 127.0.0.1 right now (bound to port 0, read, released). Zenoh cannot
/// report the port it picked for `:0`, and the others must know it to connect.
pub fn free_ports(n: usize) -> Vec<u16> {
    let listeners: Vec<TcpListener> = (0..n)
        .map(|_| TcpListener::bind("127.0.0.1:0").expect("bind 127.0.0.1:0"))
        .collect();
    listeners
        .iter()
        .map(|l| l.local_addr().unwrap().port())
        .collect()
}

/// Peer configs of `n` drones on loopback: drone k listens on its port and connects to every
/// drone before it (a full mesh once all are up). Gossip off: the mesh is explicit.
pub fn mesh(n: usize) -> Vec<PeerConfig> {
    let ports = free_ports(n);
    let ep = |p: u16| format!("tcp/127.0.0.1:{p}");
    (0..n)
        .map(|k| PeerConfig {
            listen: vec![ep(ports[k])],
            connect: ports[..k].iter().map(|&p| ep(p)).collect(),
            gossip: false,
            ..Default::default()
        })
        .collect()
}

/// Polls `cond` every millisecond until it holds; panics with `what` after `limit`.
pub fn until(limit: Duration, what: &str, mut cond: impl FnMut() -> bool) {
    let start = Instant::now();
    while !cond() {
        assert!(start.elapsed() < limit, "timed out after {limit:?}: {what}");
        std::thread::sleep(Duration::from_millis(1));
    }
}
