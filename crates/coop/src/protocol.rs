//! [`Protocol`]: one drone's side of the asynchronous cooperation, as a state machine.
//!
//! No I/O and no clock inside: the runtime feeds it the messages it received
//! ([`Protocol::receive`]) and the time since the epoch started ([`Protocol::poll`]), and
//! publishes what it returns. The in-process runtime (threads over [`crate::ChannelBus`]) and
//! the network one (`setloc node` over Zenoh) drive this same machine.
//!
//! * **Rounds without a barrier.** A drone refines as soon as the last round-`r` box it
//!   needs arrives, then publishes round `r + 1`; nobody waits for the fleet, only for its own
//!   live neighbours. Tagging boxes with their round is what makes the result independent of
//!   arrival order, duplicates and loss — the same boxes, bit for bit, as [`crate::cooperate`]
//!   (intersections being monotone, any order would give a guaranteed enclosure, but not the
//!   same one: the tolerance and the contractor passes depend on the order).
//! * **Loss.** While it waits, a drone re-publishes its latest messages after `resend` or, if
//!   longer, as long as its previous round took, then after twice that, and so on up to
//!   `resend_max` (starting again at each new message); a
//!   finished drone re-publishes its final message until each neighbour has finished too.
//! * **Silence.** A neighbour heard from but silent for `silence` (or never heard within
//!   `join`) while its box is needed is not used any more — fewer constraints, still
//!   guaranteed — and is reported ([`ProtocolReport::silent`]).
//! * **Time.** Every box carries its epoch's time. A box of an earlier time is *dropped*, not
//!   inflated by a maximum speed times its age: the data carry no guaranteed speed bound (an
//!   inflation by a guessed one would not be guaranteed), each neighbour's current box arrives
//!   within milliseconds anyway, and using old boxes would make the result depend on timing.
//!   A box of a later time only tells that its sender has finished this epoch.
//! * **End.** At quiescence (no box can move any more: the latest change gossiped is more than
//!   `diameter` rounds old), at `max_rounds`, or at the `deadline` (what the domain is then is
//!   still guaranteed; [`ProtocolReport::deadline_hit`] says so).

use crate::liveness::{Liveness, Peer, admit};
use crate::republish::Republisher;
use crate::{EpochProtocol, Estimator, PositionMsg, ProtocolMode};
use setloc_ctc::PaverError;
use setloc_interval::Interval;
use std::collections::HashMap;
use std::time::Duration;

/// Timing and termination of the protocol.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProtocolConfig {
    /// Round cap.
    pub max_rounds: u32,
    /// A bound on the communication graph's diameter (the fleet size always is one).
    pub diameter: u32,
    /// Shortest first re-publication delay while waiting (and while finished, until the
    /// neighbours are); the first delay is the previous round's duration if longer, and it
    /// doubles at each re-publication without progress, up to `resend_max`.
    pub resend: Duration,
    /// Longest re-publication delay (the backoff keeps re-sends of a large fleet from
    /// crowding out its messages).
    pub resend_max: Duration,
    /// A neighbour heard from, then silent this long while needed, is dropped.
    pub silence: Duration,
    /// A neighbour never heard from by this time since the epoch started is dropped (peers
    /// start and finish their own solves at different times).
    pub join: Duration,
    /// The epoch ends at this time whatever is missing.
    pub deadline: Duration,
    /// Once every neighbour has finished, the final box is still re-published this long: a
    /// neighbour may have lost the copies so far, and nothing tells (there are no acks).
    /// In eager mode the drone also keeps refining with what arrives meanwhile.
    pub linger: Duration,
    /// Rounds ([`Protocol`], the default: equals [`crate::cooperate`]) or eager
    /// ([`crate::EagerProtocol`]: refine on each arrival).
    pub mode: ProtocolMode,
    /// Eager mode: a drone with nothing new for this long says it is settled (`done`).
    /// Unused in round mode.
    pub settle: Duration,
}

