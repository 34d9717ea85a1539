//! The simulator's injected faults ([`FaultConfig`]): the random draws that decide them and
//! the faulty measurements they produce.
//!
//! Every draw comes from the fault stream (a generator of its own, [`fault_stream`]) in a fixed
//! number per drone, image point and range, whatever the rates and whatever was decided: the
//! noise stream, hence every healthy measurement, is the same at any rate, and with one seed a
//! uniform `u < rate` injects at a lower rate only where it also does at a higher one.

use std::f64::consts::TAU;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use setloc_interval::Interval;

use crate::simconfig::FaultConfig;
use crate::trajectory::uniform;

/// The generator of the faults of a simulation seeded with `seed`: stream 1 of the same
/// ChaCha8 key (the noise uses stream 0).
pub(crate) fn fault_stream(seed: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(1);
    rng
}

/// A vector of length uniform in `[lo, hi]` in a uniform direction, from two uniforms of
/// `[0, 1)`.
fn polar([lo, hi]: [f64; 2], len: f64, angle: f64) -> [f64; 2] {
    let (m, a) = (lo + (hi - lo) * len, TAU * angle);
    [m * a.cos(), m * a.sin()]
}

/// The draws of one drone in one epoch.
pub(crate) struct DroneDraws {
    shift: [f64; 3],
    wrong_box: [f64; 3],
}

impl DroneDraws {
    pub(crate) fn draw(rng: &mut impl Rng) -> Self {
        DroneDraws {
            shift: rng.random(),
            wrong_box: rng.random(),
        }
    }

    /// The image shift (px) injected outside a failure episode, if any.
    pub(crate) fn shift(&self, f: &FaultConfig, shift_px: [f64; 2]) -> Option<(f64, f64)> {
        let [hit, len, angle] = self.shift;
        (hit < f.shift_rate).then(|| {
            let [du, dv] = polar(shift_px, len, angle);
            (du, dv)
        })
    }

    /// The offset (m) added to the box this drone broadcasts, if it broadcasts a wrong one.
    pub(crate) fn wrong_box(&self, f: &FaultConfig) -> Option<[f64; 2]> {
        let [hit, len, angle] = self.wrong_box;
        (hit < f.wrong_box_rate).then(|| polar(f.wrong_box_offset_m, len, angle))
    }
}

/// The draws of one image point (one landmark in view).
pub(crate) struct PointDraws {
    hit: f64,
    pick: f64,
    pixel: [f64; 2],
    noise: [f64; 2],
}

impl PointDraws {
    pub(crate) fn draw(rng: &mut impl Rng) -> Self {
        PointDraws {
            hit: rng.random(),
            pick: rng.random(),
            pixel: rng.random(),
            noise: rng.random(),
        }
    }

    /// The wrong association reported for the landmark at `slot` of the drone's `in_view`
    /// true pixels, if one is injected: another landmark's pixel with the usual noise of
    /// `±pixel` px, or a random pixel of the `width` × `height` image if no other is in view.
    pub(crate) fn wrong_association(
        &self,
        f: &FaultConfig,
        slot: usize,
        in_view: &[(f64, f64)],
        pixel: f64,
        (width, height): (f64, f64),
    ) -> Option<(Interval, Interval)> {
        if self.hit >= f.wrong_association_rate {
            return None;
        }
        let (u, v) = if in_view.len() > 1 {
            // one of the others, uniformly: index in 0..len-1, skipping `slot`
            let others = in_view.len() - 1;
            let mut j = ((self.pick * others as f64) as usize).min(others - 1);
            if j >= slot {
                j += 1;
            }
            in_view[j]
        } else {
            (self.pixel[0] * width, self.pixel[1] * height)
        };
        let [nu, nv] = self.noise.map(|n| pixel * (2.0 * n - 1.0));
        Some((
            Interval::centered(u + nu, pixel),
            Interval::centered(v + nv, pixel),
        ))
    }
}

/// The draws of one UWB range.
pub(crate) struct RangeDraws {
    hit: f64,
    bias: f64,
}

impl RangeDraws {
    pub(crate) fn draw(rng: &mut impl Rng) -> Self {
        RangeDraws {
            hit: rng.random(),
            bias: rng.random(),
        }
    }

    /// The NLOS bias (m) of this range, if one is injected.
    pub(crate) fn nlos_bias(&self, f: &FaultConfig) -> Option<f64> {
        let [lo, hi] = f.nlos_bias_m;
        (self.hit < f.nlos_rate).then_some(lo + (hi - lo) * self.bias)
    }
}

/// A range measured with a positive NLOS `bias` (m): `value = truth + U(−b, b) + bias` (the
/// noise drawn from the noise stream `rng`, as for a healthy range), `[value − b, value + b]`,
/// clamped to `lo >= 0`, *not* hulled with the truth.
pub(crate) fn biased_range(rng: &mut impl Rng, truth: f64, b: f64, bias: f64) -> Interval {
    let d = Interval::centered(truth + uniform(rng, [-b, b]) + bias, b);
    Interval::new(d.inf().max(0.0), d.sup())
}
