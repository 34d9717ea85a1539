//! [`PositionMsg`]: what drones tell each other.

use setloc_interval::Interval;

/// A drone's position box at the end of a cooperation round of one epoch.
///
/// Rounds make the protocol indifferent to loss, duplication and reordering: a receiver keys
/// messages by `(from, round)`, and senders re-send their latest ones until heard. The epoch
/// time keeps boxes of different epochs apart (see [`crate::Protocol`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositionMsg {
    /// Sender id.
    pub from: u32,
    /// The epoch's time (s): the box holds for the drone's position at this time.
    pub time: f64,
    /// Round at whose end the box holds (0 = after the own solve).
    pub round: u32,
    /// Position box `(x, y, z)`.
    pub pos: [Interval; 3],
    /// True if the box moved by more than the tolerance during this round.
    pub changed: bool,
    /// The last round in which the sender's box moved.
    pub last_change: u32,
    /// The latest round in which the sender knows that some drone's box moved (gossiped).
    pub latest_change: u32,
    /// True once the sender has stopped: its box is final from `last_change` on.
    pub done: bool,
}
