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
//! - With `[damage]`, `/<stage>/damage/speeds`: each cell's worst pseudo-damage ratio to the
//!   initial selection's (over loads and forces), with `limit` (`limits.relative_damage`).
//! - `/<stage>/about`: the line above the stage's plots.
//! - `/chosen/transmissibility/{body_acceleration,deflection,tire_load}` on `frequency_mHz`,
//!   `/chosen/summary`.
//! - With `[damage]` and time series, `/chosen/spectra/<signal>/<empty|full>` on
//!   `range_log_kN_x10000`: each counted force's cumulative exceedance (log10 of cycles per
//!   km) of the initial selection and the chosen design, in a `Load spectra` tab.
//! - Properties `scenario` (name, description, toml, seeds), `suspviz` (version) and `design`
//!   (stiffness and damping in N/mm and N·s/mm, ratio, each stage's choice and range); on a
//!   profile road `road` (file, sha256, format, lateral_m, contact_length_m, length_m, class,
//!   gd_n0_m3, iri_m_per_km).
//!
//! Entities of `timeseries.rrd` (`<speed>`: e.g. `40kmh`, or `40kmh_seed7` with several seeds):
//! - `/timeseries/<stage>/<speed>/<empty|full>/{displacement,acceleration,deformation,tire_load}`:
//!   one row per traced sample, one series per traced run (start, chosen; displacement has
//!   sprung and unsprung for each); with `--timeseries all` a sub-entity `pNN-MM` per batch.
//! - `/timeseries/road/<speed>` (mm) and `/timeseries/limits/{top_out,bump_stop,lift_off}`.
//! - `/replay/<stage>/<speed>/{parts,wheels,road,labels,spring<slot>}`: the animation, one row
//!   per frame; `/replay_info/<stage>/<speed>`: its scale and legend.
//! - Only when the corner has them (docs/model.md §8): `/replay/<stage>/<speed>/bump_stops`
//!   (a block per car, grey, red in the frames where the bump-stop force is > 0) and
//!   `/replay/<stage>/<speed>/rebound_stops` (a strap per car, red while it pulls); with tire
//!   lift-off `wheels` has a radius and colour per frame (yellow while the tire force is 0).
//!   The paper's model has none of these, and its replay is unchanged.
//!
//! The blueprints are written here rather than with `rerun::blueprint`: that API draws random
//! view ids (so no active tab can be named and files are not reproducible) and cannot set the
//! x range, the legend corner or the 2D bounds. Without an explicit x range the 0.36 viewer
//! shows a sequence timeline that starts far from 0 (stiffness in N/mm, damping in N·s/m) as
//! an empty plot. Ids here are derived from names, and the recording ids from the scenario
//! name and text, so the same scenario gives the same ids (row ids and the recording start
//! time still differ from run to run: Rerun draws those).
//!
//! The files of this folder, by what they draw: this one opens the streams and writes the
//! recording properties; `style` holds the colours, markers, names and ids; `blueprint` the
//! hand-written layouts and the legend placement; `sweeps` the stage tabs (their Index plots
//! and the layout of every tab), drawn with `plot` (a stage's x axis, the feasible band, the
//! chosen marks), `modes` the frequency plots of a stage, `map` the map's tab, `design` the
//! chosen design's tab; `timeseries` the time series; `replay` the animated quarter car; `road`
//! the `road.rrd` of `suspviz road --out`; `file` the writer of every `.rrd` file (LZ4 for
//! all but the time series', which are written as encoded; a failed write is an error);
//! `live` the stream to a viewer of `run --spawn`, which never holds up the files.

mod blueprint;
mod design;
mod file;
mod live;
mod map;
mod modes;
mod plot;
mod replay;
mod road;
mod spectra;
mod style;
mod sweeps;
mod timeseries;
pub mod vehicle;

use std::path::Path;
use std::sync::Arc;

use rerun::external::arrow::array::{ArrayRef, Float64Array, StringArray, UInt64Array};
use rerun::{AnyValues, RecordingStream, RecordingStreamBuilder};

use crate::method::outcome::{Outcome, StageResult};
use crate::method::sink::{Sink, TraceGroup};
use crate::output::VERSION;
use crate::scenario::Scenario;
use crate::scenario::two_axle::VehicleScenario;
use file::{Compression, RrdFile};
pub use road::{ROAD_APP, ROAD_TIMELINE, write_road};
use style::{fnv, ranges_text};
use sweeps::Sweeps;
use timeseries::{Ts, TsThread};

