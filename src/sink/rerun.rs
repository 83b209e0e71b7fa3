//! Rerun recordings of a run, written into the output folder:
//!
//! - `sweeps.rrd` (application id `suspviz-sweeps`): one tab per stage with Index1–7 and the
//!   partial and modal frequencies and damping ratios against the swept parameter, one curve
//!   per speed and seed, the limits, the feasible range(s) (for all seeds) and the chosen
//!   point; then a `Chosen design` tab with the transmissibility and a written summary.
//! - `timeseries.rrd` (application id `suspviz-timeseries`, only when runs are traced): the
//!   time series of the traced runs and an animated quarter car replaying them.
//!
//! Open both with `rerun sweeps.rrd timeseries.rrd` and pick the recording on the left.
//!
//! Why two files: a Rerun plot always runs along the viewer's one active timeline. All sweep
//! plots share one sequence timeline, `sweep` (each stage also has its own unit-named
//! timeline with the same numbers: `stiffness_N_per_mm`, `damping_N_s_per_m`, `ratio_x100`,
//! `frequency_mHz`; a finer unit is used if rounding would merge grid points), so every stage
//! tab shows at once; the time series and the replay need the duration timeline `time`. Each
//! file has its own application id and blueprint (layouts bind by application id), so each
//! opens on its own timeline with nothing to arrange by hand.
//!
//! Entities of `sweeps.rrd` (`<stage>`: `stiffness`, `damping`, `ratio` or `design`):
//! - `/<stage>/index<1..7>/speeds`: one row per grid point, one series per speed and seed
//!   (speed-major, the order of the cells; m/s², –, mm);
//!   beside it `limit` (Index3 cap, Index4 0 mm, Index5 −travel), `feasible` (the bar) and
//!   `chosen` (the markers).
//! - `/<stage>/frequency/modes` (partial and body mode, Hz), `/<stage>/wheel_hop/modes` (Hz),
//!   `/<stage>/damping_ratio/modes` (–): empty and full, with `feasible` and `chosen`.
//! - `/<stage>/about`: the line above the stage's plots.
//! - `/chosen/transmissibility/{body_acceleration,deflection,tire_load}` on `frequency_mHz`,
//!   `/chosen/summary`.
//! - Properties `scenario` (name, description, toml, seeds), `suspviz` (version) and `design`
//!   (stiffness and damping in N/mm and N·s/mm, ratio, each stage's choice and range).
//!
//! Entities of `timeseries.rrd` (`<speed>`: e.g. `40kmh`, or `40kmh_seed7` with several seeds):
//! - `/timeseries/<stage>/<speed>/<empty|full>/{displacement,acceleration,deformation,tire_load}`:
//!   one row per traced sample, one series per traced run (start, chosen; displacement has
//!   sprung and unsprung for each); with `--timeseries all` a sub-entity `pNN-MM` per batch.
//! - `/timeseries/road/<speed>` (mm) and `/timeseries/limits/{top_out,bump_stop,lift_off}`.
//! - `/replay/<stage>/<speed>/{parts,wheels,road,labels,spring<slot>}`: the animation, one row
//!   per frame; `/replay_info/<stage>/<speed>`: its scale and legend.
//!
//! The blueprints are written here rather than with `rerun::blueprint`: that API draws random
//! view ids (so no active tab can be named and files are not reproducible) and cannot set the
//! x range, the legend corner or the 2D bounds. Without an explicit x range the 0.36 viewer
//! shows a sequence timeline that starts far from 0 (stiffness in N/mm, damping in N·s/m) as
//! an empty plot. Ids here are derived from names, and the recording ids from the scenario
//! name and text, so the same scenario gives the same ids (row ids and the recording start
//! time still differ from run to run: Rerun draws those).

use std::collections::HashSet;
use std::path::Path;
use std::sync::Arc;

use anyhow::Context;
use rerun::components::{MarkerShape, Radius};
use rerun::external::arrow::array::{ArrayRef, Float64Array, StringArray, UInt64Array};
use rerun::external::re_log_types::{BlueprintActivationCommand, LogMsg};
use rerun::external::re_sdk_types::blueprint::archetypes as bpa;
use rerun::external::re_sdk_types::blueprint::components as bpc;
use rerun::external::re_sdk_types::datatypes as dt;
use rerun::{
    AnyValues, AsComponents, Boxes2D, EntityPath, EntityPathPart, LineStrips2D, RecordingStream, RecordingStreamBuilder, Scalars,
    SerializedComponentBatch, SeriesLines, SeriesPoints, TextDocument, TimeColumn, Transform3D,
};

use crate::indexes::engineering_units;
use crate::engine::{Sink, TraceGroup, TraceRun};
use crate::model::{Outcome, Range, StageResult};
use crate::plan::{Role, Stage};
use crate::scenario::{Plan, Scenario};
use crate::sink::VERSION;
use crate::vehicle::{LinearCorner, Load, Suspension};

/// Application id of `sweeps.rrd`.
pub const SWEEPS_APP: &str = "suspviz-sweeps";
/// Application id of `timeseries.rrd`.
pub const TIMESERIES_APP: &str = "suspviz-timeseries";
/// The sequence timeline every sweep plot (and the transmissibility, in mHz) runs along.
pub const SWEEP_TIMELINE: &str = "sweep";
/// The duration timeline of the time series and the replay.
pub const TIME_TIMELINE: &str = "time";
/// Frequency grid of the transmissibility: log-spaced points from 0.1 to 30 Hz.
pub const TRANSMISSIBILITY_POINTS: usize = 200;
/// Where the sweep timeline's time cursor starts: left of every plot.
const CURSOR_HOME: i64 = -1_000_000;
/// Interval between frames of the animated replay, s (25 frames per second: the replay of
/// the paper's case is then about 12 MB; every 20 ms doubles that).
pub const FRAME_DT_S: f64 = 0.04;
/// Time series are rounded to multiples of 2⁻ⁿ of their unit, far below the model's accuracy
/// (1/256 mm, 1/1024 m/s², 1/4096 of the tire load coefficient): exact binary fractions leave
/// the low bytes zero, which makes `timeseries.rrd` about a quarter smaller. The Parquet
/// tables keep every digit.
const MM_BITS: i32 = 8;
const ACCELERATION_BITS: i32 = 10;
const COEFFICIENT_BITS: i32 = 12;

type Rgba = [u8; 4];

const LIMIT_COLOR: Rgba = [255, 70, 70, 255];
const FEASIBLE_COLOR: Rgba = [70, 210, 110, 150];
const CHOSEN_COLOR: Rgba = [255, 255, 255, 255];
const ROAD_COLOR: Rgba = [165, 165, 165, 255];
const START_COLOR: Rgba = [90, 150, 240, 255];
const CHOSEN_RUN_COLOR: Rgba = [255, 150, 40, 255];
/// Markers of the sweep curves, one per seed (the diamond is the chosen point).
const SEED_MARKERS: [MarkerShape; 8] = [
    MarkerShape::Circle,
    MarkerShape::Square,
    MarkerShape::Up,
    MarkerShape::Down,
    MarkerShape::Cross,
    MarkerShape::Plus,
    MarkerShape::Left,
    MarkerShape::Right,
];

// ---------------------------------------------------------------------------------------------
// Small helpers

fn path(parts: &[&str]) -> EntityPath {
    EntityPath::new(parts.iter().map(|p| EntityPathPart::new(*p)).collect())
}

