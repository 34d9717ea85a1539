//! Protocol timing and fault injection of a node, shared by every node of a fleet.

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};
use setloc_coop::{CoopOptions, ProtocolConfig, ProtocolMode};
use std::time::Duration;

/// How a node cooperates over its transport.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NetOptions {
    /// Share of the messages each drone sends that is lost on purpose (fault injection, in
    /// [0, 1)).
    pub drop: f64,
    /// A neighbour heard from, then silent this long while needed, is dropped.
    pub silence: Duration,
    /// An epoch's cooperation ends after this long whatever is missing.
    pub deadline: Duration,
    /// Rounds or eager; every node of a fleet must use the same.
    pub protocol: ProtocolMode,
}

impl Default for NetOptions {
    fn default() -> Self {
        NetOptions {
            drop: 0.0,
            silence: Duration::from_secs(2),
            deadline: Duration::from_secs(60),
            protocol: ProtocolMode::Rounds,
        }
    }
}

impl NetOptions {
    /// Checks the values (the messages name the command line's flags).
    pub fn check(&self) -> Result<()> {
        if !(0.0..1.0).contains(&self.drop) {
            bail!("--drop = {}: must be in [0, 1)", self.drop);
        }
        if self.silence.is_zero() || self.deadline.is_zero() {
            bail!("silence and deadline: must be positive durations");
        }
        Ok(())
    }

    /// The protocol configuration for a fleet of `n` drones (the fleet size bounds the
    /// diameter of any communication graph on it).
    pub fn protocol(&self, n: usize, opts: &CoopOptions) -> Result<ProtocolConfig> {
        self.check()?;
        Ok(ProtocolConfig {
            max_rounds: opts.max_rounds,
            diameter: n as u32,
            silence: self.silence,
            join: self.deadline / 2,
            deadline: self.deadline,
            mode: self.protocol,
            ..Default::default()
        })
    }
}
