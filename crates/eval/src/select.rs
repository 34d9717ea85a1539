//! What an evaluation runs on: the fleet sizes ([`largest_fleet`], [`fleet_sizes`]), their
//! sub-scenarios ([`sub_fleet`]) and the epochs whose subpavings are kept for pictures
//! ([`pick_snapshots`], [`nearest_epoch`]).

use setloc_model::{Dataset, Scenario};

use crate::EvalError;

/// The scenario of the first `k` drones: `drones[..k]` and the inter-distances among them.
pub fn sub_fleet(scn: &Scenario, k: usize) -> Scenario {
    let drones = scn.drones[..k.min(scn.drones.len())].to_vec();
    let inter_dist = scn
        .inter_dist
        .iter()
        .filter(|m| drones.iter().any(|d| d.id == m.i) && drones.iter().any(|d| d.id == m.j))
        .copied()
        .collect();
    Scenario {
        drones,
        inter_dist,
        ..scn.clone()
    }
}

/// Up to `n` epoch indices worth a picture, in time order: the first epoch where every drone
/// sees landmarks and tracks them correctly, the worst epoch (most drones blind or with a
/// tracking failure) among those where the first drone is blind (the paper's Figure 6), then the
/// other worst epochs, spread in time (at least a tenth of the flight apart when possible).
pub fn pick_snapshots(ds: &Dataset, n: usize) -> Vec<usize> {
    let len = ds.epochs.len();
    if len == 0 || n == 0 {
        return Vec::new();
    }
    let n = n.min(len);
    let troubled = |k: usize| {
        let e = &ds.epochs[k];
        e.scenario
            .drones
            .iter()
            .enumerate()
            .filter(|(i, d)| d.image.is_empty() || e.tracking_failure.get(*i) == Some(&true))
            .count()
    };
    let first_blind = |k: usize| {
        ds.epochs[k]
            .scenario
            .drones
            .first()
            .is_some_and(|d| d.image.is_empty())
    };
    let mut picked = vec![(0..len).find(|&k| troubled(k) == 0).unwrap_or(0)];
    let mut worst: Vec<usize> = (0..len).collect();
    worst.sort_by_key(|&k| (std::cmp::Reverse(troubled(k)), k));
    if n > 1
        && let Some(&k) = worst
            .iter()
            .find(|&&k| first_blind(k) && !picked.contains(&k))
    {
        picked.push(k);
    }
    let gap = (len / 10).max(1);
    for (min_gap, any) in [(gap, false), (1, false), (1, true)] {
        for &k in &worst {
            if picked.len() >= n {
                break;
            }
            if (any || troubled(k) > 0) && picked.iter().all(|&p| p.abs_diff(k) >= min_gap) {
                picked.push(k);
            }
        }
    }
    picked.sort_unstable();
    picked
}

/// The largest fleet every epoch of `ds` has (its smallest drone count).
pub fn largest_fleet(ds: &Dataset) -> Result<usize, EvalError> {
    match ds.epochs.iter().map(|e| e.scenario.drones.len()).min() {
        Some(n) if n > 0 => Ok(n),
        _ => Err(EvalError::NoEpoch),
    }
}

/// The requested fleet sizes, checked against the largest fleet `n`, sorted and deduplicated.
pub fn fleet_sizes(requested: &[usize], n: usize) -> Result<Vec<usize>, EvalError> {
    if let Some(&k) = requested.iter().find(|&&k| k == 0 || k > n) {
        return Err(EvalError::FleetSize { k, n });
    }
    let mut v = requested.to_vec();
    v.sort_unstable();
    v.dedup();
    Ok(v)
}

/// The index of the epoch nearest to time `t` (s); `t` may lie at most one epoch step outside
/// the flight.
pub fn nearest_epoch(ds: &Dataset, t: f64) -> Result<usize, EvalError> {
    let (first, last) = match (ds.epochs.first(), ds.epochs.last()) {
        (Some(a), Some(b)) => (a.t, b.t),
        _ => return Err(EvalError::NoEpoch),
    };
    let step = if ds.epochs.len() > 1 {
        (last - first) / (ds.epochs.len() - 1) as f64
    } else {
        0.0
    };
    if !t.is_finite() || t < first - step || t > last + step {
        return Err(EvalError::OutsideFlight { t, first, last });
    }
    Ok((0..ds.epochs.len())
        .min_by(|&a, &b| {
            (ds.epochs[a].t - t)
                .abs()
                .total_cmp(&(ds.epochs[b].t - t).abs())
        })
        .expect("non-empty"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snapshots_include_a_blind_first_drone() {
        let ds = setloc_model::simulate(&setloc_model::SimConfig {
            duration_s: 8.0,
            ..Default::default()
        })
        .unwrap();
        let p = pick_snapshots(&ds, 4);
        assert_eq!(p.len(), 4);
        assert!(p.windows(2).all(|w| w[0] < w[1]));
        assert!(
            p.iter()
                .any(|&k| ds.epochs[k].scenario.drones[0].image.is_empty())
        );
        assert!(
            ds.epochs[p[0]]
                .scenario
                .drones
                .iter()
                .all(|d| !d.image.is_empty())
        );
    }

    #[test]
    fn fleet_sizes_and_epochs_are_checked() {
        let ds = setloc_model::simulate(&setloc_model::SimConfig {
            drones: 3,
            duration_s: 1.0,
            ..Default::default()
        })
        .unwrap();
        assert_eq!(largest_fleet(&ds).unwrap(), 3);
        assert_eq!(fleet_sizes(&[3, 1, 3], 3).unwrap(), vec![1, 3]);
        assert!(matches!(
            fleet_sizes(&[1, 4], 3),
            Err(EvalError::FleetSize { k: 4, n: 3 })
        ));
        assert!(matches!(
            fleet_sizes(&[0], 3),
            Err(EvalError::FleetSize { k: 0, .. })
        ));
        let step = ds.epochs[1].t - ds.epochs[0].t;
        assert_eq!(nearest_epoch(&ds, ds.epochs[2].t + 0.4 * step).unwrap(), 2);
        assert_eq!(nearest_epoch(&ds, -0.5 * step).unwrap(), 0);
        let last = ds.epochs.last().unwrap().t;
        assert!(matches!(
            nearest_epoch(&ds, last + 2.0 * step),
            Err(EvalError::OutsideFlight { .. })
        ));
        assert!(nearest_epoch(&ds, f64::NAN).is_err());
        let empty = Dataset {
            epochs: vec![],
            ..ds
        };
        assert!(matches!(largest_fleet(&empty), Err(EvalError::NoEpoch)));
    }
}
