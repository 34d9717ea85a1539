#![allow(missing_docs)] // a bench binary
//! Scale: the in-process cooperative epoch of simulated fleets of 4, 16, 100 and 1000 drones in
//! the tiled world (`SimConfig::tiled`, `setloc sim --scale-area`: the room repeated as tiles of
//! 4 drones, radio range 3.5 m), default solve options (eps 0.01), plain cooperation. Each
//! epoch runs as `solve_epoch` does (own solves, `estimators`, `cooperate`) on a one-thread
//! pool, timed by the thread's own CPU time (`/proc/thread-self/schedstat`; wall time where
//! that is missing), so that the figure is the work done whatever else the machine runs:
//! per-drone own-solve and cooperation times are the epoch's divided by the fleet size.
//!
//! Every fleet flies the same 20 s with the same per-drone world: the random failure episodes
//! (one a drone), not the default's two explicit episodes of drone R1 (half the flight of one
//! drone in four at 4 drones, of one in a thousand at 1000). The tiles' landmarks are drawn at
//! random, and a drone's cost depends on its tile's: a small fleet is therefore flown with
//! several seeds, so that every size is measured over at least `--tiles` tiles (25), and
//! sampled at `E = clamp(ceil(drone_epochs / (n · seeds)), 5, 100)` epochs evenly spread over
//! the flight (the simulator at `E / 20` Hz). The figures are medians over those epochs (× seeds);
//! an epoch shorter than 100 ms is timed as a batch of repeats (the CPU clock ticks).
//!
//! Run: `cargo bench -p setloc-coop --bench scale [-- --sizes 4,16,100,1000 --drone-epochs
//! 1000 --tiles 25] [--room]` (`--room`: every fleet in the one room instead, for contrast). Prints a Markdown table (`bench/scale.md`) and a headline line.

use setloc_coop::{CoopOptions, cooperate, estimators};
use setloc_model::csp::solve_drone;
use setloc_model::{Scenario, SimConfig, simulate};
use std::sync::Arc;

struct Args {
    sizes: Vec<usize>,
    drone_epochs: usize,
    tiles: usize,
    /// `--room`: every fleet in the one 4 × 4 m room (the world before tiling), for contrast.
    room: bool,
}

/// The flight every fleet flies (s).
const FLIGHT_S: f64 = 20.0;
/// Shortest timed interval (ms): shorter epochs are repeated within one.
const MIN_TIMED_MS: f64 = 100.0;

fn args() -> Args {
    let mut a = Args {
        sizes: vec![4, 16, 100, 1000],
        drone_epochs: 1000,
        tiles: 25,
        room: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().unwrap_or_else(|| panic!("{flag} needs a value"));
        let number = |v: String| {
            v.parse::<usize>()
                .unwrap_or_else(|_| panic!("{v}: a number"))
        };
        match flag.as_str() {
            "--sizes" => a.sizes = value().split(',').map(|s| number(s.into())).collect(),
            "--drone-epochs" => a.drone_epochs = number(value()),
            "--tiles" => a.tiles = number(value()),
            "--room" => a.room = true,
            _ => {} // cargo bench passes --bench
        }
    }
    a
}

/// This thread's CPU time (ns), if the kernel says.
fn thread_cpu_ns() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

/// How epochs are timed: the thread's CPU time where the kernel counts it, else wall time.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Clock {
    Cpu,
    Wall(std::time::Instant),
}

impl Clock {
    /// CPU time if a thread that computed for a while has some (some kernels report 0).
    fn probe() -> Clock {
        let start = std::time::Instant::now();
        let mut x = 0u64;
        while start.elapsed().as_millis() < 50 {
            x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
        }
        match thread_cpu_ns() {
            Some(ns) if ns > 0 => Clock::Cpu,
            _ => Clock::Wall(start),
        }
    }

    fn now_ms(self) -> f64 {
        match self {
            Clock::Cpu => thread_cpu_ns().expect("probed") as f64 / 1e6,
            Clock::Wall(origin) => origin.elapsed().as_secs_f64() * 1e3,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Clock::Cpu => "thread CPU time",
            Clock::Wall(_) => "wall time",
        }
    }
}

