//! `setloc fleet`: the flags of a whole fleet, turned into [`FleetOptions`] for the runtime
//! ([`setloc_runtime::run_fleet`]: one `setloc node` process per drone over Zenoh on
//! 127.0.0.1, or in-process threads over the channel bus); writes the gathered result.

use super::node::{Input, NetArgs};
use super::{Outcome, coop_options};
use crate::cli::SolverArgs;
use anyhow::{Context, Result};
use clap::ValueEnum;
use setloc_model::DomainStatus;
use setloc_runtime::{FleetOptions, FleetTransport, run_fleet};
use std::path::PathBuf;
use std::time::Duration;

/// `setloc fleet`.
#[derive(Debug, clap::Args)]
pub struct FleetArgs {
    /// `zenoh`: one `setloc node` process per drone, over Zenoh on 127.0.0.1; `local`: one
    /// thread per drone in this process, over the in-process bus.
    #[arg(long, value_enum, default_value_t = TransportArg::Zenoh)]
    pub transport: TransportArg,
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

/// `--transport`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TransportArg {
    /// One process per drone, Zenoh peers on 127.0.0.1.
    Zenoh,
    /// One thread per drone, in-process channels.
    Local,
}

fn parse_fail(s: &str) -> Result<(u32, u32)> {
    let bad = || format!("--fail-node {s:?}: expected ID:ROUND (two non-negative integers)");
    let (a, b) = s.split_once(':').with_context(bad)?;
    Ok((
        a.trim().parse().with_context(bad)?,
        b.trim().parse().with_context(bad)?,
    ))
}

impl FleetArgs {
    /// The runtime's options of these flags, checked.
    fn options(&self) -> Result<FleetOptions> {
        Ok(FleetOptions {
            transport: match self.transport {
                TransportArg::Zenoh => FleetTransport::Zenoh,
                TransportArg::Local => FleetTransport::Local,
            },
            input: self.input.file()?,
            coop: coop_options(&self.solver, true)?,
            net: self.net.options()?,
            fleet: self.fleet.clone(),
            key_file: self.key_file.clone(),
            timeout: Duration::from_secs(self.timeout_s),
            ros2: self.ros2,
            connect: self.connect.clone(),
            fail_node: self.fail_node.as_deref().map(parse_fail).transpose()?,
            exe: std::env::current_exe().context("locating the setloc executable")?,
        })
    }
}

/// Runs `setloc fleet`.
pub fn run(a: &FleetArgs) -> Result<Outcome> {
    let o = a.options()?;
    let run = run_fleet(&o)?;
    let results = run.results();
    run.write_result(&results, a.input.scenario.is_some(), &a.out)?;
    if let Some(p) = &a.report {
        run.write_report(o.net.protocol.name(), p)?;
    }
    print!("{}", run.summary());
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
