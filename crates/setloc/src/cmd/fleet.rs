//! `setloc fleet`: a whole fleet, one `setloc node` process per drone over Zenoh on
//! 127.0.0.1 (or in-process threads over the channel bus), gathered into one result.

use super::node::{self, Input, KEY_ENV, NetArgs, NetReport, NodeEpoch, NodePart};
use super::{Outcome, coop_options};
use crate::cli::SolverArgs;
use anyhow::{Context, Result, bail};
use clap::ValueEnum;
use rand::RngCore;
use serde::Serialize;
use setloc_coop::{ChannelBus, Faults, Lossy, ProtocolConfig, run_protocol};
use setloc_model::{DomainStatus, ResultFile, Scenario};
use setloc_zenoh::PeerConfig;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// `setloc fleet`.
#[derive(Debug, clap::Args)]
pub struct FleetArgs {
    /// `zenoh`: one `setloc node` process per drone, over Zenoh on 127.0.0.1; `local`: one
    /// thread per drone in this process, over the in-process bus.
    #[arg(long, value_enum, default_value_t = FleetTransport::Zenoh)]
    pub transport: FleetTransport,
    #[command(flatten)]
    pub input: Input,
    #[command(flatten)]
    pub solver: SolverArgs,
    #[command(flatten)]
    pub net: NetArgs,
    /// Fleet name (key expressions setloc/<fleet>/<id>/box).
    #[arg(long, value_name = "NAME", default_value = "setloc")]
    pub fleet: String,
    /// File holding the fleet key; otherwise SETLOC_FLEET_KEY, otherwise a fresh random key
    /// for this run (handed to the nodes in their environment, never on a command line).
    #[arg(long, value_name = "F")]
    pub key_file: Option<PathBuf>,
    /// Result file: setloc-result/1 for a scenario, one per epoch (setloc-fleet-result/1)
    /// for a dataset.
    #[arg(long, value_name = "RESULT.json")]
    pub out: PathBuf,
    /// Also write every drone's per-epoch network report (messages, bytes, latency) here.
    #[arg(long, value_name = "FILE")]
    pub report: Option<PathBuf>,
    /// Give up (and stop every node) after this long (s).
    #[arg(long, value_name = "S", default_value_t = 300)]
    pub timeout_s: u64,
    /// Also publish every drone's estimate for ROS 2 tools over rmw_zenoh on this ROS domain
    /// id, as `setloc node --ros2` does (zenoh transport only; docs/ros2.md).
    #[arg(long, value_name = "DOMAIN")]
    pub ros2: Option<u32>,
    /// Endpoints every node also connects to, e.g. rmw_zenohd's `tcp/127.0.0.1:7447`, through
    /// which ROS 2 tools see the `--ros2` topics (zenoh transport only).
    #[arg(long, value_name = "ENDPOINT", num_args = 1..)]
    pub connect: Vec<String>,
    /// Fault injection (tests): node ID exits abruptly after publishing round ROUND.
    #[arg(long, hide = true, value_name = "ID:ROUND")]
    pub fail_node: Option<String>,
}

/// How the drones of `setloc fleet` talk.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FleetTransport {
    /// One process per drone, Zenoh peers on 127.0.0.1.
    Zenoh,
    /// One thread per drone, in-process channels.
    Local,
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

/// The solver flags of `s`, as `setloc node` reads them.
fn solver_flags(s: &SolverArgs) -> Vec<String> {
    let name = |v: &dyn Fn() -> Option<clap::builder::PossibleValue>| {
        v().map(|p| p.get_name().to_owned()).unwrap_or_default()
    };
    let mut f = vec![
        "--eps".into(),
        s.eps.to_string(),
        "--method".into(),
        name(&|| s.method.to_possible_value()),
        "--fixpoint".into(),
        s.fixpoint.to_string(),
        "--max-boxes".into(),
        s.max_boxes.to_string(),
    ];
    if s.paper {
        f.push("--paper".into());
    } else {
        f.extend([
            "--max-outliers".into(),
            s.max_outliers.to_string(),
            "--max-faulty-neighbours".into(),
            s.max_faulty_neighbours.to_string(),
            "--max-nlos-ranges".into(),
            s.max_nlos_ranges.to_string(),
        ]);
    }
    if let Some(y) = s.yaw_eps {
        f.extend(["--yaw-eps".into(), y.to_string()]);
    }
    if let Some(p) = s.projection {
        f.extend(["--projection".into(), name(&|| p.to_possible_value())]);
    }
    if s.tight {
        f.push("--tight".into());
    }
    if s.no_lp {
        f.push("--no-lp".into());
    }
    f
}

fn parse_fail(s: &str) -> Result<(u32, u32)> {
    let bad = || format!("--fail-node {s:?}: expected ID:ROUND (two non-negative integers)");
    let (a, b) = s.split_once(':').with_context(bad)?;
    Ok((
        a.trim().parse().with_context(bad)?,
        b.trim().parse().with_context(bad)?,
    ))
}

