//! [`EagerProtocol`]: one drone's side of the cooperation, refining on each arrival.
//!
//! The same driving interface as [`crate::Protocol`] ([`crate::EpochProtocol`]), without
//! rounds: intersections are monotone, so a drone may refine with whatever valid boxes it has,
//! in any order, and nobody waits for a slow neighbour.
//!
//! * **Kept boxes.** Per neighbour, the intersection of every box it sent this epoch: each is
//!   an enclosure of its position at the epoch's time, so their intersection is one too, and a
//!   duplicated, reordered or older copy changes nothing.
//! * **Refine on arrival.** Whenever some kept box became strictly smaller since the last
//!   refinement, the drone refines with all the kept boxes ([`Estimator::refine`], as in round
//!   mode). It publishes when its broadcast box moved by more than the estimator's tolerance
//!   since its last publication.
//! * **Messages.** [`PositionMsg`] as in round mode, read differently: `round` is the sender's
//!   sequence number (0 = after the own solve, +1 per publication), `last_change` the sequence
//!   number of its latest box change, `changed` true on the message of a box change, `done`
//!   true when the sender is *settled*, and `latest_change` 1 when it is *converged* (else 0).
//!   A message is published on a box change and on each change of those two states; only the
//!   latest one is re-sent (it supersedes every earlier one).
//! * **Quiescence.** A drone is *settled* once it has had nothing new (no kept box shrank, its
//!   own box did not move) for `settle`. It is *converged* (phase [`Phase::Lingering`]) when it
//!   is settled and every live neighbour's latest message says `done`: it then holds every
//!   neighbour's final box (a `done` message carries it) and has refined with it without
//!   moving. Both are reached: every publication of a new box follows a move of one of its
//!   bounds by more than the tolerance, inward (a domain only shrinks), and a kept box shrinks
//!   only when its sender publishes one, so a drone publishes finitely many boxes and, after
//!   the last one in the fleet, every drone settles within `settle` and hears the others'
//!   `done` (re-sent against loss). Being converged is the acknowledgement that the own `done`
//!   arrived: a converged drone finishes once every live neighbour's latest message says it is
//!   converged too, and it has stayed so for `linger` (a neighbour that lost every copy of its
//!   final message would otherwise wait for it until `silence`).
//! * **Linger.** A converged drone still takes boxes in and re-publishes its latest message; a
//!   box that still moves it makes it refine and publish again (back to [`Phase::Running`];
//!   monotone, hence always safe).
//! * **Silence, time, deadline.** As in round mode: a neighbour heard, then silent for
//!   `silence` (or never heard by `join`), is not waited for any more and is reported — in
//!   [`ProtocolReport::silent`] if it had not said `done`, in
//!   [`ProtocolReport::silent_after_finish`] if only its convergence was missing (harmless:
//!   its final box is in). The boxes it sent stay used, being enclosures of its position at
//!   this epoch's time. Boxes of an earlier epoch are dropped; one of a later epoch tells its
//!   sender has finished this one. At the deadline the drone finishes with its current
//!   (guaranteed) domain, reporting the neighbours not `done` as silent.
//!
//! Report fields read per mode: `rounds` is the number of times the own box moved by more
//! than the tolerance, `duplicates` counts the messages not newer than one already held,
//! `truncated` stays false (no round cap: quiescence always comes).

use crate::liveness::{Liveness, Peer, admit};
use crate::republish::Republisher;
use crate::{EpochProtocol, Estimator, Phase, PositionMsg, ProtocolConfig, ProtocolReport};
use setloc_ctc::PaverError;
use setloc_interval::Interval;
use std::time::Duration;

#[derive(Debug)]
struct Neighbour {
    id: u32,
    /// The intersection of every box it sent this epoch.
    kept: Option<[Interval; 3]>,
    /// Its latest message: sequence number, settled (`done`), converged.
    latest: Option<(u32, bool, bool)>,
    live: Liveness,
}

impl Peer for Neighbour {
    fn id(&self) -> u32 {
        self.id
    }

    fn live(&mut self) -> &mut Liveness {
        &mut self.live
    }
}

