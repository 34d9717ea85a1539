//! The run's CSV files, read by column name: only the columns named here are ever parsed.
//!
//! `uwb_range.csv` also carries columns derived from the motion capture (`gt_range`, `bias`,
//! `r_iw_a_*`, `q_ai_*`): they are never read, so they cannot reach the estimator (the test
//! `miluv_truth_columns` replaces them with garbage and gets a bit-identical track).

use super::config::{Config, config_dir_of};
use crate::ReplayError;
use std::path::{Path, PathBuf};

/// One two-way range between a tag and an anchor or another drone's tag.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// Time (s, the run's clock).
    pub t: f64,
    /// Calibrated range (m).
    pub range: f64,
    /// Initiating tag id.
    pub from: u32,
    /// Responding tag or anchor id.
    pub to: u32,
}

/// One height measurement (downward range to the floor).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Height {
    /// Time (s).
    pub t: f64,
    /// Range to the floor (m).
    pub range: f64,
}

/// One motion-capture pose (evaluation and calibration only).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Time (s).
    pub t: f64,
    /// Position (m).
    pub p: [f64; 3],
    /// Orientation quaternion `(x, y, z, w)`.
    pub q: [f64; 4],
}

/// What the estimators may see of one drone.
#[derive(Clone, Debug)]
pub struct DroneMeasurements {
    /// Drone name (`ifo001`).
    pub name: String,
    /// Its tags.
    pub tags: Vec<super::config::Tag>,
    /// Floor offset subtracted from the heights (m).
    pub height_bias: f64,
    /// Its heights, in time order.
    pub heights: Vec<Height>,
}

/// A loaded run: the measurements, and the truth kept apart from them.
#[derive(Clone, Debug)]
pub struct Run {
    /// Anchors, tags and biases.
    pub config: Config,
    /// Per drone (in name order), its own measurements.
    pub drones: Vec<DroneMeasurements>,
    /// Every range of the run once (an inter-drone range is logged by both drones), in time
    /// order.
    pub ranges: Vec<Range>,
    /// Per drone, the motion capture: **evaluation and calibration only**.
    pub truth: Vec<Vec<Pose>>,
    /// Ranges left out because one end is a tag of a drone `tags.yaml` lists but the run
    /// does not hold (its `ifo00N/` folder is absent): counted and stated, not used.
    pub absent_drone_ranges: usize,
}

impl Run {
    /// Reads the run directory `dir` (with the devkit's `config/` beside it).
    pub fn read(dir: &Path) -> Result<Run, ReplayError> {
        let run_name = dir
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default()
            .to_string();
        let config = Config::read(&config_dir_of(dir), &run_name)?;
        let (drones, ranges, truth) =
            if dir.join(super::combined::FILE).is_file() && !dir.join("ifo001").is_dir() {
                super::combined::read(dir, &config)?
            } else {
                read_drone_folders(dir, &config)?
            };
        Self::from_parts(dir, config, drones, ranges, truth)
    }

