//! The animated side view of a two-axle run in `timeseries.rrd`: the body as a rigid outline
//! (cab and box) heaving and pitching over both axles, the wheels on the road under each
//! (the rear wheel on the front's road `L/v` later), the springs, each axle's deformation
//! limits riding on its wheel, the seat on its spring and the driver (see the parent module).
//!
//! The vehicle drives to the right, front axle right of the centre. Vertical motion is drawn
//! exaggerated by one factor for every height (so the pitch is exaggerated by it too), the
//! road's length true to scale; heights are y down, as Rerun's 2D views draw them.

use rerun::components::Radius;
use rerun::external::re_sdk_types::blueprint::archetypes as bpa;
use rerun::external::re_sdk_types::blueprint::components as bpc;
use rerun::external::re_sdk_types::datatypes as dt;
use rerun::{
    EntityPath, LineStrips2D, Points2D, RecordingStream, TextDocument, TimeColumn, Transform3D,
};

use super::super::blueprint::Node;
use super::super::style::{
    CHOSEN_RUN_COLOR, LIMIT_COLOR, ROAD_COLOR, Rgba, START_COLOR, capitalise, lighten, path,
};
use super::super::{FRAME_DT_S, TIME_TIMELINE};
use super::series::tag_of;
use super::stops;
use crate::method::vehicle::{CellTraces, VehicleOutcome};
use crate::scenario::two_axle::VehicleScenario;
use crate::units::Speed;
use crate::vehicle::{Axle, Load};

/// Wheel radius, body (frame) height above the road at rest, cab floor above the frame, seat
/// cushion above the cab floor, m as drawn.
const WHEEL_R: f32 = 0.5;
const FRAME_H: f32 = 1.25;
const CAB_FLOOR: f32 = 0.3;
const CUSHION: f32 = 0.45;
/// Overhangs ahead of the front axle and behind the rear axle, m.
const FRONT_OVERHANG: f32 = 1.4;
const REAR_OVERHANG: f32 = 1.5;
/// What the limits' ticks look like: half width, m.
const TICK: f32 = 0.28;
const TOP_OUT_COLOR: Rgba = [255, 190, 60, 255];
const WHEEL_COLOR: Rgba = [60, 60, 60, 255];
const DRIVER_COLOR: Rgba = [235, 235, 235, 255];

/// Drawn exaggeration: the largest of 1, 2, 2.5, 5 × 10^k that draws the larger travel as at
/// most half a metre.
fn exaggeration(max_travel_m: f64) -> f64 {
    let raw = 0.5 / max_travel_m.max(1e-6);
    let decade = 10f64.powf(raw.log10().floor());
    [5.0, 2.5, 2.0, 1.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|&v| v <= raw)
        .unwrap_or(decade)
}

/// The spring's zigzag between heights `lo` and `hi` (m, up) at `x`, as drawn (y down).
fn zigzag(x: f32, lo: f32, hi: f32, half_width: f32) -> Vec<[f32; 2]> {
    const Z: [(f32, f32); 11] = [
        (0.0, 0.0),
        (0.0, 0.08),
        (-1.0, 0.14),
        (1.0, 0.26),
        (-1.0, 0.38),
        (1.0, 0.5),
        (-1.0, 0.62),
        (1.0, 0.74),
        (-1.0, 0.86),
        (0.0, 0.92),
        (0.0, 1.0),
    ];
    Z.iter()
        .map(|&(dx, f)| [x + dx * half_width, -(lo + f * (hi - lo))])
        .collect()
}

pub(super) fn base(tag: &str, load: Load, leaf: &str) -> EntityPath {
    path(&["side", tag, load.as_str(), leaf])
}

