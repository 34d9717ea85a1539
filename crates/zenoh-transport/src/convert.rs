//! [`PositionMsg`] ↔ [`Report`]: the protocol's message as the wire format carries it.

use setloc_coop::PositionMsg;
use setloc_interval::Interval;
use setloc_wire::Report;

/// The wire report of `m` (bounds as they are; the empty interval is `(+∞, −∞)`).
pub fn to_report(m: &PositionMsg) -> Report {
    Report {
        round: m.round,
        pos: m.pos.map(|i| (i.inf(), i.sup())),
        changed: m.changed,
        last_change: m.last_change,
        latest_change: m.latest_change,
        done: m.done,
    }
}

/// The protocol message of a verified report from drone `from` for the epoch at `time`. The
/// bounds were checked by the decoder (intervals or the empty set), so the box is exactly the
/// one sent.
pub fn from_report(from: u32, time: f64, r: &Report) -> PositionMsg {
    PositionMsg {
        from,
        time,
        round: r.round,
        pos: r.pos.map(|(lo, hi)| Interval::new(lo, hi)),
        changed: r.changed,
        last_change: r.last_change,
        latest_change: r.latest_change,
        done: r.done,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_survive_the_conversion_bit_for_bit() {
        let m = PositionMsg {
            from: 3,
            time: 0.25,
            round: 7,
            pos: [
                Interval::new(0.1, 0.30000000000000004),
                Interval::EMPTY,
                Interval::new(f64::NEG_INFINITY, -1e-300),
            ],
            changed: true,
            last_change: 6,
            latest_change: 7,
            done: true,
        };
        let back = from_report(3, 0.25, &to_report(&m));
        assert_eq!(back, m);
        assert!(back.pos[1].is_empty());
        assert_eq!(
            back.pos[0].sup().to_bits(),
            0.30000000000000004f64.to_bits()
        );
    }
}