/// FNV-1a, 64 bit.
fn fnv(text: &str, seed: u64) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64 ^ seed;
    for b in text.bytes() {
        h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// A UUID (version 4 layout) derived from a name, so blueprints are reproducible.
fn name_uuid(name: &str) -> [u8; 16] {
    let mut b = [0u8; 16];
    b[..8].copy_from_slice(&fnv(name, 0).to_be_bytes());
    b[8..].copy_from_slice(&fnv(name, 0x9e37_79b9_7f4a_7c15).to_be_bytes());
    b[6] = (b[6] & 0x0f) | 0x40;
    b[8] = (b[8] & 0x3f) | 0x80;
    b
}

fn uuid_string(b: [u8; 16]) -> String {
    rerun::external::uuid::Uuid::from_bytes(b).to_string()
}

fn lerp_color(stops: &[[u8; 3]], t: f64) -> Rgba {
    let t = t.clamp(0.0, 1.0) * (stops.len() - 1) as f64;
    let i = (t.floor() as usize).min(stops.len() - 2);
    let f = t - i as f64;
    let c = |k: usize| (stops[i][k] as f64 * (1.0 - f) + stops[i + 1][k] as f64 * f).round() as u8;
    [c(0), c(1), c(2), 255]
}

/// Sequential colours from the lowest speed (blue) to the highest (red).
fn speed_color(i: usize, n: usize) -> Rgba {
    const STOPS: [[u8; 3]; 4] = [[66, 133, 244], [52, 190, 100], [250, 200, 20], [240, 70, 55]];
    if n <= 1 { [66, 133, 244, 255] } else { lerp_color(&STOPS, i as f64 / (n - 1) as f64) }
}

fn lighten(c: Rgba, f: f64) -> Rgba {
    let m = |v: u8| (v as f64 + (255.0 - v as f64) * f).round() as u8;
    [m(c[0]), m(c[1]), m(c[2]), c[3]]
}

fn speed_tag(speed_kmh: f64, seed: u64, n_seeds: usize) -> String {
    if n_seeds > 1 { format!("{speed_kmh}kmh_seed{seed}") } else { format!("{speed_kmh}kmh") }
}

fn speed_title(speed_kmh: f64, seed: u64, n_seeds: usize) -> String {
    if n_seeds > 1 { format!("{speed_kmh} km/h · seed {seed}") } else { format!("{speed_kmh} km/h") }
}

/// The swept value of a design as written in reports, with its unit.
fn value_label(stage: Stage, s: &Suspension) -> String {
    let v = stage.value(s);
    match stage {
        Stage::Stiffness => format!("{v:.0} N/mm"),
        Stage::Damping => format!("{v:.2} N·s/mm"),
        Stage::Ratio => format!("r = {v:.2}"),
        Stage::Design => format!("{v:.0} N/mm"),
    }
}

fn stage_value_text(stage: Stage, v: f64) -> String {
    match stage {
        Stage::Stiffness | Stage::Design => format!("{v:.0}"),
        Stage::Damping => format!("{v:.2}"),
        Stage::Ratio => format!("{v:.2}"),
    }
}

fn ranges_text(stage: Stage, ranges: &[Range]) -> String {
    let unit = match stage {
        Stage::Ratio => String::new(),
        s => format!(" {}", s.unit()),
    };
    let parts: Vec<String> = ranges
        .iter()
        .map(|r| {
            if (r.high - r.low).abs() < 1e-12 {
                stage_value_text(stage, r.low)
            } else {
                format!("{}–{}", stage_value_text(stage, r.low), stage_value_text(stage, r.high))
            }
        })
        .collect();
    format!("{}{unit}", parts.join(", "))
}

fn strings(name: &str, v: &str) -> (String, ArrayRef) {
    (name.to_string(), Arc::new(StringArray::from(vec![v.to_string()])) as ArrayRef)
}

fn floats(name: &str, v: f64) -> (String, ArrayRef) {
    (name.to_string(), Arc::new(Float64Array::from(vec![v])) as ArrayRef)
}

fn any_values(fields: Vec<(String, ArrayRef)>) -> anyhow::Result<AnyValues> {
    let mut a = AnyValues::default();
    for (k, v) in fields {
        a = a.with_component_from_data(rerun::ComponentIdentifier::try_new(&k)?, v);
    }
    Ok(a)
}

/// The properties every recording carries: scenario text, name, seeds, suspviz version.
fn send_common_properties(rec: &RecordingStream, scenario: &Scenario) -> anyhow::Result<()> {
    let seeds: ArrayRef = Arc::new(UInt64Array::from(scenario.seeds.clone()));
    rec.send_property(
        "scenario",
        &any_values(vec![
            strings("name", &scenario.name),
            strings("description", &scenario.description),
            strings("toml", &scenario.source_text),
            ("seeds".to_string(), seeds),
        ])?,
    )?;
    rec.send_property("suspviz", &any_values(vec![strings("version", VERSION)])?)?;
    Ok(())
}

/// The chosen design as a property (N/mm, N·s/mm, –).
fn send_design_property(rec: &RecordingStream, outcome: &Outcome) -> anyhow::Result<()> {
    let d = &outcome.design;
    let mut fields = vec![
        floats("stiffness_n_per_mm", d.stiffness_n_per_m / 1e3),
        floats("tension_damping_ns_per_mm", d.tension_damping_ns_per_m / 1e3),
        floats("compression_damping_ns_per_mm", d.compression_damping_ns_per_m / 1e3),
        floats("ratio", d.ratio()),
    ];
    for st in &outcome.stages {
        fields.push(floats(&format!("{}_chosen", st.stage.as_str()), st.points[st.chosen].value));
        fields.push(strings(&format!("{}_feasible", st.stage.as_str()), &ranges_text(st.stage, &st.ranges)));
    }
    rec.send_property("design", &any_values(fields)?)?;
    Ok(())
}

/// A gRPC address of a running viewer (`rerun+http://127.0.0.1:PORT/proxy`).
pub type ViewerUri = rerun::external::re_uri::ProxyUri;

fn open(
    dir: &Path,
    file: &str,
    app: &'static str,
    recording_id: &str,
    scenario: &Scenario,
    viewer: Option<&ViewerUri>,
) -> anyhow::Result<RecordingStream> {
    let p = dir.join(file);
    let builder = RecordingStreamBuilder::new(app)
        .recording_id(recording_id)
        // `recording_id` turns the recording properties off; the name and start time are in them.
        .send_properties(true)
        .recording_name(scenario.name.clone())
        .enabled(true);
    let rec = match viewer {
        None => builder.save(&p).with_context(|| format!("cannot create {}", p.display()))?,
        Some(uri) => {
            // The same messages to the file and, as they are made, to the viewer.
            let rec = builder.buffered()?;
            let file = rerun::sink::FileSink::new(&p).with_context(|| format!("cannot create {}", p.display()))?;
            rec.set_sinks((file, rerun::sink::GrpcSink::new(uri.clone())));
            rec
        }
    };
    send_common_properties(&rec, scenario)?;
    Ok(rec)
}

// ---------------------------------------------------------------------------------------------
// Blueprint, written by hand (see the module documentation)

struct ViewNode {
    key: String,
    class: &'static str,
    name: String,
    origin: EntityPath,
    contents: Vec<String>,
    properties: Vec<(&'static str, Vec<SerializedComponentBatch>)>,
}

enum Node {
    View(ViewNode),
    Container {
        key: String,
        kind: bpc::ContainerKind,
        name: String,
        children: Vec<Node>,
        active: Option<usize>,
        columns: Option<u32>,
        /// Row shares (vertical) or column shares (horizontal).
        shares: Option<Vec<f32>>,
    },
}

impl Node {
    fn blueprint_path(&self) -> String {
        match self {
            Node::View(v) => format!("view/{}", uuid_string(name_uuid(&v.key))),
            Node::Container { key, .. } => format!("container/{}", uuid_string(name_uuid(key))),
        }
    }

    fn view(key: String, class: &'static str, name: impl Into<String>, origin: EntityPath) -> ViewNode {
        ViewNode { key, class, name: name.into(), origin, contents: vec!["$origin/**".into()], properties: vec![] }
    }

    fn tabs(key: String, name: impl Into<String>, children: Vec<Node>, active: usize) -> Node {
        let active = (!children.is_empty()).then_some(active.min(children.len().saturating_sub(1)));
        Node::Container { key, kind: bpc::ContainerKind::Tabs, name: name.into(), children, active, columns: None, shares: None }
    }

    fn grid(key: String, name: impl Into<String>, children: Vec<Node>, columns: u32) -> Node {
        Node::Container {
            key,
            kind: bpc::ContainerKind::Grid,
            name: name.into(),
            children,
            active: None,
            columns: Some(columns),
            shares: None,
        }
    }

    fn horizontal(key: String, name: impl Into<String>, children: Vec<Node>, shares: Vec<f32>) -> Node {
        Node::Container {
            key,
            kind: bpc::ContainerKind::Horizontal,
            name: name.into(),
            children,
            active: None,
            columns: None,
            shares: Some(shares),
        }
    }

    fn vertical(key: String, name: impl Into<String>, children: Vec<Node>, shares: Vec<f32>) -> Node {
        Node::Container {
            key,
            kind: bpc::ContainerKind::Vertical,
            name: name.into(),
            children,
            active: None,
            columns: None,
            shares: Some(shares),
        }
    }
}

impl ViewNode {
    fn with_property(mut self, name: &'static str, archetype: &dyn AsComponents) -> Self {
        self.properties.push((name, archetype.as_serialized_batches()));
        self
    }

    fn with_contents(mut self, extra: impl IntoIterator<Item = String>) -> Self {
        self.contents.extend(extra);
        self
    }

    /// A time-series view with a fixed x range (in the timeline's own integer units) and a
    /// legend in `corner`.
    fn plot(key: String, name: impl Into<String>, origin: EntityPath, x: (i64, i64), corner: bpc::Corner2D, legend: bool) -> Self {
        let range = dt::TimeRange {
            start: dt::TimeRangeBoundary::Absolute(dt::TimeInt(x.0)),
            end: dt::TimeRangeBoundary::Absolute(dt::TimeInt(x.1)),
        };
        Node::view(key, "TimeSeries", name, origin)
            .with_property("TimeAxis", &bpa::TimeAxis::new().with_link(bpc::LinkAxis::Independent).with_view_range(bpc::TimeRange(range)))
            .with_property("PlotLegend", &bpa::PlotLegend::new().with_corner(corner).with_visible(legend))
    }
}

fn log_node(bp: &RecordingStream, node: &Node) -> anyhow::Result<()> {
    match node {
        Node::View(v) => {
            let p = node.blueprint_path();
            bp.log(
                format!("{p}/ViewContents"),
                &bpa::ViewContents::new(v.contents.iter().map(|q| bpc::QueryExpression(q.clone().into()))),
            )?;
            bp.log(
                p.as_str(),
                &bpa::ViewBlueprint::new(bpc::ViewClass(v.class.into()))
                    .with_display_name(v.name.clone())
                    .with_space_origin(v.origin.to_string()),
            )?;
            for (name, batches) in &v.properties {
                bp.log_serialized_batches(format!("{p}/{name}"), false, batches.iter().cloned())?;
            }
        }
        Node::Container { kind, name, children, active, columns, shares, .. } => {
            for c in children {
                log_node(bp, c)?;
            }
            let mut arch = bpa::ContainerBlueprint::new(*kind)
                .with_display_name(name.clone())
                .with_contents(children.iter().map(|c| bpc::IncludedContent(c.blueprint_path().into())));
            if let Some(i) = active {
                arch = arch.with_active_tab(bpc::ActiveTab(children[*i].blueprint_path().as_str().into()));
            }
            if let Some(n) = columns {
                arch = arch.with_grid_columns(bpc::GridColumns(dt::UInt32(*n)));
            }
            if let Some(sh) = shares {
                if *kind == bpc::ContainerKind::Vertical {
                    arch = arch.with_row_shares(sh.iter().map(|&v| bpc::RowShare(dt::Float32(v))));
                } else {
                    arch = arch.with_col_shares(sh.iter().map(|&v| bpc::ColumnShare(dt::Float32(v))));
                }
            }
            bp.log(node.blueprint_path(), &arch)?;
        }
    }
    Ok(())
}

/// Sends `root` as the recording's active and default layout, on `timeline`, time paused,
/// side panels folded.
fn send_blueprint(rec: &RecordingStream, app: &'static str, blueprint_id: &str, root: &Node, timeline: &str) -> anyhow::Result<()> {
    let (bp, storage) = RecordingStreamBuilder::new(app).recording_id(blueprint_id).blueprint().enabled(true).memory()?;
    bp.set_time_sequence("blueprint", 0);
    log_node(&bp, root)?;
    let root_id = match root {
        Node::Container { key, .. } => name_uuid(key),
        Node::View(_) => anyhow::bail!("the blueprint root must be a container"),
    };
    bp.log(
        "viewport",
        &bpa::ViewportBlueprint::new()
            .with_root_container(bpc::RootContainer(dt::Uuid { bytes: root_id }))
            .with_auto_layout(false)
            .with_auto_views(false),
    )?;
    bp.log(
        "time_panel",
        &bpa::TimePanelBlueprint::new()
            .with_timeline(timeline)
            .with_state(bpc::PanelState::Collapsed)
            .with_play_state(bpc::PlayState::Paused),
    )?;
    bp.log("blueprint_panel", &bpa::PanelBlueprint::new().with_state(bpc::PanelState::Collapsed))?;
    bp.log("selection_panel", &bpa::PanelBlueprint::new().with_state(bpc::PanelState::Collapsed))?;
    bp.flush_blocking()?;
    let msgs: Vec<LogMsg> = storage.take();
    let id = msgs
        .iter()
        .find_map(|m| if let LogMsg::SetStoreInfo(i) = m { Some(i.info.store_id.clone()) } else { None })
        .context("the blueprint stream has no store info")?;
    rec.send_blueprint(msgs, BlueprintActivationCommand { blueprint_id: id, make_active: true, make_default: true });
    Ok(())
}

/// The legend corner that covers the fewest plotted points, and how many it covers. `series`
/// are polylines in plot coordinates, `x` the view's x range; the legend has `entries` lines
/// of at most `chars` characters. Sizes assume a plot of about 440 × 220 points (a 3 × 3 grid
/// on a laptop screen).
fn legend_fit(series: &[Vec<(f64, f64)>], x: (f64, f64), entries: usize, chars: usize) -> (bpc::Corner2D, usize) {
    use bpc::Corner2D as C;
    let ys: Vec<f64> = series.iter().flatten().map(|p| p.1).filter(|y| y.is_finite()).collect();
    let (lo, hi) = ys.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| (a.min(y), b.max(y)));
    if !lo.is_finite() || !hi.is_finite() {
        return (C::RightTop, 0);
    }
    let span = if hi > lo { hi - lo } else { 1.0 };
    let xs = if x.1 > x.0 { x.1 - x.0 } else { 1.0 };
    let w = ((chars as f64 * 7.0 + 40.0) / 440.0).min(0.95);
    let h = ((entries as f64 * 21.0 + 12.0) / 220.0).min(0.95);
    let boxes = [
        (C::RightTop, (1.0 - w, 1.0), (1.0 - h, 1.0)),
        (C::LeftTop, (0.0, w), (1.0 - h, 1.0)),
        (C::RightBottom, (1.0 - w, 1.0), (0.0, h)),
        (C::LeftBottom, (0.0, w), (0.0, h)),
    ];
    let mut counts = [0usize; 4];
    for s in series {
        let pts: Vec<(f64, f64)> = s.iter().map(|p| ((p.0 - x.0) / xs, (p.1 - lo) / span)).collect();
        let mut visit = |u: f64, v: f64| {
            if u.is_finite() && v.is_finite() {
                for (k, (_, bu, bv)) in boxes.iter().enumerate() {
                    if u >= bu.0 && u <= bu.1 && v >= bv.0 && v <= bv.1 {
                        counts[k] += 1;
                    }
                }
            }
        };
        for w2 in pts.windows(2) {
            for i in 0..16 {
                let f = i as f64 / 16.0;
                visit(w2[0].0 + f * (w2[1].0 - w2[0].0), w2[0].1 + f * (w2[1].1 - w2[0].1));
            }
        }
        if let Some(&(u, v)) = pts.last() {
            visit(u, v);
        }
    }
    let best = (0..4).min_by_key(|&k| counts[k]).unwrap_or(0);
    (boxes[best].0, counts[best])
}

// ---------------------------------------------------------------------------------------------
// Sweeps

/// How a stage's swept value maps to integers on the timelines.
#[derive(Debug, Clone)]
struct Axis {
    timeline: &'static str,
    /// timeline value = round(value in the stage's unit × factor)
    factor: f64,
    /// What one timeline step is, for titles.
    unit: &'static str,
    quantity: &'static str,
}

impl Axis {
    fn for_stage(stage: Stage, values: &[f64]) -> Axis {
        let candidates: &[(&'static str, f64, &'static str)] = match stage {
            Stage::Stiffness | Stage::Design => &[("stiffness_N_per_mm", 1.0, "N/mm"), ("stiffness_N_per_m", 1e3, "N/m")],
            Stage::Damping => &[("damping_N_s_per_m", 1e3, "N·s/m"), ("damping_mN_s_per_m", 1e6, "mN·s/m")],
            Stage::Ratio => &[("ratio_x100", 100.0, "r × 100"), ("ratio_x10000", 1e4, "r × 10000")],
        };
        let quantity = match stage {
            Stage::Stiffness | Stage::Design => "stiffness",
            Stage::Damping => "damping",
            Stage::Ratio => "ratio",
        };
        let distinct = |f: f64| {
            let mut v: Vec<i64> = values.iter().map(|x| (x * f).round() as i64).collect();
            v.sort_unstable();
            v.windows(2).all(|w| w[0] != w[1])
        };
        let &(timeline, factor, unit) = candidates.iter().find(|c| distinct(c.1)).unwrap_or(candidates.last().expect("candidates"));
        Axis { timeline, factor, unit, quantity }
    }

    fn x(&self, value: f64) -> i64 {
        (value * self.factor).round() as i64
    }
}

/// Titles of the index plots.
const INDEX_TITLES: [&str; 7] = [
    "Index1 · RMS sprung acc., empty [m/s²]",
    "Index2 · RMS sprung acc., full [m/s²]",
    "Index3 · RMS tire load coeff., empty [–]",
    "Index4 · min. deformation, empty [mm]",
    "Index5 · max. deformation, full [mm]",
    "Index6 · RMS workspace, empty [mm]",
    "Index7 · RMS workspace, full [mm]",
];

/// One stage's tab, remembered for the blueprint.
struct StageTab {
    stage: Stage,
    title: String,
    views: Vec<Node>,
}

fn send_series_style(
    rec: &RecordingStream,
    p: &EntityPath,
    names: &[String],
    colors: &[Rgba],
    width: f32,
    marker: Option<(MarkerShape, f32)>,
) -> anyhow::Result<()> {
    rec.log_static(
        p.clone(),
        &SeriesLines::new().with_names(names.iter().cloned()).with_colors(colors.iter().copied()).with_widths(vec![width; names.len()]),
    )?;
    if let Some((shape, size)) = marker {
        send_points_style(rec, p, names, colors, shape, size)?;
    }
    Ok(())
}

fn send_points_style(
    rec: &RecordingStream,
    p: &EntityPath,
    names: &[String],
    colors: &[Rgba],
    shape: MarkerShape,
    size: f32,
) -> anyhow::Result<()> {
    rec.log_static(
        p.clone(),
        &SeriesPoints::new()
            .with_names(names.iter().cloned())
            .with_colors(colors.iter().copied())
            .with_markers(vec![shape; names.len()])
            .with_marker_sizes(vec![size; names.len()]),
    )?;
    Ok(())
}

/// Scalars of `rows.len()` rows with `width` series each (row-major) on the sweep timelines.
fn send_sweep_rows(rec: &RecordingStream, p: &EntityPath, axis: &Axis, xs: &[i64], values: Vec<f64>, width: usize) -> anyhow::Result<()> {
    debug_assert_eq!(values.len(), xs.len() * width);
    rec.send_columns(
        p.clone(),
        [TimeColumn::new_sequence(SWEEP_TIMELINE, xs.to_vec()), TimeColumn::new_sequence(axis.timeline, xs.to_vec())],
        Scalars::new(values).columns(std::iter::repeat_n(width, xs.len()))?,
    )?;
    Ok(())
}

/// The chosen point as markers (one per series), with NaN rows at the ends of the view's x
/// range: the viewer numbers the x axis from the first row it plots, so the ticks fall on
/// round numbers.
fn send_chosen(
    rec: &RecordingStream,
    p: &EntityPath,
    axis: &Axis,
    xr: (i64, i64),
    x: i64,
    values: Vec<f64>,
    name: &str,
) -> anyhow::Result<()> {
    let n = values.len();
    let mut rows = vec![f64::NAN; n];
    rows.extend(values);
    rows.extend(vec![f64::NAN; n]);
    send_sweep_rows(rec, p, axis, &[xr.0, x, xr.1], rows, n)?;
    send_points_style(rec, p, &vec![name.to_string(); n], &vec![CHOSEN_COLOR; n], MarkerShape::Diamond, 6.0)
}

/// An x range around `xs` that starts and ends on round numbers (half a power of ten of the
/// span), with some room at either end.
fn nice_range(xs: &[i64]) -> (i64, i64) {
    let (mut lo, mut hi) = (*xs.iter().min().unwrap_or(&0) as f64, *xs.iter().max().unwrap_or(&0) as f64);
    let positive = lo >= 0.0;
    if hi <= lo {
        // One point (a single design): ±10 % around it.
        let half = (lo.abs() * 0.1).max(1.0);
        (lo, hi) = (lo - half, hi + half);
    }
    let span = hi - lo;
    let step = (10f64.powf(span.log10().floor()) / 2.0).max(1.0);
    let pad = span * 0.03;
    let low = ((lo - pad) / step).floor() as i64 * step as i64;
    let high = ((hi + pad) / step).ceil() as i64 * step as i64;
    (if positive { low.max(0) } else { low }, high)
}

/// The pieces of one sweep plot: the curves (for the legend placement) and how many names.
#[derive(Default)]
struct PlotData {
    series: Vec<Vec<(f64, f64)>>,
    /// Legend lines.
    names: Vec<String>,
}

impl PlotData {
    fn name(&mut self, n: &str) {
        if !self.names.iter().any(|m| m == n) {
            self.names.push(n.to_string());
        }
    }

    fn fit(&self, x: (f64, f64)) -> (bpc::Corner2D, usize) {
        legend_fit(&self.series, x, self.names.len(), self.names.iter().map(|n| n.chars().count()).max().unwrap_or(0))
    }
}

/// Plots of one kind: the legend is shown once, in the plot and corner where it hides least.
fn place_legend(plots: Vec<(String, String, EntityPath, PlotData)>, xr: (i64, i64)) -> Vec<ViewNode> {
    let fits: Vec<(bpc::Corner2D, usize)> = plots.iter().map(|p| p.3.fit((xr.0 as f64, xr.1 as f64))).collect();
    let best = (0..fits.len()).min_by_key(|&i| fits[i].1).unwrap_or(0);
    plots.into_iter().enumerate().map(|(i, (key, title, origin, _))| ViewNode::plot(key, title, origin, xr, fits[i].0, i == best)).collect()
}

impl RerunSink {
    fn write_stage(&mut self, scenario: &Scenario, st: &StageResult) -> anyhow::Result<()> {
        let rec = &self.sweeps;
        let stage = st.stage;
        let sname = stage.as_str();
        let values: Vec<f64> = st.points.iter().map(|p| p.value).collect();
        let axis = Axis::for_stage(stage, &values);
        let xs: Vec<i64> = values.iter().map(|&v| axis.x(v)).collect();
        let xr = nice_range(&xs);
        let xrf = (xr.0 as f64, xr.1 as f64);
        let n_sp = scenario.speeds_kmh.len();
        let n_seeds = scenario.seeds.len();
        let chosen = &st.points[st.chosen];
        let x_chosen = axis.x(chosen.value);
        let chosen_name = "chosen".to_string();
        // One series per speed and seed (the order of the cells): colour by speed, a lighter
        // colour and another marker for each further seed.
        let n_series = n_sp * n_seeds;
        let mut speed_names = Vec::new();
        let mut speed_colors = Vec::new();
        let mut speed_markers = Vec::new();
        for (si, v) in scenario.speeds_kmh.iter().enumerate() {
            for (ei, seed) in scenario.seeds.iter().enumerate() {
                speed_names.push(if n_seeds > 1 { format!("{v} km/h · seed {seed}") } else { format!("{v} km/h") });
                speed_colors.push(lighten(speed_color(si, n_sp), 0.55 * ei as f64 / n_seeds as f64));
                speed_markers.push(SEED_MARKERS[ei % SEED_MARKERS.len()]);
            }
        }
        // One design: every point is the choice, so no bar and no marker, and larger points.
        let single = stage == Stage::Design;
        let feasible_name = if st.ranges.is_empty() || single { None } else { Some("feasible".to_string()) };
        let marker = if single { 6.0 } else { 2.5 };

        // values[point][series][index], engineering units; a diverged cell is NaN (a gap).
        let table: Vec<Vec<[f64; 7]>> = st
            .points
            .iter()
            .map(|p| p.cells.iter().map(|c| if c.diverged { [f64::NAN; 7] } else { engineering_units(&c.indexes) }).collect())
            .collect();

        let mut index_plots = Vec::new();
        let travel_mm = scenario.travel_limit_m * 1e3;
        for j in 0..7 {
            let title = match j {
                2 => match scenario.tire_load_cap {
                    Some(c) => format!("{} · < {c}", INDEX_TITLES[j]),
                    None => INDEX_TITLES[j].to_string(),
                },
                3 => format!("{} · < 0", INDEX_TITLES[j]),
                4 => format!("{} · > −{travel_mm}", INDEX_TITLES[j]),
                _ => INDEX_TITLES[j].to_string(),
            };
            let base = format!("index{}", j + 1);
            let mut plot = PlotData::default();
            // Curves, one per speed and seed.
            let p = path(&[sname, &base, "speeds"]);
            let flat: Vec<f64> = table.iter().flat_map(|row| row.iter().map(move |v| v[j])).collect();
            send_sweep_rows(rec, &p, &axis, &xs, flat, n_series)?;
            send_series_style(rec, &p, &speed_names, &speed_colors, 1.5, None)?;
            rec.log_static(
                p.clone(),
                &SeriesPoints::new()
                    .with_names(speed_names.clone())
                    .with_colors(speed_colors.clone())
                    .with_markers(speed_markers.clone())
                    .with_marker_sizes(vec![marker; n_series]),
            )?;
            for si in 0..n_series {
                plot.series.push(xs.iter().zip(&table).map(|(&x, row)| (x as f64, row[si][j])).collect());
            }
            speed_names.iter().for_each(|n| plot.name(n));
            // The limit.
            let limit = match j {
                2 => scenario.tire_load_cap.map(|c| (c, format!("cap {c} (Index3)"))),
                3 => Some((0.0, "limit 0 mm (tops out)".to_string())),
                4 => Some((-travel_mm, format!("limit −{travel_mm} mm (bump stop)"))),
                _ => None,
            };
            if let Some((y, name)) = limit {
                let p = path(&[sname, &base, "limit"]);
                send_sweep_rows(rec, &p, &axis, &[xr.0, xr.1], vec![y, y], 1)?;
                send_series_style(rec, &p, &[name.clone()], &[LIMIT_COLOR], 2.0, None)?;
                plot.series.push(vec![(xrf.0, y), (xrf.1, y)]);
                plot.name(&name);
            }
            // Feasible ranges as a bar under the curves, the choice as markers.
            self.send_feasible(&[sname, &base], &axis, st, feasible_name.as_deref(), &mut plot)?;
            let p = path(&[sname, &base, "chosen"]);
            if !single {
                send_chosen(rec, &p, &axis, xr, x_chosen, table[st.chosen].iter().map(|v| v[j]).collect(), &chosen_name)?;
                plot.name(&chosen_name);
            }
            index_plots.push((format!("sweeps/{sname}/{base}"), title, path(&[sname, &base]), plot));
        }

        // Partial and modal frequencies and damping ratios, empty and full.
        let summaries: Vec<[crate::vehicle::FrequencySummary; 2]> =
            st.points.iter().map(|p| p.frequency().loads).collect();
        // Empty and full share a name (one legend line per kind); empty is lighter, with circles.
        let kinds = ["partial", "body mode", "wheel-hop mode"];
        let mut mode_plots = Vec::new();
        let base_colors: [Rgba; 3] = [[66, 133, 244, 255], [250, 190, 20, 255], [60, 200, 110, 255]];
        let mut names = Vec::new();
        let mut colors = Vec::new();
        for (k, kind) in kinds.iter().enumerate() {
            for load in Load::BOTH {
                names.push(kind.to_string());
                colors.push(if load == Load::Empty { lighten(base_colors[k], 0.55) } else { base_colors[k] });
            }
        }
        let pick = |s: &[crate::vehicle::FrequencySummary; 2], freq: bool| -> [f64; 6] {
            let mut o = [0.0; 6];
            for (li, f) in s.iter().enumerate() {
                let v = if freq {
                    [f.partial_frequency_hz, f.modes.body.frequency_hz, f.modes.wheel_hop.frequency_hz]
                } else {
                    [f.partial_damping_ratio, f.modes.body.damping_ratio, f.modes.wheel_hop.damping_ratio]
                };
                for k in 0..3 {
                    o[2 * k + li] = v[k];
                }
            }
            o
        };
        // (entity, title, frequencies or damping ratios, which of the six series)
        let mode_views: [(&str, &str, bool, std::ops::Range<usize>); 3] = [
            ("frequency", "Partial & body-mode frequency [Hz]", true, 0..4),
            ("wheel_hop", "Wheel-hop frequency [Hz]", true, 4..6),
            ("damping_ratio", "Damping ratios [–] · light ○ empty, dark □ full", false, 0..6),
        ];
        for (key, title, freq, sel) in mode_views {
            let mut plot = PlotData::default();
            let p = path(&[sname, key, "modes"]);
            let rows: Vec<Vec<f64>> = summaries.iter().map(|s| pick(s, freq)[sel.clone()].to_vec()).collect();
            let n = sel.len();
            send_sweep_rows(rec, &p, &axis, &xs, rows.iter().flatten().copied().collect(), n)?;
            rec.log_static(
                p.clone(),
                &SeriesLines::new()
                    .with_names(names[sel.clone()].to_vec())
                    .with_colors(colors[sel.clone()].to_vec())
                    .with_widths(vec![1.5; n]),
            )?;
            rec.log_static(
                p.clone(),
                &SeriesPoints::new()
                    .with_names(names[sel.clone()].to_vec())
                    .with_colors(colors[sel.clone()].to_vec())
                    .with_markers([MarkerShape::Circle, MarkerShape::Square].repeat(n / 2))
                    .with_marker_sizes(vec![marker; n]),
            )?;
            for k in 0..n {
                plot.series.push(xs.iter().zip(&rows).map(|(&x, r)| (x as f64, r[k])).collect());
            }
            names[sel.clone()].iter().for_each(|n| plot.name(n));
            self.send_feasible(&[sname, key], &axis, st, feasible_name.as_deref(), &mut plot)?;
            let p = path(&[sname, key, "chosen"]);
            if !single {
                send_chosen(rec, &p, &axis, xr, x_chosen, rows[st.chosen].clone(), &chosen_name)?;
                plot.name(&chosen_name);
            }
            mode_plots.push((format!("sweeps/{sname}/{key}"), title.to_string(), path(&[sname, key]), plot));
        }
        let mut views: Vec<Node> = place_legend(index_plots, xr).into_iter().map(Node::View).collect();
        // The legend of the modes goes with the damping ratios (the only plot with all three).
        let mut modes = mode_plots.into_iter().map(|(key, title, origin, plot)| {
            let fit = plot.fit(xrf);
            (ViewNode::plot(key.clone(), title.clone(), origin.clone(), xr, fit.0, key.ends_with("damping_ratio")), key)
        });
        let (freq_view, _) = modes.next().expect("three mode plots");
        let (hop_view, _) = modes.next().expect("three mode plots");
        let (zeta_view, _) = modes.next().expect("three mode plots");
        views.push(Node::vertical(
            format!("sweeps/{sname}/frequencies"),
            "Frequencies",
            vec![Node::View(freq_view), Node::View(hop_view)],
            vec![3.0, 2.0],
        ));
        views.push(Node::View(zeta_view));

        let number = self.tabs.len() + 1;
        rec.log_static(path(&[sname, "about"]), &TextDocument::from_markdown(stage_header(scenario, st, number)))?;
        let title = match stage {
            Stage::Design => format!("Design · x: {} [{}]", axis.quantity, axis.unit),
            _ => format!("{number} · {} · x: {} [{}]", capitalise(sname), axis.quantity, axis.unit),
        };
        self.tabs.push(StageTab { stage, title, views });
        Ok(())
    }

    /// The feasible ranges of a stage as a thick bar just below the plotted curves.
    fn send_feasible(&self, base: &[&str], axis: &Axis, st: &StageResult, name: Option<&str>, plot: &mut PlotData) -> anyhow::Result<()> {
        let Some(name) = name else { return Ok(()) };
        let ys: Vec<f64> = plot.series.iter().flatten().map(|p| p.1).filter(|y| y.is_finite()).collect();
        let (lo, hi) = ys.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| (a.min(y), b.max(y)));
        if !lo.is_finite() {
            return Ok(());
        }
        let span = if hi > lo { hi - lo } else { lo.abs().max(1.0) * 0.2 };
        let y = lo - 0.06 * span;
        let mut xs = Vec::new();
        let mut vs = Vec::new();
        for (i, r) in st.ranges.iter().enumerate() {
            let (a, b) = (axis.x(r.low), axis.x(r.high));
            if i > 0 {
                // A gap between ranges.
                xs.push((xs.last().copied().unwrap_or(a) + a) / 2);
                vs.push(f64::NAN);
            }
            xs.push(a);
            vs.push(y);
            xs.push(b.max(a));
            vs.push(y);
        }
        let p = path(&[base, &["feasible"]].concat());
        send_sweep_rows(&self.sweeps, &p, axis, &xs, vs, 1)?;
        send_series_style(&self.sweeps, &p, &[name.to_string()], &[FEASIBLE_COLOR], 7.0, Some((MarkerShape::Square, 4.0)))?;
        let mut bar = Vec::new();
        for (x, v) in xs.iter().zip(st.ranges.iter().flat_map(|_| [y, y])) {
            bar.push((*x as f64, v));
        }
        plot.series.push(bar);
        plot.name(name);
        Ok(())
    }

    /// The `Design` tab: transmissibility of the chosen (and the initial) design and a summary.
    fn write_design(&mut self, scenario: &Scenario, outcome: &Outcome) -> anyhow::Result<()> {
        let rec = &self.sweeps;
        let fs: Vec<f64> =
            (0..TRANSMISSIBILITY_POINTS).map(|i| 0.1 * 300f64.powf(i as f64 / (TRANSMISSIBILITY_POINTS - 1) as f64)).collect();
        // A first row at 0 Hz (NaN) so the axis numbers from 0.
        let fs: Vec<f64> = std::iter::once(0.0).chain(fs).collect();
        let xs: Vec<i64> = fs.iter().map(|f| (f * 1e3).round() as i64).collect();
        let mut designs = vec![("chosen", outcome.design, CHOSEN_RUN_COLOR)];
        if matches!(scenario.plan, Plan::Matching { .. }) {
            designs.push((
                "initial",
                Suspension::symmetric(scenario.initial.stiffness_n_per_m, scenario.initial.damping_ns_per_m),
                START_COLOR,
            ));
        }
        let mut names = Vec::new();
        let mut colors = Vec::new();
        for (label, _, c) in &designs {
            for load in Load::BOTH {
                names.push(format!("{label}, {}", load.as_str()));
                colors.push(if load == Load::Empty { lighten(*c, 0.5) } else { *c });
            }
        }
        let quantities: [(&str, &str, fn(&crate::vehicle::Transmissibility) -> f64); 3] = [
            ("body_acceleration", "|sprung acceleration / road| [1/s²]", |t| t.sprung_acceleration_per_m),
            ("deflection", "|suspension deflection / road| [–]", |t| t.deflection),
            ("tire_load", "|tire load coefficient / road| [1/m]", |t| t.tire_load_coefficient_per_m),
        ];
        let xr = (0i64, 30_000i64);
        let freq_axis = Axis { timeline: "frequency_mHz", factor: 1e3, unit: "mHz", quantity: "frequency" };
        let mut views = Vec::new();
        for (key, title, get) in quantities {
            let p = path(&["chosen", "transmissibility", key]);
            let n = designs.len() * 2;
            let mut rows = vec![0.0; xs.len() * n];
            let mut plot = PlotData::default();
            for (di, (_, d, _)) in designs.iter().enumerate() {
                for (li, load) in Load::BOTH.iter().enumerate() {
                    let corner = LinearCorner::new(&scenario.vehicle, d, *load);
                    let mut s = Vec::new();
                    for (i, &f) in fs.iter().enumerate() {
                        let v = if f > 0.0 { get(&corner.transmissibility(f)) } else { f64::NAN };
                        rows[i * n + di * 2 + li] = v;
                        s.push((xs[i] as f64, v));
                    }
                    plot.series.push(s);
                }
            }
            send_sweep_rows(rec, &p, &freq_axis, &xs, rows, n)?;
            send_series_style(rec, &p, &names, &colors, 1.8, None)?;
            names.iter().for_each(|n| plot.name(n));
            let corner = plot.fit((xr.0 as f64, xr.1 as f64)).0;
            views.push(Node::View(ViewNode::plot(
                format!("sweeps/chosen/{key}"),
                format!("Transmissibility {title} · x: frequency [mHz]"),
                p,
                xr,
                corner,
                true,
            )));
        }
        rec.log_static(path(&["chosen", "summary"]), &TextDocument::from_markdown(summary_markdown(scenario, outcome)))?;
        views.push(Node::View(Node::view("sweeps/chosen/summary".into(), "TextDocument", "Summary", path(&["chosen", "summary"]))));
        self.design_tab = Some(Node::grid("sweeps/chosen".into(), "Chosen design", views, 2));
        Ok(())
    }
}

