//! `setloc node`: one drone of a fleet as its own process — own solve from its own
//! measurements, cooperation over Zenoh with the protocol of `--protocol` (rounds or eager,
//! [`setloc_coop::ProtocolMode`]), its part of the result.

use super::{Outcome, coop_options};
use crate::cli::SolverArgs;
use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};
use setloc_coop::{
    AnyProtocol, CoopOptions, EpochResult, Estimator, FleetOutcome, Lossy, Neighbour, PositionMsg,
    ProtocolConfig, ProtocolMode, ProtocolReport, Transport, drive,
};
use setloc_model::csp::solve_drone;
use setloc_model::{Dataset, DroneResult, Scenario};
use setloc_wire::{FleetId, FleetKey};
use setloc_zenoh::setloc_ros2::PoseBox;
use setloc_zenoh::{PeerConfig, Ros2Publisher, ZenohTransport};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The environment variable a node reads the fleet key from when no `--key-file` is given.
pub const KEY_ENV: &str = "SETLOC_FLEET_KEY";

/// The `schema` of a node's part file.
pub const PART_SCHEMA: &str = "setloc-node-part/1";

/// `setloc node`.
#[derive(Debug, clap::Args)]
pub struct NodeArgs {
    /// This drone's id (as in the scenario or dataset).
    #[arg(long, value_name = "K")]
    pub id: u32,
    #[command(flatten)]
    pub input: Input,
    /// Endpoint to listen on, e.g. tcp/127.0.0.1:7447 (never every interface).
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: String,
    /// Endpoints of other drones to connect to.
    #[arg(long, value_name = "ENDPOINT", num_args = 0..)]
    pub connect: Vec<String>,
    /// Fleet name (key expressions setloc/<fleet>/<id>/box).
    #[arg(long, value_name = "NAME", default_value = "setloc")]
    pub fleet: String,
    /// File holding the fleet key (otherwise the environment variable SETLOC_FLEET_KEY).
    #[arg(long, value_name = "F")]
    pub key_file: Option<PathBuf>,
    /// Write this drone's part of the result here.
    #[arg(long, value_name = "PART.json")]
    pub out: PathBuf,
    /// Also publish each epoch's result for ROS 2 tools over rmw_zenoh, on this ROS domain id:
    /// node /setloc/drone_<K>, topics ~/pose (PoseWithCovarianceStamped) and ~/boxes
    /// (MarkerArray of the subpaving's cubes), frame "world" (docs/ros2.md).
    #[arg(long, value_name = "DOMAIN")]
    pub ros2: Option<u32>,
    #[command(flatten)]
    pub solver: SolverArgs,
    #[command(flatten)]
    pub net: NetArgs,
    /// Exit when standard input closes (set by `setloc fleet`, so that a node never outlives
    /// its launcher, however the launcher ends).
    #[arg(long, hide = true)]
    pub stdin_lifeline: bool,
    /// Fault injection (tests): exit abruptly, writing nothing, right after publishing the box
    /// of this cooperation round (eager protocol: this sequence number) of the first epoch.
    #[arg(long, hide = true, value_name = "ROUND")]
    pub exit_after_round: Option<u32>,
}

/// Where the measurements come from.
#[derive(Debug, Clone, clap::Args)]
#[group(required = true, multiple = false)]
pub struct Input {
    /// Scenario file (interchange format): one epoch.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Dataset file (setloc-dataset/1): every epoch in turn.
    #[arg(long, value_name = "FILE")]
    pub dataset: Option<PathBuf>,
}

/// Protocol timing and fault injection, shared by `node` and `fleet`.
#[derive(Debug, Clone, clap::Args)]
pub struct NetArgs {
    /// Lose this share of the messages each drone sends (fault injection, in [0, 1)).
    #[arg(long, value_name = "P", default_value_t = 0.0)]
    pub drop: f64,
    /// A neighbour heard from, then silent this long while needed, is dropped (ms).
    #[arg(long, value_name = "MS", default_value_t = 2000)]
    pub silence_ms: u64,
    /// An epoch's cooperation ends after this long whatever is missing (ms).
    #[arg(long, value_name = "MS", default_value_t = 60_000)]
    pub deadline_ms: u64,
    /// `rounds`: rounds tagged on every box, the result of `setloc solve` exactly, each drone
    /// waiting for its slowest neighbour every round; `eager`: refine on each arrival, nobody
    /// waits (as guaranteed; the result depends on the arrival order). Every node of a fleet
    /// must use the same.
    #[arg(long, value_enum, default_value_t = ProtocolArg::Rounds)]
    pub protocol: ProtocolArg,
}

/// `--protocol`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ProtocolArg {
    /// Rounds ([`ProtocolMode::Rounds`]).
    Rounds,
    /// Refine on arrival ([`ProtocolMode::Eager`]).
    Eager,
}

impl ProtocolArg {
    /// The protocol mode.
    pub fn mode(self) -> ProtocolMode {
        match self {
            ProtocolArg::Rounds => ProtocolMode::Rounds,
            ProtocolArg::Eager => ProtocolMode::Eager,
        }
    }
}

