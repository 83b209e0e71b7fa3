//! `sweeps.rrd`: one tab per stage with the Index plots, the partial and modal frequencies
//! and the damping ratios against the swept value, and the `Chosen design` tab with the
//! transmissibility and the written summary.

use rerun::components::MarkerShape;
use rerun::{
    EntityPath, RecordingStream, Scalars, SeriesLines, SeriesPoints, TextDocument, TimeColumn,
};

use super::blueprint::{Node, PlotData, ViewNode, place_legend, send_blueprint};
use super::style::{
    CHOSEN_COLOR, CHOSEN_RUN_COLOR, FEASIBLE_COLOR, LIMIT_COLOR, Rgba, SEED_MARKERS, START_COLOR,
    capitalise, lighten, limit_name, path, ranges_text, send_points_style, send_series_style,
    speed_color, value_label,
};
use super::{CURSOR_HOME, SWEEP_TIMELINE, SWEEPS_APP, TRANSMISSIBILITY_POINTS};
use crate::method::indexes::{INDEX_INFO, engineering_units};
use crate::method::outcome::{Limit, Outcome, StageResult};
use crate::method::plan::Stage;
use crate::scenario::{Plan, Scenario};
use crate::vehicle::{LinearCorner, Load, Suspension};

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
            Stage::Stiffness | Stage::Design | Stage::Map => &[
                ("stiffness_N_per_mm", 1.0, "N/mm"),
                ("stiffness_N_per_m", 1e3, "N/m"),
            ],
            Stage::Damping => &[
                ("damping_N_s_per_m", 1e3, "N·s/m"),
                ("damping_mN_s_per_m", 1e6, "mN·s/m"),
            ],
            Stage::Ratio => &[
                ("ratio_x100", 100.0, "r × 100"),
                ("ratio_x10000", 1e4, "r × 10000"),
            ],
        };
        let quantity = match stage {
            Stage::Stiffness | Stage::Design | Stage::Map => "stiffness",
            Stage::Damping => "damping",
            Stage::Ratio => "ratio",
        };
        let distinct = |f: f64| {
            let mut v: Vec<i64> = values.iter().map(|x| (x * f).round() as i64).collect();
            v.sort_unstable();
            v.windows(2).all(|w| w[0] != w[1])
        };
        let &(timeline, factor, unit) = candidates
            .iter()
            .find(|c| distinct(c.1))
            .unwrap_or(candidates.last().expect("candidates"));
        Axis {
            timeline,
            factor,
            unit,
            quantity,
        }
    }

    fn x(&self, value: f64) -> i64 {
        (value * self.factor).round() as i64
    }
}

use crate::look::SEED_CURVES;

/// Min, median and max over the seeds of each index (NaN where every seed diverged).
fn band(seeds: &[[f64; 7]]) -> [[f64; 7]; 3] {
    let mut out = [[f64::NAN; 7]; 3];
    for j in 0..7 {
        if let Some(s) = crate::method::outcome::Spread::of(seeds.iter().map(|s| s[j])) {
            (out[0][j], out[1][j], out[2][j]) = (s.min, s.median, s.max);
        }
    }
    out
}

/// How a limit is written on its plot: the title's suffix and the line's legend name.
fn limit_label(limit: Limit, bound: f64) -> (String, String) {
    match limit {
        Limit::Index3TireLoad => (format!("< {bound}"), format!("cap {bound} (Index3)")),
        Limit::Index4TopOut => (format!("< {bound}"), format!("limit {bound} mm (tops out)")),
        Limit::Index5BumpStop => (
            format!("> −{}", -bound),
            format!("limit −{} mm (bump stop)", -bound),
        ),
        // These bound no index and are never drawn on an index plot.
        Limit::BumpStopForce | Limit::TimeOffGround => {
            (format!("< {bound}"), limit.short_name().to_string())
        }
    }
}

/// One stage's tab, remembered for the blueprint.
struct StageTab {
    stage: Stage,
    title: String,
    views: Vec<Node>,
}

