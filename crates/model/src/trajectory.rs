//! [`Trajectory`]: a smooth near-hover flight around a home position, facing the room centre.
//!
//! Position: `home + (ax·sin(ωx t + φx), ay·sin(ωy t + φy), az·sin(ωz t + φz))` (a slow
//! Lissajous figure). Yaw: towards the room centre from the current position, plus a slow
//! oscillation. Roll and pitch: slow oscillations of a few degrees.

use std::f64::consts::TAU;

use rand::Rng;

use crate::frames::Pose;

/// One sinusoid `amp · sin(omega · t + phase)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wave {
    /// Amplitude (m or rad).
    pub amp: f64,
    /// Angular frequency (rad/s).
    pub omega: f64,
    /// Phase (rad).
    pub phase: f64,
}

impl Wave {
    /// Value at time `t`.
    pub fn at(&self, t: f64) -> f64 {
        self.amp * (self.omega * t + self.phase).sin()
    }

    /// A wave with amplitude in `amp` and period in `period_s`, random phase.
    pub fn random(rng: &mut impl Rng, amp: [f64; 2], period_s: [f64; 2]) -> Wave {
        let a = uniform(rng, amp);
        let p = uniform(rng, period_s);
        Wave {
            amp: a,
            omega: TAU / p,
            phase: uniform(rng, [0.0, TAU]),
        }
    }
}

/// `U(lo, hi)` without panicking on `lo == hi`.
pub(crate) fn uniform(rng: &mut impl Rng, [lo, hi]: [f64; 2]) -> f64 {
    lo + (hi - lo) * rng.random::<f64>()
}

/// A drone's flight: position, yaw and attitude as functions of time.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// Home position (m).
    pub home: [f64; 3],
    /// Point the drone faces (m, only x, y used).
    pub look_at: [f64; 2],
    /// Excursions along x, y, z.
    pub pos: [Wave; 3],
    /// Yaw oscillation around the look-at direction.
    pub yaw: Wave,
    /// Roll.
    pub roll: Wave,
    /// Pitch.
    pub pitch: Wave,
}

impl Trajectory {
    /// A random near-hover flight around `home`: horizontal radius 0.2–0.5 m, vertical ±0.1 m,
    /// periods 8–20 s, yaw ±10°, roll and pitch ±2–4°.
    pub fn random(rng: &mut impl Rng, home: [f64; 3], look_at: [f64; 2]) -> Self {
        let slow = [8.0, 20.0];
        let deg = |d: [f64; 2]| d.map(f64::to_radians);
        Trajectory {
            home,
            look_at,
            pos: [
                Wave::random(rng, [0.2, 0.5], slow),
                Wave::random(rng, [0.2, 0.5], slow),
                Wave::random(rng, [0.05, 0.1], slow),
            ],
            yaw: Wave::random(rng, deg([5.0, 10.0]), slow),
            roll: Wave::random(rng, deg([2.0, 4.0]), [3.0, 8.0]),
            pitch: Wave::random(rng, deg([2.0, 4.0]), [3.0, 8.0]),
        }
    }

    /// The largest distance from `home` the flight ever reaches (m): the norm of the three
    /// amplitudes.
    pub fn max_excursion(&self) -> f64 {
        self.pos.iter().map(|w| w.amp * w.amp).sum::<f64>().sqrt()
    }

    /// The pose at time `t` (yaw in `(−π, π]` before the oscillation is added).
    pub fn pose(&self, t: f64) -> Pose {
        let [x, y, z] = std::array::from_fn(|a| self.home[a] + self.pos[a].at(t));
        let face = (self.look_at[1] - y).atan2(self.look_at[0] - x);
        Pose {
            x,
            y,
            z,
            roll: self.roll.at(t),
            pitch: self.pitch.at(t),
            yaw: face + self.yaw.at(t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn stays_near_home_and_faces_the_centre() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let tr = Trajectory::random(&mut rng, [1.0, 1.0, 1.5], [2.0, 2.0]);
        for k in 0..100 {
            let p = tr.pose(k as f64 * 0.2);
            assert!(
                (p.x - 1.0).abs() <= 0.5 && (p.y - 1.0).abs() <= 0.5 && (p.z - 1.5).abs() <= 0.1
            );
            assert!(p.roll.abs() <= 4f64.to_radians() && p.pitch.abs() <= 4f64.to_radians());
            let off = [p.x - 1.0, p.y - 1.0, p.z - 1.5];
            assert!(off.iter().map(|o| o * o).sum::<f64>().sqrt() <= tr.max_excursion());
            let face = (2.0 - p.y).atan2(2.0 - p.x);
            assert!((p.yaw - face).abs() <= 10f64.to_radians() + 1e-12);
        }
    }
}