impl NetArgs {
    /// Checks the values; the protocol configuration for a fleet of `n` drones.
    pub fn protocol(&self, n: usize, opts: &CoopOptions) -> Result<ProtocolConfig> {
        if !(0.0..1.0).contains(&self.drop) {
            bail!("--drop = {}: must be in [0, 1)", self.drop);
        }
        if self.silence_ms == 0 || self.deadline_ms == 0 {
            bail!("--silence-ms and --deadline-ms must be at least 1");
        }
        let deadline = Duration::from_millis(self.deadline_ms);
        Ok(ProtocolConfig {
            max_rounds: opts.max_rounds,
            // The fleet size bounds the diameter of any communication graph on it.
            diameter: n as u32,
            silence: Duration::from_millis(self.silence_ms),
            join: deadline / 2,
            deadline,
            mode: self.protocol.mode(),
            ..Default::default()
        })
    }
}

/// One epoch of one drone, as its part file holds it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct NodeEpoch {
    /// Epoch time (s).
    pub t: f64,
    /// The drone's entry of the result (interchange result format).
    pub drone: DroneResult,
    /// The latest round in which some box moved, as this drone knows it.
    pub rounds: u32,
    /// What the network did in this epoch.
    pub net: NetReport,
}

/// Per epoch: messages, bytes, latency, and what went wrong.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct NetReport {
    /// Distinct protocol messages published.
    pub published: usize,
    /// Re-publications (loss recovery).
    pub resent: usize,
    /// Publications lost on purpose (`--drop`).
    pub dropped: u64,
    /// Frames put on the network, and their bytes.
    pub frames_sent: u64,
    /// Bytes of those frames.
    pub bytes_sent: u64,
    /// Frames received (before verification), and their bytes.
    pub frames_received: u64,
    /// Bytes of those frames.
    pub bytes_received: u64,
    /// Frames rejected by the verifier (no key, replay, spoofed sender, other fleet, malformed).
    pub rejected: u64,
    /// Of these, claiming another drone's id.
    pub spoofed: u64,
    /// Own solve (ms).
    pub solve_ms: f64,
    /// From the start of the cooperation to the own domain final (ms).
    pub latency_ms: f64,
    /// Neighbours dropped as silent while their box was needed.
    pub missing_neighbours: Vec<u32>,
    /// The deadline ended the cooperation.
    pub deadline_hit: bool,
}

impl NetReport {
    /// The report of a protocol run (the traffic fields are the transport's, filled by the
    /// caller).
    pub fn of(r: &ProtocolReport, solve_ms: f64) -> NetReport {
        NetReport {
            published: r.published,
            resent: r.resent,
            solve_ms,
            latency_ms: r.converged_at.as_secs_f64() * 1e3,
            missing_neighbours: r.silent.clone(),
            deadline_hit: r.deadline_hit,
            ..Default::default()
        }
    }
}

/// A node's part file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct NodePart {
    /// Always [`PART_SCHEMA`].
    pub schema: String,
    /// Drone id.
    pub id: u32,
    /// Paver precision used.
    pub eps: f64,
    /// The cooperation protocol (`rounds` or `eager`; absent in older parts: `rounds`).
    #[serde(default = "rounds")]
    pub protocol: String,
    /// One entry per epoch, in time order.
    pub epochs: Vec<NodeEpoch>,
}

fn rounds() -> String {
    ProtocolMode::Rounds.name().into()
}

/// One epoch of the input: time, measurements, the offset a faulty drone adds to the boxes
/// it sends (per drone index; a dataset's `wrong_boxes`).
pub type EpochInput = (f64, Arc<Scenario>, Vec<Option<[f64; 2]>>);

/// The epochs of a scenario or dataset.
pub fn epochs_of(input: &Input) -> Result<Vec<EpochInput>> {
    if let Some(p) = &input.scenario {
        let scn = Scenario::from_path(p)?;
        let n = scn.drones.len();
        return Ok(vec![(0.0, Arc::new(scn), vec![None; n])]);
    }
    let p = input.dataset.as_ref().expect("clap requires one input");
    let ds = Dataset::from_path(p)?;
    if ds.epochs.is_empty() {
        bail!("{}: epochs: the dataset has none", p.display());
    }
    Ok(ds
        .epochs
        .iter()
        .map(|e| {
            let offsets = (0..e.scenario.drones.len())
                .map(|k| e.broadcast_offset(k))
                .collect();
            (e.t, Arc::new(e.scenario.clone()), offsets)
        })
        .collect())
}

/// What drone `id` knows of `scn`: the shared world (camera, room, landmarks, base station),
/// its own measurements, and the ranges it took part in, with the neighbours in the order
/// [`setloc_coop::neighbours_of`] gives them (the order of the contractions). `None` if `id`
/// is no drone of `scn`.
pub fn own_view(scn: &Scenario, id: u32) -> Option<(Arc<Scenario>, Vec<Neighbour>)> {
    let index = scn.drones.iter().position(|d| d.id == id)?;
    let member = |j: u32| scn.drones.iter().any(|d| d.id == j);
    let mut view = scn.clone();
    view.drones = vec![scn.drones[index].clone()];
    view.inter_dist
        .retain(|m| (m.i == id && member(m.j)) || (m.j == id && member(m.i)));
    let nbrs = setloc_coop::neighbours_of(scn).swap_remove(index);
    Some((Arc::new(view), nbrs))
}

