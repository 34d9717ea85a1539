//! `setloc demo`.

use super::Outcome;
use crate::cli::DemoArgs;
use anyhow::{Result, bail};

/// Runs `setloc demo`.
pub fn run(_a: &DemoArgs) -> Result<Outcome> {
    bail!("not yet implemented")
}