/// The side view's row: the empty and the full vehicle, each in its own 2D view, and the
/// text about them.
pub(super) fn row(s: &VehicleScenario, c: &CellTraces) -> Node {
    let tag = tag_of(s, c);
    let l = s.vehicle.wheelbase_m as f32;
    let mut row = Vec::new();
    for load in Load::BOTH {
        let half_w = l / 2.0 + REAR_OVERHANG.max(FRONT_OVERHANG) + 0.6;
        let bounds = dt::Range2D {
            x_range: [-half_w as f64, half_w as f64].into(),
            y_range: [-(FRAME_H + 2.3 + 0.9) as f64, 0.5].into(),
        };
        let view = Node::view(
            format!("side/{tag}/{}", load.as_str()),
            "2D",
            format!("Side view · {}", capitalise(load.as_str())),
            path(&["side", tag.as_str(), load.as_str()]),
        )
        .with_property(
            "VisualBounds2D",
            &bpa::VisualBounds2D::new(bpc::VisualBounds2D(bounds)),
        );
        row.push(Node::View(view));
    }
    row.push(Node::View(Node::view(
        format!("side_info/{tag}"),
        "TextDocument",
        "About this view",
        path(&["side_info", tag.as_str()]),
    )));
    Node::horizontal(
        format!("side/{tag}/row"),
        "Side view",
        row,
        vec![2.0, 2.0, 1.0],
    )
}