    /// The run of `drones`, their `ranges` and their `truth` as a layout read them: duplicate
    /// ranges merged, ranges to a drone the run lacks counted and left out, one clock checked.
    fn from_parts(
        dir: &Path,
        config: Config,
        drones: Vec<DroneMeasurements>,
        mut ranges: Vec<Range>,
        truth: Vec<Vec<Pose>>,
    ) -> Result<Run, ReplayError> {
        if drones.is_empty() {
            return Err(ReplayError::UnknownLayout {
                dir: dir.to_path_buf(),
            });
        }
        // Both drones log an inter-drone range, with the same time and value: keep one.
        ranges.sort_by(|a, b| {
            a.t.total_cmp(&b.t)
                .then(a.from.cmp(&b.from))
                .then(a.to.cmp(&b.to))
        });
        ranges.dedup_by(|a, b| a == b);
        let present = |id: u32| {
            config.anchors.iter().any(|a| a.id == id)
                || drones.iter().any(|d| d.tags.iter().any(|t| t.id == id))
        };
        let before = ranges.len();
        ranges.retain(|r| present(r.from) && present(r.to));
        let absent_drone_ranges = before - ranges.len();
        // Every file of a run on one clock: a span longer than a day is a far-off timestamp.
        let mut span = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            String::new(),
            String::new(),
        );
        let mut widen = |t0: f64, t1: f64, what: String| {
            if t0 < span.0 {
                span.0 = t0;
                span.2 = what.clone();
            }
            if t1 > span.1 {
                span.1 = t1;
                span.3 = what;
            }
        };
        if let (Some(a), Some(b)) = (ranges.first(), ranges.last()) {
            widen(a.t, b.t, "uwb_range.csv".into());
        }
        for (d, poses) in drones.iter().zip(&truth) {
            if let (Some(a), Some(b)) = (d.heights.first(), d.heights.last()) {
                widen(a.t, b.t, format!("{}/height.csv", d.name));
            }
            if let (Some(a), Some(b)) = (poses.first(), poses.last()) {
                widen(a.t, b.t, format!("{}/mocap.csv", d.name));
            }
        }
        if span.1 - span.0 > MAX_SPAN {
            return Err(malformed(
                dir,
                0,
                "timestamp",
                format!(
                    "the run's files span {} s ({} in {} to {} in {}), more than {MAX_SPAN} s: a far-off timestamp",
                    span.1 - span.0,
                    span.0,
                    span.2,
                    span.1,
                    span.3
                ),
            ));
        }
        Ok(Run {
            config,
            drones,
            ranges,
            truth,
            absent_drone_ranges,
        })
    }
}

/// What a layout's reader gives [`Run::read`]: the drones, their ranges, their truth.
pub(super) type Parts = (Vec<DroneMeasurements>, Vec<Range>, Vec<Vec<Pose>>);

/// The per-drone layout: `ifo00N/` folders (uwb_range.csv, height.csv, mocap.csv).
fn read_drone_folders(dir: &Path, config: &Config) -> Result<Parts, ReplayError> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map_err(|source| ReplayError::Io {
            path: dir.to_path_buf(),
            source,
        })?
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .filter_map(|e| e.file_name().to_str().map(str::to_string))
        .filter(|n| n.starts_with("ifo"))
        .collect();
    names.sort();
    let mut drones = Vec::new();
    let mut ranges = Vec::new();
    let mut truth = Vec::new();
    for name in names {
        let d = dir.join(&name);
        let tags = config
            .tags
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, t)| t.clone())
            .ok_or_else(|| ReplayError::Malformed {
                path: config_dir_of(dir).join("uwb/tags.yaml"),
                line: 0,
                field: name.clone(),
                message: "no tags for this drone".into(),
            })?;
        let height_bias = config
            .height_bias
            .iter()
            .find(|(n, _)| *n == name)
            .map(|&(_, b)| b)
            .ok_or_else(|| ReplayError::Malformed {
                path: config_dir_of(dir).join("height/bias.yaml"),
                line: 0,
                field: name.clone(),
                message: "no height bias for this drone".into(),
            })?;
        ranges.extend(read_ranges(&d.join("uwb_range.csv"), config)?);
        let heights = read_rows(&d.join("height.csv"), &["timestamp", "range"], |v| Height {
            t: v[0],
            range: v[1],
        })?;
        truth.push(read_rows(
            &d.join("mocap.csv"),
            &[
                "timestamp",
                "pose.position.x",
                "pose.position.y",
                "pose.position.z",
                "pose.orientation.x",
                "pose.orientation.y",
                "pose.orientation.z",
                "pose.orientation.w",
            ],
            |v| Pose {
                t: v[0],
                p: [v[1], v[2], v[3]],
                q: [v[4], v[5], v[6], v[7]],
            },
        )?);
        drones.push(DroneMeasurements {
            name,
            tags,
            height_bias,
            heights,
        });
    }
    Ok((drones, ranges, truth))
}

pub(super) fn malformed(path: &Path, line: usize, field: &str, message: String) -> ReplayError {
    ReplayError::Malformed {
        path: path.to_path_buf(),
        line,
        field: field.to_string(),
        message,
    }
}

/// A recording's rows are at most this far apart in time (s); farther, a timestamp is off.
pub(super) const MAX_ROW_GAP: f64 = 3600.0;
/// A run's files all lie within this span (s).
const MAX_SPAN: f64 = 86_400.0;
/// A run's clock starts near 0: no timestamp is farther from it (s).
const MAX_TIME: f64 = 1e8;