impl Neighbour {
    /// No box to wait for from it any more.
    fn settled(&self) -> bool {
        self.latest.is_some_and(|(_, done, _)| done) || self.live.left || self.live.dropped
    }

    /// Nothing at all to wait for from it: it holds this drone's final box too.
    fn finished(&self) -> bool {
        self.latest.is_some_and(|(_, _, conv)| conv) || self.live.left || self.live.dropped
    }
}

/// One drone's eager protocol state for one epoch.
#[derive(Debug)]
pub struct EagerProtocol {
    id: u32,
    time: f64,
    cfg: ProtocolConfig,
    nbrs: Vec<Neighbour>,
    /// Sequence number of the latest message published.
    seq: u32,
    /// Sequence number of the latest box change published.
    last_change: u32,
    /// The box of the latest publication.
    sent: [Interval; 3],
    /// Some kept box shrank since the last refinement.
    pending: bool,
    /// When something last happened (a refinement, a publication of a moved box).
    news_at: Duration,
    /// Nothing new for `settle`.
    settled: bool,
    /// Settled and every live neighbour settled.
    converged: bool,
    /// The (settled, converged) of the latest publication.
    said: (bool, bool),
    /// Since when it has been converged with every live neighbour converged too.
    all_finished_at: Option<Duration>,
    repub: Republisher,
    phase: Phase,
    started: bool,
    report: ProtocolReport,
    scratch: Vec<(u32, [Interval; 3])>,
}

impl EagerProtocol {
    /// The protocol of drone `id` with these neighbours, for the epoch at `time` (s).
    pub fn new(id: u32, neighbours: &[u32], time: f64, cfg: ProtocolConfig) -> EagerProtocol {
        let mut ids = neighbours.to_vec();
        ids.sort_unstable();
        ids.dedup();
        ids.retain(|&j| j != id);
        EagerProtocol {
            id,
            time,
            cfg,
            scratch: Vec::with_capacity(ids.len()),
            nbrs: ids
                .into_iter()
                .map(|id| Neighbour {
                    id,
                    kept: None,
                    latest: None,
                    live: Liveness::default(),
                })
                .collect(),
            seq: 0,
            last_change: 0,
            sent: [Interval::EMPTY; 3],
            pending: false,
            news_at: Duration::ZERO,
            settled: false,
            converged: false,
            said: (false, false),
            all_finished_at: None,
            repub: Republisher::new(&cfg, 1),
            phase: Phase::Running,
            started: false,
            report: ProtocolReport::default(),
        }
    }

    /// Where the drone is.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The report so far.
    pub fn report(&self) -> &ProtocolReport {
        &self.report
    }

    /// The report, at the end.
    pub fn into_report(self) -> ProtocolReport {
        self.report
    }

    /// Takes in one received message (any epoch, any sender, any order, any number of times).
    pub fn receive(&mut self, m: &PositionMsg, now: Duration) {
        let Some(n) = admit(m, self.time, now, &mut self.report, &mut self.nbrs) else {
            return;
        };
        match n.latest {
            Some((seq, _, _)) if m.round <= seq => self.report.duplicates += 1,
            _ => n.latest = Some((m.round, m.done, m.done && m.latest_change == 1)),
        }
        let kept = match n.kept {
            Some(k) => [k[0] & m.pos[0], k[1] & m.pos[1], k[2] & m.pos[2]],
            None => m.pos,
        };
        if n.kept != Some(kept) {
            n.kept = Some(kept);
            self.pending = true;
        }
    }

    /// Publishes the current box with the current states; `moved`: by more than the
    /// tolerance since the last publication.
    fn publish(&mut self, est: &Estimator, moved: bool, now: Duration, out: &mut Vec<PositionMsg>) {
        let pos = est.broadcast();
        let changed = !self.started || moved;
        if self.started {
            self.seq += 1;
            if changed {
                self.last_change = self.seq;
                self.report.rounds += 1;
            }
        }
        self.started = true;
        self.sent = pos;
        self.said = (self.settled, self.converged);
        let m = PositionMsg {
            from: self.id,
            time: self.time,
            round: self.seq,
            pos,
            changed,
            last_change: self.last_change,
            latest_change: u32::from(self.converged),
            done: self.settled,
        };
        self.report.published += 1;
        self.repub.publish(m, now, out);
    }

