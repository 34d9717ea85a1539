//! Diagnostic: one simulated epoch over Zenoh on loopback, with each drone's timeline
//! (publish / receive / finish) and, per drone, the neighbour it waited for last.
//! Run: `cargo run --release -p setloc-zenoh --example epoch_timeline -- 16 3`.

use setloc_coop::*;
use setloc_model::csp::SolveOptions;
use setloc_wire::{FleetId, FleetKey};
use setloc_zenoh::{ZenohTransport, loopback_mesh};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// (time since epoch start, drone, 'P'ublish or 'R'eceive, message)
type Log = Arc<Mutex<Vec<(Duration, u32, char, PositionMsg)>>>;

struct Logged<'a> {
    inner: &'a mut ZenohTransport,
    id: u32,
    start: Instant,
    log: Log,
}

impl Transport for Logged<'_> {
    fn publish(&mut self, m: &PositionMsg) {
        self.inner.publish(m);
        let t = self.start.elapsed();
        self.log.lock().unwrap().push((t, self.id, 'P', *m));
    }
    fn drain(&mut self, out: &mut Vec<PositionMsg>) {
        let n = out.len();
        self.inner.drain(out);
        let t = self.start.elapsed();
        let mut log = self.log.lock().unwrap();
        for m in &out[n..] {
            log.push((t, self.id, 'R', *m));
        }
    }
}

