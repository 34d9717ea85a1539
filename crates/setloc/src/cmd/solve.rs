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
    let mut runs: Vec<EpochResult> = Vec::new();
    for _ in 0..a.repeat {
        runs.push(solve_epoch(&scn, &opts).context("solving")?);
    }
    let last = runs.last().expect("repeat >= 1");
    let mut result = last.to_result(opts.solve.eps);
    // Timings: medians over the runs (the domains are identical from run to run).
    result.total_ms = median(runs.iter().map(EpochResult::total_ms).collect());
    for (k, d) in result.drones.iter_mut().enumerate() {
        d.solve_ms = median(runs.iter().map(|r| r.drones[k].domain.solve_ms).collect());
    }
    let own_ms = median(runs.iter().map(|r| r.own_ms).collect());
    let coop_ms = median(runs.iter().map(|r| r.coop_ms).collect());
    let summary = table::solve_summary(&result, last, own_ms, coop_ms, a.repeat);
    let to_stdout = a.out.as_deref().is_some_and(|p| p.as_os_str() == "-");
    match &a.out {
        Some(_) if to_stdout => {
            let json = result.to_json()?;
            eprint!("{summary}");
            let mut out = std::io::stdout().lock();
            writeln!(out, "{json}").context("writing to stdout")?;
        }
        Some(path) => {
            result.write(path)?;
            print!("{summary}");
            println!("wrote {}", path.display());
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