/// `(own solves ms, cooperation ms, rounds)` of one epoch, on the current thread, each the
/// mean of `repeats` runs timed together.
fn epoch(scn: &Arc<Scenario>, opts: &CoopOptions, repeats: usize, clock: Clock) -> (f64, f64, u32) {
    let solve_all = || -> Vec<_> {
        (scn.drones.iter())
            .map(|d| solve_drone(scn, d, &opts.solve, &[]).unwrap_or_else(|e| panic!("{e}")))
            .collect()
    };
    let t0 = clock.now_ms();
    for _ in 1..repeats {
        std::hint::black_box(solve_all());
    }
    let domains = solve_all();
    let t1 = clock.now_ms();
    let fleet = estimators(scn, domains, opts);
    let mut copies = vec![fleet; repeats];
    let t2 = clock.now_ms();
    let mut rounds = 0;
    for f in &mut copies {
        rounds = cooperate(f, opts.max_rounds)
            .unwrap_or_else(|e| panic!("{e}"))
            .rounds;
    }
    let t3 = clock.now_ms();
    // Building the estimators (untimed, as in `solve_epoch`) lies between t1 and t2.
    let r = repeats as f64;
    ((t1 - t0) / r, (t3 - t2) / r, rounds)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// One fleet size's figures.
struct Row {
    drones: usize,
    neighbours: f64,
    image_points: f64,
    base_ranges: f64,
    own_ms: f64,
    coop_ms: f64,
    epoch_ms: f64,
    rounds: f64,
    seeds: usize,
    epochs: usize,
}

fn measure(n: usize, a: &Args, opts: &CoopOptions, clock: Clock) -> Row {
    let tiles = if a.room {
        1
    } else {
        n.div_ceil(SimConfig::default().tile_drones)
    };
    let seeds = a.tiles.div_ceil(tiles);
    let epochs = a.drone_epochs.div_ceil(n * seeds).clamp(5, 100);
    let scenarios: Vec<Arc<Scenario>> = (1..=seeds as u64)
        .flat_map(|seed| {
            let world = if a.room {
                SimConfig::default()
            } else {
                SimConfig::default().tiled()
            };
            let cfg = SimConfig {
                drones: n,
                seed,
                duration_s: FLIGHT_S,
                rate_hz: epochs as f64 / FLIGHT_S,
                failures: Vec::new(),
                ..world
            };
            let ds = simulate(&cfg).unwrap_or_else(|e| panic!("{e}"));
            ds.epochs.into_iter().map(|e| Arc::new(e.scenario))
        })
        .collect();
    let per = |f: &dyn Fn(&Scenario) -> usize| {
        let total: usize = scenarios.iter().map(|s| f(s)).sum();
        total as f64 / (n * scenarios.len()) as f64
    };
    let neighbours = per(&|s| 2 * s.inter_dist.len());
    let image_points = per(&|s| s.drones.iter().map(|d| d.image.len()).sum());
    let base_ranges = per(&|s| s.drones.iter().map(|d| d.base_ranges.len()).sum());
    let one_thread = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a thread pool");
    let (mut own, mut coop, mut total, mut rounds) = (vec![], vec![], vec![], vec![]);
    for scn in &scenarios {
        // A first run sizes the batch (and warms the caches).
        let (o, c, _) = one_thread.install(|| epoch(scn, opts, 1, clock));
        let repeats = (MIN_TIMED_MS / (o + c).max(1e-3)).ceil().clamp(1.0, 1000.0) as usize;
        let (own_ms, coop_ms, r) = one_thread.install(|| epoch(scn, opts, repeats, clock));
        own.push(own_ms / n as f64);
        coop.push(coop_ms / n as f64);
        total.push(own_ms + coop_ms);
        rounds.push(f64::from(r));
    }
    Row {
        drones: n,
        neighbours,
        image_points,
        base_ranges,
        seeds,
        epochs: own.len(),
        own_ms: median(own),
        coop_ms: median(coop),
        epoch_ms: median(total),
        rounds: median(rounds),
    }
}

fn main() {
    let a = args();
    let clock = Clock::probe();
    println!("timed by {}\n", clock.name());
    let opts = CoopOptions::default();
    println!(
        "| drones | neighbours (mean) | image points | base ranges | own solve ms/drone | coop ms/drone | epoch ms | epoch ms/drone | vs first | rounds | seeds × epochs |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut rows: Vec<Row> = Vec::new();
    for &n in &a.sizes {
        let r = measure(n, &a, &opts, clock);
        let per_drone = r.epoch_ms / r.drones as f64;
        let first = rows
            .first()
            .map_or(per_drone, |f| f.epoch_ms / f.drones as f64);
        println!(
            "| {} | {:.2} | {:.2} | {:.2} | {:.3} | {:.3} | {:.1} | {:.3} | {:.2}× | {} | {} × {} |",
            r.drones,
            r.neighbours,
            r.image_points,
            r.base_ranges,
            r.own_ms,
            r.coop_ms,
            r.epoch_ms,
            per_drone,
            per_drone / first,
            r.rounds,
            r.seeds,
            r.epochs / r.seeds
        );
        rows.push(r);
    }
    if let (Some(f), Some(l)) = (rows.first(), rows.last()) {
        let (pf, pl) = (f.epoch_ms / f.drones as f64, l.epoch_ms / l.drones as f64);
        println!(
            "\nheadline: {} drones with {:.1} neighbours each: {:.2} ms per drone-epoch ({:.2}× the {}-drone fleet's {:.2} ms), epoch {:.0} ms on one core ({})",
            l.drones,
            l.neighbours,
            pl,
            pl / pf,
            f.drones,
            pf,
            l.epoch_ms,
            clock.name()
        );
    }
}
