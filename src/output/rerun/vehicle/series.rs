//! The time series of one traced cell in `timeseries.rrd`: per load the body above each axle
//! and the seat, the pitch, each axle's deformation against its limits and its tire load; the
//! roads under both wheels; and the cell's tab (see the parent module).

use rerun::external::re_sdk_types::blueprint::components as bpc;
use rerun::{EntityPath, RecordingStream, Scalars, TimeColumn};

use super::super::TIME_TIMELINE;
use super::super::blueprint::{Node, ViewNode};
use super::super::style::{
    CHOSEN_RUN_COLOR, LIMIT_COLOR, ROAD_COLOR, Rgba, START_COLOR, capitalise, lighten, path,
    send_series_style, speed_tag, speed_title,
};
use crate::method::vehicle::CellTraces;
use crate::scenario::two_axle::VehicleScenario;
use crate::vehicle::{Axle, Load};

const SEAT_COLOR: Rgba = [120, 220, 120, 255];

/// The plots of a tab, per load: entity, title.
const PLOTS: [(&str, &str); 4] = [
    ("acceleration", "acceleration [m/s²]"),
    ("pitch", "pitch [mrad], nose up"),
    ("deformation", "suspension deformation [mm]"),
    ("tire_load", "tire load coefficient [–]"),
];

fn send(
    rec: &RecordingStream,
    p: &EntityPath,
    t: &[f64],
    series: &[&[f64]],
    scale: f64,
) -> anyhow::Result<()> {
    let w = series.len();
    let mut v = Vec::with_capacity(t.len() * w);
    for j in 0..t.len() {
        for s in series {
            v.push(s[j] * scale);
        }
    }
    rec.send_columns(
        p.clone(),
        [TimeColumn::new_duration_secs(TIME_TIMELINE, t.to_vec())],
        Scalars::new(v).columns(std::iter::repeat_n(w, t.len()))?,
    )?;
    Ok(())
}

pub(super) fn tag_of(s: &VehicleScenario, c: &CellTraces) -> String {
    speed_tag(c.speed_kmh, c.seed, s.seeds.len())
}

/// The end of the cell's samples, s.
fn end_of(c: &CellTraces) -> f64 {
    c.trace.t_s.last().copied().unwrap_or(1.0)
}

/// The views of the cell's plots: per load each of [`PLOTS`], then the roads.
pub(super) fn views(s: &VehicleScenario, c: &CellTraces) -> Vec<Node> {
    let tag = tag_of(s, c);
    let ns = (0i64, (end_of(c) * 1e9).round() as i64);
    let mut views = Vec::new();
    for load in Load::BOTH {
        for (key, what) in PLOTS {
            let origin = path(&["timeseries", tag.as_str(), load.as_str(), key]);
            views.push(Node::View(ViewNode::plot(
                format!("vts/{tag}/{key}/{}", load.as_str()),
                format!("{}, {what}", capitalise(load.as_str())),
                origin,
                ns,
                bpc::Corner2D::RightTop,
                true,
            )));
        }
    }
    views.push(Node::View(ViewNode::plot(
        format!("vts/{tag}/road"),
        "Road under each wheel [mm]",
        path(&["timeseries", tag.as_str(), "road"]),
        ns,
        bpc::Corner2D::RightTop,
        true,
    )));
    views
}

