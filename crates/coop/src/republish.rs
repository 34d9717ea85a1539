//! [`Republisher`]: what both protocol modes (and a tracking node over time) do against
//! loss — keep the latest messages published and re-publish them with a backoff while
//! nothing new goes out.

use crate::{PositionMsg, ProtocolConfig};
use std::time::Duration;

/// The latest `keep` messages published and when to re-publish them.
#[derive(Debug)]
pub struct Republisher {
    keep: usize,
    recent: Vec<PositionMsg>,
    last_resend: Duration,
    /// When the latest fresh message was published.
    last_publish: Option<Duration>,
    /// The current re-publication delay.
    backoff: Duration,
    resend: Duration,
    longest: Duration,
}

impl Republisher {
    /// Keeps the latest `keep` messages (round mode: 2, a neighbour may still need the one
    /// before the latest; eager mode: 1, the latest supersedes every earlier one).
    pub fn new(cfg: &ProtocolConfig, keep: usize) -> Republisher {
        Republisher {
            keep,
            recent: Vec::with_capacity(keep + 1),
            last_resend: Duration::ZERO,
            last_publish: None,
            backoff: cfg.resend,
            resend: cfg.resend,
            longest: cfg.resend_max.max(cfg.resend),
        }
    }

    /// Publishes the fresh message `m` at `now` (appended to `out`).
    pub fn publish(&mut self, m: PositionMsg, now: Duration, out: &mut Vec<PositionMsg>) {
        out.push(m);
        if self.recent.len() == self.keep {
            self.recent.remove(0);
        }
        self.recent.push(m);
        self.last_resend = now;
        // A copy is presumed lost only once it is overdue: the first re-send waits as long as
        // the previous message took to follow its predecessor (over a network, rounds outlast
        // `resend`, and re-sends every `resend` would multiply the traffic that slows the
        // rounds down).
        let gap = self
            .last_publish
            .map_or(Duration::ZERO, |t| now.saturating_sub(t));
        self.backoff = gap.clamp(self.resend, self.longest);
        self.last_publish = Some(now);
    }

    /// Re-publishes the kept messages if the backoff has run out; returns how many.
    pub fn resend_if_due(&mut self, now: Duration, out: &mut Vec<PositionMsg>) -> usize {
        if now.saturating_sub(self.last_resend) < self.backoff {
            return 0;
        }
        out.extend_from_slice(&self.recent);
        self.last_resend = now;
        self.backoff = (self.backoff * 2).min(self.longest);
        self.recent.len()
    }
}
