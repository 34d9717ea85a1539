//! `setloc-replay`: guaranteed set-membership tracking of real robots on recorded data, with
//! a standard EKF run beside it on the same data and motion model.
//!
//! A recording is a directory in one of the known [`Layout`]s; [`replay`] detects it, runs
//! the whole recording and returns one [`RobotTrack`] per robot (the guaranteed box and the
//! EKF's estimate at every evaluation instant, with the truth for evaluation only), the
//! measurement bounds it chose from the data and how.
//!
//! One module per layout ([`miluv`], [`mrclam`]): its loader, its measurement model on the
//! `setloc-ctc` engine, its motion model and its EKF's models, on the one EKF kernel
//! ([`ekf`]). Truth columns are read only into [`TrackPoint::truth`] (and, on the calibration
//! segment, to choose the bounds): the estimators never see them. [`summary`] turns a [`Replay`] into the per-robot figures of merit that
//! `setloc replay` prints and writes (`summary.json`); the model, the assumptions and the bounds
//! rule are in `docs/replay.md`.

pub mod ekf;
pub mod miluv;
pub mod mrclam;
mod read;
pub mod summary;
mod track;

pub use track::{BoundRecord, NoiseRecord, Replay, RobotTrack, TrackPoint};

use setloc_model::csp::MaxOutliers;
use std::path::{Path, PathBuf};

/// The recording layouts [`replay`] knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// A MILUV run directory (`ifo00N/*.csv`) with the devkit's `config/` beside it.
    Miluv,
    /// A UTIAS MR.CLAM dataset directory (`Robot<N>_*.dat`, `Landmark_Groundtruth.dat`).
    MrClam,
}

/// What [`replay`] does besides reading the recording.
#[derive(Clone, Copy, Debug)]
pub struct ReplayOptions {
    /// Contract each robot's domain with its neighbours' boxes and the inter-robot measurements.
    pub cooperation: bool,
    /// Measurements each correction may drop (the relaxed intersection).
    pub max_outliers: MaxOutliers,
    /// Fixed-lag smoothing (s): the box at `t` also uses the measurements up to `t + lag`
    /// (non-causal; layouts without a smoother ignore it). `None`: causal boxes.
    pub lag: Option<f64>,
}

impl Default for ReplayOptions {
    fn default() -> Self {
        Self {
            cooperation: true,
            max_outliers: MaxOutliers::Auto,
            lag: None,
        }
    }
}

/// Why a replay failed.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The directory is in no known layout.
    #[error(
        "{dir}: not a recording setloc knows (expected a MILUV run directory with ifo00N/ folders, or an MR.CLAM directory with Robot<N>_Odometry.dat files)"
    )]
    UnknownLayout {
        /// The directory given.
        dir: PathBuf,
    },
    /// A file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// A file's content is malformed.
    #[error("{path}:{line}: field `{field}`: {message}")]
    Malformed {
        /// The file.
        path: PathBuf,
        /// 1-based line number (0 when the file as a whole is at fault).
        line: usize,
        /// The column or key at fault.
        field: String,
        /// What is wrong, with the value.
        message: String,
    },
    /// The estimator failed.
    #[error("{0}")]
    Solve(String),
}

/// The layout of `dir`, if it is one [`replay`] knows.
pub fn detect(dir: &Path) -> Option<Layout> {
    if dir.join("ifo001").is_dir() || dir.join(miluv::combined::FILE).is_file() {
        Some(Layout::Miluv)
    } else if dir.join("Robot1_Odometry.dat").is_file() {
        Some(Layout::MrClam)
    } else {
        None
    }
}

/// Replays the recording in `dir`; `progress(done, total)` is called as it goes (in
/// recording seconds).
pub fn replay(
    dir: &Path,
    opts: &ReplayOptions,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<Replay, ReplayError> {
    replay_with_bounds(dir, opts, None, progress)
}

/// [`replay`], a bound the recording's calibration segment cannot choose taken from the
/// bounds file `bounds` (`bounds.json` of another replay; MILUV only so far).
pub fn replay_with_bounds(
    dir: &Path,
    opts: &ReplayOptions,
    bounds: Option<&Path>,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<Replay, ReplayError> {
    let file = bounds.map(miluv::bounds::BoundsFile::read).transpose()?;
    match detect(dir) {
        Some(Layout::MrClam) if bounds.is_some() => Err(ReplayError::Solve(format!(
            "--bounds {}: MILUV recordings only so far ({} is an MR.CLAM dataset)",
            bounds.unwrap_or(dir).display(),
            dir.display()
        ))),
        Some(Layout::Miluv) => miluv::replay(dir, opts, file.as_ref(), progress),
        Some(Layout::MrClam) => mrclam::replay(dir, opts, progress),
        None => Err(ReplayError::UnknownLayout {
            dir: dir.to_path_buf(),
        }),
    }
}
