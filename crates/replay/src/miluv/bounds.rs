//! Measurement bounds chosen from the data: quantiles of the errors on a calibration segment
//! at the start of the run (truth used there only), never on the evaluated part.

use super::load::Run;
use super::truth::{pose_at, tag_position};
use crate::BoundRecord;

/// Length of the calibration segment from the first measurement (s); evaluation starts after.
pub const CALIBRATION_SECONDS: f64 = 20.0;

/// The error quantiles that bound each measurement kind (the rest are outliers, left to the
/// relaxed intersection).
const LOWER_QUANTILE: f64 = 0.01;
const UPPER_QUANTILE: f64 = 0.99;

/// Longest gap in the motion capture across which the truth is interpolated (s).
pub const MAX_TRUTH_GAP: f64 = 0.1;

pub use setloc_track::ErrorBound;

/// Where a bound came from.
#[derive(Clone, Debug, PartialEq)]
pub enum Origin {
    /// The run's own calibration segment.
    Calibrated,
    /// A bounds file another replay wrote (`--bounds FILE`).
    File(String),
    /// The run has no measurement of this kind: the bound is never used.
    Unused,
}

/// The bounds of a run.
#[derive(Clone, Debug)]
pub struct Bounds {
    /// Range to an anchor, tag to anchor.
    pub anchor: ErrorBound,
    /// Range between two drones' tags.
    pub inter: ErrorBound,
    /// Height above the floor minus the body's height (after the floor bias).
    pub height: ErrorBound,
    /// End of the calibration segment (s).
    pub calibration_end: f64,
    /// Where `anchor`, `inter` and `height` came from.
    pub origin: [Origin; 3],
}

/// The names of the three bounds, in `summary.json` and a bounds file.
pub const BOUND_NAMES: [&str; 3] = [
    "anchor_range_error",
    "inter_drone_range_error",
    "height_error",
];

/// Bounds read from a file another replay wrote (`bounds.json`), by name.
#[derive(Clone, Debug, Default)]
pub struct BoundsFile {
    /// The file, as named in the records.
    pub path: String,
    /// Each bound by name.
    pub bounds: Vec<(String, ErrorBound)>,
}

/// The `schema` of a bounds file.
pub const BOUNDS_SCHEMA: &str = "setloc-bounds/1";

impl BoundsFile {
    /// Reads a bounds file; an error names the file, the field and the value.
    pub fn read(path: &std::path::Path) -> Result<BoundsFile, crate::ReplayError> {
        let bad = |field: &str, message: String| crate::ReplayError::Malformed {
            path: path.to_path_buf(),
            line: 0,
            field: field.into(),
            message,
        };
        let text = crate::read::read_text(path)?;
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| bad("json", e.to_string()))?;
        if v["schema"] != BOUNDS_SCHEMA {
            return Err(bad(
                "schema",
                format!("{}: expected {BOUNDS_SCHEMA:?}", v["schema"]),
            ));
        }
        let list = v["bounds"]
            .as_array()
            .ok_or_else(|| bad("bounds", "missing or not a list".into()))?;
        let mut bounds = Vec::new();
        for (k, b) in list.iter().enumerate() {
            let num = |f: &str| {
                b[f].as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
                    bad(
                        &format!("bounds[{k}].{f}"),
                        format!("{}: not a finite number", b[f]),
                    )
                })
            };
            let name = b["name"]
                .as_str()
                .ok_or_else(|| bad(&format!("bounds[{k}].name"), "missing".into()))?;
            let e = ErrorBound {
                lo: num("lo")?,
                hi: num("hi")?,
                mean: num("mean")?,
                std: num("std")?,
                samples: num("samples")? as usize,
            };
            if e.lo > e.hi || e.std < 0.0 {
                return Err(bad(
                    &format!("bounds[{k}]"),
                    format!("lo {} > hi {} or std {} < 0", e.lo, e.hi, e.std),
                ));
            }
            bounds.push((name.to_string(), e));
        }
        Ok(BoundsFile {
            path: path.display().to_string(),
            bounds,
        })
    }

    fn get(&self, name: &str) -> Option<ErrorBound> {
        self.bounds.iter().find(|(n, _)| n == name).map(|(_, b)| *b)
    }
}

/// Which drone and lever arm a tag id belongs to.
pub fn tag_owner(run: &Run, id: u32) -> Option<(usize, [f64; 3])> {
    run.drones
        .iter()
        .enumerate()
        .find_map(|(k, d)| d.tags.iter().find(|t| t.id == id).map(|t| (k, t.lever)))
}

