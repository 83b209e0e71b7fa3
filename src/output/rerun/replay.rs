//! The animated quarter car of `timeseries.rrd`: per traced group, rows of cars (start and
//! chosen, empty and full) driving over the road, one row per frame.

use rerun::components::Radius;
use rerun::external::re_sdk_types::blueprint::archetypes as bpa;
use rerun::external::re_sdk_types::blueprint::components as bpc;
use rerun::external::re_sdk_types::datatypes as dt;
use rerun::{Boxes2D, LineStrips2D, RecordingStream, TextDocument, TimeColumn, Transform3D};

use super::blueprint::Node;
use super::style::{ROAD_COLOR, Rgba, capitalise, lighten, path, speed_tag, value_label};
use super::timeseries::{role_color, role_label};
use super::{FRAME_DT_S, TIME_TIMELINE};
use crate::method::plan::{Role, Stage};
use crate::output::TraceRun;
use crate::sim::TraceBlock;
use crate::vehicle::{G, Load, Vehicle};

/// Geometry of the replayed quarter car, m (y up; the 2D view's y points down, so it is
/// negated when logged).
mod car {
    pub const ROW_PITCH: f32 = 2.0;
    /// Extra space between the empty rows and the full rows (they are shown in separate views).
    pub const LOAD_GAP: f32 = 4.0;
    /// Height of a row's road line in the 2D view (y down).
    pub fn row_y(slot: usize) -> f32 {
        slot as f32 * ROW_PITCH + if slot >= 2 { LOAD_GAP } else { 0.0 }
    }
    /// Height of the labels above the road.
    pub const LABEL: f32 = BODY + BODY_HALF[1] + 0.42;
    pub const WHEEL_R: f32 = 0.22;
    pub const AXLE_HALF: [f32; 2] = [0.30, 0.07];
    pub const SPRING_REST: f32 = 0.45;
    pub const BODY_HALF: [f32; 2] = [0.55, 0.14];
    pub const SPRING_X: f32 = -0.22;
    pub const DAMPER_X: f32 = 0.22;
    /// Lengths of the damper cylinder (hanging from the body) and rod (standing on the axle).
    pub const CYLINDER: f32 = 0.30;
    pub const ROD: f32 = 0.36;
    /// Height of the axle top (spring seat) above the road at rest.
    pub const SEAT: f32 = WHEEL_R + AXLE_HALF[1];
    /// Height of the body centre above the road at rest.
    pub const BODY: f32 = SEAT + SPRING_REST + BODY_HALF[1];
    pub const VIEW_HALF_WIDTH: f32 = 1.5;
    /// The largest exaggerated displacement drawn, m.
    pub const MAX_DRAWN: f64 = 0.28;
    /// The bump stop: an elastomer block hanging from the body between spring and damper.
    pub const BUMP_STOP_HALF_WIDTH: f32 = 0.05;
    /// The rebound stop: a strap from body to axle beside the bump stop, folded in
    /// `STRAP_LEGS` legs while slack.
    pub const STRAP_X: f32 = 0.10;
    pub const STRAP_LEGS: usize = 4;
    /// The shortest block or strap drawn, m (a stop whose clearance is beyond the drawing).
    pub const MIN_PART: f32 = 0.02;
}

/// A stop out of contact, a stop in contact, a wheel on the ground, a wheel in the air.
const STOP_FREE: Rgba = [130, 130, 138, 255];
const STOP_CONTACT: Rgba = [230, 40, 40, 255];
const WHEEL: Rgba = [70, 70, 78, 255];
const WHEEL_AIRBORNE: Rgba = [255, 225, 0, 255];

/// A round factor (1, 1.5, 2, 3, 4, 5, 6 or 8 × 10ⁿ) at or below `x`, at least 1, at most 1000.
fn nice_scale(x: f64) -> f64 {
    if !x.is_finite() || x <= 1.0 {
        return 1.0;
    }
    let e = 10f64.powf(x.log10().floor());
    let m = x / e;
    let n = [8.0, 6.0, 5.0, 4.0, 3.0, 2.0, 1.5, 1.0]
        .into_iter()
        .find(|&n| m >= n)
        .unwrap_or(1.0);
    (n * e).min(1000.0)
}