/// Writes the side view of the cell's runs (empty and full).
pub(super) fn write(
    rec: &RecordingStream,
    s: &VehicleScenario,
    o: &VehicleOutcome,
    c: &CellTraces,
) -> anyhow::Result<()> {
    let tag = tag_of(s, c);
    let l = s.vehicle.wheelbase_m as f32;
    let travel = Axle::ALL.map(|a| s.vehicle.axle(a).travel_m);
    let scale = exaggeration(travel[0].max(travel[1]));
    let sc = scale as f32;
    let v = Speed::from_kmh(c.speed_kmh).m_s();
    let t = &c.trace.t_s;
    let dt_sample = if t.len() > 1 { t[1] - t[0] } else { FRAME_DT_S };
    let stride = ((FRAME_DT_S / dt_sample).round() as usize).max(1);
    let frames: Vec<usize> = (0..t.len()).step_by(stride).collect();
    // The first frame (the first sample, one step in) is shown from 0 s: the viewer opens
    // with the time cursor there.
    let frame_t: Vec<f64> = frames
        .iter()
        .enumerate()
        .map(|(n, &k)| if n == 0 { 0.0 } else { t[k] })
        .collect();
    let time = || {
        [TimeColumn::new_duration_secs(
            TIME_TIMELINE,
            frame_t.clone(),
        )]
    };
    let ui = Radius::new_ui_points;
    // x as drawn of a body point `x` behind the front axle.
    let xd = |x_behind: f32| l / 2.0 - x_behind;
    let front_road = &c.trace.road_m[0];
    let cell = o
        .cells
        .iter()
        .find(|k| k.speed_kmh == c.speed_kmh && k.seed == c.seed);
    for (i, load) in Load::BOTH.into_iter().enumerate() {
        let color = if load == Load::Empty {
            START_COLOR
        } else {
            CHOSEN_RUN_COLOR
        };
        let run = &c.trace.runs[i];
        let zb = run.axles.each_ref().map(|r| &r.sprung_m);
        let zu = run.axles.each_ref().map(|r| &r.unsprung_m);
        let seat = &run.seat_m;
        let static_defl = Axle::ALL
            .map(|a| cell.map_or(0.0, |k| k.stats[load].axle(a).static_deflection_m) as f32);
        // The elements' forces, where the axle has them (0 otherwise: nothing is drawn then).
        let force = |v: &Vec<f64>, k: usize| v.get(k).copied().unwrap_or(0.0) as f32;
        let elements = Axle::ALL.map(|a| {
            let i = a as usize;
            stops::AxleStops::new(&s.vehicle.axle(a).corner, |d| {
                (FRAME_H - WHEEL_R) + sc * (d + static_defl[i])
            })
        });
        let mut element_frames = Vec::with_capacity(frames.len());
        // The road: the front wheel's samples laid out along the road, flat before its start;
        // moved right to left as the vehicle drives.
        let mut road: Vec<[f32; 2]> = vec![[l / 2.0 - l - 10.0, 0.0]];
        road.extend(
            t.iter()
                .zip(front_road)
                .map(|(&tk, &z)| [(v * tk) as f32 + l / 2.0, -(z * scale) as f32]),
        );
        rec.log_static(
            base(&tag, load, "road"),
            &LineStrips2D::new([road])
                .with_colors([ROAD_COLOR])
                .with_radii([ui(1.5)])
                .with_draw_order(5.0),
        )?;
        rec.send_columns(
            base(&tag, load, "road"),
            time(),
            Transform3D::update_fields()
                .with_many_translation(frame_t.iter().map(|&tk| [-(v * tk) as f32, 0.0, 0.0]))
                .columns_of_unit_batches()?,
        )?;
        // Per frame: the body's outline (cab, box, frame), wheels, springs, limits, seat.
        let nf = frames.len();
        let mut body = Vec::with_capacity(nf * 3);
        let mut wheels = Vec::with_capacity(nf * 2);
        let mut springs = Vec::with_capacity(nf * 3);
        let mut limits = Vec::with_capacity(nf * 4);
        let mut people = Vec::with_capacity(nf * 2);
        for &k in &frames {
            let (zf, zr) = (zb[0][k] as f32 * sc, zb[1][k] as f32 * sc);
            // A body point `x` behind the front axle, `h` above the frame, as drawn.
            let pt = |x: f32, h: f32| [xd(x), -(FRAME_H + h + zf + x / l * (zr - zf))];
            let cab = [
                (-FRONT_OVERHANG, 0.0),
                (-FRONT_OVERHANG, 1.9),
                (0.55, 1.9),
                (0.55, 0.0),
            ];
            body.push(cab.iter().map(|&(x, h)| pt(x, h)).collect::<Vec<_>>());
            let bx = [
                (0.75, 0.2),
                (0.75, 2.3),
                (l + REAR_OVERHANG, 2.3),
                (l + REAR_OVERHANG, 0.2),
                (0.75, 0.2),
            ];
            body.push(bx.iter().map(|&(x, h)| pt(x, h)).collect::<Vec<_>>());
            body.push(vec![pt(-FRONT_OVERHANG, 0.0), pt(l + REAR_OVERHANG, 0.0)]);
            let drawn = [(0usize, 0.0f32), (1, l)].map(|(a, x)| {
                let wheel = WHEEL_R + zu[a][k] as f32 * sc;
                wheels.push([xd(x), -wheel]);
                let frame = FRAME_H + zb[a][k] as f32 * sc;
                springs.push(zigzag(xd(x) - 0.3, wheel, frame, 0.1));
                // The deformation limits ride on the wheel: the frame above the axle reaches
                // the red tick at −travel (bump stop), rises past the amber one at 0 (tops out).
                let gap = |d: f32| wheel + (FRAME_H - WHEEL_R) + sc * (d + static_defl[a]);
                for d in [0.0, -travel[a] as f32] {
                    let y = -gap(d);
                    limits.push(vec![[xd(x) - TICK, y], [xd(x) + TICK, y]]);
                }
                stops::AxleFrame {
                    x: xd(x),
                    wheel,
                    frame,
                    bump_n: force(&run.axles[a].bump_stop_force_n, k),
                    rebound_n: force(&run.axles[a].rebound_stop_force_n, k),
                    tire_n: force(&run.axles[a].tire_force_n, k),
                }
            });
            element_frames.push(drawn);
            if let Some(st) = s.vehicle.seat {
                let x = st.x_from_front_axle_m as f32;
                let floor = -pt(x, CAB_FLOOR)[1];
                let cushion = FRAME_H + CAB_FLOOR + CUSHION + seat[k] as f32 * sc;
                springs.push(zigzag(xd(x), floor, cushion, 0.08));
                people.push([xd(x), -cushion]);
                people.push([xd(x), -(cushion + 0.75)]);
            }
        }
        stops::write(
            rec,
            &|leaf| base(&tag, load, leaf),
            &time,
            &elements,
            &element_frames,
        )?;
        let per = |n: usize| std::iter::repeat_n(n, nf);
        rec.log_static(
            base(&tag, load, "body"),
            &LineStrips2D::update_fields()
                .with_colors([color])
                .with_radii([ui(2.0)])
                .with_draw_order(20.0),
        )?;
        rec.send_columns(
            base(&tag, load, "body"),
            time(),
            LineStrips2D::update_fields()
                .with_strips(body)
                .columns(per(3))?,
        )?;
        rec.log_static(
            base(&tag, load, "wheels"),
            &Points2D::update_fields()
                .with_radii([WHEEL_R])
                .with_colors([WHEEL_COLOR])
                .with_labels(["front", "rear"])
                .with_show_labels(true)
                .with_draw_order(10.0),
        )?;
        rec.send_columns(
            base(&tag, load, "wheels"),
            time(),
            Points2D::update_fields()
                .with_positions(wheels)
                .columns(per(2))?,
        )?;
        let n_springs = 2 + s.vehicle.seat.is_some() as usize;
        rec.log_static(
            base(&tag, load, "springs"),
            &LineStrips2D::update_fields()
                .with_colors([lighten(color, 0.3)])
                .with_radii([ui(1.5)])
                .with_draw_order(15.0),
        )?;
        rec.send_columns(
            base(&tag, load, "springs"),
            time(),
            LineStrips2D::update_fields()
                .with_strips(springs)
                .columns(per(n_springs))?,
        )?;
        rec.log_static(
            base(&tag, load, "limits"),
            &LineStrips2D::update_fields()
                .with_colors([TOP_OUT_COLOR, LIMIT_COLOR, TOP_OUT_COLOR, LIMIT_COLOR])
                .with_radii([ui(2.0)])
                .with_draw_order(25.0),
        )?;
        rec.send_columns(
            base(&tag, load, "limits"),
            time(),
            LineStrips2D::update_fields()
                .with_strips(limits)
                .columns(per(4))?,
        )?;
        if s.vehicle.seat.is_some() {
            rec.log_static(
                base(&tag, load, "driver"),
                &Points2D::update_fields()
                    .with_radii([0.14, 0.16])
                    .with_colors([lighten(color, 0.2), DRIVER_COLOR])
                    .with_labels(["seat", "driver"])
                    .with_show_labels(true)
                    .with_draw_order(30.0),
            )?;
            rec.send_columns(
                base(&tag, load, "driver"),
                time(),
                Points2D::update_fields()
                    .with_positions(people)
                    .columns(per(2))?,
            )?;
        }
    }
    let seat_text = if s.vehicle.seat.is_some() {
        " The driver sits on the seat's cushion, on its spring above the cab floor; both move as simulated."
    } else {
        ""
    };
    let corners = Axle::ALL.map(|a| &s.vehicle.axle(a).corner);
    let mut elements = String::new();
    if corners.iter().any(|c| c.bump_stop.is_some()) {
        elements += " Where an axle has a bump stop, it is the block under the frame above that axle, grey, \
                     **red** while it pushes (it touches the striker on the axle exactly at its clearance).";
    }
    if corners.iter().any(|c| c.rebound_stop.is_some()) {
        elements += " A rebound stop is the strap beside it, slack (bowed) until it reaches its clearance, \
                     **red** while it pulls.";
    }
    if corners.iter().any(|c| c.lift_off) {
        elements +=
            " With lift-off a **yellow** dot on the hub marks a wheel whose tire carries no load.";
    }
    let text = format!(
        "**{} km/h{}.** The vehicle drives to the right; vertical motion is drawn **×{scale}** (the pitch with it), \
         the road's length true to scale, so the rear wheel meets each bump {:.2} s after the front wheel. \
         On each wheel the **amber** tick is where the frame above it tops out (deformation 0, Index4) and \
         the **red** tick where it reaches the bump stop (−travel, Index5): the frame line crossing a tick is \
         that limit reached.{elements}{seat_text} Press play in the time panel.",
        c.speed_kmh,
        if s.seeds.len() > 1 {
            format!(", seed {}", c.seed)
        } else {
            String::new()
        },
        s.vehicle.wheelbase_m / v,
    );
    rec.log_static(
        path(&["side_info", tag.as_str()]),
        &TextDocument::from_markdown(text),
    )?;
    Ok(())
}
