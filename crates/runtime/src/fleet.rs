//! A whole fleet: one node process per drone over Zenoh on 127.0.0.1 (or one thread per drone
//! over the in-process bus), gathered into one result.

use crate::input::{EpochInput, Input, epochs_of};
use crate::net::NetOptions;
use crate::node::{KEY_ENV, NodeOptions};
use crate::part::{NetReport, NodeEpoch, NodePart, read_part};
use crate::view::{drone_result, own_estimator};
use anyhow::{Context, Result, bail};
use rand::RngCore;
use serde::{Deserialize, Serialize};
use setloc_coop::{ChannelBus, CoopOptions, Faults, Lossy, ProtocolConfig, run_protocol};
use setloc_model::{ResultFile, Scenario};
use setloc_zenoh::PeerConfig;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// How the drones of a fleet talk.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FleetTransport {
    /// One process per drone, Zenoh peers on 127.0.0.1.
    Zenoh,
    /// One thread per drone, in-process channels.
    Local,
}

impl FleetTransport {
    /// Its name in the report.
    pub fn name(self) -> &'static str {
        match self {
            FleetTransport::Zenoh => "zenoh",
            FleetTransport::Local => "local",
        }
    }
}

/// Everything a fleet runs with.
#[derive(Clone, Debug)]
pub struct FleetOptions {
    /// Processes over Zenoh or threads over the in-process bus.
    pub transport: FleetTransport,
    /// The input file.
    pub input: Input,
    /// Solver and cooperation settings, the same for every node.
    pub coop: CoopOptions,
    /// Protocol timing and fault injection, the same for every node.
    pub net: NetOptions,
    /// Fleet name.
    pub fleet: String,
    /// File holding the fleet key; otherwise [`KEY_ENV`], otherwise a fresh random key for
    /// this run (handed to the nodes in their environment, never on a command line or in a
    /// file).
    pub key_file: Option<PathBuf>,
    /// Give up (and stop every node) after this long.
    pub timeout: Duration,
    /// Also publish every drone's estimate for ROS 2 tools on this ROS domain id (Zenoh).
    pub ros2: Option<u32>,
    /// Endpoints every node also connects to (e.g. a router; Zenoh).
    pub connect: Vec<String>,
    /// Fault injection (tests): node `.0` exits abruptly after publishing round `.1`.
    pub fail_node: Option<(u32, u32)>,
    /// The `setloc` executable the nodes run as (`setloc node --options FILE`).
    pub exe: PathBuf,
    /// The nodes report nothing per epoch.
    pub quiet: bool,
}

/// What a fleet run gathered.
#[derive(Debug)]
pub struct FleetRun {
    /// The input's epochs.
    pub epochs: Vec<EpochInput>,
    /// Every drone of any epoch, in first-seen order.
    pub ids: Vec<u32>,
    /// The parts of the drones that finished (a drone told to fail has none).
    pub parts: Vec<NodePart>,
    /// Wall time of the run (ms).
    pub wall_ms: f64,
    /// The settings it ran with.
    pub transport: FleetTransport,
    /// The node told to fail, and after which round.
    pub fail_node: Option<(u32, u32)>,
    eps: f64,
}

/// The nodes launched; every one still running is killed when this goes (error, panic, end).
struct Children(Vec<(u32, Child)>);

impl Drop for Children {
    fn drop(&mut self) {
        for (_, c) in &mut self.0 {
            if matches!(c.try_wait(), Ok(None)) {
                let _ = c.kill();
            }
            let _ = c.wait();
        }
    }
}