/// What a group's replay needs, gathered while its blocks arrive: the road samples and the
/// sprung and unsprung heights of each run at each frame.
pub(super) struct Replay {
    road_t: Vec<f64>,
    road_z: Vec<f64>,
    frame_t: Vec<f64>,
    /// Per run: (zs, zu) at each frame, m.
    frames: Vec<Vec<(f64, f64)>>,
    /// The road at each frame, m.
    frame_road: Vec<f64>,
    /// Per run, when the corner has elements (docs/model.md §8): bump-stop, rebound-stop and
    /// tire force at each frame, N. Empty for the paper's model.
    forces: Vec<Vec<[f64; 3]>>,
    next_frame: f64,
}

impl Replay {
    pub(super) fn new(vehicle: &Vehicle, runs: &[TraceRun]) -> Self {
        // Every run starts at rest in static equilibrium: stops free, the tire at its static load.
        let forces = if vehicle.corner.nonlinear() {
            runs.iter()
                .map(|r| vec![[0.0, 0.0, vehicle.static_tire_load_n(r.load)]])
                .collect()
        } else {
            Vec::new()
        };
        Self {
            road_t: vec![0.0],
            road_z: vec![0.0],
            frame_t: vec![0.0],
            frames: vec![vec![(0.0, 0.0)]; runs.len()],
            frame_road: vec![0.0],
            forces,
            next_frame: FRAME_DT_S,
        }
    }

    /// Keeps the road and the frames of one block.
    pub(super) fn push(&mut self, b: &TraceBlock) {
        self.road_t.extend_from_slice(&b.t_s);
        self.road_z.extend_from_slice(&b.road_m);
        for j in 0..b.t_s.len() {
            if b.t_s[j] + 1e-9 >= self.next_frame {
                self.frame_t.push(b.t_s[j]);
                self.frame_road.push(b.road_m[j]);
                for (f, r) in self.frames.iter_mut().zip(&b.runs) {
                    f.push((r.sprung_m[j], r.unsprung_m[j]));
                }
                for (f, r) in self.forces.iter_mut().zip(&b.runs) {
                    let at = |v: &[f64]| v.get(j).copied().unwrap_or(0.0);
                    // A block without the tire force (not the corner kernel): on the ground.
                    f.push([
                        at(&r.bump_stop_force_n),
                        at(&r.rebound_stop_force_n),
                        r.tire_force_n.get(j).copied().unwrap_or(1.0),
                    ]);
                }
                while self.next_frame <= b.t_s[j] + 1e-9 {
                    self.next_frame += FRAME_DT_S;
                }
            }
        }
    }

