//! The frequency plots of a stage's tab: the partial and modal frequencies and the damping
//! ratios of every grid point, empty and full (`/<stage>/{frequency,wheel_hop,damping_ratio}`).

use std::ops::Range;

use rerun::components::MarkerShape;
use rerun::{RecordingStream, SeriesPoints};

use super::blueprint::{Node, Plot, PlotData};
use super::plot::StagePlots;
use super::style::{Rgba, lighten, path, send_series_style};
use crate::vehicle::{FrequencySummary, Load};

/// The three kinds drawn, each empty and full: six series in this order, empty first.
const KINDS: [&str; 3] = ["partial", "body mode", "wheel-hop mode"];
/// Their colours (full; empty is lighter).
const KIND_COLORS: [Rgba; 3] = [
    [66, 133, 244, 255],
    [250, 190, 20, 255],
    [60, 200, 110, 255],
];

/// One of the three plots: its entity, its title, whether it draws the frequencies (else the
/// damping ratios), and which of the six series.
struct ModeView {
    key: &'static str,
    title: &'static str,
    frequencies: bool,
    series: Range<usize>,
}

const MODE_VIEWS: [ModeView; 3] = [
    ModeView {
        key: "frequency",
        title: "Partial & body-mode frequency [Hz]",
        frequencies: true,
        series: 0..4,
    },
    ModeView {
        key: "wheel_hop",
        title: "Wheel-hop frequency [Hz]",
        frequencies: true,
        series: 4..6,
    },
    ModeView {
        key: "damping_ratio",
        title: "Damping ratios [–] · light ○ empty, dark □ full",
        frequencies: false,
        series: 0..6,
    },
];

/// The six series' legend: empty and full share a name (one legend line per kind); empty is
/// lighter, with circles.
struct Legend {
    names: Vec<String>,
    colors: Vec<Rgba>,
}

impl Legend {
    fn new() -> Self {
        let mut names = Vec::new();
        let mut colors = Vec::new();
        for (kind, color) in KINDS.iter().zip(KIND_COLORS) {
            for load in Load::BOTH {
                names.push(kind.to_string());
                colors.push(if load == Load::Empty {
                    lighten(color, 0.55)
                } else {
                    color
                });
            }
        }
        Self { names, colors }
    }
}

/// The six values of a grid point: each kind's frequency (or damping ratio), empty then full.
fn pick(s: &[FrequencySummary; 2], frequencies: bool) -> [f64; 6] {
    let mut o = [0.0; 6];
    for (li, f) in s.iter().enumerate() {
        let v = if frequencies {
            [
                f.partial_frequency_hz,
                f.modes.body.frequency_hz,
                f.modes.wheel_hop.frequency_hz,
            ]
        } else {
            [
                f.partial_damping_ratio,
                f.modes.body.damping_ratio,
                f.modes.wheel_hop.damping_ratio,
            ]
        };
        for k in 0..3 {
            o[2 * k + li] = v[k];
        }
    }
    o
}

/// Writes the three plots of the stage: frequencies, wheel hop, damping ratios.
pub(super) fn write(rec: &RecordingStream, sp: &StagePlots) -> anyhow::Result<Vec<Plot>> {
    let summaries: Vec<[FrequencySummary; 2]> = sp
        .st
        .expect("a quarter car's stage")
        .points
        .iter()
        .map(|p| p.frequency().loads)
        .collect();
    let legend = Legend::new();
    MODE_VIEWS
        .iter()
        .map(|view| write_plot(rec, sp, &summaries, &legend, view))
        .collect()
}

fn write_plot(
    rec: &RecordingStream,
    sp: &StagePlots,
    summaries: &[[FrequencySummary; 2]],
    legend: &Legend,
    view: &ModeView,
) -> anyhow::Result<Plot> {
    let sname = sp.stage().as_str();
    let sel = view.series.clone();
    let mut plot = PlotData::default();
    let p = path(&[sname, view.key, "modes"]);
    let rows: Vec<Vec<f64>> = summaries
        .iter()
        .map(|s| pick(s, view.frequencies)[sel.clone()].to_vec())
        .collect();
    let n = sel.len();
    sp.send_rows(rec, &p, rows.iter().flatten().copied().collect(), n)?;
    let (names, colors) = (&legend.names[sel.clone()], &legend.colors[sel]);
    send_series_style(rec, &p, names, colors, 1.5, None)?;
    rec.log_static(
        p.clone(),
        &SeriesPoints::new()
            .with_names(names.to_vec())
            .with_colors(colors.to_vec())
            .with_markers([MarkerShape::Circle, MarkerShape::Square].repeat(n / 2))
            .with_marker_sizes(vec![sp.marker; n]),
    )?;
    for k in 0..n {
        plot.series.push(
            sp.xs
                .iter()
                .zip(&rows)
                .map(|(&x, r)| (x as f64, r[k]))
                .collect(),
        );
    }
    names.iter().for_each(|n| plot.name(n));
    sp.send_marks(rec, &[sname, view.key], rows[sp.chosen].clone(), &mut plot)?;
    Ok(Plot {
        key: format!("sweeps/{sname}/{}", view.key),
        title: view.title.to_string(),
        origin: path(&[sname, view.key]),
        data: plot,
    })
}

/// The views of the three plots: the frequencies and the wheel hop stacked in one cell, the
/// damping ratios beside them with the legend (the only plot with all three kinds).
pub(super) fn views(sp: &StagePlots, plots: Vec<Plot>) -> Vec<Node> {
    let sname = sp.stage().as_str();
    let mut views = plots.into_iter().map(|plot| {
        let corner = plot.data.fit(sp.xr_f64()).0;
        let legend = plot.key.ends_with("damping_ratio");
        plot.view(sp.xr, corner, legend)
    });
    let freq_view = views.next().expect("three mode plots");
    let hop_view = views.next().expect("three mode plots");
    let zeta_view = views.next().expect("three mode plots");
    vec![
        Node::vertical(
            format!("sweeps/{sname}/frequencies"),
            "Frequencies",
            vec![Node::View(freq_view), Node::View(hop_view)],
            vec![3.0, 2.0],
        ),
        Node::View(zeta_view),
    ]
}
