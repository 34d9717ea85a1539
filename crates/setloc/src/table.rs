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
    for line in suspicions(r) {
        let _ = writeln!(s, "{line}");
    }
    let tolerated: Vec<String> = r
        .drones
        .iter()
        .filter_map(|d| Some(format!("{}:{}", d.id, d.faulty_neighbours_tolerated?)))
        .collect();
    if !tolerated.is_empty() {
        let _ = writeln!(
            s,
            "wrong neighbours tolerated (id:q): {}",
            tolerated.join(" ")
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
