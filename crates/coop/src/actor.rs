//! [`run_actors`]: the cooperative fixed point with each drone an independent actor.

use crate::{Estimator, FleetOutcome, PositionMsg, Transport};
use setloc_ctc::PaverError;
use setloc_interval::Interval;
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Why an actor run failed.
#[derive(Debug, thiserror::Error)]
pub enum ActorError {
    /// A drone's refinement failed.
    #[error("drone {id}: {source}")]
    Paver {
        /// Drone id.
        id: u32,
        /// Cause.
        source: PaverError,
    },
    /// The fleet did not reach its fixed point in time (e.g. a link that loses everything).
    #[error(
        "drone {id} still waiting for round {round} after {secs:.1} s (network too lossy or a neighbour died)"
    )]
    Timeout {
        /// Drone id.
        id: u32,
        /// Round it waited for.
        round: u32,
        /// Time waited.
        secs: f64,
    },
}

/// Runs `fleet[k]` as an actor on its own thread, talking only through `transports[k]`.
///
/// Protocol (per actor): publish the box of round 0; to compute round `r + 1`, wait for every
/// neighbour's round-`r` message, refine if one of them changed, publish round `r + 1`. Each
/// message gossips the latest round in which any box moved; an actor stops once that round is
/// `diameter + 1` rounds old — no box can move any more — and then keeps answering until every
/// actor has stopped. `diameter` bounds the communication graph's diameter (the fleet size
/// always does). The result equals [`crate::cooperate`]'s, whatever the faults of the transport.
pub fn run_actors<T: Transport>(
    fleet: &mut [Estimator],
    transports: Vec<T>,
    max_rounds: u32,
    diameter: u32,
    timeout: Duration,
) -> Result<FleetOutcome, ActorError> {
    let stopped = AtomicUsize::new(0);
    let n = fleet.len();
    let results: Vec<Result<(u32, usize, bool), ActorError>> = std::thread::scope(|s| {
        let handles: Vec<_> = fleet
            .iter_mut()
            .zip(transports)
            .map(|(est, t)| {
                let stopped = &stopped;
                s.spawn(move || Actor::new(est, t, max_rounds, diameter, timeout).run(stopped, n))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("actor thread panicked"))
            .collect()
    });
    let mut out = FleetOutcome::default();
    for r in results {
        let (latest, sent, truncated) = r?;
        out.rounds = out.rounds.max(latest);
        out.messages += sent;
        out.truncated |= truncated;
    }
    Ok(out)
}

struct Actor<'a, T> {
    est: &'a mut Estimator,
    t: T,
    max_rounds: u32,
    diameter: u32,
    timeout: Duration,
    inbox: HashMap<(u32, u32), PositionMsg>,
    finals: HashMap<u32, PositionMsg>,
    sent: Vec<PositionMsg>,
    count: usize,
}

impl<'a, T: Transport> Actor<'a, T> {
    fn new(
        est: &'a mut Estimator,
        t: T,
        max_rounds: u32,
        diameter: u32,
        timeout: Duration,
    ) -> Self {
        Actor {
            est,
            t,
            max_rounds,
            diameter,
            timeout,
            inbox: HashMap::new(),
            finals: HashMap::new(),
            sent: Vec::new(),
            count: 0,
        }
    }

    fn publish(&mut self, m: PositionMsg) {
        self.t.publish(&m);
        self.count += 1;
        self.sent.push(m);
        if self.sent.len() > 2 {
            self.sent.remove(0);
        }
    }

    /// Re-publishes the last messages sent (a neighbour may have lost them).
    fn resend(&mut self) {
        for m in &self.sent {
            self.t.publish(m);
        }
    }

    fn receive(&mut self, buf: &mut Vec<PositionMsg>) {
        buf.clear();
        self.t.drain(buf);
        for m in buf.iter() {
            if m.done {
                self.finals.insert(m.from, *m);
            }
            self.inbox.entry((m.from, m.round)).or_insert(*m);
        }
    }

    /// Neighbour `id`'s `(box, changed, latest_change)` for round `r`, if known.
    fn heard(&self, id: u32, r: u32) -> Option<([Interval; 3], bool, u32)> {
        if let Some(m) = self.inbox.get(&(id, r)) {
            return Some((m.pos, m.changed, m.latest_change));
        }
        // A stopped neighbour's box is final from its last change on.
        self.finals
            .get(&id)
            .filter(|m| r >= m.last_change)
            .map(|m| (m.pos, r == m.last_change, m.latest_change))
    }

    fn run(mut self, stopped: &AtomicUsize, n: usize) -> Result<(u32, usize, bool), ActorError> {
        let id = self.est.id();
        let nbrs: Vec<u32> = self.est.neighbours().iter().map(|n| n.id).collect();
        let (mut round, mut last_change, mut latest) = (0u32, 0u32, 0u32);
        let truncated;
        self.publish(PositionMsg {
            from: id,
            round,
            pos: self.est.broadcast(),
            changed: true,
            last_change,
            latest_change: latest,
            done: false,
        });
        let mut buf = Vec::new();
        let start = Instant::now();
        let mut last_resend = Instant::now();
        loop {
            // Stop when no box can move any more, or at the round cap.
            if round > latest + self.diameter || round >= self.max_rounds {
                truncated = round >= self.max_rounds && round <= latest + self.diameter;
                break;
            }
            self.receive(&mut buf);
            let heard: Option<Vec<([Interval; 3], bool, u32)>> =
                nbrs.iter().map(|&j| self.heard(j, round)).collect();
            let Some(heard) = heard else {
                if start.elapsed() > self.timeout {
                    return Err(ActorError::Timeout {
                        id,
                        round: round + 1,
                        secs: start.elapsed().as_secs_f64(),
                    });
                }
                if last_resend.elapsed() > Duration::from_millis(2) {
                    self.resend();
                    last_resend = Instant::now();
                }
                std::thread::sleep(Duration::from_micros(50));
                continue;
            };
            latest = heard.iter().map(|h| h.2).fold(latest, u32::max);
            let changed = if heard.iter().any(|h| h.1) {
                let boxes: Vec<(u32, [Interval; 3])> =
                    nbrs.iter().zip(&heard).map(|(&j, h)| (j, h.0)).collect();
                self.est
                    .refine(&boxes)
                    .map_err(|source| ActorError::Paver { id, source })?
            } else {
                false
            };
            round += 1;
            if changed {
                last_change = round;
                latest = latest.max(round);
            }
            self.publish(PositionMsg {
                from: id,
                round,
                pos: self.est.broadcast(),
                changed,
                last_change,
                latest_change: latest,
                done: false,
            });
        }
        let fin = PositionMsg {
            from: id,
            round,
            pos: self.est.broadcast(),
            changed: false,
            last_change,
            latest_change: latest,
            done: true,
        };
        self.publish(fin);
        stopped.fetch_add(1, Ordering::SeqCst);
        // Keep answering until every actor has stopped: a neighbour may still miss our messages.
        while stopped.load(Ordering::SeqCst) < n {
            if start.elapsed() > self.timeout {
                return Err(ActorError::Timeout {
                    id,
                    round,
                    secs: start.elapsed().as_secs_f64(),
                });
            }
            self.receive(&mut buf);
            self.resend();
            std::thread::sleep(Duration::from_micros(200));
        }
        Ok((latest, self.count, truncated))
    }
}
