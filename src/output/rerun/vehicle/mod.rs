//! The two-axle vehicle's Rerun recordings (docs/model.md §10.6), written into its output
//! folder beside the tables:
//!
//! - `indexes.rrd` (application id `suspviz-indexes`, sequence timeline `speed_kmh`): a tab per
//!   axle with that corner's Index1–7 against speed (one series per seed, the limits as red
//!   lines), a `Vehicle` tab with the seat's and the floor's a_w, SEAT, the pitch and the
//!   body above each axle, for a design alone with `[damage]` and time series a `Load
//!   spectra` tab per axle (with stages or a map they are in `sweeps.rrd`), and a `Report`
//!   tab with the written report.
//! - `timeseries.rrd` (application id `suspviz-timeseries`, duration timeline `time`, only
//!   when runs are traced): a tab per speed (and seed) with the animated side view of the
//!   vehicle, empty and full, and the time series of both axles, the pitch and the seat.
//!
//! - `sweeps.rrd` (application id `suspviz-sweeps`, with `[matching]` or `[map]`): a tab per
//!   sweep and the map's tab ([`sweeps`]).
//!
//! Entities of `indexes.rrd`: `/<front|rear>/index<1..7>/speeds` (one series per seed),
//! `/<front|rear>/index<3|4|5>/limit`; `/vehicle/{seat,pitch,body,seat_effective}/speeds`
//! (one series per load and seed), `/vehicle/seat/limit`; `/spectra/<axle>/<signal>/<load>`;
//! `/report`.
//!
//! Entities of `timeseries.rrd` (`<speed>`: e.g. `40kmh`, or `40kmh_seed7` with several
//! seeds): `/timeseries/<speed>/<empty|full>/{acceleration,pitch,deformation,tire_load}`,
//! `/timeseries/<speed>/<empty|full>/deformation_limits`; `/side/<speed>/<empty|full>/{road,
//! body,wheels,springs,seat,driver,limits}` and `/side_info/<speed>`.

mod indexes;
mod series;
mod side_view;
mod stops;
mod sweeps;

use std::path::Path;

use super::blueprint::{Node, send_blueprint};
use super::{Compression, Recorded, SWEEPS_APP, TIME_TIMELINE, TIMESERIES_APP, open, recording_id};
use crate::method::vehicle::{CellTraces, VehicleOutcome, VehicleStudy};
use crate::scenario::two_axle::VehicleScenario;

/// Application id of a two-axle run's `indexes.rrd`.
pub const INDEXES_APP: &str = "suspviz-indexes";
/// The sequence timeline of `indexes.rrd`: the speed, km/h (tenths where a speed needs them).
pub const SPEED_TIMELINE: &str = "speed_kmh";

/// `sweeps.rrd` begun ([`begin_sweeps`]): its sweeps' and map's tabs logged, while the run
/// goes on to its design.
pub struct SweepsBegun {
    rec: rerun::RecordingStream,
    file: super::file::RrdFile,
    tabs: Vec<Node>,
}

/// Opens `sweeps.rrd` in `dir` and logs the study's sweeps and map (`None`: a design alone has
/// no `sweeps.rrd`). Each sweep's tab needs only the study and the scenario's speeds and
/// limits, so it is logged, and Rerun encodes it, while the design is evaluated and the tables
/// and reports are written; [`write`] adds the load spectra and the report.
pub fn begin_sweeps(
    dir: &Path,
    s: &VehicleScenario,
    study: &VehicleStudy,
) -> anyhow::Result<Option<SweepsBegun>> {
    if study.matched.is_none() && study.map.is_none() {
        return Ok(None);
    }
    let recorded = Recorded::from(s);
    let (rec, file) = open(
        dir,
        "sweeps.rrd",
        SWEEPS_APP,
        &format!("{}-sweeps", recording_id(&recorded)),
        &recorded,
        None,
        Compression::Lz4,
    )?;
    let tabs = sweeps::tabs(&rec, s, study)?;
    // Out of Rerun's batcher now, not when the file closes: encoded while the run goes on.
    file.flush(&rec)?;
    Ok(Some(SweepsBegun { rec, file, tabs }))
}

