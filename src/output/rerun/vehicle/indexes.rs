//! `indexes.rrd` of a two-axle run: each axle's Index1–7 against speed, the vehicle's seat,
//! pitch and body figures against speed, and the report (see the parent module).

use rerun::{RecordingStream, Scalars, TextDocument, TimeColumn};

use super::super::blueprint::{Node, ViewNode, send_blueprint};
use super::super::style::{
    CHOSEN_RUN_COLOR, LIMIT_COLOR, Rgba, SEED_MARKERS, START_COLOR, capitalise, lighten, path,
    send_series_style, speed_color,
};
use super::{INDEXES_APP, SPEED_TIMELINE};
use crate::method::vehicle::{VehicleCell, VehicleOutcome};
use crate::report::view::spectra::SpectraReport;
use crate::scenario::two_axle::VehicleScenario;
use crate::vehicle::{Axle, Load};
use rerun::external::re_sdk_types::blueprint::components as bpc;

/// One quantity against speed: its entity, title and value of a cell.
struct Quantity {
    key: &'static str,
    title: &'static str,
    /// Of a cell, for an axle and a load (each takes what it needs).
    get: fn(&VehicleCell, Axle, Load) -> Option<f64>,
}

const INDEXES: [Quantity; 7] = [
    Quantity {
        key: "index1",
        title: "Index1: RMS body acceleration above the axle, empty [m/s²]",
        get: |c, a, _| Some(c.axle(a).indexes.index1),
    },
    Quantity {
        key: "index2",
        title: "Index2: RMS body acceleration above the axle, full [m/s²]",
        get: |c, a, _| Some(c.axle(a).indexes.index2),
    },
    Quantity {
        key: "index3",
        title: "Index3: RMS tire load coefficient, empty [–]",
        get: |c, a, _| Some(c.axle(a).indexes.index3),
    },
    Quantity {
        key: "index4",
        title: "Index4: least compression, empty [mm] (< 0: does not top out)",
        get: |c, a, _| Some(c.axle(a).indexes.index4 * 1e3),
    },
    Quantity {
        key: "index5",
        title: "Index5: most compression, full [mm] (> −travel: off the bump stop)",
        get: |c, a, _| Some(c.axle(a).indexes.index5 * 1e3),
    },
    Quantity {
        key: "index6",
        title: "Index6: RMS suspension workspace, empty [mm]",
        get: |c, a, _| Some(c.axle(a).indexes.index6 * 1e3),
    },
    Quantity {
        key: "index7",
        title: "Index7: RMS suspension workspace, full [mm]",
        get: |c, a, _| Some(c.axle(a).indexes.index7 * 1e3),
    },
];

const VEHICLE: [Quantity; 4] = [
    Quantity {
        key: "seat",
        title: "Seat a_w (ISO 2631-1 Wk) [m/s²]; thin: the floor under it",
        get: |c, _, l| c.stats[l].seat.map(|s| s.weighted_rms_m_s2),
    },
    Quantity {
        key: "seat_effective",
        title: "SEAT: seat a_w / floor a_w [%]",
        get: |c, _, l| c.stats[l].seat.map(|s| s.seat_effective_amplitude_pct),
    },
    Quantity {
        key: "pitch",
        title: "RMS pitch acceleration [rad/s²]",
        get: |c, _, l| Some(c.stats[l].rms_pitch_acceleration_rad_s2),
    },
    Quantity {
        key: "body",
        title: "RMS body acceleration above the front (solid) and rear axle [m/s²]",
        get: |c, a, l| Some(c.stats[l].axle(a).rms_sprung_acceleration_m_s2),
    },
];

/// Where a speed lands on the timeline: km/h, or tenths where a speed has them.
fn factor(speeds: &[f64]) -> f64 {
    if speeds.iter().all(|v| v.fract() == 0.0) {
        1.0
    } else {
        10.0
    }
}

fn colors_of(n: usize) -> Vec<Rgba> {
    (0..n).map(|i| speed_color(i, n)).collect()
}

/// Rows of scalars on the speed timeline: one row per speed, `width` series each.
fn send_rows(
    rec: &RecordingStream,
    p: &rerun::EntityPath,
    xs: &[i64],
    values: Vec<f64>,
    width: usize,
) -> anyhow::Result<()> {
    rec.send_columns(
        p.clone(),
        [TimeColumn::new_sequence(SPEED_TIMELINE, xs.to_vec())],
        Scalars::new(values).columns(std::iter::repeat_n(width, xs.len()))?,
    )?;
    Ok(())
}

