//! Command-line syntax (clap derive). Values are checked here only for their shape; the
//! commands validate their meaning.

use clap::{Parser, Subcommand, ValueEnum};
use setloc_coop::{FaultyNeighbours, NlosRanges};
use setloc_model::csp::{MaxOutliers, SolveOptions};
use std::path::PathBuf;

/// Guaranteed cooperative localization of drone fleets by interval analysis
/// (Kenmogne, Drevelle, Marchand: "Cooperative Localization of Drones by using Interval
/// Methods").
///
/// Exit codes: 0 solved, 1 inconsistent data (some drone's domain is empty), 2 bad input or
/// error.
#[derive(Debug, Parser)]
#[command(name = "setloc", version, arg_required_else_help = true)]
pub struct Args {
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Solve one scenario (interchange format v1): own solves, then cooperation.
    Solve(SolveArgs),
    /// Simulate a fleet flight and write a dataset (setloc-dataset/1).
    Sim(SimArgs),
    /// Evaluate a dataset for fleet sizes 1..n: Table 1 of the paper, CSV/JSON, figures.
    ///
    /// For each fleet size k the first k drones of every epoch cooperate (with the
    /// inter-distances among them). Width = max(wx, wy) of the horizontal bounding box; error =
    /// distance from its centre to the truth; containment counted over the epochs where no
    /// drone of the fleet has a tracking failure. Empty domains are reported in the table (the
    /// exit code stays 0).
    Eval(EvalArgs),
    /// Simulate the paper-like default flight, evaluate it, print Table 1, draw figures.
    Demo(DemoArgs),
    /// Replay a real recording (a MILUV run or an MR.CLAM dataset): guaranteed tracking with
    /// an EKF beside it; per-robot table, summary.json, track.csv and figures.
    Replay(ReplayArgs),
    /// Run one drone of a fleet: own solve from its own measurements, cooperation with its
    /// neighbours over Zenoh (authenticated with the fleet key), its part of the result.
    Node(crate::cmd::node::NodeArgs),
    /// Run a whole fleet: one `setloc node` process per drone on 127.0.0.1 (or threads with
    /// --transport local), gathered into one result file.
    Fleet(crate::cmd::fleet::FleetArgs),
}

/// `setloc replay`.
#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// The recording: a MILUV run directory (ifo00N/ beside the devkit's config/) or an
    /// MR.CLAM dataset directory.
    pub dir: PathBuf,
    /// Ignore the inter-robot measurements (each robot alone; the EKF too).
    #[arg(long)]
    pub no_coop: bool,
    /// Parts of each correction's relaxed intersection that may be wrong; `auto`: the
    /// smallest Q giving a non-empty set at each correction.
    #[arg(long, value_name = "Q|auto", default_value = "auto")]
    pub max_outliers: MaxOutliers,
    /// Fixed-lag smoothing: each box also uses the measurements up to S seconds later
    /// (non-causal; MILUV only). Default: causal boxes.
    #[arg(long, value_name = "S", value_parser = parse_lag)]
    pub lag: Option<f64>,
    /// Take the measurement bounds this file gives (the bounds.json another replay wrote,
    /// MILUV) instead of choosing them on this recording's calibration segment: bounds across
    /// recordings, or those a recording cannot calibrate (e.g. a one-drone run's inter-drone
    /// ranges). Kinds the file lacks are calibrated; kinds the recording lacks need none.
    #[arg(long, value_name = "FILE")]
    pub bounds: Option<PathBuf>,
    /// Output directory (summary.json, track.csv, bounds.json, figures). `--out` is an
    /// older name for it.
    #[arg(
        long = "out-dir",
        alias = "out",
        value_name = "DIR",
        default_value = "replay-out"
    )]
    pub out_dir: PathBuf,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Solver options shared by `solve`, `eval` and `demo`.
