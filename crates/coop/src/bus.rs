//! [`ChannelBus`]: the in-process transport (threads + channels), with injectable faults.

use crate::{PositionMsg, Transport};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use std::sync::mpsc::{Receiver, Sender, channel};

/// Faults injected on every link (per message, seeded).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Faults {
    /// Probability that a message is lost.
    pub loss: f64,
    /// Probability that a message is delivered twice.
    pub duplicate: f64,
    /// Probability that a message is held back for a few receptions (delay and reordering).
    pub delay: f64,
    /// Seed of the fault generator.
    pub seed: u64,
}

impl Faults {
    /// A perfect network.
    pub const NONE: Faults = Faults {
        loss: 0.0,
        duplicate: 0.0,
        delay: 0.0,
        seed: 0,
    };
}

/// One drone's endpoint on the in-process bus.
pub struct ChannelBus {
    out: Vec<Sender<PositionMsg>>,
    inbox: Receiver<PositionMsg>,
    held: Vec<(u32, PositionMsg)>,
    faults: Faults,
    rng: ChaCha8Rng,
}

impl ChannelBus {
    /// Endpoints for drones `ids` where drone `ids[k]` talks to `neighbours[k]` (ids).
    pub fn fleet(ids: &[u32], neighbours: &[Vec<u32>], faults: Faults) -> Vec<ChannelBus> {
        let (senders, receivers): (Vec<_>, Vec<_>) = ids.iter().map(|_| channel()).unzip();
        let index: HashMap<u32, usize> = ids.iter().enumerate().map(|(k, &id)| (id, k)).collect();
        receivers
            .into_iter()
            .enumerate()
            .map(|(k, inbox)| ChannelBus {
                out: neighbours[k]
                    .iter()
                    .filter_map(|n| index.get(n))
                    .map(|&j| senders[j].clone())
                    .collect(),
                inbox,
                held: Vec::new(),
                faults,
                rng: ChaCha8Rng::seed_from_u64(
                    faults.seed ^ (0x9E37_79B9_7F4A_7C15u64.wrapping_mul(k as u64 + 1)),
                ),
            })
            .collect()
    }
}

impl Transport for ChannelBus {
    fn publish(&mut self, msg: &PositionMsg) {
        for s in &self.out {
            if self.rng.random_bool(self.faults.loss.clamp(0.0, 1.0)) {
                continue;
            }
            let copies = if self.rng.random_bool(self.faults.duplicate.clamp(0.0, 1.0)) {
                2
            } else {
                1
            };
            for _ in 0..copies {
                // A receiver that already stopped has dropped its inbox: nothing to do.
                let _ = s.send(*msg);
            }
        }
    }

    fn drain(&mut self, out: &mut Vec<PositionMsg>) {
        // Messages held back earlier are released after a few receptions (delay + reorder).
        let mut still = Vec::new();
        for (wait, m) in self.held.drain(..) {
            if wait == 0 {
                out.push(m)
            } else {
                still.push((wait - 1, m))
            }
        }
        self.held = still;
        while let Ok(m) = self.inbox.try_recv() {
            if self.rng.random_bool(self.faults.delay.clamp(0.0, 1.0)) {
                let wait = self.rng.random_range(1..4);
                self.held.push((wait, m));
            } else {
                out.push(m);
            }
        }
    }
}
