//! `setloc sim`: run the seeded simulator and write a dataset.

use super::Outcome;
use crate::cli::{SimArgs, SimSettings};
use anyhow::{Result, bail};
use setloc_model::{SimConfig, SimLimits, simulate_within};

/// The simulator configuration: the model's defaults, overridden by the flags given (the
/// real-valued ones checked here, to name the flag; the model checks the whole config).
pub fn config(s: &SimSettings) -> Result<SimConfig> {
    for (flag, v) in [
        ("--duration", s.duration),
        ("--rate", s.rate),
        ("--radio-range", s.radio_range),
    ] {
        if let Some(v) = v
            && !(v.is_finite() && v > 0.0)
        {
            bail!("{flag} = {v}: must be finite and > 0");
        }
    }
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
    if let Some(r) = s.radio_range {
        cfg.comm_range_m = r;
    }
    Ok(cfg)
}

/// Runs `setloc sim`.
pub fn run(a: &SimArgs) -> Result<Outcome> {
    let mb = a.max_output_mb;
    if !(mb.is_finite() && mb > 0.0) {
        bail!("--max-output-mb = {mb}: must be finite and > 0");
    }
    let cfg = config(&a.sim)?;
    let limits = SimLimits {
        max_bytes: (mb * 1e6) as u64,
    };
    let ds = simulate_within(&cfg, &limits)?;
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
