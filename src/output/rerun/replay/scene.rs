//! One group's replay as drawn: which run is which car, the static shapes (body, axle,
//! damper, wheel, spring, road, labels), their motion frame by frame, and the text about it.

use rerun::components::Radius;
use rerun::{
    Boxes2D, EntityPath, LineStrips2D, RecordingStream, TextDocument, TimeColumn, Transform3D,
};

use super::car::{self, WHEEL};
use super::frames::Replay;
use crate::method::plan::{Role, Stage};
use crate::method::sink::TraceRun;
use crate::output::rerun::TIME_TIMELINE;
use crate::output::rerun::style::{
    ROAD_COLOR, Rgba, capitalise, lighten, path, role_color, role_label, speed_tag, value_label,
};
use crate::units::Speed;
use crate::vehicle::{Load, Vehicle};

/// The traced group a replay draws: its runs, on which vehicle, in which stage, at which speed
/// and seed (of how many).
pub(in crate::output::rerun) struct Group<'a> {
    pub(in crate::output::rerun) vehicle: &'a Vehicle,
    pub(in crate::output::rerun) runs: &'a [TraceRun],
    pub(in crate::output::rerun) stage: Stage,
    pub(in crate::output::rerun) speed_kmh: f64,
    pub(in crate::output::rerun) seed: u64,
    pub(in crate::output::rerun) n_seeds: usize,
}

/// (run, slot) of each car drawn, by slot: slots 0 and 1 are the empty start and chosen
/// point, 2 and 3 the full ones; a run that is both start and chosen fills both slots.
pub(super) fn cars(runs: &[TraceRun]) -> Vec<(usize, usize)> {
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
    cars
}

/// The spring's zigzag, from its seat (0) to the body (1) at unit length (y down).
fn zigzag() -> Vec<[f32; 2]> {
    [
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
    .collect()
}

/// One group's replay as drawn: the cars and their rows, the camera and the exaggeration.
pub(super) struct Scene<'a> {
    pub(super) replay: &'a Replay,
    pub(super) group: &'a Group<'a>,
    /// (run, slot) of each car, by slot.
    pub(super) cars: Vec<(usize, usize)>,
    /// The height of each car's road line in the 2D view (y down).
    pub(super) rows: Vec<f32>,
    pub(super) colors: Vec<Rgba>,
    /// The camera's height at each frame, m.
    pub(super) frame_level: Vec<f64>,
    /// Vertical exaggeration.
    pub(super) scale: f64,
    /// The speed, m/s.
    pub(super) v: f64,
    pub(super) tag: String,
    /// With lift-off the wheel's radius and colour change per frame.
    pub(super) lift_off: bool,
}

impl<'a> Scene<'a> {
    pub(super) fn new(replay: &'a Replay, group: &'a Group<'a>, cars: Vec<(usize, usize)>) -> Self {
        let v = Speed::from_kmh(group.speed_kmh).m_s();
        let tag = speed_tag(group.speed_kmh, group.seed, group.n_seeds);
        let (frame_level, road_level) = replay.camera();
        let scale = replay.exaggeration(&cars, &frame_level, &road_level);
        let rows = cars.iter().map(|c| car::row_y(c.1)).collect();
        let colors = cars
            .iter()
            .map(|&(i, _)| role_color(&group.runs[i], 0, 1))
            .collect();
        let lift_off = group.vehicle.corner.lift_off && !replay.forces.is_empty();
        Self {
            replay,
            group,
            cars,
            rows,
            colors,
            frame_level,
            scale,
            v,
            tag,
            lift_off,
        }
    }

    pub(super) fn base(&self, leaf: &str) -> EntityPath {
        path(&["replay", self.group.stage.as_str(), self.tag.as_str(), leaf])
    }

    /// The frames on the time timeline.
    pub(super) fn time(&self) -> [TimeColumn; 1] {
        [TimeColumn::new_duration_secs(
            TIME_TIMELINE,
            self.replay.frame_t.clone(),
        )]
    }

