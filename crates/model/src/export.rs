//! Native [`Scenario`] → raw interchange types (the inverse of the validation behind [`Scenario::from_raw`]).
//!
//! Rules: interval bounds are written as they are (`lo = inf`, `hi = sup`), with
//! `value = mid` for measurements; a degenerate landmark coordinate is written as a number, a
//! wider one as `[lo, hi]`. JSON has no infinities, NaN or empty sets, so an empty or unbounded
//! interval is an error ([`DataError::Invalid`] naming the field), as is a camera that is not a
//! [`Camera::tilted_down`](crate::Camera::tilted_down) mounting (schema v1 only has the tilt).
//! Base stations are written in revision 1.0's form (`base_station`, `meas.base_dist`) when
//! that form can hold them — one station, of id 0, at most one range per drone — so that
//! single-station files read and write as before; otherwise in revision 1.1's
//! (`base_stations`, `meas.base_ranges`).

use setloc_interval::Interval;

use crate::error::{Ctx, DataError};
use crate::interchange::{
    Coord, RawBaseRange, RawBaseStation, RawCamera, RawDrone, RawImageObs, RawInterDist,
    RawLandmark, RawMeas, RawPrior, RawRoom, RawScenario, RawValue,
};
use crate::scenario::{DroneMeas, Scenario};

/// The `conventions` reminder written into every scenario.
pub const CONVENTIONS: &str = "W: z up; B: x fwd, y left, z up; R_WB=Rz(yaw)Ry(pitch)Rx(roll); \
cam tilted down by alpha about body y; Xc=-b2, Yc=-sin(a)b1-cos(a)b3, Zc=cos(a)b1-sin(a)b3; \
u=px*Xc/Zc+u0, v=py*Yc/Zc+v0; see sivia_drone.py header";

type R<T> = Result<T, DataError>;

fn bounds(ctx: &Ctx, path: &str, i: Interval) -> R<[f64; 2]> {
    if i.is_empty() || !i.inf().is_finite() || !i.sup().is_finite() {
        return Err(ctx.invalid(
            path,
            format!("{i:?}"),
            "JSON can only hold bounded, non-empty intervals",
        ));
    }
    Ok([i.inf(), i.sup()])
}

fn meas(ctx: &Ctx, path: &str, i: Interval, truth: Option<f64>) -> R<RawValue> {
    let [lo, hi] = bounds(ctx, path, i)?;
    Ok(RawValue {
        truth,
        value: Some(i.mid()),
        lo,
        hi,
    })
}

/// Converts `s` to raw interchange data; `file` names the destination in errors.
pub(crate) fn to_raw(s: &Scenario, file: &str) -> R<RawScenario> {
    let ctx = Ctx::new(file);
    let c = &s.camera;
    let Some(tilt_down_rad) = c.tilt_down_rad() else {
        return Err(ctx.invalid(
            "camera",
            format!("{:?}", c.body_to_camera),
            "not a tilted-down mounting",
        ));
    };
    let [x, y, z] = s.room;
    let room = RawRoom {
        x: bounds(&ctx, "room.x", x)?,
        y: bounds(&ctx, "room.y", y)?,
        z: bounds(&ctx, "room.z", z)?,
    };
    let mut landmarks = Vec::with_capacity(s.landmarks.len());
    for (k, l) in s.landmarks.iter().enumerate() {
        let mut pos = [Coord::Point(0.0); 3];
        for (a, iv) in l.pos.iter().enumerate() {
            let [lo, hi] = bounds(&ctx, &format!("landmarks[{k}].pos[{a}]"), *iv)?;
            pos[a] = if lo == hi {
                Coord::Point(lo)
            } else {
                Coord::Range([lo, hi])
            };
        }
        landmarks.push(RawLandmark { id: l.id, pos });
    }
    let old_form = matches!(s.base_stations.as_slice(), [b] if b.id == 0)
        && s.drones.iter().all(|d| d.base_ranges.len() <= 1);
    let (base_station, base_stations) = if old_form {
        (Some(s.base_stations[0].pos), None)
    } else {
        let list = (s.base_stations.iter())
            .map(|b| RawBaseStation {
                id: b.id,
                pos: b.pos,
            })
            .collect();
        (None, Some(list))
    };
    let drones = s
        .drones
        .iter()
        .enumerate()
        .map(|(k, d)| drone(&ctx, k, d, old_form))
        .collect::<R<Vec<_>>>()?;
    let mut inter_dist = Vec::with_capacity(s.inter_dist.len());
    for (k, m) in s.inter_dist.iter().enumerate() {
        let v = meas(&ctx, &format!("inter_dist[{k}]"), m.d, m.truth)?;
        inter_dist.push(RawInterDist {
            i: m.i,
            j: m.j,
            truth: m.truth,
            value: v.value,
            lo: v.lo,
            hi: v.hi,
        });
    }
    Ok(RawScenario {
        schema_version: 1,
        generator: s.generator.clone(),
        seed: s.seed,
        conventions: Some(CONVENTIONS.to_string()),
        camera: RawCamera {
            px: c.px,
            py: c.py,
            u0: c.u0,
            v0: c.v0,
            width: c.width,
            height: c.height,
            tilt_down_rad,
        },
        room,
        bounds: s.bounds,
        base_station,
        base_stations,
        landmarks,
        drones,
        inter_dist,
    })
}

/// Drone `k`; its base ranges as `base_dist` if `old_form` (revision 1.0), else as
/// `base_ranges`.
fn drone(ctx: &Ctx, k: usize, d: &DroneMeas, old_form: bool) -> R<RawDrone> {
    let p = format!("drones[{k}]");
    let (mut base_dist, mut base_ranges) = (None, Vec::new());
    if old_form {
        if let Some(r) = d.base_ranges.first() {
            base_dist = Some(meas(ctx, &format!("{p}.meas.base_dist"), r.d, None)?);
        }
    } else {
        for (n, r) in d.base_ranges.iter().enumerate() {
            let v = meas(ctx, &format!("{p}.meas.base_ranges[{n}]"), r.d, None)?;
            base_ranges.push(RawBaseRange {
                station: r.station_id,
                truth: None,
                value: v.value,
                lo: v.lo,
                hi: v.hi,
            });
        }
    }
    let mut image = Vec::with_capacity(d.image.len());
    for (n, o) in d.image.iter().enumerate() {
        let q = format!("{p}.meas.image[{n}]");
        let (tu, tv) = (o.true_uv.map(|t| t.0), o.true_uv.map(|t| t.1));
        image.push(RawImageObs {
            landmark: o.landmark_id,
            u: meas(ctx, &format!("{q}.u"), o.u, tu)?,
            v: meas(ctx, &format!("{q}.v"), o.v, tv)?,
        });
    }
    Ok(RawDrone {
        id: d.id,
        true_pose: d.true_pose,
        meas: RawMeas {
            z: meas(ctx, &format!("{p}.meas.z"), d.z, None)?,
            roll: meas(ctx, &format!("{p}.meas.roll"), d.roll, None)?,
            pitch: meas(ctx, &format!("{p}.meas.pitch"), d.pitch, None)?,
            base_dist,
            base_ranges,
            image,
        },
        prior: RawPrior {
            x: bounds(ctx, &format!("{p}.prior.x"), d.prior.x)?,
            y: bounds(ctx, &format!("{p}.prior.y"), d.prior.y)?,
            yaw: bounds(ctx, &format!("{p}.prior.yaw"), d.prior.yaw)?,
        },
        tracking_failure: None,
    })
}
