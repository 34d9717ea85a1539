//! `setloc solve`: one scenario, own solves then cooperation, result file and summary.

use super::{Outcome, coop_options, median};
use crate::cli::SolveArgs;
use crate::table;
use anyhow::{Context, Result, bail};
use setloc_coop::{EpochResult, solve_epoch};
use setloc_model::{DomainStatus, ResultFile, Scenario};
use std::io::Write;
use std::sync::Arc;

/// Runs `setloc solve`.
pub fn run(a: &SolveArgs) -> Result<Outcome> {
    if a.repeat == 0 {
        bail!("--repeat = 0: must be at least 1");
    }
    let opts = coop_options(&a.solver, !a.no_coop)?;
    let scn = Arc::new(Scenario::from_path(&a.scenario)?);
    // Only the timings of each run are kept, and the last run's result: a paving per run
    // would grow without bound with --repeat (1.4 GB for 1000 runs of the four-drone file).
    let mut total_ms = Vec::new();
    let mut solve_ms: Vec<Vec<f64>> = vec![Vec::new(); scn.drones.len()];
    let mut own_ms = Vec::new();
    let mut coop_ms = Vec::new();
    let mut last: Option<EpochResult> = None;
    for _ in 0..a.repeat {
        let run = solve_epoch(&scn, &opts).context("solving")?;
        total_ms.push(run.total_ms());
        for (ms, d) in solve_ms.iter_mut().zip(&run.drones) {
            ms.push(d.domain.solve_ms);
        }
        own_ms.push(run.own_ms);
        coop_ms.push(run.coop_ms);
        last = Some(run);
    }
    let last = last.expect("repeat >= 1");
    let mut result = last.to_result(opts.solve.eps);
    // Timings: medians over the runs (the domains are identical from run to run).
    result.total_ms = median(total_ms);
    for (d, ms) in result.drones.iter_mut().zip(solve_ms) {
        d.solve_ms = median(ms);
    }
    let own_ms = median(own_ms);
    let coop_ms = median(coop_ms);
    result.guarantee = Some(opts.guarantee());
    let summary = format!(
        "{}guarantee: {}\n",
        table::solve_summary(&result, &last, own_ms, coop_ms, a.repeat),
        opts.guarantee()
    );
    let to_stdout = a.out.as_deref().is_some_and(|p| p.as_os_str() == "-");
    match &a.out {
        Some(_) if to_stdout => {
            let json = result.to_json()?;
            if !a.quiet {
                eprint!("{summary}");
            }
            let mut out = std::io::stdout().lock();
            writeln!(out, "{json}").context("writing to stdout")?;
        }
        Some(path) => {
            result.write(path)?;
            if !a.quiet {
                print!("{summary}");
                println!("wrote {}", path.display());
            }
        }
        None => print!("{summary}"),
    }
    let outcome = outcome_of(&result);
    if outcome == Outcome::Inconsistent {
        let empty: Vec<String> = result
            .drones
            .iter()
            .filter(|d| d.status == DomainStatus::Empty)
            .map(|d| d.id.to_string())
            .collect();
        eprintln!(
            "inconsistent data: empty domain for drone id {} (even with the base-distance fallback)",
            empty.join(", ")
        );
    }
    Ok(outcome)
}

/// `Inconsistent` if some drone's final domain is empty.
pub fn outcome_of(r: &ResultFile) -> Outcome {
    if r.drones.iter().any(|d| d.status == DomainStatus::Empty) {
        Outcome::Inconsistent
    } else {
        Outcome::Solved
    }
}