/// CPU time of this process so far (user + system, from /proc; 10 ms ticks).
fn cpu() -> Duration {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<u64> = after
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    // Fields 14 and 15 (utime, stime) are the 12th and 13th after the command name.
    let ticks = f.get(10).copied().unwrap_or(0) + f.get(11).copied().unwrap_or(0);
    Duration::from_millis(ticks * 10)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let drones: usize = args.get(1).map_or(16, |s| s.parse().unwrap());
    let epochs: usize = args.get(2).map_or(3, |s| s.parse().unwrap());
    let resend_ms: u64 = args.get(3).map_or(2, |s| s.parse().unwrap());
    let diameter_arg: u32 = args.get(4).map_or(0, |s| s.parse().unwrap());
    let quiet = args.get(5).is_some();
    let ds = setloc_model::simulate(&setloc_model::SimConfig {
        drones,
        duration_s: 0.2,
        ..Default::default()
    })
    .unwrap();
    let scn = Arc::new(ds.epochs[0].scenario.clone());
    let opts = CoopOptions {
        solve: SolveOptions {
            eps: 0.05,
            yaw_eps: 0.05,
            ..Default::default()
        },
        cooperate: false,
        ..Default::default()
    };
    let own = solve_epoch(&scn, &opts).unwrap().drones;
    let ids: Vec<u32> = own.iter().map(|e| e.id()).collect();
    let nbrs: Vec<Vec<u32>> = own
        .iter()
        .map(|e| e.neighbours().iter().map(|n| n.id).collect())
        .collect();
    let fleet_id = FleetId::new("diag").unwrap();
    let key = FleetKey::from_bytes(b"benchmark fleet key, 32 bytes!!").unwrap();
    let mut links: Vec<ZenohTransport> = loopback_mesh(ids.len())
        .expect("free ports on 127.0.0.1")
        .iter()
        .zip(&ids)
        .zip(&nbrs)
        .map(|((p, &id), n)| {
            ZenohTransport::open(p, fleet_id.clone(), id, key.clone(), Some(n)).unwrap()
        })
        .collect();
    for e in 1..=epochs {
        let time = e as f64;
        for l in links.iter_mut() {
            l.set_time(time);
        }
        let cfg = ProtocolConfig {
            max_rounds: opts.max_rounds,
            diameter: if diameter_arg == 0 {
                ProtocolConfig::hop_diameter(&ids, &nbrs)
            } else {
                diameter_arg
            },
            resend: Duration::from_millis(resend_ms),
            deadline: Duration::from_secs(30),
            ..Default::default()
        };
        // The same epoch in-process, for its CPU time.
        let (c0, t0) = (cpu(), Instant::now());
        let bus = ChannelBus::fleet(&ids, &nbrs, Faults::NONE);
        run_protocol(&mut own.clone(), bus, time, &cfg).unwrap();
        let (bus_wall, bus_cpu) = (t0.elapsed(), cpu() - c0);
        let log: Log = Arc::default();
        let c0 = cpu();
        let start = Instant::now();
        let ts: Vec<Logged> = links
            .iter_mut()
            .zip(&ids)
            .map(|(l, &id)| Logged {
                inner: l,
                id,
                start,
                log: log.clone(),
            })
            .collect();
        let mut fleet = own.clone();
        let reports = run_protocol(&mut fleet, ts, time, &cfg).unwrap();
        let wall = start.elapsed();
        let zcpu = cpu() - c0;
        println!(
            "   in-process: {:.1} ms wall, {:?} CPU; zenoh: {:?} CPU",
            bus_wall.as_secs_f64() * 1e3,
            bus_cpu,
            zcpu
        );
        let resent: usize = reports.iter().map(|r| r.resent).sum();
        println!(
            "== epoch {e}: {:.1} ms, rounds {}, resent {resent}",
            wall.as_secs_f64() * 1e3,
            reports[0].rounds
        );
        if quiet {
            continue;
        }
        for (id, r) in ids.iter().zip(&reports) {
            println!(
                "drone {id:2}: rounds {} pub {} resent {} recv {} dup {} conv {:.1} ms fin {:.1} ms silent {:?}",
                r.rounds,
                r.published,
                r.resent,
                r.received,
                r.duplicates,
                r.converged_at.as_secs_f64() * 1e3,
                r.finished_at.as_secs_f64() * 1e3,
                r.silent
            );
        }
        let log = log.lock().unwrap();
        // Per drone: time of each own fresh publication (round), and for each round the
        // neighbour whose box of that round arrived last.
        for &id in &ids {
            let mut line = format!("drone {id:2}:");
            let mut seen_round = std::collections::HashSet::new();
            for (t, d, k, m) in log.iter() {
                if *d == id && *k == 'P' && seen_round.insert((m.round, m.done)) {
                    line += &format!(
                        " r{}{}@{:.1}",
                        m.round,
                        if m.done { "F" } else { "" },
                        t.as_secs_f64() * 1e3
                    );
                }
            }
            println!("{line}");
        }
        // First arrival at each receiver of each (sender, round): the gaps.
        let mut first: std::collections::HashMap<(u32, u32, u32, bool), Duration> =
            Default::default();
        let mut sent: std::collections::HashMap<(u32, u32, bool), Duration> = Default::default();
        for (t, d, k, m) in log.iter() {
            match k {
                'P' => {
                    sent.entry((m.from, m.round, m.done)).or_insert(*t);
                }
                _ => {
                    first.entry((*d, m.from, m.round, m.done)).or_insert(*t);
                }
            }
        }
        let mut lat: Vec<(Duration, (u32, u32, u32, bool))> = first
            .iter()
            .map(|(k, t)| (t.saturating_sub(sent[&(k.1, k.2, k.3)]), *k))
            .collect();
        lat.sort();
        let n = lat.len();
        if n > 0 {
            println!(
                "first-delivery latency: median {:?} p90 {:?} max {:?} ({:?} recv, from, round, done)",
                lat[n / 2].0,
                lat[n * 9 / 10].0,
                lat[n - 1].0,
                lat[n - 1].1
            );
            for x in lat.iter().rev().take(8) {
                println!("  slow: {:?} {:?}", x.0, x.1);
            }
        }
        for l in &links {
            let tr = l.traffic();
            if tr.overflow > 0 || tr.publish_errors > 0 {
                println!("drone {}: {tr:?}", l.id());
            }
        }
    }
}