pub(super) fn write(
    rec: &RecordingStream,
    s: &VehicleScenario,
    o: &VehicleOutcome,
    spectra: &[(Axle, SpectraReport)],
    report_md: &str,
    blueprint_id: &str,
) -> anyhow::Result<()> {
    let f = factor(&s.speeds_kmh);
    let xs: Vec<i64> = s
        .speeds_kmh
        .iter()
        .map(|v| (v * f).round() as i64)
        .collect();
    let lo = *xs.iter().min().unwrap_or(&0);
    let hi = *xs.iter().max().unwrap_or(&1);
    let pad = ((hi - lo) / 10).max(1);
    let xr = ((lo - pad).max(0), hi + pad);
    let n_seeds = s.seeds.len();
    let cell = |speed: usize, seed: usize| &o.cells[speed * n_seeds + seed];
    let seed_names: Vec<String> = s.seeds.iter().map(|k| format!("seed {k}")).collect();
    let markers = |names: &[String], colors: &[Rgba], p: &rerun::EntityPath| {
        send_series_style(rec, p, names, colors, 2.0, Some((SEED_MARKERS[0], 5.0)))
    };
    let mut tabs = Vec::new();
    for a in Axle::ALL {
        let mut views = Vec::new();
        for q in &INDEXES {
            let p = path(&[a.as_str(), q.key, "speeds"]);
            let colors = colors_of(n_seeds);
            markers(&seed_names, &colors, &p)?;
            let values = (0..xs.len())
                .flat_map(|i| {
                    (0..n_seeds)
                        .map(move |j| (q.get)(cell(i, j), a, Load::Empty).unwrap_or(f64::NAN))
                })
                .collect();
            send_rows(rec, &p, &xs, values, n_seeds)?;
            let limit = match q.key {
                "index3" => s.limits.tire_load_cap,
                "index4" => Some(0.0),
                "index5" => Some(-s.vehicle.axle(a).travel_m * 1e3),
                _ => None,
            };
            if let Some(l) = limit {
                let lp = path(&[a.as_str(), q.key, "limit"]);
                send_series_style(rec, &lp, &["limit".into()], &[LIMIT_COLOR], 2.0, None)?;
                send_rows(rec, &lp, &[xr.0, xr.1], vec![l, l], 1)?;
            }
            views.push(Node::View(ViewNode::plot(
                format!("indexes/{}/{}", a.as_str(), q.key),
                q.title,
                path(&[a.as_str(), q.key]),
                xr,
                bpc::Corner2D::RightTop,
                q.key == "index1",
            )));
        }
        tabs.push(Node::grid(
            format!("indexes/{}", a.as_str()),
            format!("{} axle", capitalise(a.as_str())),
            views,
            4,
        ));
    }
    // The vehicle's figures: one series per load and seed (and per axle for the body).
    let mut views = Vec::new();
    for q in &VEHICLE {
        if q.key.starts_with("seat") && s.vehicle.seat.is_none() {
            continue;
        }
        let p = path(&["vehicle", q.key, "speeds"]);
        let mut names = Vec::new();
        let mut colors = Vec::new();
        let axles: &[Axle] = if q.key == "body" {
            &Axle::ALL
        } else {
            &[Axle::Front]
        };
        let mut cols: Vec<(Axle, Load, usize)> = Vec::new();
        for &axle in axles {
            for load in Load::BOTH {
                for (j, &seed) in s.seeds.iter().enumerate() {
                    let who = if q.key == "body" {
                        format!("{}, {}", axle.as_str(), load.as_str())
                    } else {
                        load.as_str().to_string()
                    };
                    names.push(if n_seeds > 1 {
                        format!("{who}, seed {seed}")
                    } else {
                        who
                    });
                    let base = if load == Load::Empty {
                        START_COLOR
                    } else {
                        CHOSEN_RUN_COLOR
                    };
                    colors.push(if axle == Axle::Rear {
                        lighten(base, 0.45)
                    } else {
                        base
                    });
                    cols.push((axle, load, j));
                }
            }
        }
        markers(&names, &colors, &p)?;
        let values = (0..xs.len())
            .flat_map(|i| {
                cols.iter().map(move |&(axle, load, j)| {
                    (q.get)(cell(i, j), axle, load).unwrap_or(f64::NAN)
                })
            })
            .collect();
        send_rows(rec, &p, &xs, values, cols.len())?;
        if q.key == "seat" {
            let fp = path(&["vehicle", q.key, "floor"]);
            let floor_names: Vec<String> = names.iter().map(|n| format!("floor, {n}")).collect();
            let floor_colors: Vec<Rgba> = colors.iter().map(|c| lighten(*c, 0.5)).collect();
            send_series_style(rec, &fp, &floor_names, &floor_colors, 1.0, None)?;
            let values = (0..xs.len())
                .flat_map(|i| {
                    cols.iter().map(move |&(_, load, j)| {
                        cell(i, j).stats[load]
                            .seat
                            .map_or(f64::NAN, |x| x.floor_weighted_rms_m_s2)
                    })
                })
                .collect();
            send_rows(rec, &fp, &xs, values, cols.len())?;
            if let Some(cap) = s.limits.seat_weighted_rms_m_s2 {
                let lp = path(&["vehicle", q.key, "limit"]);
                send_series_style(rec, &lp, &["limit".into()], &[LIMIT_COLOR], 2.0, None)?;
                send_rows(rec, &lp, &[xr.0, xr.1], vec![cap, cap], 1)?;
            }
        }
        views.push(Node::View(ViewNode::plot(
            format!("indexes/vehicle/{}", q.key),
            q.title,
            path(&["vehicle", q.key]),
            xr,
            bpc::Corner2D::LeftTop,
            true,
        )));
    }
    tabs.push(Node::grid("indexes/vehicle".into(), "Vehicle", views, 2));
    tabs.extend(super::super::spectra::axle_tabs(
        rec,
        spectra,
        SPEED_TIMELINE,
        "indexes",
    )?);
    rec.log_static(
        "report",
        &TextDocument::from_markdown(report_md.to_string()),
    )?;
    tabs.push(Node::View(Node::view(
        "indexes/report".into(),
        "TextDocument",
        "Report",
        path(&["report"]),
    )));
    let root = Node::tabs("indexes/root".into(), "Two-axle indexes", tabs, 2);
    send_blueprint(rec, INDEXES_APP, blueprint_id, &root, SPEED_TIMELINE)
}