impl Default for ProtocolConfig {
    fn default() -> Self {
        ProtocolConfig {
            max_rounds: 100,
            diameter: 100,
            resend: Duration::from_millis(2),
            resend_max: Duration::from_millis(32),
            silence: Duration::from_secs(2),
            join: Duration::from_secs(30),
            deadline: Duration::from_secs(60),
            linger: Duration::from_millis(50),
            mode: ProtocolMode::Rounds,
            settle: Duration::from_millis(5),
        }
    }
}

impl ProtocolConfig {
    /// The diameter of the communication graph where drone `ids[k]` hears `neighbours[k]`:
    /// the longest shortest path a box change travels to a drone it can reach (at least 1).
    /// It is the tightest valid `diameter`: quiescence is declared `diameter` rounds after the
    /// latest change, each of which costs a network round trip, so the fleet size (always a
    /// bound) makes a 16-drone full mesh wait 16 rounds where 1 suffices.
    pub fn hop_diameter(ids: &[u32], neighbours: &[Vec<u32>]) -> u32 {
        let index: HashMap<u32, usize> = ids.iter().enumerate().map(|(k, &id)| (id, k)).collect();
        // hears[s]: the drones that receive the boxes of drone s.
        let mut hears = vec![Vec::new(); ids.len()];
        for (k, nb) in neighbours.iter().enumerate() {
            for j in nb.iter().filter_map(|j| index.get(j)) {
                if *j != k {
                    hears[*j].push(k);
                }
            }
        }
        let mut longest = 1;
        let mut dist = vec![u32::MAX; ids.len()];
        let mut queue = std::collections::VecDeque::new();
        for s in 0..ids.len() {
            dist.fill(u32::MAX);
            dist[s] = 0;
            queue.push_back(s);
            while let Some(u) = queue.pop_front() {
                for &v in &hears[u] {
                    if dist[v] == u32::MAX {
                        dist[v] = dist[u] + 1;
                        longest = longest.max(dist[v]);
                        queue.push_back(v);
                    }
                }
            }
        }
        longest
    }
}

/// Where a drone is in the epoch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Cooperating: waiting for boxes, refining, publishing.
    Running,
    /// Own domain final; re-publishing the final box until every neighbour has finished.
    Lingering,
    /// Nothing more to do in this epoch.
    Finished,
}

/// What one drone's epoch was like.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ProtocolReport {
    /// The latest round in which some box moved, as this drone knows it.
    pub rounds: u32,
    /// Distinct messages published (one per round, plus the final one).
    pub published: usize,
    /// Re-publications (loss recovery).
    pub resent: usize,
    /// Messages received of this epoch from neighbours (duplicates included).
    pub received: usize,
    /// Of these, copies of a message already held.
    pub duplicates: usize,
    /// Messages of an earlier epoch (dropped).
    pub stale: usize,
    /// Messages of a later epoch (their senders had finished this one).
    pub later: usize,
    /// Messages from drones that are no neighbour (ignored).
    pub strangers: usize,
    /// Refinements run (rounds where some neighbour's box had moved).
    pub refinements: u32,
    /// Neighbours dropped as silent while their box was needed (ids, ascending).
    pub silent: Vec<u32>,
    /// Neighbours silent only after this drone had finished (harmless; not in `silent`).
    pub silent_after_finish: Vec<u32>,
    /// The deadline ended the epoch.
    pub deadline_hit: bool,
    /// `max_rounds` ended the epoch before quiescence.
    pub truncated: bool,
    /// When the own domain became final, since the epoch started.
    pub converged_at: Duration,
    /// When the epoch ended for this drone.
    pub finished_at: Duration,
}

#[derive(Debug)]
struct Neighbour {
    id: u32,
    /// Its boxes of this epoch by round.
    boxes: HashMap<u32, PositionMsg>,
    /// Its final message, once heard: its box holds from `last_change` on.
    fin: Option<PositionMsg>,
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
    /// Its `(box, changed, latest_change)` for round `r`, if known.
    fn heard(&self, r: u32) -> Option<([Interval; 3], bool, u32)> {
        if let Some(m) = self.boxes.get(&r) {
            return Some((m.pos, m.changed, m.latest_change));
        }
        self.fin
            .filter(|m| r >= m.last_change)
            .map(|m| (m.pos, r == m.last_change, m.latest_change))
    }