/// A directory removed with everything in it when this goes.
struct TempDir(PathBuf);

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs the fleet to the end of its input.
pub fn run_fleet(o: &FleetOptions) -> Result<FleetRun> {
    let epochs = epochs_of(&o.input)?;
    o.net.protocol(epochs[0].1.drones.len(), &o.coop)?;
    let mut ids: Vec<u32> = Vec::new();
    for (_, s, _) in &epochs {
        for d in &s.drones {
            if !ids.contains(&d.id) {
                ids.push(d.id);
            }
        }
    }
    if let Some((id, _)) = o.fail_node
        && !ids.contains(&id)
    {
        bail!("--fail-node {id}: no drone with this id");
    }
    if !o.connect.is_empty() {
        // Checked here, once, rather than as the first node's failure.
        let peer = PeerConfig {
            connect: o.connect.clone(),
            ..Default::default()
        };
        peer.to_zenoh().context("--connect")?;
    }
    let start = Instant::now();
    let parts = match o.transport {
        FleetTransport::Zenoh => over_zenoh(o, &ids, |p, id| {
            let part = read_part(p, id)?;
            let want = o.net.protocol.name();
            if part.protocol != want {
                bail!(
                    "node {id}: {}: protocol {:?}, the fleet runs {want:?}",
                    p.display(),
                    part.protocol
                );
            }
            Ok(part)
        })?,
        FleetTransport::Local if o.fail_node.is_some() => {
            bail!("--fail-node needs --transport zenoh")
        }
        FleetTransport::Local => {
            // The threads share no Zenoh session to publish on or connect from.
            if let Some(domain) = o.ros2 {
                bail!("--ros2 {domain}: needs --transport zenoh (threads have no Zenoh session)");
            }
            if !o.connect.is_empty() {
                bail!("--connect: needs --transport zenoh (threads have no Zenoh session)");
            }
            local(o, &epochs, &ids)?
        }
    };
    Ok(FleetRun {
        epochs,
        ids,
        parts,
        wall_ms: start.elapsed().as_secs_f64() * 1e3,
        transport: o.transport,
        fail_node: o.fail_node,
        eps: o.coop.solve.eps,
    })
}