    /// Writes the replay of the group whose blocks have all arrived.
    ///
    /// One set of entities per group holds four rows of cars (start and chosen, empty and
    /// full); the blueprint shows the empty rows in one 2D view and the full rows in another.
    /// Everything is drawn relative to a moving average of the road (a camera that follows the
    /// slow rise and fall of the road), so the exaggeration can make the suspension's motion
    /// visible.
    pub(super) fn write(
        &self,
        rec: &RecordingStream,
        vehicle: &Vehicle,
        runs: &[TraceRun],
        kind: Stage,
        speed_kmh: f64,
        seed: u64,
        n_seeds: usize,
    ) -> anyhow::Result<()> {
        // (run, slot): each slot once; a run that is both start and chosen fills both slots.
        let mut cars: Vec<(usize, usize)> = Vec::new();
        for (i, r) in runs.iter().enumerate() {
            let slots: &[usize] = match r.role {
                _ if r.stage == Stage::Design => &[0],
                Role::Start => &[0],
                Role::Chosen => &[1],
                Role::StartChosen => &[0, 1],
                Role::Other => &[],
            };
            for &s in slots {
                let slot = 2 * (r.load == Load::Full) as usize + s;
                if !cars.iter().any(|c| c.1 == slot) {
                    cars.push((i, slot));
                }
            }
        }
        cars.sort_by_key(|c| c.1);
        if cars.is_empty() {
            return Ok(());
        }
        let v = speed_kmh / 3.6;
        let tag = speed_tag(speed_kmh, seed, n_seeds);
        let stage = kind.as_str();

        // The camera's height: the road averaged over ±1 s (prefix sums over the road samples).
        let mut acc = vec![0.0; self.road_z.len() + 1];
        for (k, z) in self.road_z.iter().enumerate() {
            acc[k + 1] = acc[k] + z;
        }
        let level = |t: f64| -> f64 {
            let a = self.road_t.partition_point(|&x| x < t - 1.0);
            let b = self.road_t.partition_point(|&x| x <= t + 1.0);
            if b > a {
                (acc[b] - acc[a]) / (b - a) as f64
            } else {
                0.0
            }
        };
        let frame_level: Vec<f64> = self.frame_t.iter().map(|&t| level(t)).collect();
        let road_level: Vec<f64> = self.road_t.iter().map(|&t| level(t)).collect();

        // Exaggeration: the largest motion about the camera, or deflection, drawn at most `MAX_DRAWN`.
        let mut peak = self
            .road_z
            .iter()
            .zip(&road_level)
            .fold(0.0f64, |a, (z, l)| a.max((z - l).abs()));
        for &(i, _) in &cars {
            for (&(zs, zu), l) in self.frames[i].iter().zip(&frame_level) {
                peak = peak
                    .max((zs - l).abs())
                    .max((zu - l).abs())
                    .max((zs - zu).abs());
            }
        }
        let scale = nice_scale(car::MAX_DRAWN / peak.max(1e-6));

        // The road in road distance: a flat lead-in behind the start, then the samples no finer
        // than 2 cm and at most 20 000 points.
        let mut road = vec![(-4.0 * car::VIEW_HALF_WIDTH, 0.0f32), (0.0, 0.0)];
        let step = (self.road_t.len() / 20_000).max(1);
        let mut last_x = 0.0;
        for (k, (&t, &z)) in self.road_t.iter().zip(&self.road_z).enumerate() {
            let x = v * t;
            if (k % step == 0 && x - last_x >= 0.02) || k + 1 == self.road_t.len() {
                road.push((x as f32, (z * scale) as f32));
                last_x = x;
            }
        }
        let base = |leaf: &str| path(&["replay", stage, tag.as_str(), leaf]);
        let ui = Radius::new_ui_points;
        let rows: Vec<f32> = cars.iter().map(|c| car::row_y(c.1)).collect();
        let colors: Vec<Rgba> = cars
            .iter()
            .map(|&(i, _)| role_color(&runs[i], 0, 1))
            .collect();
        let label = |&(i, slot): &(usize, usize)| {
            let r = &runs[i];
            let who = if r.role == Role::StartChosen && slot % 2 == 1 {
                format!("chosen = start ({})", value_label(r.stage, &r.suspension))
            } else {
                role_label(r)
            };
            format!("{who}, {}", r.load.as_str())
        };

        // Static shapes. Per car: body, axle, damper cylinder (on the body), damper rod (on the axle).
        let mut half = Vec::new();
        let mut part_colors = Vec::new();
        for c in &colors {
            half.extend([
                car::BODY_HALF,
                car::AXLE_HALF,
                [0.06, car::CYLINDER / 2.0],
                [0.012, car::ROD / 2.0],
            ]);
            part_colors.extend([*c, lighten(*c, 0.4), *c, lighten(*c, 0.4)]);
        }
        rec.log_static(
            base("parts"),
            &Boxes2D::update_fields()
                .with_half_sizes(half)
                .with_colors(part_colors)
                .with_radii([ui(1.5)])
                .with_draw_order(20.0),
        )?;
        // With lift-off the wheel's radius and colour change per frame (below); a static value
        // would hide them.
        let lift_off = vehicle.corner.lift_off && !self.forces.is_empty();
        let wheels_static = rerun::Points2D::update_fields().with_draw_order(10.0);
        let wheels_static = if lift_off {
            wheels_static
        } else {
            wheels_static
                .with_radii([car::WHEEL_R])
                .with_colors([WHEEL])
        };
        rec.log_static(base("wheels"), &wheels_static)?;
        rec.log_static(
            base("labels"),
            &rerun::Points2D::new(rows.iter().map(|y| (0.0, y - car::LABEL)))
                .with_radii([ui(0.5)])
                .with_colors(colors.clone())
                .with_labels(cars.iter().map(label))
                .with_show_labels(true),
        )?;
        let strips: Vec<Vec<[f32; 2]>> = rows
            .iter()
            .map(|y0| road.iter().map(|&(x, z)| [x, y0 - z]).collect())
            .collect();
        rec.log_static(
            base("road"),
            &LineStrips2D::new(strips)
                .with_colors([ROAD_COLOR])
                .with_radii([ui(1.5)])
                .with_draw_order(5.0),
        )?;
        let zig: Vec<[f32; 2]> = [
            (0.0, 0.0),
            (0.0, 0.08),
            (-0.08, 0.14),
            (0.08, 0.26),
            (-0.08, 0.38),
            (0.08, 0.5),
            (-0.08, 0.62),
            (0.08, 0.74),
            (-0.08, 0.86),
            (0.0, 0.92),
            (0.0, 1.0),
        ]
        .iter()
        .map(|&(x, y)| [x, -y])
        .collect();
        for (k, c) in cars.iter().enumerate() {
            rec.log_static(
                base(&format!("spring{}", c.1)),
                &LineStrips2D::new([zig.clone()])
                    .with_colors([colors[k]])
                    .with_radii([ui(1.5)])
                    .with_draw_order(15.0),
            )?;
        }

        // Motion, one row per frame for each moving entity (y down: up is negative).
        let nf = self.frame_t.len();
        let time = || {
            [TimeColumn::new_duration_secs(
                TIME_TIMELINE,
                self.frame_t.clone(),
            )]
        };
        let drawn = |f: usize, i: usize| {
            let (zs, zu) = self.frames[i][f];
            (
                ((zs - frame_level[f]) * scale) as f32,
                ((zu - frame_level[f]) * scale) as f32,
            )
        };
        let mut centers = Vec::with_capacity(nf * cars.len() * 4);
        let mut wheels = Vec::with_capacity(nf * cars.len());
        for f in 0..nf {
            for (k, &(i, _)) in cars.iter().enumerate() {
                let (zs, zu) = drawn(f, i);
                let y0 = rows[k];
                let body = car::BODY + zs;
                let wheel = car::WHEEL_R + zu;
                centers.push([0.0, y0 - body]);
                centers.push([0.0, y0 - wheel]);
                centers.push([
                    car::DAMPER_X,
                    y0 - (body - car::BODY_HALF[1] - car::CYLINDER / 2.0),
                ]);
                centers.push([
                    car::DAMPER_X,
                    y0 - (wheel + car::AXLE_HALF[1] + car::ROD / 2.0),
                ]);
                wheels.push([0.0, y0 - wheel]);
            }
        }
        rec.send_columns(
            base("parts"),
            time(),
            Boxes2D::update_fields()
                .with_centers(centers)
                .columns(std::iter::repeat_n(cars.len() * 4, nf))?,
        )?;
        rec.send_columns(
            base("wheels"),
            time(),
            rerun::Points2D::update_fields()
                .with_positions(wheels)
                .columns(std::iter::repeat_n(cars.len(), nf))?,
        )?;
        let road_t: Vec<[f32; 3]> = self
            .frame_t
            .iter()
            .zip(&frame_level)
            .map(|(&t, &l)| [-(v * t) as f32, (l * scale) as f32, 0.0])
            .collect();
        rec.send_columns(
            base("road"),
            time(),
            Transform3D::update_fields()
                .with_many_translation(road_t)
                .columns_of_unit_batches()?,
        )?;
        for (k, &(i, slot)) in cars.iter().enumerate() {
            let y0 = rows[k];
            let (tr, sc): (Vec<[f32; 3]>, Vec<[f32; 3]>) = (0..nf)
                .map(|f| {
                    let (zs, zu) = drawn(f, i);
                    (
                        [car::SPRING_X, y0 - (car::SEAT + zu), 0.0],
                        [1.0, (car::SPRING_REST + zs - zu).max(0.02), 1.0],
                    )
                })
                .unzip();
            rec.send_columns(
                base(&format!("spring{slot}")),
                time(),
                Transform3D::update_fields()
                    .with_many_translation(tr)
                    .with_many_scale(sc)
                    .columns_of_unit_batches()?,
            )?;
        }
        if !self.forces.is_empty() {
            self.write_corner(rec, vehicle, runs, &cars, &rows, scale, &frame_level, &base)?;
        }
        let corner = &vehicle.corner;
        let tire = if lift_off {
            "The tire is drawn at its static radius under load, so its overlap with the road is the dynamic tire \
             deflection; while it unloads it is drawn growing to touch the road (up to its free radius), and **yellow** \
             when it carries no load: the wheel is off the ground, drawn at its own height above the road."
        } else {
            "The tire is drawn undeformed at static load, so its overlap with the road is the dynamic tire deflection."
        };
        let mut stops = String::new();
        if corner.bump_stop.is_some() && !self.forces.is_empty() {
            stops += " The block under the body is the bump stop, drawn at its clearance: grey, **red** while it pushes.";
        }
        if corner.rebound_stop.is_some() && !self.forces.is_empty() {
            stops += " The strap beside it is the rebound stop, slack (folded) until it reaches its clearance: **red** while it pulls.";
        }
        let text = format!(
            "**{} stage, {} km/h{}.** Vertical motion is drawn **×{}**, road distance true to scale; the road \
             passes right to left. Heights are drawn relative to the road averaged over ±1 s, as if the camera \
             followed the slow rise and fall of the road.{} {tire}{stops} Press play in the time panel.",
            capitalise(stage),
            speed_kmh,
            if n_seeds > 1 {
                format!(", seed {}", seed)
            } else {
                String::new()
            },
            scale,
            if kind == Stage::Design {
                ""
            } else {
                " Blue: the stage's starting point, orange: its chosen point."
            },
        );
        rec.log_static(
            path(&["replay_info", stage, tag.as_str()]),
            &TextDocument::from_markdown(text),
        )?;
        Ok(())
    }
}

