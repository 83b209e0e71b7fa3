//! The time series of `timeseries.rrd`: per traced group (a stage, speed and seed), the
//! displacement, acceleration, deformation and tire load of its runs, the road and the limit
//! lines; and the layout of the whole file (time-series tabs, replay tabs).

use std::collections::HashSet;
use std::sync::Arc;
use std::sync::mpsc::{SyncSender, sync_channel};
use std::thread::JoinHandle;

use anyhow::Context;

use rerun::external::arrow::array::{ArrayRef, Float64Array};
use rerun::external::re_sdk_types::blueprint::components as bpc;
use rerun::{EntityPath, RecordingStream, Scalars, SerializedComponentBatch, TimeColumn};

use super::blueprint::{Node, ViewNode, send_blueprint};
use super::replay::{self, Replay};
use super::style::{
    LIMIT_COLOR, ROAD_COLOR, Rgba, capitalise, lighten, path, role_color, role_label,
    send_series_style, speed_tag, speed_title,
};
use super::{TIME_TIMELINE, TIMESERIES_APP};
use crate::method::plan::{Role, Stage};
use crate::method::sink::{TraceGroup, TraceRun};
use crate::scenario::Scenario;
use crate::sim::TraceBlock;
use crate::vehicle::{Load, Vehicle};

/// Time series are rounded to multiples of 2⁻ⁿ of their unit, far below the model's accuracy
/// (1/256 mm, 1/1024 m/s², 1/4096 of the tire load coefficient): exact binary fractions leave
/// the low bytes zero, which makes `timeseries.rrd` about a quarter smaller. The Parquet
/// tables keep every digit.
const MM_BITS: i32 = 8;
const ACCELERATION_BITS: i32 = 10;
const COEFFICIENT_BITS: i32 = 12;

/// `x` rounded to a multiple of 2⁻ᵇⁱᵗˢ (exact in binary, so the low mantissa bytes are zero
/// and the file compresses).
fn quantise(x: f64, bits: i32) -> f64 {
    let s = 2f64.powi(bits);
    if x.is_finite() {
        (x * s).round() / s
    } else {
        x
    }
}

/// The four signal plots of a traced run: key, title, unit label.
pub(super) const SIGNALS: [(&str, &str); 4] = [
    ("displacement", "displacement: road, sprung, unsprung [mm]"),
    ("acceleration", "sprung acceleration [m/s²]"),
    ("deformation", "suspension deformation [mm]"),
    ("tire_load", "tire dynamic load coefficient [–]"),
];

/// The fifth plot of a corner with elements (docs/model.md §8): bump-stop, rebound-stop and
/// tire force of each run.
pub(super) const FORCES: (&str, &str) = ("forces", "bump-stop, rebound-stop and tire force [kN]");

/// Traced runs of one `TraceGroup` while its blocks arrive.
struct Group {
    stage: Stage,
    speed_kmh: f64,
    seed: u64,
    runs: Vec<TraceRun>,
    last_t: f64,
    /// This group logs the road of its speed and seed (the first group that has it).
    logs_road: bool,
    /// Sample times so far, s.
    t: Vec<f64>,
    /// The group's series, rounded, in the order of `Load::BOTH` then `SIGNALS`.
    series: Vec<Series>,
    /// The road, mm (when the group logs it).
    road_mm: Vec<f64>,
    replay: Replay,
}

/// One entity's rows so far: `width` series (row-major) of the runs `runs` of the group.
struct Series {
    path: EntityPath,
    signal: &'static str,
    runs: Vec<usize>,
    width: usize,
    values: Vec<f64>,
}

impl Group {
    fn same(&self, g: &TraceGroup) -> bool {
        g.runs.first().is_some_and(|r| r.stage == self.stage)
            && g.speed_kmh == self.speed_kmh
            && g.seed == self.seed
            && g.runs.len() == self.runs.len()
            && g.runs
                .iter()
                .zip(&self.runs)
                .all(|(a, b)| a.point == b.point && a.load == b.load)
            && g.block.t_s.first().is_some_and(|&t| t > self.last_t)
    }
}

