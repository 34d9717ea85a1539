//! `setloc node`: the flags of one drone of a fleet as its own process, turned into
//! [`NodeOptions`] for the runtime ([`setloc_runtime::run_node`]), or the options a launcher
//! serialized (`--options FILE`).

use super::{Outcome, coop_options};
use crate::cli::SolverArgs;
use anyhow::{Result, bail};
use setloc_coop::ProtocolMode;
use setloc_runtime::{NetOptions, NodeOptions, run_node};
use std::path::PathBuf;
use std::time::Duration;

/// `setloc node`.
#[derive(Debug, clap::Args)]
pub struct NodeArgs {
    /// Run with the options a launcher wrote (`setloc fleet` does; JSON of
    /// `setloc_runtime::NodeOptions`); no other flag is then accepted.
    #[arg(long, value_name = "NODE.json", exclusive = true)]
    pub options: Option<PathBuf>,
    /// This drone's id (as in the scenario or dataset).
    #[arg(long, value_name = "K", required_unless_present = "options")]
    pub id: Option<u32>,
    #[command(flatten)]
    pub input: Input,
    /// Endpoint to listen on, e.g. tcp/127.0.0.1:7447 (never every interface).
    #[arg(long, value_name = "ENDPOINT", required_unless_present = "options")]
    pub listen: Option<String>,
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
    #[arg(long, value_name = "PART.json", required_unless_present = "options")]
    pub out: Option<PathBuf>,
    /// Also publish each epoch's result for ROS 2 tools over rmw_zenoh, on this ROS domain id:
    /// node /setloc/drone_<K>, topics ~/pose (PoseWithCovarianceStamped) and ~/boxes
    /// (MarkerArray of the subpaving's cubes), frame "world" (docs/ros2.md).
    #[arg(long, value_name = "DOMAIN")]
    pub ros2: Option<u32>,
    #[command(flatten)]
    pub solver: SolverArgs,
    #[command(flatten)]
    pub net: NetArgs,
    /// No per-epoch report on standard error.
    #[arg(long, short)]
    pub quiet: bool,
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
#[group(multiple = false)]
pub struct Input {
    /// Scenario file (interchange format): one epoch.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Dataset file (setloc-dataset/1): every epoch in turn.
    #[arg(long, value_name = "FILE")]
    pub dataset: Option<PathBuf>,
    /// Recording directory (a MILUV run: ifo00N/ beside config/): every measurement in time
    /// order, each drone tracked over time (node K is the K-th drone, ifo00K).
    #[arg(long, value_name = "DIR")]
    pub recording: Option<PathBuf>,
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
    /// Checks the values; the runtime's network options.
    pub fn options(&self) -> Result<NetOptions> {
        if !(0.0..1.0).contains(&self.drop) {
            bail!("--drop = {}: must be in [0, 1)", self.drop);
        }
        if self.silence_ms == 0 || self.deadline_ms == 0 {
            bail!("--silence-ms and --deadline-ms must be at least 1");
        }
        Ok(NetOptions {
            drop: self.drop,
            silence: Duration::from_millis(self.silence_ms),
            deadline: Duration::from_millis(self.deadline_ms),
            protocol: self.protocol.mode(),
        })
    }
}

impl Input {
    /// The input file the flags name (exactly one of `--scenario`, `--dataset`).
    pub fn file(&self) -> Result<setloc_runtime::Input> {
        match (&self.scenario, &self.dataset, &self.recording) {
            (Some(s), None, None) => Ok(setloc_runtime::Input::Scenario(s.clone())),
            (None, Some(d), None) => Ok(setloc_runtime::Input::Dataset(d.clone())),
            (None, None, Some(r)) => Ok(setloc_runtime::Input::Recording(r.clone())),
            _ => bail!("an input is required: --scenario FILE, --dataset FILE or --recording DIR"),
        }
    }
}

impl NodeArgs {
    /// The runtime's options of these flags, checked.
    fn options(&self) -> Result<NodeOptions> {
        let (Some(id), Some(listen), Some(out)) = (self.id, &self.listen, &self.out) else {
            bail!("--id, --listen and --out are required (or --options FILE)");
        };
        Ok(NodeOptions {
            id,
            input: self.input.file()?,
            listen: listen.clone(),
            connect: self.connect.clone(),
            fleet: self.fleet.clone(),
            key_file: self.key_file.clone(),
            out: out.clone(),
            ros2: self.ros2,
            coop: coop_options(&self.solver, true)?,
            net: self.net.options()?,
            stdin_lifeline: self.stdin_lifeline,
            quiet: self.quiet,
            exit_after_round: self.exit_after_round,
        })
    }
}

/// Runs `setloc node`.
pub fn run(a: &NodeArgs) -> Result<Outcome> {
    let o = match &a.options {
        Some(p) => NodeOptions::read(p)?,
        None => a.options()?,
    };
    run_node(&o)?;
    Ok(Outcome::Solved)
}