    fn finished(&self) -> bool {
        self.fin.is_some() || self.live.left || self.live.dropped
    }
}

/// One drone's protocol state for one epoch.
#[derive(Debug)]
pub struct Protocol {
    id: u32,
    time: f64,
    cfg: ProtocolConfig,
    nbrs: Vec<Neighbour>,
    round: u32,
    last_change: u32,
    latest: u32,
    /// The last two messages published (a neighbour may still need the one before the
    /// latest) and when to re-publish them.
    repub: Republisher,
    phase: Phase,
    started: bool,
    /// When every neighbour was first seen finished.
    all_finished_at: Option<Duration>,
    report: ProtocolReport,
    scratch: Vec<(u32, [Interval; 3])>,
}

impl Protocol {
    /// The protocol of drone `id` with these neighbours, for the epoch at `time` (s).
    pub fn new(id: u32, neighbours: &[u32], time: f64, cfg: ProtocolConfig) -> Protocol {
        let mut ids = neighbours.to_vec();
        ids.sort_unstable();
        ids.dedup();
        ids.retain(|&j| j != id);
        Protocol {
            id,
            time,
            cfg,
            nbrs: ids
                .into_iter()
                .map(|id| Neighbour {
                    id,
                    boxes: HashMap::new(),
                    fin: None,
                    live: Liveness::default(),
                })
                .collect(),
            round: 0,
            last_change: 0,
            latest: 0,
            repub: Republisher::new(&cfg, 2),
            phase: Phase::Running,
            started: false,
            all_finished_at: None,
            report: ProtocolReport::default(),
            scratch: Vec::new(),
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
        if m.done && n.fin.is_none() {
            n.fin = Some(*m);
        }
        if n.boxes.insert(m.round, *m).is_some() {
            self.report.duplicates += 1;
        }
    }

    fn msg(&self, changed: bool, done: bool) -> PositionMsg {
        PositionMsg {
            from: self.id,
            time: self.time,
            round: self.round,
            pos: [Interval::EMPTY; 3],
            changed,
            last_change: self.last_change,
            latest_change: self.latest,
            done,
        }
    }

    fn publish(&mut self, m: PositionMsg, now: Duration, out: &mut Vec<PositionMsg>) {
        self.report.published += 1;
        self.repub.publish(m, now, out);
    }

    fn resend_if_due(&mut self, now: Duration, out: &mut Vec<PositionMsg>) {
        self.report.resent += self.repub.resend_if_due(now, out);
    }

    /// Advances as far as the messages received allow at time `now` (since the epoch started),
    /// refining `est` and appending what to publish to `out`. Returns the phase reached.
    pub fn poll(
        &mut self,
        est: &mut Estimator,
        now: Duration,
        out: &mut Vec<PositionMsg>,
    ) -> Result<Phase, PaverError> {
        if !self.started {
            self.started = true;
            let m = PositionMsg {
                pos: est.broadcast(),
                ..self.msg(true, false)
            };
            self.publish(m, now, out);
        }
        if self.phase == Phase::Running {
            self.run(est, now, out)?;
        }
        if self.phase == Phase::Lingering {
            self.linger(now, out);
        }
        Ok(self.phase)
    }

    fn run(
        &mut self,
        est: &mut Estimator,
        now: Duration,
        out: &mut Vec<PositionMsg>,
    ) -> Result<(), PaverError> {
        loop {
            let quiescent = self.round > self.latest.saturating_add(self.cfg.diameter);
            if quiescent || self.round >= self.cfg.max_rounds || now >= self.cfg.deadline {
                self.report.truncated = !quiescent && self.round >= self.cfg.max_rounds;
                self.report.deadline_hit = !quiescent && !self.report.truncated;
                if self.report.deadline_hit {
                    // Whoever had not sent the box of this round in time was not used for it.
                    for n in self.nbrs.iter_mut().filter(|n| !n.live.dropped) {
                        if n.heard(self.round).is_none() {
                            n.live.dropped = true;
                            self.report.silent.push(n.id);
                        }
                    }
                }
                self.finish(est, now, out);
                return Ok(());
            }
            // The live neighbours' round-`r` boxes, or the first one missing.
            self.scratch.clear();
            let (mut any_changed, mut missing) = (false, false);
            let r = self.round;
            for n in self.nbrs.iter_mut().filter(|n| !n.live.dropped) {
                match n.heard(r) {
                    Some((pos, changed, latest)) => {
                        self.scratch.push((n.id, pos));
                        any_changed |= changed;
                        self.latest = self.latest.max(latest);
                    }
                    // One that moved on to a later epoch will not send this one's boxes any more.
                    None if n.live.left || n.live.quiet(now, &self.cfg) => {
                        n.live.dropped = true;
                        self.report.silent.push(n.id);
                    }
                    None => missing = true,
                }
            }
            if missing {
                self.resend_if_due(now, out);
                return Ok(());
            }
            let changed = if any_changed {
                self.report.refinements += 1;
                est.refine(&self.scratch)?
            } else {
                false
            };
            self.round += 1;
            if changed {
                self.last_change = self.round;
                self.latest = self.latest.max(self.round);
            }
            let m = PositionMsg {
                pos: est.broadcast(),
                ..self.msg(changed, false)
            };
            self.publish(m, now, out);
        }
    }

    fn finish(&mut self, est: &Estimator, now: Duration, out: &mut Vec<PositionMsg>) {
        self.report.rounds = self.latest;
        self.report.converged_at = now;
        self.report.silent.sort_unstable();
        let fin = PositionMsg {
            pos: est.broadcast(),
            ..self.msg(false, true)
        };
        self.publish(fin, now, out);
        self.phase = Phase::Lingering;
    }

    fn linger(&mut self, now: Duration, out: &mut Vec<PositionMsg>) {
        for n in self.nbrs.iter_mut().filter(|n| !n.finished()) {
            if n.live.quiet(now, &self.cfg) {
                n.live.dropped = true;
                self.report.silent_after_finish.push(n.id);
            }
        }
        if self.all_finished_at.is_none() && self.nbrs.iter().all(Neighbour::finished) {
            self.all_finished_at = Some(now);
        }
        let lingered = self
            .all_finished_at
            .is_some_and(|t| now.saturating_sub(t) >= self.cfg.linger);
        if lingered || now >= self.cfg.deadline {
            self.report.finished_at = now;
            self.report.silent_after_finish.sort_unstable();
            self.phase = Phase::Finished;
            return;
        }
        self.resend_if_due(now, out);
    }
}

impl EpochProtocol for Protocol {
    fn receive(&mut self, m: &PositionMsg, now: Duration) {
        Protocol::receive(self, m, now)
    }

