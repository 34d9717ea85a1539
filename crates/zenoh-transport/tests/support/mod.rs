//! Loopback fleets for the integration tests: free ports on 127.0.0.1, a full mesh of peers.

#![allow(dead_code)] // each test binary uses part of it

use setloc_zenoh::PeerConfig;
use std::time::{Duration, Instant};

/// `n` TCP ports free on 127.0.0.1 right now ([`setloc_zenoh::free_ports`]).
pub fn free_ports(n: usize) -> Vec<u16> {
    setloc_zenoh::free_ports(n).expect("free ports on 127.0.0.1")
}

/// A full mesh of `n` peers on loopback ([`setloc_zenoh::loopback_mesh`]).
pub fn mesh(n: usize) -> Vec<PeerConfig> {
    setloc_zenoh::loopback_mesh(n).expect("free ports on 127.0.0.1")
}

/// Polls `cond` every millisecond until it holds; panics with `what` after `limit`.
pub fn until(limit: Duration, what: &str, mut cond: impl FnMut() -> bool) {
    let start = Instant::now();
    while !cond() {
        assert!(start.elapsed() < limit, "timed out after {limit:?}: {what}");
        std::thread::sleep(Duration::from_millis(1));
    }
}