/// Scalars of `rows.len()` rows with `width` series each (row-major) on the sweep timelines.
fn send_sweep_rows(
    rec: &RecordingStream,
    p: &EntityPath,
    axis: &Axis,
    xs: &[i64],
    values: Vec<f64>,
    width: usize,
) -> anyhow::Result<()> {
    debug_assert_eq!(values.len(), xs.len() * width);
    rec.send_columns(
        p.clone(),
        [
            TimeColumn::new_sequence(SWEEP_TIMELINE, xs.to_vec()),
            TimeColumn::new_sequence(axis.timeline, xs.to_vec()),
        ],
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
    send_points_style(
        rec,
        p,
        &vec![name.to_string(); n],
        &vec![CHOSEN_COLOR; n],
        MarkerShape::Diamond,
        6.0,
    )
}

/// An x range around `xs` that starts and ends on round numbers (half a power of ten of the
/// span), with some room at either end.
fn nice_range(xs: &[i64]) -> (i64, i64) {
    let (mut lo, mut hi) = (
        *xs.iter().min().unwrap_or(&0) as f64,
        *xs.iter().max().unwrap_or(&0) as f64,
    );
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

/// The sweeps recording while its stages arrive; the layout is sent at the end, when every
/// tab is known.
pub(super) struct Sweeps {
    pub(super) rec: RecordingStream,
    id: String,
    tabs: Vec<StageTab>,
    map_tab: Option<Node>,
    design_tab: Option<Node>,
}

impl Sweeps {
    pub(super) fn new(rec: RecordingStream, id: &str) -> anyhow::Result<Self> {
        // The viewer starts the time cursor at the first row it reads (and may play until the
        // blueprint, written last, pauses it): start it far left of every plot so no cursor
        // line crosses them.
        rec.send_columns(
            path(&["cursor_home"]),
            [TimeColumn::new_sequence(SWEEP_TIMELINE, [CURSOR_HOME])],
            Scalars::new([f64::NAN]).columns_of_unit_batches()?,
        )?;
        Ok(Self {
            rec,
            id: id.to_string(),
            tabs: vec![],
            map_tab: None,
            design_tab: None,
        })
    }

    /// One stage's tab: the Index plots, the frequencies and damping ratios, the header.
    pub(super) fn write_stage(
        &mut self,
        scenario: &Scenario,
        st: &StageResult,
    ) -> anyhow::Result<()> {
        if st.stage == Stage::Map {
            self.map_tab = Some(super::map::write(&self.rec, st, map_header(scenario, st))?);
            return Ok(());
        }
        let rec = &self.rec;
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
        let mut speed_names: Vec<String> = Vec::new();
        let mut speed_colors: Vec<Rgba> = Vec::new();
        let mut speed_markers: Vec<MarkerShape> = Vec::new();
        for (si, v) in scenario.speeds_kmh.iter().enumerate() {
            for (ei, seed) in scenario.seeds.iter().enumerate() {
                speed_names.push(if n_seeds > 1 {
                    format!("{v} km/h · seed {seed}")
                } else {
                    format!("{v} km/h")
                });
                speed_colors.push(lighten(
                    speed_color(si, n_sp),
                    0.55 * ei as f64 / n_seeds as f64,
                ));
                speed_markers.push(SEED_MARKERS[ei % SEED_MARKERS.len()]);
            }
        }
        // One design: every point is the choice, so no bar and no marker, and larger points.
        let single = stage == Stage::Design;
        let feasible_name = if st.ranges.is_empty() || single {
            None
        } else {
            Some("feasible".to_string())
        };
        let marker = if single { 6.0 } else { 2.5 };

        // values[point][series][index], engineering units; a diverged cell is NaN (a gap).
        let mut table: Vec<Vec<[f64; 7]>> = st
            .points
            .iter()
            .map(|p| {
                p.cells
                    .iter()
                    .map(|c| {
                        if c.diverged {
                            [f64::NAN; 7]
                        } else {
                            engineering_units(&c.indexes)
                        }
                    })
                    .collect()
            })
            .collect();
        let mut n_series = n_series;
        if n_seeds > SEED_CURVES {
            // Many seeds: per speed, the band between the seeds' min and max and their median.
            table = table
                .iter()
                .map(|row| row.chunks(n_seeds).flat_map(band).collect())
                .collect();
            n_series = 3 * n_sp;
            (speed_names, speed_colors, speed_markers) = (Vec::new(), Vec::new(), Vec::new());
            for (si, v) in scenario.speeds_kmh.iter().enumerate() {
                let c = speed_color(si, n_sp);
                for (name, color, marker) in [
                    (
                        format!("{v} km/h · min–max of {n_seeds} seeds"),
                        lighten(c, 0.5),
                        MarkerShape::Down,
                    ),
                    (format!("{v} km/h · median"), c, MarkerShape::Circle),
                    (
                        format!("{v} km/h · min–max of {n_seeds} seeds"),
                        lighten(c, 0.5),
                        MarkerShape::Up,
                    ),
                ] {
                    speed_names.push(name);
                    speed_colors.push(color);
                    speed_markers.push(marker);
                }
            }
        }

        let mut index_plots = Vec::new();
        for (j, info) in INDEX_INFO.iter().enumerate() {
            // The limit on this index, if any: its bound in the plot's unit and its labels.
            let limit = Limit::on_index(scenario, j)
                .and_then(|l| l.bound(scenario).map(|b| (l, b.1)))
                .map(|(l, y)| (y, limit_label(l, y)));
            let plain = format!("{} · {} [{}]", info.name(), info.title, info.symbol);
            let title = match &limit {
                Some((_, (suffix, _))) => format!("{plain} · {suffix}"),
                None => plain,
            };
            let base = format!("index{}", j + 1);
            let mut plot = PlotData::default();
            // Curves, one per speed and seed.
            let p = path(&[sname, &base, "speeds"]);
            let flat: Vec<f64> = table
                .iter()
                .flat_map(|row| row.iter().map(move |v| v[j]))
                .collect();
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
                plot.series.push(
                    xs.iter()
                        .zip(&table)
                        .map(|(&x, row)| (x as f64, row[si][j]))
                        .collect(),
                );
            }
            speed_names.iter().for_each(|n| plot.name(n));
            // The limit.
            if let Some((y, (_, name))) = limit {
                let p = path(&[sname, &base, "limit"]);
                send_sweep_rows(rec, &p, &axis, &[xr.0, xr.1], vec![y, y], 1)?;
                send_series_style(rec, &p, &[name.clone()], &[LIMIT_COLOR], 2.0, None)?;
                plot.series.push(vec![(xrf.0, y), (xrf.1, y)]);
                plot.name(&name);
            }
            // Feasible ranges as a bar under the curves, the choice as markers.
            self.send_feasible(
                &[sname, &base],
                &axis,
                st,
                feasible_name.as_deref(),
                &mut plot,
            )?;
            let p = path(&[sname, &base, "chosen"]);
            if !single {
                send_chosen(
                    rec,
                    &p,
                    &axis,
                    xr,
                    x_chosen,
                    table[st.chosen].iter().map(|v| v[j]).collect(),
                    &chosen_name,
                )?;
                plot.name(&chosen_name);
            }
            index_plots.push((
                format!("sweeps/{sname}/{base}"),
                title,
                path(&[sname, &base]),
                plot,
            ));
        }

        // Partial and modal frequencies and damping ratios, empty and full.
        let summaries: Vec<[crate::vehicle::FrequencySummary; 2]> =
            st.points.iter().map(|p| p.frequency().loads).collect();
        // Empty and full share a name (one legend line per kind); empty is lighter, with circles.
        let kinds = ["partial", "body mode", "wheel-hop mode"];
        let mut mode_plots = Vec::new();
        let base_colors: [Rgba; 3] = [
            [66, 133, 244, 255],
            [250, 190, 20, 255],
            [60, 200, 110, 255],
        ];
        let mut names = Vec::new();
        let mut colors = Vec::new();
        for (k, kind) in kinds.iter().enumerate() {
            for load in Load::BOTH {
                names.push(kind.to_string());
                colors.push(if load == Load::Empty {
                    lighten(base_colors[k], 0.55)
                } else {
                    base_colors[k]
                });
            }
        }
        let pick = |s: &[crate::vehicle::FrequencySummary; 2], freq: bool| -> [f64; 6] {
            let mut o = [0.0; 6];
            for (li, f) in s.iter().enumerate() {
                let v = if freq {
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
        };
        // (entity, title, frequencies or damping ratios, which of the six series)
        let mode_views: [(&str, &str, bool, std::ops::Range<usize>); 3] = [
            (
                "frequency",
                "Partial & body-mode frequency [Hz]",
                true,
                0..4,
            ),
            ("wheel_hop", "Wheel-hop frequency [Hz]", true, 4..6),
            (
                "damping_ratio",
                "Damping ratios [–] · light ○ empty, dark □ full",
                false,
                0..6,
            ),
        ];
        for (key, title, freq, sel) in mode_views {
            let mut plot = PlotData::default();
            let p = path(&[sname, key, "modes"]);
            let rows: Vec<Vec<f64>> = summaries
                .iter()
                .map(|s| pick(s, freq)[sel.clone()].to_vec())
                .collect();
            let n = sel.len();
            send_sweep_rows(
                rec,
                &p,
                &axis,
                &xs,
                rows.iter().flatten().copied().collect(),
                n,
            )?;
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
                plot.series.push(
                    xs.iter()
                        .zip(&rows)
                        .map(|(&x, r)| (x as f64, r[k]))
                        .collect(),
                );
            }
            names[sel.clone()].iter().for_each(|n| plot.name(n));
            self.send_feasible(
                &[sname, key],
                &axis,
                st,
                feasible_name.as_deref(),
                &mut plot,
            )?;
            let p = path(&[sname, key, "chosen"]);
            if !single {
                send_chosen(
                    rec,
                    &p,
                    &axis,
                    xr,
                    x_chosen,
                    rows[st.chosen].clone(),
                    &chosen_name,
                )?;
                plot.name(&chosen_name);
            }
            mode_plots.push((
                format!("sweeps/{sname}/{key}"),
                title.to_string(),
                path(&[sname, key]),
                plot,
            ));
        }
        let mut views: Vec<Node> = place_legend(index_plots, xr)
            .into_iter()
            .map(Node::View)
            .collect();
        // The legend of the modes goes with the damping ratios (the only plot with all three).
        let mut modes = mode_plots.into_iter().map(|(key, title, origin, plot)| {
            let fit = plot.fit(xrf);
            (
                ViewNode::plot(
                    key.clone(),
                    title.clone(),
                    origin.clone(),
                    xr,
                    fit.0,
                    key.ends_with("damping_ratio"),
                ),
                key,
            )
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
        rec.log_static(
            path(&[sname, "about"]),
            &TextDocument::from_markdown(stage_header(scenario, st, number)),
        )?;
        let title = match stage {
            Stage::Design => format!("Design · x: {} [{}]", axis.quantity, axis.unit),
            _ => format!(
                "{number} · {} · x: {} [{}]",
                capitalise(sname),
                axis.quantity,
                axis.unit
            ),
        };
        self.tabs.push(StageTab {
            stage,
            title,
            views,
        });
        Ok(())
    }

    /// The feasible ranges of a stage as a thick bar just below the plotted curves.
    fn send_feasible(
        &self,
        base: &[&str],
        axis: &Axis,
        st: &StageResult,
        name: Option<&str>,
        plot: &mut PlotData,
    ) -> anyhow::Result<()> {
        let Some(name) = name else { return Ok(()) };
        let ys: Vec<f64> = plot
            .series
            .iter()
            .flatten()
            .map(|p| p.1)
            .filter(|y| y.is_finite())
            .collect();
        let (lo, hi) = ys
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| {
                (a.min(y), b.max(y))
            });
        if !lo.is_finite() {
            return Ok(());
        }
        let span = if hi > lo {
            hi - lo
        } else {
            lo.abs().max(1.0) * 0.2
        };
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
        send_sweep_rows(&self.rec, &p, axis, &xs, vs, 1)?;
        send_series_style(
            &self.rec,
            &p,
            &[name.to_string()],
            &[FEASIBLE_COLOR],
            7.0,
            Some((MarkerShape::Square, 4.0)),
        )?;
        let mut bar = Vec::new();
        for (x, v) in xs.iter().zip(st.ranges.iter().flat_map(|_| [y, y])) {
            bar.push((*x as f64, v));
        }
        plot.series.push(bar);
        plot.name(name);
        Ok(())
    }

    /// The `Design` tab: transmissibility of the chosen (and the initial) design and a summary.
    pub(super) fn write_design(
        &mut self,
        scenario: &Scenario,
        outcome: &Outcome,
    ) -> anyhow::Result<()> {
        let rec = &self.rec;
        let fs: Vec<f64> = (0..TRANSMISSIBILITY_POINTS)
            .map(|i| 0.1 * 300f64.powf(i as f64 / (TRANSMISSIBILITY_POINTS - 1) as f64))
            .collect();
        // A first row at 0 Hz (NaN) so the axis numbers from 0.
        let fs: Vec<f64> = std::iter::once(0.0).chain(fs).collect();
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
        let quantities: [(&str, &str, fn(&crate::vehicle::Transmissibility) -> f64); 3] = [
            (
                "body_acceleration",
                "|sprung acceleration / road| [1/s²]",
                |t| t.sprung_acceleration_per_m,
            ),
            ("deflection", "|suspension deflection / road| [–]", |t| {
                t.deflection
            }),
            ("tire_load", "|tire load coefficient / road| [1/m]", |t| {
                t.tire_load_coefficient_per_m
            }),
        ];
        let xr = (0i64, 30_000i64);
        let freq_axis = Axis {
            timeline: "frequency_mHz",
            factor: 1e3,
            unit: "mHz",
            quantity: "frequency",
        };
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
                        let v = if f > 0.0 {
                            get(&corner.transmissibility(f))
                        } else {
                            f64::NAN
                        };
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
        rec.log_static(
            path(&["chosen", "summary"]),
            &TextDocument::from_markdown(crate::report::render(
                scenario,
                outcome,
                crate::report::Format::Markdown,
            )?),
        )?;
        views.push(Node::View(Node::view(
            "sweeps/chosen/summary".into(),
            "TextDocument",
            "Summary",
            path(&["chosen", "summary"]),
        )));
        self.design_tab = Some(Node::grid(
            "sweeps/chosen".into(),
            "Chosen design",
            views,
            2,
        ));
        Ok(())
    }

    /// The layout: one tab per stage, then the chosen design.
    pub(super) fn blueprint(&mut self) -> anyhow::Result<()> {
        let mut tabs: Vec<Node> = Vec::new();
        for t in self.tabs.drain(..) {
            let key = format!("sweeps/{}", t.stage.as_str());
            let about = Node::view(
                format!("{key}/about"),
                "TextDocument",
                "About this stage",
                path(&[t.stage.as_str(), "about"]),
            );
            let grid = Node::grid(
                format!("{key}/grid"),
                "Indexes, frequencies, damping ratios",
                t.views,
                3,
            );
            tabs.push(Node::vertical(
                key,
                t.title,
                vec![Node::View(about), grid],
                vec![1.0, 13.0],
            ));
        }
        tabs.extend(self.map_tab.take());
        if let Some(d) = self.design_tab.take() {
            tabs.push(d);
        }
        let root = Node::tabs("sweeps-root".into(), "suspviz sweeps", tabs, 0);
        send_blueprint(
            &self.rec,
            SWEEPS_APP,
            &format!("{}-sweeps-blueprint", self.id),
            &root,
            SWEEP_TIMELINE,
        )
    }
}

/// The line above a stage's plots: what is fixed, the choice, the feasible range and its edges.
fn stage_header(s: &Scenario, st: &StageResult, number: usize) -> String {
    let p0 = &st.points[0].suspension;
    let fixed = match st.stage {
        Stage::Stiffness => format!(
            "damping {:.2} N·s/mm",
            p0.equivalent_damping_ns_per_m() / 1e3
        ),
        Stage::Damping => format!("stiffness {:.1} N/mm", p0.stiffness_n_per_m / 1e3),
        Stage::Ratio => format!(
            "stiffness {:.1} N/mm, damping {:.2} N·s/mm (geometric mean)",
            p0.stiffness_n_per_m / 1e3,
            (p0.tension_damping_ns_per_m * p0.compression_damping_ns_per_m).sqrt() / 1e3
        ),
        Stage::Design | Stage::Map => "one design".into(),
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
        format!(
            "**no feasible point** (the least violating is marked; binding: {})",
            st.binding.map_or("-", |l| l.describe())
        )
    } else {
        let edges: Vec<String> = st
            .ranges
            .iter()
            .map(|r| format!("{} – {}", limit_name(r.low_limit), limit_name(r.high_limit)))
            .collect();
        format!(
            "feasible **{}** (green bar; edges: {})",
            ranges_text(st.stage, &st.ranges),
            edges.join("; ")
        )
    };
    let seeds = if s.seeds.len() > SEED_CURVES {
        format!(
            " Per speed, the median of the {} seeds and the band between their min and max (▽ min, △ max).",
            s.seeds.len()
        )
    } else if s.seeds.len() > 1 {
        format!(
            " One curve per speed and seed ({} seeds: lighter colours and other markers).",
            s.seeds.len()
        )
    } else {
        String::new()
    };
    if st.stage == Stage::Design {
        let d = &c.suspension;
        let verdict = if c.feasible {
            "meets every limit at every speed and seed".to_string()
        } else {
            format!(
                "**violates {}**",
                st.binding.map_or("a limit", |l| l.describe())
            )
        };
        return format!(
            "**Design** {:.1} N/mm, tension {:.2} / compression {:.2} N·s/mm: {verdict}. One point per speed.{seeds}",
            d.stiffness_n_per_m / 1e3,
            d.tension_damping_ns_per_m / 1e3,
            d.compression_damping_ns_per_m / 1e3
        );
    }
    let stage = if st.stage == Stage::Design {
        "Design".to_string()
    } else {
        format!("Stage {number} · {}", st.stage.as_str())
    };
    format!("**{stage}** at {fixed}: chosen **{chosen}** ◆ — {feasible}.{seeds}")
}

/// The line above the map: grid, fixed parameter, feasible share, best point, the stages.
fn map_header(s: &Scenario, st: &StageResult) -> String {
    let r = crate::report::map_report(s, st);
    let best = match &r.best {
        Some(b) => format!(
            "map's best (pink) **{:.1} N/mm, {:.2} / {:.2} N·s/mm**, objective {:.4}",
            b.stiffness_n_per_mm,
            b.tension_damping_ns_per_mm,
            b.compression_damping_ns_per_mm,
            b.objective
        ),
        None => format!(
            "**no feasible point** (binding: {})",
            r.binding_limit.map_or("-", |l| l.describe())
        ),
    };
    let seq = r.sequential.as_ref().map_or(String::new(), |q| {
        let d = q.best_vs_sequential_percent.map_or(String::new(), |d| {
            format!(": the map's best is {d:+.2} % on the objective")
        });
        format!(
            " The stages' path is in blue, their choice (orange, last) has objective {:.4}{d}.",
            q.objective
        )
    });
    format!(
        "**Map** {} × {} points at {} {:.3} {}: **{:.1} %** feasible (white outline; infeasible cells dimmed; at least {:.0} % of the seeds at each speed); {best}. Contours: each limit's margin = 0.{seq}",
        r.x_values.len(),
        r.y_values.len(),
        r.fixed,
        r.fixed_value,
        r.fixed_unit,
        100.0 * r.feasible_fraction,
        100.0 * r.feasible_share_required
    )
}