/// Drone `id`'s own solve on `scn`, as an estimator ready to cooperate.
pub fn own_estimator(
    scn: &Scenario,
    id: u32,
    opts: &CoopOptions,
    offset: Option<[f64; 2]>,
) -> Result<Estimator> {
    let Some((view, nbrs)) = own_view(scn, id) else {
        bail!("--id {id}: no drone with this id in the input");
    };
    let dom = solve_drone(&view, &view.drones[0], &opts.solve, &[])
        .with_context(|| format!("drone {id}: own solve"))?;
    let mut e = Estimator::new(
        view,
        0,
        dom,
        nbrs,
        opts.method,
        opts.solve.clone(),
        opts.tol,
    )
    .with_faulty_neighbours(opts.max_faulty_neighbours)
    .with_nlos_ranges(opts.max_nlos_ranges);
    e.set_broadcast_offset(offset);
    Ok(e)
}

/// The drone's entry of the interchange result.
pub fn drone_result(e: Estimator, eps: f64) -> DroneResult {
    let r = EpochResult {
        drones: vec![e],
        outcome: FleetOutcome::default(),
        own_ms: 0.0,
        coop_ms: 0.0,
    };
    r.to_result(eps).drones.remove(0)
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

/// Runs `setloc node`.
pub fn run(a: &NodeArgs) -> Result<Outcome> {
    let opts = coop_options(&a.solver, true)?;
    let epochs = epochs_of(&a.input)?;
    let cfg = a.net.protocol(epochs[0].1.drones.len(), &opts)?;
    let fleet = FleetId::new(&a.fleet).with_context(|| format!("--fleet {:?}", a.fleet))?;
    let key = match &a.key_file {
        Some(f) => FleetKey::from_file(f)?,
        None => FleetKey::from_env(KEY_ENV)?,
    };
    if a.stdin_lifeline {
        std::thread::spawn(|| {
            // Nothing is ever written to us: read returns at end of file, when the launcher
            // is gone.
            let _ = std::io::copy(&mut std::io::stdin(), &mut std::io::sink());
            std::process::exit(4);
        });
    }
    // Neighbours over the whole run: every drone this one has a range with in some epoch.
    let mut hear: Vec<u32> = epochs
        .iter()
        .filter_map(|(_, s, _)| own_view(s, a.id))
        .flat_map(|(_, n)| n.into_iter().map(|n| n.id))
        .collect();
    hear.sort_unstable();
    hear.dedup();
    let peer = PeerConfig {
        listen: vec![a.listen.clone()],
        connect: a.connect.clone(),
        gossip: false,
        ..Default::default()
    };
    let link = ZenohTransport::open(&peer, fleet, a.id, key, Some(&hear))?;
    let mut ros = match a.ros2 {
        Some(domain) => Some(
            Ros2Publisher::new(
                link.session(),
                domain,
                "/setloc",
                &format!("drone_{}", a.id),
                "world",
            )
            .with_context(|| format!("--ros2 {domain}"))?,
        ),
        None => None,
    };
    let mut link = Lossy::new(link, a.net.drop, 0x5e7_10c ^ u64::from(a.id));
    let mut part = NodePart {
        schema: PART_SCHEMA.into(),
        id: a.id,
        eps: opts.solve.eps,
        protocol: cfg.mode.name().into(),
        epochs: Vec::new(),
    };
    for (k, (t, scn, offsets)) in epochs.iter().enumerate() {
        let Some(index) = scn.drones.iter().position(|d| d.id == a.id) else {
            continue;
        };
        let mut est = own_estimator(scn, a.id, &opts, offsets[index])?;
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
        let mut proto = AnyProtocol::new(a.id, &hears[index], *t, cfg);
        let (traffic, counts, lost) = (
            link.inner().traffic(),
            link.inner().rejections(),
            link.dropped(),
        );
        // The wrapper is rebuilt per epoch for the injected exit; the link itself persists.
        link.inner_mut().set_time(*t);
        let start = Instant::now();
        match a.exit_after_round.filter(|_| k == 0) {
            Some(round) => {
                let mut t = ExitAfter {
                    inner: &mut link,
                    round,
                };
                drive(&mut est, &mut t, &mut proto, start)
            }
            None => drive(&mut est, &mut link, &mut proto, start),
        }
        .with_context(|| format!("drone {}: cooperation at t = {t}", a.id))?;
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
        eprintln!(
            "node {} t={t}: {} rounds, {} msgs ({} resent), {} B sent, {:.1} ms{}",
            a.id,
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
    let json = serde_json::to_string_pretty(&part).context("encoding the part file")?;
    std::fs::write(&a.out, json).with_context(|| format!("writing {}", a.out.display()))?;
    Ok(Outcome::Solved)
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
