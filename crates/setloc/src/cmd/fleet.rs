//! `setloc fleet`: the flags of a whole fleet, turned into [`FleetOptions`] for the runtime
//! ([`setloc_runtime::run_fleet`]: one `setloc node` process per drone over Zenoh on
//! 127.0.0.1, or in-process threads over the channel bus); writes the gathered result.

use super::node::{Input, NetArgs};
use super::{Outcome, coop_options};
use crate::cli::SolverArgs;
use anyhow::{Context, Result, bail};
use clap::ValueEnum;
use setloc_model::DomainStatus;
use setloc_runtime::{FleetOptions, FleetTransport, run_fleet, run_recording_fleet};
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
    /// for a dataset (required with those).
    #[arg(long, value_name = "RESULT.json")]
    pub out: Option<PathBuf>,
    /// With --recording: the output directory (summary.json and track.csv, as `setloc
    /// replay` writes them) [default: fleet-out].
    #[arg(long, value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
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
    /// No summary table, and no per-epoch report from the nodes.
    #[arg(long, short)]
    pub quiet: bool,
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
            quiet: self.quiet,
            exe: std::env::current_exe().context("locating the setloc executable")?,
        })
    }
}

/// Runs `setloc fleet`.
pub fn run(a: &FleetArgs) -> Result<Outcome> {
    let o = a.options()?;
    if matches!(o.input, setloc_runtime::Input::Recording(_)) {
        if a.out.is_some() {
            bail!("--out: a recording writes a directory, use --out-dir DIR");
        }
        return recording(a, &o);
    }
    if a.out_dir.is_some() {
        bail!("--out-dir: only with --recording (a scenario or dataset writes --out FILE)");
    }
    let Some(out) = &a.out else {
        bail!("--out RESULT.json is required with --scenario or --dataset");
    };
    let run = run_fleet(&o)?;
    let results = run.results();
    run.write_result(&results, a.input.scenario.is_some(), out)?;
    if let Some(p) = &a.report {
        run.write_report(o.net.protocol.name(), p)?;
    }
    if !a.quiet {
        print!("{}", run.summary());
        println!("wrote {}", out.display());
    }
    let empty = results
        .iter()
        .any(|(_, r)| r.drones.iter().any(|d| d.status == DomainStatus::Empty));
    Ok(if empty {
        Outcome::Inconsistent
    } else {
        Outcome::Solved
    })
}

/// `setloc fleet --recording DIR`: one tracking node per drone; the table of `setloc replay`
/// (guaranteed columns), and how many boxes are the replay's.
fn recording(a: &FleetArgs, o: &FleetOptions) -> Result<Outcome> {
    if a.report.is_some() {
        bail!("--report: not with --recording (the part files hold the counts)");
    }
    let run = run_recording_fleet(o)?;
    let tracks = run.tracks();
    let mut s = format!(
        "fleet of {} tracking nodes on {} over Zenoh, {:.2} s wall\n",
        run.parts.len(),
        match &o.input {
            setloc_runtime::Input::Recording(d) => d.display().to_string(),
            _ => unreachable!(),
        },
        run.wall_seconds
    );
    s += "robot    instants  contain  width x  width y  corrections  q raised  msgs (resent)  silent\n";
    for (p, t) in run.parts.iter().zip(&tracks) {
        let r = setloc_replay::summary::robot_summary(t);
        s += &format!(
            "{:<8} {:>8} {:>7.2}% {:>8.3} {:>8.3} {:>12} {:>9} {:>8} ({:>3})  {}\n",
            p.robot,
            r.epochs,
            100.0 * r.containment,
            r.mean_width_x,
            r.mean_width_y,
            p.corrections,
            p.failed,
            p.published,
            p.resent,
            if p.silent.is_empty() {
                "-".to_string()
            } else {
                format!("{:?}", p.silent)
            }
        );
    }
    match run.same_as_replay(o.coop.solve.max_outliers) {
        Some((same, all)) => {
            s += &format!(
                "boxes identical to `setloc replay --max-outliers {}`: {same} of {all} instants\n",
                match o.coop.solve.max_outliers {
                    setloc_model::csp::MaxOutliers::Fixed(q) => q.to_string(),
                    setloc_model::csp::MaxOutliers::Auto => "auto".into(),
                }
            )
        }
        None => s += "no comparison with the replay (more drones than its filter holds)\n",
    }
    for n in run.recording.notes() {
        s += &format!("note: {n}\n");
    }
    if !a.quiet {
        print!("{s}");
    }
    let dir = a
        .out_dir
        .clone()
        .unwrap_or_else(|| PathBuf::from("fleet-out"));
    std::fs::create_dir_all(&dir).with_context(|| format!("{}: cannot create", dir.display()))?;
    let replay = setloc_replay::Replay {
        layout: run.recording.layout(),
        options: setloc_replay::ReplayOptions {
            cooperation: o.coop.cooperate,
            max_outliers: o.coop.solve.max_outliers,
            lag: None,
        },
        recording_seconds: run.recording.seconds(),
        robots: tracks,
        bounds: Vec::new(),
        ekf_noise: Vec::new(),
        notes: run.recording.notes(),
        bounds_file: None,
    };
    let summary = setloc_replay::summary::summarize(&replay, run.wall_seconds);
    let files = vec![
        super::replay::write_summary(&dir, &summary)?,
        super::replay::write_track_csv(&dir, &replay)?,
    ];
    if !a.quiet {
        super::eval::print_files(&files);
    }
    Ok(Outcome::Solved)
}
