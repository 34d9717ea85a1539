//! `setloc sim`: run the seeded simulator and write a dataset.

use super::Outcome;
use crate::cli::{FaultSettings, SimArgs, SimSettings};
use anyhow::{Result, bail};
use setloc_model::{FaultConfig, SimConfig, SimLimits, read_sim_config, simulate_within};

/// The simulator configuration: `base` (the model's defaults or a config file), overridden
/// by the flags given (the real-valued ones checked here, to name the flag; the model checks
/// the whole config).
pub fn config(base: SimConfig, s: &SimSettings) -> Result<SimConfig> {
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
    let mut cfg = if s.scale_area { base.tiled() } else { base };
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

/// `faults` overridden by the fault flags given, each checked here to name the flag: a rate
/// finite in [0, 1], a range `LO:HI` finite with `0 <= LO <= HI`.
pub fn faults(mut f: FaultConfig, s: &FaultSettings) -> Result<FaultConfig> {
    let rate = |flag: &str, p: Option<f64>| -> Result<Option<f64>> {
        match p {
            Some(p) if !(p.is_finite() && (0.0..=1.0).contains(&p)) => {
                bail!("{flag} = {p}: a probability, must be in [0, 1]")
            }
            _ => Ok(p),
        }
    };
    if let Some(p) = rate("--outlier-rate", s.outlier_rate)? {
        f.wrong_association_rate = p;
        f.nlos_rate = p;
    }
    for (flag, p, slot) in [
        (
            "--wrong-association-rate",
            s.wrong_association_rate,
            &mut f.wrong_association_rate,
        ),
        ("--shift-rate", s.shift_rate, &mut f.shift_rate),
        ("--nlos-rate", s.nlos_rate, &mut f.nlos_rate),
        ("--wrong-box-rate", s.wrong_box_rate, &mut f.wrong_box_rate),
    ] {
        if let Some(p) = rate(flag, p)? {
            *slot = p;
        }
    }
    for (flag, r, slot) in [
        ("--nlos-bias", s.nlos_bias, &mut f.nlos_bias_m),
        (
            "--wrong-box-offset",
            s.wrong_box_offset,
            &mut f.wrong_box_offset_m,
        ),
    ] {
        let Some([lo, hi]) = r else { continue };
        if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo <= hi) {
            bail!("{flag} = {lo}:{hi}: need finite 0 <= LO <= HI (m)");
        }
        *slot = [lo, hi];
    }
    Ok(f)
}

/// Runs `setloc sim`.
pub fn run(a: &SimArgs) -> Result<Outcome> {
    let mb = a.max_output_mb;
    if !(mb.is_finite() && mb > 0.0) {
        bail!("--max-output-mb = {mb}: must be finite and > 0");
    }
    let base = match &a.config {
        Some(path) => read_sim_config(path)?,
        None => SimConfig::default(),
    };
    let mut cfg = config(base, &a.sim)?;
    cfg.faults = faults(cfg.faults, &a.faults)?;
    let limits = SimLimits {
        max_bytes: (mb * 1e6) as u64,
    };
    let ds = simulate_within(&cfg, &limits)?;
    ds.write(&a.out)?;
    if a.quiet {
        return Ok(Outcome::Solved);
    }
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
