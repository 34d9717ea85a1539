//! One drone as its own process: own solve from its own measurements, cooperation over Zenoh
//! with the protocol of its options (rounds or eager, [`setloc_coop::ProtocolMode`]), its part
//! of the result.

use crate::input::{Input, epochs_of};
use crate::net::NetOptions;
use crate::part::{NetReport, NodeEpoch, NodePart};
use crate::view::{drone_result, own_estimator, own_view};
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use setloc_coop::{
    AnyProtocol, CoopOptions, Estimator, Lossy, PositionMsg, ProtocolConfig, Transport, drive,
};
use setloc_wire::{FleetId, FleetKey};
use setloc_zenoh::setloc_ros2::PoseBox;
use setloc_zenoh::{PeerConfig, Ros2Publisher, ZenohTransport};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The environment variable a node reads the fleet key from when no key file is given.
pub const KEY_ENV: &str = "SETLOC_FLEET_KEY";

/// Everything a node runs with. `setloc fleet` writes one per node and starts
/// `setloc node --options FILE`; the key itself never goes in it (a key file's path may).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NodeOptions {
    /// This drone's id (as in the input).
    pub id: u32,
    /// The input file.
    pub input: Input,
    /// Endpoint to listen on, e.g. `tcp/127.0.0.1:7447`.
    pub listen: String,
    /// Endpoints of other drones (or a router) to connect to.
    pub connect: Vec<String>,
    /// Fleet name (key expressions `setloc/<fleet>/<id>/box`).
    pub fleet: String,
    /// File holding the fleet key; `None`: the environment variable [`KEY_ENV`].
    pub key_file: Option<PathBuf>,
    /// Where to write this drone's part of the result.
    pub out: PathBuf,
    /// Also publish each epoch's result for ROS 2 tools on this ROS domain id.
    pub ros2: Option<u32>,
    /// Solver and cooperation settings.
    pub coop: CoopOptions,
    /// Protocol timing and fault injection.
    pub net: NetOptions,
    /// Exit when standard input closes (a launched node never outlives its launcher).
    pub stdin_lifeline: bool,
    /// No per-epoch report on standard error.
    #[serde(default)]
    pub quiet: bool,
    /// Fault injection (tests): exit abruptly, writing nothing, right after publishing the
    /// box of this round (eager protocol: this sequence number) of the first epoch.
    pub exit_after_round: Option<u32>,
}

impl NodeOptions {
    /// Reads options written by [`NodeOptions::write`].
    pub fn read(p: &Path) -> Result<NodeOptions> {
        let text =
            std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
        serde_json::from_str(&text)
            .with_context(|| format!("{}: not the options of a node", p.display()))
    }

    /// Writes the options as JSON.
    pub fn write(&self, p: &Path) -> Result<()> {
        let json = serde_json::to_string_pretty(self).context("encoding the node options")?;
        std::fs::write(p, json).with_context(|| format!("writing {}", p.display()))
    }
}

/// Node `o.id`'s link, hearing the drones `hear`: fleet name and key checked, the launcher's
/// lifeline watched, a Zenoh peer on `o.listen` and `o.connect` with gossip on (a ROS 2 peer
/// behind a router hears nothing from a peer without it), multicast scouting off.
pub(crate) fn open_link(o: &NodeOptions, hear: &[u32]) -> Result<ZenohTransport> {
    let fleet = FleetId::new(&o.fleet).with_context(|| format!("--fleet {:?}", o.fleet))?;
    let key = match &o.key_file {
        Some(f) => FleetKey::from_file(f)?,
        None => FleetKey::from_env(KEY_ENV)?,
    };
    if o.stdin_lifeline {
        std::thread::spawn(|| {
            // Nothing is ever written to us: read returns at end of file, when the launcher
            // is gone.
            let _ = std::io::copy(&mut std::io::stdin(), &mut std::io::sink());
            std::process::exit(4);
        });
    }
    let peer = PeerConfig {
        listen: vec![o.listen.clone()],
        connect: o.connect.clone(),
        gossip: true,
        ..Default::default()
    };
    Ok(ZenohTransport::open(&peer, fleet, o.id, key, Some(hear))?)
}

/// Fault injection: the process ends right after publishing a box of round `round`.
struct ExitAfter<'a> {
    inner: &'a mut dyn Transport,
    round: u32,
}

impl Transport for ExitAfter<'_> {
    fn publish(&mut self, m: &PositionMsg) {
        self.inner.publish(m);
        if m.round >= self.round {
            eprintln!(
                "node {}: exiting after round {} (injected)",
                m.from, m.round
            );
            std::process::exit(3);
        }
    }

    fn drain(&mut self, out: &mut Vec<PositionMsg>) {
        self.inner.drain(out)
    }
}

/// Runs one node to the end of its input and writes its part file (`o.out`): epochs of a
/// scenario or dataset, or a recording tracked over time ([`crate::run_recording_node`]).
pub fn run_node(o: &NodeOptions) -> Result<()> {
    if let Input::Recording(dir) = &o.input {
        crate::recording::run_recording_node(o, dir)?;
        return Ok(());
    }
    run_epochs(o).map(|_| ())
}

