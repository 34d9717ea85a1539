//! `setloc eval`: the paper's fleet-size experiment on a dataset — Table 1 printed, tables
//! (CSV, JSON) and figures written to a directory.

use super::{Outcome, coop_options};
use crate::cli::{EvalArgs, EvalSettings, Method};
use crate::{figures, table};
use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use setloc_coop::{CoopOptions, DatasetEval, EvalOptions, Snapshot, evaluate_dataset};
use setloc_model::eval::{DroneEpoch, Table1, pick_snapshots};
use setloc_model::{Dataset, DomainStatus};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Runs `setloc eval`.
pub fn run(a: &EvalArgs) -> Result<Outcome> {
    let coop = coop_options(&a.solver, true)?;
    let ds = Dataset::from_path(&a.dataset)?;
    let files = evaluate(&ds, &coop, a.solver.method, &a.eval, &a.out)?;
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

/// Evaluates `ds`, prints Table 1 and writes tables and figures to `dir`; returns the files.
pub fn evaluate(
    ds: &Dataset,
    coop: &CoopOptions,
    method: Method,
    s: &EvalSettings,
    dir: &Path,
) -> Result<Vec<PathBuf>> {
    let n = ds
        .epochs
        .iter()
        .map(|e| e.scenario.drones.len())
        .min()
        .unwrap_or(0);
    if n == 0 {
        bail!("the dataset has no epoch");
    }
    let fleet_sizes = match &s.fleet_sizes {
        Some(v) => {
            let mut v = v.clone();
            if let Some(&k) = v.iter().find(|&&k| k == 0 || k > n) {
                bail!("--fleet-sizes: {k} is not a fleet size of this dataset (1..={n})");
            }
            v.sort_unstable();
            v.dedup();
            v
        }
        None => (1..=n).collect(),
    };
    let snapshots = match &s.figures_at {
        Some(ts) => ts
            .iter()
            .map(|&t| nearest_epoch(ds, t))
            .collect::<Result<Vec<_>>>()?,
        None => pick_snapshots(ds, 4),
    };
    let opts = EvalOptions {
        coop: coop.clone(),
        fleet_sizes: fleet_sizes.clone(),
        snapshots: snapshots.clone(),
    };
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;

    let bar = progress_bar(ds.epochs.len() as u64, s.quiet);
    let start = Instant::now();
    let ev = evaluate_dataset(ds, &opts, &|| bar.inc(1)).context("solving")?;
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();

    let t1 = Table1::from_records(&ev.records);
    let method_name = match method {
        Method::Contract => "contract",
        Method::Repave => "repave",
    };
    print!(
        "{}",
        table::table1(&t1, ds.epochs.len(), coop.solve.eps, method_name)
    );
    println!(
        "evaluated {} epochs x fleet sizes {:?} in {secs:.1} s",
        ds.epochs.len(),
        fleet_sizes
    );

    let mut files = Vec::new();
    files.extend(table::write_table1(
        dir,
        &t1,
        ds.epochs.len(),
        coop,
        method_name,
    )?);
    files.push(table::write_epochs_csv(dir, &ev.records)?);
    files.extend(draw_figures(ds, &ev, &fleet_sizes, dir)?);
    Ok(files)
}

fn nearest_epoch(ds: &Dataset, t: f64) -> Result<usize> {
    let (first, last) = match (ds.epochs.first(), ds.epochs.last()) {
        (Some(a), Some(b)) => (a.t, b.t),
        _ => bail!("the dataset has no epoch"),
    };
    let step = if ds.epochs.len() > 1 {
        (last - first) / (ds.epochs.len() - 1) as f64
    } else {
        0.0
    };
    if !t.is_finite() || t < first - step || t > last + step {
        bail!("--figures-at: t = {t} s is outside the flight ({first} s to {last} s)");
    }
    Ok((0..ds.epochs.len())
        .min_by(|&a, &b| {
            (ds.epochs[a].t - t)
                .abs()
                .total_cmp(&(ds.epochs[b].t - t).abs())
        })
        .expect("non-empty"))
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

fn blind_names(snap: &Snapshot, ds: &Dataset) -> String {
    let scn = &ds.epochs[snap.epoch].scenario;
    let blind: Vec<String> = scn
        .drones
        .iter()
        .take(snap.drones.len())
        .filter(|d| d.image.is_empty())
        .map(|d| format!("R{}", d.id))
        .collect();
    let failed: Vec<String> = snap
        .drones
        .iter()
        .filter(|d| d.status != DomainStatus::Ok)
        .map(|d| format!("R{}", d.id))
        .collect();
    let mut s = String::new();
    if !blind.is_empty() {
        s += &format!(", blind: {}", blind.join(" "));
    }
    if !failed.is_empty() {
        s += &format!(", base only: {}", failed.join(" "));
    }
    s
}

fn map_panel(snap: &Snapshot, ds: &Dataset, caption: String) -> figures::MapPanel {
    let scn = &ds.epochs[snap.epoch].scenario;
    figures::MapPanel {
        caption,
        drones: snap
            .drones
            .iter()
            .enumerate()
            .map(|(k, d)| figures::MapDrone {
                index: k,
                id: d.id,
                before: d.before.clone(),
                after: d.after.clone(),
                truth: scn.drones[k].true_pose.map(|p| [p.x, p.y]),
            })
            .collect(),
    }
}

fn draw_figures(
    ds: &Dataset,
    ev: &DatasetEval,
    fleet_sizes: &[usize],
    dir: &Path,
) -> Result<Vec<PathBuf>> {
    let scn0 = &ds.epochs[0].scenario;
    let scene = figures::MapScene {
        room: [
            [scn0.room[0].inf(), scn0.room[0].sup()],
            [scn0.room[1].inf(), scn0.room[1].sup()],
        ],
        landmarks: scn0
            .landmarks
            .iter()
            .map(|l| [l.pos[0].mid(), l.pos[1].mid()])
            .collect(),
        base: [scn0.base_station[0], scn0.base_station[1]],
    };
    let full = *fleet_sizes.last().expect("at least one fleet size");
    let mut files = Vec::new();

    // Figure 7: the full fleet at every snapshot epoch.
    let panels: Vec<_> = ev
        .snapshots
        .iter()
        .filter(|s| s.fleet == full)
        .map(|s| map_panel(s, ds, format!("t = {:.1} s{}", s.t, blind_names(s, ds))))
        .collect();
    if !panels.is_empty() {
        files.extend(figures::subpavings(
            &dir.join("subpavings"),
            &format!("Position domains, n = {full}: outlines before cooperation, filled after"),
            &scene,
            &panels,
        )?);
    }

    // Figure 6: R1 for every fleet size, at the snapshot where R1's own domain is worst.
    let epoch = ev
        .snapshots
        .iter()
        .filter(|s| s.fleet == full)
        .max_by(|a, b| {
            let w = |s: &Snapshot| s.drones[0].before.len();
            let bad = |s: &Snapshot| s.drones[0].status != DomainStatus::Ok;
            (bad(a), w(a))
                .cmp(&(bad(b), w(b)))
                .then(b.epoch.cmp(&a.epoch))
        })
        .map(|s| s.epoch);
    if let Some(e) = epoch {
        let panels: Vec<_> = ev
            .snapshots
            .iter()
            .filter(|s| s.epoch == e)
            .map(|s| {
                let name = if s.fleet == 1 { "UAV" } else { "UAVs" };
                map_panel(
                    s,
                    ds,
                    format!("n = {} {name}{}", s.fleet, blind_names(s, ds)),
                )
            })
            .collect();
        files.extend(figures::subpavings(
            &dir.join("fleet_sizes"),
            &format!(
                "Position domains for growing fleets at t = {:.1} s",
                ds.epochs[e].t
            ),
            &scene,
            &panels,
        )?);
    }

    // Widths and errors over time, full fleet, with and without cooperation.
    let recs: Vec<&DroneEpoch> = ev.records.iter().filter(|r| r.fleet == full).collect();
    let series = |f: &dyn Fn(&DroneEpoch, bool) -> Option<f64>| -> Vec<figures::Series> {
        (0..full)
            .map(|k| {
                let mine: Vec<&&DroneEpoch> = recs.iter().filter(|r| r.index == k).collect();
                figures::Series {
                    index: k,
                    id: mine.first().map_or(k as u32 + 1, |r| r.id),
                    coop: mine.iter().map(|r| (r.t, f(r, true))).collect(),
                    alone: mine.iter().map(|r| (r.t, f(r, false))).collect(),
                }
            })
            .collect()
    };
    let pick = |r: &DroneEpoch, coop: bool| if coop { r.coop } else { r.own };
    let widths = series(&|r, c| pick(r, c).width());
    let errors = series(&|r, c| pick(r, c).err);
    files.extend(figures::time_series(
        &dir.join("timeseries"),
        &format!("Horizontal domain over time, n = {full}: solid with cooperation, dashed alone"),
        &widths,
        &errors,
    )?);
    Ok(files)
}