/// The drones' parts from `setloc node` processes over Zenoh, each read by `read`; a drone
/// whose node was told to fail has none.
pub(crate) fn over_zenoh<P>(
    o: &FleetOptions,
    ids: &[u32],
    read: impl Fn(&Path, u32) -> Result<P>,
) -> Result<Vec<P>> {
    let dir = TempDir(std::env::temp_dir().join(format!(
        "setloc-fleet-{}-{}",
        std::process::id(),
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos())
    )));
    std::fs::create_dir_all(&dir.0).with_context(|| format!("creating {}", dir.0.display()))?;
    // A fresh key for this run unless one is given; it reaches the nodes in their environment.
    let fresh_key = (o.key_file.is_none() && std::env::var_os(KEY_ENV).is_none()).then(|| {
        let mut k = [0u8; 32];
        rand::rng().fill_bytes(&mut k);
        k.iter().map(|b| format!("{b:02x}")).collect::<String>()
    });
    let ports = setloc_zenoh::free_ports(ids.len()).context("choosing free ports on 127.0.0.1")?;
    let ep = |p: u16| format!("tcp/127.0.0.1:{p}");
    let mut children = Children(Vec::new());
    for (k, &id) in ids.iter().enumerate() {
        // A full mesh: each node connects to those before it, and to the extra endpoints.
        let node = NodeOptions {
            id,
            input: o.input.clone(),
            listen: ep(ports[k]),
            connect: o
                .connect
                .iter()
                .cloned()
                .chain(ports[..k].iter().map(|&p| ep(p)))
                .collect(),
            fleet: o.fleet.clone(),
            key_file: o.key_file.clone(),
            out: dir.0.join(format!("{id}.json")),
            ros2: o.ros2,
            coop: o.coop.clone(),
            net: o.net,
            stdin_lifeline: true,
            quiet: o.quiet,
            exit_after_round: o.fail_node.filter(|f| f.0 == id).map(|f| f.1),
        };
        let opts = dir.0.join(format!("{id}.options.json"));
        node.write(&opts)?;
        let mut c = Command::new(&o.exe);
        c.arg("node")
            .arg("--options")
            .arg(&opts)
            .stdin(Stdio::piped())
            .stdout(Stdio::null());
        if let Some(key) = &fresh_key {
            c.env(KEY_ENV, key);
        }
        let child = c
            .spawn()
            .with_context(|| format!("starting node {id} ({})", o.exe.display()))?;
        children.0.push((id, child));
    }
    let start = Instant::now();
    let mut done = vec![false; ids.len()];
    while !done.iter().all(|&d| d) {
        for (k, (id, c)) in children.0.iter_mut().enumerate() {
            if done[k] {
                continue;
            }
            if let Some(st) = c.try_wait().context("waiting for the nodes")? {
                done[k] = true;
                let injected = o.fail_node.is_some_and(|f| f.0 == *id);
                if !st.success() && !injected {
                    bail!("node {id} failed ({st}); the other nodes were stopped");
                }
            }
        }
        if start.elapsed() > o.timeout {
            bail!(
                "the fleet did not finish within --timeout-s {}",
                o.timeout.as_secs()
            );
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let mut parts = Vec::new();
    for &id in ids {
        if o.fail_node.is_some_and(|f| f.0 == id) {
            continue;
        }
        parts.push(read(&dir.0.join(format!("{id}.json")), id)?);
    }
    Ok(parts)
}

/// The drones' parts from threads over the in-process bus (same protocol, same own views).
fn local(o: &FleetOptions, epochs: &[EpochInput], ids: &[u32]) -> Result<Vec<NodePart>> {
    let opts = &o.coop;
    let cfg = o.net.protocol(ids.len(), opts)?;
    let mut parts: Vec<NodePart> = ids
        .iter()
        .map(|&id| NodePart::new(id, opts.solve.eps, cfg.mode))
        .collect();
    for (k, (t, scn, offsets)) in epochs.iter().enumerate() {
        let mut fleet = scn
            .drones
            .iter()
            .zip(offsets)
            .map(|(d, &off)| own_estimator(scn, d.id, opts, off))
            .collect::<Result<Vec<_>>>()?;
        let eids: Vec<u32> = fleet.iter().map(|e| e.id()).collect();
        let nbrs: Vec<Vec<u32>> = fleet
            .iter()
            .map(|e| e.neighbours().iter().map(|n| n.id).collect())
            .collect();
        let mut bus: Vec<_> = ChannelBus::fleet(&eids, &nbrs, Faults::NONE)
            .into_iter()
            .enumerate()
            .map(|(j, b)| Lossy::new(b, o.net.drop, ((k as u64) << 32) | j as u64))
            .collect();
        let cfg = ProtocolConfig {
            diameter: ProtocolConfig::hop_diameter(&eids, &nbrs),
            ..cfg
        };
        let reports = run_protocol(&mut fleet, bus.iter_mut().collect(), *t, &cfg)
            .with_context(|| format!("cooperation at t = {t}"))?;
        for ((e, r), b) in fleet.into_iter().zip(reports).zip(&bus) {
            let id = e.id();
            let net = NetReport {
                dropped: b.dropped(),
                ..NetReport::of(&r, e.domain.solve_ms)
            };
            let part = parts
                .iter_mut()
                .find(|p| p.id == id)
                .expect("every drone has a part");
            part.epochs.push(NodeEpoch {
                t: *t,
                rounds: r.rounds,
                drone: drone_result(e, opts.solve.eps),
                net,
            });
        }
    }
    Ok(parts)
}

#[derive(Serialize)]
struct FleetResult {
    schema: &'static str,
    epochs: Vec<EpochEntry>,
}

#[derive(Serialize)]
struct EpochEntry {
    t: f64,
    result: ResultFile,
}

#[derive(Serialize)]
struct Report<'a> {
    schema: &'static str,
    transport: &'static str,
    protocol: &'a str,
    drones: Vec<DroneReport<'a>>,
}

#[derive(Serialize)]
struct DroneReport<'a> {
    id: u32,
    epochs: Vec<EpochNet<'a>>,
}

#[derive(Serialize)]
struct EpochNet<'a> {
    t: f64,
    #[serde(flatten)]
    net: &'a NetReport,
}

impl FleetRun {
    /// The result of every epoch, with its time: the parts' drones in input order.
    pub fn results(&self) -> Vec<(f64, ResultFile)> {
        self.epochs
            .iter()
            .map(|(t, scn, _)| (*t, gather(scn, *t, &self.parts, self.eps)))
            .collect()
    }