/// Where a run's series go: every traced run of a load in a group shares the entity; with
/// `--timeseries all` (runs without a role) the group's point range names a sub-entity.
fn run_leaf(runs: &[TraceRun]) -> Option<String> {
    if runs.iter().all(|r| r.role != Role::Other) {
        None
    } else {
        let lo = runs.iter().map(|r| r.point).min().unwrap_or(0);
        let hi = runs.iter().map(|r| r.point).max().unwrap_or(0);
        Some(format!("p{lo:02}-{hi:02}"))
    }
}

/// The time-series recording while traced blocks arrive, one group at a time.
pub(super) struct Ts {
    pub(super) rec: RecordingStream,
    n_seeds: usize,
    duration_s: f64,
    roads_done: HashSet<(u64, u64)>,
    group: Option<Group>,
    /// The corner has stops, lift-off or a blow-off damper: the forces are drawn.
    corner: bool,
    /// The vehicle (its corner's elements and static deflections, for the replay).
    vehicle: Vehicle,
}

impl Ts {
    /// Starts the recording `rec` with the limit lines.
    pub(super) fn new(rec: RecordingStream, scenario: &Scenario) -> anyhow::Result<Self> {
        let t = [0.0, scenario.sim.duration_s];
        let travel_mm = scenario.travel_limit_m * 1e3;
        for (key, value, name) in [
            ("top_out", 0.0, "limit 0 mm (tops out)".to_string()),
            (
                "bump_stop",
                -travel_mm,
                format!("limit −{travel_mm} mm (bump stop)"),
            ),
            (
                "lift_off",
                1.0,
                "limit 1 (tire leaves the ground)".to_string(),
            ),
        ]
        .into_iter()
        .chain(scenario.vehicle.corner.bump_stop.map(|b| {
            let mm = b.clearance_m * 1e3;
            (
                "bump_contact",
                -mm,
                format!("bump stop touches at −{mm} mm (contact below)"),
            )
        }))
        .chain(scenario.vehicle.corner.rebound_stop.map(|r| {
            let mm = r.clearance_m * 1e3;
            (
                "rebound_contact",
                mm,
                format!("rebound stop touches at {mm} mm (contact above)"),
            )
        })) {
            let p = path(&["timeseries", "limits", key]);
            rec.send_columns(
                p.clone(),
                [TimeColumn::new_duration_secs(TIME_TIMELINE, t)],
                Scalars::new([value, value]).columns_of_unit_batches()?,
            )?;
            send_series_style(&rec, &p, &[name], &[LIMIT_COLOR], 1.5, None)?;
        }
        Ok(Self {
            rec,
            n_seeds: scenario.seeds.len(),
            duration_s: scenario.sim.duration_s,
            roads_done: HashSet::new(),
            group: None,
            corner: scenario.vehicle.corner.nonlinear(),
            vehicle: scenario.vehicle,
        })
    }

    pub(super) fn trace(&mut self, g: &TraceGroup) -> anyhow::Result<()> {
        let b = g.block;
        if b.t_s.is_empty() || g.runs.is_empty() {
            return Ok(());
        }
        if !self.group.as_ref().is_some_and(|cur| cur.same(g)) {
            self.flush()?;
            self.start_group(g)?;
        }
        let grp = self.group.as_mut().expect("started");
        let n = b.t_s.len();
        grp.t.extend_from_slice(&b.t_s);
        for ser in &mut grp.series {
            ser.values.reserve(n * ser.width);
            for j in 0..n {
                for &i in &ser.runs {
                    let r = &b.runs[i];
                    match ser.signal {
                        "displacement" => {
                            ser.values.push(quantise(r.sprung_m[j] * 1e3, MM_BITS));
                            ser.values.push(quantise(r.unsprung_m[j] * 1e3, MM_BITS));
                        }
                        "acceleration" => ser
                            .values
                            .push(quantise(r.sprung_acceleration_m_s2[j], ACCELERATION_BITS)),
                        "deformation" => {
                            ser.values.push(quantise(r.deformation_m[j] * 1e3, MM_BITS))
                        }
                        "forces" => {
                            for f in [
                                &r.bump_stop_force_n,
                                &r.rebound_stop_force_n,
                                &r.tire_force_n,
                            ] {
                                ser.values.push(quantise(
                                    f.get(j).copied().unwrap_or(0.0) / 1e3,
                                    ACCELERATION_BITS,
                                ));
                            }
                        }
                        _ => ser
                            .values
                            .push(quantise(r.tire_load_coefficient[j], COEFFICIENT_BITS)),
                    }
                }
            }
        }
        if grp.logs_road {
            grp.road_mm
                .extend(b.road_m.iter().map(|z| quantise(z * 1e3, MM_BITS)));
        }
        grp.replay.push(b);
        grp.last_t = *b.t_s.last().expect("not empty");
        Ok(())
    }

