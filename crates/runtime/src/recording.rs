//! A node and a fleet on a recording (MILUV or MR.CLAM): each robot tracks itself over time on
//! its own measurements, and takes the others' boxes from the network as they come, each
//! tagged with the step it holds after (`setloc_replay::miluv::drone::DroneRun`,
//! `setloc_replay::mrclam::tracker::RobotRun`), so that the fleet's boxes are the replay's,
//! bit for bit.
//!
//! Nodes are numbered from 1 in the recording's robot order (`ifo001`, `robot1` are node 1).
//! A neighbour silent for the node's `silence` while its box is needed is given up: its box
//! is then taken as the volume every robot stays in (MILUV's flight volume, MR.CLAM's arena),
//! which always holds, so the node goes on, sound but wider, and says so.

use crate::node::NodeOptions;
use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};
use setloc_coop::{PositionMsg, Republisher, Transport};
use setloc_interval::Interval;
use setloc_model::csp::MaxOutliers;
use setloc_replay::miluv::bounds::Bounds;
use setloc_replay::miluv::drone::DroneRun;
use setloc_replay::miluv::load::Run;
use setloc_replay::miluv::schedule::Schedule;
use setloc_replay::mrclam::{
    self,
    tracker::{RobotRun, TrackerConfig, arena_sectors},
};
use setloc_replay::{Layout, ReplayOptions};
use setloc_track::{CorrectionStats, Inbox, Mailbox, StateMsg, Wait};
use std::collections::{HashMap, HashSet};
use std::path::Path;
use std::time::{Duration, Instant};

/// The `schema` of a tracking node's part file.
pub const TRACK_PART_SCHEMA: &str = "setloc-track-part/1";

/// A tracking node's part: its box at every evaluation instant.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TrackPart {
    /// Always [`TRACK_PART_SCHEMA`].
    pub schema: String,
    /// Node id (the drone's index in the run plus one).
    pub id: u32,
    /// The drone's name in the recording.
    pub robot: String,
    /// `(t, [x_lo, x_hi], [y_lo, y_hi])` at every evaluation instant.
    pub points: Vec<(f64, [f64; 2], [f64; 2])>,
    /// Corrections made, and how often their assumption failed.
    pub corrections: usize,
    /// See `corrections`.
    pub failed: usize,
    /// Neighbours given up as silent (their box then taken as the flight volume).
    pub silent: Vec<u32>,
    /// Box messages published and re-published.
    pub published: u64,
    /// See `published`.
    pub resent: u64,
    /// Wall time of the node's tracking (s).
    pub seconds: f64,
}

/// A loaded recording, as every node and the launcher build it.
pub enum Recording {
    /// A MILUV run, its bounds and its schedule of steps.
    Miluv {
        /// The run.
        run: Box<Run>,
        /// Its bounds (calibration segment).
        bounds: Bounds,
        /// Its steps.
        schedule: Box<Schedule>,
    },
    /// An MR.CLAM dataset, its bounds and evaluation instants, and the tracker's settings.
    MrClam {
        /// The recording, bounds and instants.
        prepared: Box<mrclam::Prepared>,
        /// The tracker's settings.
        cfg: TrackerConfig,
    },
}

/// One robot's run, either layout.
enum Local<'a> {
    Miluv(Box<DroneRun<'a>>),
    MrClam(Box<RobotRun<'a>>),
}

impl Local<'_> {
    fn poll(&mut self, inbox: &dyn Inbox, out: &mut Vec<StateMsg>) -> Wait {
        match self {
            Local::Miluv(d) => d.poll(inbox, out),
            Local::MrClam(r) => r.poll(inbox, out),
        }
    }

    fn latest(&self) -> StateMsg {
        match self {
            Local::Miluv(d) => d.latest(),
            Local::MrClam(r) => r.latest(),
        }
    }

    fn neighbours(&self) -> Vec<usize> {
        match self {
            Local::Miluv(d) => d.neighbours(),
            Local::MrClam(r) => r.neighbours(),
        }
    }

    fn stats(&self) -> CorrectionStats {
        match self {
            Local::Miluv(d) => d.stats(),
            Local::MrClam(r) => r.stats(),
        }
    }

    fn points(&self) -> Vec<(f64, [f64; 2], [f64; 2])> {
        let row = |t: f64, x: Interval, y: Interval| (t, [x.inf(), x.sup()], [y.inf(), y.sup()]);
        match self {
            Local::Miluv(d) => d
                .points()
                .iter()
                .map(|(t, b)| row(*t, b[0], b[1]))
                .collect(),
            Local::MrClam(r) => r
                .snapshots()
                .iter()
                .map(|s| row(s.t, s.pose[0], s.pose[1]))
                .collect(),
        }
    }
}