fn read_ranges(path: &Path, config: &super::config::Config) -> Result<Vec<Range>, ReplayError> {
    read_rows(path, &["timestamp", "range", "from_id", "to_id"], |v| {
        Range {
            t: v[0],
            range: v[1],
            from: v[2] as u32,
            to: v[3] as u32,
        }
    })
    .and_then(|rows| {
        // Ids are small non-negative integers; `read_rows` checked they are finite.
        match rows.iter().position(|r| r.from == r.to) {
            Some(i) => Err(malformed(
                path,
                i + 2,
                "to_id",
                format!("{}: a tag ranging to itself", rows[i].to),
            )),
            None => Ok(rows),
        }
    })
    .and_then(|rows| {
        for (i, r) in rows.iter().enumerate() {
            for (field, id) in [("from_id", r.from), ("to_id", r.to)] {
                if !config.knows_id(id) {
                    return Err(malformed(
                        path,
                        i + 2,
                        field,
                        format!(
                            "{id}: no anchor of the constellation and no tag of tags.yaml has this id"
                        ),
                    ));
                }
            }
        }
        Ok(rows)
    })
}

/// Reads the columns `names` of every row of `path` as finite numbers (ids as integers) and
/// maps each row with `make`; rows must be in time order (the first column).
fn read_rows<T>(
    path: &Path,
    names: &[&str],
    make: impl Fn(&[f64]) -> T,
) -> Result<Vec<T>, ReplayError> {
    let io = |source: std::io::Error| ReplayError::Io {
        path: PathBuf::from(path),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut reader = csv::ReaderBuilder::new().flexible(false).from_reader(file);
    let header = reader
        .headers()
        .map_err(|e| malformed(path, 1, "header", e.to_string()))?
        .clone();
    let cols: Vec<usize> = names
        .iter()
        .map(|n| {
            header
                .iter()
                .position(|h| h.trim() == *n)
                .ok_or_else(|| malformed(path, 1, n, "missing column".into()))
        })
        .collect::<Result<_, _>>()?;
    let mut out = Vec::new();
    let mut vals = vec![0.0; names.len()];
    let mut record = csv::StringRecord::new();
    let mut last_t = f64::NEG_INFINITY;
    loop {
        let line = reader.position().line() as usize;
        match reader.read_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => return Err(malformed(path, line, "row", e.to_string())),
        }
        let line = record.position().map_or(line, |p| p.line() as usize);
        for ((v, &c), n) in vals.iter_mut().zip(&cols).zip(names) {
            let cell = record.get(c).unwrap_or("").trim();
            *v = match cell.parse::<f64>() {
                Ok(x) if x.is_finite() => x,
                _ => {
                    return Err(malformed(
                        path,
                        line,
                        n,
                        format!("`{cell}` is not a finite number"),
                    ));
                }
            };
            if n.ends_with("_id") && (*v < 0.0 || v.fract() != 0.0 || *v > u32::MAX as f64) {
                return Err(malformed(
                    path,
                    line,
                    n,
                    format!("`{cell}` is not an id (a non-negative integer)"),
                ));
            }
        }
        if vals[0].abs() > MAX_TIME {
            return Err(malformed(
                path,
                line,
                names[0],
                format!(
                    "{}: farther than {MAX_TIME} s from the run's clock origin: a far-off timestamp",
                    vals[0]
                ),
            ));
        }
        if last_t.is_finite() && vals[0] - last_t > MAX_ROW_GAP {
            return Err(malformed(
                path,
                line,
                names[0],
                format!(
                    "{} is {} s after the row before ({last_t}), more than {MAX_ROW_GAP} s: a far-off timestamp",
                    vals[0],
                    vals[0] - last_t
                ),
            ));
        }
        if vals[0] < last_t {
            return Err(malformed(
                path,
                line,
                names[0],
                format!(
                    "{} is earlier than the row before ({last_t}): rows must be in time order",
                    vals[0]
                ),
            ));
        }
        last_t = vals[0];
        out.push(make(&vals));
    }
    Ok(out)
}
