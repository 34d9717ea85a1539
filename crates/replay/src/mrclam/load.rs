//! Reading an MR.CLAM dataset directory: the sensors the estimators see, and the truth
//! (Vicon) kept apart in its own type for evaluation and calibration only.

use crate::ReplayError;
use std::path::{Path, PathBuf};

/// How many robots an MR.CLAM dataset has (subjects 1–5).
pub const ROBOTS: usize = 5;

/// Lines at the top of every `.dat` file that are headers (they start with `#`).
const HEADER_LINES: usize = 4;

/// One odometry command (what the robot was told to do, not what it did).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Odometry {
    /// Time since the start of the recording (s).
    pub t: f64,
    /// Commanded forward velocity (m/s).
    pub v: f64,
    /// Commanded yaw rate (rad/s).
    pub w: f64,
}

/// What a range-bearing measurement saw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// A landmark, by index into [`Sensors::landmarks`].
    Landmark(usize),
    /// Another robot, by index (0-based: robot 1 is 0).
    Robot(usize),
}

/// One range-bearing detection of a barcode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement {
    /// Time since the start of the recording (s).
    pub t: f64,
    /// What it saw.
    pub target: Target,
    /// Range (m).
    pub range: f64,
    /// Bearing in the robot frame, counter-clockwise (rad).
    pub bearing: f64,
}

/// A surveyed landmark: position and the survey's standard deviation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Landmark {
    /// Subject id in the dataset (6–20).
    pub subject: u32,
    /// Position `[x, y]` (m).
    pub position: [f64; 2],
    /// Survey standard deviation `[σx, σy]` (m).
    pub std: [f64; 2],
}

/// One robot's sensor streams, in time order.
#[derive(Clone, Debug, Default)]
pub struct RobotSensors {
    /// Odometry commands.
    pub odometry: Vec<Odometry>,
    /// Detections of known barcodes.
    pub measurements: Vec<Measurement>,
    /// Detections of barcodes in no table (misreads), dropped.
    pub misreads: usize,
}

/// Everything the estimators may see: landmark survey, odometry, measurements.
#[derive(Clone, Debug)]
pub struct Sensors {
    /// The landmarks, in `Landmark_Groundtruth.dat` order.
    pub landmarks: Vec<Landmark>,
    /// One entry per robot (robot 1 first).
    pub robots: Vec<RobotSensors>,
    /// Unix time of the start of the recording (the first ground-truth sample of robot 1).
    pub t0: f64,
}

impl Sensors {
    /// Every robot's measurements as `(time, robot, index)`, in time order (ties by robot,
    /// then index): the order both estimators process them in.
    pub fn measurement_events(&self) -> Vec<(f64, usize, usize)> {
        let mut events: Vec<(f64, usize, usize)> = self
            .robots
            .iter()
            .enumerate()
            .flat_map(|(r, s)| {
                s.measurements
                    .iter()
                    .enumerate()
                    .map(move |(i, m)| (m.t, r, i))
            })
            .collect();
        events.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        events
    }
}

/// One ground-truth pose sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Time since the start of the recording (s).
    pub t: f64,
    /// Position x (m).
    pub x: f64,
    /// Position y (m).
    pub y: f64,
    /// Heading (rad), in (−π, π].
    pub theta: f64,
}

/// The Vicon ground truth: never handed to the tracker or the EKF (their entry points take
/// [`Sensors`] and bounds only), used by the calibration segment and the evaluation.
#[derive(Clone, Debug)]
pub struct Truth {
    /// Per robot, pose samples in time order.
    pub robots: Vec<Vec<Pose>>,
}

/// A dataset as read: the sensors and, apart, the truth.
#[derive(Clone, Debug)]
pub struct Recording {
    /// What the estimators see.
    pub sensors: Sensors,
    /// What they are judged against.
    pub truth: Truth,
}

/// The rows of one `.dat` file: its path and, per data line, the 1-based line number and
/// the fields.
struct DatFile {
    path: PathBuf,
    rows: Vec<(usize, Vec<String>)>,
}

