//! [`Lossy`]: any transport, losing a share of what it sends (fault injection).

use crate::{PositionMsg, Transport};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Wraps a transport so that each publication is lost with probability `drop` (seeded), to
/// show that the protocol's re-publication recovers from loss on any transport.
pub struct Lossy<T> {
    inner: T,
    drop: f64,
    rng: ChaCha8Rng,
    dropped: u64,
}

impl<T> Lossy<T> {
    /// `inner`, losing each publication with probability `drop` (clamped to `[0, 1]`).
    pub fn new(inner: T, drop: f64, seed: u64) -> Lossy<T> {
        Lossy {
            inner,
            drop: drop.clamp(0.0, 1.0),
            rng: ChaCha8Rng::seed_from_u64(seed),
            dropped: 0,
        }
    }

    /// Publications lost so far.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// The wrapped transport.
    pub fn inner(&self) -> &T {
        &self.inner
    }

    /// The wrapped transport, mutably.
    pub fn inner_mut(&mut self) -> &mut T {
        &mut self.inner
    }
}

impl<T: Transport> Transport for Lossy<T> {
    fn publish(&mut self, msg: &PositionMsg) {
        if self.drop > 0.0 && self.rng.random_bool(self.drop) {
            self.dropped += 1;
        } else {
            self.inner.publish(msg);
        }
    }

    fn drain(&mut self, out: &mut Vec<PositionMsg>) {
        self.inner.drain(out)
    }
}