#[derive(Debug, Clone, clap::Args)]
pub struct SolverArgs {
    /// Paver precision on x and y (m).
    #[arg(long, default_value_t = 0.01, value_name = "E")]
    pub eps: f64,
    /// Paver precision on yaw (rad). Default: numerically equal to --eps (a 1 cm arc at 1 m
    /// for eps 0.01), as in the Codac reference runs.
    #[arg(long, value_name = "E")]
    pub yaw_eps: Option<f64>,
    /// How a drone uses its neighbours' boxes: `contract` (the paper's: contract every box)
    /// or `repave` (re-pave from the hull with the inter-distances; tighter, slower).
    #[arg(long, value_enum, default_value_t = Method::Contract)]
    pub method: Method,
    /// Tight attitude model: z, roll, pitch are shared variables of all constraints instead of
    /// interval constants in each (narrower sets, slower).
    #[arg(long)]
    pub tight: bool,
    /// How image points are written: `ray` (the pixel bounds solved for the ray through the
    /// landmark) or `pixel` (u and v as functions of the pose, as Codac). Default: ray in the
    /// paper model (faster, narrower), pixel with --tight (narrower there).
    #[arg(long, value_enum)]
    pub projection: Option<Projection>,
    /// Switch off the linear programs of every contraction (each unknown bounded by the best
    /// combination of the linearised constraints): wider sets, about as fast.
    #[arg(long)]
    pub no_lp: bool,
    /// Repeat each box's contraction while some component shrinks by more than this fraction
    /// of its width (0: one pass per box). Lower: narrower sets, slower.
    #[arg(long, value_name = "R", default_value_t = SolveOptions::default().fixpoint_ratio)]
    pub fixpoint: f64,
    /// Box budget of each paving: the boxes it may process (bisect, keep or discard). A paving
    /// that needs more stops there and keeps the boxes it had not processed yet: the domain
    /// still holds every feasible pose, only coarser, and is flagged (budget_stopped); the
    /// other drones go on. It bounds time (about 10-40 µs per box) and memory (a paving keeps
    /// fewer boxes than it processes, about 130 bytes each).
    #[arg(long, value_name = "N", default_value_t = SolveOptions::default().max_boxes)]
    pub max_boxes: usize,
    /// How many of each drone's own measurements may be wrong (an image point, its u and v
    /// together, or the base range): the domain is the set of poses consistent with all but at
    /// most Q of them. Default 0: all must hold (the paper's CSP), and a drone whose image is
    /// inconsistent falls back to its base range.
    #[arg(long, value_name = "Q", default_value_t = MaxOutliers::Fixed(0), value_parser = parse_max_outliers, allow_hyphen_values = true)]
    pub max_outliers: MaxOutliers,
    /// Wrong neighbours (a box missing its drone, a range beyond its bound) each drone
    /// tolerates in cooperation: it keeps the poses consistent with all but Q of its
    /// neighbours, reports those inconsistent with its domain, and falls back to base distance
    /// plus neighbours when more than Q disagree with its image. `P%`: Q is P percent of the
    /// drone's neighbours, rounded down. Default 50%: a drone whose own measurements hold
    /// keeps its true pose while fewer than half its neighbours are wrong. 0: trust every
    /// neighbour (the paper's method, as --paper).
    #[arg(long, value_name = "Q|P%", default_value_t = setloc_coop::DEFAULT_FAULTY_NEIGHBOURS, value_parser = parse_faulty_neighbours, allow_hyphen_values = true)]
    pub max_faulty_neighbours: FaultyNeighbours,
    /// Too-long inter-drone ranges (non-line-of-sight: UWB errs long) each drone tolerates
    /// beyond its faulty neighbours: with Q faulty neighbours tolerated, a pose is kept when at
    /// most Q of the neighbour constraints' upper bounds (dist <= hi) and at most Q + N of the
    /// constraints in all fail there. `P%`: N is P percent of the drone's neighbours, rounded
    /// down. 0: the default, as without the option.
    #[arg(long, value_name = "N|P%", default_value_t = NlosRanges::Fixed(0), allow_hyphen_values = true)]
    pub max_nlos_ranges: NlosRanges,
    /// The paper's settings: trusting cooperation (every neighbour's box and range taken as
    /// right, --max-faulty-neighbours 0) and every own measurement trusted (--max-outliers 0).
    /// Narrower and faster, but one wrong neighbour can cost a drone its true pose.
    #[arg(long, conflicts_with_all = ["max_outliers", "max_faulty_neighbours", "max_nlos_ranges"])]
    pub paper: bool,
}

/// `--max-outliers`: a non-negative integer. `auto` (the fewest outliers that fit, GOMNE) is
/// refused on the command line: it can settle on a consistent wrong region (850 of 1170
/// healthy drone-epochs lost on a 100-drone flight), which no user reads `auto` to mean.
fn parse_max_outliers(s: &str) -> Result<MaxOutliers, String> {
    if s.trim().eq_ignore_ascii_case("auto") {
        return Err(AUTO_REFUSED.into());
    }
    s.parse::<MaxOutliers>()
        .map_err(|_| format!("`{s}` is not a number of outliers: give a non-negative integer"))
}

/// `--max-faulty-neighbours`: `Q` or `P%` (`auto` refused, as for `--max-outliers`).
fn parse_faulty_neighbours(s: &str) -> Result<FaultyNeighbours, String> {
    if s.trim().eq_ignore_ascii_case("auto") {
        return Err(AUTO_REFUSED.into());
    }
    s.parse::<FaultyNeighbours>()
        .map_err(|e| e.replace("`auto`, ", ""))
}

