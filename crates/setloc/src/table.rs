//! Human-readable reports: the `solve` summary and the paper's Table 1.

use anyhow::{Context, Result};
use serde::Serialize;
use setloc_coop::{CoopOptions, EpochResult};
use setloc_model::eval::{CellStats, DroneEpoch, Table1};
use setloc_model::result::Box3;
use setloc_model::{DomainStatus, ResultFile};
use std::fmt::Write;
use std::path::{Path, PathBuf};

fn status_name(s: DomainStatus) -> &'static str {
    match s {
        DomainStatus::Ok => "ok",
        DomainStatus::BaseOnly => "base_only",
        DomainStatus::Empty => "empty",
    }
}

fn widths(b: &Option<Box3>) -> String {
    match b {
        Some(b) => format!(
            "{:.3}/{:.3}/{:.3}",
            b[0][1] - b[0][0],
            b[1][1] - b[1][0],
            b[2][1] - b[2][0]
        ),
        None => "empty".to_string(),
    }
}

/// The `solve` summary: one line per drone, then the cooperation and the timings.
pub fn solve_summary(
    r: &ResultFile,
    run: &EpochResult,
    own_ms: f64,
    coop_ms: f64,
    repeat: u32,
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:>4}  {:<9}  {:>6}  {:<23}    {:<23}  {:>9}",
        "id", "status", "boxes", "hull x/y/yaw before", "after coop", "solve ms"
    );
    for d in &r.drones {
        let _ = writeln!(
            s,
            "{:>4}  {:<9}  {:>6}  {:<23} -> {:<23}  {:>9.1}",
            d.id,
            status_name(d.status),
            d.boxes.len(),
            widths(&d.hull_before_coop),
            widths(&d.hull),
            d.solve_ms
        );
    }
    let o = &run.outcome;
    let _ = writeln!(
        s,
        "rounds {}{}, messages {}; own solves {own_ms:.1} ms + cooperation {coop_ms:.1} ms = total {:.1} ms{}",
        r.rounds,
        if o.truncated { " (truncated)" } else { "" },
        o.messages,
        r.total_ms,
        if repeat > 1 {
            format!(" (medians of {repeat} runs)")
        } else {
            String::new()
        }
    );
    s
}

/// How Table 1 reports the width of a domain (also written into `table1.json`).
pub const WIDTH_DEFINITION: &str = "max(wx, wy): width of the (x, y) bounding box of the domain in \
the interval-analysis sense (the box width of the paper's SIVIA), averaged over the epochs with a \
non-empty domain; the means of wx and wy are in table1.csv";

fn fleet_label(k: usize) -> String {
    if k == 1 {
        "1 UAV".to_string()
    } else {
        format!("{k} UAVs")
    }
}

/// One block of Table 1: a row per fleet size, a column per drone.
fn block(
    s: &mut String,
    t: &Table1,
    title: &str,
    width: usize,
    cell: impl Fn(&CellStats) -> String,
) {
    let ids: Vec<u32> = t
        .rows
        .iter()
        .max_by_key(|(_, v)| v.len())
        .map(|(_, v)| v.iter().map(|c| c.id).collect())
        .unwrap_or_default();
    let _ = writeln!(s, "{title}");
    let _ = write!(s, "{:<8}", "");
    for id in &ids {
        let _ = write!(s, " {:>width$}", format!("R{id}"));
    }
    let _ = writeln!(s);
    for (k, cells) in &t.rows {
        let _ = write!(s, "{:<8}", fleet_label(*k));
        for c in cells {
            let _ = write!(s, " {:>width$}", cell(c));
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s);
}

fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or("-".to_string(), |v| format!("{v:.digits$}"))
}

