//! [`Transport`]: how an actor sends and receives, whatever carries the bytes.

use crate::PositionMsg;

/// A drone's link to its neighbours. Implementations may lose, duplicate, reorder or delay
/// messages: the protocol tolerates all four (rounds are tagged; actors re-send until heard).
pub trait Transport: Send {
    /// Sends `msg` to the drone's neighbours (best effort).
    fn publish(&mut self, msg: &PositionMsg);

    /// Appends every message received since the last call to `out` (non-blocking).
    fn drain(&mut self, out: &mut Vec<PositionMsg>);
}

/// A borrowed transport is one (so that a caller keeps its links, and their counters, after a
/// run that takes transports by value).
impl<T: Transport + ?Sized> Transport for &mut T {
    fn publish(&mut self, msg: &PositionMsg) {
        (**self).publish(msg)
    }

    fn drain(&mut self, out: &mut Vec<PositionMsg>) {
        (**self).drain(out)
    }
}