impl DatFile {
    fn read(path: &Path, columns: &[&str]) -> Result<Self, ReplayError> {
        let text = crate::read::read_text(path)?;
        let mut rows = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let n = i + 1;
            if n <= HEADER_LINES {
                if !line.starts_with('#') {
                    return Err(malformed(
                        path,
                        n,
                        "header",
                        format!(
                            "expected {HEADER_LINES} header lines starting with `#`, found {line:?}"
                        ),
                    ));
                }
                continue;
            }
            if line.trim().is_empty() {
                continue;
            }
            let fields: Vec<String> = line.split_whitespace().map(str::to_owned).collect();
            if fields.len() != columns.len() {
                return Err(malformed(
                    path,
                    n,
                    columns.get(fields.len()).copied().unwrap_or("line"),
                    format!(
                        "expected {} columns ({}), found {} in {line:?}",
                        columns.len(),
                        columns.join(", "),
                        fields.len()
                    ),
                ));
            }
            rows.push((n, fields));
        }
        Ok(DatFile {
            path: path.to_path_buf(),
            rows,
        })
    }

    /// Field `col` (named `name`) of row `row` as a finite number.
    fn num(&self, row: usize, col: usize, name: &str) -> Result<f64, ReplayError> {
        let (line, fields) = &self.rows[row];
        let s = &fields[col];
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(malformed(
                &self.path,
                *line,
                name,
                format!("expected a finite number, found {s:?}"),
            )),
        }
    }

    /// Field `col` (named `name`) of row `row` as a non-negative integer.
    fn int(&self, row: usize, col: usize, name: &str) -> Result<u32, ReplayError> {
        let (line, fields) = &self.rows[row];
        let s = &fields[col];
        s.parse::<u32>().map_err(|_| {
            malformed(
                &self.path,
                *line,
                name,
                format!("expected a non-negative integer, found {s:?}"),
            )
        })
    }

    fn line(&self, row: usize) -> usize {
        self.rows[row].0
    }
}

fn malformed(path: &Path, line: usize, field: &str, message: String) -> ReplayError {
    ReplayError::Malformed {
        path: path.to_path_buf(),
        line,
        field: field.to_owned(),
        message,
    }
}

/// Times must not go backwards (the trackers replay them in order).
fn check_time_order(
    file: &DatFile,
    row: usize,
    t: f64,
    prev: Option<f64>,
) -> Result<(), ReplayError> {
    match prev {
        Some(p) if t < p => Err(malformed(
            &file.path,
            file.line(row),
            "time",
            format!("time {t:.3} is before the previous row's {p:.3}"),
        )),
        _ => Ok(()),
    }
}