/// Writes the cell's time series.
pub(super) fn write(
    rec: &RecordingStream,
    s: &VehicleScenario,
    c: &CellTraces,
) -> anyhow::Result<()> {
    let tag = tag_of(s, c);
    let t = &c.trace.t_s;
    let end = end_of(c);
    let seat = s.vehicle.seat.is_some();
    for (i, load) in Load::BOTH.into_iter().enumerate() {
        let base = |leaf: &str| path(&["timeseries", tag.as_str(), load.as_str(), leaf]);
        let run = &c.trace.runs[i];
        let axle = |a: Axle, f: fn(&crate::sim::RunTrace) -> &Vec<f64>| -> &[f64] {
            f(&run.axles[a as usize])
        };
        let (front_c, rear_c) = (START_COLOR, CHOSEN_RUN_COLOR);
        // Accelerations: the body above each axle, and the seat.
        let p = base("acceleration");
        let mut names = vec!["body above front".to_string(), "body above rear".into()];
        let mut colors = vec![front_c, rear_c];
        let mut series: Vec<&[f64]> = vec![
            axle(Axle::Front, |r| &r.sprung_acceleration_m_s2),
            axle(Axle::Rear, |r| &r.sprung_acceleration_m_s2),
        ];
        if seat {
            names.push("seat".into());
            colors.push(SEAT_COLOR);
            series.push(&run.seat_acceleration_m_s2);
        }
        send_series_style(rec, &p, &names, &colors, 1.0, None)?;
        send(rec, &p, t, &series, 1.0)?;
        let p = base("pitch");
        send_series_style(rec, &p, &["pitch".into()], &[SEAT_COLOR], 1.0, None)?;
        send(rec, &p, t, &[&run.pitch_rad], 1e3)?;
        // Each axle's signal as one plot, front and rear.
        let per_axle = |leaf: &str, f: fn(&crate::sim::RunTrace) -> &Vec<f64>, scale: f64| {
            let p = base(leaf);
            let names = ["front".to_string(), "rear".into()];
            send_series_style(rec, &p, &names, &[front_c, rear_c], 1.0, None)?;
            send(
                rec,
                &p,
                t,
                &[axle(Axle::Front, f), axle(Axle::Rear, f)],
                scale,
            )
        };
        // Deformation against each axle's limits: 0 (tops out), −travel (bump stop).
        per_axle("deformation", |r| &r.deformation_m, 1e3)?;
        let lp = path(&[
            "timeseries",
            tag.as_str(),
            load.as_str(),
            "deformation",
            "limits",
        ]);
        let travel = Axle::ALL.map(|a| -s.vehicle.axle(a).travel_m * 1e3);
        send_series_style(
            rec,
            &lp,
            &[
                "top out (0)".into(),
                format!("front bump stop ({:.0})", travel[0]),
                format!("rear bump stop ({:.0})", travel[1]),
            ],
            &[
                LIMIT_COLOR,
                lighten(LIMIT_COLOR, 0.2),
                lighten(LIMIT_COLOR, 0.5),
            ],
            1.5,
            None,
        )?;
        send(
            rec,
            &lp,
            &[0.0, end],
            &[&[0.0; 2], &[travel[0]; 2], &[travel[1]; 2]],
            1.0,
        )?;
        per_axle("tire_load", |r| &r.tire_load_coefficient, 1.0)?;
    }
    let p = path(&["timeseries", tag.as_str(), "road"]);
    send_series_style(
        rec,
        &p,
        &[
            "under the front wheel".into(),
            "under the rear wheel (L/v later)".into(),
        ],
        &[ROAD_COLOR, lighten(CHOSEN_RUN_COLOR, 0.3)],
        1.0,
        None,
    )?;
    let road = &c.trace.road_m;
    send(rec, &p, t, &[&road[0], &road[1]], 1e3)
}

/// The cell's tab: the side view above (where the cell has one), the time series below.
pub(super) fn tab(s: &VehicleScenario, c: &CellTraces, side: Option<Node>) -> Node {
    let tag = tag_of(s, c);
    let grid = Node::grid(format!("vts/{tag}/grid"), "Time series", views(s, c), 4);
    let title = speed_title(c.speed_kmh, c.seed, s.seeds.len());
    match side {
        Some(side) => Node::vertical(
            format!("vts/{tag}"),
            title,
            vec![side, grid],
            vec![2.0, 3.0],
        ),
        None => Node::vertical(format!("vts/{tag}"), title, vec![grid], vec![1.0]),
    }
}
