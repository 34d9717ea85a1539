//! The evaluation's pictures, from the data of `setloc-eval`: the full fleet at every kept
//! epoch (the paper's Figure 7), the first drone for every fleet size at the epoch where its
//! own domain is worst (Figure 6), and widths and errors over time; drawn by [`figures`].
//!
//! A fleet larger than [`SNAPSHOT_DRONES`] is drawn by its first drones only (their panel
//! zoomed on them), so that the pictures, and the memory they need, stay the same size at
//! any fleet size.

use crate::figures;
use anyhow::Result;
use setloc_eval::{DatasetEval, DroneEpoch, SNAPSHOT_DRONES, Snapshot};
use setloc_model::{Dataset, DomainStatus};
use std::path::{Path, PathBuf};

fn blind_names(snap: &Snapshot, ds: &Dataset) -> String {
    let scn = &ds.epochs[snap.epoch].scenario;
    let blind: Vec<String> = scn
        .drones
        .iter()
        .take(snap.drones.len())
        .filter(|d| d.image.is_empty())
        .map(|d| format!("R{}", d.id))
        .collect();
    let with = |status: DomainStatus| -> Vec<String> {
        snap.drones
            .iter()
            .filter(|d| d.status == status)
            .map(|d| format!("R{}", d.id))
            .collect()
    };
    let mut s = String::new();
    for (label, names) in [
        ("blind", blind),
        ("base only", with(DomainStatus::BaseOnly)),
        ("empty", with(DomainStatus::Empty)),
    ] {
        if !names.is_empty() {
            s += &format!(", {label}: {}", names.join(" "));
        }
    }
    s
}

/// The part of `room` a panel shows: all of it, or, when the snapshot holds only the first
/// drones of a larger fleet, their boxes and truths with a 1 m margin (clipped to the room).
fn panel_extent(snap: &Snapshot, ds: &Dataset, room: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let scn = &ds.epochs[snap.epoch].scenario;
    if snap.fleet <= snap.drones.len() {
        return room;
    }
    let mut ext = [[f64::INFINITY, f64::NEG_INFINITY]; 2];
    let mut add = |d: usize, lo: f64, hi: f64| {
        ext[d][0] = ext[d][0].min(lo);
        ext[d][1] = ext[d][1].max(hi);
    };
    for (k, d) in snap.drones.iter().enumerate() {
        for b in d.after.iter().chain(&d.before) {
            add(0, b[0][0], b[0][1]);
            add(1, b[1][0], b[1][1]);
        }
        if let Some(p) = scn.drones[k].true_pose {
            add(0, p.x, p.x);
            add(1, p.y, p.y);
        }
    }
    let mut out = room;
    for d in 0..2 {
        let (lo, hi) = (ext[d][0] - 1.0, ext[d][1] + 1.0);
        if lo.is_finite() && hi.is_finite() {
            out[d] = [lo.max(room[d][0]), hi.min(room[d][1])];
        }
        if out[d][0] >= out[d][1] {
            out[d] = room[d];
        }
    }
    out
}

fn map_panel(
    snap: &Snapshot,
    ds: &Dataset,
    room: [[f64; 2]; 2],
    caption: String,
) -> figures::MapPanel {
    let scn = &ds.epochs[snap.epoch].scenario;
    let caption = if snap.fleet > snap.drones.len() {
        format!(
            "{caption} (R{}-R{} shown)",
            snap.drones.first().map_or(0, |d| d.id),
            snap.drones.last().map_or(0, |d| d.id)
        )
    } else {
        caption
    };
    figures::MapPanel {
        extent: Some(panel_extent(snap, ds, room)),
        caption,
        drones: snap
            .drones
            .iter()
            .enumerate()
            .map(|(k, d)| figures::MapDrone {
                index: k,
                id: d.id,
                before: d.before.clone(),
                after: d.after.clone(),
                truth: scn.drones[k].true_pose.map(|p| [p.x, p.y]),
            })
            .collect(),
    }
}