const AUTO_REFUSED: &str = "`auto` is not offered: the fewest wrong measurements or neighbours \
                            that fit the data can be a consistent wrong answer, which keeps no \
                            guarantee; give a number (or a percentage of the neighbours)";

/// Form of the pinhole constraints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Projection {
    /// Direction and depth of the ray in the yaw frame (default in the paper model).
    Ray,
    /// `Xc/Zc`, `Yc/Zc` and `Zc ≥ 0` in camera coordinates.
    Pixel,
}

/// Cooperative refinement method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// Contract every box with the inter-distances (the paper's method).
    Contract,
    /// Re-pave from the hull with own constraints and inter-distances.
    Repave,
}

/// `setloc solve`.
#[derive(Debug, clap::Args)]
pub struct SolveArgs {
    /// Scenario file (interchange format, schema_version 1).
    pub scenario: PathBuf,
    #[command(flatten)]
    pub solver: SolverArgs,
    /// Own solves only: no cooperation (`rounds` = 0).
    #[arg(long)]
    pub no_coop: bool,
    /// Run N times; timings in the result are medians.
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub repeat: u32,
    /// Write the result (setloc-result/1) to this file; `-` writes it to stdout (the summary
    /// then goes to stderr). Without --out only the summary is printed.
    #[arg(long, value_name = "RESULT.json")]
    pub out: Option<PathBuf>,
    /// No summary when the result is written (--out); without --out the summary is the output.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Simulator settings shared by `sim` and `demo` (defaults: the model's SimConfig).
#[derive(Debug, Clone, clap::Args)]
pub struct SimSettings {
    /// Fleet size [default: 4].
    #[arg(long, value_name = "N")]
    pub drones: Option<usize>,
    /// Number of landmarks [default: 5].
    #[arg(long, value_name = "M")]
    pub landmarks: Option<usize>,
    /// Random seed [default: 1].
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Flight duration (s) [default: 20].
    #[arg(long, value_name = "T")]
    pub duration: Option<f64>,
    /// Measurement rate (Hz) [default: 5].
    #[arg(long, value_name = "HZ")]
    pub rate: Option<f64>,
    /// Radio range (m): inter-drone ranges are measured only between drones this close
    /// [default: 10, every pair in the 4 x 4 m room].
    #[arg(long, value_name = "M")]
    pub radio_range: Option<f64>,
    /// Grow the world with the fleet: the room repeated as tiles of 4 drones, each with its
    /// landmarks and base station; radio range 3.5 m (about 8 neighbours per drone at any
    /// fleet size; --radio-range overrides), a range to the nearest base station (within 5 m),
    /// landmarks within 3.5 m (the tile's).
    #[arg(long)]
    pub scale_area: bool,
}

/// Injected faults of `setloc sim` (defaults: none). Rates are probabilities in [0, 1].
#[derive(Debug, Clone, Default, clap::Args)]
pub struct FaultSettings {
    /// Probability that an image point is a wrong association: the pixel of another landmark
    /// in view (a random pixel if none) reported as this one [default: 0].
    #[arg(long, value_name = "P", allow_negative_numbers = true)]
    pub wrong_association_rate: Option<f64>,
    /// Probability that a drone's image is shifted in an epoch (every point offset by 15-40
    /// px, as in a shift episode) [default: 0].
    #[arg(long, value_name = "P", allow_negative_numbers = true)]
    pub shift_rate: Option<f64>,
    /// Probability that a UWB range (to the base or between drones) has a positive
    /// non-line-of-sight bias [default: 0].
    #[arg(long, value_name = "P", allow_negative_numbers = true)]
    pub nlos_rate: Option<f64>,
    /// Range of the NLOS bias (m), uniform [default: 0.2:1.0, beyond the ±0.05 m bound].
    #[arg(long, value_name = "LO:HI", value_parser = parse_range, allow_hyphen_values = true)]
    pub nlos_bias: Option<[f64; 2]>,
    /// Outliers among the measurements: sets both --wrong-association-rate and --nlos-rate.
    #[arg(long, value_name = "P", allow_negative_numbers = true, conflicts_with_all = ["wrong_association_rate", "nlos_rate"])]
    pub outlier_rate: Option<f64>,
    /// Probability that a drone broadcasts a wrong position box in an epoch (its own domain
    /// unaffected) [default: 0].
    #[arg(long, value_name = "P", allow_negative_numbers = true)]
    pub wrong_box_rate: Option<f64>,
    /// Range of the length of a wrong box's horizontal offset (m) [default: 0.5:2.0].
    #[arg(long, value_name = "LO:HI", value_parser = parse_range, allow_hyphen_values = true)]
    pub wrong_box_offset: Option<[f64; 2]>,
}

/// `LO:HI`, two numbers (their values are checked with the config, naming the flag).
fn parse_range(s: &str) -> Result<[f64; 2], String> {
    let (lo, hi) = s
        .split_once(':')
        .ok_or_else(|| "expected LO:HI, two numbers separated by a colon".to_string())?;
    let num = |t: &str| {
        t.trim()
            .parse::<f64>()
            .map_err(|_| format!("{t:?} is not a number (expected LO:HI)"))
    };
    Ok([num(lo)?, num(hi)?])
}

/// `setloc sim`.
#[derive(Debug, clap::Args)]
pub struct SimArgs {
    /// Simulator configuration (JSON, the `config` object of a dataset; absent fields take
    /// the defaults). The flags override it.
    #[arg(long, value_name = "SIMCONFIG.json")]
    pub config: Option<PathBuf>,
    #[command(flatten)]
    pub sim: SimSettings,
    #[command(flatten)]
    pub faults: FaultSettings,
    /// Output dataset file.
    #[arg(long, value_name = "DATASET.json")]
    pub out: PathBuf,
    /// No summary line (the dataset is still written).
    #[arg(long, short)]
    pub quiet: bool,
    /// Largest dataset to write (MB). The size is estimated before anything is simulated; a
    /// larger flight is an error.
    #[arg(long, value_name = "MB", default_value_t = setloc_model::sim::DEFAULT_MAX_DATASET_BYTES as f64 / 1e6)]
    pub max_output_mb: f64,
}

/// Evaluation settings shared by `eval` and `demo`.
#[derive(Debug, Clone, clap::Args)]
pub struct EvalSettings {
    /// Fleet sizes to evaluate (the first k drones of every epoch) [default: 1..=n].
    #[arg(long, value_delimiter = ',', value_name = "K,K,...")]
    pub fleet_sizes: Option<Vec<usize>>,
    /// Times (s) of the epochs to draw subpavings at [default: 4 picked automatically,
    /// including epochs with blind drones].
    #[arg(long, value_delimiter = ',', value_name = "T,T,...")]
    pub figures_at: Option<Vec<f64>>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `setloc eval`.
#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// Dataset file (setloc-dataset/1).
    pub dataset: PathBuf,
    #[command(flatten)]
    pub solver: SolverArgs,
    #[command(flatten)]
    pub eval: EvalSettings,
    /// Output directory for tables and figures. `--out` is an older name for it.
    #[arg(
        long = "out-dir",
        alias = "out",
        default_value = "setloc-eval",
        value_name = "DIR"
    )]
    pub out_dir: PathBuf,
}