/// Application id of `sweeps.rrd`.
pub const SWEEPS_APP: &str = "suspviz-sweeps";
/// Application id of `timeseries.rrd`.
pub const TIMESERIES_APP: &str = "suspviz-timeseries";
/// The sequence timeline every sweep plot (and the transmissibility, in mHz) runs along.
pub const SWEEP_TIMELINE: &str = "sweep";
/// The duration timeline of the time series and the replay.
pub const TIME_TIMELINE: &str = "time";
/// Frequency grid of the transmissibility: log-spaced points from 0.1 to 30 Hz.
pub use crate::look::TRANSMISSIBILITY_POINTS;
/// Where the sweep timeline's time cursor starts: left of every plot.
const CURSOR_HOME: i64 = -1_000_000;
/// Interval between frames of the animated replay, s (25 frames per second: the replay of
/// the paper's case is then about 12 MB; every 20 ms doubles that).
pub const FRAME_DT_S: f64 = 0.04;

fn strings(name: &str, v: &str) -> (String, ArrayRef) {
    (
        name.to_string(),
        Arc::new(StringArray::from(vec![v.to_string()])) as ArrayRef,
    )
}

fn floats(name: &str, v: f64) -> (String, ArrayRef) {
    (
        name.to_string(),
        Arc::new(Float64Array::from(vec![v])) as ArrayRef,
    )
}

fn any_values(fields: Vec<(String, ArrayRef)>) -> anyhow::Result<AnyValues> {
    let mut a = AnyValues::default();
    for (k, v) in fields {
        a = a.with_component_from_data(rerun::ComponentIdentifier::try_new(&k)?, v);
    }
    Ok(a)
}

/// What every recording names of its scenario, whichever the layout.
struct Recorded<'a> {
    name: &'a str,
    description: &'a str,
    source_text: &'a str,
    seeds: &'a [u64],
    road_summary: Option<&'a crate::road::roughness::Summary>,
}

/// Either layout's scenario names itself by the same fields.
macro_rules! recorded_from {
    ($($t:ty),*) => {$(
        impl<'a> From<&'a $t> for Recorded<'a> {
            fn from(s: &'a $t) -> Self {
                Recorded {
                    name: &s.name,
                    description: &s.description,
                    source_text: &s.source_text,
                    seeds: &s.seeds,
                    road_summary: s.road_summary.as_ref(),
                }
            }
        }
    )*};
}
recorded_from!(Scenario, VehicleScenario);

/// The recording ids of a scenario: its name and a hash of its text.
fn recording_id(r: &Recorded) -> String {
    format!("suspviz-{}-{:08x}", r.name, fnv(r.source_text, 0) as u32)
}

/// The properties every recording carries: scenario text, name, seeds, suspviz version.
fn send_common_properties(rec: &RecordingStream, scenario: &Recorded) -> anyhow::Result<()> {
    let seeds: ArrayRef = Arc::new(UInt64Array::from(scenario.seeds.to_vec()));
    rec.send_property(
        "scenario",
        &any_values(vec![
            strings("name", scenario.name),
            strings("description", scenario.description),
            strings("toml", scenario.source_text),
            ("seeds".to_string(), seeds),
        ])?,
    )?;
    rec.send_property("suspviz", &any_values(vec![strings("version", VERSION)])?)?;
    if let Some(r) = scenario.road_summary
        && let Some(src) = &r.source
    {
        let mut fields = vec![
            strings("file", &src.file),
            strings("sha256", &src.sha256),
            strings("format", src.format.as_str()),
            floats("lateral_m", src.lateral_m),
            floats("contact_length_m", r.contact_length_m),
            floats("length_m", r.length_m),
            strings("class", r.class.map_or("", |c| c.as_str())),
        ];
        if let Some(g) = r.gd_n0_m3 {
            fields.push(floats("gd_n0_m3", g));
        }
        if let Some(i) = r.iri_m_per_km {
            fields.push(floats("iri_m_per_km", i));
        }
        rec.send_property("road", &any_values(fields)?)?;
    }
    Ok(())
}

/// The chosen design as a property (N/mm, N·s/mm, –).
fn send_design_property(rec: &RecordingStream, outcome: &Outcome) -> anyhow::Result<()> {
    let d = &outcome.design;
    let mut fields = vec![
        floats("stiffness_n_per_mm", d.stiffness_n_per_m / 1e3),
        floats(
            "tension_damping_ns_per_mm",
            d.tension_damping_ns_per_m / 1e3,
        ),
        floats(
            "compression_damping_ns_per_mm",
            d.compression_damping_ns_per_m / 1e3,
        ),
        floats("ratio", d.ratio()),
    ];
    for st in &outcome.stages {
        fields.push(floats(
            &format!("{}_chosen", st.stage.as_str()),
            st.points[st.chosen].value,
        ));
        fields.push(strings(
            &format!("{}_feasible", st.stage.as_str()),
            &ranges_text(st.stage, &st.ranges),
        ));
    }
    rec.send_property("design", &any_values(fields)?)?;
    Ok(())
}

/// A gRPC address of a running viewer (`rerun+http://127.0.0.1:PORT/proxy`).
pub type ViewerUri = rerun::external::re_uri::ProxyUri;

