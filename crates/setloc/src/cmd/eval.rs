//! `setloc eval`.

use super::Outcome;
use crate::cli::EvalArgs;
use anyhow::{Result, bail};

/// Runs `setloc eval`.
pub fn run(_a: &EvalArgs) -> Result<Outcome> {
    bail!("not yet implemented")
}