/// The drones' parts from `setloc node` processes over Zenoh; a drone whose node was told
/// to fail has none.
fn over_zenoh(a: &FleetArgs, ids: &[u32], fail: Option<(u32, u32)>) -> Result<Vec<NodePart>> {
    let dir = TempDir(std::env::temp_dir().join(format!(
        "setloc-fleet-{}-{}",
        std::process::id(),
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos())
    )));
    std::fs::create_dir_all(&dir.0).with_context(|| format!("creating {}", dir.0.display()))?;
    // A fresh key for this run unless one is given; it reaches the nodes in their environment.
    let fresh_key = (a.key_file.is_none() && std::env::var_os(KEY_ENV).is_none()).then(|| {
        let mut k = [0u8; 32];
        rand::rng().fill_bytes(&mut k);
        k.iter().map(|b| format!("{b:02x}")).collect::<String>()
    });
    let exe = std::env::current_exe().context("locating the setloc executable")?;
    let ports = setloc_zenoh::free_ports(ids.len()).context("choosing free ports on 127.0.0.1")?;
    let ep = |p: u16| format!("tcp/127.0.0.1:{p}");
    let (input_flag, input) = match (&a.input.scenario, &a.input.dataset) {
        (Some(s), _) => ("--scenario", s),
        (_, Some(d)) => ("--dataset", d),
        _ => unreachable!("clap requires one input"),
    };
    let mut children = Children(Vec::new());
    for (k, &id) in ids.iter().enumerate() {
        let mut c = Command::new(&exe);
        c.arg("node")
            .args(["--id", &id.to_string(), input_flag])
            .arg(input)
            .args(["--listen", &ep(ports[k])])
            .args(["--fleet", &a.fleet])
            .arg("--out")
            .arg(dir.0.join(format!("{id}.json")))
            .args(solver_flags(&a.solver))
            .args(["--drop", &a.net.drop.to_string()])
            .args(["--silence-ms", &a.net.silence_ms.to_string()])
            .args(["--deadline-ms", &a.net.deadline_ms.to_string()])
            .args(["--protocol", a.net.protocol.mode().name()])
            .arg("--stdin-lifeline")
            .stdin(Stdio::piped())
            .stdout(Stdio::null());
        // A full mesh: each node connects to those before it, and to the extra endpoints.
        let connect: Vec<String> = a
            .connect
            .iter()
            .cloned()
            .chain(ports[..k].iter().map(|&p| ep(p)))
            .collect();
        if !connect.is_empty() {
            c.arg("--connect").args(connect);
        }
        if let Some(domain) = a.ros2 {
            c.args(["--ros2", &domain.to_string()]);
        }
        if let Some(f) = &a.key_file {
            c.arg("--key-file").arg(f);
        }
        if let Some(key) = &fresh_key {
            c.env(KEY_ENV, key);
        }
        if let Some((fid, round)) = fail.filter(|f| f.0 == id) {
            debug_assert_eq!(fid, id);
            c.args(["--exit-after-round", &round.to_string()]);
        }
        let child = c
            .spawn()
            .with_context(|| format!("starting node {id} ({})", exe.display()))?;
        children.0.push((id, child));
    }
    let start = Instant::now();
    let limit = Duration::from_secs(a.timeout_s);
    let mut done = vec![false; ids.len()];
    while !done.iter().all(|&d| d) {
        for (k, (id, c)) in children.0.iter_mut().enumerate() {
            if done[k] {
                continue;
            }
            if let Some(st) = c.try_wait().context("waiting for the nodes")? {
                done[k] = true;
                let injected = fail.is_some_and(|f| f.0 == *id);
                if !st.success() && !injected {
                    bail!("node {id} failed ({st}); the other nodes were stopped");
                }
            }
        }
        if start.elapsed() > limit {
            bail!(
                "the fleet did not finish within --timeout-s {}",
                a.timeout_s
            );
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let mut parts = Vec::new();
    for &id in ids {
        let p = dir.0.join(format!("{id}.json"));
        if fail.is_some_and(|f| f.0 == id) {
            continue;
        }
        let part = read_part(&p, id)?;
        let want = a.net.protocol.mode().name();
        if part.protocol != want {
            bail!(
                "node {id}: {}: protocol {:?}, the fleet runs {want:?}",
                p.display(),
                part.protocol
            );
        }
        parts.push(part);
    }
    Ok(parts)
}

fn read_part(p: &Path, id: u32) -> Result<NodePart> {
    let text = std::fs::read_to_string(p)
        .with_context(|| format!("node {id}: reading {}", p.display()))?;
    let part: NodePart = serde_json::from_str(&text)
        .with_context(|| format!("node {id}: {} is no part file", p.display()))?;
    if part.schema != node::PART_SCHEMA || part.id != id {
        bail!(
            "node {id}: {}: schema {:?}, id {}",
            p.display(),
            part.schema,
            part.id
        );
    }
    Ok(part)
}

/// The drones' parts from threads over the in-process bus (same protocol, same own views).
fn local(a: &FleetArgs, ids: &[u32]) -> Result<Vec<NodePart>> {
    let opts = coop_options(&a.solver, true)?;
    let epochs = node::epochs_of(&a.input)?;
    let cfg = a.net.protocol(ids.len(), &opts)?;
    let mut parts: Vec<NodePart> = ids
        .iter()
        .map(|&id| NodePart {
            schema: node::PART_SCHEMA.into(),
            id,
            eps: opts.solve.eps,
            protocol: cfg.mode.name().into(),
            epochs: Vec::new(),
        })
        .collect();
    for (k, (t, scn, offsets)) in epochs.iter().enumerate() {
        let mut fleet = scn
            .drones
            .iter()
            .zip(offsets)
            .map(|(d, &o)| node::own_estimator(scn, d.id, &opts, o))
            .collect::<Result<Vec<_>>>()?;
        let eids: Vec<u32> = fleet.iter().map(|e| e.id()).collect();
        let nbrs: Vec<Vec<u32>> = fleet
            .iter()
            .map(|e| e.neighbours().iter().map(|n| n.id).collect())
            .collect();
        let mut bus: Vec<_> = ChannelBus::fleet(&eids, &nbrs, Faults::NONE)
            .into_iter()
            .enumerate()
            .map(|(j, b)| Lossy::new(b, a.net.drop, ((k as u64) << 32) | j as u64))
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
                drone: node::drone_result(e, opts.solve.eps),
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
    protocol: &'static str,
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

/// Runs `setloc fleet`.
pub fn run(a: &FleetArgs) -> Result<Outcome> {
    let opts = coop_options(&a.solver, true)?;
    let epochs = node::epochs_of(&a.input)?;
    a.net.protocol(epochs[0].1.drones.len(), &opts)?;
    let fail = a.fail_node.as_deref().map(parse_fail).transpose()?;
    // Every drone of any epoch, in first-seen order.
    let mut ids: Vec<u32> = Vec::new();
    for (_, s, _) in &epochs {
        for d in &s.drones {
            if !ids.contains(&d.id) {
                ids.push(d.id);
            }
        }
    }
    if let Some((id, _)) = fail
        && !ids.contains(&id)
    {
        bail!("--fail-node {id}: no drone with this id");
    }
    if !a.connect.is_empty() {
        // Checked here, once, rather than as the first node's failure.
        let peer = PeerConfig {
            connect: a.connect.clone(),
            ..Default::default()
        };
        peer.to_zenoh().context("--connect")?;
    }
    let start = Instant::now();
    let parts = match a.transport {
        FleetTransport::Zenoh => over_zenoh(a, &ids, fail)?,
        FleetTransport::Local if fail.is_some() => bail!("--fail-node needs --transport zenoh"),
        FleetTransport::Local => {
            // The threads share no Zenoh session to publish on or connect from.
            if let Some(domain) = a.ros2 {
                bail!("--ros2 {domain}: needs --transport zenoh (threads have no Zenoh session)");
            }
            if !a.connect.is_empty() {
                bail!("--connect: needs --transport zenoh (threads have no Zenoh session)");
            }
            local(a, &ids)?
        }
    };
    let wall_ms = start.elapsed().as_secs_f64() * 1e3;
    let results: Vec<(f64, ResultFile)> = epochs
        .iter()
        .map(|(t, scn, _)| (*t, gather(scn, *t, &parts, opts.solve.eps)))
        .collect();
    if a.input.scenario.is_some() {
        results[0].1.write(&a.out)?;
    } else {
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
        std::fs::write(&a.out, json).with_context(|| format!("writing {}", a.out.display()))?;
    }
    if let Some(p) = &a.report {
        let r = Report {
            schema: "setloc-fleet-report/1",
            transport: match a.transport {
                FleetTransport::Zenoh => "zenoh",
                FleetTransport::Local => "local",
            },
            protocol: a.net.protocol.mode().name(),
            drones: parts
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
        std::fs::write(p, json).with_context(|| format!("writing {}", p.display()))?;
    }
    print!("{}", summary(&epochs, &parts, &ids, fail, wall_ms));
    println!("wrote {}", a.out.display());
    let empty = results
        .iter()
        .any(|(_, r)| r.drones.iter().any(|d| d.status == DomainStatus::Empty));
    Ok(if empty {
        Outcome::Inconsistent
    } else {
        Outcome::Solved
    })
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

fn summary(
    epochs: &[node::EpochInput],
    parts: &[NodePart],
    ids: &[u32],
    fail: Option<(u32, u32)>,
    wall_ms: f64,
) -> String {
    let mut s = format!(
        "fleet of {} drones, {} epoch(s), {:.0} ms wall\n",
        ids.len(),
        epochs.len(),
        wall_ms
    );
    s += "     t  rounds  messages  resent   bytes sent  latency ms (max)  rejected  missing\n";
    for (t, _, _) in epochs {
        let es: Vec<(u32, &NodeEpoch)> = parts
            .iter()
            .filter_map(|p| Some((p.id, p.epochs.iter().find(|e| e.t == *t)?)))
            .collect();
        let sum = |f: &dyn Fn(&NetReport) -> u64| es.iter().map(|(_, e)| f(&e.net)).sum::<u64>();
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
    if let Some((id, round)) = fail {
        s += &format!("node {id}: no result (told to exit after round {round})\n");
    }
    s
}
