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

/// The bounds of a run.
#[derive(Clone, Copy, Debug)]
pub struct Bounds {
    /// Range to an anchor, tag to anchor.
    pub anchor: ErrorBound,
    /// Range between two drones' tags.
    pub inter: ErrorBound,
    /// Height above the floor minus the body's height (after the floor bias).
    pub height: ErrorBound,
    /// End of the calibration segment (s).
    pub calibration_end: f64,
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
        let t0 = run
            .ranges
            .first()
            .map(|r| r.t)
            .ok_or("the run has no UWB range")?;
        let t1 = t0 + CALIBRATION_SECONDS;
        let [a, i, h] = errors(run, t0, t1);
        let need = |name: &str, xs: Vec<f64>| {
            bound_of(xs).ok_or_else(|| {
                format!("fewer than 2 {name} in the calibration segment {t0:.1}..{t1:.1} s: no bound can be chosen")
            })
        };
        Ok(Bounds {
            anchor: need("anchor ranges", a)?,
            inter: need("inter-drone ranges", i)?,
            height: need("heights", h)?,
            calibration_end: t1,
        })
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
        [
            ("anchor_range_error", &self.anchor),
            ("inter_drone_range_error", &self.inter),
            ("height_error", &self.height),
        ]
        .into_iter()
        .map(|(name, b)| BoundRecord {
            name: name.into(),
            lo: b.lo,
            hi: b.hi,
            rule: rule(b),
        })
        .collect()
    }
}
