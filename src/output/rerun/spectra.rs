//! The `Load spectra` tab of `sweeps.rrd` (with `[damage]` and time series): each counted
//! force's cumulative exceedance, empty and full, of the initial selection and the chosen
//! design at each recorded speed (docs/model.md §11.4), log–log as the road's PSD is: on
//! `range_log_kN_x10000` = `10000·log10(ΔF / kN)`, values `log10(cycles per km of a range at
//! least ΔF)` (`/chosen/spectra/<signal>/<load>`). The curves are the report page's
//! ([`crate::report::view::spectra`]). A two-axle recording has a tab per axle
//! (`/spectra/<axle>/<signal>/<load>`).

use rerun::RecordingStream;

use super::SWEEP_TIMELINE;
use super::blueprint::{Node, PlotData, ViewNode};
use super::plot::{Axis, send_rows_on};
use super::style::{ROAD_COLOR, path, send_series_style, speed_color};
use crate::method::outcome::Outcome;
use crate::output::table::SpectrumRow;
use crate::report::view::Which;
use crate::report::view::spectra;

/// Writes the tab's entities and returns its layout; `None` without spectra.
pub(super) fn write(
    rec: &RecordingStream,
    outcome: &Outcome,
    rows: &[SpectrumRow],
) -> anyhow::Result<Option<Node>> {
    let Some(sp) = spectra::of(outcome, rows) else {
        return Ok(None);
    };
    tab(
        rec,
        &sp,
        SWEEP_TIMELINE,
        &["chosen", "spectra"],
        "sweeps/spectra",
        "Load spectra",
    )
    .map(Some)
}

/// A two-axle recording's tab per axle of `spectra`: entities `/spectra/<axle>/…`, layout ids
/// `<id_prefix>/spectra/<axle>`, on the recording's `shared` timeline besides their own.
pub(super) fn axle_tabs(
    rec: &RecordingStream,
    spectra: &[(crate::vehicle::Axle, spectra::SpectraReport)],
    shared: &'static str,
    id_prefix: &str,
) -> anyhow::Result<Vec<Node>> {
    spectra
        .iter()
        .map(|(axle, sp)| {
            let a = axle.as_str();
            tab(
                rec,
                sp,
                shared,
                &["spectra", a],
                &format!("{id_prefix}/spectra/{a}"),
                &format!("Load spectra, {a} axle"),
            )
        })
        .collect()
}

/// The tab of `sp`'s panels: entities under `prefix` (`<prefix>/<signal>/<load>`), logged on
/// the recording's `shared` timeline (the one its layout plots against: a time-series view
/// draws the active timeline only) as well as on the range's own, its layout's id and title
/// (the two-axle recording has one per axle).
pub(super) fn tab(
    rec: &RecordingStream,
    sp: &spectra::SpectraReport,
    shared: &'static str,
    prefix: &[&str],
    id: &str,
    title: &str,
) -> anyhow::Result<Node> {
    let axis = Axis::log_range();
    let n_speeds = sp.speeds_kmh.len();
    let mut views = Vec::new();
    for panel in &sp.panels {
        let (signal, load) = (panel.signal.as_str(), panel.load.as_str());
        let p = path(&[prefix, &[signal, load]].concat());
        // One row per range bin any curve reaches, one series per curve.
        let mut xs: Vec<i64> = panel
            .curves
            .iter()
            .flat_map(|c| c.points.iter().map(|&(_, r)| key(r)))
            .collect();
        xs.sort_unstable();
        xs.dedup();
        let n = panel.curves.len();
        let mut values = vec![f64::NAN; xs.len() * n];
        let mut plot = PlotData::default();
        let (mut names, mut colors) = (Vec::new(), Vec::new());
        for (ci, c) in panel.curves.iter().enumerate() {
            let mut s = Vec::new();
            for &(per_km, range) in &c.points {
                let x = key(range);
                let row = xs.binary_search(&x).expect("every curve's bins are rows");
                values[row * n + ci] = per_km.log10();
                s.push((x as f64, per_km.log10()));
            }
            plot.series.push(s);
            let si = sp
                .speeds_kmh
                .iter()
                .position(|&v| v == c.speed_kmh)
                .unwrap_or(0);
            names.push(format!("{}, {} km/h", c.which.as_str(), c.speed_kmh));
            colors.push(match c.which {
                Which::Initial => ROAD_COLOR,
                Which::Chosen => speed_color(si, n_speeds),
            });
        }
        let range = (
            xs.first().copied().unwrap_or(0) - 500,
            xs.last().copied().unwrap_or(0) + 500,
        );
        send_rows_on(rec, shared, &p, &axis, &xs, values, n)?;
        send_series_style(rec, &p, &names, &colors, 1.8, None)?;
        names.iter().for_each(|n| plot.name(n));
        let corner = plot.fit((range.0 as f64, range.1 as f64)).0;
        views.push(Node::View(ViewNode::plot(
            format!("{id}/{signal}/{load}"),
            format!(
                "{}, {load} · x: 10000·log10(ΔF/kN), y: log10(cycles per km ≥ ΔF) · seed {}",
                signal.replace('_', " "),
                sp.seed
            ),
            p,
            range,
            corner,
            true,
        )));
    }
    Ok(Node::grid(id.into(), title, views, 2))
}

/// A range on the axis, kN: 10000 steps per decade keep the 0.25 kN bins apart up to 1 MN.
fn key(range_kn: f64) -> i64 {
    (1e4 * range_kn.log10()).round() as i64
}
