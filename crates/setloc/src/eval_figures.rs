//! The evaluation's pictures, from the data of `setloc-eval`: the full fleet at every kept
//! epoch (the paper's Figure 7), the first drone for every fleet size at the epoch where its
//! own domain is worst (Figure 6), and widths and errors over time; drawn by [`figures`].

use crate::figures;
use anyhow::Result;
use setloc_eval::{DatasetEval, DroneEpoch, Snapshot};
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

fn map_panel(snap: &Snapshot, ds: &Dataset, caption: String) -> figures::MapPanel {
    let scn = &ds.epochs[snap.epoch].scenario;
    figures::MapPanel {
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
        .map(|s| map_panel(s, ds, format!("t = {:.1} s{}", s.t, blind_names(s, ds))))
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
        (0..full)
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
