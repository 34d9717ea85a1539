//! [`Liveness`]: what both protocol modes know of whether a neighbour is still there, and
//! [`EpochOrder`]: how a message's epoch time compares with the drone's.

use crate::ProtocolConfig;
use std::time::Duration;

/// One neighbour's signs of life in this epoch.
#[derive(Debug, Default)]
pub(crate) struct Liveness {
    /// When it was last heard (a message of this epoch).
    pub(crate) last_heard: Option<Duration>,
    /// Sent a message of a later epoch: it has finished this one.
    pub(crate) left: bool,
    /// Not waited for any more (silent, left, or the deadline came).
    pub(crate) dropped: bool,
}

impl Liveness {
    /// True if it has been quiet too long by `now`: heard, then silent for `silence`, or
    /// never heard by `join`.
    pub(crate) fn quiet(&self, now: Duration, cfg: &ProtocolConfig) -> bool {
        match self.last_heard {
            Some(t) => now.saturating_sub(t) > cfg.silence,
            None => now > cfg.join,
        }
    }
}

/// A message's epoch against the receiver's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum EpochOrder {
    /// An earlier epoch: its box holds for an earlier time (dropped, see [`crate::Protocol`]).
    Earlier,
    /// This epoch.
    Same,
    /// A later epoch: its sender has finished this one.
    Later,
}

impl EpochOrder {
    /// The epoch of a message of time `msg` for a drone in the epoch at `own`.
    pub(crate) fn of(msg: f64, own: f64) -> EpochOrder {
        if msg < own {
            EpochOrder::Earlier
        } else if msg > own {
            EpochOrder::Later
        } else {
            EpochOrder::Same
        }
    }
}
