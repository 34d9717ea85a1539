//! Replay of a MILUV run: loader, model, tracker, EKF.

use crate::{Replay, ReplayError, ReplayOptions};
use std::path::Path;

/// Replays the recording in `dir`.
pub fn replay(
    dir: &Path,
    _opts: &ReplayOptions,
    _progress: &mut dyn FnMut(f64, f64),
) -> Result<Replay, ReplayError> {
    Err(ReplayError::Solve(format!(
        "{}: this layout's replay is not built yet",
        dir.display()
    )))
}