    pub(super) fn frames(&self) -> usize {
        self.replay.frame_t.len()
    }

    /// Sprung and unsprung height of run `i` at frame `f` as drawn (about the camera, scaled).
    pub(super) fn drawn(&self, f: usize, i: usize) -> (f32, f32) {
        let (zs, zu) = self.replay.frames[i][f];
        let l = self.frame_level[f];
        (
            ((zs - l) * self.scale) as f32,
            ((zu - l) * self.scale) as f32,
        )
    }

    /// A car's label: who it is and its load.
    fn label(&self, &(i, slot): &(usize, usize)) -> String {
        let r = &self.group.runs[i];
        let who = if r.role == Role::StartChosen && slot % 2 == 1 {
            format!("chosen = start ({})", value_label(r.stage, &r.suspension))
        } else {
            role_label(r)
        };
        format!("{who}, {}", r.load.as_str())
    }

    /// Static shapes. Per car: body, axle, damper cylinder (on the body), damper rod (on the
    /// axle); the wheels, the labels, the road and the springs.
    pub(super) fn write_shapes(&self, rec: &RecordingStream) -> anyhow::Result<()> {
        let ui = Radius::new_ui_points;
        let mut half = Vec::new();
        let mut part_colors = Vec::new();
        for c in &self.colors {
            half.extend([
                car::BODY_HALF,
                car::AXLE_HALF,
                [0.06, car::CYLINDER / 2.0],
                [0.012, car::ROD / 2.0],
            ]);
            part_colors.extend([*c, lighten(*c, 0.4), *c, lighten(*c, 0.4)]);
        }
        rec.log_static(
            self.base("parts"),
            &Boxes2D::update_fields()
                .with_half_sizes(half)
                .with_colors(part_colors)
                .with_radii([ui(1.5)])
                .with_draw_order(20.0),
        )?;
        // With lift-off the wheel's radius and colour change per frame; a static value would
        // hide them.
        let wheels_static = rerun::Points2D::update_fields().with_draw_order(10.0);
        let wheels_static = if self.lift_off {
            wheels_static
        } else {
            wheels_static
                .with_radii([car::WHEEL_R])
                .with_colors([WHEEL])
        };
        rec.log_static(self.base("wheels"), &wheels_static)?;
        rec.log_static(
            self.base("labels"),
            &rerun::Points2D::new(self.rows.iter().map(|y| (0.0, y - car::LABEL)))
                .with_radii([ui(0.5)])
                .with_colors(self.colors.clone())
                .with_labels(self.cars.iter().map(|c| self.label(c)))
                .with_show_labels(true),
        )?;
        let road = self.replay.road_line(self.v, self.scale);
        let strips: Vec<Vec<[f32; 2]>> = self
            .rows
            .iter()
            .map(|y0| road.iter().map(|&(x, z)| [x, y0 - z]).collect())
            .collect();
        rec.log_static(
            self.base("road"),
            &LineStrips2D::new(strips)
                .with_colors([ROAD_COLOR])
                .with_radii([ui(1.5)])
                .with_draw_order(5.0),
        )?;
        let zig = zigzag();
        for (k, c) in self.cars.iter().enumerate() {
            rec.log_static(
                self.base(&format!("spring{}", c.1)),
                &LineStrips2D::new([zig.clone()])
                    .with_colors([self.colors[k]])
                    .with_radii([ui(1.5)])
                    .with_draw_order(15.0),
            )?;
        }
        Ok(())
    }