/// Reads the dataset in `dir` (the `.dat` files of one `MRCLAM_DatasetN` folder).
pub fn load(dir: &Path) -> Result<Recording, ReplayError> {
    let barcodes = DatFile::read(&dir.join("Barcodes.dat"), &["subject", "barcode"])?;
    // barcode → subject id
    let mut subject_of = std::collections::HashMap::new();
    for row in 0..barcodes.rows.len() {
        let subject = barcodes.int(row, 0, "subject")?;
        let code = barcodes.int(row, 1, "barcode")?;
        if subject_of.insert(code, subject).is_some() {
            return Err(malformed(
                &barcodes.path,
                barcodes.line(row),
                "barcode",
                format!("barcode {code} is listed twice"),
            ));
        }
    }

    let lm = DatFile::read(
        &dir.join("Landmark_Groundtruth.dat"),
        &["subject", "x", "y", "x_std", "y_std"],
    )?;
    let mut landmarks = Vec::with_capacity(lm.rows.len());
    for row in 0..lm.rows.len() {
        let subject = lm.int(row, 0, "subject")?;
        if subject as usize <= ROBOTS {
            return Err(malformed(
                &lm.path,
                lm.line(row),
                "subject",
                format!("subject {subject} is a robot (1–{ROBOTS}), not a landmark"),
            ));
        }
        let mut std = [lm.num(row, 3, "x_std")?, lm.num(row, 4, "y_std")?];
        for (s, name) in std.iter_mut().zip(["x_std", "y_std"]) {
            if *s < 0.0 {
                return Err(malformed(
                    &lm.path,
                    lm.line(row),
                    name,
                    format!("a standard deviation cannot be negative, found {s}"),
                ));
            }
        }
        landmarks.push(Landmark {
            subject,
            position: [lm.num(row, 1, "x")?, lm.num(row, 2, "y")?],
            std,
        });
    }

    // Robot 1's first ground-truth sample starts the recording (as in the dataset's README).
    let mut truth_files = Vec::with_capacity(ROBOTS);
    for r in 1..=ROBOTS {
        truth_files.push(DatFile::read(
            &dir.join(format!("Robot{r}_Groundtruth.dat")),
            &["time", "x", "y", "orientation"],
        )?);
    }
    let t0 = match truth_files[0].rows.first() {
        Some(_) => truth_files[0].num(0, 0, "time")?,
        None => {
            return Err(malformed(
                &truth_files[0].path,
                0,
                "time",
                "the file has no data rows".to_owned(),
            ));
        }
    };

    let mut truth = Truth {
        robots: Vec::with_capacity(ROBOTS),
    };
    for f in &truth_files {
        let mut poses = Vec::with_capacity(f.rows.len());
        let mut prev = None;
        for row in 0..f.rows.len() {
            let t = f.num(row, 0, "time")? - t0;
            check_time_order(f, row, t, prev)?;
            prev = Some(t);
            poses.push(Pose {
                t,
                x: f.num(row, 1, "x")?,
                y: f.num(row, 2, "y")?,
                theta: f.num(row, 3, "orientation")?,
            });
        }
        truth.robots.push(poses);
    }

    let mut robots = Vec::with_capacity(ROBOTS);
    for r in 1..=ROBOTS {
        let od = DatFile::read(
            &dir.join(format!("Robot{r}_Odometry.dat")),
            &["time", "forward_velocity", "angular_velocity"],
        )?;
        if od.rows.is_empty() {
            return Err(malformed(
                &od.path,
                0,
                "time",
                "the file has no data rows: a robot is tracked from its odometry".to_owned(),
            ));
        }
        let mut sensors = RobotSensors::default();
        let mut prev = None;
        for row in 0..od.rows.len() {
            let t = od.num(row, 0, "time")? - t0;
            check_time_order(&od, row, t, prev)?;
            prev = Some(t);
            sensors.odometry.push(Odometry {
                t,
                v: od.num(row, 1, "forward_velocity")?,
                w: od.num(row, 2, "angular_velocity")?,
            });
        }
        let me = DatFile::read(
            &dir.join(format!("Robot{r}_Measurement.dat")),
            &["time", "barcode", "range", "bearing"],
        )?;
        let mut prev = None;
        for row in 0..me.rows.len() {
            let t = me.num(row, 0, "time")? - t0;
            check_time_order(&me, row, t, prev)?;
            prev = Some(t);
            let code = me.int(row, 1, "barcode")?;
            let range = me.num(row, 2, "range")?;
            if range < 0.0 {
                return Err(malformed(
                    &me.path,
                    me.line(row),
                    "range",
                    format!("a range cannot be negative, found {range}"),
                ));
            }
            let bearing = me.num(row, 3, "bearing")?;
            let target = match subject_of.get(&code) {
                None => {
                    sensors.misreads += 1;
                    continue;
                }
                Some(&s) if (s as usize) <= ROBOTS => {
                    if s as usize == r {
                        return Err(malformed(
                            &me.path,
                            me.line(row),
                            "barcode",
                            format!("robot {r} cannot see its own barcode {code}"),
                        ));
                    }
                    Target::Robot(s as usize - 1)
                }
                Some(&s) => match landmarks.iter().position(|l| l.subject == s) {
                    Some(i) => Target::Landmark(i),
                    None => {
                        return Err(malformed(
                            &me.path,
                            me.line(row),
                            "barcode",
                            format!(
                                "barcode {code} is subject {s}, which Landmark_Groundtruth.dat does not list"
                            ),
                        ));
                    }
                },
            };
            sensors.measurements.push(Measurement {
                t,
                target,
                range,
                bearing,
            });
        }
        robots.push(sensors);
    }
    Ok(Recording {
        sensors: Sensors {
            landmarks,
            robots,
            t0,
        },
        truth,
    })
}