impl Recording {
    /// Loads the recording in `dir` (either layout); the robot-to-robot measurements only with
    /// `cooperation`; `q` outliers per correction.
    pub fn load(dir: &Path, cooperation: bool, q: MaxOutliers) -> Result<Recording> {
        match setloc_replay::detect(dir) {
            Some(Layout::Miluv) => {
                let run = Run::read(dir)?;
                let bounds = Bounds::from_calibration(&run)
                    .map_err(|m| anyhow::anyhow!("{}: {m}", dir.display()))?;
                let schedule = Schedule::of(&run, &bounds, cooperation);
                Ok(Recording::Miluv {
                    run: Box::new(run),
                    bounds,
                    schedule: Box::new(schedule),
                })
            }
            Some(Layout::MrClam) => Ok(Recording::MrClam {
                prepared: Box::new(mrclam::prepare(dir)?),
                cfg: mrclam::config(&ReplayOptions {
                    cooperation,
                    max_outliers: q,
                    lag: None,
                }),
            }),
            None => bail!(
                "{}: not a recording setloc knows (a MILUV run directory with ifo00N/, or an \
                 MR.CLAM directory with Robot<N>_Odometry.dat)",
                dir.display()
            ),
        }
    }

    /// The robots' names, in node order.
    pub fn names(&self) -> Vec<String> {
        match self {
            Recording::Miluv { run, .. } => run.drones.iter().map(|d| d.name.clone()).collect(),
            Recording::MrClam { prepared, .. } => (1..=prepared.rec.sensors.robots.len())
                .map(|r| format!("robot{r}"))
                .collect(),
        }
    }

    /// The node ids, one per robot.
    pub fn ids(&self) -> Vec<u32> {
        (1..=self.names().len() as u32).collect()
    }

    /// What the recording's loader left out, stated.
    pub fn notes(&self) -> Vec<String> {
        match self {
            Recording::Miluv { run, .. } => setloc_replay::miluv::skip_notes(run),
            Recording::MrClam { .. } => Vec::new(),
        }
    }

    /// The layout.
    pub fn layout(&self) -> Layout {
        match self {
            Recording::Miluv { .. } => Layout::Miluv,
            Recording::MrClam { .. } => Layout::MrClam,
        }
    }

    /// Length of the replayed part (s).
    pub fn seconds(&self) -> f64 {
        match self {
            Recording::Miluv { schedule, .. } => schedule.t_end - schedule.t0,
            Recording::MrClam { prepared, .. } => prepared.end,
        }
    }

    /// A box every robot is in at all times, and its time: what a silent neighbour's box is
    /// taken as.
    fn always(&self) -> (f64, [Interval; 3]) {
        match self {
            Recording::Miluv { schedule, .. } => (schedule.t0, schedule.params.prior),
            Recording::MrClam { prepared, cfg } => {
                let s = arena_sectors(&prepared.rec.sensors, cfg.arena_margin, 1)[0];
                (0.0, [s[0], s[1], Interval::ZERO])
            }
        }
    }

    fn local(&self, me: usize, q: MaxOutliers) -> Local<'_> {
        match self {
            Recording::Miluv { schedule, .. } => {
                Local::Miluv(Box::new(DroneRun::new(schedule, me, q)))
            }
            Recording::MrClam { prepared, cfg } => Local::MrClam(Box::new(RobotRun::new(
                &prepared.rec.sensors,
                &prepared.bounds,
                cfg,
                &prepared.eval,
                me,
            ))),
        }
    }
}

/// What the node has heard: the boxes, who has finished, who was given up as silent (its
/// box then the volume every robot stays in).
struct Heard {
    boxes: Mailbox,
    done: HashSet<usize>,
    silent: HashSet<usize>,
    prior: (f64, [Interval; 3]),
}

impl Inbox for Heard {
    fn state(&self, drone: usize, round: u32) -> Option<(f64, [Interval; 3])> {
        if self.silent.contains(&drone) {
            return Some(self.prior);
        }
        self.boxes.state(drone, round)
    }

    fn passed(&self, drone: usize, round: u32) -> bool {
        self.silent.contains(&drone) || self.boxes.passed(drone, round)
    }
}

