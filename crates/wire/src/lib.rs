//! # setloc-wire — what drones of a fleet send each other, authenticated
//!
//! One message is one drone's position box at the end of a cooperation round, with a header
//! that lets a receiver reject what it must not use. The format is independent of the rest of
//! setloc (plain `f64` pairs, no interval type), compact (postcard: fixed-width floats,
//! LEB128 varints) and versioned.
//!
//! * [`Message`] = header ([`FleetId`], epoch time, sender, sequence number) + [`Report`]
//!   (round, position box, protocol flags). [`Message::encode`] / [`Message::decode`] handle
//!   the unauthenticated body; decoding checks every field and never panics.
//! * [`FleetKey`]: the fleet's shared secret, read from a file or an environment variable
//!   (never a command-line argument, which other users can read in the process list).
//! * [`Sealer`]: one sending drone; numbers its messages and appends the HMAC-SHA256 tag.
//! * [`Verifier`]: one receiving drone; checks version, tag, fleet, the sender id against the
//!   channel the message arrived on, and freshness (replays), and counts every rejection per
//!   reason ([`Counts`]).
//!
//! ## Frame layout (version 1)
//!
//! | bytes | field | encoding |
//! |---|---|---|
//! | 1 | version | `u8`, = [`VERSION`] |
//! | 1 + n | fleet id | LEB128 length `n` (1 ≤ n ≤ 32, so one byte) + ASCII `[A-Za-z0-9_-]` |
//! | 8 | epoch time | `f64` little-endian, seconds, finite |
//! | 1–5 | sender id | `u32` LEB128 |
//! | 1–10 | sequence number | `u64` LEB128, strictly increasing per sender and epoch |
//! | 1–5 | round | `u32` LEB128 |
//! | 48 | position box | x, y, z: each `(lo, hi)` as two `f64` little-endian |
//! | 1 | flags | bit 0 *changed*, bit 1 *done*; other bits zero |
//! | 1–5 | last change | `u32` LEB128: last round in which the sender's box moved |
//! | 1–5 | latest change | `u32` LEB128: latest round the sender knows some box moved |
//! | 32 | tag | HMAC-SHA256 with the fleet key over every byte before it |
//!
//! A bound pair is valid if it is an interval (`lo ≤ hi`, neither NaN, `lo ≠ +∞`, `hi ≠ −∞`)
//! or the empty set written `(+∞, −∞)` — a drone whose constraints are inconsistent says so.
//! Frames are at most [`MAX_FRAME`] bytes; the golden test (`tests/golden.rs`) pins the bytes
//! of one message.

mod fleet;
mod key;
mod message;
mod seal;
mod verify;

pub use fleet::{FleetId, FleetIdError};
pub use key::{FleetKey, KeyError, MIN_KEY_LEN};
pub use message::{DecodeError, MAX_BODY, Message, Report};
pub use seal::{Sealer, seal_message};
pub use verify::{Counts, EPOCHS_KEPT, Reject, Verifier};

/// The format version this crate writes and accepts.
pub const VERSION: u8 = 1;

/// Length of the HMAC-SHA256 tag closing every frame.
pub const TAG_LEN: usize = 32;

/// Largest frame (body + tag) a valid message encodes to.
pub const MAX_FRAME: usize = MAX_BODY + TAG_LEN;
