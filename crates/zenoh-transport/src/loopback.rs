//! Loopback fleets: free TCP ports on 127.0.0.1 and a full mesh of peers on them, for the
//! launcher, the tests, the bench and the examples (never any other address).

use crate::PeerConfig;
use std::net::TcpListener;

/// `n` TCP ports free on 127.0.0.1 now: bound together to port 0, read, released. Zenoh
/// cannot report the port it picked for `:0`, and the other peers must know it to connect.
pub fn free_ports(n: usize) -> std::io::Result<Vec<u16>> {
    let held: Vec<TcpListener> = (0..n)
        .map(|_| TcpListener::bind("127.0.0.1:0"))
        .collect::<Result<_, _>>()?;
    held.iter().map(|l| Ok(l.local_addr()?.port())).collect()
}

/// Peer configs of `n` drones on loopback: drone k listens on a free port and connects to
/// every drone before it (a full mesh once all are up). Gossip off: the mesh is explicit.
pub fn loopback_mesh(n: usize) -> std::io::Result<Vec<PeerConfig>> {
    let ports = free_ports(n)?;
    let ep = |p: u16| format!("tcp/127.0.0.1:{p}");
    Ok((0..n)
        .map(|k| PeerConfig {
            listen: vec![ep(ports[k])],
            connect: ports[..k].iter().map(|&p| ep(p)).collect(),
            gossip: false,
            ..Default::default()
        })
        .collect())
}
