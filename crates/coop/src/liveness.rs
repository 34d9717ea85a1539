//! [`Liveness`]: what both protocol modes know of whether a neighbour is still there,
//! [`EpochOrder`]: how a message's epoch time compares with the drone's, and [`admit`]: how
//! both modes file a received message before reading its box.

use crate::{PositionMsg, ProtocolConfig, ProtocolReport};
use std::time::Duration;

/// A neighbour as a protocol mode keeps it: an id and its signs of life.
pub(crate) trait Peer {
    /// Its drone id.
    fn id(&self) -> u32;
    /// Its signs of life.
    fn live(&mut self) -> &mut Liveness;
}

/// Files message `m`, received at `now` by a drone in the epoch at `own_time`: counts it in
/// `report` (stale, from a stranger, of a later epoch, or received), marks a sender that has
/// moved on to a later epoch, and returns the sender of a message of this very epoch, heard
/// now, for the mode to read its box.
pub(crate) fn admit<'a, N: Peer>(
    m: &PositionMsg,
    own_time: f64,
    now: Duration,
    report: &mut ProtocolReport,
    nbrs: &'a mut [N],
) -> Option<&'a mut N> {
    let order = EpochOrder::of(m.time, own_time);
    if order == EpochOrder::Earlier {
        report.stale += 1;
        return None;
    }
    let Some(n) = nbrs.iter_mut().find(|n| n.id() == m.from) else {
        report.strangers += 1;
        return None;
    };
    if order == EpochOrder::Later {
        report.later += 1;
        n.live().left = true;
        return None;
    }
    report.received += 1;
    n.live().last_heard = Some(now);
    Some(n)
}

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
