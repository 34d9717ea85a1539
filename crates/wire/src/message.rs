//! [`Message`]: header + [`Report`], and its (unauthenticated) body encoding.

use crate::{FleetId, FleetIdError, VERSION};
use serde::{Deserialize, Serialize};

/// Largest body a valid message encodes to: version, fleet (1 + 32), time, the LEB128 worst
/// cases of sender, sequence number and round, box, flags, the two change rounds.
pub const MAX_BODY: usize = 1 + 33 + 8 + 5 + 10 + 5 + 48 + 1 + 5 + 5;

const CHANGED: u8 = 1;
const DONE: u8 = 2;

/// What a drone says at the end of a cooperation round (the protocol's fields).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Report {
    /// Round at whose end the box holds (0 = after the own solve).
    pub round: u32,
    /// Position box: x, y, z as `(lo, hi)`; `(+∞, −∞)` is the empty set.
    pub pos: [(f64, f64); 3],
    /// True if the box moved by more than the tolerance during this round.
    pub changed: bool,
    /// The last round in which the sender's box moved.
    pub last_change: u32,
    /// The latest round in which the sender knows that some drone's box moved.
    pub latest_change: u32,
    /// True once the sender has stopped: its box is final from `last_change` on.
    pub done: bool,
}

/// One message: who says it, when, in which fleet, with which sequence number, and what.
#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    /// The fleet it belongs to.
    pub fleet: FleetId,
    /// The epoch's time, seconds (finite).
    pub time: f64,
    /// Sender's drone id.
    pub sender: u32,
    /// Per-sender counter, strictly increasing within an epoch (replay protection).
    pub seq: u64,
    /// The content.
    pub report: Report,
}

/// Why a body does not decode to a valid [`Message`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DecodeError {
    /// Nothing to read, or fewer bytes than a tag.
    #[error("frame of {len} bytes is too short")]
    TooShort {
        /// Bytes received.
        len: usize,
    },
    /// A version this crate does not speak.
    #[error("format version {got}, expected {VERSION}")]
    Version {
        /// Version byte found.
        got: u8,
    },
    /// Not a postcard encoding of the version-1 fields (truncated, bad varint, bad UTF-8...).
    #[error("malformed body: {0}")]
    Body(postcard::Error),
    /// Bytes left after the last field.
    #[error("{extra} bytes after the last field")]
    Trailing {
        /// How many.
        extra: usize,
    },
    /// The fleet id is not a valid [`FleetId`].
    #[error("{0}")]
    Fleet(FleetIdError),
    /// Epoch time NaN or infinite.
    #[error("epoch time {time} is not finite")]
    Time {
        /// Value found.
        time: f64,
    },
    /// A bound pair that is neither an interval nor the empty set.
    #[error(
        "position {axis}: ({lo}, {hi}) is not an interval (NaN bound, lo > hi, or an infinite point)"
    )]
    Interval {
        /// `x`, `y` or `z`.
        axis: char,
        /// Lower bound found.
        lo: f64,
        /// Upper bound found.
        hi: f64,
    },
    /// Flag bits this version does not define.
    #[error("unknown flag bits {flags:#04x}")]
    Flags {
        /// Flags byte found.
        flags: u8,
    },
}

/// The body as postcard writes it: field order is the layout of the crate doc.
#[derive(Serialize, Deserialize)]
struct Body<'a> {
    version: u8,
    fleet: &'a str,
    time: f64,
    sender: u32,
    seq: u64,
    round: u32,
    pos: [(f64, f64); 3],
    flags: u8,
    last_change: u32,
    latest_change: u32,
}

/// Appends the body of a message made of these parts to `out` (no allocation beyond `out`).
pub(crate) fn encode_body(
    fleet: &FleetId,
    time: f64,
    sender: u32,
    seq: u64,
    r: &Report,
    out: &mut Vec<u8>,
) {
    let body = Body {
        version: VERSION,
        fleet: fleet.as_str(),
        time,
        sender,
        seq,
        round: r.round,
        pos: r.pos,
        flags: (u8::from(r.changed) * CHANGED) | (u8::from(r.done) * DONE),
        last_change: r.last_change,
        latest_change: r.latest_change,
    };
    let mut buf = [0u8; MAX_BODY];
    let used = postcard::to_slice(&body, &mut buf)
        .expect("a body never exceeds MAX_BODY")
        .len();
    out.extend_from_slice(&buf[..used]);
}

/// True if `(lo, hi)` is an interval or the canonical empty set `(+∞, −∞)`.
fn valid_pair(lo: f64, hi: f64) -> bool {
    (lo <= hi && lo != f64::INFINITY && hi != f64::NEG_INFINITY)
        || (lo == f64::INFINITY && hi == f64::NEG_INFINITY)
}

impl Message {
    /// Appends the body (no tag) to `out`.
    pub fn encode_into(&self, out: &mut Vec<u8>) {
        encode_body(
            &self.fleet,
            self.time,
            self.sender,
            self.seq,
            &self.report,
            out,
        );
    }

    /// The body (no tag).
    pub fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(MAX_BODY);
        self.encode_into(&mut out);
        out
    }

    /// Decodes and checks a body (no tag). Never panics, whatever `bytes` hold.
    pub fn decode(bytes: &[u8]) -> Result<Message, DecodeError> {
        match bytes.first() {
            None => return Err(DecodeError::TooShort { len: 0 }),
            Some(&v) if v != VERSION => return Err(DecodeError::Version { got: v }),
            Some(_) => {}
        }
        let (b, rest): (Body, _) = postcard::take_from_bytes(bytes).map_err(DecodeError::Body)?;
        if !rest.is_empty() {
            return Err(DecodeError::Trailing { extra: rest.len() });
        }
        let fleet = FleetId::new(b.fleet).map_err(DecodeError::Fleet)?;
        if !b.time.is_finite() {
            return Err(DecodeError::Time { time: b.time });
        }
        for (&(lo, hi), axis) in b.pos.iter().zip(['x', 'y', 'z']) {
            if !valid_pair(lo, hi) {
                return Err(DecodeError::Interval { axis, lo, hi });
            }
        }
        if b.flags & !(CHANGED | DONE) != 0 {
            return Err(DecodeError::Flags { flags: b.flags });
        }
        Ok(Message {
            fleet,
            time: b.time,
            sender: b.sender,
            seq: b.seq,
            report: Report {
                round: b.round,
                pos: b.pos,
                changed: b.flags & CHANGED != 0,
                last_change: b.last_change,
                latest_change: b.latest_change,
                done: b.flags & DONE != 0,
            },
        })
    }
}
