//! `sweeps.rrd` of a two-axle matching (application id `suspviz-sweeps`, timeline `sweep`
//! and the swept quantity's): a tab per sweep (`Stiffness · rear`, …) with both axles'
//! Index1–5 against the swept value (the swept axle's row first, the other's under it, so the
//! other axle's binding indexes are at hand), the seat's a_w, with `[damage]` each axle's
//! damage over the initial selection's, and the objective, one curve per speed, the limits as
//! red lines, the feasible band and the chosen point; a map tab: the grid's points (green
//! where feasible), with `[damage]` each point's worst damage ratio, each limit's zero
//! contour labelled with its axle, the line of equal front and rear frequency, the stages'
//! path and the best point; with `[damage]` and time series a `Load spectra` tab per axle.
//!
//! Entities: `/sweep<k>/<front|rear>/index<1..5>/{speeds,limit,feasible,chosen}`,
//! `/sweep<k>/vehicle/{seat,damage,objective}/…`; `/map/{points,relative_damage,
//! limits/<limit>,equal_frequency,path,best,axes}`; `/spectra/<axle>/<signal>/<load>`.

use rerun::{LineStrips2D, Points2D, RecordingStream, Scalars, TextDocument, TimeColumn};

use super::super::blueprint::{Node, Plot, PlotData, send_blueprint};
use super::super::plot::StagePlots;
use super::super::style::{
    CHOSEN_RUN_COLOR, LIMIT_COLOR, Rgba, START_COLOR, capitalise, damage_title, path,
    send_series_style, speed_color,
};
use super::super::{CURSOR_HOME, SWEEP_TIMELINE, SWEEPS_APP};
use crate::method::vehicle::map::VehicleMap;
use crate::method::vehicle::matching::VehicleStage;
use crate::method::vehicle::{VehicleCell, VehicleStudy};
use crate::report::view::spectra::SpectraReport;
use crate::scenario::two_axle::VehicleScenario;
use crate::vehicle::{Axle, Load};

/// A quantity of a cell drawn against the swept value: its key, title, and how the seeds of
/// one speed combine (the worst for a limit, else the mean).
struct Quantity {
    key: &'static str,
    title: &'static str,
    get: fn(&VehicleCell, Axle) -> f64,
    /// `Some(true)`: the seeds' maximum; `Some(false)`: their minimum; `None`: their mean.
    worst: Option<bool>,
}

const AXLE_QUANTITIES: [Quantity; 5] = [
    Quantity {
        key: "index1",
        title: "Index1: RMS body acceleration above the axle, empty [m/s²]",
        get: |c, a| c.axle(a).indexes.index1,
        worst: None,
    },
    Quantity {
        key: "index2",
        title: "Index2: RMS body acceleration above the axle, full [m/s²]",
        get: |c, a| c.axle(a).indexes.index2,
        worst: None,
    },
    Quantity {
        key: "index3",
        title: "Index3: RMS tire load coefficient [–]",
        get: |c, a| c.axle(a).indexes.index3,
        worst: None,
    },
    Quantity {
        key: "index4",
        title: "Index4: least compression, empty [mm] (< 0: does not top out)",
        get: |c, a| c.axle(a).indexes.index4 * 1e3,
        worst: Some(true),
    },
    Quantity {
        key: "index5",
        title: "Index5: most compression, full [mm] (> −travel: off the bump stop)",
        get: |c, a| c.axle(a).indexes.index5 * 1e3,
        worst: Some(false),
    },
];

