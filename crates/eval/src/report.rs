//! The evaluation's outputs: Table 1 as text ([`table1_text`], printed by the CLI) and as files
//! (`table1.csv`, `table1.json`: [`write_table1`]; one row per drone-epoch in `epochs.csv`:
//! [`write_epochs_csv`]); Table 2, the fault summary, likewise ([`faults_text`],
//! `faults.csv`, `faults.json`: [`write_faults`]).

use serde::Serialize;
use setloc_coop::{CoopOptions, Refinement};
use std::fmt::Write;
use std::path::{Path, PathBuf};

use crate::EvalError;
use crate::faults::FaultSummary;
use crate::record::DroneEpoch;
use crate::table1::{CellStats, Table1};

/// The name of a refinement method in the tables (`contract`, `repave`).
pub fn method_name(m: Refinement) -> &'static str {
    match m {
        Refinement::Contract => "contract",
        Refinement::Repave => "repave",
    }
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

/// Table 1 as text (printed by `eval` and `demo`): (a) widths, (b) errors as in the paper,
/// then containment and cost; `epochs` evaluated with the options `coop`.
pub fn table1_text(t: &Table1, epochs: usize, coop: &CoopOptions) -> String {
    let (eps, method) = (coop.solve.eps, method_name(coop.method));
    let faulty = if coop.max_faulty_neighbours.is_plain() && coop.max_nlos_ranges.is_none() {
        String::new()
    } else if coop.max_nlos_ranges.is_none() {
        format!(
            ", faulty neighbours tolerated {}",
            coop.max_faulty_neighbours
        )
    } else {
        format!(
            ", faulty neighbours tolerated {}, NLOS ranges {}",
            coop.max_faulty_neighbours, coop.max_nlos_ranges
        )
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Table 1: horizontal position statistics for groups of 1 to n drones, means over {epochs} \
         epochs (eps {eps}, method {method}{faulty})\nguarantee: {}\n",
        coop.guarantee()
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
    let stopped: usize = t
        .rows
        .iter()
        .flat_map(|(_, v)| v)
        .map(|c| c.budget_stopped)
        .sum();
    if stopped > 0 {
        let _ = writeln!(
            s,
            "{stopped} drone-epochs with a paving stopped at its box budget (--max-boxes): their \
             domains are sound but coarser than eps there (budget_stopped in epochs.csv)\n"
        );
    }
    s
}

/// Writes `table1.csv` and `table1.json` to `dir` (which must exist); returns their paths.
pub fn write_table1(
    dir: &Path,
    t: &Table1,
    epochs: usize,
    coop: &CoopOptions,
) -> Result<Vec<PathBuf>, EvalError> {
    let csv_path = dir.join("table1.csv");
    write_csv(&csv_path, t.rows.iter().flat_map(|(_, cells)| cells))?;
    let json_path = dir.join("table1.json");
    let json = serde_json::json!({
        "schema": "setloc-table1/1",
        "epochs": epochs,
        "eps": coop.solve.eps,
        "yaw_eps": coop.solve.yaw_eps,
        "method": method_name(coop.method),
        "max_outliers": coop.solve.max_outliers.to_string(),
        "max_faulty_neighbours": coop.max_faulty_neighbours.to_string(),
        "max_nlos_ranges": coop.max_nlos_ranges.to_string(),
        "guarantee": coop.guarantee(),
        "width": WIDTH_DEFINITION,
        "error": "horizontal distance from the centre of the (x, y) bounding box to the truth",
        "containment": "truth (x, y, yaw) inside a box; counted over the epochs where no drone of the fleet has a tracking failure (the others separately)",
        "time": "own solve + cooperation wall time / fleet size, ms",
        "rows": t.rows.iter().map(|(k, cells)| serde_json::json!({"fleet": k, "drones": cells})).collect::<Vec<_>>(),
    });
    write_json(&json_path, &json)?;
    Ok(vec![csv_path, json_path])
}

/// Writes `rows` as CSV to `path` (a header from the first row's fields).
fn write_csv<R: Serialize>(
    path: &Path,
    rows: impl IntoIterator<Item = R>,
) -> Result<(), EvalError> {
    let err = |source| EvalError::Csv {
        path: path.to_path_buf(),
        source,
    };
    let mut w = csv::Writer::from_path(path).map_err(err)?;
    for r in rows {
        w.serialize(r).map_err(err)?;
    }
    w.flush().map_err(|e| err(e.into()))
}

/// Writes `json` pretty-printed, with a final newline, to `path`.
fn write_json(path: &Path, json: &serde_json::Value) -> Result<(), EvalError> {
    // A `Value` of strings and finite numbers always serialises.
    let text = serde_json::to_string_pretty(json).expect("a JSON value serialises") + "\n";
    std::fs::write(path, text).map_err(|source| EvalError::Write {
        path: path.to_path_buf(),
        source,
    })
}

fn share(n: usize, of: usize) -> String {
    if of == 0 {
        "-".to_string()
    } else {
        format!("{n}/{of} ({:.1}%)", 100.0 * n as f64 / of as f64)
    }
}

/// Table 2 as text (printed by `eval` and `demo` after Table 1).
pub fn faults_text(t: &FaultSummary, epochs: usize) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Table 2: fault summary over {epochs} epochs: drone-epochs whose own measurements all \
         hold their bounds (healthy) and the others (faulty), after cooperation\n"
    );
    let _ = writeln!(
        s,
        "{:<8} {:>22} {:>6} {:>23} {:>9} {:>9} {:>22} {:>6} {:>6} {:>8} {:>17} {:>14} {:>25} {:>22} {:>10} {:>8}",
        "",
        "healthy: truth inside",
        "empty",
        "h+ranges: truth inside",
        "width m",
        "own w. m",
        "faulty: truth inside",
        "empty",
        "w.box",
        "ms/drone",
        "nbr alarms t/f/m",
        "own t/f/m",
        "guaranteed: truth inside",
        "locally: truth inside",
        "h. outside",
        "stopped"
    );
    for r in &t.rows {
        let _ = writeln!(
            s,
            "{:<8} {:>22} {:>6} {:>23} {:>9} {:>9} {:>22} {:>6} {:>6} {:>8.1} {:>17} {:>14} {:>25} {:>22} {:>10} {:>8}",
            fleet_label(r.fleet),
            share(r.healthy_contained, r.healthy),
            r.healthy_empty,
            share(r.healthy_ranges_contained, r.healthy_ranges),
            opt(r.healthy_mean_width, 3),
            opt(r.healthy_own_mean_width, 3),
            share(r.faulty_contained, r.faulty),
            r.faulty_empty,
            r.sent_wrong_box,
            r.mean_ms,
            format!("{}/{}/{}", r.true_alarms, r.false_alarms, r.missed_alarms),
            format!(
                "{}/{}/{}",
                r.own_true_alarms, r.own_false_alarms, r.own_missed
            ),
            share(r.guaranteed_contained, r.guaranteed),
            share(r.guaranteed_local_contained, r.guaranteed_local),
            r.healthy_unguaranteed,
            r.budget_stopped
        );
    }
    let _ = writeln!(
        s,
        "\n(h+ranges: the healthy drone-epochs whose inter-drone ranges hold their bounds too (all \
         the drone's own measurements); width: mean max(wx, wy) of the healthy non-empty \
         domains after cooperation; own w.: \
         of their own domains before it; w.box: drone-epochs that broadcast a wrong box; nbr \
         alarms: suspected neighbours whose box or distance misses the truth (t), suspected \
         neighbours that hold it (f), wrong neighbours not suspected (m); own: suspicions of the \
         own tracker by a drone with a bad own measurement (t) or none (f), wrong own domains \
         kept unsuspected (m); guaranteed: drone-epochs under the guarantee's assumption — its \
         own solve's unrelaxed measurements hold and at most its q of the others fail, and at \
         most its tolerated number of neighbours have a bad distance or are not themselves \
         guaranteed senders of their true box — all must hold the truth; locally: own solve as \
         above and at most the tolerated number of wrong constraints received (boxes actually \
         sent, distances) — all must hold the truth; h. outside: healthy drone-epochs outside \
         the first assumption; stopped: drone-epochs with a paving stopped at its box budget, \
         whose sound domain is coarser than eps there)\n"
    );
    s
}