    fn poll(
        &mut self,
        est: &mut Estimator,
        now: Duration,
        out: &mut Vec<PositionMsg>,
    ) -> Result<Phase, PaverError> {
        Protocol::poll(self, est, now, out)
    }

    fn report(&self) -> &ProtocolReport {
        &self.report
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hop_diameter_follows_who_hears_whom() {
        let mesh: Vec<Vec<u32>> = (1..=4)
            .map(|i| (1..=4).filter(|&j| j != i).collect())
            .collect();
        assert_eq!(ProtocolConfig::hop_diameter(&[1, 2, 3, 4], &mesh), 1);
        // A chain 1 - 2 - 3 - 4: a change at 1 needs 3 rounds to reach 4.
        let chain = vec![vec![2], vec![1, 3], vec![2, 4], vec![3]];
        assert_eq!(ProtocolConfig::hop_diameter(&[1, 2, 3, 4], &chain), 3);
        // Two separate pairs, and a stranger id ignored: changes never cross.
        let pairs = vec![vec![2, 99], vec![1], vec![4], vec![3]];
        assert_eq!(ProtocolConfig::hop_diameter(&[1, 2, 3, 4], &pairs), 1);
        // One-way: 1 hears 2, 2 hears 3: a change at 3 reaches 1 in 2 rounds.
        let oneway = vec![vec![2], vec![3], vec![]];
        assert_eq!(ProtocolConfig::hop_diameter(&[1, 2, 3], &oneway), 2);
    }
}