fn msg(id: u32, m: &StateMsg, done: bool) -> PositionMsg {
    PositionMsg {
        from: id,
        time: m.t,
        round: m.round,
        pos: m.state,
        changed: false,
        last_change: 0,
        latest_change: 0,
        done,
    }
}

/// Runs node `o.id` on the recording `dir` and writes its part file.
pub fn run_recording_node(o: &NodeOptions, dir: &Path) -> Result<TrackPart> {
    let q = o.coop.solve.max_outliers;
    let rec = Recording::load(dir, o.coop.cooperate, q)?;
    let names = rec.names();
    let n = names.len();
    if o.id == 0 || o.id as usize > n {
        bail!(
            "--id {}: {} has robots 1 to {n} ({})",
            o.id,
            dir.display(),
            names.join(", ")
        );
    }
    let me = o.id as usize - 1;
    let mut drone = rec.local(me, q);
    let nbrs = drone.neighbours();
    let hear: Vec<u32> = nbrs.iter().map(|&d| d as u32 + 1).collect();
    let mut link = crate::node::open_link(o, &hear)?;
    let mut republisher = Republisher::new(&o.net.protocol(n, &o.coop)?, 1);
    let mut send = Vec::new();
    let mut mail = Heard {
        boxes: Mailbox::default(),
        done: HashSet::new(),
        silent: HashSet::new(),
        prior: rec.always(),
    };
    let start = Instant::now();
    let (mut published, mut resent) = (0u64, 0u64);
    let mut out = Vec::new();
    let mut inbox = Vec::new();
    let mut heard_at: HashMap<usize, Instant> = nbrs.iter().map(|&d| (d, start)).collect();
    let mut finished_at: Option<Instant> = None;
    loop {
        inbox.clear();
        link.drain(&mut inbox);
        let now = Instant::now();
        for m in &inbox {
            let Some(d) = (m.from as usize)
                .checked_sub(1)
                .filter(|d| nbrs.contains(d))
            else {
                continue;
            };
            heard_at.insert(d, now);
            mail.boxes.insert(&StateMsg {
                drone: d,
                round: m.round,
                t: m.time,
                state: m.pos,
            });
            if m.done {
                mail.done.insert(d);
            }
        }
        out.clear();
        let w = drone.poll(&mail, &mut out);
        let finished = w == Wait::Finished;
        let since = now - start;
        for m in &out {
            republisher.publish(msg(o.id, m, false), since, &mut send);
            published += 1;
        }
        if finished && finished_at.is_none() {
            finished_at = Some(now);
            republisher.publish(msg(o.id, &drone.latest(), true), since, &mut send);
            published += 1;
        }
        // A neighbour needed and silent too long is given up (its box: the flight volume).
        if let Wait::State { drone: d, .. } | Wait::Passed { drone: d, .. } = w
            && heard_at.get(&d).is_some_and(|h| now - *h > o.net.silence)
            && mail.silent.insert(d)
        {
            eprintln!(
                "node {}: neighbour {} silent for {:?}: its box is the flight volume from now on",
                o.id,
                d + 1,
                o.net.silence
            );
            continue;
        }
        if let Some(f) = finished_at {
            let all_done = nbrs
                .iter()
                .all(|d| mail.done.contains(d) || mail.silent.contains(d));
            let linger = Duration::from_millis(50);
            if (all_done && now - f > linger) || now - f > o.net.silence {
                break;
            }
        }
        if out.is_empty() {
            resent += republisher.resend_if_due(since, &mut send) as u64;
        }
        for m in send.drain(..) {
            link.publish(&m);
        }
        if out.is_empty() {
            std::thread::sleep(Duration::from_micros(200));
        }
    }
    let stats: CorrectionStats = drone.stats();
    let mut silent: Vec<u32> = mail.silent.iter().map(|&d| d as u32 + 1).collect();
    silent.sort_unstable();
    let part = TrackPart {
        schema: TRACK_PART_SCHEMA.into(),
        id: o.id,
        robot: names[me].clone(),
        points: drone.points(),
        corrections: stats.corrections,
        failed: stats.failed,
        silent,
        published,
        resent,
        seconds: start.elapsed().as_secs_f64(),
    };
    crate::part::write_json(&part, &o.out, false)?;
    Ok(part)
}

/// Reads the part file of node `id`.
pub fn read_track_part(p: &Path, id: u32) -> Result<TrackPart> {
    crate::part::read_checked(p, id, TRACK_PART_SCHEMA, |q: &TrackPart| {
        (q.schema.as_str(), q.id)
    })
}