fn run_epochs(o: &NodeOptions) -> Result<NodePart> {
    let opts = &o.coop;
    let epochs = epochs_of(&o.input)?;
    let cfg = o.net.protocol(epochs[0].1.drones.len(), opts)?;
    // Neighbours over the whole run: every drone this one has a range with in some epoch.
    let mut hear: Vec<u32> = epochs
        .iter()
        .filter_map(|(_, s, _)| own_view(s, o.id))
        .flat_map(|(_, n)| n.into_iter().map(|n| n.id))
        .collect();
    hear.sort_unstable();
    hear.dedup();
    let link = open_link(o, &hear)?;
    let mut ros = match o.ros2 {
        Some(domain) => Some(
            Ros2Publisher::new(
                link.session(),
                domain,
                "/setloc",
                &format!("drone_{}", o.id),
                "world",
            )
            .with_context(|| format!("--ros2 {domain}"))?,
        ),
        None => None,
    };
    let mut link = Lossy::new(link, o.net.drop, 0x5e7_10c ^ u64::from(o.id));
    let mut part = NodePart::new(o.id, opts.solve.eps, cfg.mode);
    for (k, (t, scn, offsets)) in epochs.iter().enumerate() {
        let Some(index) = scn.drones.iter().position(|d| d.id == o.id) else {
            continue;
        };
        let mut est = own_estimator(scn, o.id, opts, offsets[index])?;
        let solve_ms = est.domain.solve_ms;
        // Every node reads the same file, so all agree on the graph's hop diameter, which
        // ends the epoch as soon as no box can move any more (the fleet size also bounds it,
        // but costs that many idle rounds). Row `index` is this drone's own neighbours, as
        // `own_view` gave them to the estimator.
        let ids: Vec<u32> = scn.drones.iter().map(|d| d.id).collect();
        let hears: Vec<Vec<u32>> = setloc_coop::neighbours_of(scn)
            .iter()
            .map(|n| n.iter().map(|n| n.id).collect())
            .collect();
        let cfg = ProtocolConfig {
            diameter: ProtocolConfig::hop_diameter(&ids, &hears),
            ..cfg
        };
        let mut proto = AnyProtocol::new(o.id, &hears[index], *t, cfg);
        let (traffic, counts, lost) = (
            link.inner().traffic(),
            link.inner().rejections(),
            link.dropped(),
        );
        // The wrapper is rebuilt per epoch for the injected exit; the link itself persists.
        link.inner_mut().set_time(*t);
        let start = Instant::now();
        match o.exit_after_round.filter(|_| k == 0) {
            Some(round) => {
                let mut t = ExitAfter {
                    inner: &mut link,
                    round,
                };
                drive(&mut est, &mut t, &mut proto, start)
            }
            None => drive(&mut est, &mut link, &mut proto, start),
        }
        .with_context(|| format!("drone {}: cooperation at t = {t}", o.id))?;
        let report = proto.into_report();
        let (tr, c) = (link.inner().traffic(), link.inner().rejections());
        let net = NetReport {
            dropped: link.dropped() - lost,
            frames_sent: tr.sent - traffic.sent,
            bytes_sent: tr.sent_bytes - traffic.sent_bytes,
            frames_received: tr.received - traffic.received,
            bytes_received: tr.received_bytes - traffic.received_bytes,
            rejected: c.rejected() - counts.rejected(),
            spoofed: c.spoofed - counts.spoofed,
            ..NetReport::of(&report, solve_ms)
        };
        if !o.quiet {
            eprintln!(
                "node {} t={t}: {} rounds, {} msgs ({} resent), {} B sent, {:.1} ms{}",
                o.id,
                report.rounds,
                net.published,
                net.resent,
                net.bytes_sent,
                net.latency_ms,
                if net.missing_neighbours.is_empty() {
                    String::new()
                } else {
                    format!(", missing neighbours {:?}", net.missing_neighbours)
                }
            );
        }
        if let Some(ros) = ros.as_mut() {
            publish_ros2(ros, *t, &est).with_context(|| format!("--ros2: epoch t = {t}"))?;
        }
        part.epochs.push(NodeEpoch {
            t: *t,
            drone: drone_result(est, opts.solve.eps),
            rounds: report.rounds,
            net,
        });
    }
    part.write(&o.out)?;
    Ok(part)
}

/// Publishes a drone's domain for ROS 2 tools: the position hull and yaw as the pose, each box
/// of the subpaving (x, y with the domain's z) as a cube. An empty domain publishes nothing.
fn publish_ros2(ros: &mut Ros2Publisher, t: f64, est: &Estimator) -> Result<()> {
    let paving = &est.domain.paving;
    if paving.boxes().is_empty() {
        return Ok(());
    }
    let z = est.domain.z;
    let boxes: Vec<_> = paving.iter().map(|b| [b[0], b[1], z]).collect();
    let pose = PoseBox {
        position: est.position(),
        yaw: paving.hull()[2],
    };
    ros.publish(t, &pose, &boxes)?;
    Ok(())
}
