#![allow(missing_docs)] // criterion_group! generates undocumented items
//! One cooperative epoch (own solves done beforehand) with every drone an actor, over the
//! in-process `ChannelBus` and over Zenoh peers on 127.0.0.1 (full mesh, TCP): Codac's four
//! drones and a simulated 16-drone epoch, eps 0.05, in round and in eager mode, and with one
//! drone slow (each of its refinements takes 20 ms more). Prints messages and bytes per epoch;
//! criterion gives the latency. Run: `cargo bench -p setloc-zenoh --bench epoch`.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use setloc_coop::*;
use setloc_model::Scenario;
use setloc_model::csp::SolveOptions;
use setloc_wire::{FleetId, FleetKey};
use setloc_zenoh::{ZenohTransport, loopback_mesh};
use std::sync::Arc;
use std::time::Duration;

const TIMEOUT: Duration = Duration::from_secs(30);

/// What the slow drone's refinements cost on top of their own time.
const SLOW: Duration = Duration::from_millis(20);

/// A protocol whose drone is slow: each poll that refined takes `extra` more before its
/// messages go out (as a refinement that long would).
struct SlowRefine {
    inner: AnyProtocol,
    extra: Duration,
}

impl EpochProtocol for SlowRefine {
    fn receive(&mut self, m: &PositionMsg, now: Duration) {
        self.inner.receive(m, now)
    }

    fn poll(
        &mut self,
        est: &mut Estimator,
        now: Duration,
        out: &mut Vec<PositionMsg>,
    ) -> Result<Phase, setloc_ctc::PaverError> {
        let before = self.inner.report().refinements;
        let phase = self.inner.poll(est, now, out)?;
        if self.inner.report().refinements > before {
            std::thread::sleep(self.extra);
        }
        Ok(phase)
    }

    fn report(&self) -> &ProtocolReport {
        self.inner.report()
    }
}

/// One epoch of `fleet` over `links` in `mode`, the first drone slow if `slow`.
fn epoch<T: Transport>(
    fleet: &mut [Estimator],
    links: Vec<T>,
    time: f64,
    cfg: &ProtocolConfig,
    slow: bool,
) -> Vec<ProtocolReport> {
    let first = fleet[0].id();
    run_fleet(fleet, links, |e: &Estimator, nbrs: &[u32]| SlowRefine {
        inner: AnyProtocol::new(e.id(), nbrs, time, *cfg),
        extra: if slow && e.id() == first {
            SLOW
        } else {
            Duration::ZERO
        },
    })
    .unwrap()
}

fn outcome(reports: &[ProtocolReport]) -> FleetOutcome {
    FleetOutcome {
        rounds: reports.iter().map(|r| r.rounds).max().unwrap_or(0),
        messages: reports.iter().map(|r| r.published).sum(),
        truncated: reports.iter().any(|r| r.truncated),
    }
}

fn opts() -> CoopOptions {
    CoopOptions {
        solve: SolveOptions {
            eps: 0.05,
            yaw_eps: 0.05,
            ..Default::default()
        },
        cooperate: false,
        ..Default::default()
    }
}

fn codac() -> Arc<Scenario> {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/codac/coop_scenario.json");
    Arc::new(Scenario::from_path(&p).unwrap_or_else(|e| panic!("{e}")))
}

fn simulated(drones: usize) -> Arc<Scenario> {
    let ds = setloc_model::simulate(&setloc_model::SimConfig {
        drones,
        duration_s: 0.2,
        ..Default::default()
    })
    .unwrap();
    Arc::new(ds.epochs[0].scenario.clone())
}