/// Writes `faults.csv` and `faults.json` (Table 2) to `dir` (which must exist); returns their
/// paths.
pub fn write_faults(
    dir: &Path,
    t: &FaultSummary,
    epochs: usize,
    coop: &CoopOptions,
) -> Result<Vec<PathBuf>, EvalError> {
    let csv_path = dir.join("faults.csv");
    write_csv(&csv_path, &t.rows)?;
    let json_path = dir.join("faults.json");
    let json = serde_json::json!({
        "schema": "setloc-faults/1",
        "epochs": epochs,
        "eps": coop.solve.eps,
        "yaw_eps": coop.solve.yaw_eps,
        "method": method_name(coop.method),
        "healthy": "drone-epochs whose own measurements (those of the own solve: z, roll, pitch, priors, base range, image points) all hold their bounds, from the dataset's truth; faulty: the others. Inter-drone ranges count with the neighbours (epochs.csv: n_bad_ranges, n_faulty_neighbours); healthy_ranges: the healthy ones whose inter-drone ranges hold their bounds too (all the drone's own measurements, its UWB ranges to its neighbours included)",
        "containment": "truth (x, y, yaw) inside a box of the final domain (after cooperation); an empty domain does not contain it",
        "width": WIDTH_DEFINITION,
        "own_width": "the same for the healthy drone-epochs' own domains, before cooperation",
        "sent_wrong_box": "drone-epochs that broadcast a wrong position box (injected)",
        "time": "own solve + cooperation wall time / fleet size, ms",
        "max_outliers": coop.solve.max_outliers.to_string(),
        "max_faulty_neighbours": coop.max_faulty_neighbours.to_string(),
        "max_nlos_ranges": coop.max_nlos_ranges.to_string(),
        "guarantee": coop.guarantee(),
        "assumption": "guaranteed: the drone's own measurements that no solve relaxes (z, roll, pitch, priors) hold, at most the q its own solve used (max_outliers, or the q auto found) of its image points and base range are wrong (after a base-only fallback: the base range holds), and, with t its tolerated number of wrong neighbours (max_faulty_neighbours of its neighbour count; 0 with auto) and n its tolerated number of too-long ranges (max_nlos_ranges of its neighbour count), W the neighbours that are not trusted senders or whose distance is too short (the true distance above its bound) and L the trusted senders whose distance is too long (the true distance below its bound): |W| <= t and |W| + |L| <= t + n (a trusted sender is guaranteed itself and broadcasts its true box, the largest such set; with n = 0: at most t neighbours untrusted). Under this assumption the final domain holds the truth; guaranteed_contained must equal guaranteed. healthy_unguaranteed: healthy drone-epochs for which it fails. guaranteed_local: the own solve's part as above and, among the neighbour constraints actually received, at most t + n wrong (a box sent that misses the sender's truth, or a distance outside its bound) of which at most t other than a right box with a too-long distance; guaranteed_local_contained must equal guaranteed_local",
        "alarms": "true_alarms: suspected neighbours whose final broadcast box misses their true position or whose measured distance misses the true one; false_alarms: suspected neighbours whose constraint holds the truth; missed_alarms: wrong neighbour constraints (non-empty box) not suspected; own_true_alarms / own_false_alarms: drones suspecting their own tracker with / without a bad own measurement; own_missed: non-empty own domains without the truth kept unsuspected",
        "rows": &t.rows,
    });
    write_json(&json_path, &json)?;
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
    // Ground truth of the faults, last: the columns before are as they always were.
    own_bounds_hold: Option<bool>,
    n_bad_meas: Option<usize>,
    n_bad_ranges: Option<usize>,
    n_faulty_neighbours: Option<usize>,
    sent_wrong_box: bool,
    // Detections against the truth (crate::detections), after the fault truth.
    n_suspected: usize,
    n_true_alarms: Option<usize>,
    n_false_alarms: Option<usize>,
    n_missed_alarms: Option<usize>,
    n_unclear: Option<usize>,
    suspects_own_tracker: bool,
    own_alarm_true: Option<bool>,
    own_missed: Option<bool>,
    // The guarantee's assumption (crate::guarantee).
    own_covered: Option<bool>,
    guaranteed: Option<bool>,
    guaranteed_local: Option<bool>,
    rejected_neighbours: bool,
    budget_stopped: bool,
}