/// The line above a stage's plots: what is fixed, the choice, the feasible range and its edges.
fn stage_header(s: &Scenario, st: &StageResult, number: usize) -> String {
    let p0 = &st.points[0].suspension;
    let fixed = match st.stage {
        Stage::Stiffness => format!("damping {:.2} N·s/mm", p0.equivalent_damping_ns_per_m() / 1e3),
        Stage::Damping => format!("stiffness {:.1} N/mm", p0.stiffness_n_per_m / 1e3),
        Stage::Ratio => format!(
            "stiffness {:.1} N/mm, damping {:.2} N·s/mm (geometric mean)",
            p0.stiffness_n_per_m / 1e3,
            (p0.tension_damping_ns_per_m * p0.compression_damping_ns_per_m).sqrt() / 1e3
        ),
        Stage::Design => "one design".into(),
    };
    let c = &st.points[st.chosen];
    let chosen = match st.stage {
        Stage::Ratio => format!(
            "{} ({:.2} / {:.2} N·s/mm)",
            value_label(st.stage, &c.suspension),
            c.suspension.tension_damping_ns_per_m / 1e3,
            c.suspension.compression_damping_ns_per_m / 1e3
        ),
        _ => value_label(st.stage, &c.suspension),
    };
    let feasible = if st.ranges.is_empty() {
        format!("**no feasible point** (the least violating is marked; binding: {})", st.binding.map_or("-", |l| l.describe()))
    } else {
        let edges: Vec<String> = st.ranges.iter().map(|r| format!("{} – {}", limit_name(r.low_limit), limit_name(r.high_limit))).collect();
        format!("feasible **{}** (green bar; edges: {})", ranges_text(st.stage, &st.ranges), edges.join("; "))
    };
    let seeds = if s.seeds.len() > 1 {
        format!(" One curve per speed and seed ({} seeds: lighter colours and other markers).", s.seeds.len())
    } else {
        String::new()
    };
    if st.stage == Stage::Design {
        let d = &c.suspension;
        let verdict = if c.feasible {
            "meets every limit at every speed and seed".to_string()
        } else {
            format!("**violates {}**", st.binding.map_or("a limit", |l| l.describe()))
        };
        return format!(
            "**Design** {:.1} N/mm, tension {:.2} / compression {:.2} N·s/mm: {verdict}. One point per speed.{seeds}",
            d.stiffness_n_per_m / 1e3,
            d.tension_damping_ns_per_m / 1e3,
            d.compression_damping_ns_per_m / 1e3
        );
    }
    let stage = if st.stage == Stage::Design { "Design".to_string() } else { format!("Stage {number} · {}", st.stage.as_str()) };
    format!("**{stage}** at {fixed}: chosen **{chosen}** ◆ — {feasible}.{seeds}")
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    c.next().map(|f| f.to_uppercase().collect::<String>() + c.as_str()).unwrap_or_default()
}