    fn start_group(&mut self, g: &TraceGroup) -> anyhow::Result<()> {
        let stage = g.runs[0].stage;
        let key = (g.speed_kmh.to_bits(), g.seed);
        let logs_road = self.roads_done.insert(key);
        let tag = speed_tag(g.speed_kmh, g.seed, self.n_seeds);
        // Styles of the group's entities.
        let mut series = Vec::new();
        for load in Load::BOTH {
            let idx: Vec<usize> = (0..g.runs.len())
                .filter(|&i| g.runs[i].load == load)
                .collect();
            if idx.is_empty() {
                continue;
            }
            let runs: Vec<TraceRun> = idx.iter().map(|&i| g.runs[i]).collect();
            let leaf = run_leaf(&runs);
            let labels: Vec<String> = runs.iter().map(role_label).collect();
            let colors: Vec<Rgba> = runs
                .iter()
                .enumerate()
                .map(|(i, r)| role_color(r, i, runs.len()))
                .collect();
            let forces = self.corner.then_some(FORCES);
            for (key, _) in SIGNALS.into_iter().chain(forces) {
                let mut parts = vec![
                    "timeseries",
                    stage.as_str(),
                    tag.as_str(),
                    load.as_str(),
                    key,
                ];
                if let Some(l) = &leaf {
                    parts.push(l);
                }
                let p = path(&parts);
                let width = idx.len()
                    * match key {
                        "displacement" => 2,
                        "forces" => 3,
                        _ => 1,
                    };
                series.push(Series {
                    path: p.clone(),
                    signal: key,
                    runs: idx.clone(),
                    width,
                    values: Vec::new(),
                });
                if key == "displacement" {
                    let mut names = Vec::new();
                    let mut cols = Vec::new();
                    for (l, c) in labels.iter().zip(&colors) {
                        names.push(format!("sprung, {l}"));
                        cols.push(*c);
                        names.push(format!("unsprung, {l}"));
                        cols.push(lighten(*c, 0.5));
                    }
                    send_series_style(&self.rec, &p, &names, &cols, 1.2, None)?;
                } else if key == "forces" {
                    let mut names = Vec::new();
                    let mut cols = Vec::new();
                    for (l, c) in labels.iter().zip(&colors) {
                        for (what, shade) in
                            [("bump stop", 0.0), ("rebound stop", 0.35), ("tire", 0.6)]
                        {
                            names.push(format!("{what}, {l}"));
                            cols.push(lighten(*c, shade));
                        }
                    }
                    send_series_style(&self.rec, &p, &names, &cols, 1.2, None)?;
                } else {
                    send_series_style(&self.rec, &p, &labels, &colors, 1.2, None)?;
                }
            }
        }
        if logs_road {
            let p = path(&["timeseries", "road", tag.as_str()]);
            send_series_style(
                &self.rec,
                &p,
                &[format!("road at {} km/h", g.speed_kmh)],
                &[ROAD_COLOR],
                1.2,
                None,
            )?;
        }
        self.group = Some(Group {
            stage,
            speed_kmh: g.speed_kmh,
            seed: g.seed,
            runs: g.runs.to_vec(),
            last_t: f64::NEG_INFINITY,
            logs_road,
            t: Vec::new(),
            series,
            road_mm: Vec::new(),
            replay: Replay::new(&self.vehicle, g.runs),
        });
        Ok(())
    }