impl Replay {
    /// The corner's elements on each car (docs/model.md §8): the bump stop, the rebound stop,
    /// and with lift-off the wheel's radius and colour, one row per frame. Only a scenario
    /// with such elements gets these entities; the paper's replay is unchanged.
    #[allow(clippy::too_many_arguments)]
    fn write_corner(
        &self,
        rec: &RecordingStream,
        vehicle: &Vehicle,
        runs: &[TraceRun],
        cars: &[(usize, usize)],
        rows: &[f32],
        scale: f64,
        frame_level: &[f64],
        base: &dyn Fn(&str) -> rerun::EntityPath,
    ) -> anyhow::Result<()> {
        let corner = &vehicle.corner;
        let nf = self.frame_t.len();
        let time = || {
            [TimeColumn::new_duration_secs(
                TIME_TIMELINE,
                self.frame_t.clone(),
            )]
        };
        let ui = Radius::new_ui_points;
        let contact = |on: bool| if on { STOP_CONTACT } else { STOP_FREE };
        // Static suspension deflection Δ of each car (its stiffness at its load).
        let delta: Vec<f64> = cars
            .iter()
            .map(|&(i, _)| {
                let r = &runs[i];
                vehicle.sprung_mass_kg(r.load) * G
                    / vehicle.stiffness_at(r.suspension.stiffness_n_per_m, r.load)
            })
            .collect();
        let drawn = |f: usize, i: usize| {
            let (zs, zu) = self.frames[i][f];
            (
                ((zs - frame_level[f]) * scale) as f32,
                ((zu - frame_level[f]) * scale) as f32,
            )
        };
        // The drawn gap between the body's underside and the axle's top is SPRING_REST + zs − zu
        // (drawn), the deformation d = zs − zu − Δ.
        if let Some(stop) = corner.bump_stop {
            // The block touches the axle where −d = clearance: its height is the gap there.
            let h: Vec<f32> = delta
                .iter()
                .map(|d| {
                    (car::SPRING_REST + ((d - stop.clearance_m) * scale) as f32).max(car::MIN_PART)
                })
                .collect();
            rec.log_static(
                base("bump_stops"),
                &Boxes2D::update_fields()
                    .with_half_sizes(h.iter().map(|h| [car::BUMP_STOP_HALF_WIDTH, h / 2.0]))
                    .with_radii([ui(1.0)])
                    .with_draw_order(17.0),
            )?;
            let mut centers = Vec::with_capacity(nf * cars.len());
            let mut colors = Vec::with_capacity(nf * cars.len());
            for f in 0..nf {
                for (k, &(i, _)) in cars.iter().enumerate() {
                    let (zs, _) = drawn(f, i);
                    let underside = car::BODY - car::BODY_HALF[1] + zs;
                    centers.push([0.0, rows[k] - (underside - h[k] / 2.0)]);
                    colors.push(contact(self.forces[i][f][0] > 0.0));
                }
            }
            rec.send_columns(
                base("bump_stops"),
                time(),
                Boxes2D::update_fields()
                    .with_centers(centers)
                    .with_colors(colors)
                    .columns(std::iter::repeat_n(cars.len(), nf))?,
            )?;
        }
        if let Some(stop) = corner.rebound_stop {
            // The strap is taut where d = clearance: its length is the gap there.
            let len: Vec<f32> = delta
                .iter()
                .map(|d| {
                    (car::SPRING_REST + ((d + stop.clearance_m) * scale) as f32).max(car::MIN_PART)
                })
                .collect();
            rec.log_static(
                base("rebound_stops"),
                &LineStrips2D::update_fields()
                    .with_radii([ui(1.5)])
                    .with_draw_order(16.0),
            )?;
            let mut strips = Vec::with_capacity(nf * cars.len());
            let mut colors = Vec::with_capacity(nf * cars.len());
            for f in 0..nf {
                for (k, &(i, _)) in cars.iter().enumerate() {
                    let (zs, zu) = drawn(f, i);
                    let top = car::BODY - car::BODY_HALF[1] + zs;
                    let gap = (car::SPRING_REST + zs - zu).max(0.0);
                    // Slack: folded in legs of len/n each, whose sideways reach makes up the length.
                    let n = car::STRAP_LEGS;
                    let reach = (len[k] * len[k] - gap * gap).max(0.0).sqrt() / n as f32;
                    let strip: Vec<[f32; 2]> = (0..=n)
                        .map(|m| {
                            let x = if m == 0 || m == n {
                                0.0
                            } else if m % 2 == 1 {
                                reach / 2.0
                            } else {
                                -reach / 2.0
                            };
                            [
                                car::STRAP_X + x,
                                rows[k] - (top - gap * m as f32 / n as f32),
                            ]
                        })
                        .collect();
                    strips.push(strip);
                    colors.push(contact(self.forces[i][f][1] > 0.0));
                }
            }
            rec.send_columns(
                base("rebound_stops"),
                time(),
                LineStrips2D::update_fields()
                    .with_strips(strips)
                    .with_colors(colors)
                    .columns(std::iter::repeat_n(cars.len(), nf))?,
            )?;
        }
        if corner.lift_off {
            // On the ground the tire touches the road (its radius grows as it unloads, from
            // the static radius); off the ground it has its free radius, at most down to the road.
            let mut radii = Vec::with_capacity(nf * cars.len());
            let mut colors = Vec::with_capacity(nf * cars.len());
            for f in 0..nf {
                for &(i, _) in cars {
                    let load = runs[i].load;
                    let free = vehicle.static_tire_load_n(load) / vehicle.tire_stiffness_n_per_m;
                    let above = self.frames[i][f].1 - self.frame_road[f];
                    let airborne = self.forces[i][f][2] <= 0.0;
                    let grow = if airborne { above.min(free) } else { above };
                    radii.push(car::WHEEL_R + (grow.max(0.0) * scale) as f32);
                    colors.push(if airborne { WHEEL_AIRBORNE } else { WHEEL });
                }
            }
            rec.send_columns(
                base("wheels"),
                time(),
                rerun::Points2D::update_fields()
                    .with_radii(radii)
                    .with_colors(colors)
                    .columns(std::iter::repeat_n(cars.len(), nf))?,
            )?;
        }
        Ok(())
    }
}

