//! The `solve` summary: one line per drone, the suspicions of fault-tolerant cooperation, then
//! the cooperation and the timings.

use setloc_coop::EpochResult;
use setloc_model::ResultFile;
use setloc_model::result::Box3;
use std::fmt::Write;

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
            d.status.name(),
            d.boxes.len(),
            widths(&d.hull_before_coop),
            widths(&d.hull),
            d.solve_ms
        );
    }
    let relaxed: Vec<String> = r
        .drones
        .iter()
        .filter(|d| d.max_outliers > 0)
        .map(|d| format!("drone {}: q = {}", d.id, d.max_outliers))
        .collect();
    if !relaxed.is_empty() {
        let _ = writeln!(
            s,
            "outliers tolerated: {}; each domain holds the truth if at most q of that drone's \
             measurements are wrong",
            relaxed.join(", ")
        );
    }
    let stopped: Vec<String> = (r.drones.iter())
        .filter(|d| d.budget_stopped)
        .map(|d| d.id.to_string())
        .collect();
    if !stopped.is_empty() {
        let _ = writeln!(
            s,
            "box budget reached (--max-boxes) by drone {}: each such domain still holds every \
             feasible pose, but is coarser than eps where the paving stopped (budget_stopped in \
             the result)",
            stopped.join(", ")
        );
    }
    for line in suspicions(r) {
        let _ = writeln!(s, "{line}");
    }
    for line in tolerated(r) {
        let _ = writeln!(s, "{line}");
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

/// One line per drone that suspected something in fault-tolerant cooperation.
fn suspicions(r: &ResultFile) -> Vec<String> {
    let mut out = Vec::new();
    for d in &r.drones {
        let mut what = Vec::new();
        if d.suspects_own_tracker {
            what.push(
                "suspects its own tracker (image refuted by its neighbours; fell back to base \
                 distance + neighbours)"
                    .to_string(),
            );
        }
        if !d.suspected_neighbours.is_empty() {
            let ids: Vec<String> = d.suspected_neighbours.iter().map(u32::to_string).collect();
            what.push(format!(
                "finds neighbour{} {} inconsistent with its domain",
                if ids.len() > 1 { "s" } else { "" },
                ids.join(", ")
            ));
        }
        if !what.is_empty() {
            out.push(format!("drone {} {}", d.id, what.join("; ")));
        }
    }
    out
}

/// How many wrong neighbours the drones tolerated, grouped by q (ids listed for small groups):
/// e.g. `wrong neighbours tolerated: q=0 for 97 drones, q=1 for 3 (ids 4, 7, 9)`; and as
/// much for the too-long ranges (`--max-nlos-ranges`), when asked for.
fn tolerated(r: &ResultFile) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(g) = grouped(r, "q", |d| d.faulty_neighbours_tolerated) {
        out.push(format!("wrong neighbours tolerated: {g}"));
    }
    if let Some(g) = grouped(r, "n", |d| d.nlos_ranges_tolerated) {
        out.push(format!("too-long ranges tolerated beyond them: {g}"));
    }
    out
}

/// The drones grouped by `value` (all must have one): `q=0 for 97 drones, q=1 for 3 (ids 4,
/// 7, 9)` with `name` q.
fn grouped(
    r: &ResultFile,
    name: &str,
    value: impl Fn(&setloc_model::DroneResult) -> Option<usize>,
) -> Option<String> {
    let mut by_q: std::collections::BTreeMap<usize, Vec<u32>> = Default::default();
    for d in &r.drones {
        by_q.entry(value(d)?).or_default().push(d.id);
    }
    let groups: Vec<String> = by_q
        .iter()
        .map(|(q, ids)| {
            let n = ids.len();
            let who = if n <= 10 {
                let ids: Vec<String> = ids.iter().map(u32::to_string).collect();
                format!(" (id{} {})", if n > 1 { "s" } else { "" }, ids.join(", "))
            } else {
                String::new()
            };
            format!(
                "{name}={q} for {n} drone{}{who}",
                if n > 1 { "s" } else { "" }
            )
        })
        .collect();
    (!groups.is_empty()).then(|| groups.join(", "))
}