/// Draws the three figures of `ev` into `dir`; returns the files written.
pub fn draw(
    ds: &Dataset,
    ev: &DatasetEval,
    fleet_sizes: &[usize],
    dir: &Path,
) -> Result<Vec<PathBuf>> {
    let scn0 = &ds.epochs[0].scenario;
    let scene = figures::MapScene {
        room: [
            [scn0.room[0].inf(), scn0.room[0].sup()],
            [scn0.room[1].inf(), scn0.room[1].sup()],
        ],
        landmarks: scn0
            .landmarks
            .iter()
            .map(|l| [l.pos[0].mid(), l.pos[1].mid()])
            .collect(),
        bases: (scn0.base_stations.iter())
            .map(|b| [b.pos[0], b.pos[1]])
            .collect(),
    };
    let full = *fleet_sizes.last().expect("at least one fleet size");
    let mut files = Vec::new();

    // Figure 7: the full fleet at every snapshot epoch.
    let panels: Vec<_> = ev
        .snapshots
        .iter()
        .filter(|s| s.fleet == full)
        .map(|s| {
            map_panel(
                s,
                ds,
                scene.room,
                format!("t = {:.1} s{}", s.t, blind_names(s, ds)),
            )
        })
        .collect();
    if !panels.is_empty() {
        files.extend(figures::subpavings(
            &dir.join("subpavings"),
            &format!("Position domains, n = {full}: outlines before cooperation, filled after"),
            &scene,
            &panels,
        )?);
    }

    // Figure 6: R1 for every fleet size, at the snapshot where R1's own domain is worst.
    let epoch = ev
        .snapshots
        .iter()
        .filter(|s| s.fleet == full)
        .max_by(|a, b| {
            let w = |s: &Snapshot| s.drones[0].before.len();
            let bad = |s: &Snapshot| s.drones[0].status != DomainStatus::Ok;
            (bad(a), w(a))
                .cmp(&(bad(b), w(b)))
                .then(b.epoch.cmp(&a.epoch))
        })
        .map(|s| s.epoch);
    if let Some(e) = epoch {
        let panels: Vec<_> = ev
            .snapshots
            .iter()
            .filter(|s| s.epoch == e)
            .map(|s| {
                let name = if s.fleet == 1 { "UAV" } else { "UAVs" };
                map_panel(
                    s,
                    ds,
                    scene.room,
                    format!("n = {} {name}{}", s.fleet, blind_names(s, ds)),
                )
            })
            .collect();
        files.extend(figures::subpavings(
            &dir.join("fleet_sizes"),
            &format!(
                "Position domains for growing fleets at t = {:.1} s",
                ds.epochs[e].t
            ),
            &scene,
            &panels,
        )?);
    }

    // Widths and errors over time, full fleet, with and without cooperation.
    let recs: Vec<&DroneEpoch> = ev.records.iter().filter(|r| r.fleet == full).collect();
    let series = |f: &dyn Fn(&DroneEpoch, bool) -> Option<f64>| -> Vec<figures::Series> {
        // the first drones only, as in the maps: a line per drone of a large fleet is unreadable
        (0..full.min(SNAPSHOT_DRONES))
            .map(|k| {
                let mine: Vec<&&DroneEpoch> = recs.iter().filter(|r| r.index == k).collect();
                figures::Series {
                    index: k,
                    id: mine.first().map_or(k as u32 + 1, |r| r.id),
                    coop: mine.iter().map(|r| (r.t, f(r, true))).collect(),
                    alone: mine.iter().map(|r| (r.t, f(r, false))).collect(),
                }
            })
            .collect()
    };
    let pick = |r: &DroneEpoch, coop: bool| if coop { r.coop } else { r.own };
    let widths = series(&|r, c| pick(r, c).width());
    let errors = series(&|r, c| pick(r, c).err);
    files.extend(figures::time_series(
        &dir.join("timeseries"),
        &format!("Horizontal domain over time, n = {full}: solid with cooperation, dashed alone"),
        &widths,
        &errors,
    )?);
    Ok(files)
}