fn limit_name(l: Option<crate::model::Limit>) -> &'static str {
    match l {
        Some(crate::model::Limit::Index4TopOut) => "Index4 (tops out)",
        Some(crate::model::Limit::Index5BumpStop) => "Index5 (bump stop)",
        Some(crate::model::Limit::Index3TireLoad) => "Index3 (tire load cap)",
        Some(l) => l.short_name(),
        None => "grid end",
    }
}

fn summary_markdown(s: &Scenario, o: &Outcome) -> String {
    let v = &s.vehicle;
    let d = &o.design;
    let mut m = format!("# {}\n\n{}\n\n", s.name, s.description);
    m += &format!(
        "**Chosen design:** stiffness **{:.1} N/mm**, damping tension **{:.2} N·s/mm**, compression **{:.2} N·s/mm** \
         (ratio {:.2}).\n\n",
        d.stiffness_n_per_m / 1e3,
        d.tension_damping_ns_per_m / 1e3,
        d.compression_damping_ns_per_m / 1e3,
        d.ratio()
    );
    m += "| stage | chosen | feasible (all speeds and seeds) | edges bound by |\n|---|---|---|---|\n";
    for st in &o.stages {
        let edges: Vec<String> = st.ranges.iter().map(|r| format!("{} / {}", limit_name(r.low_limit), limit_name(r.high_limit))).collect();
        let feasible = if st.stage == Stage::Design {
            if st.points[st.chosen].feasible {
                "meets every limit".into()
            } else {
                format!("violates {}", st.binding.map_or("a limit", |l| l.describe()))
            }
        } else if st.ranges.is_empty() {
            format!("none — least violating point; binding: {}", st.binding.map_or("-", |l| l.describe()))
        } else {
            ranges_text(st.stage, &st.ranges)
        };
        let edges = if st.stage == Stage::Design { vec![] } else { edges };
        m += &format!(
            "| {} | {} | {} | {} |\n",
            st.stage.as_str(),
            value_label(st.stage, &st.points[st.chosen].suspension),
            feasible,
            if edges.is_empty() { "-".into() } else { edges.join("; ") }
        );
    }
    m += &format!(
        "\n**Vehicle corner:** sprung mass {} kg empty, {} kg full; unsprung {} kg; tire {} N/mm, {} N·s/mm. \
         Travel limit {} mm{}.\n\n",
        v.sprung_mass_empty_kg,
        v.sprung_mass_full_kg,
        v.unsprung_mass_kg,
        v.tire_stiffness_n_per_m / 1e3,
        v.tire_damping_ns_per_m / 1e3,
        s.travel_limit_m * 1e3,
        s.tire_load_cap.map(|c| format!(", Index3 cap {c}")).unwrap_or_default()
    );
    m += &format!(
        "**Initial selection:** k0 = {:.1} N/mm, c0 = {:.2} N·s/mm ({} Hz, ζ = {} at full load).\n\n",
        s.initial.stiffness_n_per_m / 1e3,
        s.initial.damping_ns_per_m / 1e3,
        s.initial.full_load_frequency_hz,
        s.initial.damping_ratio
    );
    m += &format!(
        "**Road:** {}, {} s at {} km/h; seeds {:?}; dt {} s.\n\n",
        s.road.name(),
        s.sim.duration_s,
        s.speeds_kmh.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", "),
        s.seeds,
        s.sim.dt_s
    );
    m += "**Reading the plots.** The x axis of every stage tab is the `sweep` timeline, in the unit named in the \
          tab title (stiffness N/mm, damping N·s/m, ratio × 100, frequency mHz); each stage also has its own \
          timeline of that name. One curve per speed";
    if s.seeds.len() > 1 {
        m += &format!(" and seed ({} seeds: lighter colours and other markers for later seeds)", s.seeds.len());
    }
    m += ". Red lines are limits, the green bar under the curves is the feasible range, white diamonds the \
          chosen point. Frequencies and damping ratios are from the linear model with the arithmetic mean of \
          tension and compression damping; an overdamped mode shows a damping ratio ≥ 1. The transmissibility \
          is from road displacement, for the chosen design (orange) and the initial selection (blue), full \
          load in the stronger colour.\n\n";
    m += &format!("suspviz {VERSION}\n");
    m
}