/// The anchor position of an id.
pub fn anchor_position(run: &Run, id: u32) -> Option<[f64; 3]> {
    run.config
        .anchors
        .iter()
        .find(|a| a.id == id)
        .map(|a| a.position)
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Errors (measured − true) of the ranges and heights in `[t0, t1)`: anchor, inter, height.
pub fn errors(run: &Run, t0: f64, t1: f64) -> [Vec<f64>; 3] {
    let mut out: [Vec<f64>; 3] = Default::default();
    for r in run.ranges.iter().filter(|r| r.t >= t0 && r.t < t1) {
        let Some((i, li)) = tag_owner(run, r.from) else {
            continue;
        };
        let Some(pi) = pose_at(&run.truth[i], r.t, MAX_TRUTH_GAP) else {
            continue;
        };
        let a = tag_position(&pi, li);
        if let Some(anchor) = anchor_position(run, r.to) {
            out[0].push(r.range - dist(a, anchor));
        } else if let Some((j, lj)) = tag_owner(run, r.to) {
            let Some(pj) = pose_at(&run.truth[j], r.t, MAX_TRUTH_GAP) else {
                continue;
            };
            out[1].push(r.range - dist(a, tag_position(&pj, lj)));
        }
    }
    for (k, d) in run.drones.iter().enumerate() {
        for h in d.heights.iter().filter(|h| h.t >= t0 && h.t < t1) {
            if let Some(p) = pose_at(&run.truth[k], h.t, MAX_TRUTH_GAP) {
                out[2].push(h.range - d.height_bias - p.p[2]);
            }
        }
    }
    out
}

/// The `q`-quantile of sorted `xs` (linear interpolation between order statistics).
pub fn quantile(xs: &[f64], q: f64) -> f64 {
    let pos = q * (xs.len() - 1) as f64;
    let (i, f) = (pos.floor() as usize, pos.fract());
    if i + 1 < xs.len() {
        xs[i] + f * (xs[i + 1] - xs[i])
    } else {
        xs[xs.len() - 1]
    }
}

fn bound_of(mut xs: Vec<f64>) -> Option<ErrorBound> {
    if xs.len() < 2 {
        return None;
    }
    xs.sort_by(f64::total_cmp);
    let mean = xs.iter().sum::<f64>() / xs.len() as f64;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (xs.len() - 1) as f64;
    Some(ErrorBound {
        lo: quantile(&xs, LOWER_QUANTILE),
        hi: quantile(&xs, UPPER_QUANTILE),
        mean,
        std: var.sqrt(),
        samples: xs.len(),
    })
}

impl Bounds {
    /// The bounds from the calibration segment of `run`, or the reason there are none.
    pub fn from_calibration(run: &Run) -> Result<Bounds, String> {
        Self::from_calibration_or(run, None)
    }

    /// The bounds of `run`: each kind `file` gives from there (bounds chosen on another
    /// recording), the others from the run's calibration segment; a kind the run has no
    /// measurement of at all is unused (no error). Otherwise the reason there are none.
    pub fn from_calibration_or(run: &Run, file: Option<&BoundsFile>) -> Result<Bounds, String> {
        let t0 = run
            .ranges
            .first()
            .map(|r| r.t)
            .ok_or("the run has no UWB range")?;
        let t1 = t0 + CALIBRATION_SECONDS;
        let [a, i, h] = errors(run, t0, t1);
        let drone_of = |id: u32| tag_owner(run, id).map(|(k, _)| k);
        let present = [
            run.ranges
                .iter()
                .any(|r| anchor_position(run, r.to).is_some()),
            run.ranges.iter().any(
                |r| matches!((drone_of(r.from), drone_of(r.to)), (Some(x), Some(y)) if x != y),
            ),
            run.drones.iter().any(|d| !d.heights.is_empty()),
        ];
        let mut origin = [Origin::Calibrated, Origin::Calibrated, Origin::Calibrated];
        let mut pick = |k: usize, what: &str, xs: Vec<f64>| -> Result<ErrorBound, String> {
            // A bound the file gives wins: no evaluated instant then chose its own bounds.
            if let Some(b) = file.and_then(|f| f.get(BOUND_NAMES[k])) {
                origin[k] = Origin::File(file.map(|f| f.path.clone()).unwrap_or_default());
                return Ok(b);
            }
            if let Some(b) = bound_of(xs) {
                return Ok(b);
            }
            if !present[k] {
                origin[k] = Origin::Unused;
                return Ok(ErrorBound {
                    lo: 0.0,
                    hi: 0.0,
                    mean: 0.0,
                    std: 0.0,
                    samples: 0,
                });
            }
            Err(format!(
                "fewer than 2 {what} in the calibration segment {t0:.1}..{t1:.1} s: no bound can be chosen \
                 (pass --bounds FILE, the bounds.json of a replay of another recording, to take it from there)"
            ))
        };
        let anchor = pick(0, "anchor ranges", a)?;
        let inter = pick(1, "inter-drone ranges", i)?;
        let height = pick(2, "heights", h)?;
        Ok(Bounds {
            anchor,
            inter,
            height,
            calibration_end: t1,
            origin,
        })
    }

    /// The bounds as a bounds file (`bounds.json`) another replay can read.
    pub fn to_file_json(&self) -> serde_json::Value {
        let list: Vec<serde_json::Value> = [&self.anchor, &self.inter, &self.height]
            .iter()
            .zip(BOUND_NAMES)
            .zip(&self.origin)
            .filter(|(_, o)| **o != Origin::Unused)
            .map(|((b, name), _)| {
                serde_json::json!({
                    "name": name, "lo": b.lo, "hi": b.hi, "mean": b.mean, "std": b.std,
                    "samples": b.samples,
                })
            })
            .collect();
        serde_json::json!({ "schema": BOUNDS_SCHEMA, "layout": "miluv", "bounds": list })
    }

    /// The bounds as recorded in a [`crate::Replay`].
    pub fn records(&self) -> Vec<BoundRecord> {
        let rule = |b: &ErrorBound| {
            format!(
                "{:.0}st..{:.0}th percentile of the errors (measured - motion capture) of the {} calibration samples in the first {CALIBRATION_SECONDS} s; evaluation after",
                LOWER_QUANTILE * 100.0,
                UPPER_QUANTILE * 100.0,
                b.samples
            )
        };
        [&self.anchor, &self.inter, &self.height]
            .into_iter()
            .zip(BOUND_NAMES)
            .zip(&self.origin)
            .map(|((b, name), o)| BoundRecord {
                name: name.into(),
                lo: b.lo,
                hi: b.hi,
                rule: match o {
                    Origin::Calibrated => rule(b),
                    Origin::File(f) => format!(
                        "taken from {f} (--bounds: chosen on another recording from {} samples)",
                        b.samples
                    ),
                    Origin::Unused => "unused: the run has no such measurement".into(),
                },
            })
            .collect()
    }
}
