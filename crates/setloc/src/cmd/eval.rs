//! `setloc eval`: the paper's fleet-size experiment on a dataset (`setloc-eval`) — Table 1 and
//! Table 2 (the fault summary) printed, tables (CSV, JSON) and figures written to a directory. This file wires the flags
//! to the evaluation, shows the progress and prints.

use super::{Outcome, coop_options};
use crate::cli::{EvalArgs, EvalSettings};
use crate::eval_figures;
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use setloc_coop::CoopOptions;
use setloc_eval::{EvalOptions, FaultSummary, Table1, evaluate_dataset, report};
use setloc_model::Dataset;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Runs `setloc eval`.
pub fn run(a: &EvalArgs) -> Result<Outcome> {
    let coop = coop_options(&a.solver, true)?;
    let ds = Dataset::from_path(&a.dataset)?;
    let files = evaluate(&ds, &coop, &a.eval, &a.out_dir)?;
    print_files(&files);
    Ok(Outcome::Solved)
}

/// Prints the list of files written.
pub fn print_files(files: &[PathBuf]) {
    println!("wrote:");
    for f in files {
        println!("  {}", f.display());
    }
}

/// Evaluates `ds`, prints Tables 1 and 2 and writes tables and figures to `dir`; returns the files.
pub fn evaluate(
    ds: &Dataset,
    coop: &CoopOptions,
    s: &EvalSettings,
    dir: &Path,
) -> Result<Vec<PathBuf>> {
    let n = setloc_eval::largest_fleet(ds)?;
    let fleet_sizes = match &s.fleet_sizes {
        Some(v) => setloc_eval::fleet_sizes(v, n).context("--fleet-sizes")?,
        None => (1..=n).collect(),
    };
    let snapshots = match &s.figures_at {
        Some(ts) => ts
            .iter()
            .map(|&t| setloc_eval::nearest_epoch(ds, t).context("--figures-at"))
            .collect::<Result<Vec<_>>>()?,
        None => setloc_eval::pick_snapshots(ds, 4),
    };
    let opts = EvalOptions {
        coop: coop.clone(),
        fleet_sizes: fleet_sizes.clone(),
        snapshots,
    };
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;

    let bar = progress_bar(ds.epochs.len() as u64, s.quiet);
    let start = Instant::now();
    let ev = evaluate_dataset(ds, &opts, &|| bar.inc(1)).context("solving")?;
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();

    let t1 = Table1::from_records(&ev.records);
    print!("{}", report::table1_text(&t1, ds.epochs.len(), coop));
    let t2 = FaultSummary::from_records(&ev.records);
    print!("{}", report::faults_text(&t2, ds.epochs.len()));
    println!(
        "evaluated {} epochs x fleet sizes {:?} in {secs:.1} s",
        ds.epochs.len(),
        fleet_sizes
    );

    let mut files = report::write_table1(dir, &t1, ds.epochs.len(), coop)?;
    files.extend(report::write_faults(dir, &t2, ds.epochs.len(), coop)?);
    files.push(report::write_epochs_csv(dir, &ev.records)?);
    files.extend(eval_figures::draw(ds, &ev, &fleet_sizes, dir)?);
    Ok(files)
}

fn progress_bar(len: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{spinner} epochs {bar:40} {pos}/{len} [{elapsed} < {eta}]")
            .expect("valid template"),
    );
    bar
}