// ---------------------------------------------------------------------------------------------
// Time series and replay

/// The four signal plots of a traced run: key, title, unit label.
const SIGNALS: [(&str, &str); 4] = [
    ("displacement", "displacement: road, sprung, unsprung [mm]"),
    ("acceleration", "sprung acceleration [m/s²]"),
    ("deformation", "suspension deformation [mm]"),
    ("tire_load", "tire dynamic load coefficient [–]"),
];

/// Geometry of the replayed quarter car, m (y up; the 2D view's y points down, so it is
/// negated when logged).
mod car {
    pub const ROW_PITCH: f32 = 2.0;
    /// Extra space between the empty rows and the full rows (they are shown in separate views).
    pub const LOAD_GAP: f32 = 4.0;
    /// Height of a row's road line in the 2D view (y down).
    pub fn row_y(slot: usize) -> f32 {
        slot as f32 * ROW_PITCH + if slot >= 2 { LOAD_GAP } else { 0.0 }
    }
    /// Height of the labels above the road.
    pub const LABEL: f32 = BODY + BODY_HALF[1] + 0.42;
    pub const WHEEL_R: f32 = 0.22;
    pub const AXLE_HALF: [f32; 2] = [0.30, 0.07];
    pub const SPRING_REST: f32 = 0.45;
    pub const BODY_HALF: [f32; 2] = [0.55, 0.14];
    pub const SPRING_X: f32 = -0.22;
    pub const DAMPER_X: f32 = 0.22;
    /// Lengths of the damper cylinder (hanging from the body) and rod (standing on the axle).
    pub const CYLINDER: f32 = 0.30;
    pub const ROD: f32 = 0.36;
    /// Height of the axle top (spring seat) above the road at rest.
    pub const SEAT: f32 = WHEEL_R + AXLE_HALF[1];
    /// Height of the body centre above the road at rest.
    pub const BODY: f32 = SEAT + SPRING_REST + BODY_HALF[1];
    pub const VIEW_HALF_WIDTH: f32 = 1.5;
    /// The largest exaggerated displacement drawn, m.
    pub const MAX_DRAWN: f64 = 0.28;
}