    /// Writes the result: setloc-result/1 for a scenario (`single`), one per epoch
    /// (setloc-fleet-result/1) for a dataset.
    pub fn write_result(
        &self,
        results: &[(f64, ResultFile)],
        single: bool,
        p: &Path,
    ) -> Result<()> {
        if single {
            return Ok(results[0].1.write(p)?);
        }
        let f = FleetResult {
            schema: "setloc-fleet-result/1",
            epochs: results
                .iter()
                .map(|(t, r)| EpochEntry {
                    t: *t,
                    result: r.clone(),
                })
                .collect(),
        };
        let json = serde_json::to_string_pretty(&f).context("encoding the result")?;
        std::fs::write(p, json).with_context(|| format!("writing {}", p.display()))
    }

    /// Writes every drone's per-epoch network report (setloc-fleet-report/1).
    pub fn write_report(&self, protocol: &str, p: &Path) -> Result<()> {
        let r = Report {
            schema: "setloc-fleet-report/1",
            transport: self.transport.name(),
            protocol,
            drones: self
                .parts
                .iter()
                .map(|p| DroneReport {
                    id: p.id,
                    epochs: p
                        .epochs
                        .iter()
                        .map(|e| EpochNet {
                            t: e.t,
                            net: &e.net,
                        })
                        .collect(),
                })
                .collect(),
        };
        let json = serde_json::to_string_pretty(&r).context("encoding the report")?;
        std::fs::write(p, json).with_context(|| format!("writing {}", p.display()))
    }

    /// The per-epoch summary the command prints.
    pub fn summary(&self) -> String {
        let mut s = format!(
            "fleet of {} drones, {} epoch(s), {:.0} ms wall\n",
            self.ids.len(),
            self.epochs.len(),
            self.wall_ms
        );
        s += "     t  rounds  messages  resent   bytes sent  latency ms (max)  rejected  missing\n";
        for (t, _, _) in &self.epochs {
            let es: Vec<(u32, &NodeEpoch)> = self
                .parts
                .iter()
                .filter_map(|p| Some((p.id, p.epochs.iter().find(|e| e.t == *t)?)))
                .collect();
            let sum =
                |f: &dyn Fn(&NetReport) -> u64| es.iter().map(|(_, e)| f(&e.net)).sum::<u64>();
            let mut missing: Vec<String> = es
                .iter()
                .filter(|(_, e)| !e.net.missing_neighbours.is_empty())
                .map(|(id, e)| format!("{id}:{:?}", e.net.missing_neighbours))
                .collect();
            if missing.is_empty() {
                missing.push("-".into());
            }
            s += &format!(
                "{t:>6.2}  {:>6}  {:>8}  {:>6}  {:>11}  {:>16.2}  {:>8}  {}\n",
                es.iter().map(|(_, e)| e.rounds).max().unwrap_or(0),
                sum(&|n| n.published as u64),
                sum(&|n| n.resent as u64),
                sum(&|n| n.bytes_sent),
                es.iter().map(|(_, e)| e.net.latency_ms).fold(0.0, f64::max),
                sum(&|n| n.rejected),
                missing.join(" ")
            );
        }
        if let Some((id, round)) = self.fail_node {
            s += &format!("node {id}: no result (told to exit after round {round})\n");
        }
        s
    }
}

/// The result of the epoch at `t`: the parts' drones in scenario order.
fn gather(scn: &Scenario, t: f64, parts: &[NodePart], eps: f64) -> ResultFile {
    let entries: Vec<&NodeEpoch> = scn
        .drones
        .iter()
        .filter_map(|d| {
            parts
                .iter()
                .find(|p| p.id == d.id)?
                .epochs
                .iter()
                .find(|e| e.t == t)
        })
        .collect();
    let mut r = ResultFile::new(eps, entries.iter().map(|e| e.rounds).max().unwrap_or(0));
    r.total_ms = entries
        .iter()
        .map(|e| e.net.solve_ms + e.net.latency_ms)
        .fold(0.0, f64::max);
    r.drones = entries.iter().map(|e| e.drone.clone()).collect();
    r
}