/// The replay tab of one stage, speed and seed: the empty rows, the full rows (each in its own
/// 2D view) and the text about the replay.
pub(super) fn blueprint_row(stage: Stage, tag: &str, title: &str) -> Node {
    let sname = stage.as_str();
    let mut row = Vec::new();
    for (li, load) in Load::BOTH.iter().enumerate() {
        // Rows 2·li (start) and 2·li + 1 (chosen) of the group's entities; one design has one row.
        let top = car::row_y(2 * li) - car::LABEL - 0.2;
        let bottom = car::row_y(2 * li + (stage != Stage::Design) as usize) + 0.35;
        let bounds = dt::Range2D {
            x_range: [-car::VIEW_HALF_WIDTH as f64, car::VIEW_HALF_WIDTH as f64].into(),
            y_range: [top as f64, bottom as f64].into(),
        };
        let view = Node::view(
            format!("replay/{sname}/{tag}/{}", load.as_str()),
            "2D",
            format!(
                "Replay · {} · {title} · {}",
                capitalise(sname),
                load.as_str()
            ),
            path(&["replay", sname, tag]),
        )
        .with_property(
            "VisualBounds2D",
            &bpa::VisualBounds2D::new(bpc::VisualBounds2D(bounds)),
        );
        row.push(Node::View(view));
    }
    let info = Node::view(
        format!("replay_info/{sname}/{tag}"),
        "TextDocument",
        "About this replay",
        path(&["replay_info", sname, tag]),
    );
    row.push(Node::View(info));
    Node::horizontal(
        format!("replay/{sname}/{tag}/row"),
        title.to_string(),
        row,
        vec![2.0, 2.0, 1.0],
    )
}