/// Traced runs of one `TraceGroup` while its blocks arrive.
struct Group {
    stage: Stage,
    speed_kmh: f64,
    seed: u64,
    runs: Vec<TraceRun>,
    last_t: f64,
    /// This group logs the road of its speed and seed (the first group that has it).
    logs_road: bool,
    road_t: Vec<f64>,
    road_z: Vec<f64>,
    frame_t: Vec<f64>,
    /// Per run: (zs, zu) at each frame, m.
    frames: Vec<Vec<(f64, f64)>>,
    next_frame: f64,
}

impl Group {
    fn same(&self, g: &TraceGroup) -> bool {
        g.runs.first().is_some_and(|r| r.stage == self.stage)
            && g.speed_kmh == self.speed_kmh
            && g.seed == self.seed
            && g.runs.len() == self.runs.len()
            && g.runs.iter().zip(&self.runs).all(|(a, b)| a.point == b.point && a.load == b.load)
            && g.block.t_s.first().is_some_and(|&t| t > self.last_t)
    }
}

/// Where a run's series go: every traced run of a load in a group shares the entity; with
/// `--timeseries all` (runs without a role) the group's point range names a sub-entity.
fn run_leaf(runs: &[TraceRun]) -> Option<String> {
    if runs.iter().all(|r| !r.role.as_str().is_empty()) {
        None
    } else {
        let lo = runs.iter().map(|r| r.point).min().unwrap_or(0);
        let hi = runs.iter().map(|r| r.point).max().unwrap_or(0);
        Some(format!("p{lo:02}-{hi:02}"))
    }
}

fn role_label(r: &TraceRun) -> String {
    let role = match r.role.as_str() {
        "start+chosen" => "start = chosen".to_string(),
        "" => format!("point {}", r.point),
        other => other.to_string(),
    };
    if r.stage == Stage::Design {
        let s = &r.suspension;
        format!(
            "design ({:.0} N/mm, {:.2} / {:.2} N·s/mm)",
            s.stiffness_n_per_m / 1e3,
            s.tension_damping_ns_per_m / 1e3,
            s.compression_damping_ns_per_m / 1e3
        )
    } else {
        format!("{role} ({})", value_label(r.stage, &r.suspension))
    }
}

fn role_color(r: &TraceRun, i: usize, n: usize) -> Rgba {
    match r.role.as_str() {
        "start" => START_COLOR,
        "chosen" | "start+chosen" => CHOSEN_RUN_COLOR,
        _ => speed_color(i, n),
    }
}

struct Ts {
    rec: RecordingStream,
    n_seeds: usize,
    duration_s: f64,
    roads_done: HashSet<(u64, u64)>,
    group: Option<Group>,
}

impl Ts {
    fn create(dir: &Path, scenario: &Scenario, id: &str, viewer: Option<&ViewerUri>) -> anyhow::Result<Self> {
        let rec = open(dir, "timeseries.rrd", TIMESERIES_APP, &format!("{id}-timeseries"), scenario, viewer)?;
        let t = [0.0, scenario.sim.duration_s];
        let travel_mm = scenario.travel_limit_m * 1e3;
        for (key, value, name) in [
            ("top_out", 0.0, "limit 0 mm (tops out)".to_string()),
            ("bump_stop", -travel_mm, format!("limit −{travel_mm} mm (bump stop)")),
            ("lift_off", 1.0, "limit 1 (tire leaves the ground)".to_string()),
        ] {
            let p = path(&["timeseries", "limits", key]);
            rec.send_columns(
                p.clone(),
                [TimeColumn::new_duration_secs(TIME_TIMELINE, t)],
                Scalars::new([value, value]).columns_of_unit_batches()?,
            )?;
            send_series_style(&rec, &p, &[name], &[LIMIT_COLOR], 1.5, None)?;
        }
        Ok(Self { rec, n_seeds: scenario.seeds.len(), duration_s: scenario.sim.duration_s, roads_done: HashSet::new(), group: None })
    }

    fn trace(&mut self, g: &TraceGroup) -> anyhow::Result<()> {
        let b = g.block;
        if b.t_s.is_empty() || g.runs.is_empty() {
            return Ok(());
        }
        if !self.group.as_ref().is_some_and(|cur| cur.same(g)) {
            self.flush()?;
            self.start_group(g)?;
        }
        let n_seeds = self.n_seeds;
        let grp = self.group.as_mut().expect("started");
        let stage = grp.stage.as_str();
        let tag = speed_tag(g.speed_kmh, g.seed, n_seeds);
        let time = || [TimeColumn::new_duration_secs(TIME_TIMELINE, b.t_s.clone())];
        let n = b.t_s.len();
        for load in Load::BOTH {
            let idx: Vec<usize> = (0..g.runs.len()).filter(|&i| g.runs[i].load == load).collect();
            if idx.is_empty() {
                continue;
            }
            let leaf = run_leaf(&idx.iter().map(|&i| g.runs[i]).collect::<Vec<_>>());
            for (key, _) in SIGNALS {
                let mut parts = vec!["timeseries", stage, tag.as_str(), load.as_str(), key];
                if let Some(l) = &leaf {
                    parts.push(l);
                }
                let p = path(&parts);
                let per_run = if key == "displacement" { 2 } else { 1 };
                let mut flat = Vec::with_capacity(n * idx.len() * per_run);
                for j in 0..n {
                    for &i in &idx {
                        let r = &b.runs[i];
                        match key {
                            "displacement" => {
                                flat.push(quantise(r.sprung_m[j] * 1e3, MM_BITS));
                                flat.push(quantise(r.unsprung_m[j] * 1e3, MM_BITS));
                            }
                            "acceleration" => flat.push(quantise(r.sprung_acceleration_m_s2[j], ACCELERATION_BITS)),
                            "deformation" => flat.push(quantise(r.deformation_m[j] * 1e3, MM_BITS)),
                            _ => flat.push(quantise(r.tire_load_coefficient[j], COEFFICIENT_BITS)),
                        }
                    }
                }
                self.rec.send_columns(p, time(), Scalars::new(flat).columns(std::iter::repeat_n(idx.len() * per_run, n))?)?;
            }
        }
        if grp.logs_road {
            let p = path(&["timeseries", "road", tag.as_str()]);
            self.rec.send_columns(
                p,
                time(),
                Scalars::new(b.road_m.iter().map(|z| quantise(z * 1e3, MM_BITS)).collect::<Vec<_>>()).columns_of_unit_batches()?,
            )?;
        }
        // Replay buffers.
        grp.road_t.extend_from_slice(&b.t_s);
        grp.road_z.extend_from_slice(&b.road_m);
        for j in 0..n {
            if b.t_s[j] + 1e-9 >= grp.next_frame {
                grp.frame_t.push(b.t_s[j]);
                for (f, r) in grp.frames.iter_mut().zip(&b.runs) {
                    f.push((r.sprung_m[j], r.unsprung_m[j]));
                }
                while grp.next_frame <= b.t_s[j] + 1e-9 {
                    grp.next_frame += FRAME_DT_S;
                }
            }
        }
        grp.last_t = *b.t_s.last().expect("not empty");
        Ok(())
    }

