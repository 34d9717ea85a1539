//! The devkit's combined range file: one `range_data.csv` for the whole fleet (every drone's
//! ranges, and every drone's motion-capture pose at the instant of each range), the devkit's
//! `config/` beside the run's folder.
//!
//! The embedded poses (`r_iw_a_ifo00N`, `q_ai_ifo00N`) are the truth, for calibration and
//! evaluation only; `gt_range` and `bias` are not read (the file's `gt_range` is wrong for
//! anchor ranges). Timestamps are absolute (Unix seconds): the run's clock starts at the first
//! row. There are no heights: the height bound is then unused.

use super::config::Config;
use super::load::{DroneMeasurements, MAX_ROW_GAP, Parts, Pose, Range, malformed};
use crate::ReplayError;
use std::path::Path;

/// The combined file of a run folder.
pub const FILE: &str = "range_data.csv";

/// `[a b c]` (the devkit's numpy print of a vector) as `N` finite numbers.
fn vector<const N: usize>(
    path: &Path,
    line: usize,
    field: &str,
    s: &str,
) -> Result<[f64; N], ReplayError> {
    let inner = s.trim().trim_start_matches('[').trim_end_matches(']');
    let v: Vec<f64> = inner
        .split_whitespace()
        .map(|x| x.parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(|| {
            malformed(
                path,
                line,
                field,
                format!("`{s}` is not a vector of finite numbers"),
            )
        })?;
    v.try_into()
        .map_err(|_| malformed(path, line, field, format!("`{s}`: expected {N} numbers")))
}

/// Reads the run folder `dir` holding [`FILE`]: the drones, their ranges and their truth
/// (`Run::read` merges duplicates and checks the clock, as for the per-drone layout).
pub(super) fn read(dir: &Path, config: &Config) -> Result<Parts, ReplayError> {
    let path = dir.join(FILE);
    let text = crate::read::read_text(&path)?;
    let mut rd = csv::ReaderBuilder::new()
        .flexible(false)
        .from_reader(text.as_bytes());
    let header = rd
        .headers()
        .map_err(|e| malformed(&path, 1, "header", e.to_string()))?
        .clone();
    let col = |n: &str| {
        header
            .iter()
            .position(|h| h.trim() == n)
            .ok_or_else(|| malformed(&path, 1, n, "missing column".into()))
    };
    let (ct, cr, cf, cto) = (
        col("timestamp")?,
        col("range")?,
        col("from_id")?,
        col("to_id")?,
    );
    // The drones: those of tags.yaml whose poses the file carries.
    let mut drones = Vec::new();
    let mut pose_cols = Vec::new();
    for (name, tags) in &config.tags {
        let (Ok(p), Ok(q)) = (col(&format!("r_iw_a_{name}")), col(&format!("q_ai_{name}"))) else {
            continue;
        };
        let height_bias = config
            .height_bias
            .iter()
            .find(|(n, _)| n == name)
            .map_or(0.0, |&(_, b)| b);
        drones.push(DroneMeasurements {
            name: name.clone(),
            tags: tags.clone(),
            height_bias,
            heights: Vec::new(),
        });
        pose_cols.push((p, q));
    }
    if drones.is_empty() {
        return Err(malformed(
            &path,
            1,
            "r_iw_a_ifo001",
            "no drone of tags.yaml has its pose columns (r_iw_a_<name>, q_ai_<name>)".into(),
        ));
    }
    let mut rows: Vec<(f64, Range, Vec<Pose>)> = Vec::new();
    let mut record = csv::StringRecord::new();
    loop {
        let line = rd.position().line() as usize;
        match rd.read_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => return Err(malformed(&path, line, "row", e.to_string())),
        }
        let line = record.position().map_or(line, |p| p.line() as usize);
        let num = |c: usize, n: &str| -> Result<f64, ReplayError> {
            let cell = record.get(c).unwrap_or("").trim();
            cell.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    malformed(&path, line, n, format!("`{cell}` is not a finite number"))
                })
        };
        let id = |c: usize, n: &str| -> Result<u32, ReplayError> {
            let v = num(c, n)?;
            if v < 0.0 || v.fract() != 0.0 || v > u32::MAX as f64 {
                return Err(malformed(
                    &path,
                    line,
                    n,
                    format!("`{v}` is not an id (a non-negative integer)"),
                ));
            }
            let v = v as u32;
            if !config.knows_id(v) {
                return Err(malformed(
                    &path,
                    line,
                    n,
                    format!(
                        "{v}: no anchor of the constellation and no tag of tags.yaml has this id"
                    ),
                ));
            }
            Ok(v)
        };
        let (t, range, from, to) = (
            num(ct, "timestamp")?,
            num(cr, "range")?,
            id(cf, "from_id")?,
            id(cto, "to_id")?,
        );
        if from == to {
            return Err(malformed(
                &path,
                line,
                "to_id",
                format!("{to}: a tag ranging to itself"),
            ));
        }
        let mut poses = Vec::with_capacity(pose_cols.len());
        for (d, &(pc, qc)) in drones.iter().zip(&pose_cols) {
            let pn = format!("r_iw_a_{}", d.name);
            let qn = format!("q_ai_{}", d.name);
            poses.push(Pose {
                t,
                p: vector::<3>(&path, line, &pn, record.get(pc).unwrap_or(""))?,
                q: vector::<4>(&path, line, &qn, record.get(qc).unwrap_or(""))?,
            });
        }
        rows.push((t, Range { t, range, from, to }, poses));
    }
    if rows.is_empty() {
        return Err(malformed(
            &path,
            0,
            "timestamp",
            "the file has no data rows".into(),
        ));
    }
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    // One clock from the first row; a gap of more than an hour is a far-off timestamp.
    let t0 = rows[0].0;
    for w in rows.windows(2) {
        if w[1].0 - w[0].0 > MAX_ROW_GAP {
            return Err(malformed(
                &path,
                0,
                "timestamp",
                format!(
                    "{} is {} s after the row before it in time ({}): a far-off timestamp",
                    w[1].0,
                    w[1].0 - w[0].0,
                    w[0].0
                ),
            ));
        }
    }
    let mut ranges = Vec::with_capacity(rows.len());
    let mut truth: Vec<Vec<Pose>> = vec![Vec::with_capacity(rows.len()); drones.len()];
    for (t, mut r, poses) in rows {
        let t = t - t0;
        r.t = t;
        ranges.push(r);
        for (tr, mut p) in truth.iter_mut().zip(poses) {
            p.t = t;
            if tr.last().is_none_or(|l: &Pose| l.t < t) {
                tr.push(p);
            }
        }
    }
    Ok((drones, ranges, truth))
}