/// Table 1 as printed by `eval` and `demo`: (a) widths, (b) errors as in the paper, then
/// containment and cost.
pub fn table1(t: &Table1, epochs: usize, eps: f64, method: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Table 1: horizontal position statistics for groups of 1 to n drones, means over {epochs} \
         epochs (eps {eps}, method {method})\n"
    );
    block(
        &mut s,
        t,
        "(a) Mean width of the horizontal position domain bounding box, max(wx, wy) (m)",
        6,
        |c| opt(c.mean_width, 2),
    );
    block(
        &mut s,
        t,
        "(b) Mean horizontal position error, centre of the bounding box (m)",
        6,
        |c| opt(c.mean_err, 2),
    );
    block(
        &mut s,
        t,
        "(c) Truth inside the domain: epochs with no tracking failure in the fleet [epochs with one]",
        17,
        |c| {
            format!(
                "{}/{} [{}/{}]",
                c.contained, c.checked, c.failure_contained, c.failure_epochs
            )
        },
    );
    block(
        &mut s,
        t,
        "(d) Mean boxes / mean time per drone per epoch (own solve + share of cooperation, ms)",
        13,
        |c| format!("{:.0} / {:.1}", c.mean_boxes, c.mean_ms),
    );
    let empty: usize = t.rows.iter().flat_map(|(_, v)| v).map(|c| c.empty).sum();
    if empty > 0 {
        let _ = writeln!(
            s,
            "{empty} empty final domains (inconsistent data), left out of (a) and (b)\n"
        );
    }
    s
}

/// Writes `table1.csv` and `table1.json` to `dir`.
pub fn write_table1(
    dir: &Path,
    t: &Table1,
    epochs: usize,
    coop: &CoopOptions,
    method: &str,
) -> Result<Vec<PathBuf>> {
    let csv_path = dir.join("table1.csv");
    let mut w = csv::Writer::from_path(&csv_path)
        .with_context(|| format!("{}: cannot write", csv_path.display()))?;
    for (_, cells) in &t.rows {
        for c in cells {
            w.serialize(c)
                .with_context(|| format!("{}: cannot write", csv_path.display()))?;
        }
    }
    w.flush()
        .with_context(|| format!("{}: cannot write", csv_path.display()))?;
    let json_path = dir.join("table1.json");
    let json = serde_json::json!({
        "schema": "setloc-table1/1",
        "epochs": epochs,
        "eps": coop.solve.eps,
        "yaw_eps": coop.solve.yaw_eps,
        "method": method,
        "width": WIDTH_DEFINITION,
        "error": "horizontal distance from the centre of the (x, y) bounding box to the truth",
        "containment": "truth (x, y, yaw) inside a box; counted over the epochs where no drone of the fleet has a tracking failure (the others separately)",
        "time": "own solve + cooperation wall time / fleet size, ms",
        "rows": t.rows.iter().map(|(k, cells)| serde_json::json!({"fleet": k, "drones": cells})).collect::<Vec<_>>(),
    });
    std::fs::write(&json_path, serde_json::to_string_pretty(&json)? + "\n")
        .with_context(|| format!("{}: cannot write", json_path.display()))?;
    Ok(vec![csv_path, json_path])
}

/// One row of `epochs.csv`.
#[derive(Serialize)]
struct EpochRow {
    fleet: usize,
    epoch: usize,
    t: f64,
    drone: u32,
    status: &'static str,
    tracking_failure: bool,
    fleet_failure: bool,
    blind: bool,
    own_boxes: usize,
    own_wx: Option<f64>,
    own_wy: Option<f64>,
    own_err: Option<f64>,
    own_contains_truth: Option<bool>,
    boxes: usize,
    wx: Option<f64>,
    wy: Option<f64>,
    err: Option<f64>,
    contains_truth: Option<bool>,
    own_ms: f64,
    coop_ms: f64,
    rounds: u32,
}

/// Writes `epochs.csv` (one row per epoch, fleet size and drone) to `dir`.
pub fn write_epochs_csv(dir: &Path, records: &[DroneEpoch]) -> Result<PathBuf> {
    let path = dir.join("epochs.csv");
    let ctx = || format!("{}: cannot write", path.display());
    let mut w = csv::Writer::from_path(&path).with_context(ctx)?;
    for r in records {
        w.serialize(EpochRow {
            fleet: r.fleet,
            epoch: r.epoch,
            t: r.t,
            drone: r.id,
            status: status_name(r.status),
            tracking_failure: r.tracking_failure,
            fleet_failure: r.fleet_failure,
            blind: r.blind,
            own_boxes: r.own.boxes,
            own_wx: r.own.wx,
            own_wy: r.own.wy,
            own_err: r.own.err,
            own_contains_truth: r.own.contains_truth,
            boxes: r.coop.boxes,
            wx: r.coop.wx,
            wy: r.coop.wy,
            err: r.coop.err,
            contains_truth: r.coop.contains_truth,
            own_ms: r.own_ms,
            coop_ms: r.coop_ms,
            rounds: r.rounds,
        })
        .with_context(ctx)?;
    }
    w.flush().with_context(ctx)?;
    Ok(path)
}