    fn start_group(&mut self, g: &TraceGroup) -> anyhow::Result<()> {
        let stage = g.runs[0].stage;
        let key = (g.speed_kmh.to_bits(), g.seed);
        let logs_road = self.roads_done.insert(key);
        let tag = speed_tag(g.speed_kmh, g.seed, self.n_seeds);
        // Styles of the group's entities.
        for load in Load::BOTH {
            let idx: Vec<usize> = (0..g.runs.len()).filter(|&i| g.runs[i].load == load).collect();
            if idx.is_empty() {
                continue;
            }
            let runs: Vec<TraceRun> = idx.iter().map(|&i| g.runs[i]).collect();
            let leaf = run_leaf(&runs);
            let labels: Vec<String> = runs.iter().map(role_label).collect();
            let colors: Vec<Rgba> = runs.iter().enumerate().map(|(i, r)| role_color(r, i, runs.len())).collect();
            for (key, _) in SIGNALS {
                let mut parts = vec!["timeseries", stage.as_str(), tag.as_str(), load.as_str(), key];
                if let Some(l) = &leaf {
                    parts.push(l);
                }
                let p = path(&parts);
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
                } else {
                    send_series_style(&self.rec, &p, &labels, &colors, 1.2, None)?;
                }
            }
        }
        if logs_road {
            let p = path(&["timeseries", "road", tag.as_str()]);
            send_series_style(&self.rec, &p, &[format!("road at {} km/h", g.speed_kmh)], &[ROAD_COLOR], 1.2, None)?;
        }
        self.group = Some(Group {
            stage,
            speed_kmh: g.speed_kmh,
            seed: g.seed,
            runs: g.runs.to_vec(),
            last_t: f64::NEG_INFINITY,
            logs_road,
            road_t: vec![0.0],
            road_z: vec![0.0],
            // Every run starts at rest in static equilibrium.
            frame_t: vec![0.0],
            frames: vec![vec![(0.0, 0.0)]; g.runs.len()],
            next_frame: FRAME_DT_S,
        });
        Ok(())
    }

    /// Writes the replay of the group whose blocks have all arrived.
    ///
    /// One set of entities per group holds four rows of cars (start and chosen, empty and
    /// full); the blueprint shows the empty rows in one 2D view and the full rows in another.
    /// Everything is drawn relative to a moving average of the road (a camera that follows the
    /// slow rise and fall of the road), so the exaggeration can make the suspension's motion
    /// visible.
    fn flush(&mut self) -> anyhow::Result<()> {
        let Some(grp) = self.group.take() else { return Ok(()) };
        // (run, slot): each slot once; a run that is both start and chosen fills both slots.
        let mut cars: Vec<(usize, usize)> = Vec::new();
        for (i, r) in grp.runs.iter().enumerate() {
            let slots: &[usize] = match r.role.as_str() {
                _ if r.stage == Stage::Design => &[0],
                "start" => &[0],
                "chosen" => &[1],
                "start+chosen" => &[0, 1],
                _ => &[],
            };
            for &s in slots {
                let slot = 2 * (r.load == Load::Full) as usize + s;
                if !cars.iter().any(|c| c.1 == slot) {
                    cars.push((i, slot));
                }
            }
        }
        cars.sort_by_key(|c| c.1);
        if cars.is_empty() {
            return Ok(());
        }
        let v = grp.speed_kmh / 3.6;
        let tag = speed_tag(grp.speed_kmh, grp.seed, self.n_seeds);
        let stage = grp.stage.as_str();

        // The camera's height: the road averaged over ±1 s (prefix sums over the road samples).
        let mut acc = vec![0.0; grp.road_z.len() + 1];
        for (k, z) in grp.road_z.iter().enumerate() {
            acc[k + 1] = acc[k] + z;
        }
        let level = |t: f64| -> f64 {
            let a = grp.road_t.partition_point(|&x| x < t - 1.0);
            let b = grp.road_t.partition_point(|&x| x <= t + 1.0);
            if b > a { (acc[b] - acc[a]) / (b - a) as f64 } else { 0.0 }
        };
        let frame_level: Vec<f64> = grp.frame_t.iter().map(|&t| level(t)).collect();
        let road_level: Vec<f64> = grp.road_t.iter().map(|&t| level(t)).collect();

        // Exaggeration: the largest motion about the camera, or deflection, drawn at most `MAX_DRAWN`.
        let mut peak = grp.road_z.iter().zip(&road_level).fold(0.0f64, |a, (z, l)| a.max((z - l).abs()));
        for &(i, _) in &cars {
            for (&(zs, zu), l) in grp.frames[i].iter().zip(&frame_level) {
                peak = peak.max((zs - l).abs()).max((zu - l).abs()).max((zs - zu).abs());
            }
        }
        let scale = nice_scale(car::MAX_DRAWN / peak.max(1e-6));

        // The road in road distance: a flat lead-in behind the start, then the samples no finer
        // than 2 cm and at most 20 000 points.
        let mut road = vec![(-4.0 * car::VIEW_HALF_WIDTH, 0.0f32), (0.0, 0.0)];
        let step = (grp.road_t.len() / 20_000).max(1);
        let mut last_x = 0.0;
        for (k, (&t, &z)) in grp.road_t.iter().zip(&grp.road_z).enumerate() {
            let x = v * t;
            if (k % step == 0 && x - last_x >= 0.02) || k + 1 == grp.road_t.len() {
                road.push((x as f32, (z * scale) as f32));
                last_x = x;
            }
        }
        let base = |leaf: &str| path(&["replay", stage, tag.as_str(), leaf]);
        let ui = Radius::new_ui_points;
        let rows: Vec<f32> = cars.iter().map(|c| car::row_y(c.1)).collect();
        let colors: Vec<Rgba> = cars.iter().map(|&(i, _)| role_color(&grp.runs[i], 0, 1)).collect();
        let label = |&(i, slot): &(usize, usize)| {
            let r = &grp.runs[i];
            let who = if r.role == Role::StartChosen && slot % 2 == 1 {
                format!("chosen = start ({})", value_label(r.stage, &r.suspension))
            } else {
                role_label(r)
            };
            format!("{who}, {}", r.load.as_str())
        };

        // Static shapes. Per car: body, axle, damper cylinder (on the body), damper rod (on the axle).
        let mut half = Vec::new();
        let mut part_colors = Vec::new();
        for c in &colors {
            half.extend([car::BODY_HALF, car::AXLE_HALF, [0.06, car::CYLINDER / 2.0], [0.012, car::ROD / 2.0]]);
            part_colors.extend([*c, lighten(*c, 0.4), *c, lighten(*c, 0.4)]);
        }
        self.rec.log_static(
            base("parts"),
            &Boxes2D::update_fields().with_half_sizes(half).with_colors(part_colors).with_radii([ui(1.5)]).with_draw_order(20.0),
        )?;
        self.rec.log_static(
            base("wheels"),
            &rerun::Points2D::update_fields().with_radii([car::WHEEL_R]).with_colors([[70, 70, 78, 255]]).with_draw_order(10.0),
        )?;
        self.rec.log_static(
            base("labels"),
            &rerun::Points2D::new(rows.iter().map(|y| (0.0, y - car::LABEL)))
                .with_radii([ui(0.5)])
                .with_colors(colors.clone())
                .with_labels(cars.iter().map(label))
                .with_show_labels(true),
        )?;
        let strips: Vec<Vec<[f32; 2]>> = rows.iter().map(|y0| road.iter().map(|&(x, z)| [x, y0 - z]).collect()).collect();
        self.rec
            .log_static(base("road"), &LineStrips2D::new(strips).with_colors([ROAD_COLOR]).with_radii([ui(1.5)]).with_draw_order(5.0))?;
        let zig: Vec<[f32; 2]> = [
            (0.0, 0.0),
            (0.0, 0.08),
            (-0.08, 0.14),
            (0.08, 0.26),
            (-0.08, 0.38),
            (0.08, 0.5),
            (-0.08, 0.62),
            (0.08, 0.74),
            (-0.08, 0.86),
            (0.0, 0.92),
            (0.0, 1.0),
        ]
        .iter()
        .map(|&(x, y)| [x, -y])
        .collect();
        for (k, c) in cars.iter().enumerate() {
            self.rec.log_static(
                base(&format!("spring{}", c.1)),
                &LineStrips2D::new([zig.clone()]).with_colors([colors[k]]).with_radii([ui(1.5)]).with_draw_order(15.0),
            )?;
        }

        // Motion, one row per frame for each moving entity (y down: up is negative).
        let nf = grp.frame_t.len();
        let time = || [TimeColumn::new_duration_secs(TIME_TIMELINE, grp.frame_t.clone())];
        let drawn = |f: usize, i: usize| {
            let (zs, zu) = grp.frames[i][f];
            (((zs - frame_level[f]) * scale) as f32, ((zu - frame_level[f]) * scale) as f32)
        };
        let mut centers = Vec::with_capacity(nf * cars.len() * 4);
        let mut wheels = Vec::with_capacity(nf * cars.len());
        for f in 0..nf {
            for (k, &(i, _)) in cars.iter().enumerate() {
                let (zs, zu) = drawn(f, i);
                let y0 = rows[k];
                let body = car::BODY + zs;
                let wheel = car::WHEEL_R + zu;
                centers.push([0.0, y0 - body]);
                centers.push([0.0, y0 - wheel]);
                centers.push([car::DAMPER_X, y0 - (body - car::BODY_HALF[1] - car::CYLINDER / 2.0)]);
                centers.push([car::DAMPER_X, y0 - (wheel + car::AXLE_HALF[1] + car::ROD / 2.0)]);
                wheels.push([0.0, y0 - wheel]);
            }
        }
        self.rec.send_columns(
            base("parts"),
            time(),
            Boxes2D::update_fields().with_centers(centers).columns(std::iter::repeat_n(cars.len() * 4, nf))?,
        )?;
        self.rec.send_columns(
            base("wheels"),
            time(),
            rerun::Points2D::update_fields().with_positions(wheels).columns(std::iter::repeat_n(cars.len(), nf))?,
        )?;
        let road_t: Vec<[f32; 3]> =
            grp.frame_t.iter().zip(&frame_level).map(|(&t, &l)| [-(v * t) as f32, (l * scale) as f32, 0.0]).collect();
        self.rec.send_columns(
            base("road"),
            time(),
            Transform3D::update_fields().with_many_translation(road_t).columns_of_unit_batches()?,
        )?;
        for (k, &(i, slot)) in cars.iter().enumerate() {
            let y0 = rows[k];
            let (tr, sc): (Vec<[f32; 3]>, Vec<[f32; 3]>) = (0..nf)
                .map(|f| {
                    let (zs, zu) = drawn(f, i);
                    ([car::SPRING_X, y0 - (car::SEAT + zu), 0.0], [1.0, (car::SPRING_REST + zs - zu).max(0.02), 1.0])
                })
                .unzip();
            self.rec.send_columns(
                base(&format!("spring{slot}")),
                time(),
                Transform3D::update_fields().with_many_translation(tr).with_many_scale(sc).columns_of_unit_batches()?,
            )?;
        }
        let text = format!(
            "**{} stage, {} km/h{}.** Vertical motion is drawn **×{}**, road distance true to scale; the road \
             passes right to left. Heights are drawn relative to the road averaged over ±1 s, as if the camera \
             followed the slow rise and fall of the road.{} The tire is drawn undeformed at static load, so its \
             overlap with the road is the dynamic tire deflection. Press play in the time panel.",
            capitalise(stage),
            grp.speed_kmh,
            if self.n_seeds > 1 { format!(", seed {}", grp.seed) } else { String::new() },
            scale,
            if grp.stage == Stage::Design { "" } else { " Blue: the stage's starting point, orange: its chosen point." },
        );
        self.rec.log_static(path(&["replay_info", stage, tag.as_str()]), &TextDocument::from_markdown(text))?;
        Ok(())
    }

    /// The layout, from the scenario alone, so it can lead the file: a viewer shows it while
    /// the rest loads.
    fn blueprint(&self, scenario: &Scenario, id: &str) -> anyhow::Result<()> {
        let ns = (0i64, (self.duration_s * 1e9).round() as i64);
        let stages: Vec<Stage> = match scenario.plan {
            Plan::Matching { .. } => vec![Stage::Stiffness, Stage::Damping, Stage::Ratio],
            Plan::Design(_) => vec![Stage::Design],
        };
        let n_seeds = self.n_seeds;
        let fastest =
            (0..scenario.speeds_kmh.len()).max_by(|&a, &b| scenario.speeds_kmh[a].total_cmp(&scenario.speeds_kmh[b])).unwrap_or(0);
        let cases: Vec<(f64, u64)> = scenario.speeds_kmh.iter().flat_map(|&v| scenario.seeds.iter().map(move |&s| (v, s))).collect();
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
                for (key, what) in SIGNALS {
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
                            "displacement" => v.with_contents([path(&["timeseries", "road", tag.as_str()]).to_string()]),
                            "deformation" => {
                                v.with_contents(["top_out", "bump_stop"].map(|l| path(&["timeseries", "limits", l]).to_string()))
                            }
                            "tire_load" => v.with_contents([path(&["timeseries", "limits", "lift_off"]).to_string()]),
                            _ => v,
                        };
                        views.push(Node::View(v));
                    }
                }
                speed_tabs.push(Node::grid(format!("ts/{sname}/{tag}"), title.clone(), views, 2));
                let mut row = Vec::new();
                for (li, load) in Load::BOTH.iter().enumerate() {
                    // Rows 2·li (start) and 2·li + 1 (chosen) of the group's entities; one design has one row.
                    let top = car::row_y(2 * li) - car::LABEL - 0.2;
                    let bottom = car::row_y(2 * li + (*stage != Stage::Design) as usize) + 0.35;
                    let bounds = dt::Range2D {
                        x_range: [-car::VIEW_HALF_WIDTH as f64, car::VIEW_HALF_WIDTH as f64].into(),
                        y_range: [top as f64, bottom as f64].into(),
                    };
                    let view = Node::view(
                        format!("replay/{sname}/{tag}/{}", load.as_str()),
                        "2D",
                        format!("Replay · {} · {title} · {}", capitalise(sname), load.as_str()),
                        path(&["replay", sname, tag.as_str()]),
                    )
                    .with_property("VisualBounds2D", &bpa::VisualBounds2D::new(bpc::VisualBounds2D(bounds)));
                    row.push(Node::View(view));
                }
                let info = Node::view(
                    format!("replay_info/{sname}/{tag}"),
                    "TextDocument",
                    "About this replay",
                    path(&["replay_info", sname, tag.as_str()]),
                );
                row.push(Node::View(info));
                replays.push(Node::horizontal(format!("replay/{sname}/{tag}/row"), title.clone(), row, vec![2.0, 2.0, 1.0]));
            }
            ts_tabs.push(Node::tabs(format!("ts/{sname}"), capitalise(sname), speed_tabs, default_case));
            replay_tabs.push(Node::tabs(format!("replay/{sname}"), capitalise(sname), replays, default_case));
        }
        // Open on the first stage, like the sweeps: its series are the first in the file, so they
        // show while the rest loads.
        let top = vec![Node::tabs("ts".into(), "Time series", ts_tabs, 0), Node::tabs("replay".into(), "Replay", replay_tabs, 0)];
        let root = Node::tabs("timeseries-root".into(), "suspviz time series", top, 0);
        send_blueprint(&self.rec, TIMESERIES_APP, &format!("{id}-timeseries-blueprint"), &root, TIME_TIMELINE)
    }
}