/// The seeds of each speed combined, per point: one row per point, one series per speed.
fn per_speed(
    st: &VehicleStage,
    n_seeds: usize,
    get: impl Fn(&VehicleCell) -> f64,
    worst: Option<bool>,
) -> Vec<f64> {
    st.points
        .iter()
        .flat_map(|p| {
            p.cells
                .chunks(n_seeds)
                .map(|cells| {
                    let v: Vec<f64> = cells.iter().filter(|c| !c.diverged).map(&get).collect();
                    if v.is_empty() {
                        return f64::NAN;
                    }
                    match worst {
                        Some(true) => v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                        Some(false) => v.iter().copied().fold(f64::INFINITY, f64::min),
                        None => v.iter().sum::<f64>() / v.len() as f64,
                    }
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

/// Two quantities of each cell, the worst seed at each speed: per point the first's speeds
/// then the second's, with their series names (`groups` tells them apart) and colours (the
/// second lighter).
fn paired(
    st: &VehicleStage,
    speeds_kmh: &[f64],
    n_seeds: usize,
    groups: [&str; 2],
    get: [&dyn Fn(&VehicleCell) -> f64; 2],
) -> (Vec<f64>, Vec<String>, Vec<Rgba>) {
    let n = speeds_kmh.len();
    let mut names = Vec::new();
    let mut colors = Vec::new();
    for (g, group) in groups.iter().enumerate() {
        for (i, v) in speeds_kmh.iter().enumerate() {
            names.push(format!("{v} km/h, {group}"));
            colors.push(if g == 0 {
                speed_color(i, n)
            } else {
                super::super::style::lighten(speed_color(i, n), 0.4)
            });
        }
    }
    let [a, b] = get.map(|f| per_speed(st, n_seeds, f, Some(true)));
    let values = a
        .chunks(n)
        .zip(b.chunks(n))
        .flat_map(|(a, b)| a.iter().chain(b).copied().collect::<Vec<_>>())
        .collect();
    (values, names, colors)
}

/// One plot of a sweep's tab: the curves per speed, a limit line, the feasible band and the
/// chosen point.
#[allow(clippy::too_many_arguments)]
fn plot(
    rec: &RecordingStream,
    sp: &StagePlots,
    base: &[&str],
    title: String,
    values: Vec<f64>,
    width: usize,
    names: Vec<String>,
    colors: Vec<Rgba>,
    limit: Option<f64>,
) -> anyhow::Result<Node> {
    let p = path(&[base, &["speeds"]].concat());
    send_series_style(
        rec,
        &p,
        &names,
        &colors,
        2.0,
        Some((rerun::components::MarkerShape::Circle, sp.marker)),
    )?;
    let mut data = PlotData::default();
    data.series = (0..width)
        .map(|j| {
            sp.xs
                .iter()
                .zip(values.iter().skip(j).step_by(width))
                .map(|(&x, &v)| (x as f64, v))
                .collect()
        })
        .collect();
    for n in &names {
        data.name(n);
    }
    let chosen: Vec<f64> = values[sp.chosen * width..(sp.chosen + 1) * width].to_vec();
    sp.send_rows(rec, &p, values, width)?;
    if let Some(l) = limit {
        let lp = path(&[base, &["limit"]].concat());
        send_series_style(rec, &lp, &["limit".into()], &[LIMIT_COLOR], 2.0, None)?;
        rec.send_columns(
            lp,
            [
                TimeColumn::new_sequence(SWEEP_TIMELINE, [sp.xr.0, sp.xr.1]),
                TimeColumn::new_sequence(sp.axis_timeline(), [sp.xr.0, sp.xr.1]),
            ],
            Scalars::new([l, l]).columns_of_unit_batches()?,
        )?;
        data.name("limit");
    }
    sp.send_marks(rec, base, chosen, &mut data)?;
    let (corner, _) = data.fit(sp.xr_f64());
    let plot = Plot {
        key: format!("sweeps/{}", base.join("/")),
        title,
        origin: path(base),
        data,
    };
    Ok(Node::View(plot.view(sp.xr, corner, true)))
}

/// One sweep's tab.
fn sweep_tab(
    rec: &RecordingStream,
    s: &VehicleScenario,
    k: usize,
    st: &VehicleStage,
) -> anyhow::Result<Node> {
    let values: Vec<f64> = st.points.iter().map(|p| p.value).collect();
    let ranges = st.ranges.iter().map(|r| (r.low, r.high)).collect();
    let sp = StagePlots::from_parts(st.stage, &values, st.chosen, ranges);
    let key = format!("sweep{k}");
    let n = s.speeds_kmh.len();
    let n_seeds = s.seeds.len();
    let names: Vec<String> = s.speeds_kmh.iter().map(|v| format!("{v} km/h")).collect();
    let colors: Vec<Rgba> = (0..n).map(|i| speed_color(i, n)).collect();
    let other = match st.axle() {
        Axle::Front => Axle::Rear,
        Axle::Rear => Axle::Front,
    };
    let mut rows = Vec::new();
    for a in [st.axle(), other] {
        let mut views = Vec::new();
        for q in &AXLE_QUANTITIES {
            let limit = match q.key {
                "index3" => s.limits.tire_load_cap,
                "index4" => Some(0.0),
                "index5" => Some(-s.vehicle.axle(a).travel_m * 1e3),
                _ => None,
            };
            views.push(plot(
                rec,
                &sp,
                &[&key, a.as_str(), q.key],
                format!("{} axle · {}", capitalise(a.as_str()), q.title),
                per_speed(st, n_seeds, |c| (q.get)(c, a), q.worst),
                n,
                names.clone(),
                colors.clone(),
                limit,
            )?);
        }
        rows.push(Node::grid(
            format!("sweeps/{key}/{}", a.as_str()),
            format!("{} axle", capitalise(a.as_str())),
            views,
            5,
        ));
    }
    let mut views = Vec::new();
    if s.vehicle.seat.is_some() {
        let seat = |l: Load| {
            move |c: &VehicleCell| c.stats[l].seat.map_or(f64::NAN, |x| x.weighted_rms_m_s2)
        };
        let (values, names2, colors2) = paired(
            st,
            &s.speeds_kmh,
            n_seeds,
            ["empty", "full"],
            [&seat(Load::Empty), &seat(Load::Full)],
        );
        views.push(plot(
            rec,
            &sp,
            &[&key, "vehicle", "seat"],
            "Seat a_w (ISO 2631-1 Wk), worst seed [m/s²]; light: full".into(),
            values,
            2 * n,
            names2,
            colors2,
            s.limits.seat_weighted_rms_m_s2,
        )?);
    }
    if s.damage.is_some() {
        // Each axle's worst damage ratio to the initial selection's, per point and speed
        // (the worst seed, load and force: what limits.relative_damage caps).
        let damage =
            |a: Axle| move |c: &VehicleCell| c.axle(a).worst_relative_damage().unwrap_or(f64::NAN);
        let (mut values, mut names2, mut colors2) = paired(
            st,
            &s.speeds_kmh,
            n_seeds,
            ["front", "rear"],
            [&damage(Axle::Front), &damage(Axle::Rear)],
        );
        let mut width = 2 * n;
        let shares = s.damage.as_ref().is_some_and(|d| d.speed_shares.is_some());
        if shares {
            // With speed_shares the ratio is one value over all the speeds (every speed's
            // cell holds it): each axle's first speed's series alone, named for what it is.
            let keep = [0, n];
            values = values
                .chunks(2 * n)
                .flat_map(|row| keep.map(|k| row[k]))
                .collect();
            names2 = ["front", "rear"]
                .map(|a| format!("share-weighted, {a}"))
                .to_vec();
            colors2 = keep.map(|k| colors2[k]).to_vec();
            width = 2;
        }
        views.push(plot(
            rec,
            &sp,
            &[&key, "vehicle", "damage"],
            format!(
                "{} over the initial selection's, worst seed, load and force [–]; light: rear",
                damage_title(shares)
            ),
            values,
            width,
            names2,
            colors2,
            s.limits.relative_damage_cap,
        )?);
    }
    let objective: Vec<f64> = st.points.iter().map(|p| p.objective).collect();
    views.push(plot(
        rec,
        &sp,
        &[&key, "vehicle", "objective"],
        format!(
            "Objective: {} comfort empty, full and both axles' road holding, normalised (lower is better)",
            s.objective.as_str()
        ),
        objective,
        1,
        vec!["objective".into()],
        vec![START_COLOR],
        None,
    )?);
    // Side by side: the seat, the damage (with [damage]) and the objective.
    let columns = views.len() as u32;
    rows.push(Node::grid(
        format!("sweeps/{key}/vehicle"),
        "Vehicle",
        views,
        columns,
    ));
    Ok(Node::grid(
        format!("sweeps/{key}"),
        format!("{} · {}", capitalise(st.stage.as_str()), st.axle().as_str()),
        rows,
        1,
    ))
}

/// The map's tab: a 2D view in the axes' units, scaled to a unit square.
fn map_tab(rec: &RecordingStream, st: &VehicleStage, m: &VehicleMap) -> anyhow::Result<Node> {
    let (x0, x1) = bounds(&m.x_values);
    let (y0, y1) = bounds(&m.y_values);
    let at = |x: f64, y: f64| {
        (
            (10.0 * (x - x0) / (x1 - x0)) as f32,
            (10.0 * (y1 - y) / (y1 - y0)) as f32,
        )
    };
    let ny = m.y_values.len();
    let pos: Vec<(f32, f32)> = (0..st.points.len())
        .map(|p| at(m.x_values[p / ny], m.y_values[p % ny]))
        .collect();
    let colors: Vec<Rgba> = st
        .points
        .iter()
        .map(|p| {
            if p.feasible {
                [60, 170, 80, 255]
            } else {
                [150, 150, 150, 160]
            }
        })
        .collect();
    rec.log_static(
        path(&["map", "points"]),
        &Points2D::new(pos.clone())
            .with_colors(colors)
            .with_radii([0.12]),
    )?;
    // With [damage]: each point's worst ratio to the initial selection's, coloured on the
    // heatmaps' scale over the map's span and labelled (the layer the cap bounds).
    let known: Vec<f64> = m.relative_damage.iter().flatten().copied().collect();
    if !known.is_empty() {
        let (lo, hi) = bounds(&known);
        // A point that diverged everywhere is grey.
        let colors: Vec<Rgba> = m
            .relative_damage
            .iter()
            .map(|d| match d {
                Some(d) => {
                    let [r, g, b] = crate::look::scale_color((d - lo) / (hi - lo));
                    [r, g, b, 255]
                }
                None => [150, 150, 150, 160],
            })
            .collect();
        let labels: Vec<String> = m
            .relative_damage
            .iter()
            .map(|d| d.map_or("diverged".into(), |d| format!("× {d:.2}")))
            .collect();
        rec.log_static(
            path(&["map", "relative_damage"]),
            &Points2D::new(pos.clone())
                .with_colors(colors)
                .with_radii([0.2])
                .with_labels(labels)
                .with_draw_order(5.0),
        )?;
    }
    let seg = |s: &[[(f64, f64); 2]]| -> Vec<Vec<(f32, f32)>> {
        s.iter()
            .map(|[a, b]| vec![at(a.0, a.1), at(b.0, b.1)])
            .collect()
    };
    let palette: [Rgba; 6] = [
        [220, 50, 47, 255],
        [38, 139, 210, 255],
        [211, 54, 130, 255],
        [181, 137, 0, 255],
        [42, 161, 152, 255],
        [108, 113, 196, 255],
    ];
    for (li, (l, segs)) in m.contours.iter().enumerate() {
        if segs.is_empty() {
            continue;
        }
        let label = l.describe();
        rec.log_static(
            path(&["map", "limits", &format!("limit{li}")]),
            &LineStrips2D::new(seg(segs))
                .with_colors([palette[li % palette.len()]])
                .with_radii([0.05])
                .with_labels([label])
                .with_draw_order(20.0),
        )?;
    }
    if !m.equal_frequency.is_empty() {
        rec.log_static(
            path(&["map", "equal_frequency"]),
            &LineStrips2D::new(seg(&m.equal_frequency))
                .with_colors([[90u8, 90, 90, 255]])
                .with_radii([0.03])
                .with_labels(["rear f = front f (full)"])
                .with_draw_order(19.0),
        )?;
    }
    if !m.path.is_empty() {
        let strip: Vec<(f32, f32)> = m.path.iter().map(|&(x, y)| at(x, y)).collect();
        rec.log_static(
            path(&["map", "path"]),
            &LineStrips2D::new([strip])
                .with_colors([START_COLOR])
                .with_radii([0.06])
                .with_labels(["the stages' path"])
                .with_draw_order(25.0),
        )?;
    }
    let best = st.chosen_point();
    let (bx, by) = (m.x.value(&best.designs), m.y.value(&best.designs));
    rec.log_static(
        path(&["map", "best"]),
        &Points2D::new([at(bx, by)])
            .with_colors([CHOSEN_RUN_COLOR])
            .with_radii([0.3])
            .with_labels([format!("best: {bx:.1}, {by:.1}")])
            .with_show_labels(true)
            .with_draw_order(30.0),
    )?;
    // The axes' ends, labelled in their units.
    rec.log_static(
        path(&["map", "axes"]),
        &Points2D::new([at(x0, y0), at(x1, y0), at(x0, y1)])
            .with_labels([
                format!("{} {x0:.0} / {} {y0:.0}", m.x.name(), m.y.name()),
                format!("{} {x1:.0} {}", m.x.name(), m.x.param.unit()),
                format!("{} {y1:.0} {}", m.y.name(), m.y.param.unit()),
            ])
            .with_radii([0.05])
            .with_show_labels(true),
    )?;
    Ok(Node::View(Node::view(
        "sweeps/map".into(),
        "2D",
        format!("Map · {} × {}", m.x.name(), m.y.name()),
        path(&["map"]),
    )))
}

fn bounds(v: &[f64]) -> (f64, f64) {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if hi > lo {
        (lo, hi)
    } else {
        (lo - 1.0, lo + 1.0)
    }
}

/// Logs the study's sweeps (a tab each) and its map into `rec`: their tabs.
pub(super) fn tabs(
    rec: &RecordingStream,
    s: &VehicleScenario,
    study: &VehicleStudy,
) -> anyhow::Result<Vec<Node>> {
    rec.send_columns(
        path(&["cursor_home"]),
        [TimeColumn::new_sequence(SWEEP_TIMELINE, [CURSOR_HOME])],
        Scalars::new([f64::NAN]).columns_of_unit_batches()?,
    )?;
    let mut tabs = Vec::new();
    for (k, st) in study.matched.iter().flat_map(|m| &m.stages).enumerate() {
        tabs.push(sweep_tab(rec, s, k, st)?);
    }
    if let Some((st, m)) = &study.map {
        tabs.push(map_tab(rec, st, m)?);
    }
    Ok(tabs)
}

/// After [`tabs`]: each axle's load spectra (with `[damage]` and time series), the report, and
/// the layout of them all.
pub(super) fn finish(
    rec: &RecordingStream,
    mut tabs: Vec<Node>,
    spectra: &[(Axle, SpectraReport)],
    report_md: &str,
    blueprint_id: &str,
) -> anyhow::Result<()> {
    tabs.extend(super::super::spectra::axle_tabs(
        rec,
        spectra,
        SWEEP_TIMELINE,
        "sweeps",
    )?);
    rec.log_static(
        "report",
        &TextDocument::from_markdown(report_md.to_string()),
    )?;
    tabs.push(Node::View(Node::view(
        "sweeps/report".into(),
        "TextDocument",
        "Report",
        path(&["report"]),
    )));
    let root = Node::tabs("sweeps/root".into(), "Two-axle matching", tabs, 0);
    send_blueprint(rec, SWEEPS_APP, blueprint_id, &root, SWEEP_TIMELINE)
}