/// What a fleet on a recording gathered.
pub struct RecordingRun {
    /// The recording's directory.
    pub dir: std::path::PathBuf,
    /// The recording.
    pub recording: Recording,
    /// One part per node that finished, in id order.
    pub parts: Vec<TrackPart>,
    /// Wall time of the run (s).
    pub wall_seconds: f64,
}

/// Runs one node process per drone of the recording `o.input` over Zenoh on 127.0.0.1.
pub fn run_recording_fleet(o: &crate::FleetOptions) -> Result<RecordingRun> {
    let crate::Input::Recording(dir) = &o.input else {
        bail!("run_recording_fleet: the input is no recording");
    };
    if o.transport != crate::FleetTransport::Zenoh {
        bail!("--transport local: a recording runs as node processes over zenoh only");
    }
    let recording = Recording::load(dir, o.coop.cooperate, o.coop.solve.max_outliers)?;
    let ids = recording.ids();
    if let Some((id, _)) = o.fail_node {
        bail!("--fail-node {id}: not on a recording");
    }
    let start = Instant::now();
    let parts = crate::fleet::over_zenoh(o, &ids, read_track_part)?;
    Ok(RecordingRun {
        dir: dir.clone(),
        recording,
        parts,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}

impl RecordingRun {
    /// Each node's track at the instants where the truth is known (evaluation only), as the
    /// replay reports it; no filter runs beside a node (the EKF fields are NaN).
    pub fn tracks(&self) -> Vec<setloc_replay::RobotTrack> {
        let truth = |i: usize, t: f64| -> Option<[f64; 2]> {
            match &self.recording {
                Recording::Miluv { run, .. } => {
                    use setloc_replay::miluv::bounds::MAX_TRUTH_GAP;
                    let p = setloc_replay::miluv::truth::pose_at(&run.truth[i], t, MAX_TRUTH_GAP)?;
                    Some([p.p[0], p.p[1]])
                }
                Recording::MrClam { prepared, .. } => {
                    if t < mrclam::CALIBRATION_END {
                        return None;
                    }
                    let p = prepared.rec.truth.at(i, t)?;
                    Some([p.x, p.y])
                }
            }
        };
        self.parts
            .iter()
            .map(|p| {
                let i = p.id as usize - 1;
                let points = p
                    .points
                    .iter()
                    .filter_map(|&(t, x, y)| {
                        Some(setloc_replay::TrackPoint {
                            t,
                            position: [Interval::new(x[0], x[1]), Interval::new(y[0], y[1])],
                            truth: truth(i, t)?,
                            ekf_mean: [f64::NAN; 2],
                            ekf_cov: [[f64::NAN; 2]; 2],
                        })
                    })
                    .collect();
                setloc_replay::RobotTrack {
                    robot: p.robot.clone(),
                    points,
                    solve_seconds: p.seconds,
                    ekf_seconds: 0.0,
                    assumption: CorrectionStats {
                        corrections: p.corrections,
                        failed: p.failed,
                        ..Default::default()
                    },
                }
            })
            .collect()
    }

    /// Against the replay of the same recording in this process (with `q`): instants whose
    /// box is the replay's bit for bit, and instants in all (`None`: a run the replay's filter
    /// cannot hold).
    pub fn same_as_replay(&self, q: setloc_model::csp::MaxOutliers) -> Option<(usize, usize)> {
        let opts = ReplayOptions {
            cooperation: true,
            max_outliers: q,
            lag: None,
        };
        let replay = match &self.recording {
            Recording::Miluv { run, bounds, .. } => {
                if run.drones.len() > setloc_replay::miluv::ekf::MAX_DRONES {
                    return None;
                }
                setloc_replay::miluv::replay_run(run, bounds, &opts, &mut |_, _| {})
            }
            Recording::MrClam { .. } => mrclam::run(&self.dir, &opts, &mut |_, _| {}).ok()?.replay,
        };
        let bits = |i: Interval| (i.inf().to_bits(), i.sup().to_bits());
        let (mut same, mut all) = (0, 0);
        for (track, robot) in self.tracks().iter().zip(&replay.robots) {
            let theirs: HashMap<u64, [Interval; 2]> = robot
                .points
                .iter()
                .map(|p| (p.t.to_bits(), p.position))
                .collect();
            for p in &track.points {
                all += 1;
                if theirs.get(&p.t.to_bits()).is_some_and(|b| {
                    bits(b[0]) == bits(p.position[0]) && bits(b[1]) == bits(p.position[1])
                }) {
                    same += 1;
                }
            }
        }
        Some((same, all))
    }
}