/// `x` rounded to a multiple of 2⁻ᵇⁱᵗˢ (exact in binary, so the low mantissa bytes are zero
/// and the file compresses).
fn quantise(x: f64, bits: i32) -> f64 {
    let s = 2f64.powi(bits);
    if x.is_finite() { (x * s).round() / s } else { x }
}

/// A round factor (1, 1.5, 2, 3, 4, 5, 6 or 8 × 10ⁿ) at or below `x`, at least 1, at most 1000.
fn nice_scale(x: f64) -> f64 {
    if !x.is_finite() || x <= 1.0 {
        return 1.0;
    }
    let e = 10f64.powf(x.log10().floor());
    let m = x / e;
    let n = [8.0, 6.0, 5.0, 4.0, 3.0, 2.0, 1.5, 1.0].into_iter().find(|&n| m >= n).unwrap_or(1.0);
    (n * e).min(1000.0)
}

// ---------------------------------------------------------------------------------------------
// The sink

/// Writes the `.rrd` recordings of a run into the output folder (see the module documentation).
pub struct RerunSink {
    sweeps: RecordingStream,
    id: String,
    ts: Option<Ts>,
    tabs: Vec<StageTab>,
    design_tab: Option<Node>,
}

impl RerunSink {
    /// `timeseries`: whether traced runs will be sent (time series and replay).
    pub fn create(dir: &Path, scenario: &Scenario, timeseries: bool) -> anyhow::Result<Self> {
        Self::create_streaming(dir, scenario, timeseries, None)
    }

    /// Like [`RerunSink::create`], and also streams everything, as it is made, to the viewer
    /// at `viewer` (e.g. one started by [`rerun::spawn`]).
    pub fn create_streaming(dir: &Path, scenario: &Scenario, timeseries: bool, viewer: Option<&ViewerUri>) -> anyhow::Result<Self> {
        // Reproducible ids: the scenario name and a hash of its text.
        let id = format!("suspviz-{}-{:08x}", scenario.name, fnv(&scenario.source_text, 0) as u32);
        let sweeps = open(dir, "sweeps.rrd", SWEEPS_APP, &format!("{id}-sweeps"), scenario, viewer)?;
        // The viewer starts the time cursor at the first row it reads (and may play until the
        // blueprint, written last, pauses it): start it far left of every plot so no cursor
        // line crosses them.
        sweeps.send_columns(
            path(&["cursor_home"]),
            [TimeColumn::new_sequence(SWEEP_TIMELINE, [CURSOR_HOME])],
            Scalars::new([f64::NAN]).columns_of_unit_batches()?,
        )?;

        let ts = if timeseries {
            let ts = Ts::create(dir, scenario, &id, viewer)?;
            ts.blueprint(scenario, &id)?;
            Some(ts)
        } else {
            None
        };
        Ok(Self { sweeps, id, ts, tabs: vec![], design_tab: None })
    }

    fn sweeps_blueprint(&mut self) -> anyhow::Result<()> {
        let mut tabs: Vec<Node> = Vec::new();
        for t in self.tabs.drain(..) {
            let key = format!("sweeps/{}", t.stage.as_str());
            let about = Node::view(format!("{key}/about"), "TextDocument", "About this stage", path(&[t.stage.as_str(), "about"]));
            let grid = Node::grid(format!("{key}/grid"), "Indexes, frequencies, damping ratios", t.views, 3);
            tabs.push(Node::vertical(key, t.title, vec![Node::View(about), grid], vec![1.0, 13.0]));
        }
        if let Some(d) = self.design_tab.take() {
            tabs.push(d);
        }
        let root = Node::tabs("sweeps-root".into(), "suspviz sweeps", tabs, 0);
        send_blueprint(&self.sweeps, SWEEPS_APP, &format!("{}-sweeps-blueprint", self.id), &root, SWEEP_TIMELINE)
    }
}

impl Sink for RerunSink {
    fn trace(&mut self, group: &TraceGroup) -> anyhow::Result<()> {
        match self.ts.as_mut() {
            Some(ts) => ts.trace(group),
            None => Ok(()),
        }
    }

    fn stage(&mut self, scenario: &Scenario, stage: &StageResult) -> anyhow::Result<()> {
        if let Some(ts) = self.ts.as_mut() {
            ts.flush()?;
        }
        self.write_stage(scenario, stage)
    }

    fn finish(&mut self, scenario: &Scenario, outcome: &Outcome) -> anyhow::Result<()> {
        self.write_design(scenario, outcome)?;
        self.sweeps_blueprint()?;
        send_design_property(&self.sweeps, outcome)?;
        self.sweeps.flush_blocking().context("cannot write sweeps.rrd")?;
        if let Some(ts) = self.ts.as_mut() {
            ts.flush()?;
            send_design_property(&ts.rec, outcome)?;
            ts.rec.flush_blocking().context("cannot write timeseries.rrd")?;
        }
        Ok(())
    }
}