/// `setloc demo`.
#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Output directory. `--out` is an older name for it.
    #[arg(
        long = "out-dir",
        alias = "out",
        default_value = "setloc-out",
        value_name = "DIR"
    )]
    pub out_dir: PathBuf,
    /// Paver precision (m on x, y; rad on yaw) [default: the demo's own, printed].
    #[arg(long, value_name = "E", hide = true)]
    pub eps: Option<f64>,
    /// Flight duration (s) [default: 20].
    #[arg(long, value_name = "T", hide = true)]
    pub duration: Option<f64>,
    /// Box budget of each paving (boxes processed), as for `solve`.
    #[arg(long, value_name = "N", default_value_t = SolveOptions::default().max_boxes)]
    pub max_boxes: usize,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// A smoothing lag: a finite number of seconds, at least 0.
fn parse_lag(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!(
            "`{s}` is not a lag in seconds (a finite number >= 0)"
        )),
    }
}

/// Parses the process arguments (clap exits with code 2 on a syntax error, 0 on --help).
pub fn parse() -> Args {
    Args::parse()
}

#[cfg(test)]
mod tests {
    use super::Args;
    use clap::Parser;

    /// Every `cargo run --release -- …` command the README shows parses: its subcommand
    /// exists and takes its flags and values (nothing runs).
    #[test]
    fn every_command_the_readme_shows_parses() {
        let readme = include_str!("../../../README.md");
        let mut n = 0;
        for line in readme.lines() {
            let Some(rest) = line.trim().strip_prefix("cargo run --release -- ") else {
                continue;
            };
            let cmd = rest.split(" #").next().unwrap_or("").trim();
            let args: Vec<&str> = std::iter::once("setloc")
                .chain(cmd.split_whitespace())
                .collect();
            if let Err(e) = Args::try_parse_from(&args) {
                panic!("README: `{cmd}` does not parse:\n{e}");
            }
            n += 1;
        }
        assert!(n >= 5, "only {n} commands found in the README");
    }
}