/// Writes `epochs.csv` (one row per epoch, fleet size and drone) to `dir`; returns its path.
pub fn write_epochs_csv(dir: &Path, records: &[DroneEpoch]) -> Result<PathBuf, EvalError> {
    let path = dir.join("epochs.csv");
    let rows = records.iter().map(|r| EpochRow {
        fleet: r.fleet,
        epoch: r.epoch,
        t: r.t,
        drone: r.id,
        status: r.status.name(),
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
        own_bounds_hold: r.own_bounds_hold,
        n_bad_meas: r.n_bad_meas,
        n_bad_ranges: r.n_bad_ranges,
        n_faulty_neighbours: r.n_faulty_neighbours,
        sent_wrong_box: r.sent_wrong_box,
        n_suspected: r.suspected_neighbours.len(),
        n_true_alarms: r.true_alarms,
        n_false_alarms: r.false_alarms,
        n_missed_alarms: r.missed_alarms,
        n_unclear: r.unclear_neighbours,
        suspects_own_tracker: r.suspects_own_tracker,
        own_alarm_true: r.own_alarm_true,
        own_missed: r.own_missed,
        own_covered: r.own_covered,
        guaranteed: r.guaranteed,
        guaranteed_local: r.guaranteed_local,
        rejected_neighbours: r.rejected_neighbours,
        budget_stopped: r.budget_stopped,
    });
    write_csv(&path, rows)?;
    Ok(path)
}