    /// Writes the group whose blocks have all arrived: each entity's whole series in one call
    /// (a few large chunks cost the encoder far less than one per block), then the replay.
    pub(super) fn flush(&mut self) -> anyhow::Result<()> {
        let Some(grp) = self.group.take() else {
            return Ok(());
        };
        let n = grp.t.len();
        for ser in grp.series {
            debug_assert_eq!(ser.values.len(), n * ser.width);
            send_rows(&self.rec, ser.path, &grp.t, ser.values, ser.width)?;
        }
        if grp.logs_road {
            let tag = speed_tag(grp.speed_kmh, grp.seed, self.n_seeds);
            send_rows(
                &self.rec,
                path(&["timeseries", "road", tag.as_str()]),
                &grp.t,
                grp.road_mm,
                1,
            )?;
        }
        grp.replay.write(
            &self.rec,
            &replay::Group {
                vehicle: &self.vehicle,
                runs: &grp.runs,
                stage: grp.stage,
                speed_kmh: grp.speed_kmh,
                seed: grp.seed,
                n_seeds: self.n_seeds,
            },
        )
    }

    /// The layout, from the scenario alone, so it can lead the file: a viewer shows it while
    /// the rest loads.
    pub(super) fn blueprint(&self, scenario: &Scenario, id: &str) -> anyhow::Result<()> {
        let ns = (0i64, (self.duration_s * 1e9).round() as i64);
        let stages = crate::method::plan::stages(scenario);
        let n_seeds = self.n_seeds;
        let fastest = (0..scenario.speeds_kmh.len())
            .max_by(|&a, &b| scenario.speeds_kmh[a].total_cmp(&scenario.speeds_kmh[b]))
            .unwrap_or(0);
        let cases: Vec<(f64, u64)> = scenario
            .speeds_kmh
            .iter()
            .flat_map(|&v| scenario.seeds.iter().map(move |&s| (v, s)))
            .collect();
        // Open on the highest speed, first seed (the worst case).
        let default_case = fastest * n_seeds;
        let mut ts_tabs = Vec::new();
        let mut replay_tabs = Vec::new();
        for stage in &stages {
            let sname = stage.as_str();
            let mut speed_tabs = Vec::new();
            let mut replays = Vec::new();
            for &(speed, seed) in &cases {
                let tag = speed_tag(speed, seed, n_seeds);
                let title = speed_title(speed, seed, n_seeds);
                let mut views = Vec::new();
                let forces = self.corner.then_some(FORCES);
                for (key, what) in SIGNALS.into_iter().chain(forces) {
                    for load in Load::BOTH {
                        let origin = path(&["timeseries", sname, tag.as_str(), load.as_str(), key]);
                        let mut v = ViewNode::plot(
                            format!("ts/{sname}/{tag}/{key}/{}", load.as_str()),
                            format!("{}, {what}", capitalise(load.as_str())),
                            origin,
                            ns,
                            bpc::Corner2D::RightTop,
                            true,
                        );
                        v = match key {
                            "displacement" => {
                                v.with_contents([
                                    path(&["timeseries", "road", tag.as_str()]).to_string()
                                ])
                            }
                            "deformation" => v.with_contents(
                                ["top_out", "bump_stop", "bump_contact", "rebound_contact"]
                                    .map(|l| path(&["timeseries", "limits", l]).to_string()),
                            ),
                            "tire_load" => {
                                v.with_contents([
                                    path(&["timeseries", "limits", "lift_off"]).to_string()
                                ])
                            }
                            _ => v,
                        };
                        views.push(Node::View(v));
                    }
                }
                speed_tabs.push(Node::grid(
                    format!("ts/{sname}/{tag}"),
                    title.clone(),
                    views,
                    2,
                ));
                replays.push(replay::blueprint_row(*stage, &tag, &title));
            }
            ts_tabs.push(Node::tabs(
                format!("ts/{sname}"),
                capitalise(sname),
                speed_tabs,
                default_case,
            ));
            replay_tabs.push(Node::tabs(
                format!("replay/{sname}"),
                capitalise(sname),
                replays,
                default_case,
            ));
        }
        // Open on the first stage, like the sweeps: its series are the first in the file, so they
        // show while the rest loads.
        let top = vec![
            Node::tabs("ts".into(), "Time series", ts_tabs, 0),
            Node::tabs("replay".into(), "Replay", replay_tabs, 0),
        ];
        let root = Node::tabs("timeseries-root".into(), "suspviz time series", top, 0);
        send_blueprint(
            &self.rec,
            TIMESERIES_APP,
            &format!("{id}-timeseries-blueprint"),
            &root,
            TIME_TIMELINE,
        )
    }
}

