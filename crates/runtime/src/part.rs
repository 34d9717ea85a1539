//! A node's part of the result: what it writes, what the launcher gathers.

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};
use setloc_coop::{ProtocolMode, ProtocolReport};
use setloc_model::DroneResult;
use std::path::Path;

/// The `schema` of a node's part file.
pub const PART_SCHEMA: &str = "setloc-node-part/1";

/// One epoch of one drone, as its part file holds it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct NodeEpoch {
    /// Epoch time (s).
    pub t: f64,
    /// The drone's entry of the result (interchange result format).
    pub drone: DroneResult,
    /// The latest round in which some box moved, as this drone knows it.
    pub rounds: u32,
    /// What the network did in this epoch.
    pub net: NetReport,
}

/// Per epoch: messages, bytes, latency, and what went wrong.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct NetReport {
    /// Distinct protocol messages published.
    pub published: usize,
    /// Re-publications (loss recovery).
    pub resent: usize,
    /// Publications lost on purpose (`NetOptions::drop`).
    pub dropped: u64,
    /// Frames put on the network.
    pub frames_sent: u64,
    /// Bytes of those frames.
    pub bytes_sent: u64,
    /// Frames received (before verification).
    pub frames_received: u64,
    /// Bytes of those frames.
    pub bytes_received: u64,
    /// Frames rejected by the verifier (no key, replay, spoofed sender, other fleet, malformed).
    pub rejected: u64,
    /// Of these, claiming another drone's id.
    pub spoofed: u64,
    /// Own solve (ms).
    pub solve_ms: f64,
    /// From the start of the cooperation to the own domain final (ms).
    pub latency_ms: f64,
    /// Neighbours dropped as silent while their box was needed.
    pub missing_neighbours: Vec<u32>,
    /// The deadline ended the cooperation.
    pub deadline_hit: bool,
}

impl NetReport {
    /// The report of a protocol run (the traffic fields are the transport's, filled by the
    /// caller).
    pub fn of(r: &ProtocolReport, solve_ms: f64) -> NetReport {
        NetReport {
            published: r.published,
            resent: r.resent,
            solve_ms,
            latency_ms: r.converged_at.as_secs_f64() * 1e3,
            missing_neighbours: r.silent.clone(),
            deadline_hit: r.deadline_hit,
            ..Default::default()
        }
    }
}

/// A node's part file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct NodePart {
    /// Always [`PART_SCHEMA`].
    pub schema: String,
    /// Drone id.
    pub id: u32,
    /// Paver precision used.
    pub eps: f64,
    /// The cooperation protocol (`rounds` or `eager`; absent in older parts: `rounds`).
    #[serde(default = "rounds")]
    pub protocol: String,
    /// One entry per epoch, in time order.
    pub epochs: Vec<NodeEpoch>,
}

fn rounds() -> String {
    ProtocolMode::Rounds.name().into()
}

impl NodePart {
    /// An empty part of drone `id`.
    pub fn new(id: u32, eps: f64, protocol: ProtocolMode) -> NodePart {
        NodePart {
            schema: PART_SCHEMA.into(),
            id,
            eps,
            protocol: protocol.name().into(),
            epochs: Vec::new(),
        }
    }

    /// Writes the part as JSON.
    pub fn write(&self, p: &Path) -> Result<()> {
        write_json(self, p, true)
    }
}

/// Reads the part file of drone `id`, checking its schema and id.
pub fn read_part(p: &Path, id: u32) -> Result<NodePart> {
    read_checked(p, id, PART_SCHEMA, |q: &NodePart| (q.schema.as_str(), q.id))
}

/// A part file of node `id` read as `T`, whose `(schema, id)` (`key`) must be `schema` and `id`.
pub(crate) fn read_checked<T: serde::de::DeserializeOwned>(
    p: &Path,
    id: u32,
    schema: &str,
    key: impl Fn(&T) -> (&str, u32),
) -> Result<T> {
    let text = std::fs::read_to_string(p)
        .with_context(|| format!("node {id}: reading {}", p.display()))?;
    let part: T = serde_json::from_str(&text)
        .with_context(|| format!("node {id}: {} is no {schema} part file", p.display()))?;
    let (s, i) = key(&part);
    if s != schema || i != id {
        bail!("node {id}: {}: schema {s:?}, id {i}", p.display());
    }
    Ok(part)
}

/// Writes a part file (`pretty`: indented, for a file people read).
pub(crate) fn write_json<T: Serialize>(value: &T, p: &Path, pretty: bool) -> Result<()> {
    let json = if pretty {
        serde_json::to_string_pretty(value)
    } else {
        serde_json::to_string(value)
    }
    .context("encoding the part file")?;
    std::fs::write(p, json).with_context(|| format!("writing {}", p.display()))
}