    /// Motion, one row per frame for each moving entity (y down: up is negative): the parts,
    /// the wheels, the road passing, the springs.
    pub(super) fn write_motion(&self, rec: &RecordingStream) -> anyhow::Result<()> {
        let nf = self.frames();
        let n = self.cars.len();
        let mut centers = Vec::with_capacity(nf * n * 4);
        let mut wheels = Vec::with_capacity(nf * n);
        for f in 0..nf {
            for (k, &(i, _)) in self.cars.iter().enumerate() {
                let (zs, zu) = self.drawn(f, i);
                let y0 = self.rows[k];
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
            self.base("parts"),
            self.time(),
            Boxes2D::update_fields()
                .with_centers(centers)
                .columns(std::iter::repeat_n(n * 4, nf))?,
        )?;
        rec.send_columns(
            self.base("wheels"),
            self.time(),
            rerun::Points2D::update_fields()
                .with_positions(wheels)
                .columns(std::iter::repeat_n(n, nf))?,
        )?;
        let road_t: Vec<[f32; 3]> = self
            .replay
            .frame_t
            .iter()
            .zip(&self.frame_level)
            .map(|(&t, &l)| [-(self.v * t) as f32, (l * self.scale) as f32, 0.0])
            .collect();
        rec.send_columns(
            self.base("road"),
            self.time(),
            Transform3D::update_fields()
                .with_many_translation(road_t)
                .columns_of_unit_batches()?,
        )?;
        for (k, &(i, slot)) in self.cars.iter().enumerate() {
            let y0 = self.rows[k];
            let (tr, sc): (Vec<[f32; 3]>, Vec<[f32; 3]>) = (0..nf)
                .map(|f| {
                    let (zs, zu) = self.drawn(f, i);
                    (
                        [car::SPRING_X, y0 - (car::SEAT + zu), 0.0],
                        [1.0, (car::SPRING_REST + zs - zu).max(0.02), 1.0],
                    )
                })
                .unzip();
            rec.send_columns(
                self.base(&format!("spring{slot}")),
                self.time(),
                Transform3D::update_fields()
                    .with_many_translation(tr)
                    .with_many_scale(sc)
                    .columns_of_unit_batches()?,
            )?;
        }
        Ok(())
    }

    /// The text about the replay (`/replay_info/<stage>/<speed>`): the scale and the legend.
    pub(super) fn write_info(&self, rec: &RecordingStream) -> anyhow::Result<()> {
        let g = self.group;
        let corner = &g.vehicle.corner;
        let has_forces = !self.replay.forces.is_empty();
        let tire = if self.lift_off {
            "The tire is drawn at its static radius under load, so its overlap with the road is the dynamic tire \
             deflection; while it unloads it is drawn growing to touch the road (up to its free radius), and **yellow** \
             when it carries no load: the wheel is off the ground, drawn at its own height above the road."
        } else {
            "The tire is drawn undeformed at static load, so its overlap with the road is the dynamic tire deflection."
        };
        let mut stops = String::new();
        if corner.bump_stop.is_some() && has_forces {
            stops += " The block under the body is the bump stop, drawn at its clearance: grey, **red** while it pushes.";
        }
        if corner.rebound_stop.is_some() && has_forces {
            stops += " The strap beside it is the rebound stop, slack (folded) until it reaches its clearance: **red** while it pulls.";
        }
        let stage = g.stage.as_str();
        let text = format!(
            "**{} stage, {} km/h{}.** Vertical motion is drawn **×{}**, road distance true to scale; the road \
             passes right to left. Heights are drawn relative to the road averaged over ±1 s, as if the camera \
             followed the slow rise and fall of the road.{} {tire}{stops} Press play in the time panel.",
            capitalise(stage),
            g.speed_kmh,
            if g.n_seeds > 1 {
                format!(", seed {}", g.seed)
            } else {
                String::new()
            },
            self.scale,
            if g.stage == Stage::Design {
                ""
            } else {
                " Blue: the stage's starting point, orange: its chosen point."
            },
        );
        rec.log_static(
            path(&["replay_info", stage, self.tag.as_str()]),
            &TextDocument::from_markdown(text),
        )?;
        Ok(())
    }
}