/// Each axle's load spectra, as the report shows them.
type AxleSpectra = [(
    crate::vehicle::Axle,
    crate::report::view::spectra::SpectraReport,
)];

/// Ends `sweeps`, as [`begin_sweeps`] began it, and writes `indexes.rrd` and, with traces,
/// `timeseries.rrd` into `dir`.
pub fn write(
    dir: &Path,
    s: &VehicleScenario,
    o: &VehicleOutcome,
    sweeps: Option<SweepsBegun>,
    traces: &[CellTraces],
    spectra: &AxleSpectra,
    report_md: &str,
) -> anyhow::Result<()> {
    let recorded = Recorded::from(s);
    let id = recording_id(&recorded);
    // With stages or a map, sweeps.rrd holds the load spectra; a design alone has no
    // sweeps.rrd, and its spectra go into indexes.rrd instead.
    let has_sweeps = sweeps.is_some();
    // sweeps.rrd's end (its last chunks and its footer's index, the largest part of its
    // encoding) on a thread of its own, beside the other files.
    std::thread::scope(|threads| {
        let blueprint = format!("{id}-sweeps-blueprint");
        let ended = sweeps.map(|SweepsBegun { rec, file, tabs }| {
            threads.spawn(move || {
                sweeps::finish(&rec, tabs, spectra, report_md, &blueprint)?;
                file.close(&rec)
            })
        });
        let own_spectra = if has_sweeps { &[] } else { spectra };
        let rest = write_indexes_and_series(dir, s, o, traces, own_spectra, report_md);
        let ended = ended.map_or(Ok(()), |h| {
            h.join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
        });
        ended.and(rest)
    })
}

/// `indexes.rrd`, with `spectra` where there is no `sweeps.rrd` to hold them, and with traces
/// `timeseries.rrd` (of [`write`]).
fn write_indexes_and_series(
    dir: &Path,
    s: &VehicleScenario,
    o: &VehicleOutcome,
    traces: &[CellTraces],
    spectra: &AxleSpectra,
    report_md: &str,
) -> anyhow::Result<()> {
    let recorded = Recorded::from(s);
    let id = recording_id(&recorded);
    let (rec, file) = open(
        dir,
        "indexes.rrd",
        INDEXES_APP,
        &format!("{id}-indexes"),
        &recorded,
        None,
        Compression::Lz4,
    )?;
    indexes::write(
        &rec,
        s,
        o,
        spectra,
        report_md,
        &format!("{id}-indexes-blueprint"),
    )?;
    file.close(&rec)?;
    if !traces.is_empty() {
        let (rec, file) = open(
            dir,
            "timeseries.rrd",
            TIMESERIES_APP,
            &format!("{id}-timeseries"),
            &recorded,
            None,
            Compression::None,
        )?;
        // The side view is drawn for each speed's first seed: the others' time series are
        // there, their animation would only repeat it on another realisation.
        let animated = |c: &CellTraces| s.seeds.first() == Some(&c.seed);
        let tabs: Vec<Node> = traces
            .iter()
            .map(|c| series::tab(s, c, animated(c).then(|| side_view::row(s, c))))
            .collect();
        // Open on the highest speed's first tab: the roughest ride.
        let fastest = traces
            .iter()
            .map(|c| c.speed_kmh)
            .fold(f64::NEG_INFINITY, f64::max);
        let active = traces
            .iter()
            .position(|c| c.speed_kmh == fastest)
            .unwrap_or(0);
        let root = Node::tabs("vehicle_ts/root".into(), "Two-axle vehicle", tabs, active);
        // The layout first, so that the viewer shows it while the data arrive.
        send_blueprint(
            &rec,
            TIMESERIES_APP,
            &format!("{id}-timeseries-blueprint"),
            &root,
            TIME_TIMELINE,
        )?;
        for c in traces {
            series::write(&rec, s, c)?;
            if animated(c) {
                side_view::write(&rec, s, o, c)?;
            }
            // The styles and static shapes go through the stream's batcher, the columns do
            // not: flushing keeps each cell's styles beside its data in the file, so a viewer
            // that is still reading the file already draws the first cells as they are meant.
            file.flush(&rec)?;
        }
        file.close(&rec)?;
    }
    Ok(())
}