/// `t.len()` rows of `width` scalars each (row-major) on the time timeline. The values become
/// the Arrow buffer as they are, without a copy.
fn send_rows(
    rec: &RecordingStream,
    p: EntityPath,
    t: &[f64],
    values: Vec<f64>,
    width: usize,
) -> anyhow::Result<()> {
    let array: ArrayRef = Arc::new(Float64Array::from(values));
    let column = SerializedComponentBatch::new(array, Scalars::descriptor_scalars())
        .partitioned(std::iter::repeat_n(width, t.len()))?;
    rec.send_columns(
        p,
        [TimeColumn::new_duration_secs(
            TIME_TIMELINE,
            t.iter().copied(),
        )],
        [column],
    )?;
    Ok(())
}

/// What the time-series thread is told.
enum Msg {
    /// A block of a traced group (a copy: the engine reuses its own).
    Block {
        speed_kmh: f64,
        seed: u64,
        runs: Vec<TraceRun>,
        block: Arc<TraceBlock>,
        /// Boxed: the corner's stop tables would make every message as large.
        corner: Box<crate::vehicle::corner::Corner>,
    },
    /// The stage is done: write the open group.
    Flush,
}

/// [`Ts`] on a thread of its own, so rounding, gathering, chunking and the replay go on while
/// the engine simulates and the other sinks write. Errors surface at the next call or at
/// [`TsThread::finish`].
pub(super) struct TsThread {
    tx: Option<SyncSender<Msg>>,
    handle: Option<JoinHandle<anyhow::Result<Ts>>>,
}

/// Blocks in flight to the thread (about 70 kB each with the default outputs).
const QUEUE: usize = 256;

impl TsThread {
    pub(super) fn spawn(mut ts: Ts) -> anyhow::Result<Self> {
        let (tx, rx) = sync_channel::<Msg>(QUEUE);
        let handle = std::thread::Builder::new()
            .name("suspviz-rerun-ts".into())
            .spawn(move || {
                for msg in rx {
                    match msg {
                        Msg::Block {
                            speed_kmh,
                            seed,
                            runs,
                            block,
                            corner,
                        } => ts.trace(&TraceGroup {
                            speed_kmh,
                            seed,
                            runs: &runs,
                            block: &block,
                            corner: *corner,
                        })?,
                        Msg::Flush => ts.flush()?,
                    }
                }
                ts.flush()?;
                Ok(ts)
            })?;
        Ok(Self {
            tx: Some(tx),
            handle: Some(handle),
        })
    }

    pub(super) fn trace(&mut self, g: &TraceGroup) -> anyhow::Result<()> {
        self.send(Msg::Block {
            speed_kmh: g.speed_kmh,
            seed: g.seed,
            runs: g.runs.to_vec(),
            block: Arc::clone(g.block),
            corner: Box::new(g.corner),
        })
    }

    pub(super) fn flush(&mut self) -> anyhow::Result<()> {
        self.send(Msg::Flush)
    }

    fn send(&mut self, msg: Msg) -> anyhow::Result<()> {
        let sent = self.tx.as_ref().is_some_and(|tx| tx.send(msg).is_ok());
        if sent {
            Ok(())
        } else {
            // The thread stopped: its error says why.
            Err(self
                .join()
                .err()
                .unwrap_or_else(|| anyhow::anyhow!("the time-series writer stopped")))
        }
    }

    /// Waits until everything sent is written into the stream; the stream back.
    pub(super) fn finish(&mut self) -> anyhow::Result<Ts> {
        self.join()
    }

    fn join(&mut self) -> anyhow::Result<Ts> {
        self.tx = None;
        let handle = self
            .handle
            .take()
            .context("the time-series writer already stopped")?;
        match handle.join() {
            Ok(r) => r,
            Err(p) => std::panic::resume_unwind(p),
        }
    }
}

impl Drop for TsThread {
    /// A run that stops early still ends the thread before its folder goes.
    fn drop(&mut self) {
        if self.handle.is_some() {
            let _ = self.join();
        }
    }
}
