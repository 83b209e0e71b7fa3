//! The `Chosen design` tab of `sweeps.rrd`: the transmissibility of the chosen (and, after a
//! matching, the initial) design, empty and full, on `frequency_mHz`
//! (`/chosen/transmissibility/*`), and the written summary (`/chosen/summary`).

use rerun::{RecordingStream, TextDocument};

use super::blueprint::{Node, PlotData, ViewNode};
use super::plot::{Axis, send_sweep_rows};
use super::style::{CHOSEN_RUN_COLOR, Rgba, START_COLOR, lighten, path, send_series_style};
use crate::method::outcome::Outcome;
use crate::scenario::{Plan, Scenario};
use crate::vehicle::{LinearCorner, Load, Suspension, Transmissibility};

/// The views' x range, mHz.
const XR: (i64, i64) = (0, 30_000);

/// One transmissibility plot: its entity, title and the quantity it draws.
struct Quantity {
    key: &'static str,
    title: &'static str,
    get: fn(&Transmissibility) -> f64,
}

const QUANTITIES: [Quantity; 3] = [
    Quantity {
        key: "body_acceleration",
        title: "|sprung acceleration / road| [1/s²]",
        get: |t| t.sprung_acceleration_per_m,
    },
    Quantity {
        key: "deflection",
        title: "|suspension deflection / road| [–]",
        get: |t| t.deflection,
    },
    Quantity {
        key: "tire_load",
        title: "|tire load coefficient / road| [1/m]",
        get: |t| t.tire_load_coefficient_per_m,
    },
];

/// The curves of every transmissibility plot: the designs, their legend and the frequencies.
struct Curves {
    /// (label, design, colour): the chosen design, and after a matching the initial one.
    designs: Vec<(&'static str, Suspension, Rgba)>,
    /// One per design and load, empty first.
    names: Vec<String>,
    colors: Vec<Rgba>,
    /// The frequencies, Hz: a first row at 0 Hz (NaN) so the axis numbers from 0, then the
    /// transmissibility's grid.
    fs: Vec<f64>,
    /// The same on the timeline, mHz.
    xs: Vec<i64>,
}

impl Curves {
    fn of(scenario: &Scenario, outcome: &Outcome) -> Self {
        let fs: Vec<f64> = std::iter::once(0.0)
            .chain(crate::look::transmissibility_frequencies_hz())
            .collect();
        let xs: Vec<i64> = fs.iter().map(|f| (f * 1e3).round() as i64).collect();
        let mut designs = vec![("chosen", outcome.design, CHOSEN_RUN_COLOR)];
        if matches!(scenario.plan, Plan::Matching { .. }) {
            designs.push((
                "initial",
                Suspension::symmetric(
                    scenario.initial.stiffness_n_per_m,
                    scenario.initial.damping_ns_per_m,
                ),
                START_COLOR,
            ));
        }
        let mut names = Vec::new();
        let mut colors = Vec::new();
        for (label, _, c) in &designs {
            for load in Load::BOTH {
                names.push(format!("{label}, {}", load.as_str()));
                colors.push(if load == Load::Empty {
                    lighten(*c, 0.5)
                } else {
                    *c
                });
            }
        }
        Self {
            designs,
            names,
            colors,
            fs,
            xs,
        }
    }
}

/// Writes the tab's entities and returns its layout.
pub(super) fn write(
    rec: &RecordingStream,
    scenario: &Scenario,
    outcome: &Outcome,
) -> anyhow::Result<Node> {
    let curves = Curves::of(scenario, outcome);
    let mut views = Vec::new();
    for q in &QUANTITIES {
        views.push(Node::View(write_transmissibility(
            rec, scenario, &curves, q,
        )?));
    }
    views.push(Node::View(write_summary(rec, scenario, outcome)?));
    Ok(Node::grid(
        "sweeps/chosen".into(),
        "Chosen design",
        views,
        2,
    ))
}

/// One transmissibility plot: a series per design and load.
fn write_transmissibility(
    rec: &RecordingStream,
    scenario: &Scenario,
    curves: &Curves,
    q: &Quantity,
) -> anyhow::Result<ViewNode> {
    let p = path(&["chosen", "transmissibility", q.key]);
    let xs = &curves.xs;
    let n = curves.designs.len() * 2;
    let mut rows = vec![0.0; xs.len() * n];
    let mut plot = PlotData::default();
    for (di, (_, d, _)) in curves.designs.iter().enumerate() {
        for (li, load) in Load::BOTH.iter().enumerate() {
            let corner = LinearCorner::new(&scenario.vehicle, d, *load);
            let mut s = Vec::new();
            for (i, &f) in curves.fs.iter().enumerate() {
                let v = if f > 0.0 {
                    (q.get)(&corner.transmissibility(f))
                } else {
                    f64::NAN
                };
                rows[i * n + di * 2 + li] = v;
                s.push((xs[i] as f64, v));
            }
            plot.series.push(s);
        }
    }
    send_sweep_rows(rec, &p, &Axis::frequency(), xs, rows, n)?;
    send_series_style(rec, &p, &curves.names, &curves.colors, 1.8, None)?;
    curves.names.iter().for_each(|n| plot.name(n));
    let corner = plot.fit((XR.0 as f64, XR.1 as f64)).0;
    Ok(ViewNode::plot(
        format!("sweeps/chosen/{}", q.key),
        format!("Transmissibility {} · x: frequency [mHz]", q.title),
        p,
        XR,
        corner,
        true,
    ))
}

/// The written summary: the report in Markdown.
fn write_summary(
    rec: &RecordingStream,
    scenario: &Scenario,
    outcome: &Outcome,
) -> anyhow::Result<ViewNode> {
    rec.log_static(
        path(&["chosen", "summary"]),
        &TextDocument::from_markdown(crate::report::render(
            scenario,
            outcome,
            crate::report::Format::Markdown,
        )?),
    )?;
    Ok(Node::view(
        "sweeps/chosen/summary".into(),
        "TextDocument",
        "Summary",
        path(&["chosen", "summary"]),
    ))
}