    /// True if the broadcast box moved by more than the tolerance since the last publication.
    fn moved(&self, est: &Estimator) -> bool {
        let tol = est.tol();
        est.broadcast().iter().zip(&self.sent).any(|(a, b)| {
            a.is_empty() != b.is_empty()
                || (a.inf() - b.inf()).abs() > tol
                || (b.sup() - a.sup()).abs() > tol
        })
    }

    /// Advances as far as the messages received allow at time `now` (since the epoch started),
    /// refining `est` and appending what to publish to `out`. Returns the phase reached.
    pub fn poll(
        &mut self,
        est: &mut Estimator,
        now: Duration,
        out: &mut Vec<PositionMsg>,
    ) -> Result<Phase, PaverError> {
        if self.phase == Phase::Finished {
            return Ok(self.phase);
        }
        if !self.started {
            self.publish(est, true, now, out);
            self.news_at = now;
        }
        if now >= self.cfg.deadline {
            self.end_at_deadline(est, now, out);
            return Ok(self.phase);
        }
        // A neighbour that still has something to say but has gone quiet is not waited for.
        for n in self.nbrs.iter_mut().filter(|n| !n.finished()) {
            if n.live.quiet(now, &self.cfg) {
                n.live.dropped = true;
                if n.latest.is_some_and(|(_, done, _)| done) {
                    self.report.silent_after_finish.push(n.id);
                    self.report.silent_after_finish.sort_unstable();
                } else {
                    self.report.silent.push(n.id);
                    self.report.silent.sort_unstable();
                }
            }
        }
        let mut moved = false;
        if self.pending {
            self.pending = false;
            self.scratch.clear();
            self.scratch
                .extend(self.nbrs.iter().filter_map(|n| Some((n.id, n.kept?))));
            self.report.refinements += 1;
            est.refine(&self.scratch)?;
            self.news_at = now;
            moved = self.moved(est);
        }
        self.settled =
            !moved && (self.settled || now.saturating_sub(self.news_at) >= self.cfg.settle);
        let was_converged = self.converged;
        self.converged = self.settled && self.nbrs.iter().all(Neighbour::settled);
        if self.converged && !was_converged {
            self.report.converged_at = now;
        }
        if moved || self.said != (self.settled, self.converged) {
            self.publish(est, moved, now, out);
        }
        if !(self.converged && self.nbrs.iter().all(Neighbour::finished)) {
            self.all_finished_at = None;
        } else if self.all_finished_at.is_none() {
            self.all_finished_at = Some(now);
        }
        if self
            .all_finished_at
            .is_some_and(|t| now.saturating_sub(t) >= self.cfg.linger)
        {
            self.report.finished_at = now;
            self.phase = Phase::Finished;
            return Ok(self.phase);
        }
        self.phase = if self.converged {
            Phase::Lingering
        } else {
            Phase::Running
        };
        self.report.resent += self.repub.resend_if_due(now, out);
        Ok(self.phase)
    }

    fn end_at_deadline(&mut self, est: &Estimator, now: Duration, out: &mut Vec<PositionMsg>) {
        if !self.converged {
            self.report.deadline_hit = true;
            self.report.converged_at = now;
            for n in self.nbrs.iter_mut().filter(|n| !n.settled()) {
                n.live.dropped = true;
                self.report.silent.push(n.id);
            }
            self.report.silent.sort_unstable();
        }
        // The final box, said settled: the neighbours stop waiting for this drone.
        self.settled = true;
        if self.said.0 != self.settled {
            let moved = self.moved(est);
            self.publish(est, moved, now, out);
        }
        self.report.finished_at = now;
        self.phase = Phase::Finished;
    }
}

impl EpochProtocol for EagerProtocol {
    fn receive(&mut self, m: &PositionMsg, now: Duration) {
        EagerProtocol::receive(self, m, now)
    }

    fn poll(
        &mut self,
        est: &mut Estimator,
        now: Duration,
        out: &mut Vec<PositionMsg>,
    ) -> Result<Phase, PaverError> {
        EagerProtocol::poll(self, est, now, out)
    }

    fn report(&self) -> &ProtocolReport {
        &self.report
    }
}
