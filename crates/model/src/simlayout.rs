//! [`Tiling`]: where the simulator's rooms are — one room holding the whole fleet
//! ([`Layout::Room`]), or copies of the room side by side on a square grid, each holding
//! [`SimConfig::tile_drones`] drones ([`Layout::Tiles`]). Everything placed in a room (homes,
//! landmarks, the base station) is placed in each tile as in the room, shifted by the tile's
//! offset; a room is the tiling of one tile.

use std::ops::Range;

use crate::simconfig::{Layout, SimConfig};

/// The rooms of a simulated world (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Tiling {
    room: [[f64; 2]; 3],
    drones: usize,
    per_tile: usize,
    cols: usize,
}

impl Tiling {
    /// The tiling of a checked `cfg`.
    pub fn new(cfg: &SimConfig) -> Self {
        let n = cfg.drones;
        let per_tile = match cfg.layout {
            Layout::Room => n,
            Layout::Tiles => cfg.tile_drones.min(n),
        };
        let tiles = n.div_ceil(per_tile);
        Tiling {
            room: cfg.room,
            drones: n,
            per_tile,
            cols: (tiles as f64).sqrt().ceil() as usize,
        }
    }

    /// Number of tiles (each holds at least one drone).
    pub fn tiles(&self) -> usize {
        self.drones.div_ceil(self.per_tile)
    }

    /// The tile of drone index `k`.
    pub fn tile_of(&self, k: usize) -> usize {
        k / self.per_tile
    }

    /// The drone indices of tile `t`.
    pub fn drones_in(&self, t: usize) -> Range<usize> {
        t * self.per_tile..((t + 1) * self.per_tile).min(self.drones)
    }

    /// The horizontal offset of tile `t` from the room (m).
    pub fn offset(&self, t: usize) -> [f64; 2] {
        let [w, h] = self.size();
        [(t % self.cols) as f64 * w, (t / self.cols) as f64 * h]
    }

    /// Tile `t`: the room shifted by its offset.
    pub fn room(&self, t: usize) -> [[f64; 2]; 3] {
        let [dx, dy] = self.offset(t);
        let [x, y, z] = self.room;
        [[x[0] + dx, x[1] + dx], [y[0] + dy, y[1] + dy], z]
    }

    /// `p` (a point of the room) in tile `t`.
    pub fn place(&self, t: usize, p: [f64; 3]) -> [f64; 3] {
        let [dx, dy] = self.offset(t);
        [p[0] + dx, p[1] + dy, p[2]]
    }

    /// The box of every tile of the grid (the room itself for one tile).
    pub fn extent(&self) -> [[f64; 2]; 3] {
        let [w, h] = self.size();
        let rows = self.tiles().div_ceil(self.cols);
        let [x, y, z] = self.room;
        [
            [x[0], x[0] + self.cols as f64 * w],
            [y[0], y[0] + rows as f64 * h],
            z,
        ]
    }

    /// An upper bound on the number of tiles with a point within horizontal distance `reach`
    /// of a point of a tile: those at most `ceil(reach / size) + 1` columns and rows away.
    pub fn tiles_within(&self, reach: f64) -> usize {
        let [w, h] = self.size();
        let rows = self.tiles().div_ceil(self.cols);
        let span = |size: f64, max: usize| {
            let k = (reach / size).ceil().min(max as f64) as usize + 1;
            (2 * k + 1).min(max)
        };
        (span(w, self.cols) * span(h, rows)).min(self.tiles())
    }

    fn size(&self) -> [f64; 2] {
        let [x, y, _] = self.room;
        [x[1] - x[0], y[1] - y[0]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_room_is_one_tile_and_tiles_cover_the_fleet() {
        let room = Tiling::new(&SimConfig {
            drones: 10,
            ..SimConfig::default()
        });
        assert_eq!((room.tiles(), room.drones_in(0)), (1, 0..10));
        assert_eq!(room.extent(), SimConfig::default().room);
        let cfg = SimConfig {
            drones: 10,
            ..SimConfig::default().tiled()
        };
        let t = Tiling::new(&cfg);
        // 3 tiles of 4, 4 and 2 drones on a 2 × 2 grid of 4 m tiles.
        assert_eq!(t.tiles(), 3);
        assert_eq!(
            (0..3).map(|k| t.drones_in(k)).collect::<Vec<_>>(),
            [0..4, 4..8, 8..10]
        );
        assert_eq!((t.tile_of(7), t.tile_of(8)), (1, 2));
        assert_eq!(t.offset(1), [4.0, 0.0]);
        assert_eq!(t.room(2)[1], [4.0, 8.0]);
        assert_eq!(t.extent()[..2], [[0.0, 8.0], [0.0, 8.0]]);
        assert_eq!(t.place(3, [1.0, 2.0, 0.5]), [5.0, 6.0, 0.5]);
        assert_eq!(t.tiles_within(1.0), 3);
    }
}