/// Opens `file` in `dir` as a recording of `app`, written by [`file::create`] (and streamed to
/// `viewer` as it is made): the stream, and the file to close at the end.
fn open(
    dir: &Path,
    file: &str,
    app: &'static str,
    recording_id: &str,
    scenario: &Recorded,
    viewer: Option<&ViewerUri>,
    compression: Compression,
) -> anyhow::Result<(RecordingStream, RrdFile)> {
    let builder = RecordingStreamBuilder::new(app)
        .recording_id(recording_id)
        // `recording_id` turns the recording properties off; the name and start time are in them.
        .send_properties(true)
        .recording_name(scenario.name.to_string())
        .enabled(true);
    let (rec, file) = stream(builder, &dir.join(file), compression, viewer)?;
    send_common_properties(&rec, scenario)?;
    Ok((rec, file))
}

/// The stream `builder` makes, into the file at `path` and, as its messages are made, to
/// `viewer`.
fn stream(
    builder: RecordingStreamBuilder,
    path: &Path,
    compression: Compression,
    viewer: Option<&ViewerUri>,
) -> anyhow::Result<(RecordingStream, RrdFile)> {
    let (sink, file) = file::create(path, compression)?;
    let mut sinks = vec![sink];
    if let Some(uri) = viewer {
        sinks.push(Box::new(live::LiveSink::new(uri.clone())));
    }
    // Given to the stream as it is made (not swapped in after, which writes the recording's
    // store info twice), as `save` does.
    Ok((builder.set_sinks(sinks)?, file))
}

/// Writes the `.rrd` recordings of a run into the output folder (see the module documentation).
pub struct RerunSink<'s> {
    scenario: &'s Scenario,
    sweeps: Sweeps,
    sweeps_file: RrdFile,
    ts: Option<(TsThread, RrdFile)>,
    /// With `[damage]`: the recorded runs' load spectra, for the `Load spectra` tab.
    spectra: Vec<crate::output::table::SpectrumRow>,
}

impl<'s> RerunSink<'s> {
    /// `timeseries`: whether traced runs will be sent (time series and replay).
    pub fn create(dir: &Path, scenario: &'s Scenario, timeseries: bool) -> anyhow::Result<Self> {
        Self::create_streaming(dir, scenario, timeseries, None)
    }

    /// Like [`RerunSink::create`], and also streams everything, as it is made, to the viewer
    /// at `viewer` (e.g. one started by [`rerun::spawn`]).
    pub fn create_streaming(
        dir: &Path,
        scenario: &'s Scenario,
        timeseries: bool,
        viewer: Option<&ViewerUri>,
    ) -> anyhow::Result<Self> {
        // Reproducible ids: the scenario name and a hash of its text.
        let recorded = Recorded::from(scenario);
        let id = recording_id(&recorded);
        let (rec, sweeps_file) = open(
            dir,
            "sweeps.rrd",
            SWEEPS_APP,
            &format!("{id}-sweeps"),
            &recorded,
            viewer,
            Compression::Lz4,
        )?;
        let sweeps = Sweeps::new(rec, &id)?;
        let ts = if timeseries {
            let (rec, file) = open(
                dir,
                "timeseries.rrd",
                TIMESERIES_APP,
                &format!("{id}-timeseries"),
                &recorded,
                viewer,
                Compression::None,
            )?;
            let ts = Ts::new(rec, scenario)?;
            ts.blueprint(scenario, &id)?;
            Some((TsThread::spawn(ts)?, file))
        } else {
            None
        };
        Ok(Self {
            scenario,
            sweeps,
            sweeps_file,
            ts,
            spectra: Vec::new(),
        })
    }
}

impl Sink for RerunSink<'_> {
    fn trace(&mut self, group: &TraceGroup) -> anyhow::Result<()> {
        self.spectra
            .extend(crate::output::parquet::spectrum_rows(group));
        match self.ts.as_mut() {
            Some((ts, _)) => ts.trace(group),
            None => Ok(()),
        }
    }

    fn stage(&mut self, stage: &StageResult) -> anyhow::Result<()> {
        if let Some((ts, _)) = self.ts.as_mut() {
            ts.flush()?;
        }
        self.sweeps.write_stage(self.scenario, stage)
    }

    fn finish(&mut self, outcome: &Outcome) -> anyhow::Result<()> {
        self.sweeps.write_design(self.scenario, outcome)?;
        self.sweeps.write_spectra(outcome, &self.spectra)?;
        self.sweeps.blueprint()?;
        send_design_property(&self.sweeps.rec, outcome)?;
        // The file's end (its footer) now, while the other sinks' threads still write, not
        // when the sink is dropped after them.
        self.sweeps_file.close(&self.sweeps.rec)?;
        if let Some((mut thread, file)) = self.ts.take() {
            let ts = thread.finish()?;
            send_design_property(&ts.rec, outcome)?;
            file.close(&ts.rec)?;
        }
        Ok(())
    }
}
