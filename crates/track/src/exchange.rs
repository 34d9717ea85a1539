//! Boxes exchanged between trackers over time: each tagged with the step of the run it holds
//! after, so that a tracker fed by messages reproduces the one fed in-process.

use setloc_interval::Interval;

/// A body's box after its step `round − 1` (round 0: before any), at `t` (its tracker's
/// time). A layout may use two rounds a step (a box sent, a box answered).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateMsg {
    /// The body's index in the run.
    pub drone: usize,
    /// Its step plus one.
    pub round: u32,
    /// Time of its box (s).
    pub t: f64,
    /// The box `(x, y, z)`.
    pub state: [Interval; 3],
}

/// What has arrived from the neighbours.
pub trait Inbox {
    /// Drone `drone`'s box of exactly `round`, with its time, if received.
    fn state(&self, drone: usize, round: u32) -> Option<(f64, [Interval; 3])>;
    /// Whether drone `drone` has published a round at least `round`.
    fn passed(&self, drone: usize, round: u32) -> bool;
}

/// Why [`DroneRun::poll`] stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wait {
    /// For drone `drone`'s box of round `round`.
    State {
        /// The drone.
        drone: usize,
        /// The round.
        round: u32,
    },
    /// For drone `drone` to pass round `round`.
    Passed {
        /// The drone.
        drone: usize,
        /// The round.
        round: u32,
    },
    /// Every step is done.
    Finished,
}

/// The boxes received, by sender and round: the [`Inbox`] of a tracker fed by messages.
#[derive(Clone, Debug, Default)]
pub struct Mailbox {
    states: std::collections::HashMap<(usize, u32), (f64, [Interval; 3])>,
    latest: std::collections::HashMap<usize, u32>,
}

impl Mailbox {
    /// Files a received box (a copy of one already held changes nothing).
    pub fn insert(&mut self, m: &StateMsg) {
        self.states.insert((m.drone, m.round), (m.t, m.state));
        let l = self.latest.entry(m.drone).or_insert(0);
        *l = (*l).max(m.round);
    }
}

impl Inbox for Mailbox {
    fn state(&self, drone: usize, round: u32) -> Option<(f64, [Interval; 3])> {
        self.states.get(&(drone, round)).copied()
    }

    fn passed(&self, drone: usize, round: u32) -> bool {
        self.latest.get(&drone).is_some_and(|&r| r >= round)
    }
}
