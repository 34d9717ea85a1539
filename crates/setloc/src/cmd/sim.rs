//! `setloc sim`: run the seeded simulator and write a dataset.

use super::Outcome;
use crate::cli::{SimArgs, SimSettings};
use anyhow::Result;
use setloc_model::{SimConfig, simulate};

/// The simulator configuration: the model's defaults, overridden by the flags given.
pub fn config(s: &SimSettings) -> SimConfig {
    let mut cfg = SimConfig::default();
    if let Some(n) = s.drones {
        cfg.drones = n;
        // The default explicit episodes name drone R1; keep them only if it exists.
        cfg.failures.retain(|f| f.drone < n);
    }
    if let Some(m) = s.landmarks {
        cfg.landmarks = m;
    }
    if let Some(seed) = s.seed {
        cfg.seed = seed;
    }
    if let Some(t) = s.duration {
        cfg.duration_s = t;
    }
    if let Some(hz) = s.rate {
        cfg.rate_hz = hz;
    }
    cfg
}

/// Runs `setloc sim`.
pub fn run(a: &SimArgs) -> Result<Outcome> {
    let cfg = config(&a.sim);
    let ds = simulate(&cfg)?;
    ds.write(&a.out)?;
    println!(
        "wrote {} ({} drones, {} landmarks, {} epochs, seed {})",
        a.out.display(),
        cfg.drones,
        cfg.landmarks,
        ds.epochs.len(),
        cfg.seed
    );
    Ok(Outcome::Solved)
}
