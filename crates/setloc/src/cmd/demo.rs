//! `setloc demo`: the paper's experiment end to end with no input — simulate the default
//! flight (4 drones, 5 landmarks, ±0.5 px, ±5 cm, 20 s with blind and shifted-image episodes),
//! evaluate fleet sizes 1 to 4 with the paper's settings (trusting cooperation), print Table 1,
//! write the dataset, tables and figures.

use super::eval::{evaluate, print_files};
use super::{Outcome, coop_options};
use crate::cli::{DemoArgs, EvalSettings, Method, SolverArgs};
use anyhow::Result;
use setloc_coop::{FaultyNeighbours, NlosRanges};
use setloc_model::csp::{MaxOutliers, SolveOptions};
use setloc_model::{SimConfig, simulate};
use std::time::Instant;

/// Which rounding back-end the contractors use here (results can differ in the last bits
/// between the two; see the rounding back-ends of `setloc-interval`).
fn rounding_label() -> String {
    use setloc_interval::internal::{Avx512, PORTABLE_ENV, preferred};
    match (preferred(), Avx512::detect()) {
        (Some(_), _) => format!("hardware (AVX-512F; {PORTABLE_ENV}=1 for portable)"),
        (None, Some(_)) => format!("portable ({PORTABLE_ENV} is set)"),
        (None, None) => "portable (this CPU has no AVX-512F)".to_string(),
    }
}

/// Paver precision of the demo (m on x, y; rad on yaw): the solver default.
pub const DEMO_EPS: f64 = 0.01;

/// Runs `setloc demo`.
pub fn run(a: &DemoArgs) -> Result<Outcome> {
    let start = Instant::now();
    let mut cfg = SimConfig::default();
    if let Some(t) = a.duration {
        cfg.duration_s = t;
    }
    let ds = simulate(&cfg)?;
    let solver = SolverArgs {
        eps: a.eps.unwrap_or(DEMO_EPS),
        yaw_eps: None,
        method: Method::Contract,
        tight: false,
        projection: None,
        no_lp: false,
        fixpoint: SolveOptions::default().fixpoint_ratio,
        max_boxes: a.max_boxes,
        max_outliers: MaxOutliers::Fixed(0),
        max_faulty_neighbours: FaultyNeighbours::Fixed(0),
        max_nlos_ranges: NlosRanges::Fixed(0),
        // The paper's experiment: its trusting cooperation, so that Table 1 is the paper's.
        paper: true,
    };
    let coop = coop_options(&solver, true)?;
    std::fs::create_dir_all(&a.out_dir)
        .map_err(|e| anyhow::anyhow!("{}: cannot create: {e}", a.out_dir.display()))?;
    let dataset = a.out_dir.join("dataset.json");
    ds.write(&dataset)?;
    println!(
        "simulated {} drones, {} landmarks, {} epochs over {} s (seed {}), eps {} m / {} rad, \
         method contract\ninterval rounding: {}\nsettings: the paper's ({}); for the \
         fault-tolerant default on this flight: setloc eval {}\n",
        cfg.drones,
        cfg.landmarks,
        ds.epochs.len(),
        cfg.duration_s,
        cfg.seed,
        coop.solve.eps,
        coop.solve.yaw_eps,
        rounding_label(),
        coop.guarantee(),
        dataset.display()
    );
    let settings = EvalSettings {
        fleet_sizes: None,
        figures_at: None,
        quiet: a.quiet,
    };
    let mut files = vec![dataset];
    files.extend(evaluate(&ds, &coop, &settings, &a.out_dir)?);
    print_files(&files);
    println!("demo done in {:.1} s", start.elapsed().as_secs_f64());
    Ok(Outcome::Solved)
}
