//! The `solve` summary: one line per drone, then the cooperation and the timings.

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
