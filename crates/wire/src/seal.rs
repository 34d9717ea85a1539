//! [`Sealer`]: numbers and authenticates one drone's outgoing messages.

use crate::message::encode_body;
use crate::{FleetId, FleetKey, Message, Report};

/// One sending drone: its fleet, id and key, and the next sequence number.
#[derive(Debug)]
pub struct Sealer {
    key: FleetKey,
    fleet: FleetId,
    sender: u32,
    next_seq: u64,
}

impl Sealer {
    /// A sealer whose first sequence number is the wall clock in microseconds since 1970, so
    /// that a drone restarted within an epoch continues above what it sent before (receivers
    /// would reject its messages as replays otherwise).
    pub fn new(key: FleetKey, fleet: FleetId, sender: u32) -> Sealer {
        let now = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(1, |d| d.as_micros() as u64);
        Sealer::with_first_seq(key, fleet, sender, now)
    }

    /// A sealer starting at sequence number `first` (tests, reproducible runs).
    pub fn with_first_seq(key: FleetKey, fleet: FleetId, sender: u32, first: u64) -> Sealer {
        Sealer {
            key,
            fleet,
            sender,
            next_seq: first,
        }
    }

    /// The sender id.
    pub fn sender(&self) -> u32 {
        self.sender
    }

    /// The fleet.
    pub fn fleet(&self) -> &FleetId {
        &self.fleet
    }

    /// Writes the frame of `report` at epoch `time` into `out` (cleared first): body with the
    /// next sequence number, then its tag.
    pub fn seal_into(&mut self, time: f64, report: &Report, out: &mut Vec<u8>) {
        out.clear();
        encode_body(&self.fleet, time, self.sender, self.next_seq, report, out);
        self.next_seq += 1;
        let tag = self.key.tag(out);
        out.extend_from_slice(&tag);
    }

    /// The frame of `report` at epoch `time`.
    pub fn seal(&mut self, time: f64, report: &Report) -> Vec<u8> {
        let mut out = Vec::with_capacity(crate::MAX_FRAME);
        self.seal_into(time, report, &mut out);
        out
    }
}

/// The frame of `msg` as it is (its own sequence number): tests and tools that forge or
/// replay messages.
pub fn seal_message(key: &FleetKey, msg: &Message) -> Vec<u8> {
    let mut out = msg.encode();
    let tag = key.tag(&out);
    out.extend_from_slice(&tag);
    out
}