fn bench_fleet(c: &mut Criterion, name: &str, scn: &Arc<Scenario>) {
    let own = solve_epoch(scn, &opts()).unwrap().drones;
    let ids: Vec<u32> = own.iter().map(|e| e.id()).collect();
    let nbrs: Vec<Vec<u32>> = own
        .iter()
        .map(|e| e.neighbours().iter().map(|n| n.id).collect())
        .collect();
    // The graph's own diameter: quiescence is declared that many rounds after the last change.
    let (max_rounds, diameter) = (opts().max_rounds, ProtocolConfig::hop_diameter(&ids, &nbrs));
    let mut g = c.benchmark_group(name);
    g.sample_size(if ids.len() > 4 { 10 } else { 20 });
    let fleet_id = FleetId::new("bench").unwrap();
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
    // Each epoch has its own time: frames still in flight from the previous one are dropped.
    let mut time = 0.0;
    for (mode, slow) in [
        (ProtocolMode::Rounds, false),
        (ProtocolMode::Eager, false),
        (ProtocolMode::Rounds, true),
        (ProtocolMode::Eager, true),
    ] {
        let cfg = ProtocolConfig {
            max_rounds,
            diameter,
            deadline: TIMEOUT,
            silence: TIMEOUT,
            join: TIMEOUT,
            mode,
            ..Default::default()
        };
        let case = format!(
            "{}{}",
            mode.name(),
            if slow { ", one drone slow" } else { "" }
        );
        let run_bus = |fleet: &mut Vec<Estimator>| {
            let bus = ChannelBus::fleet(&ids, &nbrs, Faults::NONE);
            outcome(&epoch(fleet, bus, 1.0, &cfg, slow))
        };
        let out = run_bus(&mut own.clone());
        eprintln!(
            "{name}, {case}, ChannelBus: {} rounds, {} protocol messages per epoch",
            out.rounds, out.messages
        );
        g.bench_function(format!("{case}: epoch over ChannelBus"), |b| {
            b.iter_batched(
                || own.clone(),
                |mut f| run_bus(&mut f),
                BatchSize::SmallInput,
            )
        });
        // Returns the outcome and the frames and bytes the links sent during the epoch.
        let mut run_zenoh = |fleet: &mut Vec<Estimator>| {
            time += 1.0;
            let sent = |links: &[ZenohTransport]| {
                links.iter().fold((0, 0), |(f, b), l| {
                    (f + l.traffic().sent, b + l.traffic().sent_bytes)
                })
            };
            let (f0, b0) = sent(&links);
            for l in links.iter_mut() {
                l.set_time(time);
            }
            let reports = epoch(fleet, links.iter_mut().collect(), time, &cfg, slow);
            if reports
                .iter()
                .any(|r| !r.silent.is_empty() || r.deadline_hit)
            {
                for (l, r) in links.iter().zip(&reports) {
                    eprintln!(
                        "drone {}: {r:?}\n  {:?} {:?}",
                        l.id(),
                        l.traffic(),
                        l.rejections()
                    );
                    for (ch, why) in l.recent_rejections() {
                        eprintln!("  rejected on {ch}: {why}");
                    }
                }
                panic!("epoch at t = {time}: a neighbour went silent");
            }
            let (f1, b1) = sent(&links);
            (outcome(&reports), f1 - f0, b1 - b0)
        };
        // Warm-up epoch (connections, subscriptions), then one for the traffic figures.
        run_zenoh(&mut own.clone());
        let (out, frames, bytes) = run_zenoh(&mut own.clone());
        eprintln!(
            "{name}, {case}, Zenoh: {} rounds, {} protocol messages; {frames} frames, {bytes} bytes per epoch",
            out.rounds, out.messages
        );
        g.bench_function(format!("{case}: epoch over Zenoh (loopback)"), |b| {
            b.iter_batched(
                || own.clone(),
                |mut f| run_zenoh(&mut f),
                BatchSize::SmallInput,
            )
        });
    }
    g.finish();
    let rejected: u64 = links.iter().map(|l| l.rejections().rejected()).sum();
    assert_eq!(rejected, 0, "{name}: honest frames rejected");
}

fn bench(c: &mut Criterion) {
    bench_fleet(c, "4 drones (Codac)", &codac());
    bench_fleet(c, "16 drones (simulated)", &simulated(16));
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(Duration::from_secs(5));
    targets = bench
}
criterion_main!(benches);
